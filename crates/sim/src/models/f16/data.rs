//! The published F-16 data: aerodynamic tables, damping derivatives, engine thrust tables,
//! geometry and mass properties — all in the textbook's imperial units.
//!
//! # Sources
//! * B. L. Stevens and F. L. Lewis, *Aircraft Control and Simulation*, 2nd ed., Wiley, 2003,
//!   §2.4 and Appendix A (the F-16 model and its data); 3rd ed. (Stevens, Lewis, Johnson,
//!   2016) for the corrected damping table. The aerodynamic data are the low-α,
//!   β-symmetric subset of L. T. Nguyen et al., *Simulator study of stall/post-stall
//!   characteristics of a fighter airplane with relaxed longitudinal static stability*,
//!   NASA TP-1538, 1979.
//! * Every table below was cross-checked entry by entry against two independent public
//!   transcriptions of the textbook program (a Fortran transcription and a MATLAB
//!   transcription of the Appendix A listing); where transcriptions disagree the majority
//!   value was taken, and confirmed by the trim tables it must reproduce (Table 3.6-2 and
//!   Table 3.6-3, reproduced in the tests of `trim.rs`):
//!   - `CZ(α)` at α = 5° is −0.416 and at α = 20° is −1.366 (one transcription has −0.415 and
//!     −1.355; with those, the 200 ft/s trim row gives α = 19.85° instead of the printed 19.7°);
//!   - idle thrust at M = 0.6, h = 10 000 ft is −710 lbf (one transcription has −170);
//!   - `Cmq` at α = −5° is −5.40: the 2nd edition prints −0.540, a misplaced decimal point
//!     corrected in the 3rd edition (the neighbours are −7.21 and −5.23). It only matters for
//!     α < 0, i.e. above about 780 ft/s at sea level.
//!
//! # Layout
//! Two-variable aerodynamic tables are stored as printed: one row per elevator breakpoint
//! (δe = −24°, −12°, 0°, 12°, 24°), one column per α breakpoint (α = −10°, −5°, …, 45°).
//! Thrust tables: one row per Mach breakpoint (0, 0.2, …, 1.0), one column per altitude
//! breakpoint (0, 10 000, …, 50 000 ft).

use super::lookup::Axis;

/// Angle-of-attack breakpoints: −10° to 45° in steps of 5° (degrees).
pub(crate) const ALPHA_DEG: Axis = Axis { x0: -10.0, dx: 5.0, n: 12 };
/// Elevator breakpoints: −24° to 24° in steps of 12° (degrees).
pub(crate) const ELEVATOR_DEG: Axis = Axis { x0: -24.0, dx: 12.0, n: 5 };
/// Mach breakpoints of the thrust tables: 0 to 1 in steps of 0.2.
pub(crate) const MACH: Axis = Axis { x0: 0.0, dx: 0.2, n: 6 };
/// Altitude breakpoints of the thrust tables: 0 to 50 000 ft in steps of 10 000 ft (feet).
pub(crate) const ALT_FT: Axis = Axis { x0: 0.0, dx: 10_000.0, n: 6 };

/// Body x-axis force coefficient `CX(α, δe)` (dimensionless), rows δe, columns α.
pub(crate) const CX: [[f64; 12]; 5] = [
    [-0.099, -0.081, -0.081, -0.063, -0.025, 0.044, 0.097, 0.113, 0.145, 0.167, 0.174, 0.166],
    [-0.048, -0.038, -0.040, -0.021, 0.016, 0.083, 0.127, 0.137, 0.162, 0.177, 0.179, 0.167],
    [-0.022, -0.020, -0.021, -0.004, 0.032, 0.094, 0.128, 0.130, 0.154, 0.161, 0.155, 0.138],
    [-0.040, -0.038, -0.039, -0.025, 0.006, 0.062, 0.087, 0.085, 0.100, 0.110, 0.104, 0.091],
    [-0.083, -0.073, -0.076, -0.072, -0.046, 0.012, 0.024, 0.025, 0.043, 0.053, 0.047, 0.040],
];

/// Body z-axis force coefficient at β = 0, δe = 0: `CZ(α)` (dimensionless). The textbook's
/// full model is `CZ = CZ(α)·(1 − (β/57.3)²) − 0.19·δe/25` (β, δe in degrees).
pub(crate) const CZ: [f64; 12] =
    [0.770, 0.241, -0.100, -0.416, -0.731, -1.053, -1.366, -1.646, -1.917, -2.120, -2.248, -2.229];

/// Elevator effectiveness in `CZ`: −0.19 per 25° of elevator (per degree: −0.19/25).
pub(crate) const CZ_ELEVATOR_PER_DEG: f64 = -0.19 / 25.0;

/// Pitching-moment coefficient `CM(α, δe)` about the reference c.g. (dimensionless), rows δe,
/// columns α.
pub(crate) const CM: [[f64; 12]; 5] = [
    [0.205, 0.168, 0.186, 0.196, 0.213, 0.251, 0.245, 0.238, 0.252, 0.231, 0.198, 0.192],
    [0.081, 0.077, 0.107, 0.110, 0.110, 0.141, 0.127, 0.119, 0.133, 0.108, 0.081, 0.093],
    [-0.046, -0.020, -0.009, -0.005, -0.006, 0.010, 0.006, -0.001, 0.014, 0.000, -0.013, 0.032],
    [-0.174, -0.145, -0.121, -0.127, -0.129, -0.102, -0.097, -0.113, -0.087, -0.084, -0.069, -0.006],
    [-0.259, -0.202, -0.184, -0.193, -0.199, -0.150, -0.160, -0.167, -0.104, -0.076, -0.041, -0.005],
];

/// Damping derivative `CXq(α)` (per unit of `q·c̄/(2V)`).
pub(crate) const CXQ: [f64; 12] = [-0.267, -0.110, 0.308, 1.34, 2.08, 2.91, 2.76, 2.05, 1.50, 1.49, 1.83, 1.21];
/// Damping derivative `CZq(α)` (per unit of `q·c̄/(2V)`).
pub(crate) const CZQ: [f64; 12] = [-8.80, -25.8, -28.9, -31.4, -31.2, -30.7, -27.7, -28.2, -29.0, -29.8, -38.3, -35.3];
/// Damping derivative `Cmq(α)` (per unit of `q·c̄/(2V)`), with the 3rd-edition value −5.40 at
/// α = −5° (see the module doc).
pub(crate) const CMQ: [f64; 12] = [-7.21, -5.40, -5.23, -5.26, -6.11, -6.64, -5.69, -6.00, -6.20, -6.40, -6.60, -6.00];

/// Idle thrust (lbf), rows Mach, columns altitude.
pub(crate) const THRUST_IDLE: [[f64; 6]; 6] = [
    [1060.0, 670.0, 880.0, 1140.0, 1500.0, 1860.0],
    [635.0, 425.0, 690.0, 1010.0, 1330.0, 1700.0],
    [60.0, 25.0, 345.0, 755.0, 1130.0, 1525.0],
    [-1020.0, -710.0, -300.0, 350.0, 910.0, 1360.0],
    [-2700.0, -1900.0, -1300.0, -247.0, 600.0, 1100.0],
    [-3600.0, -1400.0, -595.0, -342.0, -200.0, 700.0],
];
/// Military (full dry) thrust (lbf), rows Mach, columns altitude.
pub(crate) const THRUST_MIL: [[f64; 6]; 6] = [
    [12680.0, 9150.0, 6200.0, 3950.0, 2450.0, 1400.0],
    [12680.0, 9150.0, 6313.0, 4040.0, 2470.0, 1400.0],
    [12610.0, 9312.0, 6610.0, 4290.0, 2600.0, 1560.0],
    [12640.0, 9839.0, 7090.0, 4660.0, 2840.0, 1660.0],
    [12390.0, 10176.0, 7750.0, 5320.0, 3250.0, 1930.0],
    [11680.0, 9848.0, 8050.0, 6100.0, 3800.0, 2310.0],
];
/// Maximum (full afterburner) thrust (lbf), rows Mach, columns altitude.
pub(crate) const THRUST_MAX: [[f64; 6]; 6] = [
    [20000.0, 15000.0, 10800.0, 7000.0, 4000.0, 2500.0],
    [21420.0, 15700.0, 11225.0, 7323.0, 4435.0, 2600.0],
    [22700.0, 16860.0, 12250.0, 8154.0, 5000.0, 2835.0],
    [24240.0, 18910.0, 13760.0, 9285.0, 5700.0, 3215.0],
    [26070.0, 21075.0, 15975.0, 11115.0, 6860.0, 3950.0],
    [28886.0, 23319.0, 18300.0, 13484.0, 8642.0, 5057.0],
];

/// Wing reference area S (ft²).
pub(crate) const WING_AREA_FT2: f64 = 300.0;
/// Mean aerodynamic chord c̄ (ft).
pub(crate) const CHORD_FT: f64 = 11.32;
/// Reference c.g. position of the moment data, fraction of c̄.
pub(crate) const XCG_REF: f64 = 0.35;
/// Pitch moment of inertia I_yy (slug·ft²).
pub(crate) const IYY_SLUG_FT2: f64 = 55_814.0;
/// Gravitational acceleration used by the textbook (ft/s²).
pub(crate) const G_FT_S2: f64 = 32.17;
/// Weight W (lbf). Public transcriptions of the textbook program use 20 500 lbf or 25 000 lbf,
/// but the printed trim tables (Tables 3.6-2 and 3.6-3) and the printed linear model are
/// reproduced only with W = 20 490.4459 lbf (mass 636.94 slug), the value also used by the
/// AeroBenchVV F-16 benchmark (Heidlauf et al., 2018). With 20 500 lbf the 502 ft/s trim is
/// α = 0.03694 rad instead of the printed 0.03691 rad; with 25 000 lbf it is 0.05058 rad.
pub(crate) const WEIGHT_LBF: f64 = 20_490.445_9;
/// Mass m = W/g (slug).
pub(crate) const MASS_SLUG: f64 = WEIGHT_LBF / G_FT_S2;

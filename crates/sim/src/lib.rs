//! # odsmc-sim — simulation engine, plant models and plots
//!
//! Sampled-data simulation of the closed loops of N. O. Lai's thesis: a plant (discrete LTI,
//! continuous LTI, or nonlinear `ẋ = f(t, x, u)`) under zero-order hold, driven at the
//! controller's sample time τ by a control law, with references, matched disturbances, noise and
//! actuator limits; every signal is recorded, exported to CSV and plotted.
//!
//! At each sample `t = kτ`, `k = 0 … ⌊duration/τ⌋`:
//!
//! ```text
//! y(k)   = h(kτ, x(k), w(k−1))                        (sampled before the new input)
//! u(k)   = κ(y(k) + n(k), r(k), x(k), x_c(k))          (the law; advances x_c)
//! w(k)   = lim(u(k)) + ξ(k)                            (actuator limits; matched ξ: H(u + ξ))
//! x(k+1) = Φ_τ(x(k), w(k))                             (exact ZOH, RK4 × N, or Dormand–Prince)
//! s(k)   = S z(k),  V(k) = z(k)ᵀ P z(k),  ΔV(k) = V(k+1) − V(k)
//! ```
//!
//! where `z` is the state the caller says P and S refer to ([`StateLayout`]: `x_p`,
//! `col(x_c, x_p)` or `col(x_p, x_c)`).
//!
//! | module | contents |
//! |---|---|
//! | [`engine`] | [`Simulation`] (allocation-free stepping after set-up), [`SimOptions`], [`simulate`] |
//! | [`plant`] | [`Plant`] (discrete / continuous LTI / nonlinear), [`Integrator`], [`LtiModel`] |
//! | [`integrate`] | RK4 with Hermite dense output, Dormand–Prince 5(4) with error control and dense output |
//! | [`law`] | [`ControlLaw`] trait; [`LtiLaw`] (the design's `Controller`), the unit-vector SMC (2.2.25)–(2.2.27)/(2.2.38), the switched law (5.5.7), Gao's reaching law (2.3.10)/(2.3.11), the linear reaching law (2.3.14), the min-max law (2.3.19) |
//! | [`signal`] | references (steps, ramps, CSV, prefilter), matched disturbances (sine, seeded random, constant windows), noise, actuator limits |
//! | [`trajectory`] | recorded [`Trajectory`], CSV export (header `t, r_*, y_*, u_*, x_*, s_*, V, dV, xc_*, xi_*, n_*`) |
//! | [`metrics`] | overshoot, 10–90 % rise time, 2 % and caller-band settling time, steady-state error, maxima |
//! | [`scenario`] | `[[scenario]]` spec tables (serde) and [`scenario::run_scenario`] |
//! | [`plot`] | PNG/SVG multi-panel figures (plotters, embedded DejaVu font) |
//! | [`models`] | DH-Beaver, HIRM, Sharav-Schapiro plants, DC motor (identified and physical), PVTOL; linearisation |
//!
//! Randomness is seeded (ChaCha8), so a run is a deterministic function of its inputs.
//!
//! # Example
//! ```
//! use odsmc_sim::{Plant, SimOptions, simulate, law::LtiLaw};
//! use odsmc_lti::{Controller, StateSpace, Mat};
//! // x(k+1) = 0.5 x + u, y = x, u = −0.5 y: deadbeat.
//! let one = |v: f64| Mat::from_fn(1, 1, |_, _| v);
//! let plant = StateSpace::discrete(one(0.5), one(1.0), one(1.0), 0.1).unwrap();
//! let k = Controller::static_gain(0.1, one(-0.5)).unwrap();
//! let opts = SimOptions { sample_time: 0.1, duration: 0.3, initial_state: Some(vec![1.0]), ..Default::default() };
//! let tr = simulate(Plant::Discrete(plant), Box::new(LtiLaw::new(k)), opts).unwrap();
//! assert_eq!(tr.x.column(0), vec![1.0, 0.0, 0.0, 0.0]);
//! assert!(tr.to_csv().starts_with("t,y_1,u_1,x_1"));
//! ```
#![deny(missing_docs)]
#![allow(non_snake_case)]

pub mod engine;
pub mod error;
pub mod integrate;
pub mod law;
pub mod metrics;
pub mod model;
pub mod models;
pub mod plant;
pub mod plot;
pub mod scenario;
pub mod signal;
pub mod trajectory;

pub use engine::{SimOptions, Simulation, simulate};
pub use error::{Result, SimError};
pub use law::{ControlLaw, LtiLaw, StateLayout};
pub use model::ContinuousModel;
pub use plant::{Integrator, LtiModel, Plant};
pub use trajectory::{Signal, Trajectory};

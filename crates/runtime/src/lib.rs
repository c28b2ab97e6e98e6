//! # odsmc-runtime — embedded controller runtime
//!
//! Executes any controller designed by odsmc — static (thesis Ch. 3), dynamic (Ch. 4), with
//! integral action (Ch. 5) or dynamic with tracking (Ch. 6) — on a microprocessor, which is where
//! the thesis says these controllers end up (§1.1) and where it ran one: the static integral
//! ODSMC of §5.5.2 on a DC-motor rig at τ = 0.03 s. Every design is the discrete LTI system
//!
//! ```text
//! x_c(k+1) = A x_c(k) + B_y y_p(k) + B_r r(k)
//! u(k)     = C x_c(k) + D_y y_p(k) + D_r r(k)
//! ```
//!
//! (the fixed-size twin of `odsmc_lti::Controller`), here with optional output saturation,
//! anti-windup for integral designs, a bumpless reset and a defined fault state.
//!
//! ## Why `no_std`, no allocation, no panics, bounded time
//! A sampled-data controller must deliver `u(k)` before the next sample, every sample. So
//! [`Controller::step`] has **bounded execution time**: all loops run a number of iterations fixed
//! by the const-generic sizes `NX, NY, NR, NU` (no iteration count depends on data, nothing is
//! searched, nothing allocated), at most `NU·(NX+NY+NR) + NX·(NX+NY+NR) + NX·NU` multiply–adds
//! plus `O(NX·NU)` comparisons. The crate is `#![no_std]` (outside its own unit tests), has no
//! dependencies, uses no `libm` (no square roots or transcendental functions — only `+ − × ÷`
//! and comparisons), never allocates, and no input makes it panic: bad numbers are data, handled
//! by the fault logic below, and every array index is bounded by a const generic. The intended
//! targets are microcontrollers such as `thumbv7em-none-eabihf` (Cortex-M4F/M7, hardware `f32`;
//! use `T = f32` there) and `thumbv7m-none-eabi`. Only the host toolchain exists on the build
//! machines, so the `no_std` build is verified on the host: the test `tests/no_std_build.rs`
//! compiles this crate with `-C panic=abort` and links it into a `#![no_std]` binary whose panic
//! handler calls an undefined symbol, so the link fails if any panic path survives in `step`,
//! `bumpless_reset` or `new` for the instantiations it exercises.
//!
//! ## Precision
//! [`Real`] is `f32` or `f64`. In `f64` the step sums every row in exactly the order of
//! `odsmc_lti::Controller::step`, so with saturation off the outputs and states are **bitwise
//! identical** to the library's. In `f32`, with unit roundoff `u = 2⁻²⁴`, each computed row obeys
//! the dot-product bound of Higham (*Accuracy and Stability of Numerical Algorithms*, 2nd ed.,
//! §3.1, (3.4)): for `n = NX+NY+NR` terms, with the coefficients and inputs rounded to `f32`,
//! `|fl(Σ aᵢbᵢ) − Σ aᵢbᵢ| ≤ γ_{n+2} Σ |aᵢ||bᵢ|`, `γ_k = k u/(1 − k u)`. The state error therefore
//! obeys `e(k+1) ≤ |A| e(k) + γ_{n+2} (|A||x̂| + |B_y||y| + |B_r||r|)` element-wise, and
//! `|û − u| ≤ |C| e + γ_{n+2} (|C||x̂| + |D_y||y| + |D_r||r|)`: bounded for a stable `A`, growing
//! linearly in time for integrator states (`A = I` rows), whose rounding errors accumulate. The
//! tests of `odsmc export` check `f32` runs against this bound.
//!
//! ## Saturation and anti-windup
//! With [`Saturation`] limits, the applied control is `u_sat(k) = clamp(u(k), u_min, u_max)`
//! per channel (one-sided limits use `±∞`). Saturation alone never touches `x_c`; in an integral
//! design the integrator states `x_r(k+1) = x_r(k) + τ (r(k) − y_p(k))` (5.2.3) then keep
//! integrating an error the saturated actuator cannot remove: *integral windup*, as on the
//! thesis's rig while the shaft is held away from the reference (§5.5.2, Fig 5.5.5). Two remedies
//! (Åström & Hägglund, *Advanced PID Control*, ISA 2006, §3.5), usable alone or together, both
//! acting only when some channel is saturated:
//!
//! * **Conditional integration** ([`Config::conditional_integration`]): for each integrator state
//!   `k` (marked in [`Config::integrator_states`]) with nominal increment
//!   `Δ_k = x⁺_k − x_c,k`, if some saturated channel `i` (direction `s_i = ±1`) has
//!   `s_i · C(i,k) · Δ_k > 0` — the increment would drive `u_i` further beyond its limit — the
//!   state is frozen, `x⁺_k = x_c,k`. Increments that unwind are always allowed.
//! * **Back-calculation** ([`Config::back_calculation`], gain `K_aw ∈ ℝ^{NX×NU}`):
//!   `x⁺ ← x⁺ + K_aw (u_sat − u)`. The choice `K_aw = g · C_Iᵀ (C_I C_Iᵀ)⁻¹` (rows on the
//!   integrator states `I`, `0 < g < 2`) moves the next unsaturated output by `g (u_sat − u)`:
//!   `g` is the fraction of the saturation excess removed per sample (this is how `odsmc export`
//!   turns a scalar design gain into `K_aw`). Applied after the conditional freeze.
//!
//! ## Bumpless reset
//! When the controller is switched in (or back in after a fault) while the actuator holds
//! `u_now`, [`Controller::bumpless_reset`] re-initialises `x_c` so that `u(k)` is continuous.
//! Split the states into the reset set `S` and the kept set `S̄`; the output constraint
//! `C_S x_S + C_S̄ x_S̄ + D_y y_p + D_r r = u_now` is solved for the minimum-norm `x_S`,
//! `x_S = M v`, `v = u_now − C_S̄ x_S̄ − D_y y_p − D_r r`, `M = C_Sᵀ (C_S C_Sᵀ)⁻¹`. Since
//! `C_S M = I`, the next output is `u_now` exactly (up to rounding), whatever the stale values of
//! `x_S` were (they do not enter, so a reset also recovers from a diverged state). `S` is the set
//! of integrator states if any are marked and `C_I` has full row rank `NU` (the classical choice:
//! the integrators absorb the offset, compensator states keep their values), else all states if
//! `C` has full row rank; otherwise no state reproduces an arbitrary `u` (e.g. a static
//! controller of order 0) and the reset is refused ([`ResetError::NotReachable`]). `M` is
//! computed once, in [`Controller::new`], from an `LDLᵀ` factorisation of the Gram matrix
//! `C_S C_Sᵀ` (no square roots).
//!
//! ## Faults
//! A NaN or ±∞ in `y_p` or `r`, or a non-finite output or next state (overflow), makes
//! [`Controller::step`] return [`Config::safe_output`] (default 0, within the limits) and latch a
//! [`Fault`]; the state is not updated. While latched, every step returns the safe output without
//! touching the state, so one bad sample can never poison `x_c`. [`Controller::bumpless_reset`],
//! [`Controller::reset`] or [`Controller::clear_fault`] return to closed loop.
//!
//! ## Example
//! The static integral DC-motor law of §5.5.2, `u = 0.7538 x_r − 0.6675 y_p + 0.0226 r`,
//! `x_r(k+1) = x_r(k) + τ (r(k) − y_p(k))`, τ = 0.03 s, with `|u| ≤ 10` and conditional integration:
//!
//! ```
//! use odsmc_runtime::{Config, Controller, Matrices, Saturation};
//! let tau = 0.03;
//! let m = Matrices::<f64, 1, 1, 1, 1> {
//!     a: [[1.0]], b_y: [[-tau]], b_r: [[tau]],
//!     c: [[0.7538]], d_y: [[-0.6675]], d_r: [[0.0226]],
//! };
//! let config = Config::linear(m)
//!     .with_integrator_states([true])
//!     .with_saturation(Saturation { u_min: [-10.0], u_max: [10.0] })
//!     .with_conditional_integration(true);
//! let mut k = Controller::new(config).unwrap();
//! let s = k.step(&[0.5], &[1.0]);
//! assert!(s.is_ok());
//! assert!((s.u[0] - (-0.6675 * 0.5 + 0.0226)).abs() < 1e-15);
//! assert!((k.state()[0] - tau * 0.5).abs() < 1e-15);
//! // A NaN measurement gives the safe output and latches a fault; the state is kept.
//! let s = k.step(&[f64::NAN], &[1.0]);
//! assert_eq!(s.u, [0.0]);
//! assert!(k.fault().is_some() && (k.state()[0] - tau * 0.5).abs() < 1e-15);
//! ```
#![cfg_attr(not(test), no_std)]
#![deny(missing_docs)]
#![allow(non_snake_case)]
// Index loops over const-generic arrays mirror the matrix formulas; every bound is a const
// generic, so the compiler removes the bounds checks (verified by tests/no_std_build.rs).
#![allow(clippy::needless_range_loop)]

pub mod controller;
pub mod error;
pub mod real;

pub use controller::{Config, Controller, Matrices, Saturation, Step};
pub use error::{ConfigError, Fault, ResetError};
pub use real::Real;

//! Plant models of the thesis, each with its source section and units.
//!
//! | module | model | source |
//! |---|---|---|
//! | [`dh_beaver`] | DH-Beaver lateral dynamics: continuous (2.2.30) and the different discrete model of §3.4 | §2.2.3, §3.4 |
//! | [`hirm`] | HIRM longitudinal: Mach 0.8 discrete, Mach 0.3 continuous and discrete | §4.4.1, §7.3 |
//! | [`sharav_schapiro`] | second-order discrete plants of Sharav-Schapiro et al. | §4.4.2, §5.5.1 |
//! | [`dc_motor`] | identified DC motor and a continuous electromechanical motor with friction | §5.5.2 |
//! | [`pvtol`] | nonlinear PVTOL aircraft and its hover linearisation | §6.4 |
//! | [`linearise`] | numerical Jacobians and trim/deviation coordinates for any model | — |
//!
//! Linear models are returned as [`odsmc_lti::StateSpace`] with state, input and output names
//! carrying units; nonlinear ones implement [`crate::ContinuousModel`].

pub mod dc_motor;
pub mod dh_beaver;
pub mod f16;
pub mod hirm;
pub mod linearise;
pub mod pvtol;
pub mod sharav_schapiro;

use faer::Mat;

/// A matrix from rows (internal helper for printed thesis data).
pub(crate) fn mat(rows: &[&[f64]]) -> Mat<f64> {
    Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

pub(crate) fn names(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

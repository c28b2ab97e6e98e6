//! # odsmc — discrete-time output-feedback sliding mode control
#![deny(missing_docs)]
#![allow(non_snake_case)]

pub mod auto;
pub mod canonical;
// pending: pub mod design;
// pending: pub mod dynamic;
pub mod error;
pub mod existence;
// pending: pub mod integral;
// pending: pub mod robustness;
// pending: pub mod static_odsmc;
pub mod surface;
// pending: pub mod tracking;

pub use error::{DesignError, Result};
pub use odsmc_lmi as lmi;
pub use odsmc_lti as lti;

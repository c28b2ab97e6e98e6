//! # odsmc — discrete-time output-feedback sliding mode control
#![deny(missing_docs)]
#![allow(non_snake_case)]

pub mod auto;
pub mod canonical;
pub mod design;
pub mod dynamic;
pub mod error;
pub mod existence;
pub mod integral;
pub mod robustness;
pub mod static_odsmc;
pub mod surface;
pub mod tracking;

pub use error::{DesignError, Result};
pub use odsmc_lmi as lmi;
pub use odsmc_lti as lti;

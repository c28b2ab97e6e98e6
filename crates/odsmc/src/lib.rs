//! # odsmc — discrete-time output-feedback sliding mode control
#![deny(missing_docs)]
#![allow(non_snake_case)]

pub mod canonical;
pub mod error;
pub mod existence;
pub mod surface;

pub use error::{DesignError, Result};
pub use odsmc_lmi as lmi;
pub use odsmc_lti as lti;

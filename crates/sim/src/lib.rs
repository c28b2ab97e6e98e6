//! # odsmc-sim — simulation engine, plant models and plots
#![deny(missing_docs)]
#![allow(non_snake_case)]

pub mod error;
pub mod integrate;
pub mod model;

pub use error::{Result, SimError};
pub use model::ContinuousModel;

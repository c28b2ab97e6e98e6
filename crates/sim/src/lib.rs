//! # odsmc-sim — simulation engine, plant models and plots
#![deny(missing_docs)]
#![allow(non_snake_case)]

pub mod model;

pub use model::ContinuousModel;

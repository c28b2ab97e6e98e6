//! # odsmc-sim — simulation engine, plant models and plots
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

//! # odsmc-sim — simulation engine, plant models and plots
#![deny(missing_docs)]
#![allow(non_snake_case)]

//! Plant models of the thesis examples and their public stand-ins.

pub mod f16;

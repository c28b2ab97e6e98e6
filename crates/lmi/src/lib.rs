//! # odsmc-lmi — linear matrix inequalities for odsmc
#![deny(missing_docs)]
#![allow(non_snake_case)]

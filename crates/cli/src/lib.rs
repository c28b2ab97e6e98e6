//! Library half of the `odsmc` command-line tool (spec files, reports), shared with tests and the fuzz target.
#![deny(missing_docs)]
#![allow(non_snake_case)]

//! End-to-end tests of the `ipmc` binary: one test binary, one module per verb.

mod util;

mod simulate;

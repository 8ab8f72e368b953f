//! End-to-end tests of `ipmc identify`.

//! End-to-end tests of `ipmc drive`.

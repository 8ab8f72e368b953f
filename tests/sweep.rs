//! End-to-end tests of `ipmc sweep`.

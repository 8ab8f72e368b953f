//! End-to-end tests of `ipmc diagnose`.

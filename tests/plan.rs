//! End-to-end tests of `ipmc plan`.

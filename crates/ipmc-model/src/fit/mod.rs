//! Least-squares fitting shared by every identification in ipmc.

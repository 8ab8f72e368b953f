//! Bench identification of a strip's constants (seed ch 3.2, 4.3.2-4.3.4).

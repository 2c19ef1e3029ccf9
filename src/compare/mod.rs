//! Comparison of two results directories (filled in by the compare work).

//! Geometry kernels (filled in next).

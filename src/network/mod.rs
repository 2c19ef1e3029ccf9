//! Pore network (filled in next).

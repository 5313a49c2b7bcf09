//! Sweep driver (under construction in this commit series).

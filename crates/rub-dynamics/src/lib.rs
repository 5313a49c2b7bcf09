//! Time integration with contact (under construction in this commit series).

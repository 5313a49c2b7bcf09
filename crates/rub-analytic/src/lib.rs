//! Analytic whirl/whip solver (under construction in this commit series).

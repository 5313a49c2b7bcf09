//! Placeholder until the dynamics benchmark lands.
fn main() {}

//! Placeholder until the regions benchmark lands.
fn main() {}

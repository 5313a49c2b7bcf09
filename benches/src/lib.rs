//! Criterion benchmarks live in `benches/benches/`; this library holds the models they share
//! with the instruction-count examples in `benches/examples/` (see
//! `scripts/peers/run_compiled_peers.sh`).

pub mod black_case_a;

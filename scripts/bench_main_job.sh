#!/usr/bin/env bash
# Benchmarks of the sweep driver that are whole commands, not kernels:
#   * the README main job's wall time (`rubsim sweep` on the embedded default case,
#     6 sweeps x 46 speeds), after the build, REPEATS times;
#   * the parallel speed-up of that map: --threads 1 and --threads 2 run alternately in
#     the same invocation, so both see the same machine load.
# Kernel benches (sweeps per minute of each model) are `cargo bench -p rubsim-benches
# --bench sweep`. Usage: scripts/bench_main_job.sh [REPEATS]   (default 3)
set -euo pipefail
cd "$(dirname "$0")/.."
repeats=${1:-3}
cargo build --release --locked -p rubsim >/dev/null 2>&1
bin=target/release/rubsim
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
wall() { local start end; start=$(date +%s.%N); "$@" >/dev/null; end=$(date +%s.%N); awk -v a="$start" -v b="$end" 'BEGIN { printf "%.3f", b - a }'; }
echo "machine: $(nproc) cores; load average: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "run  main job (default threads) [s]  --threads 1 [s]  --threads 2 [s]  speed-up"
for run in $(seq 1 "$repeats"); do
    main=$(wall "$bin" sweep -o "$out/main.h5" --force --quiet --no-figure)
    one=$(wall "$bin" sweep -o "$out/one.h5" --force --quiet --no-figure --threads 1)
    two=$(wall "$bin" sweep -o "$out/two.h5" --force --quiet --no-figure --threads 2)
    printf "%3d  %32.2f  %15.2f  %15.2f  %8.2f\n" "$run" "$main" "$one" "$two" "$(awk -v a="$one" -v b="$two" 'BEGIN { printf "%.3f", a / b }')"
done

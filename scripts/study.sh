#!/usr/bin/env bash
# Makes every table and figure of docs/study.md, in one run of the current code.
#
#   bash scripts/study.sh study-out        # results into study-out/, tables into docs/study.md
#
# Steps (every case on the exact friction limit, friction_law = "coulomb", unless named):
#  1. a release build of rubsim;
#  2. per case of configs/study/: `rubsim regions` (rigid-contact theory); for the cases
#     that scripts/jumps_table.sh does not sweep, the stepped sweep in the exact limit
#     (`rubsim sweep --json`: the default start imperfection, the steady prediction's stable
#     branches and the kinds of their ends, the per-speed unstable-branch flags);
#  3. `rubsim modes` of tb-centred and tb-centred-pitch-above-bounce (pinned frequencies);
#  4. scripts/jumps_table.sh OUT/jumps (black-case-a, tb-centred, tb-three-quarter,
#     tb-overhung: stepped sweeps at the configured v_eps and in the exact limit, run-up and
#     coast-down, against the predicted jumps);
#  5. scripts/slowdown.sh OUT/slowdown (the anemometer slowdown, exact limit), run in the
#     background beside steps 2-4;
#  6. scripts/study_doc.py OUT: every table of docs/study.md into OUT/doc/, the same blocks
#     into docs/study.md between their markers and into docs/figures/study/tables/ (which
#     tests/tests/rubsim_tests/study_page.rs compares with the page), the figures into docs/figures/study/.
# The exact-limit config of a case is written to OUT/<case>-exact.toml: the case with
# friction_law = "coulomb" and its v_eps and method lines removed (the stick-slip integrator
# is the automatic choice for "coulomb").
# Environment: THREADS (default 2), CARGO_TARGET_DIR (default target/), UPDATE_DOC=0 to
# leave docs/ alone (tables and figures then only in OUT/doc/).
set -euo pipefail

OUT="${1:-study-out}"
THREADS="${THREADS:-2}"
UPDATE_DOC="${UPDATE_DOC:-1}"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
TARGET="${CARGO_TARGET_DIR:-$ROOT/target}"
cd "$ROOT"

if [ -e "$OUT" ] && [ -n "$(ls -A "$OUT" 2>/dev/null)" ]; then
    echo "study.sh: $OUT exists and is not empty; give a new folder" >&2
    exit 2
fi
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"
python3 -c 'import h5py, numpy, matplotlib' 2>/dev/null || {
    echo "study.sh: needs python3 with h5py, numpy and matplotlib (apt-get install python3-h5py python3-matplotlib)" >&2
    exit 2
}

start=$(date +%s)
git rev-parse HEAD > "$OUT/commit.txt" 2>/dev/null || echo unknown > "$OUT/commit.txt"
# Files of the code, configs and scripts that differ from that commit, if any.
git status --porcelain -- crates configs scripts 2>/dev/null | awk '{print $NF}' | tr '\n' ' ' \
    >> "$OUT/commit.txt" || true
date -u +%Y-%m-%dT%H:%M:%SZ > "$OUT/started.txt"

timed() {
    # timed NAME CMD...: runs CMD, appends "NAME wall_s cpu_s" to OUT/timings.txt.
    local name="$1"
    shift
    local t0 c0 t1 c1 me=$BASHPID
    t0=$(date +%s.%N)
    c0=$(awk '{print $16 + $17}' /proc/$me/stat)
    "$@"
    t1=$(date +%s.%N)
    c1=$(awk '{print $16 + $17}' /proc/$me/stat)
    awk -v n="$name" -v a="$t0" -v b="$t1" -v c="$c0" -v d="$c1" -v hz="$(getconf CLK_TCK)" \
        'BEGIN { printf "%s %.1f %.1f\n", n, b - a, (d - c) / hz }' >> "$OUT/timings.txt"
}

exact_config() {
    # exact_config CASE: OUT/CASE-exact.toml, the case in the exact friction limit.
    sed -e 's/^friction_law = "tanh"$/friction_law = "coulomb"/' \
        -e '/^slip_scale_m_per_s = /d' -e '/^slip_scale_relative = /d' -e '/^method = /d' \
        "configs/study/$1.toml" > "$OUT/$1-exact.toml"
    grep -q '^friction_law = "coulomb"$' "$OUT/$1-exact.toml"
}

echo "== build"
timed build env CARGO_TARGET_DIR="$TARGET" cargo build --release -p rubsim
RUBSIM="$TARGET/release/rubsim"

# Cases whose stepped sweeps scripts/jumps_table.sh runs (at v_eps and in the exact limit).
JUMP_CASES="tb-centred tb-three-quarter tb-overhung"
# Cases swept here, in the exact limit only. Swept before the jumps table and the slowdown: the Childs & Kumar cases; after them: the
# mu map and the flexible rotor (the longest runs).
SWEEP_FIRST="tb-centred-pitch-above-bounce tb-overhung-unequal tb-centred-unequal tb-three-quarter-unequal"
SWEEP_LAST="tb-centred-mu-map flex"
SWEEP_CASES="$SWEEP_FIRST $SWEEP_LAST"

# The anemometer slowdown runs beside the sweeps (one job: SLOWDOWN_JOBS, default 1).
echo "== slowdown: the anemometer with and without rub and side load (in the background)"
timed slowdown sh -c "COPY_FIGURES=0 JOBS='${SLOWDOWN_JOBS:-1}' RUBSIM='$RUBSIM' \
    bash scripts/slowdown.sh '$OUT/slowdown' > /dev/null 2> '$OUT/slowdown.err' \
    || echo 'slowdown failed' >> '$OUT/failed.txt'" &
slowdown_pid=$!

for c in $JUMP_CASES $SWEEP_CASES; do
    exact_config "$c"
    echo "== $c: regions"
    timed "$c-regions" sh -c "'$RUBSIM' regions 'configs/study/$c.toml' -o '$OUT/$c-regions.h5' \
        > '$OUT/$c-regions.txt'"
done
for c in tb-centred tb-centred-pitch-above-bounce; do
    timed "$c-modes" sh -c "'$RUBSIM' modes 'configs/study/$c.toml' --json -o '$OUT/$c-modes.h5' \
        > '$OUT/$c-modes.json'"
done
# Each sweep's steady prediction (--json `predicted_convergence`, `predicted_jump_up`, ...)
# holds the stable steady branches and the kinds of their ends, and every speed's
# unstable-branch flag (`on_unstable_branch`). A sweep that exceeds RUN_TIMEOUT seconds
# (default 1500) is stopped and listed in OUT/failed.txt.
sweep_exact() {
    echo "== $1: stepped sweep (exact limit)"
    timed "$1-sweep" sh -c "timeout '${RUN_TIMEOUT:-1500}' '$RUBSIM' sweep '$OUT/$1-exact.toml' --json --quiet \
        --threads '$THREADS' -o '$OUT/$1-sweep.h5' > '$OUT/$1-sweep.json' 2> '$OUT/$1-sweep.err' \
        || echo '$1 sweep failed or timed out' >> '$OUT/failed.txt'"
}
for c in $SWEEP_FIRST; do sweep_exact "$c"; done

echo "== jumps: predicted against simulated"
timed jumps sh -c "THREADS='$THREADS' bash scripts/jumps_table.sh '$OUT/jumps' '$RUBSIM' > /dev/null \
    2> '$OUT/jumps.err' || echo 'jumps table failed' >> '$OUT/failed.txt'"
for c in $SWEEP_LAST; do sweep_exact "$c"; done
wait "$slowdown_pid"

end=$(date +%s)
# CPU time of this shell's finished children (the build, every rubsim run, the scripts).
cpu=$(awk -v hz="$(getconf CLK_TCK)" '{printf "%.0f", ($16 + $17) / hz}' /proc/$$/stat)
echo "total $((end - start)) $cpu" >> "$OUT/timings.txt"
echo "study.sh: total wall time $((end - start)) s, CPU time ${cpu} s (including the build)"

echo "== the page's tables"
python3 scripts/study_doc.py "$OUT" --update-doc "$UPDATE_DOC"
[ -e "$OUT/failed.txt" ] && { echo "study.sh: failed runs:" >&2; cat "$OUT/failed.txt" >&2; }
exit 0

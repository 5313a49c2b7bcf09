#!/usr/bin/env bash
# Compiled peers on black-case-a, counted with callgrind: rubsim (BDF, DP5, RODAS4),
# diffsol's BDF (scripts/peers/diffsol, its own cargo project, not a workspace member) and
# compiled LSODA (numbalsoda's C++ LSODA with a numba cfunc RHS), same equations, same
# settled start (400 time units of DP5 from the rolling orbit, the dynamics bench's), same
# tolerances. Instruction counts are of the integration only: callgrind --toggle-collect on
# the one function that integrates a job (rubsim: peer_integrate_span = one simulate call;
# diffsol: peer_integrate_span = solver creation + steps; LSODA: lsoda_wrapper) and
# --dump-after on it, so each job is one dump. "Per settled unit" = (count over 20 units −
# count over the first unit) / 19. Errors: |d − d_ref|/|d_ref| of the contact displacement
# after 20 units against scipy DOP853 at rtol 1e-13 from the same state.
#
# Usage (from anywhere; runs in the repository root):
#   scripts/peers/run_compiled_peers.sh [OUT_DIR]          (default /tmp/rubsim-compiled-peers)
# Environment:
#   CARGO_TARGET_DIR  rubsim's target dir (diffsol builds in scripts/peers/diffsol/target)
#   PEERS_VENV        venv for numbalsoda, numba, scipy (default /tmp/rubsim-peers-venv; made)
#   RTOLS             tolerance ladder (default "1e-6 1e-7 1e-8 1e-9 1e-10"; atol = rtol/100)
# Installs what is missing: valgrind and gfortran (apt; numbalsoda builds from source and
# needs a Fortran compiler), the venv. Outputs in OUT_DIR: jobs.*, results.txt, counts.txt,
# rhs.txt, summary.md.
set -euo pipefail
cd "$(dirname "$0")/../.."
OUT=${1:-/tmp/rubsim-compiled-peers}
VENV=${PEERS_VENV:-/tmp/rubsim-peers-venv}
RTOLS=${RTOLS:-"1e-6 1e-7 1e-8 1e-9 1e-10"}
TARGET=${CARGO_TARGET_DIR:-target}
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)

need_apt=()
command -v valgrind >/dev/null || need_apt+=(valgrind)
command -v gfortran >/dev/null || need_apt+=(gfortran)
if ((${#need_apt[@]})); then
  apt-get update -qq && apt-get install -y -qq "${need_apt[@]}"
fi
if [[ ! -x "$VENV/bin/python" ]]; then
  python3 -m venv "$VENV"
fi
"$VENV/bin/python" -c 'import numbalsoda, numba, scipy' 2>/dev/null ||
  "$VENV/bin/pip" install -q "numbalsoda==0.3.4" "numba==0.68.1" "scipy==1.17.1" "numpy==2.4.6"
PY="$VENV/bin/python"

echo "== machine: $(nproc) cores, $(uname -srm), $(date -u +%Y-%m-%dT%H:%MZ), commit $(git rev-parse --short HEAD)$(git diff --quiet || echo '+dirty')"
echo "== $(rustc --version); $(valgrind --version); $("$PY" -c 'import numbalsoda, numba, scipy, sys; from importlib.metadata import version; print("numbalsoda", version("numbalsoda"), "numba", numba.__version__, "scipy", scipy.__version__, "python", sys.version.split()[0])')"

cargo build --release --locked -q -p rubsim-benches --example black_case_a_work
RUBSIM="$TARGET/release/examples/black_case_a_work"
# its own target dir (not CARGO_TARGET_DIR: its own lock, its own dependency versions)
(cd scripts/peers/diffsol && env -u CARGO_TARGET_DIR cargo build --release --locked -q)
DIFFSOL=scripts/peers/diffsol/target/release/diffsol-black-case-a

"$RUBSIM" settled > "$OUT/settled.txt"
: > "$OUT/jobs.rubsim"; : > "$OUT/jobs.diffsol"; : > "$OUT/jobs.lsoda"; : > "$OUT/jobs.all"
while read -r _ regime spin state; do
  for rtol in $RTOLS; do
    atol=$("$PY" -c "print(f'{$rtol / 100:.0e}')")
    for span in 1 20; do
      echo "$regime/rubsim-bdf/$rtol/$span $spin bdf $rtol $atol $span $state" >> "$OUT/jobs.rubsim"
      echo "$regime/diffsol-bdf/$rtol/$span $spin $rtol $atol $span $state" >> "$OUT/jobs.diffsol"
      echo "$regime/lsoda/$rtol/$span $spin $rtol $atol $span $state" >> "$OUT/jobs.lsoda"
      if [[ $rtol == 1e-8 ]]; then
        for method in dp5 rodas4; do
          echo "$regime/rubsim-$method/$rtol/$span $spin $method $rtol $atol $span $state" >> "$OUT/jobs.rubsim"
        done
      fi
    done
  done
  # the same state for the RHS counts and the Jacobian check
  echo "$regime $spin $state" >> "$OUT/states.txt.new"
done < "$OUT/settled.txt"
mv "$OUT/states.txt.new" "$OUT/states.txt"
awk '{print $1, $2, $4, $5, $6, $7}' "$OUT/jobs.rubsim" >> "$OUT/jobs.all"
cat "$OUT/jobs.diffsol" "$OUT/jobs.lsoda" >> "$OUT/jobs.all"

# callgrind with one dump per job; prints `label instructions` in job order.
# --dump-after matches a prefix of the function's name, --toggle-collect a pattern.
# For Python (numbalsoda), instrumentation starts only after numba's import and JIT
# compilation (client request from a one-line C helper; fully instrumented they take tens of
# minutes), and the counters are zeroed just before each lsoda call instead of the toggle.
printf '#include <valgrind/callgrind.h>\nvoid cg_start_instrumentation(void) { CALLGRIND_START_INSTRUMENTATION; }\nvoid cg_zero_stats(void) { CALLGRIND_ZERO_STATS; }\n' > "$OUT/cgstart.c"
gcc -O2 -shared -fPIC -o "$OUT/libcgstart.so" "$OUT/cgstart.c"
count() {  # name function jobs command...
  local name=$1 fn=$2 jobs=$3; shift 3
  rm -f "$OUT/cg.$name".*
  local select=(--toggle-collect="$fn*")
  [[ $name == lsoda ]] && select=(--instr-atstart=no)
  CALLGRIND_START_LIB="$OUT/libcgstart.so" valgrind --tool=callgrind "${select[@]}" --dump-after="$fn" \
    --callgrind-out-file="$OUT/cg.$name.%p" "$@" < "$jobs" > "$OUT/results.$name" 2> "$OUT/valgrind.$name.log"
  local dumps
  dumps=$(ls "$OUT"/cg."$name".*.* | awk -F. '{print $NF, $0}' | sort -n | awk '{print $2}')
  paste -d' ' <(awk '{print $1}' "$jobs") \
    <(for f in $dumps; do awk '/^(summary|totals):/ {print $2; exit}' "$f"; done)
}
echo "== callgrind: rubsim"
count rubsim black_case_a_work::peer_integrate_span "$OUT/jobs.rubsim" "$RUBSIM" run > "$OUT/counts.txt"
echo "== callgrind: diffsol"
count diffsol diffsol_black_case_a::peer_integrate_span "$OUT/jobs.diffsol" "$DIFFSOL" run >> "$OUT/counts.txt"
echo "== callgrind: compiled LSODA"
count lsoda lsoda_wrapper "$OUT/jobs.lsoda" "$PY" scripts/peers/compiled_peers.py lsoda >> "$OUT/counts.txt"
# LSODA's RHS calls (a counting cfunc, natively: the same steps as the counted runs)
"$PY" scripts/peers/compiled_peers.py lsoda --count-rhs < "$OUT/jobs.lsoda" > "$OUT/results.lsoda-rhs"
cat "$OUT/results.rubsim" "$OUT/results.diffsol" "$OUT/results.lsoda" "$OUT/results.lsoda-rhs" > "$OUT/results.txt"

# One RHS: instructions of N = 10000 calls at the settled whirl state / N (rubsim, diffsol's
# closure body); compiled LSODA: the numba cfunc's inclusive cost per call inside lsoda_wrapper.
N=10000
read -r _ spin state < <(head -1 "$OUT/states.txt")
: > "$OUT/rhs.txt"
for code in rubsim diffsol; do
  bin=$RUBSIM; [[ $code == diffsol ]] && bin=$DIFFSOL
  valgrind --tool=callgrind --toggle-collect='*peer_rhs_loop*' --callgrind-out-file="$OUT/cg-rhs.$code" \
    "$bin" rhs "$N" "$spin" "$state" > /dev/null 2>> "$OUT/valgrind.rhs.log"
  echo "$code $(awk '/^(summary|totals):/ {print $2 / '"$N"'; exit}' "$OUT/cg-rhs.$code")" >> "$OUT/rhs.txt"
done
"$DIFFSOL" check "$spin" "$state" | sed 's/^/diffsol whirl /' >> "$OUT/rhs.txt"

echo "== tables"
"$PY" scripts/peers/compiled_peers.py table "$OUT/results.txt" "$OUT/counts.txt" "$OUT/jobs.all" \
  "$OUT/rhs.txt" | tee "$OUT/summary.md"

#!/usr/bin/env bash
# What the progress bar of `rubsim simulate` costs, in instructions (callgrind): the
# same 60 s run of black-case-a (its [simulate] shortened to 60 s, analysed over 30 s)
# with the bar drawn (stderr a terminal, through `script`) and with `--quiet`, and the
# bar's own share of the drawn run (inclusive cost of `Bar as RunProgress`, drawing
# included) from callgrind_annotate. Needs valgrind; uses target/debug/rubsim (built if
# missing). Usage: bash scripts/simulate-progress-cost.sh
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${RUBSIM_BIN:-target/debug/rubsim}"
[ -x "$bin" ] || cargo build -p rubsim
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
[ -n "${KEEP:-}" ] && trap - EXIT && echo "work: $work"
sed -e 's/^duration_s = 600.0/duration_s = 60.0/' -e 's/^analysis_window_s = 240.0/analysis_window_s = 30.0/' \
    configs/black-case-a.toml > "$work/case.toml"
run() { # $1: label, $2...: extra arguments
    local label="$1"; shift
    script -qec "valgrind --tool=callgrind --callgrind-out-file=$work/$label.out $bin simulate $work/case.toml \
        -o $work/$label.h5 --no-figure --force $*" /dev/null > "$work/$label.log" 2>&1
    callgrind_annotate "$work/$label.out" 2>/dev/null | awk '/PROGRAM TOTALS/ {gsub(",", "", $1); print $1}'
}
drawn=$(run drawn)
quiet=$(run quiet --quiet)
bar=$(callgrind_annotate --inclusive=yes "$work/drawn.out" 2>/dev/null \
    | awk '/RunProgress for rubsim::simulate::Bar>::sample|Bar as rubsim::simulate::RunProgress>::sample/ {gsub(",", "", $1); print $1; exit}')
echo "instructions, bar drawn:        $drawn"
echo "instructions, --quiet:          $quiet"
echo "Bar::sample inclusive (drawn):  ${bar:-not found}"
awk -v d="$drawn" -v q="$quiet" -v b="${bar:-0}" 'BEGIN {
    printf "drawn / quiet - 1:              %.4f %%\n", 100 * (d / q - 1);
    printf "bar share of the drawn run:     %.4f %%\n", 100 * b / d }'

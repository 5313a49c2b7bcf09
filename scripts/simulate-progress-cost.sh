#!/usr/bin/env bash
# What the progress bar of `rubsim simulate` costs, in instructions (callgrind): the
# same 60 s run of black-case-a (its [simulate] shortened to 60 s, analysed over 30 s)
# with the bar drawn (stderr a terminal, through `script`) and with `--quiet`, and the
# bar's own share of the drawn run (inclusive cost of `Bar as RunProgress`, drawing
# included) from callgrind_annotate. Needs valgrind; uses target/debug/rubsim (built if
# missing; RUBSIM_BIN=target/release/rubsim for the release build).
#
# Valgrind runs the program some 50 times slower than natively, and indicatif rate-limits
# its drawing in wall time (at most 20 draws a second), so under callgrind nearly every
# update of the bar (at most a thousand per run) is drawn, as no native run of the same
# length would: the counts are an upper bound of the bar's cost. `draws` reports how
# many there were. DURATION_S sets the simulated time (default 60; the case's own 600
# is the reference run). Usage: [DURATION_S=600] bash scripts/simulate-progress-cost.sh
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${RUBSIM_BIN:-target/debug/rubsim}"
[ -x "$bin" ] || cargo build -p rubsim
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
[ -n "${KEEP:-}" ] && trap - EXIT && echo "work: $work"
duration="${DURATION_S:-60}"
window=$(awk -v d="$duration" 'BEGIN { w = d / 2; if (w > 240) w = 240; print w }')
sed -e "s/^duration_s = 600.0/duration_s = $duration.0/" -e "s/^analysis_window_s = 240.0/analysis_window_s = $window/" \
    configs/black-case-a.toml > "$work/case.toml"
run() { # $1: label, $2...: extra arguments
    local label="$1"; shift
    script -qec "valgrind --tool=callgrind --callgrind-out-file=$work/$label.out $bin simulate $work/case.toml \
        -o $work/$label.h5 --no-figure --force $*" /dev/null > "$work/$label.log" 2>&1
    callgrind_annotate "$work/$label.out" 2>/dev/null | awk '/PROGRAM TOTALS/ {gsub(",", "", $1); print $1}'
}
drawn=$(run drawn)
quiet=$(run quiet --quiet)
# The first line of each function in the inclusive listing (awk reads to the end, so
# the pipe never breaks under pipefail).
inclusive() {
    callgrind_annotate --inclusive=yes "$work/drawn.out" 2>/dev/null \
        | awk -v pat="$1" '$0 ~ pat && !done {gsub(",", "", $1); print $1; done = 1}'
}
bar=$(inclusive 'Bar as rubsim::simulate::RunProgress>::sample')
# Calls of a function, summed over its call sites ("=> name (Nx)" lines).
calls() {
    callgrind_annotate --inclusive=yes --tree=caller "$work/drawn.out" 2>/dev/null \
        | awk -v pat="=> .*$1 \\(" '$0 ~ pat { gsub(",", ""); n = $0; sub(/.*\(/, "", n); sub(/x\).*/, "", n); s += n }
                                    END { print s + 0 }'
}
draws=$(calls 'indicatif::draw_target::Drawable::draw')
updates=$(calls 'indicatif::state::BarState::draw')
echo "simulated time:                 $duration s"
echo "instructions, bar drawn:        $drawn"
echo "instructions, --quiet:          $quiet"
echo "Bar::sample inclusive (drawn):  ${bar:-not found}"
echo "bar updates, terminal draws:    $updates, $draws"
awk -v d="$drawn" -v q="$quiet" -v b="${bar:-0}" 'BEGIN {
    printf "drawn / quiet - 1:              %.4f %%\n", 100 * (d / q - 1);
    printf "bar share of the drawn run:     %.4f %%\n", 100 * b / d }'

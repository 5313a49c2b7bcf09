#!/usr/bin/env bash
# Predicted jumps (steady branches: exact friction limit and configured v_eps) against
# simulated jumps (stepped sweep with the default start imperfection, run-up, coast-down)
# for black-case-a, tb-centred, tb-three-quarter and tb-overhung: the table of
# docs/jumps.md.
#
#   bash scripts/jumps_table.sh OUT [rubsim binary]     # OUT/jumps.md, OUT/*.json, OUT/*.h5
#
# Per case, three `rubsim sweep --json` runs on 2 threads: the stepped sweep of
# configs/study/<case>.toml (its JSON also holds the steady prediction's verdicts at the
# configured v_eps, v_eps/10 and the exact limit), then the run-up and the coast-down
# configs (configs/study/<case>-runup.toml, -coastdown.toml; tb-runup.toml and
# tb-coastdown.toml for tb-centred), each with --stepped of the stepped map (which also
# checks that the transients use the stepped sweep's v_eps). scripts/jumps_table.py makes
# the table from the JSON files. The wall time of each run goes to OUT/timings.txt.
# With EXACT=1 (the default) each stepped sweep, run-up and coast-down is also run in the
# exact friction limit (OUT/<case>-coulomb.*, <case>-runup-coulomb.*,
# <case>-coastdown-coulomb.*, see below).
# Environment: THREADS (default 2), CASES (default the four above), EXACT (default 1).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="${1:?usage: jumps_table.sh OUT [rubsim]}"
RUBSIM="${2:-$ROOT/target/release/rubsim}"
THREADS="${THREADS:-2}"
CASES="${CASES:-black-case-a tb-centred tb-three-quarter tb-overhung}"
mkdir -p "$OUT"

timed() {
    # timed NAME CMD...: runs CMD, appends "NAME wall_s cpu_s" to OUT/timings.txt.
    local name="$1"
    shift
    local t0 c0 t1 c1
    t0=$(date +%s.%N)
    c0=$(awk '{print $14 + $15 + $16 + $17}' /proc/$$/stat)
    "$@"
    t1=$(date +%s.%N)
    c1=$(awk '{print $14 + $15 + $16 + $17}' /proc/$$/stat)
    awk -v n="$name" -v a="$t0" -v b="$t1" -v c="$c0" -v d="$c1" -v hz="$(getconf CLK_TCK)" \
        'BEGIN { printf "%s %.1f %.1f\n", n, b - a, (d - c) / hz }' >> "$OUT/timings.txt"
}

for c in $CASES; do
    case "$c" in
        tb-centred) up=configs/study/tb-runup.toml; down=configs/study/tb-coastdown.toml ;;
        *) up=configs/study/$c-runup.toml; down=configs/study/$c-coastdown.toml ;;
    esac
    echo "== $c: stepped sweep" >&2
    timed "$c-stepped" sh -c "'$RUBSIM' sweep '$ROOT/configs/study/$c.toml' --json --quiet --force \
        --threads '$THREADS' -o '$OUT/$c-stepped.h5' > '$OUT/$c-stepped.json'"
    # The same stepped sweep in the exact friction limit (friction_law = "coulomb", no v_eps,
    # the event-driven stick-slip integrator chosen automatically): the like-for-like
    # simulation of the exact-limit prediction; then the run-up and coast-down in the same
    # limit (a free spin takes "coulomb"), beside the exact stepped map.
    if [ "${EXACT:-1}" = 1 ]; then
        for pair in "$c:configs/study/$c.toml" "$c-runup:$up" "$c-coastdown:$down"; do
            name="${pair%%:*}"
            src="${pair#*:}"
            sed -e 's/^friction_law = "tanh"$/friction_law = "coulomb"/' \
                -e '/^slip_scale_m_per_s = /d' -e '/^slip_scale_relative = /d' -e '/^method = /d' \
                "$ROOT/$src" > "$OUT/$name-coulomb.toml"
            grep -q '^friction_law = "coulomb"$' "$OUT/$name-coulomb.toml"
        done
        echo "== $c: stepped sweep, exact friction limit" >&2
        timed "$c-coulomb" sh -c "'$RUBSIM' sweep '$OUT/$c-coulomb.toml' --json --quiet --force \
            --threads '$THREADS' -o '$OUT/$c-coulomb.h5' > '$OUT/$c-coulomb.json'"
        echo "== $c: run-up and coast-down, exact friction limit" >&2
        timed "$c-runup-coulomb" sh -c "'$RUBSIM' sweep '$OUT/$c-runup-coulomb.toml' --json --quiet \
            --force --threads '$THREADS' --stepped '$OUT/$c-coulomb.h5' -o '$OUT/$c-runup-coulomb.h5' \
            > '$OUT/$c-runup-coulomb.json'"
        timed "$c-coastdown-coulomb" sh -c "'$RUBSIM' sweep '$OUT/$c-coastdown-coulomb.toml' --json \
            --quiet --force --threads '$THREADS' --stepped '$OUT/$c-coulomb.h5' \
            -o '$OUT/$c-coastdown-coulomb.h5' > '$OUT/$c-coastdown-coulomb.json'"
    fi
    echo "== $c: run-up" >&2
    timed "$c-runup" sh -c "'$RUBSIM' sweep '$ROOT/$up' --json --quiet --force --threads '$THREADS' \
        --stepped '$OUT/$c-stepped.h5' -o '$OUT/$c-runup.h5' > '$OUT/$c-runup.json'"
    echo "== $c: coast-down" >&2
    timed "$c-coastdown" sh -c "'$RUBSIM' sweep '$ROOT/$down' --json --quiet --force \
        --threads '$THREADS' --stepped '$OUT/$c-stepped.h5' -o '$OUT/$c-coastdown.h5' \
        > '$OUT/$c-coastdown.json'"
done
# shellcheck disable=SC2086
python3 "$ROOT/scripts/jumps_table.py" "$OUT" $CASES > "$OUT/jumps.md"
cat "$OUT/jumps.md"

#!/usr/bin/env bash
# Map-file I/O before and after the append-only map: the total time
# and final size of persisting N synthetic sweeps one by one, with
# benches/benches/map_io.rs run on this tree (`append`, today's `rubsim sweep`) and on
# the old main b28850f (`rewrite`: the whole map written after every sweep, what
# `rubsim sweep` did there). Prints markdown table rows (docs/validation.md).
#
# Usage: scripts/map-io-bench.sh "append:2000 rewrite:100 old:100 old:200"
#   append:N   this tree, MapAppender          rewrite:N  this tree, write_map per sweep
#   old:N      b28850f, write_map per sweep (its file layout)
# Environment: PROFILE (cargo profile, default dev: the time is libhdf5's and the
# disk's, see docs/validation.md), FOLDER (where the maps are written, default the
# system temp folder), OLD_REV (default b28850f).
set -euo pipefail
root=$(git -C "$(dirname "$0")" rev-parse --show-toplevel)
profile=${PROFILE:-dev}
folder=${FOLDER:-${TMPDIR:-/tmp}}
old_rev=${OLD_REV:-b28850f}
runs=${1:-"append:2000 rewrite:100 old:100"}
old_tree=""
cleanup() { if [ -n "$old_tree" ]; then rm -rf "$old_tree"; fi; }
trap cleanup EXIT

bench() { # manifest mode n
    cargo bench --quiet --profile "$profile" --manifest-path "$1" -p rubsim-benches \
        --bench map_io -- "$2" "$3" "$folder" 2>/dev/null | grep '^|'
}

echo "| run | sweeps | total time (s) | file (MB) | per sweep (ms) |"
echo "|---|---|---|---|---|"
for run in $runs; do
    mode=${run%%:*}
    n=${run##*:}
    case $mode in
    append | rewrite) bench "$root/Cargo.toml" "$mode" "$n" ;;
    old)
        if [ -z "$old_tree" ]; then
            old_tree=$(mktemp -d)
            git -C "$root" archive "$old_rev" | tar -x -C "$old_tree"
            # The bench without its append mode (MapAppender does not exist there).
            python3 - "$root/benches/benches/map_io.rs" "$old_tree/benches/benches/map_io.rs" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
text = re.sub(r"/// Each sweep appended\.\nfn append.*?\n}\n", "", text, flags=re.S)
text = text.replace('        "append" => append(&path, n),\n', "")
open(sys.argv[2], "w").write(text)
PY
            sed -i 's/^num-complex.workspace = true$/num-complex.workspace = true\nrub-io.workspace = true/' \
                "$old_tree/benches/Cargo.toml"
            printf '\n[[bench]]\nname = "map_io"\nharness = false\n' >>"$old_tree/benches/Cargo.toml"
        fi
        # Same target folder as this tree: the registry dependencies are reused (the
        # old tree's bench binary then replaces this tree's; cargo rebuilds it when needed).
        CARGO_TARGET_DIR="$root/target" bench "$old_tree/Cargo.toml" rewrite "$n" |
            sed "s/^| rewrite |/| old rewrite ($old_rev) |/"
        ;;
    *) echo "unknown run $run" >&2; exit 2 ;;
    esac
done

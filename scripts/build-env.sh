# Sourced by scripts/test.sh, scripts/test-slow.sh and scripts/python-test.sh: the build
# settings every phase of the test command shares, so that each phase reuses what the one
# before it compiled (docs/validation.md, "Duration of the test command").
#
# Clippy runs inside the test build. Clippy's driver compiles the workspace's own crates
# (RUSTC_WORKSPACE_WRAPPER, the variable `cargo clippy` sets): it runs rustc's and clippy's
# lints and then generates code as rustc does. CLIPPY_ARGS carries `-D warnings` in the form
# `cargo clippy -- -D warnings` passes it. One compilation of the dependencies serves the
# lints and the tests (`cargo clippy` would check every dependency a second time, without
# code, and cargo keeps check and build artefacts apart). The wrapper is part of cargo's
# hash of a workspace crate, so these artefacts sit beside those of a plain `cargo test`
# in target/ and neither build replaces the other's. The registry's crates are compiled
# by plain rustc either way and shared by both.
#
# Without clippy-driver (`rustup component add clippy`) `require_clippy` stops with the
# command to run; scripts/test-slow.sh and scripts/python-test.sh run alone without it and
# build without the lints.
# No incremental compilation: a clean clone's build has nothing to reuse, and writing the
# incremental caches costs time (docs/validation.md). CARGO_INCREMENTAL is part of the
# workspace crates' hash too, so every phase sets the same.
export CARGO_INCREMENTAL="${CARGO_INCREMENTAL:-0}"
if [ -z "${RUSTC_WORKSPACE_WRAPPER:-}" ] && command -v clippy-driver >/dev/null 2>&1; then
    RUSTC_WORKSPACE_WRAPPER="$(command -v clippy-driver)"
    export RUSTC_WORKSPACE_WRAPPER
    export CLIPPY_ARGS="-D__CLIPPY_HACKERY__warnings__CLIPPY_HACKERY__"
fi

require_clippy() {
    case "${RUSTC_WORKSPACE_WRAPPER:-}" in
        *clippy-driver*) ;;
        *)
            printf 'test.sh: clippy-driver not found (install it: rustup component add clippy)\n' >&2
            exit 1
            ;;
    esac
}

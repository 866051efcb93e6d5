#!/usr/bin/env bash
# Behaviour guard for refactors: run the same matrix of commands with the simulator built from
# BASE (a git revision, default HEAD) and from the working tree, and compare every output
# byte for byte (stdout, the CSV files, the exit code; stderr only where it carries no wall
# time). Exits 0 if all are identical, 1 with the list of differing files otherwise.
#
#   tools/compare-outputs.sh [BASE]        # e.g. tools/compare-outputs.sh main
#
# The matrix: `run` on every built-in scenario x every controller of its plant x sensor
# (ideal, encoder) x number format (f32, fixed), with --json and --csv; `design lqr` on both
# plants; a seeded `robust` sweep per plant. The outputs are the project's own, so this guards
# a refactor against any change, not a result against a paper (the tests do that).
set -euo pipefail
cd "$(dirname "$0")/.."
base=${1:-HEAD}
root=$PWD
work=$(mktemp -d "${TMPDIR:-/tmp}/twinrotor-compare.XXXXXX")
cleanup() {
    git -C "$root" worktree remove --force "$work/base-src" >/dev/null 2>&1 || true
    rm -rf "$work"
}
trap cleanup EXIT

git worktree add --quiet --detach "$work/base-src" "$base"
echo "building $base ..." >&2
CARGO_TARGET_DIR="$root/target/compare-base" cargo build --quiet --release \
    --manifest-path "$work/base-src/Cargo.toml" -p twinrotor-sim
echo "building the working tree ..." >&2
cargo build --quiet --release -p twinrotor-sim
base_bin="$root/target/compare-base/release/twinrotor-sim"
this_bin="$root/target/release/twinrotor-sim"

# record BIN DIR: every command of the matrix, its stdout, files and exit code into DIR.
record() {
    local bin=$1 out=$2
    mkdir -p "$out"
    # Run from inside DIR so relative output paths land there.
    (
        cd "$out"
        one() { # NAME ARGS...: stdout to NAME.out, exit code to NAME.rc
            local name=$1
            shift
            set +e
            "$bin" "$@" >"$name.out" 2>"$name.err"
            echo $? >"$name.rc"
            set -e
        }
        "$bin" scenarios >scenarios.out
        while read -r scenario plant _; do
            case $plant in
                trms) controllers="fuzzy lqr" ;;
                tras) controllers="dilqr ccpid" ;;
                *) continue ;;
            esac
            for controller in $controllers; do
                for sensor in ideal encoder; do
                    for arith in f32 fixed; do
                        name="run-$scenario-$controller-$sensor-$arith"
                        one "$name" run --scenario "$scenario" --controller "$controller" \
                            --sensor "$sensor" --arith "$arith" --json --csv "$name.csv"
                        # The encoder path prints its wall time on stderr: not compared.
                        if [ "$sensor" = encoder ]; then rm -f "$name.err"; fi
                    done
                done
            done
        done <scenarios.out
        one design-trms design lqr --json
        one design-tras design lqr --plant tras --plane both --json
        one robust-trms robust --plant trms --controller lqr --samples 16 --seed 1 --json
        one robust-tras robust --plant tras --controller ccpid --samples 16 --seed 1 --json
        rm -f robust-*.err
    )
}

record "$base_bin" "$work/base"
record "$this_bin" "$work/this"
ran=$(grep -l '^0$' "$work/this"/*.rc | wc -l)
if [ "$ran" -lt 80 ]; then  # 92 of 108 on 2026-12-23 (open-loop scenarios refuse a controller)
    echo "only $ran commands succeeded with the working tree: the matrix did not run" >&2
    exit 1
fi
if diff -r -q "$work/base" "$work/this" >"$work/diff.txt"; then
    echo "identical: $(find "$work/this" -type f | wc -l) files of $base and the working tree ($ran commands that succeeded, the rest fail alike)"
else
    echo "outputs differ between $base and the working tree:"
    cat "$work/diff.txt"
    exit 1
fi

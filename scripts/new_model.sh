#!/usr/bin/env bash
# What a user who brings their own model does, end to end, timed: `rhcd new
# model NAME` writes a crate, which is built (rhcd and all its dependencies,
# the first time), simulated on its NAME.toml, edited (one number of the
# model: the wheelbase's default), rebuilt and simulated again. It prints the
# two build times; the rebuild after an edit is meant to take seconds (30 s
# at most on a busy 2-core machine).
#
#   scripts/new_model.sh [--dir DIR] [--target-dir DIR] [--name NAME]
#
# --dir: where the crate is written (default: a new temporary directory,
# removed at the end). --target-dir: the crate's CARGO_TARGET_DIR (default:
# its own target/, as a user has; a warm one makes the first build a
# rebuild). rhcd itself is built with this shell's cargo settings.
#
# Not part of `cargo test`: the first build alone takes many minutes. The
# tests check the files `rhcd new model` writes and run its config on
# examples/kinematic_car.rs, the same source (tests/it/new_model.rs).
set -euo pipefail
cd "$(dirname "$0")/.."
usage="usage: scripts/new_model.sh [--dir DIR] [--target-dir DIR] [--name NAME]"
dir="" target="" name=my_car
while [ $# -gt 0 ]; do
  case $1 in
    --dir) dir=${2:?--dir needs a directory}; shift ;;
    --target-dir) target=${2:?--target-dir needs a directory}; shift ;;
    --name) name=${2:?--name needs a name}; shift ;;
    *) echo "$usage" >&2; exit 2 ;;
  esac
  shift
done
if [ -z "$dir" ]; then
  dir=$(mktemp -d)
  trap 'rm -rf "$dir"' EXIT
fi
mkdir -p "$dir"

cargo build --release --bin rhcd
rhcd="${CARGO_TARGET_DIR:-target}/release/rhcd"
"$rhcd" new model "$name" --dir "$dir"
cd "$dir/$name"

# The crate's own profile and target directory, not this shell's overrides.
unset CARGO_PROFILE_RELEASE_LTO CARGO_PROFILE_RELEASE_CODEGEN_UNITS \
  CARGO_PROFILE_RELEASE_INCREMENTAL
export CARGO_TARGET_DIR="${target:-$PWD/target}"

build() { # prints the seconds `cargo build --release` took
  local start end
  start=$(date +%s.%N)
  cargo build --release >&2
  end=$(date +%s.%N)
  awk -v a="$start" -v b="$end" 'BEGIN { printf "%.1f\n", b - a }'
}
simulate() {
  cargo run --release --quiet -- simulate --config "$name.toml" |
    grep -E '^(closed-loop cost|final state|deadline misses)'
}

echo "== build (in a cold target directory it compiles rhcd and all its dependencies too), $(date -u +%T) UTC, load $(cut -d' ' -f1-3 /proc/loadavg)"
first=$(build)
simulate

grep -q 'default: 2.5,' src/main.rs || { echo "the wheelbase's default is not 2.5 in src/main.rs" >&2; exit 1; }
sed -i '0,/default: 2.5,/s//default: 2.6,/' src/main.rs
echo "== rebuild after one edit (wheelbase 2.5 -> 2.6 m), $(date -u +%T) UTC, load $(cut -d' ' -f1-3 /proc/loadavg)"
rebuild=$(build)
simulate

echo "build: ${first} s; rebuild after an edit: ${rebuild} s (target 30 s)"

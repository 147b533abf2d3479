#!/usr/bin/env bash
# Configures and builds sngnn2d in build/ (or $SNGNN2D_BUILD_DIR), always with the same
# configuration, so that scripts/demo.sh and scripts/test.sh share one tree and one build:
# Release, warnings as errors (SNGNN2D_WERROR=ON, as CI). Arguments that start with '-' go to the
# configure step and override those defaults (e.g. -DSNGNN2D_NATIVE=ON, -DSNGNN2D_WERROR=OFF); the
# others are the targets to build (default: all).
#   scripts/build.sh                                  everything, tests included
#   scripts/build.sh sngnn2d sngnn2d_node             only these targets (and what they need)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${SNGNN2D_BUILD_DIR:-$root/build}"
configure=() targets=()
for a in "$@"; do
  case "$a" in
    -*) configure+=("$a") ;;
    *) targets+=(--target "$a") ;;
  esac
done
mkdir -p "$build"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DSNGNN2D_WERROR=ON "${configure[@]}" \
  > "$build/configure.log" 2>&1 || { cat "$build/configure.log"; exit 1; }
cmake --build "$build" -j"${SNGNN2D_JOBS:-2}" "${targets[@]}"

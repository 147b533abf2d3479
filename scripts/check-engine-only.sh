#!/usr/bin/env bash
# The README's engine-only configuration (for embedding: Eigen only, no OpenCV, no Fast DDS):
# configures it in ${SNGNN2D_ENGINE_BUILD_DIR:-build-engine}, builds it with warnings as errors and
# runs the tests it has (the engine's units and the fuzz corpus replays). A part that silently
# depends on another one breaks this build, so CI (.ci/run) runs it after the suite.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${SNGNN2D_ENGINE_BUILD_DIR:-$root/build-engine}"
bash "$root/scripts/install-deps.sh"
mkdir -p "$build"
start=$(date +%s)
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DSNGNN2D_WERROR=ON \
      -DSNGNN2D_BUILD_ADAPTERS=OFF -DSNGNN2D_BUILD_TRAINING=OFF -DSNGNN2D_BUILD_COMPONENT=OFF \
      > "$build/configure.log" 2>&1 || { cat "$build/configure.log"; exit 1; }
# The dependent options must have followed: nothing above the engine is configured.
for part in ADAPTERS TRAINING SIM TOOLS COMPONENT EXAMPLES; do
  if grep -q "^SNGNN2D_BUILD_${part}:BOOL=ON" "$build/CMakeCache.txt" ||
     [ -d "$build/$(echo "$part" | tr '[:upper:]' '[:lower:]')/CMakeFiles" ]; then
    echo "check-engine-only: part $part is still configured in the engine-only build" >&2
    exit 1
  fi
done
cmake --build "$build" -j"${SNGNN2D_JOBS:-2}"
(cd "$build" && ctest --output-on-failure -j"${SNGNN2D_JOBS:-2}" --timeout 600)
echo "check-engine-only: passed in $(( $(date +%s) - start )) s"

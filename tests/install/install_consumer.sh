#!/usr/bin/env bash
# ctest install_consumer (CMakeLists.txt here): installs the build tree <build> to a temporary
# prefix outside it, builds examples/find_package_consumer against that prefix and runs it.
#   install_consumer.sh <build dir> <source dir> <c++ compiler> <component built: 0|1> [<launcher>]
# Fails (non-zero) at the first step that fails, saying which.
set -euo pipefail
build="$1" src="$2" cxx="$3" component="$4" launcher="${5:-}"
work="$(mktemp -d "${TMPDIR:-/tmp}/sngnn2d-install.XXXXXX")"
trap 'rm -rf "$work"' EXIT
prefix="$work/prefix"
fail() { echo "install_consumer: FAILED: $*" >&2; exit 1; }
step() { echo "== $*"; }

step "cmake --install $build --prefix $prefix"
cmake --install "$build" --prefix "$prefix" > "$work/install.log" 2>&1 || {
  cat "$work/install.log"; fail "cmake --install"; }

expect=(include/sngnn2d/engine.hpp include/sngnn2d/base/rng.hpp share/sngnn2d/models/sngnn2d.model
        share/sngnn2d/models/MODEL_CARD.md)
if [ "$component" = 1 ]; then
  expect+=(bin/sngnn2d_node share/sngnn2d/qos/sngnn2d_qos.xml
           include/sngnn2d/component/component.hpp include/sngnn2d/idl/sngnn2d_msgs/sngnn2d_msgs.h)
fi
for f in "${expect[@]}"; do [ -f "$prefix/$f" ] || fail "not installed: $f"; done
config=$(find "$prefix" -name sngnn2dConfig.cmake | head -n 1)
[ -n "$config" ] || fail "no sngnn2dConfig.cmake under $prefix"
[ -f "$(dirname "$config")/sngnn2dConfigVersion.cmake" ] || fail "no sngnn2dConfigVersion.cmake"
echo "installed: ${#expect[@]} checked files, $(find "$prefix" -type f | wc -l) in all"

step "configure examples/find_package_consumer with -DCMAKE_PREFIX_PATH=$prefix"
args=(-S "$src/examples/find_package_consumer" -B "$work/consumer" -DCMAKE_BUILD_TYPE=Release
      -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_CXX_COMPILER="$cxx")
[ -n "$launcher" ] && args+=(-DCMAKE_CXX_COMPILER_LAUNCHER="$launcher")
cmake "${args[@]}" > "$work/configure.log" 2>&1 || { cat "$work/configure.log"; fail "configure"; }
grep -q "sngnn2d .* from $prefix/" "$work/configure.log" || {
  cat "$work/configure.log"; fail "sngnn2d was not found in $prefix"; }
grep "sngnn2d .* from" "$work/configure.log"

step "build the consumer"
cmake --build "$work/consumer" -j2 > "$work/build.log" 2>&1 || { cat "$work/build.log"; fail "build"; }

step "run the consumer"
"$work/consumer/consumer" > "$work/run.log" 2>&1 || { cat "$work/run.log"; fail "consumer exited $?"; }
cat "$work/run.log"
# The sanity line, checked here too: cost next to the person (left) above its mirror (right).
line=$(grep '^sanity: cost left ' "$work/run.log") || fail "no sanity line in the consumer's output"
awk '{ if (!($4 > $6)) exit 1 }' <<< "$line" || fail "cost left is not above cost right: $line"
rows=$(grep -c '^|.*|$' "$work/run.log")
[ "$rows" -ge 10 ] || fail "the map has $rows rows"

if [ "$component" = 1 ]; then
  [ -x "$work/consumer/component_consumer" ] || fail "sngnn2d::component was not found"
  step "run the component consumer"
  "$work/consumer/component_consumer" || fail "component_consumer"
  # The installed node finds the installed QoS file relative to itself: the prefix is not the
  # one the build was configured with, and no override is set.
  step "run the installed sngnn2d_node for 1 s (loopback, domain 211)"
  echo "qos: {participant: sngnn2d_participant_localhost}" > "$work/node.yaml"
  env -u SNGNN2D_QOS_FILE "$prefix/bin/sngnn2d_node" --model "$prefix/share/sngnn2d/models/sngnn2d.model" \
    --config "$work/node.yaml" --domain 211 --duration 1 > "$work/node.log" 2>&1 || {
    cat "$work/node.log"; fail "installed sngnn2d_node"; }
fi
echo "install_consumer: ok"

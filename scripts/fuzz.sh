#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz (clang; coverage, AddressSanitizer, UBSan, leak
# detection) in ${SNGNN2D_FUZZ_BUILD_DIR:-build-fuzz} and runs each for N seconds on a copy of
# its committed corpus. New inputs and crash artifacts stay in the build folder; the repository
# is never written. tests/fuzz/README.md describes the targets.
#
#   scripts/fuzz.sh [--seconds N] [--jobs J] [target...]
#
#   --seconds N   fuzzing time per target (default 60)
#   --jobs J      parallel fuzzing processes per target (libFuzzer -fork=J; default 1)
#   target        socnav1, inference, model, cdr_scene (or fuzz_<name>); default: all four
#
# Environment: SNGNN2D_FUZZ_BUILD_DIR (build folder), SNGNN2D_JOBS (build parallelism, default 2),
# SNGNN2D_FUZZ_FLAGS (extra libFuzzer flags, e.g. "-max_len=65536"), SNGNN2D_FUZZ_LIMITS=node
# (fuzz_inference with the widest limits a node configuration accepts).
# Exit status: 0 nothing found, 1 a target crashed, leaked, hung, ran out of memory or failed a
# check (artifacts listed at the end), 2 bad usage or a failed build.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"

usage() { sed -n '7,11p' "$0" | sed 's/^# \{0,1\}//'; }
seconds=60
jobs=1
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds="${2:?--seconds needs a value}"; shift 2 ;;
    --jobs) jobs="${2:?--jobs needs a value}"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    -*) echo "fuzz.sh: unknown option $1" >&2; usage >&2; exit 2 ;;
    *) targets+=("${1#fuzz_}"); shift ;;
  esac
done
all=(socnav1 inference model cdr_scene)
[ ${#targets[@]} -gt 0 ] || targets=("${all[@]}")
for t in "${targets[@]}"; do
  case " ${all[*]} " in *" $t "*) ;; *) echo "fuzz.sh: unknown target '$t' (${all[*]})" >&2; exit 2 ;; esac
done
case "$seconds$jobs" in *[!0-9]*) echo "fuzz.sh: --seconds and --jobs take integers" >&2; exit 2 ;; esac

bash "$root/scripts/install-deps.sh"

build="${SNGNN2D_FUZZ_BUILD_DIR:-$root/build-fuzz}"
case "$build" in /*) ;; *) build="$root/$build" ;; esac
mkdir -p "$build"
if [ -f "$build/CMakeCache.txt" ] && ! grep -q '^CMAKE_CXX_COMPILER:[A-Z]*=.*clang++' "$build/CMakeCache.txt"; then
  echo "fuzz.sh: $build was configured with another compiler; remove it or set SNGNN2D_FUZZ_BUILD_DIR" >&2
  exit 2
fi
# Only what the targets need: the engine, the component (and the adapters it links), the IDL types.
echo "fuzz.sh: configuring and building $build"
cmake -S "$root" -B "$build" -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSNGNN2D_BUILD_FUZZERS=ON -DSNGNN2D_BUILD_TESTS=ON \
  -DSNGNN2D_BUILD_TRAINING=OFF -DSNGNN2D_BUILD_SIM=OFF -DSNGNN2D_BUILD_TOOLS=OFF \
  -DSNGNN2D_BUILD_BENCHMARKS=OFF > "$build/configure.log" 2>&1 || {
  cat "$build/configure.log"; exit 2; }
cmake --build "$build" -j"${SNGNN2D_JOBS:-2}" --target "${targets[@]/#/fuzz_}" > "$build/build.log" 2>&1 || {
  tail -n 60 "$build/build.log"; echo "fuzz.sh: build failed (full log: $build/build.log)" >&2; exit 2; }

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0:symbolize=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"
if symbolizer="$(command -v llvm-symbolizer)"; then
  export ASAN_SYMBOLIZER_PATH="$symbolizer"
fi

found=0
summary=()
runs="$build/fuzz-runs/$(date +%Y%m%d-%H%M%S)"  # one folder per run: earlier artifacts stay
for t in "${targets[@]}"; do
  exe="$build/tests/fuzz/fuzz_$t"
  work="$runs/fuzz_$t"
  corpus="$work/corpus"          # the committed corpus, copied, plus what this run adds
  artifacts="$work/artifacts"
  log="$work/fuzz.log"
  mkdir -p "$corpus" "$artifacts"
  cp "$root/tests/fuzz/corpus/fuzz_$t"/* "$corpus/"
  seeds=$(find "$corpus" -type f | wc -l)
  flags=(-max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout=10
         -detect_leaks=1 -print_final_stats=1 -artifact_prefix="$artifacts/")
  [ -f "$root/tests/fuzz/dict/fuzz_$t.dict" ] && flags+=(-dict="$root/tests/fuzz/dict/fuzz_$t.dict")
  [ "$jobs" -gt 1 ] && flags+=(-fork="$jobs")
  # shellcheck disable=SC2206
  [ -n "${SNGNN2D_FUZZ_FLAGS:-}" ] && flags+=(${SNGNN2D_FUZZ_FLAGS})
  echo "fuzz.sh: fuzz_$t for ${seconds} s on $seeds seeds (log: $log)"
  status=0
  (cd "$work" && "$exe" "${flags[@]}" "$corpus") > "$log" 2>&1 || status=$?
  # -print_final_stats, or (fork mode, --jobs > 1) the last progress line
  execs=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' ||
          grep -o 'exec/s:\{0,1\} [0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' || true)
  cov=$(grep -o 'cov: [0-9]* ft: [0-9]*' "$log" | tail -1 || true)
  total=$(find "$corpus" -type f | wc -l)
  problems=$(find "$artifacts" -type f ! -name 'slow-unit-*' | sort)
  line="fuzz_$t: ${execs:-?} exec/s, ${cov:-cov ?}, corpus $seeds -> $total"
  if [ "$status" -ne 0 ] || [ -n "$problems" ]; then
    found=1
    line="$line, FOUND SOMETHING (exit $status)"
    echo "---- fuzz_$t: end of $log"
    grep -E 'ERROR|SUMMARY|fuzz check failed|Test unit written|==[0-9]+==' "$log" | head -n 20 || true
  fi
  summary+=("$line")
  for a in $problems; do summary+=("  artifact $a"); done
done

echo
echo "fuzz.sh: summary (new inputs are in $runs/<target>/corpus, not in the repository)"
printf '  %s\n' "${summary[@]}"
if [ "$found" -ne 0 ]; then
  cat <<EOF

Reproduce an artifact:     $build/tests/fuzz/fuzz_<target> <artifact>
Minimise it:               $build/tests/fuzz/fuzz_<target> -minimize_crash=1 -runs=100000 <artifact>
Once the bug is fixed, keep the input as a regression case (it then runs in ctest as
fuzz_replay_<target>):     cp <artifact> $root/tests/fuzz/corpus/fuzz_<target>/regress-<what>
EOF
  exit 1
fi

#!/usr/bin/env bash
# The whole test suite on a fresh Debian 12 machine: installs what is missing, builds everything
# in the tree scripts/demo.sh uses (build/, same configuration: scripts/build.sh), runs every test
# with ctest: units, DDS loopback, soak, fuzz corpora, the format check (label lint), the install
# and package checks (labels install, package). Tests that need SocNav1 look for it in
# ../shared/data/socnav1 (or $SNGNN2D_SOCNAV1_DIR) and skip with a message when it is absent.
# Arguments go to ctest, e.g. scripts/test.sh -L install, scripts/test.sh -LE 'soak|package'.
# Tests labelled `long` (the long fleet cases, docs/fleet.md) are left out unless
# SNGNN2D_TEST_LONG=1; an -L or -LE of your own replaces that exclusion (-L long: only them).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bash "$root/scripts/install-deps.sh"
export SNGNN2D_BUILD_DIR="${SNGNN2D_BUILD_DIR:-$root/build}"
bash "$root/scripts/build.sh"
# Shared-memory segments left by a crashed DDS test would confuse the next run.
if command -v fastdds >/dev/null 2>&1; then fastdds shm clean >/dev/null 2>&1 || true; fi
cd "$SNGNN2D_BUILD_DIR"
exclude=(-LE '^long$')
[ "${SNGNN2D_TEST_LONG:-0}" = 1 ] && exclude=()
for arg in "$@"; do  # a label selection of the caller's own replaces the exclusion
  case "$arg" in -L|-LE|--label-regex|--label-exclude) exclude=() ;; esac
done
ctest --output-on-failure -j"${SNGNN2D_JOBS:-2}" --timeout 900 "${exclude[@]}" "$@"

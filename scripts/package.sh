#!/usr/bin/env bash
# Builds the Debian package sngnn2d_<version>_<arch>.deb (docs/packaging.md) in its own tree,
# build-deb/ (or $SNGNN2D_PACKAGE_BUILD_DIR): Release, installed under /usr, without the tests and
# benchmarks. Prints the package's fields and where it is. Arguments go to the configure step.
#   scripts/package.sh && sudo apt-get install ./build-deb/package/sngnn2d_*.deb
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${SNGNN2D_PACKAGE_BUILD_DIR:-$root/build-deb}"
bash "$root/scripts/install-deps.sh"
mkdir -p "$build"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX=/usr \
  -DSNGNN2D_BUILD_TESTS=OFF -DSNGNN2D_BUILD_BENCHMARKS=OFF "$@" > "$build/configure.log" 2>&1 || {
  cat "$build/configure.log"; exit 1; }
cmake --build "$build" -j"${SNGNN2D_JOBS:-2}"
rm -f "$build"/package/sngnn2d_*.deb
(cd "$build" && cpack -G DEB) > "$build/cpack.log" 2>&1 || { cat "$build/cpack.log"; exit 1; }
deb=$(ls "$build"/package/sngnn2d_*.deb)
dpkg-deb -I "$deb"
echo "package: $deb"
echo "install it with: sudo apt-get install $deb    (remove: sudo apt-get remove sngnn2d)"

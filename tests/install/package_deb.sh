#!/usr/bin/env bash
# ctest package_deb (CMakeLists.txt here): `cpack -G DEB` of the build tree <build> into a
# temporary folder, then checks the package's control fields and contents with dpkg-deb.
#   package_deb.sh <build dir>
set -euo pipefail
build="$1"
work="$(mktemp -d "${TMPDIR:-/tmp}/sngnn2d-deb.XXXXXX")"
trap 'rm -rf "$work"' EXIT
fail() { echo "package_deb: FAILED: $*" >&2; exit 1; }

(cd "$build" && cpack -G DEB -B "$work" > "$work/cpack.log" 2>&1) || {
  cat "$work/cpack.log"; fail "cpack -G DEB"; }
deb=$(ls "$work"/sngnn2d_*.deb 2>/dev/null | head -n 1)
[ -n "$deb" ] || { cat "$work/cpack.log"; fail "no sngnn2d_*.deb in $work"; }
echo "== dpkg-deb -I $(basename "$deb")"
dpkg-deb -I "$deb" | tee "$work/info.txt"
field() { dpkg-deb -f "$deb" "$1"; }
[ "$(field Package)" = sngnn2d ] || fail "Package is '$(field Package)'"
version=$(sed -n 's/^CPACK_PACKAGE_VERSION:STRING=//p; s/^CMAKE_PROJECT_VERSION:STATIC=//p' \
  "$build/CMakeCache.txt" | head -n 1)
[ -z "$version" ] || [ "$(field Version)" = "$version" ] || fail "Version '$(field Version)' is not $version"
[ -n "$(field Maintainer)" ] || fail "no Maintainer"
dpkg-deb -c "$deb" > "$work/contents.txt"
echo "== dpkg-deb -c: $(wc -l < "$work/contents.txt") entries"
# Declared by hand (the config file's find_dependency), and found by dpkg-shlibdeps in the
# programs when there are programs (an engine-only build has none).
depends=$(field Depends)
needed=(libeigen3-dev)
grep -q ' ./usr/bin/.' "$work/contents.txt" && needed+=(libc6 libstdc++6)
for d in "${needed[@]}"; do
  grep -q "$d" <<< "$depends" || fail "Depends lacks $d: $depends"
done
expect=(./usr/include/sngnn2d/engine.hpp ./usr/include/sngnn2d/base/rng.hpp
        ./usr/share/sngnn2d/models/sngnn2d.model ./usr/share/sngnn2d/models/MODEL_CARD.md
        /sngnn2dConfig.cmake /sngnn2dConfigVersion.cmake /sngnn2dTargets.cmake /libsngnn2d_engine.a)
if grep -q '/usr/bin/sngnn2d_node$' "$work/contents.txt"; then
  expect+=(./usr/share/sngnn2d/qos/sngnn2d_qos.xml /libsngnn2d_component.a)
  grep -q "libfastrtps" <<< "$depends" || fail "Depends lacks libfastrtps: $depends"
fi
if grep -q '^SNGNN2D_BUILD_TOOLS:BOOL=ON' "$build/CMakeCache.txt"; then expect+=(./usr/bin/sngnn2d); fi
for f in "${expect[@]}"; do
  grep -q -- "$f\$" "$work/contents.txt" || fail "the package lacks $f"
done
grep -q ' ./usr/local/' "$work/contents.txt" && fail "the package installs into /usr/local"
echo "package_deb: ok ($(basename "$deb"), $(du -h "$deb" | cut -f1))"

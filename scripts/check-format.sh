#!/usr/bin/env bash
# The house style (.clang-format) on every tracked C++ source: lists each file that clang-format
# would change and exits 1 when there is one (ctest format_check, label lint; docs/contributing.md).
#   scripts/check-format.sh            check
#   scripts/check-format.sh --fix      reformat those files in place (clang-format -i)
# The committed fuzz corpora (tests/fuzz/corpus/) are data, not sources.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
clang_format="${CLANG_FORMAT:-clang-format}"
command -v "$clang_format" > /dev/null || { echo "check-format: $clang_format not found" >&2; exit 2; }
mapfile -t files < <(git ls-files -- '*.cpp' '*.hpp' ':!:tests/fuzz/corpus/**')
if [ "${1:-}" = "--fix" ]; then
  "$clang_format" -i "${files[@]}"
  echo "check-format: formatted ${#files[@]} files"
  exit 0
fi
existing=()
for f in "${files[@]}"; do [ -f "$f" ] && existing+=("$f"); done  # skip deletions not committed
# One clang-format process for all files; each deviation is reported as FILE:LINE:COL: error.
report=$("$clang_format" --dry-run --Werror "${existing[@]}" 2>&1) && rc=0 || rc=$?
mapfile -t bad < <(grep -oE '^[^: ]+:[0-9]+:[0-9]+: (error|warning)' <<< "$report" | cut -d: -f1 |
                   sort -u)
if [ "$rc" -ne 0 ] && [ ${#bad[@]} -eq 0 ]; then
  echo "check-format: $clang_format failed:" >&2
  echo "$report" >&2
  exit 2
fi
if [ ${#bad[@]} -gt 0 ]; then
  echo "check-format: ${#bad[@]} of ${#existing[@]} files deviate from .clang-format" \
       "(see one with: $clang_format --dry-run FILE; fix: scripts/check-format.sh --fix):"
  printf '  %s\n' "${bad[@]}"
  exit 1
fi
echo "check-format: ${#existing[@]} files follow .clang-format"

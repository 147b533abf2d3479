#!/usr/bin/env bash
# Fetches the SNGNN-2D authors' released checkpoint (gnns4hri/sngnn2d, GPL-3.0; Rodriguez-Criado,
# Bachiller, Manso) from its public repository at a fixed commit, for `sngnn2d import-authors`:
#
#   scripts/fetch-authors-sngnn2d.sh [DEST]   (default DEST: ../shared/data/authors_sngnn2d)
#
# DEST gets SNGNN2D.tch, SNGNN2D.prms and the repository's LICENSE, each checked against its
# SHA-256. The weights are GPL-3.0 and are never committed to or shipped with this project (the
# import writes a model file of your own; keep it out of the repository too). The conformance test
# (tests/tools/test_authors_import.cpp) also needs the reference maps of the authors' network,
# which are not in their repository: see FORMAT.md of the pack. Needs git and network access.
#
#   sngnn2d import-authors --checkpoint DEST/SNGNN2D.tch --params DEST/SNGNN2D.prms --out a.model
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
dest="${1:-$root/../shared/data/authors_sngnn2d}"
repo_url="${SNGNN2D_AUTHORS_REPO_URL:-https://github.com/gnns4hri/sngnn2d.git}"
commit="b930003f3cb3810e59479ffc7d4887467f7110e8"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
git -C "$tmp" init -q sngnn2d
git -C "$tmp/sngnn2d" fetch -q --depth 1 "$repo_url" "$commit"
git -C "$tmp/sngnn2d" checkout -q FETCH_HEAD
cat > "$tmp/sums" <<SUMS
23b1da2410930c680c5b50bf3b22b259f2404e88c0f3ba0576db1f80d0fbcba8  SNGNN2D.tch
f1b9cdbe20b6941d3a58d9e3a032acd7d350b49d28008fa8b49d452ab87dba9b  SNGNN2D.prms
3972dc9744f6499f0f9b2dbf76696f2ae7ad8af9b23dde66d6af86c9dfb36986  LICENSE
SUMS
(cd "$tmp/sngnn2d" && sha256sum --quiet -c "$tmp/sums") || {
  echo "fetch-authors-sngnn2d: checksums differ from commit $commit's files" >&2
  exit 1
}
mkdir -p "$dest"
cp "$tmp/sngnn2d/SNGNN2D.tch" "$tmp/sngnn2d/SNGNN2D.prms" "$tmp/sngnn2d/LICENSE" "$dest/"
echo "fetch-authors-sngnn2d: SNGNN2D.tch, SNGNN2D.prms and LICENSE (GPL-3.0) of gnns4hri/sngnn2d@${commit:0:7} in $dest"

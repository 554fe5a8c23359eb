#!/usr/bin/env bash
# Refreshes the vendored uPlot (MIT) in seated_occupant/htmlpage/vendor/ from its npm tarball, checked by sha256.
#
#   usage: tools/vendor_uplot.sh [VERSION SHA256_OF_TARBALL]
#
# For developers only (needs npm and the npm registry); installing the package never runs it. The tarball's
# sha256 is checked before anything is unpacked, and uPlot.SHA256SUMS records the three files' sums, which
# test/htmlpage/test_vendor.py recomputes. A new version also needs UPLOT_VERSION in
# seated_occupant/htmlpage/assets.py and the "HTML reports" section of docs/architecture.md.
set -euo pipefail
version=${1:-1.6.32}
want=${2:-4b8a8191e425658e3ea8c8c1314b0fc679c861ee3a1af2b20c7b16ba50b5133d}
dest=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/seated_occupant/htmlpage/vendor
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
(cd "$tmp" && npm pack --silent "uplot@$version" >/dev/null)
echo "$want  $tmp/uplot-$version.tgz" | sha256sum --check --strict -
tar -xzf "$tmp/uplot-$version.tgz" -C "$tmp"
mkdir -p "$dest"
install -m 644 "$tmp/package/dist/uPlot.iife.min.js" "$tmp/package/dist/uPlot.min.css" "$dest/"
install -m 644 "$tmp/package/LICENSE" "$dest/uPlot.LICENSE"
cd "$dest"
{ echo "# uplot $version, npm tarball sha256 $want"; sha256sum uPlot.iife.min.js uPlot.min.css uPlot.LICENSE; } \
  >uPlot.SHA256SUMS
echo "vendor_uplot: uplot $version -> $dest"

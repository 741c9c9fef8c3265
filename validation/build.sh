#!/usr/bin/env bash
# Builds the validation programs into validation/bin with g++ against Debian's
# CGAL (libcgal-dev, header-only; links gmp and mpfr) and voro++ (voro++-dev).
# Installs the packages with apt-get when they are missing, and says so.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
missing=()
for package in libcgal-dev voro++-dev libgmp-dev libmpfr-dev g++; do
    dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "ok installed" || missing+=("$package")
done
if [ ${#missing[@]} -gt 0 ]; then
    echo "validation/build.sh: installing ${missing[*]} with apt-get" >&2
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
mkdir -p "$here/bin"
flags=(-O2 -std=c++17 -DNDEBUG -DCGAL_DISABLE_ROUNDING_MATH_CHECK)
g++ "${flags[@]}" -o "$here/bin/cgal_cells" "$here/cgal_cells.cpp" -lgmp -lmpfr &
cgal=$!
g++ "${flags[@]}" -o "$here/bin/voro_cells" "$here/voro_cells.cpp" -lvoro++ &
voro=$!
g++ "${flags[@]}" -o "$here/bin/cgal_laguerre" "$here/cgal_laguerre.cpp" -lgmp -lmpfr &
laguerre=$!
wait "$cgal"
wait "$voro"
wait "$laguerre"
echo "validation/build.sh: built $here/bin/cgal_cells, $here/bin/voro_cells and $here/bin/cgal_laguerre" >&2

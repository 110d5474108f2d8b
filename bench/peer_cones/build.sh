#!/bin/sh
# Build the peer's cone calculator with apo_kb's driver (bench/peer_cones/dual.cpp).
#   needs: git, g++, Eigen 3 and Qhull (Debian: apt-get install libeigen3-dev libqhull-dev)
#   sh bench/peer_cones/build.sh [BUILD_DIR]     # default build/peer_cones; prints the binary's path
#   PEER_REPO=/path/to/a/clone sh bench/peer_cones/build.sh   # offline: a clone (or bare mirror) of it
# The peer is MIT-licensed (Jun Takamatsu); it is fetched, not shipped.
set -e
here=$(cd "$(dirname "$0")" && pwd)
out=${1:-build/peer_cones}
mkdir -p "$out"
if [ ! -d "$out/PolyhedralConvexCones" ]; then
  git clone -q "${PEER_REPO:-https://github.com/j-taka/PolyhedralConvexCones}" "$out/PolyhedralConvexCones"
fi
git -C "$out/PolyhedralConvexCones" checkout -q efe6aef
g++ -O2 -std=c++14 -I/usr/include/eigen3 -I"$out/PolyhedralConvexCones" -o "$out/pcc_dual" "$here/dual.cpp" \
  "$out/PolyhedralConvexCones/PCCCalculator.cpp" "$out/PolyhedralConvexCones/Combination.cpp" -lqhull_r
echo "$out/pcc_dual"

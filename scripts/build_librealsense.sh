#!/usr/bin/env bash
# Builds librealsense2 for the optional live capture (`ssm capture`,
# -DSSM_WITH_REALSENSE=ON). The SDK is not a Debian package; its source comes
# from the npm registry, bundled in Intel's node-librealsense package (pinned,
# checked by SHA-256; librealsense 2.13.0, Apache-2.0). Installs into
# build/deps/librealsense (or $SSM_REALSENSE_PREFIX). Idempotent.
# Then:
#   cmake -S . -B build/rs -DSSM_WITH_REALSENSE=ON -DCMAKE_PREFIX_PATH=$PWD/build/deps/librealsense
# A newer SDK installed another way works the same (CMAKE_PREFIX_PATH to it).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
prefix=${SSM_REALSENSE_PREFIX:-$root/build/deps/librealsense}
pkg=node-librealsense-0.2130.0.tgz
sha=8de11829423a124227e628d0a5efad4c9fcd5a9d58cfe22772f27aad1c880b10
jobs=${SSM_JOBS:-$(nproc)}
if [ -f "$prefix/lib/cmake/realsense2/realsense2Config.cmake" ] || [ -f "$prefix/lib64/cmake/realsense2/realsense2Config.cmake" ]; then
  echo "librealsense: already installed in $prefix"
  exit 0
fi
scripts/setup.sh realsense
command -v npm >/dev/null || scripts/setup.sh npm
src=$root/build/deps/src
mkdir -p "$src"
cd "$src"
if [ ! -f "$pkg" ] || ! echo "$sha  $pkg" | sha256sum -c --quiet 2>/dev/null; then
  echo "librealsense: fetching $pkg from the npm registry"
  rm -f "$pkg"
  npm pack --silent node-librealsense@0.2130.0 >/dev/null
fi
echo "$sha  $pkg" | sha256sum -c --quiet || { echo "librealsense: $pkg does not match its SHA-256" >&2; exit 1; }
rm -rf package && tar xzf "$pkg"
echo "librealsense: configuring (examples, tools and tests off)"
cmake -S package/librealsense -B build -DCMAKE_BUILD_TYPE=Release -DBUILD_EXAMPLES=OFF \
  -DBUILD_GRAPHICAL_EXAMPLES=OFF -DBUILD_UNIT_TESTS=OFF -DBUILD_WITH_STATIC_CRT=OFF \
  -DCMAKE_INSTALL_PREFIX="$prefix" >build.log 2>&1 || { tail -30 build.log; exit 1; }
echo "librealsense: building with $jobs jobs (some minutes)"
cmake --build build -j"$jobs" >>build.log 2>&1 || { grep -B2 -A8 "error" build.log | head -60; exit 1; }
cmake --install build >>build.log 2>&1
echo "librealsense: installed in $prefix"

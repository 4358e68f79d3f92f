#!/usr/bin/env bash
# The kernel as an integrator installs it (REQ-KER-061): a kernel-only build
# of this tree, `cmake --install` into a temporary prefix, the tree then moved
# elsewhere (the package must be relocatable), and three checks against the
# moved tree:
#   1. a C-only CMake project finds it with find_package(ssm_kernel 0.1) and
#      links ssm::kernel (static: nothing beyond libc) and ssm::kernel_shared;
#      find_package(ssm_kernel 0.2) must fail (the version check works);
#   2. a Makefile builds the same program through pkg-config;
#   3. a symbol audit of libssm_kernel.so: SONAME from the project version,
#      NEEDED only libc, every exported name ssm_* in the version node, no C++
#      symbol, no undefined symbol outside libc's memory functions.
# Usage: test_install.sh SOURCE_DIR
# Verifies: REQ-KER-061, REQ-KER-060
set -euo pipefail
src=$(cd "$1" && pwd)
work=$(mktemp -d /tmp/ssm_install_XXXXXX)
trap 'rm -rf "$work"' EXIT
fail=0
bad() { echo "FAIL: $*"; fail=1; }
echo "test_install: kernel-only build of $src"
cmake -S "$src" -B "$work/build" -DCMAKE_BUILD_TYPE=Release -DSSM_BUILD_ADAPTERS=OFF -DSSM_BUILD_TESTS=OFF \
  -DSSM_BUILD_BENCH=OFF > "$work/configure.log" || { cat "$work/configure.log"; exit 1; }
cmake --build "$work/build" -j 2 --target ssm_kernel ssm_kernel_shared > "$work/build.log" || { tail -30 "$work/build.log"; exit 1; }
cmake --install "$work/build" --prefix "$work/first" > "$work/install.log"
mv "$work/first" "$work/prefix"  # relocated: nothing may point at the first prefix
p="$work/prefix"
for f in include/ssm/ssm.h lib/libssm_kernel.a lib/libssm_kernel.so lib/libssm_kernel.so.0.1 \
         lib/cmake/ssm_kernel/ssm_kernelConfig.cmake lib/cmake/ssm_kernel/ssm_kernelConfigVersion.cmake \
         lib/pkgconfig/ssm_kernel.pc; do
  [ -e "$p/$f" ] || bad "not installed: $f"
done
if grep -rqs "$work/first" "$p"; then bad "the installed tree names its first prefix"; fi

# 1. CMake, C only.
cp -r "$src/tests/install/consumer" "$work/consumer"
if cmake -S "$work/consumer" -B "$work/cb" -DCMAKE_PREFIX_PATH="$p" > "$work/cb.log" 2>&1 &&
   cmake --build "$work/cb" > "$work/cb_build.log" 2>&1; then
  for exe in consumer_static consumer_shared; do
    out=$("$work/cb/$exe") || bad "$exe: exit $?: $out"
    echo "test_install: $exe: $out"
  done
  needed=$(readelf -d "$work/cb/consumer_static" | grep NEEDED || true)
  case "$needed" in *stdc++*|*libssm*) bad "consumer_static needs: $needed" ;; esac
  readelf -d "$work/cb/consumer_shared" | grep -q "NEEDED.*libssm_kernel.so.0.1" || bad "consumer_shared does not need libssm_kernel.so.0.1"
else
  cat "$work/cb.log" "$work/cb_build.log" | tail -30
  bad "the C-only CMake consumer does not build"
fi
sed -i 's/find_package(ssm_kernel 0.1 CONFIG REQUIRED)/find_package(ssm_kernel 0.2 CONFIG REQUIRED)/' "$work/consumer/CMakeLists.txt"
if cmake -S "$work/consumer" -B "$work/cb2" -DCMAKE_PREFIX_PATH="$p" > "$work/cb2.log" 2>&1; then
  bad "find_package(ssm_kernel 0.2) accepted version 0.1"
fi

# 2. pkg-config and make.
if PKG_CONFIG_PATH="$p/lib/pkgconfig" make -s -C "$work/consumer" consumer_pc > "$work/make.log" 2>&1; then
  out=$("$work/consumer/consumer_pc") || bad "consumer_pc: exit $?: $out"
  echo "test_install: consumer_pc: $out"
else
  cat "$work/make.log"; bad "the pkg-config consumer does not build"
fi

# 3. The shared library's symbols.
so="$p/lib/libssm_kernel.so.0.1"
readelf -d "$so" | grep -q "SONAME.*\[libssm_kernel.so.0.1\]" || bad "SONAME is not libssm_kernel.so.0.1"
needed=$(readelf -d "$so" | grep NEEDED | sed 's/.*\[\(.*\)\]/\1/' | tr '\n' ' ')
[ "$needed" = "libc.so.6 " ] || bad "libssm_kernel.so needs: $needed"
exported=$(nm -D --defined-only "$so" | awk '{print $3}')
n=0
for s in $exported; do
  case "$s" in SSM_KERNEL_0.1) ;; ssm_*) n=$((n + 1)) ;; *) bad "exported: $s" ;; esac
done
[ "$n" -ge 29 ] || bad "only $n ssm_ symbols exported"
for s in $(nm -D -u "$so" | awk '{print $2}'); do
  case "${s%%@*}" in memset|memcpy|memmove|memcmp|__cxa_finalize|__gmon_start__|_ITM_*) ;; *) bad "undefined: $s" ;; esac
done
header=$(grep '^SSM_API ' "$src/kernel/include/ssm/ssm.h" | grep -oE '\bssm_[a-z0-9_]+\(' | tr -d '(' | sort)
lib=$(nm -D --defined-only "$so" | awk '{print $3}' | grep '^ssm_' | sed 's/@.*//' | sort)
[ "$header" = "$lib" ] || bad "exported names differ from the header's SSM_API declarations: $(diff <(echo "$header") <(echo "$lib") | tr '\n' ' ')"
echo "test_install: $n C API symbols exported, NEEDED: $needed"
if [ "$fail" -ne 0 ]; then echo "test_install: FAILED"; exit 1; fi
echo "test_install: passed"

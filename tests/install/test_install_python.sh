#!/usr/bin/env bash
# The cell loader and the Python package as a C or Python user gets them: one
# `cmake --install` of the test build (every component) into a temporary
# prefix, the tree then moved (relocatable), and against the moved tree:
#   1. a C-only CMake project with find_package(ssm_kernel 0.1 COMPONENTS cell)
#      and a Makefile through pkg-config ssm_cell load a cell and step it;
#      asking for a component that does not exist fails;
#   2. a symbol audit of libssm_cell.so: SONAME, only ssm_cell_* exported and
#      exactly the header's SSM_CELL_API names, the kernel used from
#      libssm_kernel.so (no kernel code of its own);
#   3. the Python package under pytest (tests/python) in a clean interpreter
#      (Debian's python3, -s -E: no user site, no environment but the
#      package's folder) against the installed `ssm`.
# In a sanitizer build the consumers are built with the same sanitizers and
# the interpreter runs with the ASan runtime (and libstdc++) preloaded.
# Usage: test_install_python.sh BUILD_DIR SOURCE_DIR
# Verifies: REQ-CLI-012, REQ-CLI-013, REQ-CHN-013, REQ-INP-006
set -euo pipefail
build=$(cd "$1" && pwd)
src=$(cd "$2" && pwd)
work=$(mktemp -d /tmp/ssm_install_py_XXXXXX)
trap '[ -n "${SSM_KEEP:-}" ] || rm -rf "$work"' EXIT
fail=0
bad() { echo "FAIL: $*"; fail=1; }
cmake --install "$build" --prefix "$work/first" > "$work/install.log"
mv "$work/first" "$work/prefix"
p="$work/prefix"
libdir=$(sed -n 's/^CMAKE_INSTALL_LIBDIR:PATH=//p' "$build/CMakeCache.txt")
libdir=${libdir:-lib}
so="$p/$libdir/libssm_cell.so.0.1"
for f in include/ssm/cell.h include/ssm/ssm.h "$libdir/libssm_cell.so" "$libdir/libssm_cell.so.0.1" \
         "$libdir/pkgconfig/ssm_cell.pc" "$libdir/python3/dist-packages/ssm_kernel/__init__.py" bin/ssm; do
  [ -e "$p/$f" ] || [ -e "$f" ] || bad "not installed: $f"
done
if grep -rqs "$work/first" "$p"; then bad "the installed tree names its first prefix"; fi
san_flags=""
preload=""
if grep -q '^SSM_SANITIZE:BOOL=ON' "$build/CMakeCache.txt"; then
  san_flags="-fsanitize=address,undefined"
  # libstdc++ too: ASan intercepts __cxa_throw only if it is loaded at start-up.
  preload="$(gcc -print-file-name=libasan.so) $(gcc -print-file-name=libstdc++.so)"
fi

# 1. C consumers of ssm/cell.h.
mkdir -p "$work/c"
cat > "$work/c/cell_consumer.c" <<'C'
/* Loads a cell with ssm/cell.h and steps the kernel once on a person 3 m away
 * (joint values of the first frame of examples/paper/approach_a.jsonl). */
#include <stdio.h>
#include <string.h>
#include "ssm/cell.h"
static ssm_monitor mon;
static ssm_human_input human;
static int run(const ssm_cell *cell) {
    char err[SSM_CELL_ERROR_SIZE];
    if (ssm_monitor_init(&mon, ssm_cell_config(cell), NULL) != SSM_OK) { puts("monitor_init refused"); return 1; }
    if (ssm_cell_chain(cell) == NULL || ssm_monitor_set_chain(&mon, ssm_cell_chain(cell), NULL) != SSM_OK) {
        puts("no chain, or set_chain refused"); return 1;
    }
    const double q[5] = {0.5, 0.1, -1.2, -1.0, 0.0};
    ssm_joint_input joints;
    if (ssm_cell_joint_input(cell, q, 4, 0, &joints, err, sizeof err) == SSM_CELL_OK) { puts("took 4 of 5 joints"); return 1; }
    printf("refused: %s\n", err);
    if (ssm_cell_joint_input(cell, q, ssm_cell_input_joint_count(cell), 0, &joints, err, sizeof err) != SSM_CELL_OK) {
        printf("joints: %s\n", err); return 1;
    }
    ssm_human_input_init(&human);
    human.n_persons = 1;
    for (uint32_t i = 0; i < ssm_cell_human_count(cell); ++i) {
        human.persons[0].kp[i].p.x_m = 3.0;
        human.persons[0].kp[i].confidence = 1.0;
        human.persons[0].kp[i].valid = 1;
    }
    ssm_decision d;
    ssm_decision_init(&d);
    if (ssm_monitor_step_joints(&mon, &human, &joints, 0, &d) != SSM_OK) { puts("step refused"); return 1; }
    printf("%s sha256:%s %s faults %u, first human type %s\n", ssm_cell_name(cell), ssm_cell_hash(cell),
           ssm_mode_name(d.mode), (unsigned)d.faults, ssm_cell_human_name(cell, 0));
    return d.faults == 0 ? 0 : 1;
}
int main(int argc, char **argv) {
    char err[SSM_CELL_ERROR_SIZE];
    ssm_cell *cell = NULL;
    if (argc != 3) return 2;
    if (ssm_cell_load(argv[2], &cell, err, sizeof err) == SSM_CELL_OK) { puts("accepted a bad cell"); return 1; }
    printf("refused: %s\n", err);
    /* A file name that is not text is shown escaped (REQ-INP-006); a message cut to a small
       buffer ends before a whole character (here before the first byte of an e-acute). */
    if (ssm_cell_load("cell\xff.json", &cell, err, sizeof err) == SSM_CELL_OK) { puts("accepted a bad name"); return 1; }
    printf("refused: %s\n", err);
    char small[15];
    if (ssm_cell_load("/nonexistent/\xc3\xa9.json", &cell, small, sizeof small) == SSM_CELL_OK) return 1;
    printf("cut: [%s] %u\n", small, (unsigned)strlen(small));
    if (ssm_cell_load(argv[1], &cell, err, sizeof err) != SSM_CELL_OK) { printf("load: %s\n", err); return 1; }
    const int rc = run(cell);
    ssm_cell_free(cell);
    return rc;
}
C
cat > "$work/c/CMakeLists.txt" <<C
cmake_minimum_required(VERSION 3.22)
project(cell_consumer LANGUAGES C)
find_package(ssm_kernel 0.1 CONFIG REQUIRED COMPONENTS cell)
add_executable(cell_consumer cell_consumer.c)
target_compile_options(cell_consumer PRIVATE -Wall -Wextra -Werror $san_flags)
target_link_options(cell_consumer PRIVATE $san_flags)
target_link_libraries(cell_consumer PRIVATE ssm::cell)
C
echo '{"format": "ssm-cell/1", "name": 3}' > "$work/bad_cell.json"
want_hash=$("$p/bin/ssm" matrix "$src/examples/paper/scenario_a.json" 2>&1 >/dev/null | sed -n 's/.*sha256:\([0-9a-f]*\).*/\1/p')
if cmake -S "$work/c" -B "$work/cb" -DCMAKE_PREFIX_PATH="$p" > "$work/cb.log" 2>&1 && cmake --build "$work/cb" > "$work/cbb.log" 2>&1; then
  out=$("$work/cb/cell_consumer" "$src/examples/paper/scenario_a.json" "$work/bad_cell.json") || bad "cell_consumer: $out"
  echo "test_install_python: cell_consumer: $out"
  case "$out" in *"sha256:$want_hash"*) ;; *) bad "cell_consumer's hash differs from ssm's ($want_hash)" ;; esac
  case "$out" in *"bad_cell.json: /name"*) ;; *) bad "cell_consumer's refusal does not name the file and field" ;; esac
  case "$out" in *"4 joint values given"*) ;; *) bad "cell_consumer's wrong joint count is not named" ;; esac
  case "$out" in *'refused: cell\xff.json: /: (file): the file name is not text'*) ;;
    *) bad "cell_consumer: a file name that is not text is not refused escaped" ;; esac
  case "$out" in *"cut: [/nonexistent/] 13"*) ;; *) bad "cell_consumer: a cut message ends inside a character" ;; esac
else
  tail -30 "$work/cb.log" "$work/cbb.log"; bad "the find_package COMPONENTS cell consumer does not build"
fi
sed -i 's/COMPONENTS cell/COMPONENTS cell wings/' "$work/c/CMakeLists.txt"
if cmake -S "$work/c" -B "$work/cb2" -DCMAKE_PREFIX_PATH="$p" > "$work/cb2.log" 2>&1; then
  bad "find_package(ssm_kernel COMPONENTS wings) succeeded"
fi
grep -q "component wings is not installed" "$work/cb2.log" || bad "the refused component is not named: $(tail -5 "$work/cb2.log")"
if PKG_CONFIG_PATH="$p/$libdir/pkgconfig" cc -std=c11 -Wall -Werror $san_flags -o "$work/c/cell_pc" "$work/c/cell_consumer.c" \
     $(PKG_CONFIG_PATH="$p/$libdir/pkgconfig" pkg-config --cflags --libs ssm_cell) -Wl,-rpath,"$p/$libdir" 2> "$work/pc.log"; then
  "$work/c/cell_pc" "$src/examples/paper/scenario_a.json" "$work/bad_cell.json" > /dev/null || bad "cell_pc failed"
else
  cat "$work/pc.log"; bad "the pkg-config ssm_cell consumer does not build"
fi

# 2. libssm_cell.so's symbols.
readelf -d "$so" | grep -q "SONAME.*\[libssm_cell.so.0.1\]" || bad "SONAME is not libssm_cell.so.0.1"
readelf -d "$so" | grep -q "NEEDED.*\[libssm_kernel.so.0.1\]" || bad "libssm_cell.so does not use libssm_kernel.so.0.1"
for s in $(nm -D --defined-only "$so" | awk '{print $3}'); do
  case "$s" in SSM_CELL_0.1|ssm_cell_*) ;; *) bad "exported: $s" ;; esac
done
if nm "$so" | grep -E ' [tT] _?ssm_(config|monitor|chain|separation)_' > "$work/own.txt"; then
  bad "libssm_cell.so carries kernel code of its own: $(head -3 "$work/own.txt" | tr '\n' ' ')"
fi
header=$(grep '^SSM_CELL_API ' "$src/adapters/cell/include/ssm/cell.h" | grep -oE '\bssm_cell_[a-z_]+\(' | tr -d '(' | sort)
lib=$(nm -D --defined-only "$so" | awk '{print $3}' | grep '^ssm_cell_' | sed 's/@.*//' | sort)
[ "$header" = "$lib" ] || bad "exported names differ from cell.h's SSM_CELL_API declarations: $(diff <(echo "$header") <(echo "$lib") | tr '\n' ' ')"

# 3. Python.
py=/usr/bin/python3
[ -x "$py" ] || py=python3
if ! "$py" -c 'import numpy, pytest' 2> "$work/py.log"; then
  cat "$work/py.log"; bad "$py lacks numpy or pytest (scripts/setup.sh core installs python3-numpy, python3-pytest)"
else
  if ! (cd "$work" && env -i PATH=/usr/bin:/bin HOME="$work" LD_PRELOAD="$preload" \
        ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
        PYTHONPATH="$p/$libdir/python3/dist-packages" SSM_BIN="$p/bin/ssm" SSM_PREFIX="$p" SSM_SOURCE="$src" \
        "$py" -s -m pytest -q -p no:cacheprovider --rootdir "$work" "$src/tests/python/test_ssm_kernel.py" "$src/tests/python/test_naoqi_channel.py"); then
    bad "pytest of the installed ssm_kernel package"
  fi
fi
if [ "$fail" -ne 0 ]; then echo "test_install_python: FAILED"; exit 1; fi
echo "test_install_python: passed"

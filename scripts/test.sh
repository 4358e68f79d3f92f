#!/usr/bin/env bash
# The whole test suite, from a fresh Debian 12 machine: installs what it
# needs, builds with ASan+UBSan, runs every test (unit, property, corpus
# replay, audits, trace, CLI), then fuzzes each target for a bounded time with
# clang's libFuzzer and checks the proofs.
#   SSM_FUZZ_SECONDS  seconds per fuzz target (default 15; 0 skips fuzzing)
#   SSM_JOBS          build parallelism (default: nproc)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
jobs=${SSM_JOBS:-$(nproc)}
fuzz_seconds=${SSM_FUZZ_SECONDS:-15}
start=$(date +%s)
step() { echo; echo "== $* ($(( $(date +%s) - start )) s)"; }

step "set-up"
scripts/setup.sh all

# REQ-KER-074: this build's kernel is the x86-64-v3 one (4 lanes) when this
# CPU runs x86-64-v3 code; the coverage build below is the baseline (2
# lanes), so the kernel's tests run for both ISAs.
kernel_arch=x86-64-v3
for f in avx avx2 fma bmi2 movbe f16c xsave; do
  grep -qw "$f" /proc/cpuinfo || kernel_arch=""
done
step "configure and build (gcc, ASan+UBSan, kernel ISA ${kernel_arch:-baseline})"
if [ -z "$kernel_arch" ]; then
  echo "NOTE: this CPU cannot run x86-64-v3 code: the x86-64-v3 kernel is NOT tested in this run"
fi
cmake -S . -B build/test -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSSM_SANITIZE=ON -DSSM_BUILD_BENCH=ON \
  -DSSM_KERNEL_ARCH="$kernel_arch" >/dev/null
cmake --build build/test -j"$jobs"

step "ctest"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
(cd build/test && ctest --output-on-failure -j"$jobs")

step "coverage of kernel/ (gcov build, gate: 100% lines and branches)"
# The kernel's own tests and its fuzz corpora (they reach every line and
# branch; the adapter, CLI and simulation tests are slow unoptimised and the
# ASan run above has them): only those are built and run here.
kernel_tests="test_paper_tables test_config_validation test_monitor test_properties test_c_api test_alloc_trap test_fk test_channel"
kernel_fuzz="fuzz_step fuzz_config fuzz_fk fuzz_channel"
cmake -S . -B build/coverage -DCMAKE_BUILD_TYPE=Debug -DSSM_COVERAGE=ON -DSSM_BUILD_BENCH=OFF -DSSM_KERNEL_ARCH= >/dev/null
rm -f build/coverage/source_state.json build/coverage/kernel_coverage.json
coverage_state=$(python3 tools/source_state.py)
cmake --build build/coverage -j"$jobs" --target $kernel_tests $(for f in $kernel_fuzz; do echo "${f}_replay"; done)
find build/coverage -name '*.gcda' -delete
(cd build/coverage && ctest -j"$jobs" --output-on-failure \
  -R "^($(echo $kernel_tests $(for f in $kernel_fuzz; do echo "${f}_corpus"; done) | tr ' ' '|'))\$" >/dev/null)
gcovr -r . build/coverage --filter 'kernel/' --exclude-throw-branches \
  --txt build/coverage/kernel_coverage.txt --json-summary build/coverage/kernel_coverage.json \
  --fail-under-line 100 --fail-under-branch 100 --print-summary
# The source state these results belong to (ssm evidence matches it).
echo "$coverage_state" > build/coverage/source_state.json

if [ "$fuzz_seconds" -gt 0 ]; then
  step "fuzz (clang-14 libFuzzer, ASan+UBSan, ${fuzz_seconds} s per target)"
  CC=clang-14 CXX=clang++-14 cmake -S . -B build/fuzz -DSSM_FUZZ=ON -DSSM_BUILD_TESTS=OFF \
    -DSSM_BUILD_BENCH=OFF -DSSM_BUILD_ADAPTERS=ON >/dev/null
  cmake --build build/fuzz -j"$jobs" --target fuzz_all
  rm -f build/fuzz/source_state.json build/fuzz/fuzz_*.log
  fuzz_state=$(python3 tools/source_state.py)
  for t in build/fuzz/fuzz/fuzz_*; do
    [ -x "$t" ] || continue
    name=$(basename "$t")
    scratch=build/fuzz/scratch/$name
    rm -rf "$scratch" && mkdir -p "$scratch"
    # Scratch directory first: new inputs go there, never into the committed corpus.
    echo "-- $name"
    "$t" -max_total_time="$fuzz_seconds" -print_final_stats=1 "$scratch" "fuzz/corpus/$name" \
      2>build/fuzz/$name.log || {
        # The report's head (the stack) and its tail (the input in Base64), so a
        # CI log alone is enough to reproduce and locate the failure.
        grep -m1 -A32 -E "ERROR: |invariant failed|Out of memory|deadly signal|timeout" build/fuzz/$name.log
        echo "..."; tail -n 12 build/fuzz/$name.log
        echo "fuzz: $name found a failure"; exit 1; }
    grep -E "stat::number_of_executed_units|Done " build/fuzz/$name.log | tail -2
  done
  echo "$fuzz_state" > build/fuzz/source_state.json
fi

step "done in $(( $(date +%s) - start )) s"

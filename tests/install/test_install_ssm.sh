#!/usr/bin/env bash
# The `ssm` command installed on its own (component ssm) into a temporary
# prefix, then moved: it runs from there with nothing of the source or build
# location compiled in. `ssm evidence` without --build refuses (an installed
# ssm lies in no build tree) with exit 2, and with --build names the build's
# own source tree's collector.
# Usage: test_install_ssm.sh BUILD_DIR SOURCE_DIR
# Verifies: REQ-CLI-011
set -euo pipefail
build=$(cd "$1" && pwd)
src=$(cd "$2" && pwd)
work=$(mktemp -d /tmp/ssm_install_ssm_XXXXXX)
trap 'rm -rf "$work"' EXIT
fail=0
bad() { echo "FAIL: $*"; fail=1; }
cmake --install "$build" --prefix "$work/first" --component ssm > "$work/install.log"
mv "$work/first" "$work/prefix"
ssm="$work/prefix/bin/ssm"
[ -x "$ssm" ] || { echo "FAIL: no bin/ssm installed"; cat "$work/install.log"; exit 1; }
[ "$(find "$work/prefix" -type f | wc -l)" -eq 1 ] || bad "component ssm installs more than bin/ssm: $(find "$work/prefix" -type f)"
"$ssm" --version | grep -q '^ssm 0\.' || bad "ssm --version"
cd "$work"
"$ssm" matrix "$src/examples/paper/scenario_a.json" > matrix.txt || bad "ssm matrix from the installed ssm"
grep -q "^S_d (m)" matrix.txt || bad "ssm matrix printed no S_d"
# No source or build path compiled into the command or the adapters (file
# names in sanitizer or debug metadata are diagnostics, not paths it uses).
if grep -rn -E 'SSM_SOURCE_DIR|SSM_BUILD_DIR|PROJECT_SOURCE_DIR|CMAKE_BINARY_DIR' "$src/apps" "$src/adapters" \
    --include='*.cpp' --include='*.hpp' --include=CMakeLists.txt > paths.txt; then
  bad "a source or build path is compiled in: $(cat paths.txt)"
fi
set +e
"$ssm" evidence "$src/examples/paper/scenario_a.json" --out "$work/ev" 2> ev.err
rc=$?
"$ssm" evidence "$src/examples/paper/scenario_a.json" --out "$work/ev" --build "$work" 2> ev2.err
rc2=$?
set -e
[ $rc -eq 2 ] || bad "ssm evidence without --build: exit $rc, expected 2"
grep -q "no build tree" ev.err || bad "ssm evidence without --build: $(cat ev.err)"
[ $rc2 -eq 2 ] || bad "ssm evidence --build NOT-A-BUILD: exit $rc2, expected 2"
grep -q "not a CMake build tree" ev2.err || bad "ssm evidence --build NOT-A-BUILD: $(cat ev2.err)"
[ -e "$work/ev" ] && bad "a refused ssm evidence left $work/ev"
[ $fail -eq 0 ] && echo "test_install_ssm: the installed, moved ssm runs; evidence needs --build"
exit $fail

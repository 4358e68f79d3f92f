#!/usr/bin/env bash
# Installs every Debian package the project needs, idempotently.
# Usage: scripts/setup.sh [core|proofs|browser|realsense|npm|all]   (default: all;
# realsense and npm are not in all: they serve the optional live-capture build only)
set -euo pipefail
set_name=${1:-all}
core=(build-essential cmake g++ python3 libgtest-dev librapidcheck-dev libbenchmark-dev
      nlohmann-json3-dev libeigen3-dev clang-14 libclang-rt-14-dev gcovr cppcheck clang-tidy-14 clang-format-14 universal-ctags
      python3-jsonschema python3-jinja2 python3-numpy python3-pytest liburdfdom-dev libtinyxml-dev libconsole-bridge-dev libopencv-dev libpng-dev pkg-config make ninja-build)
proofs=(spin gappa coq libcoq-gappa)
# Headless rendering checks of the plots and the evidence report.
browser=(chromium python3-pil fonts-dejavu-core)
# scripts/build_librealsense.sh: libusb and udev for the SDK's backend; npm (only where no
# npm command is installed otherwise) fetches its source.
realsense=(libusb-1.0-0-dev libudev-dev pkg-config)
npm=(npm)
case "$set_name" in
  core) want=("${core[@]}") ;;
  proofs) want=("${proofs[@]}") ;;
  browser) want=("${browser[@]}") ;;
  realsense) want=("${core[@]}" "${realsense[@]}") ;;
  npm) want=("${npm[@]}") ;;
  all) want=("${core[@]}" "${proofs[@]}" "${browser[@]}") ;;
  *) echo "setup.sh: unknown set '$set_name' (core|proofs|browser|realsense|npm|all)" >&2; exit 2 ;;
esac
missing=()
for p in "${want[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#want[@]} packages present"
  exit 0
fi
echo "setup: installing ${missing[*]}"
SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"

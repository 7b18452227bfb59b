#!/usr/bin/env bash
# hdrvr set-up on Debian 12 (as root, or with sudo).
#   ./setup.sh run    install dependencies, build, and run the main job on the built-in default (out/)
#   ./setup.sh test   install dependencies, build, and run the whole test suite through CTest
#   ./setup.sh deps | build   just those steps
# Idempotent: packages already installed are not fetched again, and the build is incremental.
set -euo pipefail
cd "$(dirname "$0")"

BUILD_DIR=${BUILD_DIR:-build}
BUILD_TYPE=${BUILD_TYPE:-Release}

as_root() { if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi; }

deps() {
  mapfile -t pkgs < <(grep -vE '^\s*(#|$)' packaging/debian-build-deps.txt)
  local missing=()
  for p in "${pkgs[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
    as_root apt-get update -qq
    as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
  else
    echo "setup: all ${#pkgs[@]} Debian packages present"
  fi
}

build() {
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE="$BUILD_TYPE" ${CMAKE_ARGS:-} >/dev/null
  cmake --build "$BUILD_DIR" -j "$(nproc)"
}

run_main() {
  mkdir -p out
  # The main job on the built-in default: see README "What the main job does".
  "$BUILD_DIR/bin/hdrvr" present --profile hdr-projector-2700 --out out
}

run_tests() {
  # Tests that render through VTK or Qt need an X server: xvfb-run starts one for the whole run.
  xvfb-run -a -s "-screen 0 1920x1080x24" \
    ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$(nproc)" ${CTEST_ARGS:-}
}

case "${1:-}" in
  deps) deps ;;
  build) deps; build ;;
  run) deps; build; run_main ;;
  test) deps; build; run_tests ;;
  *) echo "usage: $0 run|test|deps|build" >&2; exit 2 ;;
esac

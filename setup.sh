#!/usr/bin/env bash
# hdrvr set-up on Debian 12 (as root, or with sudo).
#   ./setup.sh run    install dependencies, build, and run the main job on the built-in default (out/)
#   ./setup.sh test   install dependencies, build, and run the whole test suite through CTest: the
#                     main build (warnings as errors), then the quality gates — the core, importer and
#                     CPU renderer again under AddressSanitizer + UBSan with the libFuzzer targets
#                     (bounded), clang-tidy, and the package install test in a clean Debian root.
#                     HDRVR_QUICK=1 runs the main suite only.
#   ./setup.sh deps | build | sanitize | tidy | install-test   just those steps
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
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE="$BUILD_TYPE" -DHDRVR_WARNINGS_AS_ERRORS=ON ${CMAKE_ARGS:-} >/dev/null
  cmake --build "$BUILD_DIR" -j "$(nproc)"
}

sanitize() {
  # clang, ASan + UBSan (any report aborts the test), the libFuzzer targets run for a bounded time.
  CC=clang CXX=clang++ cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DHDRVR_SANITIZE=ON -DHDRVR_FUZZ=ON -DHDRVR_WITH_VTK=OFF -DHDRVR_WITH_QT=OFF -DHDRVR_WITH_APP=OFF \
    -DHDRVR_FUZZ_SECONDS="${HDRVR_FUZZ_SECONDS:-20}" >/dev/null
  cmake --build build-asan -j "$(nproc)"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-asan --output-on-failure -j "$(nproc)"
}

tidy() {
  # clang-tidy with the checked-in .clang-tidy over the project's own library sources.
  mapfile -t files < <(git ls-files 'src/core/*.cpp' 'src/hdr/*.cpp' 'src/render/*.cpp' 'src/dicom/*.cpp' | grep -v '/vtk/')
  echo "clang-tidy: ${#files[@]} files"
  printf '%s\n' "${files[@]}" | xargs -P "$(nproc)" -n 4 clang-tidy -p "$BUILD_DIR" --quiet --extra-arg=-Wno-unknown-warning-option --warnings-as-errors='*' 2>/dev/null
  echo "clang-tidy: clean"
}

run_main() {
  mkdir -p out
  # The main job on the built-in default: see README "What the main job does".
  "$BUILD_DIR/bin/hdrvr" render --profile hdr-projector-2700 --out out
}

run_tests() {
  # Tests that render through VTK or Qt need an X server: xvfb-run starts one for the whole run.
  # -noreset: by default the server resets when its last client disconnects — between two test
  # processes — and a client connecting during the reset is refused ("could not connect to display"):
  # 8 of 300 connections failed without it, 0 with it (tests/app/viewer/x_server_test.sh checks it).
  # No test is rerun: a test that fails once is a bug to find.
  xvfb-run -a -s "-screen 0 1920x1080x24 -noreset" \
    ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$(nproc)" ${CTEST_ARGS:-}
}

case "${1:-}" in
  deps) deps ;;
  build) deps; build ;;
  run) deps; build; run_main ;;
  test)
    deps; build; run_tests
    if [ "${HDRVR_QUICK:-0}" != 1 ]; then sanitize; tidy; packaging/install-test.sh "$BUILD_DIR"; fi ;;
  sanitize) deps; sanitize ;;
  tidy) deps; build; tidy ;;
  install-test) deps; build; packaging/install-test.sh "$BUILD_DIR" ;;
  *) echo "usage: $0 run|test|deps|build|sanitize|tidy|install-test" >&2; exit 2 ;;
esac

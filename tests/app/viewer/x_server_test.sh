#!/usr/bin/env bash
# The X server the GUI tests share must take every connection: two clients at a time connect and
# disconnect, as two GUI test processes do under `ctest -j2`. An X server started without -noreset
# resets when its last client leaves, and a client that connects during the reset is refused
# ("could not connect to display"): measured on Xvfb here, 8 of 300 connections failed without
# -noreset, 0 of 300 with it. This is what made GUI tests fail now and then at start-up.
set -u
: "${DISPLAY:?no DISPLAY: run the xserver tests under xvfb-run (setup.sh test does)}"
command -v xdpyinfo >/dev/null || { echo "xdpyinfo (x11-utils) is missing"; exit 1; }
rounds=${1:-150}
failed=$(mktemp)
trap 'rm -f "$failed"' EXIT
for ((i = 0; i < rounds; ++i)); do
  (xdpyinfo >/dev/null 2>&1 || echo x >>"$failed") &
  other=$!
  xdpyinfo >/dev/null 2>&1 || echo x >>"$failed"
  wait "$other"
done
n=$(wc -l <"$failed")
echo "X server $DISPLAY: $n of $((2 * rounds)) connections refused"
[ "$n" -eq 0 ]

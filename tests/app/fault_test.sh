#!/usr/bin/env bash
# hdrvr under faults, on real files through the built executable (README "What hdrvr guarantees about
# files"): racing runs into one folder, a full file system (64 KiB, and one that fills half-way through
# the set), a read-only file system, links in and as the output, SIGTERM and SIGINT half-way — each for
# render, import --out, phantom and calibrate — and how soon a cancel ends a render of the CT head.
# After every fault: the documented exit code (4 output, 5 cancelled), a message naming the file and the
# system's reason, the target's earlier contents untouched (hashed before and after), and no staging
# folder or temporary file left.
#
#   fault_test.sh HDRVR SHARED_DATA
#
# Needs root for the tmpfs mounts (CI runs as root). Not root: it says so and fails — it never skips.
set -uo pipefail

HDRVR=${1:?usage: fault_test.sh HDRVR SHARED_DATA}
DATA=${2:?usage: fault_test.sh HDRVR SHARED_DATA}
# The bound on the time from a cancel signal to the end of the process (seconds; the issue's "within
# 1 s"). Measured on a loaded 2-core machine it takes a small fraction of that (the report prints it).
CANCEL_BOUND_S=1.0

if [ "$(id -u)" -ne 0 ]; then
  echo "fault_test: FAILED: needs root to mount the small and read-only tmpfs file systems it writes into" \
       "(CI runs as root); run it as root: sudo ctest -R fault_test"
  exit 1
fi
[ -x "$HDRVR" ] || { echo "fault_test: FAILED: $HDRVR is not an executable"; exit 1; }

WORK=$(mktemp -d /tmp/hdrvr-fault.XXXXXX)
MOUNTS=()
PIDS=()
cleanup() {
  local p m
  for p in "${PIDS[@]}"; do kill -KILL "$p" 2>/dev/null; done
  for ((i = ${#MOUNTS[@]} - 1; i >= 0; i--)); do
    m=${MOUNTS[$i]}
    mountpoint -q "$m" && { umount "$m" 2>/dev/null || umount -l "$m"; }
  done
  rm -rf "$WORK"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

LOG=$WORK/log
mkdir -p "$LOG" "$WORK/check"
FAILS=0
CHECKS=0
fail() { echo "FAIL: $*"; FAILS=$((FAILS + 1)); }
ok() { CHECKS=$((CHECKS + 1)); }
check() {  # check DESCRIPTION COMMAND...: passes when COMMAND succeeds
  local what=$1; shift
  if "$@"; then ok; else fail "$what"; fi
}

# run NAME ARGS...: hdrvr with stdout and stderr in $LOG/NAME.{out,err}; the exit code in $RC.
RC=0
run() {
  local name=$1; shift
  "$HDRVR" "$@" >"$LOG/$name.out" 2>"$LOG/$name.err"
  RC=$?
}
err_of() { cat "$LOG/$1.err"; }

# A folder tree's shape and content: names, types, link targets and the bytes of every file.
tree_hash() {
  (cd "$1" && find . -printf '%p %y %l\n' | LC_ALL=C sort && find . -type f -print0 | LC_ALL=C sort -z | xargs -0 -r sha256sum) |
    sha256sum | cut -d' ' -f1
}
# Staging folders and temporary files hdrvr makes (".NAME.hdrvr-PID-N.staging", ".NAME.PID.N.tmp").
leftovers() { find "$@" \( -name '*.staging' -o -name '*.tmp' \) -print 2>/dev/null; }
no_leftovers() { [ -z "$(leftovers "$@")" ] || { echo "  left behind: $(leftovers "$@" | tr '\n' ' ')"; return 1; }; }

new_tmpfs() {  # new_tmpfs DIR SIZE
  mkdir -p "$1"
  mount -t tmpfs -o "size=$2,mode=0755" hdrvr-fault "$1" || { echo "fault_test: FAILED: cannot mount a tmpfs at $1"; exit 1; }
  MOUNTS+=("$1")
}
used_bytes() { df -B1 --output=used "$1" | tail -1 | tr -d ' '; }
round_page() { echo $(((($1) + 4095) / 4096 * 4096)); }

# expect_fault NAME WHAT CODE REASON TARGET PARENT HASH: the run NAME (the case WHAT) ended with CODE
# ($RC), its message names TARGET (or a file in it) and REASON, PARENT hashes as before (HASH), and
# nothing temporary is left in it.
expect_fault() {
  local name=$1 what=$2 code=$3 reason=$4 target=$5 parent=$6 hash=$7
  check "$what: exit $RC, expected $code; stderr: $(err_of "$name")" [ "$RC" -eq "$code" ]
  if [ -n "$reason" ]; then
    check "$what: the message does not give the reason '$reason': $(err_of "$name")" grep -qF -- "$reason" "$LOG/$name.err"
    check "$what: the message does not name $target: $(err_of "$name")" grep -qF -- "$target" "$LOG/$name.err"
  fi
  check "$what: the earlier contents of $parent changed" [ "$(tree_hash "$parent")" = "$hash" ]
  check "$what: staging or temporary files left in $parent" no_leftovers "$parent"
}
is_regular() { [ ! -L "$1" ] && [ -f "$1" ]; }
is_consistent() { render_set_consistent "$1" >"$LOG/consistent.txt" || { cat "$LOG/consistent.txt"; return 1; }; }

# PNG width and height from its IHDR chunk.
png_dims() { od -An -tu1 -j16 -N8 "$1" | awk '{printf "%d %d", $1*16777216+$2*65536+$3*256+$4, $5*16777216+$6*65536+$7*256+$8}'; }
# The names in report.json's "files" list.
report_files() { sed -n '/"files": \[/,/\]/p' "$1" | grep -o '"[^"]*"' | tr -d '"' | grep -v '^files$'; }
json_number() { grep -o "\"$2\": [0-9.e+-]*" "$1" | sed 's/.*: //' | sort -u; }
json_string() { grep -o "\"$2\": \"[^\"]*\"" "$1" | head -1 | sed 's/.*: "//; s/"$//'; }

# A render folder holds one complete, consistent set: report.json lists exactly the files there, every
# EXR reads back (through hdrvr tonemap) and every image has the size report.json gives. Prints
# "PROFILE WxH" of the set.
render_set_consistent() {
  local dir=$1 r=$1/report.json w h f listed present
  [ -f "$r" ] || { echo "  $dir has no report.json"; return 1; }
  w=$(json_number "$r" width); h=$(json_number "$r" height)
  [ "$(echo "$w" | wc -l)" -eq 1 ] && [ "$(echo "$h" | wc -l)" -eq 1 ] || { echo "  $r gives several sizes: $w / $h"; return 1; }
  listed=$( (report_files "$r"; echo .hdrvr-result) | LC_ALL=C sort -u | tr '\n' ' ')
  present=$(ls -A "$dir" | LC_ALL=C sort | tr '\n' ' ')
  [ "$listed" = "$present" ] || { echo "  $dir holds [$present], its report.json lists [$listed]"; return 1; }
  for f in display.png panel.png pq.png; do
    [ -f "$dir/$f" ] || continue
    [ "$(png_dims "$dir/$f")" = "$w $h" ] || { echo "  $dir/$f is $(png_dims "$dir/$f"), report.json says $w $h"; return 1; }
  done
  for f in luminance.exr simulated.exr jnd_error.exr; do
    "$HDRVR" tonemap "$dir/$f" --out "$WORK/check/$f.png" -q 2>"$LOG/tonemap.err" ||
      { echo "  $dir/$f does not read back: $(cat "$LOG/tonemap.err")"; return 1; }
    [ "$(png_dims "$WORK/check/$f.png")" = "$w $h" ] || { echo "  $dir/$f is not $w x $h"; return 1; }
  done
  echo "$(json_string "$r" profile) ${w}x${h}"
}

# Inputs: a phantom series (small, for the many quick runs; larger, for cancelling an import half-way)
# and photometer readings (a gamma-2.2 panel, 0.5 … 300 cd/m²).
"$HDRVR" phantom --out "$WORK/series" --size 64 --slices 32 -q || { echo "fault_test: FAILED: phantom input"; exit 1; }
"$HDRVR" phantom --out "$WORK/bigseries" --size 384 --slices 320 -q || { echo "fault_test: FAILED: phantom input"; exit 1; }
READINGS=$WORK/readings.csv
awk 'BEGIN { print "ddl,cd_m2"; for (d = 0; d < 256; d += 5) printf "%d,%.4f\n", d, 0.5 + 299.5 * (d / 255) ^ 2.2 }' >"$READINGS"
HEAD=$DATA/vol_stanford_cthead
[ -d "$HEAD" ] || HEAD=""

# One command line per command, writing to OUT (a folder; import: a file); "big" for a result larger
# than the earlier one it replaces.
cmd_args() {  # cmd_args COMMAND OUT [big]
  case $1 in
    render) if [ "${3:-}" = big ]; then echo "render $WORK/series --size 256x256 --out $2"; else echo "render $WORK/series --size 32x24 --out $2"; fi ;;
    import) echo "import $WORK/series --series 0 --out $2" ;;  # 1 MiB of NRRD
    phantom) if [ "${3:-}" = big ]; then echo "phantom --size 128 --slices 48 --out $2"; else echo "phantom --size 16 --slices 4 --out $2"; fi ;;
    calibrate) echo "calibrate --measurements $READINGS --ambient 0.1 --out $2" ;;
  esac
}
out_name() { [ "$1" = import ] && echo v.nrrd || echo out; }
COMMANDS="render import phantom calibrate"

echo "== races: two and three renders into one folder"
# Different sizes and profiles, so that a mixed set shows.
RACE=$WORK/race
mkdir -p "$RACE"
declare -a RACERS=("-p lcd-desktop-300 --size 96x64" "-p hdr-led-8500 --size 64x96" "-p hdr10-pq-1000 --size 80x80")
for n in 2 3; do
  for round in 1 2 3; do
    pids=()
    for ((k = 0; k < n; k++)); do
      # shellcheck disable=SC2086
      "$HDRVR" render "$WORK/series" ${RACERS[$k]} --out "$RACE/out" >"$LOG/race$k.out" 2>"$LOG/race$k.err" &
      pids+=($!)
    done
    for ((k = 0; k < n; k++)); do
      wait "${pids[$k]}"
      rc=$?
      if [ "$rc" -eq 0 ] || { [ "$rc" -eq 4 ] && grep -q busy "$LOG/race$k.err"; }; then ok
      else fail "race of $n, round $round, run $k: exit $rc: $(cat "$LOG/race$k.err")"; fi
    done
    if set=$(render_set_consistent "$RACE/out"); then
      ok
      case $set in
        "lcd-desktop-300 96x64" | "hdr-led-8500 64x96" | "hdr10-pq-1000 80x80") ok ;;
        *) fail "race of $n, round $round: the folder holds '$set', which none of the runs wrote" ;;
      esac
    else
      fail "race of $n, round $round: $RACE/out is not one consistent set: $set"
    fi
    check "race of $n, round $round: staging left" no_leftovers "$RACE"
  done
done

echo "== full file system: 64 KiB"
FULL=$WORK/full
new_tmpfs "$FULL" 64k
echo "the user's own file" >"$FULL/keep.txt"
for c in $COMMANDS; do
  target=$FULL/$(out_name "$c")
  hash=$(tree_hash "$FULL")
  # shellcheck disable=SC2046
  run "full-$c" $(cmd_args "$c" "$target" big)
  expect_fault "full-$c" "full 64k: $c" 4 "No space left on device" "$target" "$FULL" "$hash"
done

echo "== full file system half-way through the set, over an earlier result"
for c in $COMMANDS; do
  probe=$WORK/probe-$c
  new_tmpfs "$probe" 256m
  base=$(used_bytes "$probe")
  # shellcheck disable=SC2046
  "$HDRVR" $(cmd_args "$c" "$probe/$(out_name "$c")" big) -q || fail "probe $c failed"
  need=$(($(used_bytes "$probe") - base))
  mid=$WORK/mid-$c
  new_tmpfs "$mid" 256m
  target=$mid/$(out_name "$c")
  # shellcheck disable=SC2046
  "$HDRVR" $(cmd_args "$c" "$target") -q || fail "earlier $c result failed"
  used=$(used_bytes "$mid")
  # The earlier result stays while the new one is staged: room for about half of the new one.
  mount -o "remount,size=$(round_page $((used + need / 2)))" "$mid" || fail "cannot shrink $mid"
  hash=$(tree_hash "$mid")
  # shellcheck disable=SC2046
  run "mid-$c" $(cmd_args "$c" "$target" big)
  expect_fault "mid-$c" "full half-way: $c" 4 "No space left on device" "$target" "$mid" "$hash"
done

echo "== read-only file system"
RO=$WORK/ro
new_tmpfs "$RO" 64m
for c in $COMMANDS; do
  # shellcheck disable=SC2046
  "$HDRVR" $(cmd_args "$c" "$RO/$c-$(out_name "$c")") -q || fail "earlier $c result failed"
done
mount -o remount,ro "$RO" || { echo "fault_test: FAILED: cannot remount $RO read-only"; exit 1; }
hash=$(tree_hash "$RO")
for c in $COMMANDS; do
  target=$RO/$c-$(out_name "$c")
  # shellcheck disable=SC2046
  run "ro-$c" $(cmd_args "$c" "$target")
  expect_fault "ro-$c" "read-only: $c" 4 "Read-only file system" "$target" "$RO" "$hash"
done

echo "== links in the output and as the output"
LINKS=$WORK/links
mkdir -p "$LINKS"
echo precious >"$LINKS/victim"
victim_hash=$(sha256sum <"$LINKS/victim")
for c in $COMMANDS; do
  target=$LINKS/$c-$(out_name "$c")
  # shellcheck disable=SC2046
  "$HDRVR" $(cmd_args "$c" "$target") -q || fail "earlier $c result failed"
  # A file of the set replaced by a link to the victim (import: the output file itself).
  case $c in
    render) linked=$target/tf.json; ln -sf /dev/full "$target/report.json" ;;
    import) linked=$target ;;
    phantom) linked=$target/CT0001.dcm ;;
    calibrate) linked=$target/profile.json ;;
  esac
  rm -f "$linked"
  ln -s "$LINKS/victim" "$linked"
  # shellcheck disable=SC2046
  run "link-$c" $(cmd_args "$c" "$target")
  check "link in the output: $c exit $RC: $(err_of "link-$c")" [ "$RC" -eq 0 ]
  check "link in the output: $c wrote through the link into its target" [ "$(sha256sum <"$LINKS/victim")" = "$victim_hash" ]
  check "link in the output: $c left $linked a link" is_regular "$linked"
  if [ "$c" = render ]; then
    check "link in the output: render left report.json a link to /dev/full" is_regular "$target/report.json"
    check "link in the output: render's set is not consistent" is_consistent "$target"
  fi
  check "link in the output: $c left staging" no_leftovers "$LINKS"
done
# The output folder itself a link (import: its output file a link to a folder): never written through.
for c in $COMMANDS; do
  real=$LINKS/real-$c
  mkdir -p "$real"
  # shellcheck disable=SC2046
  "$HDRVR" $(cmd_args "$c" "$real/$(out_name "$c")") -q || fail "earlier $c result failed"
  hash=$(tree_hash "$real")
  ln -sfn "$real/$([ "$c" = import ] && echo . || out_name "$c")" "$LINKS/link-$c"
  run "linkdir-$c" $(cmd_args "$c" "$LINKS/link-$c")
  check "link as the output: $c changed the folder the link points to" [ "$(tree_hash "$real")" = "$hash" ]
  check "link as the output: $c left staging" no_leftovers "$LINKS"
  if [ "$c" = import ]; then
    # rename(2) replaces the link with the NRRD; the folder behind it is never touched.
    check "link as the output: import exit $RC: $(err_of "linkdir-$c")" [ "$RC" -eq 0 ]
    check "link as the output: import left the link" is_regular "$LINKS/link-$c"
  else
    check "link as the output: $c exit $RC, expected 4: $(err_of "linkdir-$c")" [ "$RC" -eq 4 ]
    check "link as the output: $c message does not say it is a link: $(err_of "linkdir-$c")" grep -q "symbolic link" "$LOG/linkdir-$c.err"
    check "link as the output: $c replaced the link" [ -L "$LINKS/link-$c" ]
  fi
done

# wait_for FILE REGEX PID: until FILE matches REGEX (0), or PID ended first (1); at most 60 s.
wait_for() {
  local i
  for ((i = 0; i < 3000; i++)); do
    grep -qaE "$2" "$1" 2>/dev/null && return 0
    kill -0 "$3" 2>/dev/null || return 1
    sleep 0.02
  done
  return 1
}
now_ns() { date +%s%N; }

echo "== SIGTERM and SIGINT half-way"
SIG=$WORK/sig
mkdir -p "$SIG"
for c in $COMMANDS; do
  for s in TERM INT; do
    target=$SIG/$c-$s-$(out_name "$c")
    # shellcheck disable=SC2046
    "$HDRVR" $(cmd_args "$c" "$target") -q || fail "earlier $c result failed"
    hash=$(tree_hash "$SIG")
    name="signal-$s-$c"
    if [ "$c" = calibrate ]; then
      # Half-way: the readings come through a pipe, the signal arrives while half of them are read.
      fifo=$WORK/readings-$s.csv
      rm -f "$fifo"; mkfifo "$fifo"
      "$HDRVR" calibrate --measurements "$fifo" --ambient 0.1 --out "$target" >"$LOG/$name.out" 2>"$LOG/$name.err" &
      pid=$!; PIDS+=("$pid")
      exec 3>"$fifo"
      head -n 20 "$READINGS" >&3
      sleep 0.3
      kill -"$s" "$pid"
      sleep 0.1
      tail -n +21 "$READINGS" >&3
      exec 3>&-
    else
      case $c in
        render) args="render ${HEAD:-$WORK/series} --size 1024x1024 --out $target"; stage='render +[0-9]+/[0-9]+ tiles' ;;
        import) args="import $WORK/bigseries --series 0 --out $target"; stage='decode +[0-9]+/[0-9]+' ;;
        phantom) args="phantom --size 512 --slices 400 --out $target"; stage='write +[1-9][0-9]*/[0-9]+ slices' ;;
      esac
      # shellcheck disable=SC2086
      "$HDRVR" $args --progress >"$LOG/$name.out" 2>"$LOG/$name.err" &
      pid=$!; PIDS+=("$pid")
      wait_for "$LOG/$name.err" "$stage" "$pid" || fail "$name: never reached '$stage': $(err_of "$name")"
      kill -"$s" "$pid"
    fi
    wait "$pid"
    RC=$?
    expect_fault "$name" "SIG$s half-way: $c" 5 "" "$target" "$SIG" "$hash"
    check "$name: no 'cancelled' message: $(err_of "$name")" grep -q "cancelled" "$LOG/$name.err"
    check "$name: the built-in phantom's temporary series left in /tmp" [ -z "$(ls -d /tmp/hdrvr-phantom-"$pid"-* 2>/dev/null)" ]
  done
done

echo "== a cancel ends a 1024x1024 render within $CANCEL_BOUND_S s"
if [ -n "$HEAD" ]; then input=$HEAD; what="the Stanford CT head"; else input=""; what="the built-in phantom (no $DATA/vol_stanford_cthead)"; fi
for s in TERM INT; do
  for when in early half; do
    name="latency-$s-$when"
    # shellcheck disable=SC2086
    "$HDRVR" render $input --size 1024x1024 --out "$WORK/latency" --progress >"$LOG/$name.out" 2>"$LOG/$name.err" &
    pid=$!; PIDS+=("$pid")
    # early: at the first progress report (loading the volume); half: while the tiles are cast.
    if [ "$when" = half ]; then stage='render +[1-9][0-9]*/[0-9]+ tiles'; else stage='[a-z]+ +[0-9]+/[0-9]+ [a-z]+'; fi
    wait_for "$LOG/$name.err" "$stage" "$pid" || fail "$name: never reached '$stage': $(err_of "$name")"
    t0=$(now_ns)
    kill -"$s" "$pid"
    wait "$pid"
    RC=$?
    t1=$(now_ns)
    ms=$(((t1 - t0) / 1000000))
    echo "  $what, SIG$s $when: exit $RC after $ms ms (bound $CANCEL_BOUND_S s)"
    check "$name: exit $RC, expected 5: $(err_of "$name")" [ "$RC" -eq 5 ]
    check "$name: took $ms ms from the signal to the exit, more than $CANCEL_BOUND_S s" \
      awk -v ms="$ms" -v b="$CANCEL_BOUND_S" 'BEGIN { exit !(ms <= b * 1000) }'
    check "$name: left output" [ ! -e "$WORK/latency" ]
    check "$name: left staging" no_leftovers "$WORK"
  done
done

echo "fault_test: $CHECKS checks passed, $FAILS failed"
[ "$FAILS" -eq 0 ]

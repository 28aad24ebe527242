#!/bin/sh
# Storage failures, on tiny tmpfs file systems in a private mount namespace
# (run by ctest inside netns.sh, as root):
#   storage_tests.sh CASE BIN_DIR SOURCE_DIR
# CASE: full | keeps | readonly | deleted | covrun_full | covrun_deleted
# Every failure must end the run with a message naming the file and exit
# status 1 (not 2: that is bad input), at the first write, and leave the last
# good checkpoint intact.
set -u
CASE=$1; BIN=$2; SRC=$3
CFG="$SRC/experiments/exp1-baseline.ini"
if [ "${COV_IN_MNTNS:-}" != 1 ]; then
  unshare -m true 2>/dev/null || { echo "storage_tests.sh: needs root (mount namespace): skipped" >&2; exit 77; }
  COV_IN_MNTNS=1 exec unshare -m -- sh "$0" "$@"
fi
W=$(mktemp -d /tmp/covtest-storage-XXXXXX)
BG=""
cleanup() {
  for p in $BG; do kill -KILL "$p" 2>/dev/null; done
  umount "$W/fs" 2>/dev/null
  rm -rf "$W"
}
trap cleanup EXIT
fail() { echo "FAIL ($CASE): $*" >&2; exit 1; }
POLL=0.02
# wait_until SECONDS CMD...: polls CMD until it succeeds; 1 after SECONDS
wait_until() {
  limit=$(( $(date +%s) + $1 )); shift
  until "$@"; do
    [ "$(date +%s)" -lt $limit ] || return 1
    sleep "$POLL"
  done
}
# mkfs BYTES: a tmpfs of that size at $W/fs
mkfs() {
  mkdir -p "$W/fs"
  mount -t tmpfs -o size="$1" tmpfs "$W/fs" || { echo "storage_tests.sh: cannot mount a tmpfs: skipped" >&2; exit 77; }
}
# fill LEAVE: fills $W/fs until about LEAVE bytes are free
fill() {
  free=$(df -B1 --output=avail "$W/fs" | tail -n 1 | tr -d ' ')
  n=$(( (free - $1) / 4096 ))
  [ $n -gt 0 ] && dd if=/dev/zero of="$W/fs/filler" bs=4096 count=$n 2>/dev/null
  return 0
}
expect_storage_error() { # RC ERRFILE PATTERN
  [ "$1" -eq 1 ] || { cat "$2"; fail "exit status $1, expected 1 (a storage failure)"; }
  grep -q -- "$3" "$2" || { cat "$2"; fail "no message '$3'"; }
}

case "$CASE" in
full)
  # no room for the log: found at the first write, exit 1, the file named
  mkfs 64k
  fill 1024
  "$BIN/covtrain" "$CFG" --out "$W/fs/run" --quiet >/dev/null 2>"$W/err.txt"
  expect_storage_error $? "$W/err.txt" "fs/run/log.lcm: write failed: No space left on device"
  [ ! -e "$W/fs/run/summary.txt" ] || fail "a summary of a failed run"
  ;;
keeps)
  # the disk fills mid-run: the run stops with exit 1 and its last good
  # checkpoint stays intact and usable
  mkfs 160k
  fill 56000
  "$BIN/covtrain" "$CFG" --out "$W/fs/run" --checkpoint-every 25 --quiet >/dev/null 2>"$W/err.txt"
  expect_storage_error $? "$W/err.txt" "No space left on device"
  [ -s "$W/fs/run/theta.ckpt" ] || { cat "$W/err.txt"; fail "no checkpoint left"; }
  "$BIN/covtrain" "$CFG" --out "$W/eval" --eval 5 --ckpt "$W/fs/run/theta.ckpt" >"$W/eval.txt" 2>&1 ||
    { cat "$W/eval.txt"; fail "the checkpoint left is not readable"; }
  grep -q "after [1-9][0-9]* training episodes" "$W/eval.txt" || { cat "$W/eval.txt"; fail "the checkpoint is not a trained one"; }
  ls "$W/fs/run" | grep -q "\.tmp$" && fail "a temporary checkpoint left behind"
  ;;
readonly)
  mkfs 1m
  mkdir "$W/fs/old"
  "$BIN/covtrain" "$CFG" --out "$W/fs/old" --episodes 30 --quiet >/dev/null 2>&1 || fail "covtrain"
  cp "$W/fs/old/theta.ckpt" "$W/theta.before"
  mount -o remount,ro "$W/fs" || { echo "cannot remount read-only: skipped" >&2; exit 77; }
  "$BIN/covtrain" "$CFG" --out "$W/fs/new" --quiet >/dev/null 2>"$W/err.txt"
  expect_storage_error $? "$W/err.txt" "fs/new: cannot be created in .*: Read-only file system"
  "$BIN/covtrain" "$CFG" --out "$W/fs/old" --force --quiet >/dev/null 2>"$W/err2.txt"
  expect_storage_error $? "$W/err2.txt" "Read-only file system"
  cmp "$W/theta.before" "$W/fs/old/theta.ckpt" || fail "the earlier checkpoint changed"
  ;;
deleted)
  # the output folder deleted under a running run: found at the next episode
  mkfs 8m
  # three drones: episodes long enough that the run is surely under way
  "$BIN/covtrain" "$CFG" --drones 3 --episodes 100000 --out "$W/fs/run" --quiet >/dev/null 2>"$W/err.txt" &
  T=$!; BG="$BG $T"
  wait_until 60 test -s "$W/fs/run/log.lcm" || fail "the run did not start"
  rm -rf "$W/fs/run"
  wait $T
  expect_storage_error $? "$W/err.txt" "fs/run: the output directory was deleted or moved"
  ;;
covrun_full)
  # covrun on a full disk: the recorder fails at once, the run stops, exit 1
  mkfs 64k
  fill 1024
  "$BIN/covrun" "$CFG" --out "$W/fs/run" --quiet >"$W/out.txt" 2>&1
  rc=$?
  [ $rc -eq 1 ] || { cat "$W/out.txt"; fail "covrun exit status $rc, expected 1"; }
  grep -q "No space left on device" "$W/out.txt" || { cat "$W/out.txt"; fail "no message naming the cause"; }
  for p in $(pgrep -f "$W/fs/run"); do fail "process $p left behind"; done
  ;;
covrun_deleted)
  mkfs 64m
  "$BIN/covrun" "$CFG" --episodes 20000 --out "$W/fs/run" --quiet >"$W/out.txt" 2>&1 &
  R=$!; BG="$BG $R"
  wait_until 60 test -s "$W/fs/run/log.lcm" || { cat "$W/out.txt"; fail "the run did not start"; }
  rm -rf "$W/fs/run"
  wait $R
  rc=$?
  [ $rc -eq 1 ] || { cat "$W/out.txt"; fail "covrun exit status $rc, expected 1"; }
  grep -q "the output directory was deleted or moved" "$W/out.txt" || { cat "$W/out.txt"; fail "message"; }
  ;;
*)
  fail "unknown case"
  ;;
esac
echo "ok ($CASE)"

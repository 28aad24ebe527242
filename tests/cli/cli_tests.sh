#!/bin/sh
# The programs as a user runs them: help, the five experiments, bad input
# (one message naming the file, line or field, and exit status 2).
#   cli_tests.sh BIN_DIR SOURCE_DIR
set -u
BIN=$1; SRC=$2
W=$(mktemp -d /tmp/covtest-cli-XXXXXX)
trap 'rm -rf "$W"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# expect STATUS NEEDLE CMD...: exit status and a needle in stderr
expect() {
  want=$1; needle=$2; shift 2
  "$@" >"$W/out" 2>"$W/err"
  rc=$?
  [ $rc -eq "$want" ] || { cat "$W/err"; fail "'$*' exited $rc, expected $want"; }
  if [ -n "$needle" ]; then
    grep -qF -- "$needle" "$W/err" || { cat "$W/err"; fail "'$*': no '$needle' in stderr"; }
    [ "$(wc -l < "$W/err")" -le 2 ] || { cat "$W/err"; fail "'$*': more than one message"; }
  fi
}

for p in covsim covtrain covagent covrun covbench covce; do
  "$BIN/$p" --help >"$W/help" 2>&1 || fail "$p --help exited non-zero"
  grep -qi usage "$W/help" || fail "$p --help prints no usage"
done

for e in exp1-baseline exp2-foi exp3-fov exp4-fov-foi2 exp5-fov-foi3; do
  "$BIN/covsim" check "$SRC/experiments/$e.ini" >"$W/check" 2>&1 || { cat "$W/check"; fail "covsim check $e"; }
  n=$(grep -c "coverable: yes" "$W/check")
  [ "$e" = exp1-baseline ] && want=1 || want=2
  [ "$n" -eq $want ] || fail "covsim check $e: $n coverable phases, expected $want"
  grep -q "optimal episode length over 1000 random starts" "$W/check" || fail "no optimal lengths for $e"
done

E1="$SRC/experiments/exp1-baseline.ini"
printf '[world]\nsize_x = 7\nsize_y = 7\nsize_z = 4\ndrones = 2\nfov_deg = 30\nfield = f.csv\n' > "$W/base.ini"
printf '1,1\n' > "$W/f.csv"
printf '1,1,1,1,1,1,1\n1,1,1,1,1,1,1\n1,1,1,1,1,1,1\n1,1,1,1,1,1,1\n1,1,1,1,1,1,1\n1,1,1,1,1,1,1\n1,1,1,1,1,1,1\n' > "$W/all.csv"
expect 0 "" "$BIN/covsim" check "$W/base.ini"
expect 2 "missing.ini" "$BIN/covsim" check "$W/missing.ini"
expect 2 "command line (world.fov_deg)" "$BIN/covsim" check "$E1" --fov 95
expect 2 "command line (world.drones)" "$BIN/covtrain" "$E1" --drones 9 --out "$W/o"
expect 2 "COV_MAX_X" "$BIN/covtrain" "$E1" --set world.size_x=300 --out "$W/o"
expect 2 "unknown option" "$BIN/covtrain" "$E1" --frobnicate 1 --out "$W/o"
expect 2 "missing --out" "$BIN/covtrain" "$E1"
expect 2 "nope.csv" "$BIN/covrun" "$E1" --field "$W/nope.csv" --no-logger
expect 2 "--drop" "$BIN/covrun" "$E1" --drop 1.5
expect 2 "--id 5" "$BIN/covagent" --id 5 "$E1"
expect 1 "cannot be covered" "$BIN/covsim" check "$W/base.ini" --field "$W/all.csv"
expect 2 "cannot be covered" "$BIN/covtrain" "$W/base.ini" --field "$W/all.csv" --out "$W/o2"
expect 2 "cannot be covered" "$BIN/covrun" "$W/base.ini" --field "$W/all.csv" --out "$W/o3"
expect 2 "cannot be covered" "$BIN/covsim" run "$W/base.ini" --field "$W/all.csv"
# a second run into the same folder is refused: nothing written is lost
"$BIN/covtrain" "$E1" --episodes 3 --out "$W/keep" --quiet >/dev/null || fail "covtrain"
cp "$W/keep/log.lcm" "$W/log.before"
expect 2 "exists" "$BIN/covtrain" "$E1" --episodes 3 --out "$W/keep"
cmp "$W/keep/log.lcm" "$W/log.before" || fail "the log was changed"
expect 2 "bad magic" "$BIN/covtrain" "$E1" --out "$W/ev" --eval 3 --ckpt "$W/f.csv"
echo "ok (cli)"

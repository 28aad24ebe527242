#!/bin/sh
# The programs as a user runs them: help, the five experiments, bad input
# (one message naming the file, line or field, and exit status 2), and the
# command line every program reads the same way (cov/cli.h): --help,
# --version, unknown options, missing and bad values, operands, an --out
# or a CONFIG that is not what it should be.
#   cli_tests.sh BIN_DIR SOURCE_DIR VERSION
set -u
BIN=$1; SRC=$2; VERSION=$3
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

# usage_error NEEDLE CMD...: exit status 2, one line on stderr that contains
# NEEDLE, nothing on stdout
usage_error() {
  needle=$1; shift
  "$@" >"$W/out" 2>"$W/err" </dev/null
  rc=$?
  [ $rc -eq 2 ] || { cat "$W/err"; fail "'$*' exited $rc, expected 2"; }
  [ "$(wc -l < "$W/err")" -eq 1 ] || { cat "$W/err"; fail "'$*': not one line on stderr"; }
  grep -qF -- "$needle" "$W/err" || { cat "$W/err"; fail "'$*': no '$needle' in stderr"; }
  [ ! -s "$W/out" ] || { cat "$W/out"; fail "'$*': wrote to stdout"; }
}

# exact_error LINE CMD...: exit status 2 and exactly LINE on stderr
exact_error() {
  line=$1; shift
  usage_error "$line" "$@"
  [ "$(cat "$W/err")" = "$line" ] || fail "'$*': stderr '$(cat "$W/err")', expected '$line'"
}

VERSION_RE=$(printf '%s' "$VERSION" | sed 's/\./\\./g')
# build/bin holds the user's programs only: the tests, the fuzz targets and
# the tests' helpers are in <build>/tests/bin.
TBIN="$(dirname "$BIN")/tests/bin"
for f in "$BIN"/*; do
  case "$(basename "$f")" in
    test_*|fuzz_*|ce_*|covlogcmp|covfuzz|covdgram|pilcheck) fail "$f: a test program in the programs' folder" ;;
  esac
done
[ -x "$TBIN/covlogcmp" ] || fail "no $TBIN/covlogcmp"

# Every program (each of BIN, the tests' helpers) and subcommand: --help
# (and -h) on stdout, --version, one message for an unknown option.
progs=""
for f in "$BIN"/*; do
  # LCM's own programs (links into the patched LCM's prefix) keep LCM's conventions
  case "$f" in *.elf|*.map|*/lcm-*) continue ;; esac
  [ -x "$f" ] && progs="$progs $(basename "$f")"
done
[ -n "$progs" ] || fail "no program in $BIN"
echo "$progs" | grep -qw covrun || fail "no covrun in $BIN"
for p in $progs "covsim check" "covsim run" "covsim fields" "covbench sim" "covbench ce" "covbench lcm" "covbench oracle" "covbench scale" "covbench fields" \
         tests/covfuzz tests/covlogcmp tests/fuzz_mkseeds tests/pilcheck; do
  set -- $p
  case "$1" in
    tests/*) cmd="$TBIN/${1#tests/}"; p="${p#tests/}" ;;
    *) cmd="$BIN/$1" ;;
  esac
  name=${p%% *}
  shift
  "$cmd" "$@" --help >"$W/help" 2>"$W/err" </dev/null || fail "$p --help exited $?"
  [ ! -s "$W/err" ] || { cat "$W/err"; fail "$p --help wrote to stderr"; }
  head -n 1 "$W/help" | grep -q "^usage: $p" || fail "$p --help: no 'usage: $p' line first"
  grep -q -- "--version" "$W/help" || fail "$p --help does not list --version"
  "$cmd" "$@" -h >"$W/out" 2>&1 </dev/null || fail "$p -h exited $?"
  cmp -s "$W/help" "$W/out" || fail "$p -h differs from $p --help"
  "$cmd" "$@" --version >"$W/out" 2>"$W/err" </dev/null || fail "$p --version exited $?"
  [ ! -s "$W/err" ] || { cat "$W/err"; fail "$p --version wrote to stderr"; }
  [ "$(wc -l < "$W/out")" -eq 1 ] || { cat "$W/out"; fail "$p --version: not one line"; }
  grep -Eqx "$name $VERSION_RE \(commit ([0-9a-f]{7,}|unknown)\)" "$W/out" ||
    fail "$p --version printed '$(cat "$W/out")', expected '$name $VERSION (commit HASH)'"
  exact_error "$p: unknown option '--bogus' (see $p --help)" "$cmd" "$@" --bogus
  exact_error "$p: unknown option '--bogus' (see $p --help)" "$cmd" "$@" --bogus=3
  exact_error "$p: unknown option '-x' (see $p --help)" "$cmd" "$@" -x
  exact_error "$p: --help takes no value (see $p --help)" "$cmd" "$@" --help=1
done
# covfuzz publishes nothing without a URL of the caller's
usage_error "missing --lcm-url" "$TBIN/covfuzz" --seconds 1
for p in "covsim run" covagent; do
  set -- $p
  "$BIN/$1" ${2:-} --help >"$W/help" || fail "$p --help"
  for o in --lcm-url --run-id --resend-ms --warn-timeout --fail-timeout --start-timeout \
           --drop --drop-seed --quiet --seed --episodes --field --fov --drones --reward --set; do
    grep -q -- "^  $o\b" "$W/help" || fail "$p --help does not list $o"
  done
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
expect 2 "method = improved with reward = global" "$BIN/covtrain" "$E1" --drones 9 --out "$W/o"
expect 2 "method = improved with reward = global" "$BIN/covtrain" "$E1" --drones 9 --method improved --reward shaped --out "$W/o"
expect 2 "COV_MAX_DRONES" "$BIN/covtrain" "$E1" --drones 99 --out "$W/o"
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

# ---- the command line of every program ----
cd "$W" || fail "cd $W"
mkdir "$W/cfgdir" "$W/outdir"
printf 'x\n' > "$W/afile"
cp "$W/afile" "$W/afile.before"
NOPE="$W/nope.ini"
NOPE_MSG="$NOPE: cannot open configuration: No such file or directory"
DIR_MSG="$W/cfgdir: is a directory"

# a value that is missing: the option is the last argument
exact_error "covsim check: --starts needs a value" "$BIN/covsim" check "$E1" --starts
exact_error "covsim run: --lcm-url needs a value" "$BIN/covsim" run "$E1" --lcm-url
exact_error "covsim run: --start-timeout needs a value" "$BIN/covsim" run "$E1" --start-timeout
exact_error "covtrain: --out needs a value" "$BIN/covtrain" "$E1" --out
exact_error "covtrain: --seed needs a value" "$BIN/covtrain" "$E1" --out "$W/o" --seed
exact_error "covtrain: --set needs a value" "$BIN/covtrain" "$E1" --out "$W/o" --set
exact_error "covagent: --id needs a value" "$BIN/covagent" "$E1" --id
exact_error "covagent: --fail-timeout needs a value" "$BIN/covagent" --id 0 "$E1" --fail-timeout
exact_error "covrun: --cpu needs a value" "$BIN/covrun" "$E1" --cpu
exact_error "covrun: --episodes needs a value" "$BIN/covrun" "$E1" --episodes
exact_error "covlog: --lcm-url needs a value" "$BIN/covlog" --lcm-url
exact_error "covce: --max-pivots needs a value" "$BIN/covce" --max-pivots
exact_error "covbench ce: --repeats needs a value" "$BIN/covbench" ce --repeats
exact_error "covbench lcm: --repeats needs a value" "$BIN/covbench" lcm --repeats
[ ! -x "$BIN/covvectors" ] || exact_error "covvectors: --name needs a value" "$BIN/covvectors" "$E1" --name

# a bad value: the option and the value named, nothing started or written
exact_error "covsim check: --starts: '0' is not an integer in 1 .. 1000000" \
  "$BIN/covsim" check "$E1" --starts 0
exact_error "covsim run: --resend-ms: 'x' is not an integer in 1 .. 10000" \
  "$BIN/covsim" run "$E1" --resend-ms x
exact_error "covsim run: --run-id: '-3' is not an integer in 0 .. 2^63-1" \
  "$BIN/covsim" run "$E1" --run-id -3
exact_error "covtrain: --eval: 'abc' is not a positive integer" \
  "$BIN/covtrain" "$E1" --out "$W/o" --eval abc
exact_error "covtrain: --checkpoint-every: '-1' is not an integer >= 0" \
  "$BIN/covtrain" "$E1" --out "$W/o" --checkpoint-every -1
exact_error "covtrain: --set 'nokey': expected section.key=value" \
  "$BIN/covtrain" "$E1" --out "$W/o" --set nokey
usage_error "command line (experiment.seed): [experiment] seed: '-1' is not a non-negative integer" \
  "$BIN/covtrain" "$E1" --out "$W/o" --seed -1
usage_error "command line (learning.reward): [learning] reward: 'best' is not one of: global, shaped" \
  "$BIN/covrun" "$E1" --reward best
usage_error "command line (improved.camera): [improved] camera: 'guessed' is not one of: announced, inferred" \
  "$BIN/covtrain" "$E1" --out "$W/o" --method improved --set improved.camera=guessed
usage_error "[improved] camera = inferred needs method = improved and view = 1" \
  "$BIN/covtrain" "$E1" --out "$W/o" --set improved.camera=inferred
usage_error "[improved] camera = inferred needs method = improved and view = 1" \
  "$BIN/covtrain" "$E1" --out "$W/o" --method improved --set improved.camera=inferred --set improved.view=0
usage_error "command line (improved.recent): [improved] recent: 9 is outside 0 .. 8" \
  "$BIN/covtrain" "$E1" --out "$W/o" --method improved --set improved.recent=9
usage_error "[improved] recent = 2 needs method = improved" \
  "$BIN/covtrain" "$E1" --out "$W/o" --set improved.recent=2
exact_error "covagent: --id: 'x' is not a non-negative integer" "$BIN/covagent" --id x "$E1"
exact_error "covagent: --warn-timeout: '-1' is not a positive number of seconds" \
  "$BIN/covagent" --id 0 "$E1" --warn-timeout -1
exact_error "covagent: --drop: '1' is not a fraction in [0, 1)" \
  "$BIN/covagent" --id 0 "$E1" --drop 1
exact_error "covrun: --cpu: 'x' is not a CPU number" "$BIN/covrun" "$E1" --cpu x
exact_error "covrun: --drop: '1.5' is not a fraction in [0, 1)" "$BIN/covrun" "$E1" --drop 1.5
exact_error "covlog: --lcm-url: empty URL" "$BIN/covlog" --lcm-url= "$W/log.lcm"
exact_error "covce: --max-pivots: expected a non-negative integer, got 'abc'" \
  "$BIN/covce" --max-pivots abc
exact_error "covbench ce: --repeats: expected an integer in 1 .. 1000000, got '0'" \
  "$BIN/covbench" ce --repeats 0
exact_error "covbench lcm: --repeats: '99' is not an integer in 1 .. 50" \
  "$BIN/covbench" lcm --repeats 99
[ ! -x "$BIN/covvectors" ] || exact_error "covvectors: --skip: 'x' is not an integer in 0 .. 100000000" \
  "$BIN/covvectors" "$E1" --name n --skip x --steps 1
[ ! -e "$W/o" ] || fail "a refused command line created $W/o"
[ ! -e "$W/log.lcm" ] || fail "a refused command line created $W/log.lcm"

# an ambiguous abbreviation names the candidates; a unique one is the option
exact_error "covtrain: option '--e' is ambiguous: --eval, --episodes (see covtrain --help)" \
  "$BIN/covtrain" "$E1" --out "$W/o" --e 3
expect 0 "" "$BIN/covsim" check "$E1" --sta 5 --fo=30

# operands: one too many, none, an unknown command
exact_error "covtrain: unexpected argument '$E1'" "$BIN/covtrain" "$E1" "$E1" --out "$W/o"
exact_error "covsim check: unexpected argument 'extra'" "$BIN/covsim" check "$E1" extra
exact_error "covagent: unexpected argument 'extra'" "$BIN/covagent" --id 0 "$E1" extra
exact_error "covrun: unexpected argument 'extra'" "$BIN/covrun" "$E1" extra
exact_error "covlog: unexpected argument 'b.lcm'" "$BIN/covlog" a.lcm b.lcm
usage_error "covce: unexpected argument 'game.txt'" "$BIN/covce" game.txt
exact_error "covbench sim: unexpected argument 'extra'" "$BIN/covbench" sim extra
exact_error "covbench oracle: --only nowhere: no such world" "$BIN/covbench" oracle --only nowhere --runs 0
exact_error "covbench oracle: --starts: '0' is not an integer in 1 .. 1000000" "$BIN/covbench" oracle --starts 0
exact_error "covsize: unexpected argument 'extra'" "$BIN/covsize" "$E1" extra
expect 2 "extra: cannot open configuration" "$BIN/covsize" extra
"$BIN/covsize" "$E1" --method improved >"$W/size" || fail "covsize CONFIG"
grep -q "one drone's agent: [0-9]* bytes" "$W/size" || { cat "$W/size"; fail "covsize CONFIG: no agent size"; }
exact_error "covsim check: missing CONFIG (see covsim check --help)" "$BIN/covsim" check
exact_error "covsim run: missing CONFIG (see covsim run --help)" "$BIN/covsim" run --quiet
exact_error "covtrain: missing CONFIG (see covtrain --help)" "$BIN/covtrain" --out "$W/o"
exact_error "covtrain: missing --out DIR (see covtrain --help)" "$BIN/covtrain" "$E1"
exact_error "covagent: missing CONFIG (see covagent --help)" "$BIN/covagent" --id 0
exact_error "covagent: missing --id I (see covagent --help)" "$BIN/covagent" "$E1"
exact_error "covrun: missing CONFIG (see covrun --help)" "$BIN/covrun" --no-logger
exact_error "covlog: missing FILE (see covlog --help)" "$BIN/covlog"
[ ! -x "$BIN/covvectors" ] || exact_error "covvectors: missing CONFIG (see covvectors --help)" \
  "$BIN/covvectors" --name n --skip 0 --steps 1
[ ! -x "$BIN/covvectors" ] || exact_error "covvectors: missing --steps W (see covvectors --help)" \
  "$BIN/covvectors" "$E1" --name n --skip 0
exact_error "covsim: missing command: check, run or fields (see covsim --help)" "$BIN/covsim"
exact_error "covsim: unknown command 'frob' (see covsim --help)" "$BIN/covsim" frob
exact_error "covbench: missing subcommand: sim, ce, lcm, oracle, scale or fields (see covbench --help)" "$BIN/covbench"
usage_error "team sizes 1 .. " "$BIN/covbench" scale --drones 0
usage_error "team sizes 1 .. " "$BIN/covbench" scale --drones 2,x
usage_error "not an integer in 10 .. " "$BIN/covbench" scale --steps 5
exact_error "covbench: unknown subcommand 'frob' (see covbench --help)" "$BIN/covbench" frob
# "--" ends the options; options and operands in any order, whatever
# POSIXLY_CORRECT says
expect 0 "" "$BIN/covsim" check --starts 5 -- "$E1"
expect 0 "" env POSIXLY_CORRECT=1 "$BIN/covsim" check "$E1" --starts 5
exact_error "covsim check: unexpected argument '--starts'" "$BIN/covsim" check -- "$E1" --starts

# an --out (or another output) that cannot be what it names
exact_error "covtrain: --out $W/afile: exists and is not a directory" \
  "$BIN/covtrain" "$E1" --out "$W/afile"
exact_error "covrun: --out $W/afile: exists and is not a directory" \
  "$BIN/covrun" "$E1" --out "$W/afile" --no-logger
exact_error "covtrain: --out $W/none/o: cannot be created: $W/none: No such file or directory" \
  "$BIN/covtrain" "$E1" --out "$W/none/o"
exact_error "covrun: --out $W/afile/o: Not a directory" "$BIN/covrun" "$E1" --out "$W/afile/o"
exact_error "covagent: --ckpt $W/outdir: is a directory" \
  "$BIN/covagent" --id 0 "$E1" --ckpt "$W/outdir"
exact_error "covlog: $W/outdir: is a directory" "$BIN/covlog" "$W/outdir"
[ ! -x "$BIN/covvectors" ] || exact_error "covvectors: --out $W/outdir: is a directory" \
  "$BIN/covvectors" "$E1" --name n --skip 0 --steps 1 --out "$W/outdir"
[ ! -x "$BIN/covvectors" ] || exact_error "covvectors: --check-trainer $W/afile: exists and is not a directory" \
  "$BIN/covvectors" "$E1" --name n --skip 0 --steps 1 --check-trainer "$W/afile"
cmp -s "$W/afile" "$W/afile.before" || fail "$W/afile was changed"

# a CONFIG that is a directory, or is not there
usage_error "covsim: $DIR_MSG" "$BIN/covsim" check "$W/cfgdir"
usage_error "covsim: $DIR_MSG" "$BIN/covsim" run "$W/cfgdir"
usage_error "covtrain: $DIR_MSG" "$BIN/covtrain" "$W/cfgdir" --out "$W/o"
usage_error "covagent: $DIR_MSG" "$BIN/covagent" --id 0 "$W/cfgdir"
usage_error "covrun: $DIR_MSG" "$BIN/covrun" "$W/cfgdir"
[ ! -x "$BIN/covvectors" ] || usage_error "covvectors: $DIR_MSG" \
  "$BIN/covvectors" "$W/cfgdir" --name n --skip 0 --steps 1
usage_error "covsim: $NOPE_MSG" "$BIN/covsim" check "$NOPE"
usage_error "covsim: $NOPE_MSG" "$BIN/covsim" run "$NOPE"
usage_error "covtrain: $NOPE_MSG" "$BIN/covtrain" "$NOPE" --out "$W/o"
usage_error "covagent: $NOPE_MSG" "$BIN/covagent" --id 0 "$NOPE"
usage_error "covrun: $NOPE_MSG" "$BIN/covrun" "$NOPE"
[ ! -x "$BIN/covvectors" ] || usage_error "covvectors: $NOPE_MSG" \
  "$BIN/covvectors" "$NOPE" --name n --skip 0 --steps 1
[ ! -e "$W/o" ] || fail "a refused command line created $W/o"
[ ! -e "$W/runs" ] || fail "a refused command line created $W/runs"

# the attached forms work as the separate ones
"$BIN/covtrain" "$E1" --episodes=3 --out="$W/eq" --set=experiment.seed=4 --quiet >/dev/null ||
  fail "covtrain with --option=value"
grep -qx "seed: 4" "$W/eq/summary.txt" || fail "--set=experiment.seed=4 was not applied"
grep -qx "episodes: 3" "$W/eq/summary.txt" || fail "--episodes=3 was not applied"

# a run resumed in its folder sums up the whole run, as an uninterrupted one
"$BIN/covtrain" "$E1" --episodes 40 --out "$W/res" --quiet >/dev/null || fail "covtrain 40"
"$BIN/covtrain" "$E1" --episodes 80 --resume "$W/res/theta.ckpt" --out "$W/res" --quiet >/dev/null ||
  fail "covtrain --resume"
"$BIN/covtrain" "$E1" --episodes 80 --out "$W/whole" --quiet >/dev/null || fail "covtrain 80"
for k in episodes env_steps convergence_3 convergence_5 greedy_success_80 greedy_ratio_80; do
  a=$(grep "^$k:" "$W/whole/summary.txt"); b=$(grep "^$k:" "$W/res/summary.txt")
  [ -n "$a" ] && [ "$a" = "$b" ] || fail "resumed summary: '$b' against the whole run's '$a'"
done
grep -q "^resumed_at_episode: 40 " "$W/res/summary.txt" || fail "the resumed summary does not say where it was taken up"

# the 3-drone oracle's cache (a table worth a file: 3 drones on 7x7x4) never
# lands in the folder the command runs in
mkdir "$W/here" "$W/runs3"
E6="$(dirname "$E1")/exp6-three-drones.ini"
G744="--set world.size_x=7 --set world.size_y=7 --set world.size_z=4"
( cd "$W/here" && "$BIN/covtrain" "$E6" $G744 --episodes 1 --set world.max_steps=5 \
    --set evaluation.starts=1 --out x --quiet >/dev/null ) || fail "covtrain exp6 --out x"
! ls "$W/here"/oracle-*.dist >/dev/null 2>&1 || fail "the oracle cache was written into the working folder"
ls "$W/here/x"/oracle-*.dist >/dev/null 2>&1 || fail "no oracle cache in DIR for --out x"
"$BIN/covtrain" "$E6" $G744 --episodes 1 --set world.max_steps=5 --set evaluation.starts=1 \
  --out "$W/runs3/s1" --quiet >/dev/null || fail "covtrain exp6 --out runs3/s1"
ls "$W/runs3"/oracle-*.dist >/dev/null 2>&1 || fail "no oracle cache next to the runs"
echo "ok (cli)"

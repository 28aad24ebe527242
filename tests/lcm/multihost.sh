#!/bin/sh
# The system deployed on several hosts, in a private lab: one network
# namespace per process (the simulator, drone 0, drone 1, the recorder), each
# with a veth cable to a bridge (the LAN switch) in a namespace of its own,
# LCM multicast with ttl=1, every process started by hand as on real machines
# (the same CONFIG, --run-id and --lcm-url everywhere):
#   multihost.sh CASE BIN_DIR SOURCE_DIR
# CASE: cut    drone 1's cable is pulled for 3 s mid-run (its switch port
#              down, then up): the simulator names drone 1 as silent, drone 1
#              misses the simulator, the run goes on and equals covtrain
#       rejoin drone 1 is killed (SIGKILL) mid-run and started again in its
#              namespace with --rejoin: the run equals covtrain
#       simrejoin the same with the simulator
# Exits 77 (ctest: skipped) without root or network namespaces. Every
# namespace it creates is removed on exit (their names are unique per run).
set -u -f
CASE=$1; BIN=$2; SRC=$3
# the tests' own programs (covlogcmp, covfuzz, pilcheck): <build>/tests/bin
TBIN="$(dirname "$BIN")/tests/bin"
CFG="$SRC/experiments/exp2-foi.ini"
SHORT="--episodes 200 --set change.episode=100"
GROUP=239.255.76.67; PORT=7667
URL="udpm://$GROUP:$PORT?ttl=1&recv_buf_size=4194304"
RUNID=4242
NODEOPTS="--lcm-url $URL --run-id $RUNID --warn-timeout 1.5"
CUT_CS=300                     # the cut, in hundredths of a second
POLL=${POLL:-0.05}             # poll interval of every wait, in seconds
LIMIT=${LIMIT:-240}            # every wait ends by then (seconds from the start;
                               # under ctest's TIMEOUT, so that the lab is removed)

skip() { echo "multihost.sh: $*: skipped" >&2; exit 77; }
[ "$(id -u)" = 0 ] || skip "needs root (network namespaces)"
command -v ip >/dev/null 2>&1 || skip "no ip (iproute2)"

W=$(mktemp -d /tmp/covtest-mh-XXXXXX) || exit 1
# the run's key, made and shared as README says (every host the same file)
(umask 077; head -c 16 /dev/urandom >"$W/run.key") || exit 1
NODEOPTS="$NODEOPTS --key $W/run.key"
TAG=$(basename "$W")
BR="$TAG-br"
NODES="sim d0 d1 rec"
PIDS=""
cleanup() {
  for p in $PIDS; do kill -KILL "$p" 2>/dev/null; done
  wait 2>/dev/null
  for n in $NODES br; do ip netns del "$TAG-$n" 2>/dev/null; done
  rm -rf "$W"
}
trap cleanup EXIT
trap 'exit 1' INT TERM HUP
show() { # every process's messages
  set +f
  for f in "$W"/*.err; do [ -s "$f" ] && { echo "--- $(basename "$f")"; cat "$f"; }; done >&2
  set -f
}
fail() { echo "FAIL (multihost $CASE): $*" >&2; show; exit 1; }

# the monotonic clock (seconds since boot), in hundredths of a second
now_cs() { read -r up _ </proc/uptime; echo "${up%.*}${up#*.}"; }
DEADLINE=$(( $(now_cs) + 100 * LIMIT ))
# waits until the shell condition $1 holds, until the DEADLINE; $2 names it
wait_for() {
  until eval "$1"; do
    [ "$(now_cs)" -lt "$DEADLINE" ] || fail "timed out waiting for $2"
    sleep "$POLL"
  done
}
alive() { kill -0 "$1" 2>/dev/null; }
# waits for process $1 (named $2) to end and fails unless its status is 0
finished_ok() {
  wait_for "! alive $1" "$2 to finish"
  wait "$1"; rc=$?
  [ $rc -eq 0 ] || fail "$2 exited with status $rc"
}

# --- the lab: a switch and four hosts on 10.76.67.0/24 (inside the lab only)
ip netns add "$BR" 2>/dev/null || skip "cannot create a network namespace"
ip -n "$BR" link add sw type bridge mcast_snooping 0 || skip "no bridge device"
ip -n "$BR" link set sw up || fail "bridge up"
i=1
for n in $NODES; do
  ns="$TAG-$n"
  ip netns add "$ns" || fail "netns $ns"
  # eth0 in the host, port-$n on the switch
  ip -n "$BR" link add "port-$n" type veth peer name eth0 netns "$ns" || skip "no veth device"
  ip -n "$BR" link set "port-$n" master sw up || fail "port-$n"
  ip -n "$ns" link set lo up || fail "lo in $ns"
  ip -n "$ns" addr add "10.76.67.$i/24" dev eth0 || fail "address in $ns"
  ip -n "$ns" link set eth0 up || fail "eth0 in $ns"
  # the interface LCM's multicast goes out of (else: the default route's)
  ip -n "$ns" route add 224.0.0.0/4 dev eth0 || fail "multicast route in $ns"
  i=$((i + 1))
done
# start_in HOST CMD... &: CMD in HOST's namespace, $! its pid (no shell between)
start_in() { ns="$TAG-$1"; shift; exec ip netns exec "$ns" "$@"; }

# --- the reference, then the run as deployed
"$BIN/covtrain" "$CFG" $SHORT --out "$W/ref" --quiet >/dev/null || fail "covtrain"
mkdir "$W/mh"
start_in rec "$BIN/covlog" --lcm-url "$URL" --key "$W/run.key" "$W/mh/log.lcm" 2>"$W/covlog.err" &
LOG=$!; PIDS="$PIDS $LOG"
wait_for '[ -e "$W/mh/log.lcm" ] || ! alive $LOG' "the recorder to listen"
alive $LOG || fail "covlog did not start"
start_in d0 "$BIN/covagent" --id 0 "$CFG" $SHORT $NODEOPTS --ckpt "$W/mh/theta.ckpt" \
  >/dev/null 2>"$W/covagent0.err" &
A0=$!; PIDS="$PIDS $A0"
start_in d1 "$BIN/covagent" --id 1 "$CFG" $SHORT $NODEOPTS >/dev/null 2>"$W/covagent1.err" &
A1=$!; PIDS="$PIDS $A1"
start_in sim "$BIN/covsim" run "$CFG" $SHORT $NODEOPTS >/dev/null 2>"$W/covsim.err" &
SIM=$!; PIDS="$PIDS $SIM"

# mid-run: a quarter of the episodes done (more than half of the steps)
wait_for 'grep -q "covsim: episode 50/200" "$W/covsim.err" || ! alive $SIM' "episode 50"
alive $SIM || fail "the simulator ended before episode 50"

case "$CASE" in
cut)
  ip -n "$BR" link set port-d1 down || fail "cutting drone 1's link"
  end=$(( $(now_cs) + CUT_CS ))
  while [ "$(now_cs)" -lt "$end" ]; do
    alive $SIM || fail "the simulator ended during the cut"
    sleep "$POLL"
  done
  ip -n "$BR" link set port-d1 up || fail "restoring drone 1's link"
  alive $SIM || fail "the run ended during the cut (not mid-run)"
  ;;
simrejoin)
  kill -KILL $SIM
  wait $SIM 2>/dev/null
  start_in sim "$BIN/covsim" run "$CFG" $SHORT $NODEOPTS --rejoin >/dev/null 2>"$W/covsim-rejoin.err" &
  SIM=$!; PIDS="$PIDS $SIM"
  ;;
rejoin)
  kill -KILL $A1
  wait $A1 2>/dev/null
  start_in d1 "$BIN/covagent" --id 1 "$CFG" $SHORT $NODEOPTS --rejoin >/dev/null 2>"$W/covagent1-rejoin.err" &
  A1=$!; PIDS="$PIDS $A1"
  ;;
*)
  fail "unknown case"
  ;;
esac

finished_ok $SIM "covsim run"
finished_ok $A0 "covagent 0"
finished_ok $A1 "covagent 1"
kill -INT $LOG
finished_ok $LOG "covlog"

case "$CASE" in
cut)
  grep -q "^covsim: drone 1 silent for" "$W/covsim.err" || fail "the simulator did not name drone 1"
  ! grep -q "drone 0 silent" "$W/covsim.err" || fail "the simulator named drone 0"
  grep -q "^covagent 1: no word from the simulator" "$W/covagent1.err" ||
    fail "drone 1 did not report the silence of the simulator"
  ! grep -q "no word from the simulator" "$W/covagent0.err" ||
    fail "drone 0 reported a silence it did not have"
  ;;
rejoin)
  grep -q "^covagent 1: rejoined at episode [0-9]* step [0-9]* with the learning state of drone 0" \
    "$W/covagent1-rejoin.err" || fail "drone 1 did not rejoin"
  ;;
simrejoin)
  grep -q "^covsim: recovered at episode [0-9]* step [0-9]* from the drones' last state" \
    "$W/covsim-rejoin.err" || fail "the simulator did not recover the run"
  ;;
esac
"$TBIN/covlogcmp" "$W/ref/log.lcm" "$W/mh/log.lcm" || fail "the log differs from covtrain's"
cmp "$W/ref/theta.ckpt" "$W/mh/theta.ckpt" || fail "theta differs from covtrain's"
[ "${VERBOSE:-0}" = 1 ] && show
echo "ok (multihost $CASE)"

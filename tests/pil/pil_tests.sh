#!/bin/sh
# Processor-in-the-loop runs, by ctest inside a private network namespace
# (netns.sh): covrun --pil 1 runs drone 1 as the Cortex-M4F firmware under
# QEMU (covbridge), the simulator and drone 0 on the host; the episode log
# and every checkpointed theta must equal covtrain's bit for bit, and so
# must the final theta the firmware itself publishes (pilcheck).
#   pil_tests.sh CASE BIN_DIR SOURCE_DIR
# The runs are as short as what they prove allows: experiment 1 with its
# episodes capped at 400 steps (--set world.max_steps=400: some end capped,
# some by success), 3 episodes (about 700 env steps), unless said otherwise;
# the long-* cases (ctest label long, run by CI) are the long runs.
# CASE: global (3 episodes: capped and successful ones, the episode
#       boundaries, the end of the run) | shaped (the shaped
#       reward, 5 episodes uncapped: the LP runs on the target 13 times) |
#       corrupt (2% of the serial
#       frames get a flipped bit, both directions: detected, dropped,
#       recovered by the protocol's retransmission) | killed (the bridge
#       killed mid-run with --max-restarts 0: the run ends with status 1 and
#       a message, QEMU and every other process with it) | fwrejoin (the
#       bridge killed mid-run: covrun starts it again, the new firmware
#       rejoins with the learning state drone 0 sends it over the serial
#       line; then, once it has, its QEMU killed, as a flight computer
#       losing power: the bridge dies with it, is started again, and a
#       third firmware rejoins; the result is still covtrain's) |
#       rejoin (drone 0, on the host, killed mid-run: covrun restarts it and
#       it rejoins with the learning state the firmware sends it over the
#       serial line; the result is still covtrain's) | resume (covrun --pil
#       stopped with Ctrl-C after a checkpoint, then covrun --resume DIR
#       --pil 1: drone 0 resumes from the checkpoint, the firmware boots
#       empty and rejoins from it; theta and the joined log are covtrain's;
#       4 episodes, a checkpoint after each) | refused (a theta beyond the
#       firmware's maxima: it says what does not fit and both sizes, covrun
#       exits 2, no checkpoint) | forged (forged and replayed messages on
#       the run's buses: rejected by the bridge) |
#       long-global, long-shaped (the whole of experiment 1, 500 episodes
#       uncapped, as the paper has it: the figures of docs/porting.md) |
#       long-corrupt (50 episodes uncapped, 2% corrupted) | long-resume (12
#       episodes uncapped, a checkpoint every 2)
set -u
CASE=$1; BIN=$2; SRC=$3
# the tests' own programs (covlogcmp, covfuzz, pilcheck): <build>/tests/bin
TBIN="$(dirname "$BIN")/tests/bin"
CFG="$SRC/experiments/exp1-baseline.ini"
SHORT="--episodes 3 --set world.max_steps=400"
# the network of the forged case, given to the run and to covfuzz alike
URL="udpm://239.255.76.67:7671?ttl=0&recv_buf_size=4194304"
W=$(mktemp -d /tmp/covtest-pil-XXXXXX)
trap 'rm -rf "$W"' EXIT
fail() { echo "FAIL (pil $CASE): $*" >&2; exit 1; }
# Every wait below polls a condition every $POLL seconds under a deadline
# that only bounds a hang (as in tests/lcm/lcm_tests.sh): no fixed delays.
POLL=0.05
[ -f "$BIN/covpil-m4.elf" ] || fail "no firmware $BIN/covpil-m4.elf"
# wait_going RUN: until the firmware is booted and the log grows (60 s at most)
wait_going() {
  end=$(( $(date +%s) + 60 ))
  until grep -q "booted" "$W/out.txt" && [ "$(cat "$W"/pil/log.lcm 2>/dev/null | wc -c)" -gt 100000 ]; do
    kill -0 "$1" 2>/dev/null || { cat "$W/out.txt"; fail "the run ended before the kill"; }
    [ "$(date +%s)" -lt $end ] || { kill "$1"; fail "the run did not get going"; }
    sleep "$POLL"
  done
}
# link_clean: on a link nothing corrupts, both ends rebuilt their deltas
# and none was dropped (the delta frames are in use, and sound)
link_clean() {
  grep -Eq "^serial_deltas_rebuilt: [1-9][0-9]* by the target, [1-9][0-9]* by the bridge; dropped without their base or broken: 0 by the target, 0 by the bridge$" "$1" \
    || { grep serial "$1"; fail "the delta frames were not used on both sides, or some were dropped"; }
}
if [ "$CASE" = refused ]; then
  # a run beyond the firmware's maxima (method = improved on experiment 1:
  # its pairs' joint cells): the firmware says what does not fit and by how
  # much, covrun stops every process with status 2 and writes no checkpoint
  # shellcheck disable=SC2086  # SHORT holds several arguments
  "$BIN/covrun" "$CFG" --method improved $SHORT --pil 1 --out "$W/pil" >"$W/out.txt" 2>&1
  rc=$?
  [ $rc -eq 2 ] || { cat "$W/out.txt"; fail "covrun --pil 1 beyond the firmware's maxima: status $rc, expected 2"; }
  line=$(grep "the firmware refused drone 1 of $CFG: theta of this method, team and grid needs" "$W/out.txt") \
    || { cat "$W/out.txt"; fail "the refusal does not say what does not fit"; }
  need=$(printf '%s\n' "$line" | sed -n 's/.* needs \([0-9][0-9]*\) entries a drone; this firmware.s COV_THETA_MAX is \([0-9][0-9]*\) .*/\1/p')
  max=$(printf '%s\n' "$line" | sed -n 's/.* needs \([0-9][0-9]*\) entries a drone; this firmware.s COV_THETA_MAX is \([0-9][0-9]*\) .*/\2/p')
  [ -n "$need" ] && [ -n "$max" ] && [ "$need" -gt "$max" ] || fail "the sizes named are not a theta over the maximum: $line"
  [ ! -e "$W/pil/theta.ckpt" ] || fail "a checkpoint was written for a run that never started"
  grep -q "this process wrote no checkpoint" "$W/out.txt" || { cat "$W/out.txt"; fail "drone 0 does not say that no checkpoint was written"; }
  echo "ok (pil $CASE)"
  exit 0
fi
if [ "$CASE" = rejoin ] || [ "$CASE" = fwrejoin ]; then
  # shellcheck disable=SC2086  # SHORT holds several arguments
  "$BIN/covtrain" "$CFG" $SHORT --out "$W/ref" --quiet >/dev/null || fail "covtrain"
  # shellcheck disable=SC2086
  "$BIN/covrun" "$CFG" $SHORT --pil 1 --out "$W/pil" >"$W/out.txt" 2>&1 &
  RUN=$!
  wait_going $RUN
  if [ "$CASE" = rejoin ]; then
    victim=$(pgrep -P $RUN -f "covagent --id 0") || fail "no covagent 0 child"
  else
    victim=$(pgrep -P $RUN -f covbridge) || fail "no covbridge child"
    QE=$(pgrep -P "$victim") || fail "no QEMU under covbridge"
  fi
  kill -KILL "$victim"
  if [ "$CASE" = fwrejoin ]; then
    # the new firmware rejoined and the run went on: now its QEMU dies
    end=$(( $(date +%s) + 60 ))
    until grep -q "covbridge 1: firmware: rejoined at episode" "$W/out.txt"; do
      kill -0 $RUN 2>/dev/null || { cat "$W/out.txt"; fail "the run ended before the firmware rejoined"; }
      [ "$(date +%s)" -lt $end ] || { kill $RUN; fail "the firmware did not rejoin"; }
      sleep "$POLL"
    done
    grown=$(( $(cat "$W"/pil/log.lcm | wc -c) + 20000 ))
    until [ "$(cat "$W"/pil/log.lcm | wc -c)" -gt $grown ]; do
      kill -0 $RUN 2>/dev/null || { cat "$W/out.txt"; fail "the run ended before QEMU's kill"; }
      [ "$(date +%s)" -lt $end ] || { kill $RUN; fail "the run did not go on after the rejoin"; }
      sleep "$POLL"
    done
    BR2=$(pgrep -P $RUN -f covbridge) || fail "no second covbridge child"
    QE2=$(pgrep -P "$BR2") || fail "no QEMU under the second covbridge"
    kill -KILL "$QE2"
  fi
  wait $RUN
  rc=$?
  [ $rc -eq 0 ] || { cat "$W/out.txt"; fail "covrun exit status $rc, expected 0"; }
  if [ "$CASE" = rejoin ]; then
    grep -q "covagent 0: rejoined at episode [0-9]* step [0-9]* with the learning state of drone 1" "$W/out.txt" \
      || { cat "$W/out.txt"; fail "drone 0 did not rejoin from the firmware's state"; }
  else
    grep -q "covbridge 1: QEMU was killed by signal 9: the drone is down" "$W/out.txt" \
      || { cat "$W/out.txt"; fail "the bridge did not take QEMU's death for the drone's"; }
    [ "$(grep -c "covbridge 1 was killed by signal 9; restarting it" "$W/out.txt")" -eq 2 ] \
      || { cat "$W/out.txt"; fail "the bridge was not restarted twice (its kill, QEMU's)"; }
    [ "$(grep -c "covbridge 1: firmware: rejoined at episode [0-9]* step [0-9]* with the learning state of drone 0" "$W/out.txt")" -eq 2 ] \
      || { cat "$W/out.txt"; fail "the firmware did not rejoin twice"; }
    kill -0 "$QE" 2>/dev/null && [ "$(sed -n 's/^State:[[:space:]]*\([A-Z]\).*/\1/p' /proc/$QE/status 2>/dev/null)" != Z ] \
      && fail "the first QEMU was left behind"
  fi
  "$TBIN/covlogcmp" "$W/ref/log.lcm" "$W/pil/log.lcm" || fail "the log differs from covtrain's after the rejoin"
  cmp "$W/ref/theta.ckpt" "$W/pil/theta.ckpt" || fail "the checkpoint differs from covtrain's after the rejoin"
  echo "ok (pil $CASE)"
  exit 0
fi
if [ "$CASE" = resume ] || [ "$CASE" = long-resume ]; then
  if [ "$CASE" = resume ]; then
    RARGS="--episodes 4 --set world.max_steps=400"; EVERY=1
  else
    RARGS="--episodes 12"; EVERY=2
  fi
  # shellcheck disable=SC2086  # RARGS holds several arguments
  "$BIN/covtrain" "$CFG" $RARGS --out "$W/ref" --quiet >/dev/null || fail "covtrain"
  # shellcheck disable=SC2086
  "$BIN/covrun" "$CFG" $RARGS --pil 1 --checkpoint-every $EVERY --out "$W/pil" >"$W/out.txt" 2>&1 &
  RUN=$!
  end=$(( $(date +%s) + 120 ))
  until [ -s "$W/pil/theta.ckpt" ]; do
    kill -0 $RUN 2>/dev/null || { cat "$W/out.txt"; fail "the run ended before its first checkpoint"; }
    [ "$(date +%s)" -lt $end ] || { kill $RUN; fail "no checkpoint"; }
    sleep "$POLL"
  done
  kill -INT $RUN
  wait $RUN
  rc=$?
  [ $rc -eq 130 ] || { cat "$W/out.txt"; fail "covrun exit status $rc after Ctrl-C, expected 130"; }
  first_fig=$(cat "$W/pil/target.txt" 2>/dev/null || true)
  "$BIN/covrun" --resume "$W/pil" --pil 1 >"$W/out2.txt" 2>&1 || { cat "$W/out2.txt"; fail "covrun --resume --pil 1"; }
  # the first part's target figures stay; the resumed part's go beside them
  if [ -n "$first_fig" ]; then
    [ "$(cat "$W/pil/target.txt")" = "$first_fig" ] || fail "the resumed run replaced the first part's target.txt"
    [ -s "$W/pil/target.1.txt" ] || fail "no target.1.txt for the resumed part"
  fi
  grep -q "covbridge 1: firmware: rejoined at episode [1-9][0-9]* step 0 with the learning state of drone 0" "$W/out2.txt" \
    || { cat "$W/out2.txt"; fail "the firmware did not rejoin at the checkpoint's episode"; }
  cmp "$W/ref/theta.ckpt" "$W/pil/theta.ckpt" || fail "the resumed run's theta differs from covtrain's"
  cat "$W"/pil/log.lcm "$W"/pil/log.[0-9]*.lcm >"$W/joined.lcm"
  "$TBIN/covlogcmp" "$W/ref/log.lcm" "$W/joined.lcm" || fail "the joined log differs from covtrain's"
  echo "ok (pil $CASE)"
  exit 0
fi
if [ "$CASE" = killed ]; then
  # shellcheck disable=SC2086
  "$BIN/covrun" "$CFG" $SHORT --pil 1 --max-restarts 0 --out "$W/pil" >"$W/out.txt" 2>&1 &
  RUN=$!
  wait_going $RUN
  BR=$(pgrep -P $RUN -f covbridge) || fail "no covbridge child"
  QE=$(pgrep -P "$BR") || fail "no QEMU under covbridge"
  kids=$(pgrep -P $RUN)
  kill -KILL "$BR"
  wait $RUN
  rc=$?
  [ $rc -eq 1 ] || { cat "$W/out.txt"; fail "covrun exit status $rc, expected 1"; }
  grep -q "covbridge 1 was killed by signal 9, with no restart left (--max-restarts 0 a minute); giving up" "$W/out.txt" || { cat "$W/out.txt"; fail "message"; }
  end=$(( $(date +%s) + 30 ))
  for p in $QE $kids; do
    while kill -0 "$p" 2>/dev/null && [ "$(sed -n 's/^State:[[:space:]]*\([A-Z]\).*/\1/p' /proc/$p/status 2>/dev/null)" != Z ]; do
      [ "$(date +%s)" -lt $end ] || fail "process $p left behind"
      sleep "$POLL"
    done
  done
  echo "ok (pil $CASE)"
  exit 0
fi
case "$CASE" in
global)       ARGS="$SHORT"; EXTRA="" ;;
shaped)       ARGS="--episodes 5 --reward shaped"; EXTRA="" ;;
corrupt)      ARGS="$SHORT"; EXTRA="--pil-corrupt 0.02" ;;
# forged and replayed messages on the run's buses (covfuzz --forge): the
# bridge rejects them before the serial line, the run equals covtrain
forged)       ARGS="$SHORT"; EXTRA="--lcm-url $URL" ;;
long-global)  ARGS="--episodes 500"; EXTRA="" ;;
long-shaped)  ARGS="--episodes 500 --reward shaped"; EXTRA="" ;;
long-corrupt) ARGS="--episodes 50"; EXTRA="--pil-corrupt 0.02" ;;
*) fail "unknown case" ;;
esac
"$BIN/covtrain" "$CFG" $ARGS --out "$W/ref" --quiet >/dev/null || fail "covtrain"
FZ=
if [ "$CASE" = forged ]; then
  "$TBIN/covfuzz" --lcm-url "$URL" --forge --seconds 600 --rate 1000 >"$W/fuzz.txt" 2>&1 &
  FZ=$!
fi
"$BIN/covrun" "$CFG" $ARGS --pil 1 $EXTRA --out "$W/pil" >"$W/out.txt" 2>&1
rc=$?
[ -n "$FZ" ] && kill $FZ 2>/dev/null
[ $rc -eq 0 ] || { cat "$W/out.txt"; fail "covrun --pil 1"; }
"$TBIN/covlogcmp" "$W/ref/log.lcm" "$W/pil/log.lcm" || { cat "$W/out.txt"; fail "the PIL run's log differs from covtrain's"; }
cmp "$W/ref/theta.ckpt" "$W/pil/theta.ckpt" || fail "the PIL run's checkpoint differs from covtrain's"
"$TBIN/pilcheck" "$W/pil/log.lcm" "$W/ref/theta.ckpt" 1 "$(cat "$W/pil/run.id")" || fail "the firmware's final theta differs"
# the target's figures: one decision per env step, counted on the target
T="$W/pil/target.txt"
[ -s "$T" ] || { cat "$W/out.txt"; fail "no target figures"; }
cat "$T"
steps=$(sed -n 's/^env_steps: //p' "$W/ref/summary.txt")
grep -q "^target_decisions: $steps$" "$T" || fail "target_decisions is not the run's $steps env steps"
med=$(sed -n 's/^target_insn_per_decision_median: //p' "$T")
max=$(sed -n 's/^target_insn_per_decision_max: //p' "$T")
[ "${med:-0}" -gt 0 ] && [ "$max" -ge "$med" ] || fail "instruction counts missing or inconsistent"
hw=$(sed -n 's/^target_stack_high_water: //p' "$T")
[ "${hw:-0}" -gt 0 ] && [ "$hw" -lt "$(sed -n 's/^target_stack_size: //p' "$T")" ] || fail "stack high-water mark"
grep -q "^target figures" "$W/out.txt" || fail "covrun did not report the target's figures"
case "$CASE" in
*corrupt) ;;
*) link_clean "$T" ;;
esac
case "$CASE" in
*shaped)
  lp=$(sed -n 's/^target_lp_decisions: //p' "$T")
  want=$(sed -n 's/^lp_solves: //p' "$W/ref/summary.txt")
  [ "$lp" = "$want" ] || fail "the target ran the LP $lp times, covtrain $want"
  [ "$lp" -gt 0 ] || fail "no LP ran on the target (the test proves nothing)"
  ;;
forged)
  n=$(sed -n 's/^bridge_rejected_messages: //p' "$T")
  [ "${n:-0}" -gt 0 ] || fail "the bridge rejected no forged message (the test proves nothing)"
  n=$(sed -n 's/^rejected_messages: //p' "$W/pil/summary.txt")
  [ "${n:-0}" -gt 0 ] || fail "the summary counts no rejected message"
  ;;
*corrupt)
  n=$(sed -n 's/^serial_frames_corrupted_on_purpose: //p' "$T")
  [ "${n:-0}" -gt 0 ] || fail "no frame was corrupted"
  # detected in both directions: by the target and by the bridge
  grep -Eq "^serial_frames_to_target: .*; [1-9][0-9]* crc|^serial_frames_to_target: .* [1-9][0-9]* cobs" "$T" \
    || fail "no corrupted frame to the target was detected"
  grep -Eq "^serial_frames_from_target: .* [1-9][0-9]* crc|^serial_frames_from_target: .* [1-9][0-9]* cobs" "$T" \
    || fail "no corrupted frame from the target was detected"
  ;;
esac
echo "ok (pil $CASE)"

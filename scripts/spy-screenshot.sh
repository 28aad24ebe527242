#!/usr/bin/env bash
# Regenerates docs/figures/lcm-spy.png: lcm-spy (tools/covspy) on a live
# covrun, in a private network namespace, under Xvfb. Needs root; installs
# what is missing (Xvfb, ImageMagick's import and convert) through
# scripts/setup.sh --spy. Whatever fails, the Xvfb, lcm-spy (java) and covrun
# it started are stopped (a trap), and the temporary files removed.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
if ! command -v import >/dev/null || ! command -v Xvfb >/dev/null || [ ! -x build/bin/covrun ]; then
  echo "spy-screenshot: installing what is missing (scripts/setup.sh --spy)"
  bash scripts/setup.sh --spy
fi
for t in import convert Xvfb; do
  command -v "$t" >/dev/null || { echo "spy-screenshot: $t is missing (apt-get install imagemagick xvfb)" >&2; exit 1; }
done
exec bash scripts/netns.sh bash -c '
  set -euo pipefail
  TMP="$(mktemp -d)"
  pids=()
  cleanup() {
    local rc=$?
    for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null || true; done
    for p in "${pids[@]}"; do
      for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
      kill -KILL "$p" 2>/dev/null || true
      wait "$p" 2>/dev/null || true
    done
    rm -rf "$TMP"
    [ $rc -eq 0 ] || echo "spy-screenshot: failed (exit $rc); Xvfb, lcm-spy and covrun stopped" >&2
    exit $rc
  }
  trap cleanup EXIT
  trap "exit 130" INT TERM
  # waits (polling under a deadline) for a condition
  until_ok() { local what=$1 end=$(( $(date +%s) + $2 )); shift 2
    until "$@" >/dev/null 2>&1; do
      [ "$(date +%s)" -lt "$end" ] || { echo "spy-screenshot: no $what within the deadline" >&2; return 1; }
      sleep 0.1
    done; }
  Xvfb :77 -screen 0 1400x900x24 >"$TMP/xvfb.log" 2>&1 & pids+=($!)
  export DISPLAY=:77
  until_ok "X display :77" 20 test -S /tmp/.X11-unix/X77
  tools/covspy >"$TMP/spy.log" 2>&1 & pids+=($!)
  # lcm-spy has joined the multicast group once the namespace has a membership
  until_ok "lcm-spy on the group" 60 sh -c "ip -4 maddr show dev lo | grep -v 224.0.0.1 | grep -q inet"
  build/bin/covrun experiments/exp5-fov-foi3.ini --out "$TMP/run" --quiet \
    --episodes 3000 >"$TMP/run.log" 2>&1 & RUN=$!; pids+=($RUN)
  # let lcm-spy list the channels and their rates for a few seconds of traffic
  until_ok "COV_EPISODE traffic" 60 test -s "$TMP/run/log.lcm"
  sleep 8
  import -window root "$TMP/full.png"
  convert "$TMP/full.png" -crop 800x600+0+0 +repage docs/figures/lcm-spy.png
  echo "wrote docs/figures/lcm-spy.png"'

#!/usr/bin/env bash
# Regenerates docs/figures/lcm-spy.png: lcm-spy (tools/covspy) on a live
# covrun, in a private network namespace, under Xvfb. Needs root; installs
# what is missing (Xvfb, ImageMagick's import and convert) through
# scripts/setup.sh --spy. Whatever fails, the Xvfb, lcm-spy (java) and covrun
# it started are stopped (a trap), and the temporary files removed.
# The run goes on one bus (covrun --one-bus: by default COV_STATE and
# COV_ACTION have ports of their own, which lcm-spy does not listen to) and
# is still running when the picture is taken: every channel is checked to
# carry traffic just before it (else exit 1).
#   bash scripts/spy-screenshot.sh [OUT.png]   (default docs/figures/lcm-spy.png)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="${1:-$ROOT/docs/figures/lcm-spy.png}"
case "$OUT" in /*) ;; *) OUT="$PWD/$OUT" ;; esac
case "$OUT" in *.png) ;; *) echo "spy-screenshot: $OUT: the output must be a .png file" >&2; exit 2 ;; esac
if [ $# -gt 0 ] && [ -e "$OUT" ]; then
  echo "spy-screenshot: $OUT exists: refusing to overwrite it (name a new file)" >&2; exit 2
fi
cd "$ROOT"
if ! command -v import >/dev/null || ! command -v Xvfb >/dev/null || [ ! -x build/bin/covrun ] \
   || [ ! -x .venv/bin/python ]; then
  echo "spy-screenshot: installing what is missing (scripts/setup.sh --spy)"
  bash scripts/setup.sh --spy
fi
for t in import convert Xvfb; do
  command -v "$t" >/dev/null || { echo "spy-screenshot: $t is missing (apt-get install imagemagick xvfb)" >&2; exit 1; }
done
export SPY_OUT="$OUT"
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
  # a free display (another X server on :77 would have been photographed)
  Xvfb -displayfd 3 -screen 0 1400x900x24 3>"$TMP/display" >"$TMP/xvfb.log" 2>&1 & pids+=($!)
  until_ok "X display" 20 test -s "$TMP/display"
  export DISPLAY=":$(head -n1 "$TMP/display")"
  tools/covspy >"$TMP/spy.log" 2>&1 & pids+=($!)
  # lcm-spy has joined the multicast group once the namespace has a membership
  until_ok "lcm-spy on the group" 60 sh -c "ip -4 maddr show dev lo | grep -v 224.0.0.1 | grep -q inet"
  # every channel on the bus lcm-spy listens to; far more episodes than the
  # picture needs (the trap stops the run after it)
  build/bin/covrun experiments/exp5-fov-foi3.ini --out "$TMP/run" --quiet --one-bus \
    --episodes 1000000 >"$TMP/run.log" 2>&1 & RUN=$!; pids+=($RUN)
  # let lcm-spy list the channels and their rates for a few seconds of traffic
  until_ok "COV_EPISODE traffic" 60 test -s "$TMP/run/log.lcm"
  sleep 8
  # what lcm-spy hears now: the run is live and every channel on its bus
  .venv/bin/python -c "
import sys, time, lcm
seen = {}
lc = lcm.LCM()
lc.subscribe(\".*\", lambda ch, data: seen.__setitem__(ch, seen.get(ch, 0) + 1))
end = time.monotonic() + 1.0
while time.monotonic() < end:
    lc.handle_timeout(100)
print(\"spy-screenshot: channels on the bus:\", \" \".join(f\"{c}={n}\" for c, n in sorted(seen.items())))
miss = [c for c in (\"COV_STATE\", \"COV_ACTION\", \"COV_EPISODE\") if not seen.get(c)]
if miss:
    sys.exit(\"spy-screenshot: no \" + \", \".join(miss) + \" traffic on the bus lcm-spy listens to\")
"
  import -window root "$TMP/full.png"
  kill -0 "$RUN" 2>/dev/null || { echo "spy-screenshot: the run ended before the picture" >&2; exit 1; }
  convert "$TMP/full.png" -crop 800x600+0+0 +repage "$TMP/spy.png"
  mv "$TMP/spy.png" "$SPY_OUT"
  echo "wrote $SPY_OUT"'

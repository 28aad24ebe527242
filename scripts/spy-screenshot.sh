#!/usr/bin/env bash
# Regenerates docs/figures/lcm-spy.png: lcm-spy (tools/covspy) on a live
# covrun, in a private network namespace, under Xvfb. Needs root, xvfb and
# imagemagick (apt-get install xvfb imagemagick).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
exec bash scripts/netns.sh bash -c '
  set -e
  Xvfb :77 -screen 0 1400x900x24 >/dev/null 2>&1 & XV=$!
  sleep 1; export DISPLAY=:77
  tools/covspy >/dev/null 2>&1 & SPY=$!
  sleep 4
  build/bin/covrun experiments/exp5-fov-foi3.ini --out /tmp/covspy-run --force --quiet \
    --episodes 3000 >/dev/null 2>&1 & RUN=$!
  sleep 9
  import -window root /tmp/covspy-full.png
  kill -INT $RUN; wait $RUN || true
  kill $SPY $XV
  convert /tmp/covspy-full.png -crop 800x600+0+0 +repage docs/figures/lcm-spy.png
  echo "wrote docs/figures/lcm-spy.png"'

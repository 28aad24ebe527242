#!/usr/bin/env bash
# The README's test command: installs and builds what is missing, then runs
# every test: ctest (build/, what the release test preset runs: labels unit,
# integration and target, not long) and the tools' pytest suite.
#
# In two phases: first the target tests (the firmware under QEMU, processor
# in the loop), which compute and are slowed down by anything beside them;
# then the unit and integration tests with pytest beside them: most
# integration tests wait (on messages, resends, a program's start) more than
# they compute, pytest's time is mostly its programs' CPU, so side by side
# they fill the cores where one after the other left them half idle.
# pytest's output is kept and printed after ctest's; the exit status is 1 if
# any test failed.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
bash scripts/setup.sh

PY=""
PYLOG=""
stop_pytest() {
  if [ -n "$PY" ]; then
    kill -TERM "$PY" 2>/dev/null || true
    wait "$PY" 2>/dev/null || true
    PY=""
  fi
  [ -z "$PYLOG" ] || rm -f "$PYLOG"
}
trap stop_pytest EXIT
trap 'echo "test.sh: interrupted" >&2; exit 130' INT TERM

rc=0
echo "== ctest (release): the target tests (label target)"
ctest --test-dir build -j2 --output-on-failure -L '^target$' || rc=1

if [ -d tests/python ] && ls tests/python/test_*.py >/dev/null 2>&1; then
  PYLOG="$(mktemp "${TMPDIR:-/tmp}/covtest-pytest-XXXXXX")"
  echo "== pytest: the Python tools (beside the next ctest; its output follows ctest's)"
  # two workers (pytest-xdist): most of these tests wait on a program they run.
  # (setup.sh has just built everything: experiments/reproduce.sh, which
  # some of them run, finds the build up to date and builds nothing)
  COV_BUILD_DIR="$ROOT/build" .venv/bin/python -m pytest -q -n 2 tests/python >"$PYLOG" 2>&1 &
  PY=$!
fi

echo "== ctest (release): the unit and integration tests"
# (not the preset: with it ctest 3.25 took -LE in place of the preset's
# exclusion of long, and left target in)
ctest --test-dir build -j2 --output-on-failure -LE '^(target|long)$' || rc=1

if [ -n "$PY" ]; then
  pyrc=0
  wait "$PY" || pyrc=$?
  PY=""
  echo "== pytest: the Python tools"
  cat "$PYLOG"
  [ "$pyrc" -eq 0 ] || rc=1
fi
exit $rc

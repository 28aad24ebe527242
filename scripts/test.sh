#!/usr/bin/env bash
# The README's test command: installs and builds what is missing, then runs
# every test: ctest (labels unit and integration) and the tools' pytest suite.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
bash scripts/setup.sh

echo "== ctest (release): unit and integration tests"
ctest --preset release -j2

if [ -d tests/python ] && ls tests/python/test_*.py >/dev/null 2>&1; then
  echo "== pytest: the Python tools"
  # two workers (pytest-xdist): most of these tests wait on a program they run
  COV_BUILD_DIR="$ROOT/build" .venv/bin/python -m pytest -q -n 2 tests/python
fi

#!/usr/bin/env bash
# The port's target tests: configures, builds and runs ctest (label target)
# for each preset, under QEMU with semihosting (mps2-an386 for the Cortex-M4F
# presets, mps2-an500 for the Cortex-M7 ones), then prints the figures (footprint,
# instructions per decision).
#
#   port/run-target-tests.sh [PRESET ...]
#       (default: cortex-m4 cortex-m4-3d cortex-m4-lpf cortex-m7 cortex-m7-swarm)
#
# Needs cmake, ninja, gcc-arm-none-eabi, libnewlib-arm-none-eabi and
# qemu-system-arm (Debian 12 packages); installs the missing ones when run
# as root, as scripts/setup.sh does. Takes about a minute on 2 cores.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

PRESETS=("$@")
[ ${#PRESETS[@]} -gt 0 ] || PRESETS=(cortex-m4 cortex-m4-3d cortex-m4-lpf cortex-m7 cortex-m7-swarm)

PKGS=(cmake ninja-build gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "run-target-tests: missing packages: ${missing[*]} (sudo apt-get install ${missing[*]})" >&2
    exit 1
  fi
  echo "run-target-tests: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
for board in mps2-an386 mps2-an500; do
  qemu-system-arm -M help | grep -q "^$board" || {
    echo "run-target-tests: this qemu-system-arm has no $board board" >&2; exit 1; }
done
for cpu in "cortex-m4 -mfpu=fpv4-sp-d16" "cortex-m7 -mfpu=fpv5-d16"; do
  # shellcheck disable=SC2086  # cpu holds two flags
  libc="$(arm-none-eabi-gcc -mcpu=$cpu -mthumb -mfloat-abi=hard -print-file-name=libc.a)"
  [ -f "$libc" ] || { echo "run-target-tests: newlib for $cpu hard float not found" \
                           "(libnewlib-arm-none-eabi)" >&2; exit 1; }
done

status=0
for preset in "${PRESETS[@]}"; do
  echo "== $preset: configure, build"
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset"
  echo "== $preset: ctest (label target, under qemu-system-arm)"
  if ! ctest --preset "$preset" -j2; then
    status=1
  fi
  case "$preset" in                      # binaryDir of the preset
    cortex-m4) dir="$ROOT/build-m4" ;;
    cortex-m4-3d) dir="$ROOT/build-m4-3d" ;;
    cortex-m4-lpf) dir="$ROOT/build-m4-lpf" ;;
    cortex-m7) dir="$ROOT/build-m7" ;;
    cortex-m7-swarm) dir="$ROOT/build-m7-swarm" ;;
    *) dir="" ;;
  esac
  log="$dir/Testing/Temporary/LastTest.log"
  if [ -f "$log" ]; then
    echo "== $preset: figures"
    grep -E '^(footprint|covvectors-m4:|covswarm-m7:|sizeof\(cov_agent\) |run |  (steps|final|insn|result|LP|single|arrivals|memory|  bytes|one drone|build maxima)|bench|counter|arithmetic|stack high)' "$log" \
      | grep -v '^footprint.*(text data bss' || true
  fi
done
exit $status

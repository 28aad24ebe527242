#!/usr/bin/env bash
# The Cortex-M4F port's target tests: configures, builds and runs ctest
# (label target) for each preset, under QEMU's mps2-an386 with semihosting,
# then prints the figures (footprint, instructions per decision).
#
#   port/run-target-tests.sh [PRESET ...]   (default: cortex-m4 cortex-m4-3d)
#
# Needs cmake, ninja, gcc-arm-none-eabi, libnewlib-arm-none-eabi and
# qemu-system-arm (Debian 12 packages); installs the missing ones when run
# as root, as scripts/setup.sh does. Takes about a minute on 2 cores.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

PRESETS=("$@")
[ ${#PRESETS[@]} -gt 0 ] || PRESETS=(cortex-m4 cortex-m4-3d)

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
qemu-system-arm -M help | grep -q '^mps2-an386' || {
  echo "run-target-tests: this qemu-system-arm has no mps2-an386 board" >&2; exit 1; }
libc="$(arm-none-eabi-gcc -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 \
        -print-file-name=libc.a)"
[ -f "$libc" ] || { echo "run-target-tests: newlib for Cortex-M4F hard float not found" \
                         "(libnewlib-arm-none-eabi)" >&2; exit 1; }

status=0
for preset in "${PRESETS[@]}"; do
  echo "== $preset: configure, build"
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset"
  echo "== $preset: ctest (label target, under qemu-system-arm -M mps2-an386)"
  if ! ctest --preset "$preset" -j2; then
    status=1
  fi
  case "$preset" in                      # binaryDir of the preset
    cortex-m4) dir="$ROOT/build-m4" ;;
    cortex-m4-3d) dir="$ROOT/build-m4-3d" ;;
    *) dir="" ;;
  esac
  log="$dir/Testing/Temporary/LastTest.log"
  if [ -f "$log" ]; then
    echo "== $preset: figures"
    grep -E '^(footprint|covvectors-m4:|run |  (steps|final|insn|result|LP)|bench|counter|arithmetic|stack high)' "$log" \
      | grep -v '^footprint.*(text data bss' || true
  fi
done
exit $status

#!/usr/bin/env bash
# Installs what is missing (Debian packages as root; LCM built from its pinned
# source with the project's patch, third_party/lcm/; the tools' Python
# virtual environment, with LCM's Python module from the same patched
# source), then configures and builds the release preset. Idempotent:
# the README's two commands call it first. Sourced or run. Every step says
# what it does (a fresh machine takes a minute or more).
#   bash scripts/setup.sh [--spy]   (--spy: also ImageMagick, for
#                                    scripts/spy-screenshot.sh)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
SPY=0
for a in "$@"; do
  case "$a" in
    --spy) SPY=1 ;;
    *) echo "setup: unknown option $a (only --spy)" >&2; exit 2 ;;
  esac
done
step() { echo "setup: $*"; }

# Debian 12 packages the build, the tests and the tools need.
# (no liblcm-dev: LCM is built from source below; patch applies its patch)
PKGS=(build-essential cmake ninja-build pkg-config git patch
      libglib2.0-dev
      libglpk-dev libcmocka-dev libinih-dev libsodium-dev
      python3 python3-venv python3-dev default-jdk-headless
      iproute2 util-linux procps
      gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm
      libjchart2d-java xvfb xauth)
# scripts/spy-screenshot.sh also needs ImageMagick (import, convert)
[ $SPY = 1 ] && PKGS+=(imagemagick)

step "[1/4] Debian packages: checking ${#PKGS[@]}"
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing Debian packages: ${missing[*]}"
  if [ "$(id -u)" -ne 0 ]; then
    echo "setup: not root: run 'sudo apt-get install ${missing[*]}' and try again" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  step "apt-get update"
  apt-get update -q
  step "apt-get install of ${#missing[@]} packages (a few minutes on a fresh machine)"
  apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# LCM 1.3.1 from Debian's source package (SHA-256 pinned) with the
# project's patch to its receive path, into build-deps/lcm/prefix (skipped
# when built from the same source and patch)
step "[2/4] LCM from source (third_party/lcm)"
bash "$ROOT/third_party/lcm/build.sh"

# The tools' virtual environment, from the pinned requirements.
VENV="$ROOT/.venv"
REQ="$ROOT/tools/requirements.txt"
STAMP="$VENV/.requirements.sha256"
if [ -f "$REQ" ]; then
  want="$(sha256sum "$REQ" "$ROOT/tools/pyproject.toml" 2>/dev/null | sha256sum | cut -d' ' -f1)"
  if [ ! -x "$VENV/bin/python" ] || [ "$(cat "$STAMP" 2>/dev/null)" != "$want" ]; then
    n=$(grep -c '^[A-Za-z0-9]' "$REQ" || true)
    step "[3/4] the tools' virtual environment .venv: $n pinned packages (20-40 s on a fresh machine)"
    /usr/bin/python3 -m venv "$VENV"
    # one line per package as pip goes (no download bars)
    "$VENV/bin/pip" install --disable-pip-version-check --progress-bar off -r "$REQ" |
      { grep --line-buffered -E '^(Collecting|Installing|Successfully)' || true; } |
      sed -u 's/^/setup:   /'
    if [ -f "$ROOT/tools/pyproject.toml" ]; then
      step "installing the tools (tools/, editable)"
      "$VENV/bin/pip" install -q --disable-pip-version-check --no-deps -e "$ROOT/tools"
    fi
    echo "$want" > "$STAMP"
  else
    step "[3/4] the tools' virtual environment .venv: up to date"
  fi
  # LCM's Python module (covmonitor listens with it, the tools write logs
  # with it): built from the same patched source, not PyPI's lcm
  bash "$ROOT/third_party/lcm/build.sh" --python "$VENV/bin/python"
fi

# Configure and build (release preset: build/, binaries in build/bin).
if [ ! -f build/build.ninja ]; then
  step "[4/4] configuring build/ (cmake --preset release)"
  cmake --preset release >/dev/null
fi
step "[4/4] building build/ (cmake --build --preset release)"
cmake --build --preset release

#!/usr/bin/env bash
# Installs what is missing (Debian packages as root, the tools' Python virtual
# environment), then configures and builds the release preset. Idempotent:
# the README's two commands call it first. Sourced or run.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

# Debian 12 packages the build, the tests and the tools need.
PKGS=(build-essential cmake ninja-build pkg-config git
      liblcm-dev liblcm-bin liblcm-java libglib2.0-dev
      libglpk-dev libcmocka-dev libinih-dev
      python3 python3-venv default-jdk-headless
      iproute2 util-linux procps
      gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm
      libjchart2d-java xvfb xauth)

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
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# The tools' virtual environment, from the pinned requirements.
VENV="$ROOT/.venv"
REQ="$ROOT/tools/requirements.txt"
STAMP="$VENV/.requirements.sha256"
if [ -f "$REQ" ]; then
  want="$(sha256sum "$REQ" "$ROOT/tools/pyproject.toml" 2>/dev/null | sha256sum | cut -d' ' -f1)"
  if [ ! -x "$VENV/bin/python" ] || [ "$(cat "$STAMP" 2>/dev/null)" != "$want" ]; then
    echo "setup: creating the tools' virtual environment in .venv"
    /usr/bin/python3 -m venv "$VENV"
    "$VENV/bin/pip" install -q --disable-pip-version-check -r "$REQ"
    if [ -f "$ROOT/tools/pyproject.toml" ]; then
      "$VENV/bin/pip" install -q --disable-pip-version-check --no-deps -e "$ROOT/tools"
    fi
    echo "$want" > "$STAMP"
  fi
fi

# Configure and build (release preset: build/, binaries in build/bin).
if [ ! -f build/build.ninja ]; then
  cmake --preset release >/dev/null
fi
cmake --build --preset release

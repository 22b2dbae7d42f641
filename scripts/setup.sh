#!/usr/bin/env bash
# Install everything RiverFlow needs on Debian 12 (bookworm), as root.
# Idempotent: packages already present are skipped, the venv is reused.
#
#   bash scripts/setup.sh          # system packages + .venv with pytest-qgis
#
# Debian packages: QGIS 3.22 LTR, its Python bindings, GDAL, OpenCV, PyTorch,
# matplotlib, SciPy, Xvfb (desktop test). The venv is made from /usr/bin/python3
# with --system-site-packages so it sees QGIS and adds only the pip-only tools.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

DEBS=(qgis python3-qgis qgis-providers python3-opencv python3-gdal gdal-bin python3-torch
      python3-matplotlib python3-scipy python3-venv python3-pip xvfb xauth python3-netcdf4
      ffmpeg zip unzip)

need=()
for p in "${DEBS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || need+=("$p")
done
if [ ${#need[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "RiverFlow set-up: missing Debian packages: ${need[*]}" >&2
    echo "Run this script as root (or: sudo apt-get install ${need[*]})." >&2
    exit 1
  fi
  echo "RiverFlow set-up: installing ${need[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${need[@]}"
fi

venv="$here/.venv"
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import qgis.core" 2>/dev/null; then
  rm -rf "$venv"
  /usr/bin/python3 -m venv --system-site-packages "$venv"
fi
if ! "$venv/bin/python" -c "import pytest_qgis, pytest" 2>/dev/null; then
  "$venv/bin/python" -m pip install -q --disable-pip-version-check -r "$here/requirements-dev.txt"
fi
echo "RiverFlow set-up: ready (venv: $venv)"

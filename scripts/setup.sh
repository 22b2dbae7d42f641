#!/usr/bin/env bash
# Install everything RiverFlow needs on Debian, as root: Debian 12 (bookworm,
# QGIS 3.22 LTR), 13 (trixie, QGIS 3.40 LTR) and unstable (sid); see
# scripts/test-matrix.sh. Idempotent: packages already present are skipped, the
# venv is reused.
#
#   bash scripts/setup.sh          # system packages + .venv with pytest-qgis
#
# Debian packages: QGIS, its Python bindings, GDAL, OpenCV, PyTorch, matplotlib,
# SciPy, Xvfb (desktop test). The venv is made from /usr/bin/python3 with
# --system-site-packages so it sees QGIS and adds only the pip-only tools.
#
# A release (or architecture) whose archive has no python3-torch or
# python3-opencv gets them from PyPI into the venv instead, the way a user of
# that release installs them: `pip install torch` / `pip install
# opencv-python-headless`. PyPI's Linux x86_64 torch is the CUDA build (several
# GB of nvidia-* wheels); for the CPU-only build set RIVERFLOW_TORCH_INDEX_URL to
# PyTorch's own CPU index (https://download.pytorch.org/whl/cpu). The three
# Debian releases above all ship both, so none of them takes this path.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

DEBS=(qgis python3-qgis qgis-providers python3-opencv python3-gdal gdal-bin python3-torch
      python3-matplotlib python3-scipy python3-venv python3-pip xvfb xauth python3-netcdf4
      ffmpeg zip unzip)
# Debian package -> PyPI package, for an archive that lacks the Debian one
declare -A PIP_FALLBACK=([python3-torch]=torch [python3-opencv]=opencv-python-headless)
declare -A PIP_MODULE=([torch]=torch [opencv-python-headless]=cv2)

venv="$here/.venv"
need=()
for p in "${DEBS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" && continue
  # already taken from PyPI on an earlier run (an archive without the Debian package)
  fallback="${PIP_FALLBACK[$p]:-}"
  if [ -n "$fallback" ] && [ -x "$venv/bin/python" ] && "$venv/bin/python" -c "import ${PIP_MODULE[$fallback]}" 2>/dev/null; then
    continue
  fi
  need+=("$p")
done
if [ ${#need[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "RiverFlow set-up: missing Debian packages: ${need[*]}" >&2
    echo "Run this script as root (or: sudo apt-get install ${need[*]})." >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  # python3-torch / python3-opencv without a candidate in this archive: from PyPI below
  debs=()
  for p in "${need[@]}"; do
    candidate="$(apt-cache policy "$p" 2>/dev/null | awk '/Candidate:/ {print $2}')"
    if [ -n "${PIP_FALLBACK[$p]:-}" ] && { [ -z "$candidate" ] || [ "$candidate" = "(none)" ]; }; then
      echo "RiverFlow set-up: this Debian archive has no $p; ${PIP_FALLBACK[$p]} comes from PyPI into the venv"
    else
      debs+=("$p")
    fi
  done
  if [ ${#debs[@]} -gt 0 ]; then
    echo "RiverFlow set-up: installing ${debs[*]}"
    apt-get install -y -qq --no-install-recommends "${debs[@]}"
  fi
fi

if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import qgis.core" 2>/dev/null; then
  rm -rf "$venv"
  /usr/bin/python3 -m venv --system-site-packages "$venv"
fi
if ! "$venv/bin/python" -c "import pytest_qgis, pytest" 2>/dev/null; then
  "$venv/bin/python" -m pip install -q --disable-pip-version-check -r "$here/requirements-dev.txt"
fi
for p in "${PIP_FALLBACK[@]}"; do
  if ! "$venv/bin/python" -c "import ${PIP_MODULE[$p]}" 2>/dev/null; then
    index=()
    if [ "$p" = torch ] && [ -n "${RIVERFLOW_TORCH_INDEX_URL:-}" ]; then
      index=(--index-url "$RIVERFLOW_TORCH_INDEX_URL")
    fi
    echo "RiverFlow set-up: pip install $p (into $venv)"
    "$venv/bin/python" -m pip install -q --disable-pip-version-check "${index[@]}" "$p"
  fi
done
echo "RiverFlow set-up: ready (venv: $venv)"

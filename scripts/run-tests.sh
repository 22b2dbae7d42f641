#!/usr/bin/env bash
# Set up (if needed) and run the whole RiverFlow test suite in real QGIS.
#   bash scripts/run-tests.sh [pytest args]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/scripts/setup.sh"
export QT_QPA_PLATFORM=offscreen
# OpenMP / torch: use the machine's cores but do not oversubscribe with GDAL threads
cd "$here"
exec "$here/.venv/bin/python" -m pytest -p no:cacheprovider "$@"

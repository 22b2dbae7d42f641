#!/usr/bin/env bash
# Set up (if needed) and run the RiverFlow demo: synthetic survey -> georeferenced
# frame stack -> MF-RAFT velocity -> FEM comparison and field validation ->
# discharge -> the same with a second method (LSPIV) and both against the exact truth ->
# a styled QGIS project and HTML reports.
#   bash scripts/run-demo.sh [--output DIR] [--preset moderate] [--seed 2026] [--method MF-RAFT] [--compare LSPIV]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/scripts/setup.sh"
export QT_QPA_PLATFORM=offscreen
exec /usr/bin/python3 "$here/scripts/demo.py" "$@"

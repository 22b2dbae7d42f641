#!/usr/bin/env bash
# The engine's command lines, with this checkout imported as the package 'riverflow'
# (no QGIS needed; the same code the toolbox runs):
#   bash scripts/riverflow.sh synthetic --preset moderate --seed 1 --output /tmp/survey
#   bash scripts/riverflow.sh train --help
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# the folder that links this checkout as 'riverflow' (one per checkout: scripts/package_link.py)
root="$(/usr/bin/python3 "$here/scripts/package_link.py")"
cmd="${1:-}"
shift || true
case "$cmd" in
  synthetic) module=riverflow.engine.synthetic ;;
  train)     module=riverflow.models.train ;;
  *) echo "usage: bash scripts/riverflow.sh {synthetic|train} [options]  (--help for each)" >&2; exit 2 ;;
esac
PYTHONPATH="$root${PYTHONPATH:+:$PYTHONPATH}" exec /usr/bin/python3 -m "$module" "$@"

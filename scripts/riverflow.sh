#!/usr/bin/env bash
# The engine's command lines, with this checkout imported as the package 'riverflow'
# (no QGIS needed; the same code the toolbox runs):
#   bash scripts/riverflow.sh synthetic --preset moderate --seed 1 --output /tmp/survey
#   bash scripts/riverflow.sh train --help
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# one link folder per checkout (keyed by its path): two checkouts on one machine (a worktree, a
# second clone) never import each other's code through a shared link
key="$(printf '%s' "$here" | sha1sum | cut -c1-10)"
root="${XDG_CACHE_HOME:-$HOME/.cache}/riverflow-pkgroot/$key"
mkdir -p "$root"
ln -sfn "$here" "$root/riverflow"
cmd="${1:-}"
shift || true
case "$cmd" in
  synthetic) module=riverflow.engine.synthetic ;;
  train)     module=riverflow.models.train ;;
  *) echo "usage: bash scripts/riverflow.sh {synthetic|train} [options]  (--help for each)" >&2; exit 2 ;;
esac
PYTHONPATH="$root${PYTHONPATH:+:$PYTHONPATH}" exec /usr/bin/python3 -m "$module" "$@"

#!/usr/bin/env bash
# Run qgis_process with this checkout installed as the plugin 'riverflow'.
#   bash scripts/qgis-process.sh list
#   bash scripts/qgis-process.sh run riverflow:syntheticsurvey -- PRESET=small OUTPUT_DIR=/tmp/s
#
# Debian's /usr/bin/qgis_process wrapper passes --noversioncheck, which 3.22's
# qgis_process.bin rejects; we call qgis_process.bin directly, headless.
# The plugin folder is this checkout's package link (scripts/package_link.py: a folder
# holding only 'riverflow'), with a private profile, so the user's own QGIS profile
# is never touched.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
state="${RIVERFLOW_QGIS_HOME:-${XDG_CACHE_HOME:-$HOME/.cache}/riverflow-qgis}"
mkdir -p "$state/profile"
plugins="$(/usr/bin/python3 "$here/scripts/package_link.py")"
export QT_QPA_PLATFORM=offscreen QGIS_PLUGINPATH="$plugins" QGIS_CUSTOM_CONFIG_PATH="$state/profile"
if [ ! -f "$state/.enabled" ]; then
  qgis_process.bin plugins enable riverflow >/dev/null 2>&1 || true
  touch "$state/.enabled"
fi
exec qgis_process.bin "$@"

#!/usr/bin/env bash
# The whole test suite on the QGIS of three Debian releases, each in its own chroot:
#   bookworm (Debian 12, QGIS 3.22 LTR), trixie (Debian 13, QGIS 3.40 LTR), sid (unstable, QGIS 3.44+).
#
#   bash scripts/test-matrix.sh                         # all three, then one summary table
#   bash scripts/test-matrix.sh --release trixie        # one (repeat --release for more)
#   bash scripts/test-matrix.sh --release sid -- -x tests/test_package.py   # pytest arguments after --
#
# As root. Each chroot is a `debootstrap --variant=minbase` tree kept under
# RIVERFLOW_MATRIX_CACHE (default /var/cache/riverflow-matrix/<release>) and reused;
# delete the folder (or pass --rebuild) for a cold build. Inside it the checkout
# is copied afresh to /opt/riverflow/riverflow (its .venv is kept) and the README's test
# command runs there: scripts/run-tests.sh, i.e. scripts/setup.sh installs the
# Debian packages of that release, then pytest. Logs and JUnit reports:
# <cache>/<release>.log, <cache>/<release>.xml; the table also goes to <cache>/summary.md.
# Exit status 0 only when every release ran the suite with no failure.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cache="${RIVERFLOW_MATRIX_CACHE:-/var/cache/riverflow-matrix}"
mirror="${RIVERFLOW_MATRIX_MIRROR:-http://deb.debian.org/debian}"

releases=()
rebuild=0
pytest_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --release) releases+=("$2"); shift 2 ;;
    --rebuild) rebuild=1; shift ;;
    --) shift; pytest_args=("$@"); break ;;
    -h|--help) sed -n '2,17p' "${BASH_SOURCE[0]}"; exit 0 ;;
    *) echo "test-matrix: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[ ${#releases[@]} -gt 0 ] || releases=(bookworm trixie sid)
for r in "${releases[@]}"; do
  case "$r" in
    bookworm|trixie|sid) ;;
    *) echo "test-matrix: release '$r' is not one of bookworm, trixie, sid" >&2; exit 2 ;;
  esac
done
if [ "$(id -u)" -ne 0 ]; then
  echo "test-matrix: run as root (debootstrap and chroot need it)" >&2
  exit 1
fi
command -v debootstrap >/dev/null || {
  echo "test-matrix: installing debootstrap"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends debootstrap
}
mkdir -p "$cache"

mounted=()
unmount_all() {
  local i
  for (( i=${#mounted[@]}-1; i>=0; i-- )); do
    umount -l "${mounted[$i]}" 2>/dev/null || true
  done
  mounted=()
}
trap unmount_all EXIT

mount_into() {  # mount_into ROOT: the kernel file systems a QGIS run needs
  local root="$1"
  mount -t proc proc "$root/proc"; mounted+=("$root/proc")
  mount -t sysfs sysfs "$root/sys"; mounted+=("$root/sys")
  mount --bind /dev "$root/dev"; mounted+=("$root/dev")
  mount -t devpts -o newinstance,ptmxmode=0666 devpts "$root/dev/pts"; mounted+=("$root/dev/pts")
  mount -t tmpfs -o size=4g tmpfs "$root/dev/shm"; mounted+=("$root/dev/shm")
}

remove_tree() {  # remove_tree DIR: never through a mount left by a killed run (/dev, /proc ...)
  local dir="$1" m
  [ -e "$dir" ] || return 0
  for m in $(awk -v d="$(realpath "$dir")/" 'index($2 "/", d) == 1 {print $2}' /proc/mounts | sort -r); do
    umount -l "$m" || true
  done
  if awk -v d="$(realpath "$dir")/" 'index($2 "/", d) == 1 {found=1} END {exit !found}' /proc/mounts; then
    echo "test-matrix: $dir still has mounts under it; not removing it" >&2
    return 1
  fi
  rm -rf --one-file-system "$dir"
}

build_chroot() {  # build_chroot RELEASE ROOT
  local release="$1" root="$2" start
  if [ "$rebuild" = 1 ]; then remove_tree "$root"; fi
  if [ -f "$root/.riverflow-chroot" ]; then
    return
  fi
  start=$(date +%s)
  echo "test-matrix: debootstrap $release into $root"
  remove_tree "$root.partial"
  debootstrap --variant=minbase "$release" "$root.partial" "$mirror" > "$cache/$release.debootstrap.log" 2>&1 || {
    tail -20 "$cache/$release.debootstrap.log" >&2
    echo "test-matrix: debootstrap $release failed (log: $cache/$release.debootstrap.log)" >&2
    return 1
  }
  remove_tree "$root"
  mv "$root.partial" "$root"
  echo "$release $(date -u +%FT%TZ) debootstrap $(( $(date +%s) - start )) s" > "$root/.riverflow-chroot"
}

copy_checkout() {  # copy_checkout ROOT: the working tree (tracked + untracked, not ignored), .venv kept
  local dest="$1/opt/riverflow/riverflow"
  mkdir -p "$dest"
  find "$dest" -mindepth 1 -maxdepth 1 ! -name .venv -exec rm -rf {} +
  git -C "$here" ls-files -z --cached --others --exclude-standard \
    | tar -C "$here" --null --no-recursion --ignore-failed-read -T - -cf - 2>/dev/null \
    | tar -xf - -C "$dest"
  # the shared contract beside the checkout (tests/test_interface_contract.py), where there is one
  rm -rf "$1/opt/riverflow/shared"
  if [ -f "$(dirname "$here")/shared/INTERFACE.md" ]; then
    mkdir -p "$1/opt/riverflow/shared"
    cp "$(dirname "$here")/shared/INTERFACE.md" "$1/opt/riverflow/shared/"
  fi
}

# The network's own settings the chroot needs: name resolution and, behind a TLS
# proxy, its CA bundle for pip (PIP_CERT on this machine -> the same file inside).
chroot_env() {  # chroot_env ROOT -> prints NAME=value lines for env -i
  local root="$1"
  echo "HOME=/root"
  echo "PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin"
  echo "LANG=C.UTF-8"
  echo "DEBIAN_FRONTEND=noninteractive"
  if [ -n "${PIP_CERT:-}" ] && [ -f "$PIP_CERT" ]; then
    cp "$PIP_CERT" "$root/etc/riverflow-host-ca.crt"
    echo "PIP_CERT=/etc/riverflow-host-ca.crt"
  fi
  if [ -n "${PIP_INDEX_URL:-}" ]; then echo "PIP_INDEX_URL=$PIP_INDEX_URL"; fi
}

VERSIONS_PY='
import platform
def version(name, attr="__version__"):
    try:
        module = __import__(name)
    except Exception:
        return "missing"
    return str(getattr(module, attr))
from qgis.core import Qgis
from osgeo import gdal
print("\t".join([Qgis.QGIS_VERSION.split("-")[0], platform.python_version(), version("numpy"),
                 gdal.__version__, version("cv2"), version("torch")]))
'

COUNTS_PY='
import sys
import xml.etree.ElementTree as ET
try:
    root = ET.parse(sys.argv[1]).getroot()
except Exception:
    print("0\t0\t0\t0"); sys.exit()
suites = [root] if root.tag == "testsuite" else list(root.iter("testsuite"))
tests = sum(int(s.get("tests", 0)) for s in suites)
failed = sum(int(s.get("failures", 0)) + int(s.get("errors", 0)) for s in suites)
skipped = sum(int(s.get("skipped", 0)) for s in suites)
print(f"{tests - failed - skipped}\t{failed}\t{skipped}\t{tests}")
'

rows=()
status=0
for release in "${releases[@]}"; do
  root="$cache/$release"
  t0=$(date +%s)
  if ! build_chroot "$release" "$root"; then
    rows+=("| $release | - | - | - | - | - | - | - | - | debootstrap failed |")
    status=1
    continue
  fi
  t1=$(date +%s)
  cp /etc/resolv.conf "$root/etc/resolv.conf"
  # A mirror that serves a frozen snapshot has Release files past their Valid-Until
  # date; apt then refuses the index (debootstrap does not check it).
  if apt-config dump 2>/dev/null | grep -qi '^Acquire::Check-Valid-Until "false"'; then
    echo 'Acquire::Check-Valid-Until "false";' > "$root/etc/apt/apt.conf.d/99riverflow-matrix"
  fi
  copy_checkout "$root"
  mapfile -t envs < <(chroot_env "$root")
  mount_into "$root"
  rm -f "$cache/$release.xml" "$root/tmp/riverflow-matrix.xml"
  echo "test-matrix: $release: set-up and test suite (log: $cache/$release.log)"
  rc=0
  chroot "$root" /usr/bin/env -i "${envs[@]}" \
    bash /opt/riverflow/riverflow/scripts/run-tests.sh --junitxml=/tmp/riverflow-matrix.xml "${pytest_args[@]}" \
    > "$cache/$release.log" 2>&1 || rc=$?
  t2=$(date +%s)
  if [ "$rc" -ne 0 ]; then
    tail -60 "$cache/$release.log"  # the failures' summary, for a CI log
  else
    tail -3 "$cache/$release.log"
  fi
  versions="$(chroot "$root" /usr/bin/env -i "${envs[@]}" QT_QPA_PLATFORM=offscreen \
    /opt/riverflow/riverflow/.venv/bin/python -c "$VERSIONS_PY" 2>/dev/null | tail -1)" || versions=""
  unmount_all
  rm -f "$root"/var/cache/apt/archives/*.deb  # installed already: 1-2 GB a chroot
  [ -f "$root/tmp/riverflow-matrix.xml" ] && cp "$root/tmp/riverflow-matrix.xml" "$cache/$release.xml"
  IFS=$'\t' read -r passed failed skipped total < <(/usr/bin/python3 -c "$COUNTS_PY" "$cache/$release.xml")
  IFS=$'\t' read -r v_qgis v_python v_numpy v_gdal v_cv2 v_torch <<< "${versions:-?	?	?	?	?	?}"
  verdict="passed"
  if [ "$rc" -ne 0 ] || [ "$failed" -ne 0 ] || [ "$total" -eq 0 ]; then verdict="FAILED (exit $rc)"; status=1; fi
  rows+=("| $release | $v_qgis | $v_python | $v_numpy | $v_gdal | $v_cv2 | $v_torch | $passed passed, $failed failed, $skipped skipped | chroot $((t1 - t0)) s, set-up + suite $((t2 - t1)) s | $verdict |")
done

{
  echo "RiverFlow test matrix, $(date -u '+%Y-%m-%d %H:%M UTC'), $(nproc) cores"
  echo
  echo "| Debian | QGIS | Python | NumPy | GDAL | OpenCV | PyTorch | tests | time | result |"
  echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
  printf '%s\n' "${rows[@]}"
} | tee "$cache/summary.md"
exit "$status"

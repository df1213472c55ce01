#!/usr/bin/env bash
# Checks packaging/rhcd.service with `systemd-analyze verify`: no warning at
# all is a pass. systemd checks that ExecStart's binary exists, so a copy of
# the unit points it at a built rhcd (RHCD, or this checkout's, which the
# script builds with `cargo build --release`).
# The drop-in rhcd.service.d/notify-reload.conf is checked too where systemd
# knows Type=notify-reload (253 and later); before that it is ignored with a
# warning, which is why it is not installed there.
#
#   scripts/verify_unit.sh
#
# Exits 0 when it passes or when there is nothing to check it with (a
# machine without systemd: the reason is printed), 1 on a warning or when
# RHCD names no executable.
set -euo pipefail
cd "$(dirname "$0")/.."

if ! command -v systemd-analyze >/dev/null 2>&1; then
  echo "skip: no systemd-analyze on this machine"
  exit 0
fi
# The unit must point at a real binary: RHCD, or this checkout's, built here.
if [ -z "${RHCD:-}" ]; then
  cargo build --release -q --bin rhcd
  RHCD="$(cargo metadata --format-version 1 --no-deps | python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')/release/rhcd"
fi
rhcd=$(realpath -m "$RHCD")
if [ ! -x "$rhcd" ]; then
  echo "FAIL: no rhcd at $rhcd" >&2
  exit 1
fi
version=$(systemd-analyze --version | awk 'NR == 1 { print $2 }')
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# Prints what systemd-analyze says of the unit in directory $1; fails on any.
verify() {
  local out
  out=$(systemd-analyze verify "$1/rhcd.service" 2>&1) || true
  if [ -n "$out" ]; then
    echo "FAIL ($2): $out"
    return 1
  fi
  echo "ok ($2): systemd $version, ExecStart=$rhcd"
}

mkdir -p "$tmp/base" "$tmp/reload/rhcd.service.d"
sed "s#^ExecStart=/usr/local/bin/rhcd #ExecStart=$rhcd #" packaging/rhcd.service >"$tmp/base/rhcd.service"
grep -q "^ExecStart=$rhcd " "$tmp/base/rhcd.service" || { echo "FAIL: no ExecStart=/usr/local/bin/rhcd to point at $rhcd"; exit 1; }
status=0
verify "$tmp/base" "rhcd.service" || status=1
if [ "$version" -ge 253 ]; then
  cp "$tmp/base/rhcd.service" "$tmp/reload/"
  cp packaging/rhcd.service.d/notify-reload.conf "$tmp/reload/rhcd.service.d/"
  verify "$tmp/reload" "with rhcd.service.d/notify-reload.conf" || status=1
else
  echo "skip: rhcd.service.d/notify-reload.conf needs systemd 253, this is $version"
fi
exit $status

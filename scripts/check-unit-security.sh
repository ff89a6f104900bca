#!/usr/bin/env bash
# Checks systemd/vcalibd@.service: systemd-analyze verify, and security exposure <= 2.0 (offline).
# Usage: scripts/check-unit-security.sh [UNIT_FILE] [MAX_EXPOSURE]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
unit=${1:-$here/systemd/vcalibd@.service}
max=${2:-2.0}
instance=vcalibd@front.service

if ! command -v systemd-analyze >/dev/null; then
  echo "check-unit-security: systemd-analyze not found (install systemd)" >&2
  exit 2
fi
if [ ! -f "$unit" ]; then
  echo "check-unit-security: $unit: no such file" >&2
  exit 2
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cp "$unit" "$tmp/$instance"

# verify: the binary is not installed here, so point ExecStart at a stub executable (copy only).
mkdir -p "$tmp/verify"
printf '#!/bin/sh\nexit 0\n' >"$tmp/vcalibd"
chmod +x "$tmp/vcalibd"
sed "s|^ExecStart=/usr/bin/vcalibd |ExecStart=$tmp/vcalibd |" "$unit" >"$tmp/verify/$instance"
if ! (cd "$tmp/verify" && systemd-analyze verify --man=no "./$instance"); then
  echo "check-unit-security: systemd-analyze verify failed for $unit" >&2
  exit 1
fi

out=$(cd "$tmp" && systemd-analyze security --offline=true --no-pager "./$instance" 2>&1) || true
level=$(printf '%s\n' "$out" | sed -n 's/.*Overall exposure level for [^:]*: \([0-9][0-9.]*\).*/\1/p' | tail -n1)
if [ -z "$level" ]; then
  printf '%s\n' "$out" >&2
  echo "check-unit-security: could not parse the overall exposure level" >&2
  exit 1
fi
printf '%s\n' "$out" | grep -F '✗' || true
echo "check-unit-security: $instance exposure $level (limit $max)"
if awk -v l="$level" -v m="$max" 'BEGIN { exit !(l > m) }'; then
  echo "check-unit-security: FAIL: exposure $level > $max" >&2
  exit 1
fi
echo "check-unit-security: OK"

#!/usr/bin/env bash
# The same IMU sequence through the flight application built for the host and for the
# Cortex-M7 (under QEMU's mps2-an500): the servo commands and log must be identical, byte for
# byte. control/ uses only IEEE-exact operations (its own sin/cos/atan2, no FMA contraction),
# so the stated bound is 0 ulp. QEMU gets no console (-serial null, stdin /dev/null): CI may
# run without a standard input, and the I/O is semihosting files.
set -euo pipefail
gen="$(realpath "$1")" host="$(realpath "$2")" elf="$(realpath "$3")"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$gen" "$work/imu.bin" 20
"$host" "$work/imu.bin" "$work/host.txt"
( cd "$work" && timeout 300 qemu-system-arm -M mps2-an500 -display none -serial null -monitor none \
    -semihosting-config enable=on,target=native -icount shift=0,sleep=off -kernel "$elf" < /dev/null > qemu.log )
cat "$work/qemu.log"
lines=$(wc -l < "$work/host.txt")
[ "$lines" -gt 3000 ] || { echo "host output too short: $lines lines"; exit 1; }
grep -q '^faults steps=4000 ' "$work/host.txt" || { echo "host run did not cover the sequence"; tail -1 "$work/host.txt"; exit 1; }
if cmp -s "$work/host.txt" "$work/out.txt"; then
  echo "identical: $lines lines of servo commands and log (host vs Cortex-M7)"
  tail -1 "$work/host.txt"
else
  echo "host and Cortex-M7 outputs differ:"
  diff "$work/host.txt" "$work/out.txt" | head -20
  exit 1
fi

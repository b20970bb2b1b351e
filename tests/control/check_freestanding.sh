#!/usr/bin/env bash
# control/ must need nothing from the C or C++ runtime: its only undefined symbols may be the
# four that GCC requires of any freestanding environment (memcpy, memmove, memset, memcmp).
# Checked on the host library and on the Cortex-M7 library. (The M7 build also links
# control/ with -nostdlib --no-undefined: tests/control/freestanding_link_check.cpp.)
set -euo pipefail
status=0
for lib in "$@"; do
  nm_tool=nm
  case "$lib" in *m7*) nm_tool=arm-none-eabi-nm ;; esac
  # Undefined in some member and defined in none: what the archive needs from outside.
  defined=$("$nm_tool" --defined-only "$lib" | awk 'NF >= 3 {print $3}' | sort -u)
  needed=$("$nm_tool" -u "$lib" | awk 'NF >= 1 && $NF !~ /:$/ {print $NF}' | sort -u | comm -23 - <(echo "$defined"))
  bad=$(echo "$needed" | grep -v -E '^(memcpy|memmove|memset|memcmp)?$' || true)
  if [ -n "$bad" ]; then
    echo "$lib needs symbols from outside control/:"; echo "$bad"; status=1
  else
    echo "$lib: freestanding; needs only: $(echo $needed)"
  fi
done
exit $status

#!/usr/bin/env bash
# ./stewie firmware cost: instructions per control step under QEMU (-icount, deterministic),
# and flash/RAM from arm-none-eabi-size. Prints lines other tools read:
#   instructions_per_control_step: N
#   flash_bytes: N
#   ram_bytes: N
set -euo pipefail
build="${1:?usage: cost.sh BUILD_DIR}"
build="$(realpath "$build")"
elf="$build/firmware/m7/stewie_fw_qemu.elf"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$build/firmware/gen_imu_sequence" "$work/imu.bin" 20
( cd "$work" && timeout 300 qemu-system-arm -M mps2-an500 -display none -serial null -monitor none \
    -semihosting-config enable=on,target=native -icount shift=0,sleep=off -kernel "$elf" < /dev/null > qemu.log )
grep -E '^instructions_per_control_step(_max)?:|^control_steps:' "$work/qemu.log"
# text+data live in flash; data+bss in RAM (the 16 KiB stack reserve is reported apart).
read -r text data bss _ < <(arm-none-eabi-size "$elf" | tail -n 1)
echo "flash_bytes: $((text + data))"
echo "ram_bytes: $((data + bss))"
echo "stack_reserve_bytes: 16384"
# control/ alone (what the Teensy image adds for the controller), from the freestanding link.
read -r ctext cdata cbss _ < <(arm-none-eabi-size "$build/firmware/m7/control_freestanding_m7.elf" | tail -n 1)
echo "control_flash_bytes: $((ctext + cdata))"
echo "control_ram_bytes: $((cdata + cbss))"
budget=$((600000000 / 200))
ipcs=$(grep '^instructions_per_control_step:' "$work/qemu.log" | awk '{print $2}')
awk -v i="$ipcs" -v b="$budget" 'BEGIN { printf "budget_fraction_at_600MHz: %.5f\n", i / b }'

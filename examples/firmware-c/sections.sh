#!/usr/bin/env bash
# One row of the size tables: `sections.sh ELF OPT VARIANT VECTOR_BYTES` prints
#   opt variant .text .rodata flash .data .bss
# (.text with the vector table; .rodata without the embedded test vectors; flash = .text +
# .rodata + .data), for the C and the Rust firmware alike (cortex-m-rt's .uninit counts as .bss).
set -euo pipefail
SIZE=${SIZE:-$(command -v llvm-size || command -v arm-none-eabi-size)}
read -r text rodata data bss < <("$SIZE" -A "$1" | awk '
    $1==".vector_table"||$1==".text"{t+=$2} $1==".rodata"{r=$2} $1==".data"{d=$2} $1==".bss"||$1==".uninit"{b+=$2}
    END{print t+0, r+0, d+0, b+0}')
printf '%-6s %-16s %8d %8d %8d %6d %6d\n' "$2" "$3" "$text" "$((rodata - $4))" "$((text + rodata - $4 + data))" "$data" "$bss"

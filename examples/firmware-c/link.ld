/* mps2-an386 (Cortex-M4F) as QEMU models it: 4 MiB ZBT SSRAM1 at 0x0 holds the code (the
   "flash"), ZBT SSRAM2/3 at 0x2000_0000 the data. RAM is declared as 128 KiB, a typical
   Cortex-M4F MCU's size, as in examples/firmware-cortex-m/memory.x. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}

ENTRY(reset_handler)
_stack_start = ORIGIN(RAM) + LENGTH(RAM);

SECTIONS
{
  .vector_table ORIGIN(FLASH) : { KEEP(*(.vector_table)) } > FLASH
  .text : { *(.text .text.*) } > FLASH
  .rodata : ALIGN(4) { *(.rodata .rodata.*) } > FLASH
  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH
  .data : ALIGN(4) { _sdata = .; *(.data .data.*) . = ALIGN(4); _edata = .; } > RAM AT > FLASH
  _sidata = LOADADDR(.data);
  .bss (NOLOAD) : ALIGN(4) { _sbss = .; *(.bss .bss.* COMMON) . = ALIGN(4); _ebss = .; } > RAM
  /* newlib's sbrk (only snprintf's internals could ask) grows from here to the stack. */
  .heap (NOLOAD) : ALIGN(8) { end = .; _end = .; __end__ = .; } > RAM
}

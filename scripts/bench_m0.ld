/* Linker script of the Cortex-M0 benchmark image (scripts/bench_m0.py runs it in an
 * emulator): the firmware plus the bench driver, the fake HAL and the leg model, which need
 * more RAM than the blank port's 8 KiB part has (the fake HAL keeps a log of 8,192 frames per
 * port).  Memory as the emulator maps it:
 * 512 KiB of code at 0 and 4 MiB of RAM at 0x20000000, the stack at the top of RAM.
 * Zero wait states are assumed for both (see docs/firmware.md). */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 512K
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

ENTRY(bench_run)

SECTIONS
{
    .text : { *(.text*) *(.rodata*) . = ALIGN(4); } > FLASH
    .ARM.exidx : { *(.ARM.exidx*) } > FLASH
    .data : { *(.data*) . = ALIGN(4); } > RAM AT > FLASH
    .bss (NOLOAD) : { *(.bss*) *(COMMON) . = ALIGN(4); } > RAM
    __bench_ram_end = ORIGIN(RAM) + LENGTH(RAM);
}

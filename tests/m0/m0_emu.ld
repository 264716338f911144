/* Linker script of the images run on the emulated Cortex-M0 (tests/m0/emulator.py, unicorn):
 * the driver bench/bench_firmware.c (make bench-firmware, make firmware-m0) and every Unity
 * test binary (make unit-m0).
 * They hold test code beside the firmware (the fake HAL keeps a log of 8,192 frames per
 * port, Unity and newlib's printf), so the memory is larger than a real part's; the
 * firmware's own sizes are those of the blank port.  Memory as the emulator maps it:
 * 1 MiB of code at 0 and 4 MiB of RAM at 0x20000000, the stack at the top of RAM, the heap
 * (newlib's sbrk, from `end`) after .bss.  The entry point is given on the command line.
 * Zero wait states are assumed for both (see docs/firmware.md). */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 1M
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

SECTIONS
{
    .text : { KEEP(*(.text.m0_start)) *(.text*) *(.rodata*) . = ALIGN(4); } > FLASH
    .ARM.exidx : { *(.ARM.exidx*) } > FLASH
    .data : { *(.data*) . = ALIGN(4); } > RAM AT > FLASH
    .bss (NOLOAD) : { *(.bss*) *(COMMON) . = ALIGN(8); } > RAM
    end = .;
    __end__ = .;
    __m0_ram_end = ORIGIN(RAM) + LENGTH(RAM);
}

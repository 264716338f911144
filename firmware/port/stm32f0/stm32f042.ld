/* Linker script of the STM32F042x6 controller-node image (DS10152 §5 memory map):
 * flash 32 KB at 0x08000000 less its last 1 KB page, the node's configuration page at
 * 0x08007C00 (config_page.h), which no code or data may enter; RAM 6 KB at 0x20000000.
 * The stack grows down from the top of RAM; STACK_RESERVE bytes under it are kept free of
 * .data/.bss/.noinit, and the link fails if they do not fit (docs/porting.md "Memory"). */
MEMORY
{
    FLASH  (rx)  : ORIGIN = 0x08000000, LENGTH = 31K
    CONFIG (r)   : ORIGIN = 0x08007C00, LENGTH = 1K
    RAM    (rwx) : ORIGIN = 0x20000000, LENGTH = 6K
}

/* The deepest stack, measured on the image's call graph by scripts/stm32f0_size.py
 * --callgraph (make firmware-stm32f0 fails if it exceeds this): the reset handler with main
 * and the node inlined, down its deepest call path, + an exception frame and the deepest
 * interrupt handler (SysTick and CAN share a priority: they never nest) + a HardFault on
 * top; about 750 B (docs/porting.md "Memory budget"). */
STACK_RESERVE = 1024;

ENTRY(lm_stm32f0_reset)

SECTIONS
{
    .text :
    {
        KEEP(*(.vectors))
        *(.text*)
        *(.rodata*)
        . = ALIGN(4);
    } > FLASH

    .ARM.exidx :
    {
        *(.ARM.exidx*)
    } > FLASH

    .data :
    {
        . = ALIGN(4);
        _sdata = .;
        *(.data*)
        . = ALIGN(4);
        _edata = .;
    } > RAM AT > FLASH
    _sidata = LOADADDR(.data);

    .bss (NOLOAD) :
    {
        . = ALIGN(4);
        _sbss = .;
        *(.bss*)
        *(COMMON)
        . = ALIGN(4);
        _ebss = .;
    } > RAM

    .noinit (NOLOAD) :
    {
        . = ALIGN(4);
        *(.noinit*)
        . = ALIGN(8);
    } > RAM

    .stack (NOLOAD) :
    {
        _sstack = .;
        . = . + STACK_RESERVE;
    } > RAM

    _estack = ORIGIN(RAM) + LENGTH(RAM);
    _flash_end = LOADADDR(.data) + SIZEOF(.data);
    ASSERT(_sstack + STACK_RESERVE <= _estack, "stm32f042: .data + .bss + .noinit leave less than STACK_RESERVE for the stack")
    ASSERT(_flash_end <= 0x08007C00, "stm32f042: the image reaches into the configuration page 0x08007C00")
    ASSERT(ORIGIN(CONFIG) == 0x08007C00, "stm32f042: the configuration page moved")
}

/* The few lines a Unity test binary needs to run on the emulated Cortex-M0
 * (tests/m0/run_unity.py): the entry point, Unity's character output and the exit, both
 * through two memory-mapped words the emulator watches.  Not firmware: test support. */
#include <stdint.h>

#include "m0_runtime.h"

/* Words the emulator hooks: a byte written to M0_OUT is output, a word written to M0_EXIT
 * ends the run with that status. */
#define M0_OUT ((volatile uint32_t *)0x40000000u)
#define M0_EXIT ((volatile uint32_t *)0x40000004u)

int main(void);
void m0_start(void) __attribute__((section(".text.m0_start"), noreturn));

void m0_putchar(int c)
{
    *M0_OUT = (uint32_t)(unsigned char)c;
}

void m0_start(void)
{
    *M0_EXIT = (uint32_t)main();
    for (;;) {
    }
}

#ifndef M0_RUNTIME_H
#define M0_RUNTIME_H

/** Unity's UNITY_OUTPUT_CHAR on the emulated Cortex-M0 (tests/m0/m0_runtime.c). */
void m0_putchar(int c);

#endif /* M0_RUNTIME_H */

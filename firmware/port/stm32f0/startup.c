/* Reset and the vector table of the STM32F042 (RM0091 "Interrupts and events", vector table, STM32F04x column;
 * PM0215 §2.3.4 "Vector table"): 16 system entries and 32 interrupt entries.  The reset
 * handler copies .data from flash, zeroes .bss and calls main(); no C library start files. */
#include <stdint.h>

#include "stm32f0_port.h"

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
int main(void);

void lm_stm32f0_reset(void);
void lm_stm32f0_default_handler(void);
void lm_stm32f0_systick_handler(void);
void lm_stm32f0_can_handler(void);

/* Reset: SP is already _estack (vector 0).  The loops are plain word copies (the linker script
 * aligns both ends to 4); the compiler may turn them into memcpy/memset, which use no data. */
void lm_stm32f0_reset(void)
{
    const uint32_t *src = &_sidata;
    for (uint32_t *dst = &_sdata; dst < &_edata;) {
        *dst++ = *src++;
    }
    for (uint32_t *dst = &_sbss; dst < &_ebss;) {
        *dst++ = 0u;
    }
    (void)main();
    lm_stm32f0_halt(LM_STM32F0_HALT_FAULT, 1u);  /* main() does not return */
}

/* Any exception nobody expects (NMI, HardFault, SVCall, PendSV, an interrupt never enabled):
 * record its number (IPSR, PM0215 §2.1.3) and halt; a running watchdog then resets the part. */
void lm_stm32f0_default_handler(void)
{
    uint32_t ipsr;
    __asm__ volatile("mrs %0, ipsr" : "=r"(ipsr));
    lm_stm32f0_halt(LM_STM32F0_HALT_FAULT, ipsr);
}

/* SysTick (exception 15): only advances the time base; the control step runs in main(). */
void lm_stm32f0_systick_handler(void)
{
    lm_stm32f0_ticks = lm_stm32f0_ticks + 1u;
}

/* IRQ 30, CEC_CAN: the bxCAN's four lines share it on the F042. */
void lm_stm32f0_can_handler(void)
{
    lm_stm32f0_can_irq();
}

typedef void (*lm_stm32f0_vector)(void);
#define D lm_stm32f0_default_handler

__attribute__((section(".vectors"), used)) static const lm_stm32f0_vector vectors[16 + 32] = {
    (lm_stm32f0_vector)(uintptr_t)&_estack, /*  0 initial SP */
    lm_stm32f0_reset,                       /*  1 Reset */
    D,                                      /*  2 NMI */
    D,                                      /*  3 HardFault */
    0, 0, 0, 0, 0, 0, 0,                    /*  4..10 reserved on ARMv6-M */
    D,                                      /* 11 SVCall */
    0, 0,                                   /* 12..13 reserved */
    D,                                      /* 14 PendSV */
    lm_stm32f0_systick_handler,             /* 15 SysTick */
    D,  /* IRQ  0 WWDG */
    D,  /* IRQ  1 PVD_VDDIO2 */
    D,  /* IRQ  2 RTC */
    D,  /* IRQ  3 FLASH */
    D,  /* IRQ  4 RCC_CRS */
    D,  /* IRQ  5 EXTI0_1 */
    D,  /* IRQ  6 EXTI2_3 */
    D,  /* IRQ  7 EXTI4_15 */
    D,  /* IRQ  8 TSC */
    D,  /* IRQ  9 DMA_CH1 */
    D,  /* IRQ 10 DMA_CH2_3 */
    D,  /* IRQ 11 DMA_CH4_5 */
    D,  /* IRQ 12 ADC_COMP */
    D,  /* IRQ 13 TIM1_BRK_UP_TRG_COM */
    D,  /* IRQ 14 TIM1_CC */
    D,  /* IRQ 15 TIM2 */
    D,  /* IRQ 16 TIM3 */
    0,  /* IRQ 17 reserved */
    0,  /* IRQ 18 reserved */
    D,  /* IRQ 19 TIM14 */
    0,  /* IRQ 20 reserved */
    D,  /* IRQ 21 TIM16 */
    D,  /* IRQ 22 TIM17 */
    D,  /* IRQ 23 I2C1 */
    0,  /* IRQ 24 reserved */
    D,  /* IRQ 25 SPI1 */
    D,  /* IRQ 26 SPI2 */
    D,  /* IRQ 27 USART1 */
    D,  /* IRQ 28 USART2 */
    0,  /* IRQ 29 reserved */
    lm_stm32f0_can_handler, /* IRQ 30 CEC_CAN */
    D,  /* IRQ 31 USB */
};

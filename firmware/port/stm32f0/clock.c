/* Clocks (RCC, FLASH wait states), the 1 ms SysTick and the independent watchdog. */
#include <stdbool.h>
#include <stdint.h>

#include "stm32f0_port.h"
#include "stm32f042.h"

/* Bounded waits count loop iterations: each is a volatile word read, a test and a branch,
 * at least 6 cycles on the Cortex-M0 (PM0215 §3.3: LDR 2, TST/CMP 1, branches 3 taken)
 * plus 1 per flash load and branch with 1 wait state.  The bounds below are at least ten
 * times the datasheet's worst case at the slowest clock the wait can run on. */
#define WAIT_HSE_LOOPS   25000u  /* >= 18 ms at HSI 8 MHz; tSU(HSE) 2 ms typ. (DS10152, HSE oscillator characteristics) */
#define WAIT_PLL_LOOPS   2500u   /* >= 1.8 ms at 8 MHz; tLOCK <= 200 us (DS10152, PLL characteristics) */
#define WAIT_SHORT_LOOPS 1000u   /* register read-backs: a few cycles on the part */
#define WAIT_IWDG_LOOPS  50000u  /* >= 6 ms at 48 MHz; PVU/RVU: 5 LSI periods <= 167 us (RM0091 IWDG_SR) */

static bool wait_set(volatile uint32_t *reg, uint32_t mask, uint32_t value, uint32_t loops)
{
    for (uint32_t i = 0u; i < loops; i++) {
        if ((*reg & mask) == value) {
            return true;
        }
    }
    return false;
}

/* RM0091 §7.2 "Clocks", §7.4.1-2, §3.5.1: HSE on, PLL = HSE/1 x 6 (or HSI/2 x 12), flash
 * latency 1 and the prefetch buffer *before* SYSCLK exceeds 24 MHz, then switch to PLL.
 * AHB and APB stay /1 (their reset values): HCLK = PCLK = SYSCLK. */
uint32_t lm_stm32f0_clock_init(void)
{
    uint32_t timeouts = 0u;
    lm_stm32f0_clock clock = LM_STM32F0_CLOCK_HSI8;
    uint32_t hz = 8000000u;
    RCC_CR |= RCC_CR_HSEON;
    const bool hse = wait_set(&RCC_CR, RCC_CR_HSERDY, RCC_CR_HSERDY, WAIT_HSE_LOOPS);
    if (!hse) {
        RCC_CR &= ~RCC_CR_HSEON;
        timeouts = LM_STM32F0_WAIT_HSERDY;
    }
    RCC_CFGR2 &= ~RCC_CFGR2_PREDIV_MASK;  /* PREDIV /1 */
    RCC_CFGR = (RCC_CFGR & ~(RCC_CFGR_PLLSRC_MASK | RCC_CFGR_PLLMUL_MASK | RCC_CFGR_HPRE_MASK |
                             RCC_CFGR_PPRE_MASK)) |
               (hse ? (RCC_CFGR_PLLSRC_HSE_PREDIV | RCC_CFGR_PLLMUL(6u))
                    : (RCC_CFGR_PLLSRC_HSI_DIV2 | RCC_CFGR_PLLMUL(12u)));
    RCC_CR |= RCC_CR_PLLON;
    if (!wait_set(&RCC_CR, RCC_CR_PLLRDY, RCC_CR_PLLRDY, WAIT_PLL_LOOPS)) {
        timeouts |= LM_STM32F0_WAIT_PLLRDY;  /* stay on HSI 8 MHz, 0 wait states */
    } else {
        /* §3.5.1: 1 wait state for 24 MHz < SYSCLK <= 48 MHz; read back before the switch */
        FLASH_ACR = (FLASH_ACR & ~FLASH_ACR_LATENCY_MASK) | FLASH_ACR_LATENCY_1WS |
                    FLASH_ACR_PRFTBE;
        if (!wait_set(&FLASH_ACR, FLASH_ACR_LATENCY_MASK, FLASH_ACR_LATENCY_1WS,
                      WAIT_SHORT_LOOPS)) {
            timeouts |= LM_STM32F0_WAIT_LATENCY;  /* stay on HSI 8 MHz */
        } else {
            RCC_CFGR = (RCC_CFGR & ~RCC_CFGR_SW_MASK) | RCC_CFGR_SW_PLL;
            if (!wait_set(&RCC_CFGR, RCC_CFGR_SWS_MASK, RCC_CFGR_SWS_PLL, WAIT_SHORT_LOOPS)) {
                RCC_CFGR &= ~RCC_CFGR_SW_MASK;  /* back to HSI (1 wait state is fine there) */
                timeouts |= LM_STM32F0_WAIT_SWS;
            } else {
                clock = hse ? LM_STM32F0_CLOCK_HSE_PLL48 : LM_STM32F0_CLOCK_HSI_PLL48;
                hz = 48000000u;
            }
        }
    }
    lm_stm32f0_record_wait_timeout(timeouts);
    lm_stm32f0_status.clock = clock;
    return hz;
}

/* PM0215 §4.4: SysTick from the processor clock, an interrupt every 1 ms: RVR = HCLK/1000 - 1
 * (47999 at 48 MHz), the counter cleared so the first interrupt comes one full period after
 * ENABLE. */
void lm_stm32f0_systick_start(uint32_t hclk_hz)
{
    SYST_RVR = hclk_hz / 1000u - 1u;
    SYST_CVR = 0u;
    SYST_CSR = SYST_CSR_CLKSOURCE | SYST_CSR_TICKINT | SYST_CSR_ENABLE;
}

/* RM0091, IWDG functional description: the key 0xCCCC starts the watchdog (and forces LSI on); 0x5555 opens PR and
 * RLR.  Prescaler /4 (PR = 0) -> 10 kHz at LSI 40 kHz; RLR = 499 -> timeout (499+1) x 4 /
 * f_LSI = 50 ms nominal, 40 ms at LSI 50 kHz, 66.7 ms at 30 kHz (the datasheet's LSI range).
 * The step period is at most 20 ms, so the watchdog bites after two missed steps at worst. */
#define IWDG_PRESCALER_DIV4 0u
#define IWDG_RELOAD 499u

void lm_stm32f0_iwdg_start(void)
{
    IWDG_KR = IWDG_KEY_START;
    IWDG_KR = IWDG_KEY_ACCESS;
    IWDG_PR = IWDG_PRESCALER_DIV4;
    IWDG_RLR = IWDG_RELOAD;
    if (!wait_set(&IWDG_SR, IWDG_SR_PVU | IWDG_SR_RVU, 0u, WAIT_IWDG_LOOPS)) {
        lm_stm32f0_record_wait_timeout(LM_STM32F0_WAIT_IWDG);
    }
    IWDG_KR = IWDG_KEY_RELOAD;
}

void lm_stm32f0_iwdg_kick(void)
{
    IWDG_KR = IWDG_KEY_RELOAD;
}

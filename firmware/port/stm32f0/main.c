/* The controller node's image for the STM32F042: bring-up, then the control loop.
 *
 * Bring-up order (each stage recorded in lm_stm32f0_status.stage):
 *   clocks (48 MHz) -> configuration page (bad: halt, no watchdog, no frames) ->
 *   lm_ctrlnode_init(now = 0) (refused: halt likewise) -> PA11/PA12 -> bxCAN (bit timing,
 *   filters for the gait's k legs, leave init mode) -> IWDG -> SysTick.
 * Timing rule (issue 16 contract): the first SysTick interrupt is control time 0:
 * lm_ctrlnode_step(now = 0) (init, at time 0, has sent nothing); then one step every
 * step_period_us, each given its scheduled time k x step_period_us (wrapping uint32_t),
 * never a clock reading.  A step that starts late (the previous one ran past its period)
 * still gets its scheduled time and is counted in late_steps.  WFI between steps; the
 * watchdog is reloaded after each step that returned. */
#include <stdbool.h>
#include <stdint.h>

#include "config_page.h"
#include "locomata/ctrlnode.h"
#include "locomata/gait_catalog.h"
#include "stm32f0_port.h"
#include "stm32f042.h"

__attribute__((used, externally_visible)) volatile lm_stm32f0_node_status lm_stm32f0_status;
__attribute__((used, externally_visible)) volatile uint32_t lm_stm32f0_ticks;

/* The last assertion, kept across a watchdog reset (.noinit is neither loaded nor zeroed):
 * valid when magic == LM_STM32F0_ASSERT_MAGIC.  ELF symbol `lm_stm32f0_last_assert`:
 * {magic, line, file address, count}. */
#define LM_STM32F0_ASSERT_MAGIC 0x41535254u /* "TRSA" */
__attribute__((section(".noinit"), used, externally_visible)) volatile uint32_t lm_stm32f0_last_assert[4];

static lm_ctrlnode node;

void lm_stm32f0_record_wait_timeout(uint32_t bit)
{
    lm_stm32f0_status.wait_timeouts |= bit;
}

/* Stop for good: interrupts masked, SysTick and the CAN interrupt off, the core asleep.  A
 * running IWDG resets the part within its timeout (50 ms nominal); before it is started
 * (bad configuration) the part stays halted. */
_Noreturn void lm_stm32f0_halt(lm_stm32f0_halt_reason why, uint32_t detail)
{
    lm_stm32f0_irq_off();
    lm_stm32f0_status.halt = why;
    lm_stm32f0_status.halt_detail = detail;
    lm_stm32f0_status.stage = LM_STM32F0_STAGE_HALTED;
    SYST_CSR = 0u;
    NVIC_ICER = 0xFFFFFFFFu;
    for (;;) {
        __asm__ volatile("wfi");
    }
}

/* hal.h: a violated precondition.  Record file and line (in the status and in .noinit) and
 * halt: the watchdog, running by then, resets the part; RCC_CSR.IWDGRSTF at the next boot
 * (lm_stm32f0_status.reset_flags) and lm_stm32f0_last_assert tell why.  Never returns. */
void lm_hal_assert_failed(const char *file, int line)
{
    lm_stm32f0_irq_off();
    lm_stm32f0_status.assert_file = (uint32_t)(uintptr_t)file;
    lm_stm32f0_status.assert_line = (uint32_t)line;
    if (lm_stm32f0_last_assert[0] != LM_STM32F0_ASSERT_MAGIC) {
        lm_stm32f0_last_assert[0] = LM_STM32F0_ASSERT_MAGIC;
        lm_stm32f0_last_assert[3] = 0u;
    }
    lm_stm32f0_last_assert[1] = (uint32_t)line;
    lm_stm32f0_last_assert[2] = (uint32_t)(uintptr_t)file;
    lm_stm32f0_last_assert[3] = lm_stm32f0_last_assert[3] + 1u;
    lm_stm32f0_halt(LM_STM32F0_HALT_ASSERT, (uint32_t)line);
}

static void node_config(lm_ctrlnode_config *cfg, const lm_cfgpage *page)
{
    *cfg = (lm_ctrlnode_config){0};
    cfg->port = lm_stm32f0_can_port();
    cfg->controller = LM_CTRL_SYNC;
    cfg->gait_id = page->gait_id;
    cfg->cycle_time_ms = 0u;
    cfg->min_support_legs = page->min_support_legs;
}

int main(void)
{
    lm_stm32f0_status.layout = LM_STM32F0_STATUS_LAYOUT;
    lm_stm32f0_status.stage = LM_STM32F0_STAGE_RESET;
    lm_stm32f0_status.reset_flags = RCC_CSR & RCC_CSR_RESET_FLAGS;
    RCC_CSR |= RCC_CSR_RMVF;

    const uint32_t hclk = lm_stm32f0_clock_init();
    lm_stm32f0_status.hclk_hz = hclk;
    lm_stm32f0_status.stage = LM_STM32F0_STAGE_CLOCK;

    lm_cfgpage page;
    const lm_cfgpage_result pr = lm_cfgpage_parse(
        (const uint8_t *)(uintptr_t)STM32_CONFIG_PAGE, lm_gait_catalog_count(), &page);
    lm_stm32f0_status.config = pr;
    if (pr != LM_CFGPAGE_OK && pr != LM_CFGPAGE_ERASED) {
        lm_stm32f0_halt(LM_STM32F0_HALT_CONFIG, pr);
    }
    lm_stm32f0_status.gait_id = page.gait_id;
    lm_stm32f0_status.min_support_legs = page.min_support_legs;
    lm_stm32f0_status.step_period_us = page.step_period_us;
    lm_ctrlnode_config cfg;
    node_config(&cfg, &page);
    /* lm_ctrlnode_init(now = 0): control time 0 is the first SysTick, but init sends nothing
     * and reads no clock, so calling it here is the same as calling it there, and a
     * configuration the node refuses stops the part before the watchdog runs */
    const lm_err init = lm_ctrlnode_init(&node, &cfg, 0u);
    if (init != LM_OK) {
        lm_stm32f0_halt(LM_STM32F0_HALT_NODE_INIT, (uint32_t)init);
    }
    const uint8_t legs = node.legs;
    lm_stm32f0_status.legs = legs;
    lm_stm32f0_status.stage = LM_STM32F0_STAGE_CONFIG;

    lm_stm32f0_gpio_can_pins();
    (void)lm_stm32f0_can_init(hclk, legs);
    lm_stm32f0_status.stage = LM_STM32F0_STAGE_CAN;
    lm_stm32f0_iwdg_start();
    lm_stm32f0_status.stage = LM_STM32F0_STAGE_WATCHDOG;
    lm_stm32f0_systick_start(hclk);
    lm_stm32f0_status.stage = LM_STM32F0_STAGE_TICKING;

    const uint32_t period_ms = page.step_period_us / 1000u;
    uint32_t due = 1u;      /* SysTick count at which the next step is due: the first tick */
    uint32_t now_us = 0u;   /* its control time */
    for (;;) {
        /* sleep until the step is due: test with interrupts masked, WFI (it wakes on a pending
         * interrupt even with PRIMASK set: PM0215, "WFI" and "Power management"), then unmask so the interrupt runs */
        lm_stm32f0_irq_off();
        if ((int32_t)(lm_stm32f0_ticks - due) < 0) {
            __asm__ volatile("wfi");
        }
        lm_stm32f0_irq_on();
        const uint32_t lag = lm_stm32f0_ticks - due;
        if ((int32_t)lag < 0) {
            continue;
        }
        lm_stm32f0_status.stage = LM_STM32F0_STAGE_RUNNING;
        if (lag != 0u) {
            lm_stm32f0_status.late_steps++;
            if (lag > lm_stm32f0_status.max_lag_ms) {
                lm_stm32f0_status.max_lag_ms = lag;
            }
        }
        lm_stm32f0_status.now_us = now_us;
        lm_ctrlnode_step(&node, now_us);
        lm_stm32f0_status.cycle_us = node.cycle_us;
        lm_stm32f0_iwdg_kick();
        lm_stm32f0_status.steps++;
        due += period_ms;
        now_us += page.step_period_us;
    }
}

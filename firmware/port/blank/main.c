/* The blank port's program: one controller application and one leg node, stepped forever
 * on a made-up clock.  It exists to prove that the whole firmware links for a Cortex-M0
 * with no C library, no start files and no host (make firmware-cross), and to show a real
 * port where its pieces go.  A real board runs the controller and each leg node on
 * different MCUs; see docs/firmware.md, "Porting to a microcontroller". */
#include <stdbool.h>
#include <stdint.h>

#include "hal_blank.h"
#include "locomata/ctrlnode.h"
#include "locomata/legnode.h"

/* Everything static: no heap, sizes known at link time. */
static lm_ctrlnode controller;
static lm_legnode leg_node;

/* A real port reads a free-running 1 MHz timer here (e.g. a 32-bit TIM counter); the
 * firmware only needs a wrapping microsecond count. */
static uint32_t blank_now_us(void)
{
    static uint32_t fake_us;
    fake_us += 1000u;
    return fake_us;
}

/* A real leg port reads the hip switches h1..h3, the knee limit switches, the foot contact
 * and the joint encoders here. */
static void blank_read_sensors(lm_leg_feedback *fb)
{
    fb->h1 = false;
    fb->h2 = false;
    fb->h3 = false;
    fb->knee_raised = false;
    fb->knee_lowered = true;
    fb->contact = true;
    fb->hip_mrad = 0;
    fb->knee_mrad = 0;
}

/* A real leg port drives the two three-state actuators (H-bridges) here. */
static void blank_drive_actuators(const lm_leg_cmd *cmd)
{
    (void)cmd;
}

int main(void)
{
    const lm_ctrlnode_config cfg = {
        .port = lm_blank_port(0),
        .controller = LM_CTRL_SYNC,
        .gait_id = 0,
        .cycle_time_ms = 0,
    };
    uint32_t now = blank_now_us();
    if (lm_ctrlnode_init(&controller, &cfg, now) != LM_OK ||
        lm_legnode_init(&leg_node, lm_blank_port(1), 1, now) != LM_OK) {
        lm_hal_assert_failed(__FILE__, __LINE__);
    }
    for (;;) {
        lm_leg_feedback sensors;
        lm_leg_cmd actuators;
        now = blank_now_us();
        lm_ctrlnode_step(&controller, now);
        blank_read_sensors(&sensors);
        lm_legnode_step(&leg_node, now, &sensors, &actuators);
        blank_drive_actuators(&actuators);
    }
}

/* ---- start-up: what a C runtime would otherwise do ------------------------------------- */

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;

void lm_blank_reset(void);
void lm_blank_fault(void);

/* Copy initialised data from flash, zero .bss, run main. */
void lm_blank_reset(void)
{
    const uint32_t *src = &_sidata;
    for (uint32_t *dst = &_sdata; dst < &_edata;) {
        *dst++ = *src++;
    }
    for (uint32_t *dst = &_sbss; dst < &_ebss;) {
        *dst++ = 0u;
    }
    (void)main();
    for (;;) {
    }
}

/* Any exception other than reset: stop (a real port resets through its watchdog). */
void lm_blank_fault(void)
{
    for (;;) {
    }
}

/* Cortex-M0 vector table: initial stack pointer, reset, then NMI, HardFault. */
typedef void (*lm_blank_vector)(void);
__attribute__((section(".vectors"), used)) static const lm_blank_vector vectors[4] = {
    (lm_blank_vector)(uintptr_t)&_estack,
    lm_blank_reset,
    lm_blank_fault,
    lm_blank_fault,
};

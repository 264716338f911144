/* --controller-image: the controller node's image on the emulated MCU, in lockstep with the
 * simulated bus (sim_image.h). */
#define _POSIX_C_SOURCE 200809L
#include "sim_image.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "sim_err.h"

#define NS_PER_US 1000u
#define NS_PER_MS 1000000u

static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* IEEE 802.3 CRC-32 (reflected, polynomial 0xEDB88320), as zlib.crc32 */
static uint32_t crc32_ieee(const uint8_t *p, size_t n)
{
    uint32_t c = 0xFFFFFFFFu;
    for (size_t i = 0; i < n; i++) {
        c ^= p[i];
        for (int k = 0; k < 8; k++) {
            c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
        }
    }
    return ~c;
}

static void put32(uint8_t *p, uint32_t v)
{
    for (int i = 0; i < 4; i++) {
        p[i] = (uint8_t)(v >> (8 * i));
    }
}

void sim_image_config_page(uint8_t out[16], uint8_t gait_id, uint8_t min_support_legs,
                           uint32_t step_period_us)
{
    memset(out, 0, 16);
    put32(out, 0x46434D4Cu); /* "LMCF" */
    out[4] = 1;              /* version */
    out[5] = gait_id;
    out[6] = min_support_legs;
    out[7] = 0;
    put32(out + 8, step_period_us);
    put32(out + 12, crc32_ieee(out, 12));
}

/* A frame the node transmits: through the port's HAL, so that the injected faults of the
 * controller's port act as on the host-built node: bus-off refuses it (the model sees a bit
 * error: TEC += 8), silent loses it (the model sees it go), delay holds it on the bus. */
static emu_tx_outcome image_tx(void *user, const lm_can_frame *f, uint64_t now_ns)
{
    sim_image *im = user;
    if (!lm_hal_can_send(im->port, f)) {
        im->tx_refused++;
        return EMU_TX_BIT_ERROR;
    }
    int64_t after = (int64_t)now_ns - (int64_t)im->ek_ns;
    if (im->tx_frames == 0 || after < im->tx_after_min_ns) {
        im->tx_after_min_ns = after;
    }
    if (im->tx_frames == 0 || after > im->tx_after_max_ns) {
        im->tx_after_max_ns = after;
    }
    im->tx_frames++;
    return EMU_TX_OK;
}

int sim_image_open(sim_image *im, const char *path, lm_hal_port *port, uint8_t gait_id,
                   uint8_t min_support_legs, uint32_t period_us, uint32_t guard_us,
                   bool hse_absent)
{
    memset(im, 0, sizeof *im);
    im->path = path;
    im->port = port;
    im->period_us = period_us;
    im->guard_us = guard_us;
    sim_image_config_page(im->config, gait_id, min_support_legs, period_us);
    emu_mcu_config cfg;
    memset(&cfg, 0, sizeof cfg);
    cfg.config = im->config;
    cfg.config_len = sizeof im->config;
    cfg.hse_absent = hse_absent;
    cfg.tx = image_tx;
    cfg.tx_user = im;
    cfg.step_period_us = period_us;
    char err[1024];
    im->mcu = emu_mcu_open(path, &cfg, err, sizeof err);
    if (im->mcu == NULL) {
        sim_err("--controller-image %s", err);
        return -1;
    }
    static const char *const names[2] = {"lm_stm32f0_status", "lm_stm32f0_can"};
    for (unsigned i = 0; i < 2u; i++) {
        if (!emu_mcu_symbol(im->mcu, names[i], &im->status[i].addr, &im->status[i].size)) {
            im->status[i].size = 0;
        }
    }
    return 0;
}

static int run_to(sim_image *im, uint64_t t_ns)
{
    if (emu_mcu_now_ns(im->mcu) >= t_ns) {
        return 0;
    }
    emu_run_result r = emu_mcu_run(im->mcu, t_ns, false);
    if (r == EMU_RUN_ERROR) {
        sim_err("--controller-image %s", emu_mcu_error(im->mcu));
        return -1;
    }
    if (r == EMU_RUN_HALTED) {
        sim_err("--controller-image %s: the image halted (BKPT)", im->path);
        return -1;
    }
    return 0;
}

static int check_halt(sim_image *im);

int sim_image_tick(sim_image *im, uint64_t k)
{
    double c0 = cpu_now();
    int rc = -1;
    const uint64_t p_ns = (uint64_t)im->period_us * NS_PER_US;
    const uint64_t g_ns = (uint64_t)im->guard_us * NS_PER_US;
    if (!im->locked) {
        /* from reset to SysTick enabled: S, and E_0 = S + 1 ms */
        emu_run_result r =
            emu_mcu_run(im->mcu, (uint64_t)SIM_IMAGE_BOOT_MAX_MS * NS_PER_MS, true);
        if (r == EMU_RUN_ERROR) {
            sim_err("--controller-image %s", emu_mcu_error(im->mcu));
            goto out;
        }
        if (r != EMU_RUN_SYSTICK_ENABLED) {
            sim_err("--controller-image %s: the image did not enable SysTick within %u ms of "
                    "emulated time after reset (a bad configuration page halts the node: see its "
                    "status struct)",
                    im->path, SIM_IMAGE_BOOT_MAX_MS);
            goto out;
        }
        emu_mcu_stats s;
        emu_mcu_stats_get(im->mcu, &s);
        im->e0_ns = s.systick_enabled_ns + NS_PER_MS;
        im->locked = true;
    }
    const uint64_t ek = im->e0_ns + k * p_ns;
    if (run_to(im, ek - g_ns) != 0) {
        goto out;
    }
    /* the frames this tick has for the controller, in the bus's order, onto the wire */
    lm_can_frame f;
    while (im->port->bus->api->receive(im->port->bus, im->port, &f)) {
        if (!emu_mcu_wire_push(im->mcu, &f)) {
            im->wire_lost++;
        }
    }
    im->ek_ns = ek;
    if (run_to(im, ek + p_ns - g_ns) != 0) {
        goto out;
    }
    emu_mcu_stats s;
    emu_mcu_stats_get(im->mcu, &s);
    if (s.in_step) {
        im->overruns++;
        if (getenv("SIM_IMAGE_DEBUG") != NULL) {
            fprintf(stderr, "overrun at tick %llu\n", (unsigned long long)k);
        }
    }
    rc = check_halt(im);
out:
    im->cpu_s += cpu_now() - c0;
    return rc;
}

/* the port's status words (firmware/port/stm32f0/stm32f0_port.h: every field a 32-bit word
 * at a fixed offset) */
#define ST_STAGE 4u
#define ST_CLOCK 8u
#define ST_HALT 48u
#define ST_HALT_DETAIL 52u
#define ST_WAIT 44u
#define ST_CONFIG 20u
#define ST_GAIT 24u
#define ST_SUPPORT 28u
#define ST_PERIOD 32u
#define ST_STEPS 56u
#define ST_LATE 60u
#define CAN_TX_REFUSED_FULL 4u
#define CAN_TX_REFUSED_BUSOFF 8u
#define CAN_RX_RING_FULL 36u
#define CAN_FIFO_OVERRUN 52u
#define CAN_BOFF 64u
#define CAN_IRQS 80u
#define STAGE_HALTED 7u

/* which status struct (sim_image.status) */
#define NODE_STATUS 0u
#define CAN_STATUS 1u

static bool status_word(const sim_image *im, unsigned which, uint32_t off, uint32_t *v)
{
    return im->status[which].size >= off + 4u &&
           emu_mcu_read(im->mcu, im->status[which].addr + off, v, 4);
}

/* status layout 2 added cycle_us at offset 80 (the layout word says which) */
#define ST_LAYOUT 0u
#define ST_CYCLE 80u
#define LAYOUT_CYCLE 2u

bool sim_image_cycle_us(const sim_image *im, uint32_t *cycle_us)
{
    uint32_t layout;
    return status_word(im, NODE_STATUS, ST_LAYOUT, &layout) && layout >= LAYOUT_CYCLE &&
           status_word(im, NODE_STATUS, ST_CYCLE, cycle_us);
}

static const char *stage_name(uint32_t s)
{
    static const char *const names[] = {"reset", "clock", "config", "can", "watchdog",
                                        "ticking", "running", "halted"};
    return s < sizeof names / sizeof names[0] ? names[s] : "unknown";
}

static const char *halt_name(uint32_t h)
{
    static const char *const names[] = {"none", "bad configuration page", "no bit timing",
                                        "lm_ctrlnode_init refused the configuration",
                                        "firmware assertion", "unexpected exception"};
    return h < sizeof names / sizeof names[0] ? names[h] : "unknown";
}

/* The node halted (its status word says so): an error naming why. */
static int check_halt(sim_image *im)
{
    uint32_t stage, halt = 0, detail = 0;
    if (!status_word(im, NODE_STATUS, ST_STAGE, &stage) || stage != STAGE_HALTED) {
        return 0;
    }
    (void)status_word(im, NODE_STATUS, ST_HALT, &halt);
    (void)status_word(im, NODE_STATUS, ST_HALT_DETAIL, &detail);
    sim_err("--controller-image %s: the node halted: %s (lm_stm32f0_status.halt %u, detail %u)",
            im->path, halt_name(halt), (unsigned)halt, (unsigned)detail);
    return -1;
}

static double mean(const emu_stat *s)
{
    return s->n > 0 ? s->sum / (double)s->n : 0.0;
}

void sim_image_results_get(const sim_image *im, sim_image_results *r)
{
    memset(r, 0, sizeof *r);
    if (im->mcu == NULL) {
        return;
    }
    emu_mcu_stats s;
    emu_mcu_stats_get(im->mcu, &s);
    r->present = true;
    r->file = im->path;
    r->steps = (double)s.step_cycles.n;
    r->cycles_per_step_min = (double)s.step_cycles.min;
    r->cycles_per_step_mean = mean(&s.step_cycles);
    r->cycles_per_step_max = (double)s.step_cycles.max;
    r->step_mean_s = mean(&s.step_ns) * 1e-9;
    r->step_max_s = (double)s.step_ns.max * 1e-9;
    double hz = s.hclk_hz > 0 ? (double)s.hclk_hz : 1.0;
    r->latency_systick_max_cycles = (double)s.latency_systick.max;
    r->latency_systick_mean_cycles = mean(&s.latency_systick);
    r->latency_systick_max_s = (double)s.latency_systick.max / hz;
    r->latency_can_max_cycles = (double)s.latency_can.max;
    r->latency_can_mean_cycles = mean(&s.latency_can);
    r->latency_can_max_s = (double)s.latency_can.max / hz;
    r->irqs_systick = (double)s.latency_systick.n;
    r->irqs_can = (double)s.latency_can.n;
    r->rx_fifo_max_s = (double)s.rx_fifo_ns.max * 1e-9;
    r->rx_wire_max_s = (double)s.rx_wire_ns.max * 1e-9;
    r->rx_frames_read = (double)s.rx_fifo_ns.n;
    r->have_tx = im->tx_frames > 0;
    r->tx_after_tick_min_s = (double)im->tx_after_min_ns * 1e-9;
    r->tx_after_tick_max_s = (double)im->tx_after_max_ns * 1e-9;
    r->tx_frames = (double)im->tx_frames;
    r->tx_refused = (double)im->tx_refused;
    r->overruns = im->overruns;
    r->watchdog_resets = s.resets_iwdg;
    r->software_resets = s.resets_software;
    r->wire_lost = im->wire_lost;
    r->can_tx_frames = s.can.tx_frames;
    r->can_rx_frames = s.can.rx_frames;
    r->can_rx_filtered = s.can.rx_filtered;
    r->can_rx_overruns = s.can.rx_overruns;
    r->can_fifo_max = s.can.fifo_max;
    r->can_bus_off_entries = s.can.bus_off_entries;
    bool from_hse = false;
    r->clock = emu_mcu_clock_source(im->mcu, &from_hse);
    r->hse_fallback = !from_hse;
    uint32_t v;
    if (status_word(im, NODE_STATUS, ST_STAGE, &v)) {
        r->have_status = true;
        r->node_stage = stage_name(v);
        uint32_t w[6] = {0};
        const uint32_t off[6] = {ST_CLOCK, ST_HALT, ST_HALT_DETAIL, ST_STEPS, ST_LATE, ST_WAIT};
        for (int i = 0; i < 6; i++) {
            (void)status_word(im, NODE_STATUS, off[i], &w[i]);
        }
        r->node_clock = w[0];
        r->node_halt = w[1];
        r->node_halt_detail = w[2];
        r->node_steps = w[3];
        r->node_late_steps = w[4];
        r->node_wait_timeouts = w[5];
        r->hse_fallback = w[0] != 1u; /* LM_STM32F0_CLOCK_HSE_PLL48 */
        uint32_t c[4] = {0};
        const uint32_t coff[4] = {ST_CONFIG, ST_GAIT, ST_SUPPORT, ST_PERIOD};
        for (int i = 0; i < 4; i++) {
            (void)status_word(im, NODE_STATUS, coff[i], &c[i]);
        }
        r->node_config = c[0];
        r->node_gait_id = c[1];
        r->node_min_support_legs = c[2];
        r->node_step_period_us = c[3];
    }
    if (status_word(im, CAN_STATUS, CAN_IRQS, &v)) {
        r->have_can_status = true;
        r->drv_irqs = v;
        uint32_t w[5] = {0};
        const uint32_t off[5] = {CAN_TX_REFUSED_BUSOFF, CAN_TX_REFUSED_FULL, CAN_RX_RING_FULL,
                                 CAN_FIFO_OVERRUN, CAN_BOFF};
        for (int i = 0; i < 5; i++) {
            (void)status_word(im, CAN_STATUS, off[i], &w[i]);
        }
        r->drv_tx_refused_busoff = w[0];
        r->drv_tx_refused_full = w[1];
        r->drv_rx_ring_full = w[2];
        r->drv_fifo_overrun = w[3];
        r->drv_boff_entries = w[4];
    }
    r->hclk_hz = (double)s.hclk_hz;
    r->flash_latency = s.flash_latency;
    r->instructions = (double)s.instructions;
    r->cycles = (double)s.cycles;
    r->emulated_s = (double)s.now_ns * 1e-9;
    r->cpu_s = im->cpu_s;
    r->emulated_per_cpu = im->cpu_s > 0 ? r->emulated_s / im->cpu_s : 0.0;
}

void sim_image_close(sim_image *im)
{
    emu_mcu_close(im->mcu);
    im->mcu = NULL;
}

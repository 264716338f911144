/* Shift-register synchronous controller: see shiftreg.h and docs/controllers.md. */
#include "locomata/shiftreg.h"

#include <stddef.h>
#include <string.h>

#include "locomata/hal.h"

/* A valid table's cycle time in ticks (validation errors first, with their place). */
static lm_err valid_cycle_ticks(const lm_gait *g, lm_gait_where *where, uint32_t *tau)
{
    lm_err e = lm_gait_validate(g, where);
    if (e != LM_OK) {
        return e;
    }
    return lm_gait_cycle_ticks(g, tau);
}

/* Both initialisers end here, the gait validated and its cycle tau ticks long. */
static lm_err start(lm_shiftreg *s, const lm_gait *g, uint32_t tau, uint32_t cycle_us)
{
    lm_err e = lm_tickgen_init(&s->timer, tau, cycle_us);
    if (e != LM_OK) {
        return e;
    }
    s->gait = *g;
    s->stage = 0u;
    s->tick_in_stage = 0u;
    s->rows_skipped = 0u;
    for (unsigned i = 0; i < LM_GAIT_MAX_LEGS; i++) {
        lm_legseq_init(&s->leg[i]);
    }
    return LM_OK;
}

lm_err lm_shiftreg_init(lm_shiftreg *s, const lm_gait *g, uint32_t cycle_us,
                        lm_gait_where *where)
{
    if (s == NULL || g == NULL) {
        return LM_E_NULL;
    }
    uint32_t tau = 0u;
    lm_err e = valid_cycle_ticks(g, where, &tau);
    return e != LM_OK ? e : start(s, g, tau, cycle_us);
}

lm_err lm_shiftreg_init_tick(lm_shiftreg *s, const lm_gait *g, uint32_t tick_us,
                             lm_gait_where *where)
{
    if (s == NULL || g == NULL) {
        return LM_E_NULL;
    }
    uint32_t tau = 0u;
    lm_err e = valid_cycle_ticks(g, where, &tau);
    if (e != LM_OK) {
        return e;
    }
    uint64_t cycle = (uint64_t)tau * tick_us;
    if (cycle == 0u || cycle > LM_TICKGEN_CYCLE_MAX_US) {
        return LM_E_CYCLE_RANGE;
    }
    return start(s, g, tau, (uint32_t)cycle);
}

lm_err lm_shiftreg_set_cycle(lm_shiftreg *s, uint32_t cycle_us, uint32_t now_us)
{
    if (s == NULL) {
        return LM_E_NULL;
    }
    return lm_tickgen_set_cycle(&s->timer, cycle_us, now_us);
}

/* Shift the register by `ticks` ticks.  Whole cycles return it to where it was, so only
 * ticks mod tau are played; rows entered and left between two steps are counted. */
static void shiftreg_advance(lm_shiftreg *s, uint32_t ticks)
{
    uint32_t n = s->gait.rows;
    uint32_t tau = s->timer.tau_ticks;
    if (ticks >= tau) {
        s->rows_skipped += (ticks / tau) * n;
        ticks %= tau;
    }
    s->tick_in_stage += ticks;
    uint32_t shifts = 0u;
    while (s->tick_in_stage >= s->gait.duration[s->stage]) {
        s->tick_in_stage -= s->gait.duration[s->stage];
        s->stage = (uint8_t)((s->stage + 1u) % n);
        shifts++;
    }
    if (shifts > 1u) {
        s->rows_skipped += shifts - 1u;
    }
}

void lm_shiftreg_step(lm_shiftreg *s, const lm_leg_feedback fb[], uint32_t now_us,
                      lm_ctrl_output *out)
{
    LM_ASSERT(s != NULL && fb != NULL && out != NULL);
    if (s == NULL || fb == NULL || out == NULL) {
        return;
    }
    shiftreg_advance(s, lm_tickgen_step(&s->timer, now_us));
    memset(out, 0, sizeof *out);
    lm_row row = s->gait.row[s->stage];
    out->stage = s->stage;
    out->state = row;
    for (unsigned i = 0; i < s->gait.legs; i++) {
        uint32_t leg_faults = 0u;
        bool transfer = (((unsigned)row >> i) & 1u) != 0u;
        out->leg[i] = lm_legseq_step(&s->leg[i], transfer, &fb[i], now_us, &leg_faults);
        if (leg_faults != 0u && out->fault_leg == 0u) {
            out->fault_leg = (uint8_t)(i + 1u);
        }
        out->faults |= leg_faults;
    }
}

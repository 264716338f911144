/* What the synchronous controllers share: see sync.h. */
#include "locomata/sync.h"

#include <stddef.h>

#include "locomata/faults.h"
#include "locomata/hal.h"
#include "locomata/knee.h"

void lm_sync_default_config(lm_sync_config *c, uint32_t cycle_us)
{
    LM_ASSERT(c != NULL);
    if (c == NULL) {
        return;
    }
    c->cycle_us = cycle_us;
    c->tick_us = 0u;
    c->transfer_timeout_us = LM_TRANSFER_TIMEOUT_US;
    c->knee_timeout_us = LM_KNEE_TIMEOUT_US;
}

lm_err lm_sync_start(lm_tickgen *timer, lm_legseq leg[LM_GAIT_MAX_LEGS], uint32_t tau_ticks,
                     const lm_sync_config *cfg)
{
    if (cfg->transfer_timeout_us == 0u || cfg->knee_timeout_us == 0u) {
        return LM_E_ZERO_DURATION;
    }
    uint32_t cycle_us = cfg->cycle_us;
    if (cycle_us == 0u) {
        uint64_t cycle = (uint64_t)tau_ticks * cfg->tick_us;
        if (cycle == 0u || cycle > LM_TICKGEN_CYCLE_MAX_US) {
            return LM_E_CYCLE_RANGE;
        }
        cycle_us = (uint32_t)cycle;
    }
    lm_err e = lm_tickgen_init(timer, tau_ticks, cycle_us);
    if (e != LM_OK) {
        return e;
    }
    for (unsigned i = 0; i < LM_GAIT_MAX_LEGS; i++) {
        lm_legseq_init(&leg[i]);
        lm_legseq_set_transfer_timeout(&leg[i], cfg->transfer_timeout_us);
        lm_knee_set_timeout(&leg[i].knee, cfg->knee_timeout_us);
    }
    return LM_OK;
}

void lm_sync_advance(const lm_sync_tables *t, uint32_t ticks, uint8_t *state,
                     uint32_t *ticks_in_state, uint32_t *skipped)
{
    if (ticks >= t->tau_ticks) {
        /* every state of the cycle was passed (ticks / tau) times */
        *skipped += (ticks / t->tau_ticks) * t->states;
        ticks %= t->tau_ticks;
    }
    *ticks_in_state += ticks;
    uint32_t moves = 0u;
    while (*ticks_in_state >= t->duration[*state]) {
        *ticks_in_state -= t->duration[*state];
        *state = t->next[*state];
        moves++;
    }
    if (moves > 1u) {
        *skipped += moves - 1u;
    }
}

void lm_sync_legs_step(lm_legseq leg[LM_GAIT_MAX_LEGS], uint8_t legs, lm_row row,
                       const lm_leg_feedback fb[], uint32_t now_us, lm_ctrl_output *out)
{
    for (unsigned i = 0; i < legs; i++) {
        uint32_t leg_faults = 0u;
        bool transfer = (((unsigned)row >> i) & 1u) != 0u;
        out->leg[i] = lm_legseq_step(&leg[i], transfer, &fb[i], now_us, &leg_faults);
        if (leg_faults != 0u && out->fault_leg == 0u) {
            out->fault_leg = (uint8_t)(i + 1u);
        }
        out->faults |= leg_faults;
    }
}

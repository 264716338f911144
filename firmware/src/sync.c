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

/**
 * @file sync.h
 * @brief What the two synchronous controllers share: the shift register (shiftreg.h) and
 *        the combinational controller (combinational.h) take the same settings, clock their
 *        register with the same timing generator (tickgen.h) and drive each leg through the
 *        same hip/knee sequencer (legseq.h).
 *
 * The register: a state (the shift register's stage = row index; the combinational
 * controller's output state m) and the ticks spent in it.  Each tick the timing generator
 * delivers counts against the state's duration; when the count reaches it the register
 * moves to the next state (the shift register's wiring r -> r + 1 mod n; the combinational
 * network's next[m]).  Both are the same loop over two tables indexed by the state,
 * lm_sync_advance().
 */
#ifndef LOCOMATA_SYNC_H
#define LOCOMATA_SYNC_H

#include <stdbool.h>
#include <stdint.h>

#include "locomata/controller.h"
#include "locomata/err.h"
#include "locomata/gait.h"
#include "locomata/leg.h"
#include "locomata/legseq.h"
#include "locomata/tickgen.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Settings of a synchronous controller; lm_sync_default_config() fills them. */
typedef struct {
    uint32_t cycle_us;            /**< cycle time C, us, tau..LM_TICKGEN_CYCLE_MAX_US (tau =
                                       sum(t) ticks); 0 = tau * tick_us */
    uint32_t tick_us;             /**< time per tick, us, used only when cycle_us is 0: then
                                       tau * tick_us must be 1..LM_TICKGEN_CYCLE_MAX_US */
    uint32_t transfer_timeout_us; /**< each leg's transfer timeout (legseq.h), us, >= 1;
                                       default LM_TRANSFER_TIMEOUT_US */
    uint32_t knee_timeout_us;     /**< each knee's travel timeout (knee.h), us, >= 1;
                                       default LM_KNEE_TIMEOUT_US */
} lm_sync_config;

/** cycle_us as given, tick_us 0, transfer LM_TRANSFER_TIMEOUT_US, knee LM_KNEE_TIMEOUT_US. */
void lm_sync_default_config(lm_sync_config *c, uint32_t cycle_us);

/**
 * Start the timing and the legs of a controller whose gait is valid and `tau_ticks` long:
 * the timing generator gets cfg's cycle, every sequencer cfg's timeouts (all
 * LM_GAIT_MAX_LEGS of them, in SUPPORT_LOWERING).  Nothing is changed on an error.  For the
 * controllers' init, after their own argument checks: no argument may be NULL.
 * @retval LM_OK
 * @retval LM_E_ZERO_DURATION a timeout in cfg is 0
 * @retval LM_E_CYCLE_RANGE   the cycle (cycle_us, or tau * tick_us) is out of range
 */
lm_err lm_sync_start(lm_tickgen *timer, lm_legseq leg[LM_GAIT_MAX_LEGS], uint32_t tau_ticks,
                     const lm_sync_config *cfg);

/** The two tables a register is played from (views of the controller's own arrays). */
typedef struct {
    const uint32_t *duration;  /**< ticks state s lasts, indexed by s; > 0 for every state of
                                    the cycle (0: left at once, the combinational network's
                                    unreachable states) */
    const uint8_t *next;       /**< the state after s, indexed by s */
    uint32_t states;           /**< n: states in one cycle, >= 1 */
    uint32_t tau_ticks;        /**< tau: the sum of the cycle's durations, >= 1 */
} lm_sync_tables;

/**
 * Advance a register by `ticks` ticks.  Whole cycles return it to where it was, so only
 * ticks mod tau are played (at most n + 1 moves); every state entered and left between two
 * calls counts as skipped (ticks / tau whole cycles skip n states each).  Inline, like
 * lm_sync_legs_step(): each controller's step is its one caller, and the step stays as cheap
 * (cycles and stack) as a private loop.
 * @param t              the tables
 * @param ticks          tick boundaries passed since the previous call (lm_tickgen_step)
 * @param state          the register's state, updated
 * @param ticks_in_state ticks spent in it, updated, < duration[*state] afterwards
 * @param skipped        states passed without a call inside them are added (wraps)
 */
static inline void lm_sync_advance(const lm_sync_tables *t, uint32_t ticks, uint8_t *state,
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

/**
 * Step the sequencers of legs 1..`legs` towards output state `row` (bit i-1 = 1: leg i in
 * transfer) and write their commands to out->leg[], OR their faults into out->faults and
 * set out->fault_leg to the lowest-numbered leg that raised one (when it is still 0).
 */
static inline void lm_sync_legs_step(lm_legseq leg[LM_GAIT_MAX_LEGS], uint8_t legs, lm_row row,
                                     const lm_leg_feedback fb[], uint32_t now_us,
                                     lm_ctrl_output *out)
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

#ifdef __cplusplus
}
#endif

#endif /* LOCOMATA_SYNC_H */

/* Combinational controller for Markov gaits: see combinational.h. */
#include "locomata/combinational.h"

#include <stddef.h>
#include <string.h>

#include "locomata/hal.h"

/* Find a state with two different predecessors and two of them (Definition 15 fails). */
static void find_two_predecessors(const lm_gait *g, lm_row witness, lm_comb_why *why)
{
    unsigned n = g->rows;
    bool have_first = false;
    why->state = witness;
    for (unsigned r = 0; r < n; r++) {
        if (g->row[r] != witness) {
            continue;
        }
        lm_row pred = g->row[(r + n - 1u) % n];
        if (!have_first) {
            why->pred[0] = pred;
            have_first = true;
        } else if (pred != why->pred[0]) {
            why->pred[1] = pred;
            return;
        }
    }
}

/* The network and timing table of Markov gait g (validated). */
static void build(lm_comb *c, const lm_gait *g)
{
    for (unsigned m = 0; m < LM_COMB_STATES; m++) {
        /* Don't-care states are never reached; should one ever be (a corrupted latch), its
         * zero duration fires at once and the network returns to row 0's state. */
        c->next[m] = g->row[0];
        c->duration[m] = 0u;
        c->row_of[m] = LM_COMB_NOT_A_ROW;
    }
    for (unsigned r = 0; r < g->rows; r++) {
        lm_row m = g->row[r];
        /* The callers have checked that g is valid and Markov: every state has one successor,
         * the next row's (what lm_gait_markov_next returns, without validating g and checking
         * it Markov again for each row: that made this loop O(rows^3) with a division in each
         * step, 183,000 cycles for the hexapod ripple on the STM32F042, 3.8 ms at 48 MHz). */
        c->next[m] = g->row[r + 1u < g->rows ? r + 1u : 0u];
        c->duration[m] = g->duration[r];
        c->row_of[m] = (uint8_t)r;
    }
    c->legs = g->legs;
    c->rows = g->rows;
}

static void advance(lm_comb *c, uint32_t ticks)
{
    /* The timing signal generator fires once per elapsed state duration; each firing applies
     * the network once: m <- next[m]. */
    const lm_sync_tables network = {.duration = c->duration,
                                    .next = c->next,
                                    .states = c->rows,
                                    .tau_ticks = c->timing.ticks.tau_ticks};
    lm_sync_advance(&network, ticks, &c->state, &c->timing.ticks_in_state, &c->states_skipped);
}

/* The plan is over at entry_us: the network of gait B from its entry row's state (as
 * shiftreg.c's enter()). */
static void enter(lm_comb *c, uint32_t entry_us, uint32_t now_us)
{
    const lm_gait *g = c->tr.to;
    uint8_t row = lm_sync_enter(&c->tr, &c->timing.ticks, entry_us);
    build(c, g); /* Markov: checked by lm_comb_select */
    c->state = g->row[row];
    c->timing.ticks_in_state = 0u;
    advance(c, lm_tickgen_step(&c->timing.ticks, now_us));
}

lm_err lm_comb_init(lm_comb *c, const lm_gait *g, const lm_sync_config *cfg, lm_comb_why *why)
{
    lm_comb_why scratch;
    if (why == NULL) {
        why = &scratch;
    }
    memset(why, 0, sizeof *why);
    if (c == NULL || g == NULL || cfg == NULL) {
        return LM_E_NULL;
    }
    lm_err e = lm_gait_validate(g, &why->where);
    if (e != LM_OK) {
        return e;
    }
    lm_row witness = 0u;
    if (!lm_gait_is_markov(g, &witness)) {
        find_two_predecessors(g, witness, why);
        return LM_E_NOT_MARKOV;
    }
    uint32_t tau = 0u;
    e = lm_gait_cycle_ticks(g, &tau);
    if (e != LM_OK) {
        return e;
    }
    e = lm_sync_start(&c->timing.ticks, c->leg, &c->mbb, tau, cfg);
    if (e != LM_OK) {
        return e;
    }
    build(c, g);
    c->state = g->row[0];
    c->timing.ticks_in_state = 0u;
    c->states_skipped = 0u;
    memset(&c->tr, 0, sizeof c->tr);
    return LM_OK;
}

lm_err lm_comb_select(lm_comb *c, const lm_gait *from, const lm_gait *to, uint32_t cycle_us,
                      const lm_transition_pair *pair, uint32_t return_time_us)
{
    if (c == NULL || from == NULL || to == NULL) {
        return LM_E_NULL;
    }
    if (from->legs != c->legs) {
        return LM_E_LEGS_RANGE;
    }
    lm_err e = lm_gait_validate(to, NULL);
    if (e != LM_OK) {
        return e;
    }
    if (!lm_gait_is_markov(to, NULL)) {
        return LM_E_NOT_MARKOV;
    }
    return lm_sync_select(&c->tr, from, c->timing.ticks.cycle_us, to, cycle_us, pair,
                          return_time_us);
}

lm_err lm_comb_set_cycle(lm_comb *c, uint32_t cycle_us, uint32_t now_us)
{
    if (c == NULL) {
        return LM_E_NULL;
    }
    return lm_tickgen_set_cycle(&c->timing.ticks, cycle_us, now_us);
}

void lm_comb_step(lm_comb *c, const lm_leg_feedback fb[], uint32_t now_us, lm_ctrl_output *out)
{
    LM_ASSERT(c != NULL && fb != NULL && out != NULL);
    if (c == NULL || fb == NULL || out == NULL) {
        return;
    }
    uint32_t ticks = lm_tickgen_step(&c->timing.ticks, now_us);
    memset(out, 0, sizeof *out);
    if (c->tr.phase != (uint8_t)LM_TRANSITION_PLAYING) {
        lm_row before = c->state;
        advance(c, ticks);
        if (c->tr.phase == (uint8_t)LM_TRANSITION_ARMED && c->state != before) {
            uint8_t r = c->row_of[c->state];
            lm_sync_transition_switch(&c->tr, (uint8_t)(r == 0u ? c->rows - 1u : r - 1u),
                                      &c->timing.ticks, c->timing.ticks_in_state, now_us);
        }
    }
    uint32_t entry_us = 0u;
    switch (lm_sync_transition_step(&c->tr, &c->mbb, c->leg, c->legs, fb, now_us, out,
                                    &entry_us)) {
    case LM_SYNC_TR_PLAYED:
        return;
    case LM_SYNC_TR_ENTER:
        enter(c, entry_us, now_us);
        out->entered = true;
        break;
    case LM_SYNC_TR_NONE:
        break;
    }
    out->state = c->state;
    out->stage = c->row_of[c->state];
    /* a singular event: the lifts wait for the landings (sync.h, make before break) */
    lm_row legs_row = lm_sync_mbb_step(&c->mbb, c->leg, c->legs, c->state, fb, now_us, out);
    lm_sync_legs_step(c->leg, c->legs, legs_row, fb, now_us, out);
}

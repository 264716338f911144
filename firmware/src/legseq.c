/* Per-leg hip/knee sequencer: see legseq.h for the transition table and the checks. */
#include "locomata/legseq.h"

#include <stddef.h>

#include "locomata/faults.h"
#include "locomata/hal.h"

static const char *const legseq_state_names[LM_LEGSEQ_STATE_COUNT] = {
    [LM_LEGSEQ_SUPPORT_LOWERING] = "SUPPORT_LOWERING",
    [LM_LEGSEQ_SUPPORT_PUSHING] = "SUPPORT_PUSHING",
    [LM_LEGSEQ_SUPPORT_AT_LIMIT] = "SUPPORT_AT_LIMIT",
    [LM_LEGSEQ_TRANSFER_RAISING] = "TRANSFER_RAISING",
    [LM_LEGSEQ_TRANSFER_SWINGING] = "TRANSFER_SWINGING",
    [LM_LEGSEQ_TRANSFER_LOCKED] = "TRANSFER_LOCKED",
};

/* The support states in which the hip is locked (not driven). */
static bool is_locked_support(lm_legseq_state st)
{
    return st == LM_LEGSEQ_SUPPORT_LOWERING || st == LM_LEGSEQ_SUPPORT_AT_LIMIT;
}

/* Entry actions.  Entering a transfer starts its timer; entering a locked support state
 * records the h-level the hip locked at (the reading of this step). */
static void legseq_enter(lm_legseq *s, lm_legseq_state st, uint32_t now_us)
{
    if (st == LM_LEGSEQ_TRANSFER_RAISING) {
        s->transfer_start_us = now_us;
        s->transfer_timeout_reported = false;
        s->transfers++;
    }
    if (is_locked_support(st)) {
        s->hold_level = s->have_prev_level ? s->prev_level : 0u;
    }
    s->state = st;
}

void lm_legseq_init(lm_legseq *s)
{
    LM_ASSERT(s != NULL);
    if (s == NULL) {
        return;
    }
    s->state = LM_LEGSEQ_SUPPORT_LOWERING;
    lm_knee_init(&s->knee);
    s->transfer_start_us = 0u;
    s->transfer_timeout_us = LM_TRANSFER_TIMEOUT_US;
    s->transfer_timeout_reported = false;
    s->prev_level = 0u;
    s->have_prev_level = false;
    s->hold_level = 0u;
    s->prev_implausible = false;
    s->short_strokes = 0u;
    s->transfers = 0u;
}

void lm_legseq_set_transfer_timeout(lm_legseq *s, uint32_t timeout_us)
{
    LM_ASSERT(s != NULL && timeout_us >= 1u);
    if (s == NULL || timeout_us == 0u) {
        return;
    }
    s->transfer_timeout_us = timeout_us;
}

bool lm_legseq_is_support(lm_legseq_state st)
{
    switch (st) {
    case LM_LEGSEQ_SUPPORT_LOWERING:
    case LM_LEGSEQ_SUPPORT_PUSHING:
    case LM_LEGSEQ_SUPPORT_AT_LIMIT:
        return true;
    case LM_LEGSEQ_TRANSFER_RAISING:
    case LM_LEGSEQ_TRANSFER_SWINGING:
    case LM_LEGSEQ_TRANSFER_LOCKED:
    case LM_LEGSEQ_STATE_COUNT:
        break;
    }
    return false;
}

/* The plausibility checks on the h-bits, made against the state the step began in (the
 * feedback shows the effect of the previous step's command). */
static void legseq_check_hbits(lm_legseq *s, const lm_leg_feedback *fb, uint32_t *faults)
{
    bool implausible = !lm_leg_hbits_plausible(fb);
    if (implausible) {
        if (!s->prev_implausible) {
            *faults |= LM_FAULT_BIT(LM_FAULT_H3_WITHOUT_H2);
        }
        s->prev_implausible = true;
        return; /* no level can be read from an impossible pattern */
    }
    s->prev_implausible = false;
    uint8_t level = lm_leg_hbit_level(fb);
    if (s->have_prev_level && s->state == LM_LEGSEQ_SUPPORT_PUSHING && level < s->prev_level) {
        /* driven rearward, yet the hip went forward past a threshold */
        *faults |= LM_FAULT_BIT(LM_FAULT_HBITS_BACKWARDS);
    }
    if (is_locked_support(s->state)) {
        /* A locked hip stopped just past a threshold may chatter across that one threshold
         * under load; falling two levels below where it locked is real forward motion. */
        bool was_far = s->have_prev_level && s->prev_level + 1u < s->hold_level;
        if (level + 1u < s->hold_level && !was_far) {
            *faults |= LM_FAULT_BIT(LM_FAULT_HBITS_BACKWARDS);
        }
        if (level > s->hold_level) {
            s->hold_level = level;
        }
    }
    s->prev_level = level;
    s->have_prev_level = true;
}

static void legseq_check_transfer_timeout(lm_legseq *s, uint32_t now_us, uint32_t *faults)
{
    if (!s->transfer_timeout_reported &&
        (uint32_t)(now_us - s->transfer_start_us) > s->transfer_timeout_us) {
        s->transfer_timeout_reported = true;
        *faults |= LM_FAULT_BIT(LM_FAULT_TRANSFER_TIMEOUT);
    }
}

lm_leg_cmd lm_legseq_step(lm_legseq *s, bool transfer, const lm_leg_feedback *fb,
                          uint32_t now_us, uint32_t *faults)
{
    lm_leg_cmd cmd = {.hip = LM_JOINT_LOCKED, .knee = LM_JOINT_LOCKED};
    LM_ASSERT(s != NULL && fb != NULL && faults != NULL);
    if (s == NULL || fb == NULL || faults == NULL) {
        return cmd;
    }
    legseq_check_hbits(s, fb, faults);
    lm_knee_state knee = lm_knee_get_state(&s->knee);
    switch (s->state) {
    case LM_LEGSEQ_SUPPORT_LOWERING:
        if (transfer) {
            s->short_strokes++;
            legseq_enter(s, LM_LEGSEQ_TRANSFER_RAISING, now_us);
        } else if (knee == LM_KNEE_LOWERED) {
            legseq_enter(s, LM_LEGSEQ_SUPPORT_PUSHING, now_us);
        }
        break;
    case LM_LEGSEQ_SUPPORT_PUSHING:
        if (transfer) {
            s->short_strokes++;
            legseq_enter(s, LM_LEGSEQ_TRANSFER_RAISING, now_us);
        } else if (fb->h3) {
            legseq_enter(s, LM_LEGSEQ_SUPPORT_AT_LIMIT, now_us);
        }
        break;
    case LM_LEGSEQ_SUPPORT_AT_LIMIT:
        if (transfer) {
            legseq_enter(s, LM_LEGSEQ_TRANSFER_RAISING, now_us);
        }
        break;
    case LM_LEGSEQ_TRANSFER_RAISING:
        if (!transfer) {
            *faults |= LM_FAULT_BIT(LM_FAULT_TRANSFER_TOO_SHORT);
            legseq_enter(s, LM_LEGSEQ_SUPPORT_LOWERING, now_us);
        } else if (knee == LM_KNEE_RAISED) {
            legseq_enter(s, LM_LEGSEQ_TRANSFER_SWINGING, now_us);
        } else {
            legseq_check_transfer_timeout(s, now_us, faults);
        }
        break;
    case LM_LEGSEQ_TRANSFER_SWINGING:
        if (!transfer) {
            *faults |= LM_FAULT_BIT(LM_FAULT_TRANSFER_TOO_SHORT);
            legseq_enter(s, LM_LEGSEQ_SUPPORT_LOWERING, now_us);
        } else if (lm_leg_at_forward_limit(fb)) {
            legseq_enter(s, LM_LEGSEQ_TRANSFER_LOCKED, now_us);
        } else {
            legseq_check_transfer_timeout(s, now_us, faults);
        }
        break;
    case LM_LEGSEQ_TRANSFER_LOCKED:
        if (!transfer) {
            legseq_enter(s, LM_LEGSEQ_SUPPORT_LOWERING, now_us);
        }
        break;
    case LM_LEGSEQ_STATE_COUNT:
        /* Not a state: a corrupted struct.  Safe path: foot down, hip locked. */
        LM_ASSERT(false);
        legseq_enter(s, LM_LEGSEQ_SUPPORT_LOWERING, now_us);
        break;
    }
    cmd.knee = lm_knee_step(&s->knee, !lm_legseq_is_support(s->state), fb, now_us, faults);
    switch (s->state) {
    case LM_LEGSEQ_SUPPORT_PUSHING:
        cmd.hip = LM_JOINT_REARWARD;
        break;
    case LM_LEGSEQ_TRANSFER_SWINGING:
        cmd.hip = LM_JOINT_FORWARD;
        break;
    case LM_LEGSEQ_SUPPORT_LOWERING:
    case LM_LEGSEQ_SUPPORT_AT_LIMIT:
    case LM_LEGSEQ_TRANSFER_RAISING:
    case LM_LEGSEQ_TRANSFER_LOCKED:
    case LM_LEGSEQ_STATE_COUNT:
        cmd.hip = LM_JOINT_LOCKED;
        break;
    }
    return cmd;
}

lm_legseq_state lm_legseq_get_state(const lm_legseq *s)
{
    LM_ASSERT(s != NULL);
    return s == NULL ? LM_LEGSEQ_SUPPORT_LOWERING : s->state;
}

const char *lm_legseq_state_name(lm_legseq_state st)
{
    if ((unsigned)st >= (unsigned)LM_LEGSEQ_STATE_COUNT) {
        return "?";
    }
    return legseq_state_names[st];
}

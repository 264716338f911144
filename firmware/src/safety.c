/* The controller node's safety supervisor (safety.h).
 *
 * State machine (enum lm_safety_state, one switch per event, entry actions in enter()):
 *
 *   state    event                               next     action
 *   -------  ----------------------------------  -------  ---------------------------------
 *   IDLE     START                               RUNNING  forget per-leg motion tracking
 *   IDLE     STOP                                SAFE     raise STOP_COMMANDED
 *   IDLE     CLEAR_FAULT                         IDLE     accepted, nothing latched
 *   IDLE     fault (raise, watchdog, check)      SAFE     report (code, leg) once
 *   RUNNING  START                               RUNNING  ignored (returns false)
 *   RUNNING  STOP                                SAFE     raise STOP_COMMANDED
 *   RUNNING  CLEAR_FAULT                         RUNNING  ignored (returns false)
 *   RUNNING  fault                               SAFE     report (code, leg) once
 *   SAFE     START                               SAFE     refused (returns false)
 *   SAFE     STOP                                SAFE     STOP_COMMANDED active (reported once)
 *   SAFE     fault                               SAFE     new (code, leg) pairs still reported
 *   SAFE     CLEAR_FAULT, causes gone            IDLE     active faults cleared
 *   SAFE     CLEAR_FAULT, a cause persists       SAFE     refused; persisting causes re-reported
 *
 * "Causes gone": every leg has been heard from (LEG_FB and HEARTBEAT) within its timeout and
 * its latest h-bits are a possible pattern.  Event-like faults (backwards h-bits, transfer
 * timeout, controller faults, bad configuration, bus refusals) are history once the node is
 * safe, so the operator's CLEAR is their only condition.
 */
#include "locomata/safety.h"

#include <stddef.h>
#include <string.h>

#include "locomata/hal.h"

static const char *const state_names[LM_SAFETY_STATE_COUNT] = {
    [LM_SAFETY_IDLE] = "idle",
    [LM_SAFETY_RUNNING] = "running",
    [LM_SAFETY_SAFE] = "safe",
};

const char *lm_safety_state_name(lm_safety_state st)
{
    return ((unsigned)st < LM_SAFETY_STATE_COUNT) ? state_names[st] : "?";
}

void lm_safety_default_config(lm_safety_config *c, uint8_t legs)
{
    LM_ASSERT(c != NULL);
    if (c == NULL) {
        return;
    }
    c->legs = legs;
    c->feedback_timeout_us = LM_FEEDBACK_TIMEOUT_US;
    c->heartbeat_timeout_us = LM_HEARTBEAT_TIMEOUT_US;
    c->transfer_timeout_us = LM_TRANSFER_TIMEOUT_US;
}

static void forget_motion(lm_safety_leg *l)
{
    l->hip_cmd = LM_JOINT_LOCKED;
    l->has_max_level = false;
    l->max_level = 0;
    l->reached_forward = false;
}

static void enter(lm_safety *s, lm_safety_state next)
{
    s->state = next;
    switch (next) {
    case LM_SAFETY_IDLE:
        memset(s->active, 0, sizeof s->active);
        break;
    case LM_SAFETY_RUNNING:
        for (uint8_t i = 0; i < s->cfg.legs; i++) {
            forget_motion(&s->leg[i]);
        }
        break;
    case LM_SAFETY_SAFE:
        break;
    }
}

/* Queue a report regardless of what is active (used for re-reports). */
static void queue_report(lm_safety *s, uint8_t code, uint8_t leg, uint16_t detail)
{
    lm_fault_report r = {.code = code, .leg = leg, .detail = detail};
    if (!lm_faultring_push(&s->reports, s->queue, r)) {
        s->reports_dropped++;
    }
}

lm_err lm_safety_init(lm_safety *s, const lm_safety_config *c, uint32_t now_us)
{
    if (s == NULL || c == NULL) {
        return LM_E_NULL;
    }
    if (c->legs < 1u || c->legs > LM_GAIT_MAX_LEGS) {
        return LM_E_LEGS_RANGE;
    }
    if (c->feedback_timeout_us == 0u || c->heartbeat_timeout_us == 0u ||
        c->transfer_timeout_us == 0u) {
        return LM_E_ZERO_DURATION;
    }
    memset(s, 0, sizeof *s);
    s->cfg = *c;
    lm_faultring_init(&s->reports, LM_SAFETY_REPORT_QUEUE);
    for (uint8_t i = 0; i < c->legs; i++) {
        s->leg[i].last_fb_us = now_us;
        s->leg[i].last_hb_us = now_us;
        s->leg[i].fb.knee_lowered = true;  /* assume feet down until a leg says otherwise */
        s->leg[i].fb.contact = true;
        forget_motion(&s->leg[i]);
    }
    enter(s, LM_SAFETY_IDLE);
    return LM_OK;
}

void lm_safety_raise(lm_safety *s, lm_fault_code code, uint8_t leg, uint16_t detail)
{
    LM_ASSERT(s != NULL);
    LM_ASSERT(code > LM_FAULT_NONE && code < LM_FAULT_COUNT);
    if (s == NULL || code <= LM_FAULT_NONE || code >= LM_FAULT_COUNT) {
        return;
    }
    LM_ASSERT(leg <= s->cfg.legs);
    if (leg > s->cfg.legs) {
        leg = 0;  /* still stop and report, as the node's own fault */
    }
    uint16_t bit = (uint16_t)LM_FAULT_BIT(code);
    if ((s->active[leg] & bit) == 0u) {
        s->active[leg] = (uint16_t)(s->active[leg] | bit);
        queue_report(s, (uint8_t)code, leg, detail);
    }
    switch (s->state) {
    case LM_SAFETY_IDLE:
    case LM_SAFETY_RUNNING:
        enter(s, LM_SAFETY_SAFE);
        break;
    case LM_SAFETY_SAFE:
        break;
    }
}

static bool causes_gone(const lm_safety *s)
{
    for (uint8_t i = 0; i < s->cfg.legs; i++) {
        const lm_safety_leg *l = &s->leg[i];
        if (l->fb_stale || l->hb_stale || l->implausible) {
            return false;
        }
    }
    return true;
}

static void rereport_causes(lm_safety *s, uint32_t now_us)
{
    for (uint8_t i = 0; i < s->cfg.legs; i++) {
        const lm_safety_leg *l = &s->leg[i];
        uint8_t leg = (uint8_t)(i + 1u);
        if (l->fb_stale) {
            queue_report(s, LM_FAULT_FEEDBACK_TIMEOUT, leg, lm_fault_detail_ms(now_us - l->last_fb_us));
        }
        if (l->hb_stale) {
            queue_report(s, LM_FAULT_HEARTBEAT_TIMEOUT, leg, lm_fault_detail_ms(now_us - l->last_hb_us));
        }
        if (l->implausible) {
            queue_report(s, LM_FAULT_H3_WITHOUT_H2, leg, lm_leg_hbit_pattern(&l->fb));
        }
    }
}

bool lm_safety_command(lm_safety *s, lm_safety_cmd cmd, uint32_t now_us)
{
    LM_ASSERT(s != NULL);
    if (s == NULL) {
        return false;
    }
    switch (cmd) {
    case LM_SAFETY_CMD_STOP:
        lm_safety_raise(s, LM_FAULT_STOP_COMMANDED, 0, (uint16_t)s->state);
        return true;
    case LM_SAFETY_CMD_START:
        switch (s->state) {
        case LM_SAFETY_IDLE:
            enter(s, LM_SAFETY_RUNNING);
            return true;
        case LM_SAFETY_RUNNING:
        case LM_SAFETY_SAFE:
            return false;
        }
        return false;
    case LM_SAFETY_CMD_CLEAR_FAULT:
        switch (s->state) {
        case LM_SAFETY_IDLE:
            return true;
        case LM_SAFETY_RUNNING:
            return false;
        case LM_SAFETY_SAFE:
            if (causes_gone(s)) {
                enter(s, LM_SAFETY_IDLE);
                return true;
            }
            s->clears_refused++;
            rereport_causes(s, now_us);
            return false;
        }
        return false;
    }
    return false;  /* not a command value (cast from the wire by a caller) */
}

static lm_safety_leg *leg_of(lm_safety *s, uint8_t leg)
{
    LM_ASSERT(s != NULL);
    if (s == NULL) {
        return NULL;
    }
    LM_ASSERT(leg >= 1u && leg <= s->cfg.legs);
    if (leg < 1u || leg > s->cfg.legs) {
        return NULL;
    }
    return &s->leg[leg - 1u];
}

void lm_safety_feedback(lm_safety *s, uint8_t leg, const lm_leg_feedback *fb,
                        lm_joint_cmd applied_hip, uint32_t now_us)
{
    lm_safety_leg *l = leg_of(s, leg);
    LM_ASSERT(fb != NULL);
    if (l == NULL || fb == NULL) {
        return;
    }
    l->fb = *fb;
    l->last_fb_us = now_us;
    l->fb_stale = false;

    l->implausible = !lm_leg_hbits_plausible(fb);
    if (l->implausible) {
        lm_safety_raise(s, LM_FAULT_H3_WITHOUT_H2, leg, lm_leg_hbit_pattern(fb));
        l->has_max_level = false;
        return;
    }
    uint8_t level = lm_leg_hbit_level(fb);
    if (level == 0u && l->hip_cmd == LM_JOINT_FORWARD) {
        l->reached_forward = true;
    }
    if (s->state != LM_SAFETY_RUNNING || l->hip_cmd != LM_JOINT_REARWARD ||
        applied_hip != LM_JOINT_REARWARD) {
        l->has_max_level = false;
        return;
    }
    if (!l->has_max_level || level > l->max_level) {
        l->max_level = level;
        l->has_max_level = true;
    } else if (level < l->max_level) {
        lm_safety_raise(s, LM_FAULT_HBITS_BACKWARDS, leg,
                        (uint16_t)(((unsigned)l->max_level << 8) | level));
    }
}

void lm_safety_heartbeat(lm_safety *s, uint8_t leg, uint32_t now_us)
{
    lm_safety_leg *l = leg_of(s, leg);
    if (l == NULL) {
        return;
    }
    l->last_hb_us = now_us;
    l->hb_stale = false;
}

void lm_safety_step(lm_safety *s, uint32_t now_us, const lm_leg_cmd cmd[LM_GAIT_MAX_LEGS])
{
    LM_ASSERT(s != NULL && cmd != NULL);
    if (s == NULL || cmd == NULL) {
        return;
    }
    for (uint8_t i = 0; i < s->cfg.legs; i++) {
        lm_safety_leg *l = &s->leg[i];
        uint8_t leg = (uint8_t)(i + 1u);

        uint32_t fb_age = now_us - l->last_fb_us;
        if (!l->fb_stale && fb_age > s->cfg.feedback_timeout_us) {
            l->fb_stale = true;
            lm_safety_raise(s, LM_FAULT_FEEDBACK_TIMEOUT, leg, lm_fault_detail_ms(fb_age));
        }
        uint32_t hb_age = now_us - l->last_hb_us;
        if (!l->hb_stale && hb_age > s->cfg.heartbeat_timeout_us) {
            l->hb_stale = true;
            lm_safety_raise(s, LM_FAULT_HEARTBEAT_TIMEOUT, leg, lm_fault_detail_ms(hb_age));
        }

        lm_joint_cmd hip = cmd[i].hip;
        if (hip != l->hip_cmd) {
            l->has_max_level = false;
            l->forward_since_us = now_us;
            l->reached_forward = (hip == LM_JOINT_FORWARD) && !l->fb_stale &&
                                 lm_leg_at_forward_limit(&l->fb);
            l->hip_cmd = hip;
        }
        if (hip == LM_JOINT_FORWARD && !l->reached_forward) {
            uint32_t fwd_age = now_us - l->forward_since_us;
            if (fwd_age > s->cfg.transfer_timeout_us) {
                lm_safety_raise(s, LM_FAULT_TRANSFER_TIMEOUT, leg, lm_fault_detail_ms(fwd_age));
                l->reached_forward = true;  /* reported; do not repeat for this command */
            }
        }
    }
}

lm_leg_cmd lm_safety_safe_cmd(const lm_leg_feedback *fb)
{
    lm_leg_cmd c = {.hip = LM_JOINT_LOCKED, .knee = LM_JOINT_REARWARD};
    if (fb != NULL && fb->knee_lowered) {
        c.knee = LM_JOINT_LOCKED;
    }
    return c;
}

const lm_leg_feedback *lm_safety_leg_feedback(const lm_safety *s, uint8_t leg)
{
    LM_ASSERT(s != NULL && leg >= 1u && leg <= s->cfg.legs);
    if (s == NULL || leg < 1u || leg > s->cfg.legs) {
        return NULL;
    }
    return &s->leg[leg - 1u].fb;
}

lm_safety_state lm_safety_get_state(const lm_safety *s)
{
    return s->state;
}

uint16_t lm_safety_active_faults(const lm_safety *s)
{
    uint16_t m = 0;
    for (unsigned i = 0; i <= LM_GAIT_MAX_LEGS; i++) {
        m = (uint16_t)(m | s->active[i]);
    }
    return m;
}

uint16_t lm_safety_leg_faults(const lm_safety *s, uint8_t leg)
{
    return (leg <= LM_GAIT_MAX_LEGS) ? s->active[leg] : 0u;
}

bool lm_safety_peek_report(const lm_safety *s, lm_fault_report *r)
{
    return lm_faultring_peek(&s->reports, s->queue, r);
}

void lm_safety_pop_report(lm_safety *s)
{
    lm_faultring_pop(&s->reports);
}

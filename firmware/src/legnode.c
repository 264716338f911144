/* Leg node firmware (legnode.h).  The transition table is in legnode.h; enter() holds the
 * entry actions, step() evaluates the events in the order: received commands, watchdog. */
#include "locomata/legnode.h"

#include <stddef.h>
#include <string.h>

static const char *const state_names[LM_LEGNODE_STATE_COUNT] = {
    [LM_LEGNODE_WAITING] = "waiting",
    [LM_LEGNODE_FOLLOWING] = "following",
    [LM_LEGNODE_HOLDING] = "holding",
};

const char *lm_legnode_state_name(lm_legnode_state st)
{
    return ((unsigned)st < LM_LEGNODE_STATE_COUNT) ? state_names[st] : "?";
}

static void queue_fault(lm_legnode *n, lm_fault_code code, uint16_t detail)
{
    n->active = (uint16_t)(n->active | LM_FAULT_BIT(code));
    lm_fault_report r = {.code = (uint8_t)code, .leg = n->leg, .detail = detail};
    if (!lm_faultring_push(&n->fault_ring, n->faults, r)) {
        n->stats.faults_dropped++;
    }
}

static void enter(lm_legnode *n, lm_legnode_state next, uint32_t now_us)
{
    n->state = next;
    switch (next) {
    case LM_LEGNODE_WAITING:
        n->cmd.hip = LM_JOINT_LOCKED;
        n->cmd.knee = LM_JOINT_LOCKED;
        break;
    case LM_LEGNODE_FOLLOWING:
        n->active = (uint16_t)(n->active & ~LM_FAULT_BIT(LM_FAULT_COMMAND_TIMEOUT));
        break;
    case LM_LEGNODE_HOLDING:
        n->stats.holds++;
        queue_fault(n, LM_FAULT_COMMAND_TIMEOUT, lm_fault_detail_ms(now_us - n->last_cmd_us));
        break;
    }
}

lm_err lm_legnode_init(lm_legnode *node, lm_hal_port *port, uint8_t leg, uint32_t now_us)
{
    if (node == NULL || port == NULL) {
        return LM_E_NULL;
    }
    if (leg < 1u || leg > LM_CAN_NODE_LEG_MAX) {
        return LM_E_LEGS_RANGE;
    }
    memset(node, 0, sizeof *node);
    node->port = port;
    node->leg = leg;
    lm_faultring_init(&node->fault_ring, LM_LEGNODE_FAULT_QUEUE);
    lm_can_codec_init(&node->codec);
    node->last_cmd_us = now_us;
    enter(node, LM_LEGNODE_WAITING, now_us);
    return LM_OK;
}

lm_legnode_state lm_legnode_get_state(const lm_legnode *node)
{
    return node->state;
}

lm_can_node_state lm_legnode_node_state(const lm_legnode *node)
{
    switch (node->state) {
    case LM_LEGNODE_WAITING:
        return LM_CAN_NODE_BOOT;
    case LM_LEGNODE_FOLLOWING:
        return (node->cmd.hip == LM_JOINT_LOCKED && node->cmd.knee == LM_JOINT_LOCKED)
                   ? LM_CAN_NODE_STOPPED
                   : LM_CAN_NODE_OPERATIONAL;
    case LM_LEGNODE_HOLDING:
        return LM_CAN_NODE_SAFE;
    }
    return LM_CAN_NODE_SAFE;
}

/* Send (cantx.h); a refusal is counted and raises BUS_TX once per episode, which the next
 * accepted send ends. */
static bool send_msg(lm_legnode *n, const lm_msg *m)
{
    uint16_t id = 0u;
    lm_err e = lm_cantx_send(n->port, m, &id);
    if (e == LM_OK) {
        n->active = (uint16_t)(n->active & ~LM_FAULT_BIT(LM_FAULT_BUS_TX));
        return true;
    }
    if (e == LM_E_CAN_TX_REFUSED) {
        n->stats.tx_refused++;
        if ((n->active & LM_FAULT_BIT(LM_FAULT_BUS_TX)) == 0u) {
            queue_fault(n, LM_FAULT_BUS_TX, id);
        }
    }
    return false;
}

static void take_frames(lm_legnode *n, uint32_t now_us)
{
    for (unsigned i = 0; i < LM_LEGNODE_RX_PER_STEP; i++) {
        lm_can_frame f;
        lm_msg m;
        if (!lm_hal_can_receive(n->port, &f)) {
            return;
        }
        if (lm_can_decode(&n->codec, &f, &m) != LM_OK) {
            continue;  /* counted by the codec */
        }
        if (m.kind != LM_MSG_ACT_CMD || m.node != n->leg) {
            n->stats.other_frames++;
            continue;
        }
        n->stats.commands++;
        n->cmd = m.act_cmd.cmd;
        n->last_cmd_us = now_us;
        switch (n->state) {
        case LM_LEGNODE_WAITING:
        case LM_LEGNODE_HOLDING:
            enter(n, LM_LEGNODE_FOLLOWING, now_us);
            break;
        case LM_LEGNODE_FOLLOWING:
            break;
        }
    }
}

static void check_watchdog(lm_legnode *n, uint32_t now_us)
{
    bool silent = (uint32_t)(now_us - n->last_cmd_us) > LM_COMMAND_TIMEOUT_US;
    switch (n->state) {
    case LM_LEGNODE_WAITING:
    case LM_LEGNODE_FOLLOWING:
        if (silent) {
            enter(n, LM_LEGNODE_HOLDING, now_us);
        }
        break;
    case LM_LEGNODE_HOLDING:
        break;
    }
}

static void send_feedback(lm_legnode *n, uint32_t now_us, const lm_leg_feedback *sensors)
{
    lm_msg m;
    memset(&m, 0, sizeof m);
    m.kind = LM_MSG_LEG_FB;
    m.node = n->leg;
    m.leg_fb.fb = *sensors;
    m.leg_fb.hip_state = n->applied.hip;
    m.leg_fb.knee_state = n->applied.knee;
    m.leg_fb.holding = (n->state == LM_LEGNODE_HOLDING);
    uint16_t bits = lm_can_leg_fb_binary(&m.leg_fb);
    if (!lm_txtimer_due(&n->fb_tx, bits != n->last_fb_bits, now_us, LM_CAN_LEG_FB_PERIOD_US)) {
        return;
    }
    m.leg_fb.seq = n->fb_seq;
    if (send_msg(n, &m)) {
        n->fb_seq++;
        n->last_fb_bits = bits;
        lm_txtimer_sent(&n->fb_tx, now_us);
    }
}

static void send_heartbeat(lm_legnode *n, uint32_t now_us)
{
    if (!lm_txtimer_due(&n->hb_tx, false, now_us, LM_CAN_HEARTBEAT_PERIOD_US)) {
        return;
    }
    lm_msg m;
    memset(&m, 0, sizeof m);
    m.kind = LM_MSG_HEARTBEAT;
    m.node = n->leg;
    m.heartbeat.state = lm_legnode_node_state(n);
    m.heartbeat.seq = n->hb_seq;
    m.heartbeat.active = n->active;
    if (send_msg(n, &m)) {
        n->hb_seq++;
        lm_txtimer_sent(&n->hb_tx, now_us);
    }
}

static void send_faults(lm_legnode *n)
{
    lm_fault_report q;
    while (lm_faultring_peek(&n->fault_ring, n->faults, &q)) {
        lm_msg m;
        memset(&m, 0, sizeof m);
        m.kind = LM_MSG_FAULT;
        m.node = n->leg;
        m.fault.code = (lm_fault_code)q.code;
        m.fault.leg = q.leg;
        m.fault.detail = q.detail;
        m.fault.active = n->active;
        m.fault.node_state = lm_legnode_node_state(n);
        m.fault.seq = n->fault_seq;
        if (!send_msg(n, &m)) {
            return;  /* retried next step */
        }
        n->fault_seq++;
        lm_faultring_pop(&n->fault_ring);
    }
}

void lm_legnode_step(lm_legnode *node, uint32_t now_us, const lm_leg_feedback *sensors,
                     lm_leg_cmd *actuators)
{
    LM_ASSERT(node != NULL && sensors != NULL && actuators != NULL);
    if (node == NULL || sensors == NULL || actuators == NULL) {
        return;
    }
    take_frames(node, now_us);
    check_watchdog(node, now_us);

    switch (node->state) {
    case LM_LEGNODE_FOLLOWING:
        node->applied = node->cmd;
        break;
    case LM_LEGNODE_WAITING:
    case LM_LEGNODE_HOLDING:
        node->applied.hip = LM_JOINT_LOCKED;
        node->applied.knee = LM_JOINT_LOCKED;
        break;
    }
    *actuators = node->applied;

    send_faults(node);
    send_feedback(node, now_us, sensors);
    send_heartbeat(node, now_us);
}

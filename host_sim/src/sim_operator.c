/* The operator's script: SELECT, START, and CLEAR_FAULT out of a safe state before START. */
#include "sim_operator.h"

#include <math.h>
#include <string.h>

#include "locomata/can_proto.h"
#include "sim_err.h"

void sim_operator_init(sim_operator *op, lm_hal_port *port, uint8_t gait_id,
                       lm_ctrl_kind controller, double cycle_s, double settle_s)
{
    memset(op, 0, sizeof *op);
    op->port = port;
    op->gait_id = gait_id;
    op->controller = controller;
    op->cycle_time_ms = (uint16_t)lround(cycle_s * 1000.0);
    op->settle_us = (uint64_t)llround(settle_s * 1e6);
}

void sim_operator_schedule(sim_operator *op, const sim_schedule *s)
{
    op->schedule = s;
    op->sched_next = 1;
}

static int send_cmd(sim_operator *op, lm_can_command cmd, uint8_t gait_id, uint16_t cycle_ms)
{
    lm_msg m;
    memset(&m, 0, sizeof m);
    m.kind = LM_MSG_CTRL_CMD;
    m.node = 0;
    m.ctrl_cmd.command = cmd;
    if (cmd == LM_CAN_CMD_SELECT) {
        m.ctrl_cmd.gait_id = gait_id;
        m.ctrl_cmd.controller = op->controller;
        m.ctrl_cmd.cycle_time_ms = cycle_ms;
    } else if (cmd == LM_CAN_CMD_SET_CYCLE) {
        m.ctrl_cmd.cycle_time_ms = cycle_ms;
    }
    lm_can_frame f;
    if (lm_can_encode(&m, &f) != LM_OK || !lm_hal_can_send(op->port, &f)) {
        sim_err("the operator could not send CTRL_CMD %d", (int)cmd);
        return -1;
    }
    return 0;
}

static int send(sim_operator *op, lm_can_command cmd)
{
    return send_cmd(op, cmd, op->gait_id, op->cycle_time_ms);
}

/* --schedule: entries whose time has come, one per tick (each is its own CTRL_CMD frame). */
static int schedule_step(sim_operator *op, uint64_t t_us)
{
    const sim_schedule *s = op->schedule;
    if (s == NULL || op->sched_next >= s->n) {
        return 0;
    }
    int k = op->sched_next;
    const sim_sched_entry *e = &s->e[k];
    if ((double)t_us < e->t_s * 1e6 - 0.5) {
        return 0;
    }
    uint16_t ms = (uint16_t)lround(e->tau_s * 1000.0);
    int rc = sim_schedule_is_gait(s, k) ? send_cmd(op, LM_CAN_CMD_SELECT, (uint8_t)e->gait_id, ms)
                                        : send_cmd(op, LM_CAN_CMD_SET_CYCLE, 0, ms);
    if (rc != 0) {
        return -1;
    }
    op->sched_sent_us[k] = t_us;
    op->sched_next++;
    return 0;
}

int sim_operator_step(sim_operator *op, uint64_t t_us, const sim_monitor *mon)
{
    if (op->start_sent) {
        return schedule_step(op, t_us); /* after START: only the schedule */
    }
    /* safe, as far as the bus has said since the last CLEAR_FAULT */
    bool safe = mon->ctrl_state == LM_CAN_CTRL_SAFE &&
                !(op->clear_faults_sent > 0 && mon->status_frames == op->status_at_clear);
    if (safe && op->clear_faults_sent < SIM_OP_CLEAR_MAX &&
        t_us >= op->last_clear_us + SIM_OP_CLEAR_EVERY_US) {
        if (send(op, LM_CAN_CMD_CLEAR_FAULT) != 0) {
            return -1;
        }
        op->last_clear_us = t_us;
        op->clear_faults_sent++;
        op->status_at_clear = mon->status_frames;
        op->select_sent = false;
    }
    if (!op->select_sent && t_us >= SIM_OP_SELECT_US) {
        if (send(op, LM_CAN_CMD_SELECT) != 0) {
            return -1;
        }
        op->select_sent = true;
    }
    bool legs_ok = true;
    for (int i = 0; i < mon->legs; i++) {
        legs_ok = legs_ok && mon->legs_seen[i];
    }
    if (op->select_sent && t_us >= op->settle_us && legs_ok) {
        if (send(op, LM_CAN_CMD_START) != 0) {
            return -1;
        }
        op->start_sent = true;
        op->start_us = t_us;
    }
    return 0;
}

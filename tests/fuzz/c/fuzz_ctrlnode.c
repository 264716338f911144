/**
 * libFuzzer harness: the controller node's frame intake (firmware/src/ctrlnode.c) on the crawl.
 *
 * Each input is one run.  Byte 0 picks the controller started at boot on the catalog crawl
 * (sync, async or async_robust; the combinational one refuses the crawl, which is not Markov,
 * and is reached through SELECT), byte 1 the transfer timeout and the cycle time, bytes 2-5 the
 * start time (any uint32: the clock wraps).  Then operations, one byte each plus arguments, until
 * the input ends:
 *   0 a raw frame (any id, dlc 0..15, data)          1 a well-formed message of any kind
 *   2 a CTRL_CMD (START, STOP, CLEAR_FAULT, SELECT, SET_CYCLE with any arguments)
 *   3 one step after dt (0, < 25.5 ms, < 65.5 ms or any uint32)
 *   4 walk: 1..64 closed-loop steps of 1..16 ms          5 the bus refuses / accepts sends
 *   6 mute or unmute the legs' reports (LEG_FB, HEARTBEAT), or set the `holding` flag
 *   7 stick a sensor bit of a leg at 0 or 1, or free it
 *   8 slow, jam or free a leg's hip or knee (leg_model rate scales)
 * Between controller steps a plant (tests/support/leg_model.c, four kinematic legs) follows
 * the ACT_CMD frames the node sent and reports LEG_FB every step and HEARTBEAT every 100 ms,
 * as four healthy leg nodes would, so the controllers actually walk and the fuzzer reaches
 * every stage of every controller.  A run ends with the input or after MAX_STEPS node steps
 * (FUZZ_MAX_STEPS in the environment: fewer).
 *
 * After every step (check_step):
 *  - the firmware's assert hook was not called (it aborts), no sanitizer report;
 *  - state is IDLE, RUNNING or SAFE; active faults only from faults.h's codes 1..12; RUNNING
 *    has no active fault, an active fault means SAFE;
 *  - every frame sent is a protocol frame that decodes (node 0's FAULT, HEARTBEAT, the
 *    CTRL_STATUS, ACT_CMD to legs 1..4 only), with fields that agree with the node's state;
 *  - never two different ACT_CMD to one leg in one step, and the last one sent to a leg is the
 *    command the node reports for it;
 *  - outside RUNNING every leg's command is the safe one: hip locked, knee lowering or locked;
 *    the one exception is a step in which the bus refused a send: LM_FAULT_BUS_TX is raised
 *    by the send itself, after the commands were chosen, and the next step chooses safe ones.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_support.h"
#include "leg_model.h"
#include "locomata/can_proto.h"
#include "locomata/ctrlnode.h"
#include "locomata/gait_catalog.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define LEGS 4u
#define MAX_OPS 4000u
/* Node steps per input by default: keeps a run under about a millisecond (ASan + UBSan).
 * FUZZ_MAX_STEPS=N (1..MAX_STEPS) in the environment sets a smaller limit (docs/fuzzing.md). */
#define MAX_STEPS 1024u
static unsigned max_steps;

static lm_ctrlnode cn;
static leg_model plant;

typedef struct {
    uint8_t muted;                 /* bit i-1: leg i sends nothing */
    uint8_t holding;               /* bit i-1: leg i reports `holding` */
    uint8_t stuck_mask[LEGS];      /* sensor bits 0-5 (LEG_FB byte 0 order) forced ... */
    uint8_t stuck_val[LEGS];       /* ... to these values */
    uint8_t fb_seq[LEGS];
    uint8_t hb_seq[LEGS];
    uint32_t hb_at[LEGS];
    bool hb_sent[LEGS];
} plant_bus;

static plant_bus pb;
static uint32_t now;
static unsigned steps;

static void inject(const lm_can_frame *f)
{
    (void)fz_hal_inject(fz_port(0), f);
}

static void inject_msg(const lm_msg *m)
{
    lm_can_frame f;
    if (lm_can_encode(m, &f) == LM_OK) {
        inject(&f);
    }
}

/* What the four leg nodes would send this step. */
static void plant_report(void)
{
    for (uint8_t leg = 1; leg <= LEGS; leg++) {
        unsigned i = leg - 1u;
        if ((pb.muted >> i) & 1u) {
            continue;
        }
        lm_msg m;
        memset(&m, 0, sizeof m);
        m.kind = LM_MSG_LEG_FB;
        m.node = leg;
        leg_model_feedback(&plant, leg, &m.leg_fb.fb);
        bool *bits[6] = {&m.leg_fb.fb.h1,          &m.leg_fb.fb.h2,
                         &m.leg_fb.fb.h3,          &m.leg_fb.fb.knee_raised,
                         &m.leg_fb.fb.knee_lowered, &m.leg_fb.fb.contact};
        for (unsigned b = 0; b < 6u; b++) {
            if ((pb.stuck_mask[i] >> b) & 1u) {
                *bits[b] = ((pb.stuck_val[i] >> b) & 1u) != 0u;
            }
        }
        m.leg_fb.hip_state = plant.leg[i].cmd.hip;
        m.leg_fb.knee_state = plant.leg[i].cmd.knee;
        m.leg_fb.holding = ((pb.holding >> i) & 1u) != 0u;
        m.leg_fb.seq = pb.fb_seq[i]++;
        inject_msg(&m);
        if (!pb.hb_sent[i] || (uint32_t)(now - pb.hb_at[i]) >= LM_CAN_HEARTBEAT_PERIOD_US) {
            memset(&m, 0, sizeof m);
            m.kind = LM_MSG_HEARTBEAT;
            m.node = leg;
            m.heartbeat.state = m.leg_fb.holding ? LM_CAN_NODE_SAFE : LM_CAN_NODE_OPERATIONAL;
            m.heartbeat.seq = pb.hb_seq[i]++;
            inject_msg(&m);
            pb.hb_at[i] = now;
            pb.hb_sent[i] = true;
        }
    }
}

static bool is_safe_cmd(lm_leg_cmd c)
{
    return c.hip == LM_JOINT_LOCKED && (c.knee == LM_JOINT_REARWARD || c.knee == LM_JOINT_LOCKED);
}

static bool joint_ok(lm_joint_cmd j)
{
    return (unsigned)j <= (unsigned)LM_JOINT_REARWARD;
}

/* Step the node at `now` and check every invariant; the plant then follows the ACT_CMDs. */
static void check_step(void)
{
    lm_hal_port *port = fz_port(0);
    steps++;
    fz_hal_clear_sent(port);
    lm_ctrlnode_step(&cn, now);

    lm_safety_state st = lm_ctrlnode_get_state(&cn);
    FZ_CHECK(st == LM_SAFETY_IDLE || st == LM_SAFETY_RUNNING || st == LM_SAFETY_SAFE);
    uint16_t active = lm_ctrlnode_active_faults(&cn);
    FZ_CHECK((active & (uint16_t)~LM_CAN_FAULT_MASK_VALID) == 0u);
    FZ_CHECK(st != LM_SAFETY_RUNNING || active == 0u);
    FZ_CHECK(active == 0u || st == LM_SAFETY_SAFE);
    FZ_CHECK((unsigned)cn.kind < (unsigned)LM_CTRL_KIND_COUNT);
    FZ_CHECK(cn.legs == LEGS);

    lm_leg_cmd cmd[LEGS];
    for (uint8_t leg = 1; leg <= LEGS; leg++) {
        cmd[leg - 1u] = lm_ctrlnode_leg_cmd(&cn, leg);
        FZ_CHECK(joint_ok(cmd[leg - 1u].hip) && joint_ok(cmd[leg - 1u].knee));
        if (st != LM_SAFETY_RUNNING && !is_safe_cmd(cmd[leg - 1u])) {
            /* only if the node was RUNNING when it chose the commands and a send of this
             * step was refused (BUS_TX, raised after the choice; the next step is safe) */
            FZ_CHECK(fz_hal_refused_count(port) > 0u);
            FZ_CHECK((active & LM_FAULT_BIT(LM_FAULT_BUS_TX)) != 0u);
        }
    }

    bool act_seen[LEGS] = {false};
    lm_leg_cmd act[LEGS];
    lm_can_codec codec;
    lm_can_codec_init(&codec);
    for (size_t i = 0; i < fz_hal_sent_count(port); i++) {
        const lm_can_frame *f = fz_hal_sent(port, i);
        lm_msg m;
        FZ_CHECK(lm_can_decode(&codec, f, &m) == LM_OK);
        switch (m.kind) {
        case LM_MSG_ACT_CMD: {
            FZ_CHECK(m.node >= 1u && m.node <= LEGS);
            unsigned k = m.node - 1u;
            if (act_seen[k]) { /* never two contradictory commands to a leg in one step */
                FZ_CHECK(act[k].hip == m.act_cmd.cmd.hip && act[k].knee == m.act_cmd.cmd.knee);
            }
            act_seen[k] = true;
            act[k] = m.act_cmd.cmd;
            break;
        }
        case LM_MSG_FAULT:
            FZ_CHECK(m.node == LM_CAN_NODE_CONTROLLER);
            FZ_CHECK((unsigned)m.fault.code >= 1u && (unsigned)m.fault.code < LM_CAN_FAULT_CODE_COUNT);
            FZ_CHECK(m.fault.leg <= LEGS);
            break;
        case LM_MSG_CTRL_STATUS:
            FZ_CHECK((unsigned)m.ctrl_status.state == (unsigned)st);
            FZ_CHECK(m.ctrl_status.controller == cn.kind && m.ctrl_status.gait_id == cn.gait_id);
            if (st != LM_SAFETY_RUNNING) {
                FZ_CHECK(m.ctrl_status.stage == 0u && m.ctrl_status.legs == 0u);
            }
            FZ_CHECK((m.ctrl_status.legs & ~0x0Fu) == 0u);
            break;
        case LM_MSG_HEARTBEAT: {
            FZ_CHECK(m.node == LM_CAN_NODE_CONTROLLER);
            lm_can_node_state want = st == LM_SAFETY_IDLE      ? LM_CAN_NODE_STOPPED
                                     : st == LM_SAFETY_RUNNING ? LM_CAN_NODE_OPERATIONAL
                                                               : LM_CAN_NODE_SAFE;
            FZ_CHECK(m.heartbeat.state == want);
            FZ_CHECK(m.heartbeat.active == active);
            break;
        }
        case LM_MSG_CTRL_CMD:
        case LM_MSG_LEG_FB:
        case LM_MSG_KIND_COUNT:
            fz_fail(__FILE__, __LINE__, "the controller node sent a frame only others send");
            break;
        }
    }
    for (unsigned k = 0; k < LEGS; k++) {
        if (act_seen[k]) {
            FZ_CHECK(act[k].hip == cmd[k].hip && act[k].knee == cmd[k].knee);
            leg_model_command(&plant, (uint8_t)(k + 1u), act[k]); /* the leg node obeys */
        }
    }
}

static void op_raw(fz_in *in)
{
    lm_can_frame f;
    f.id = (uint16_t)(fz_u16(in) & 0x7FFu);
    f.dlc = (uint8_t)(fz_u8(in) & 0x0Fu);
    fz_bytes(in, f.data, sizeof f.data);
    inject(&f);
}

static void op_message(fz_in *in)
{
    lm_msg m;
    memset(&m, 0, sizeof m);
    m.kind = (lm_msg_kind)(fz_u8(in) % (unsigned)LM_MSG_KIND_COUNT);
    m.node = (uint8_t)(fz_u8(in) % 10u);
    uint8_t b[8];
    fz_bytes(in, b, sizeof b);
    switch (m.kind) {
    case LM_MSG_CTRL_CMD:
        m.ctrl_cmd.command = (lm_can_command)(b[0] % 5u + 1u);
        m.ctrl_cmd.gait_id = b[1];
        m.ctrl_cmd.controller = (lm_ctrl_kind)(b[2] % 4u);
        m.ctrl_cmd.cycle_time_ms = (uint16_t)(b[3] | (b[4] << 8));
        m.node = 0;
        break;
    case LM_MSG_FAULT:
        m.fault.code = (lm_fault_code)(b[0] % 12u + 1u);
        m.fault.leg = (uint8_t)(b[1] % 9u);
        m.fault.detail = (uint16_t)(b[2] | (b[3] << 8));
        m.fault.active = (uint16_t)((b[4] | (b[5] << 8)) & LM_CAN_FAULT_MASK_VALID);
        m.fault.node_state = (lm_can_node_state)(b[6] % 4u);
        m.fault.seq = b[7];
        break;
    case LM_MSG_CTRL_STATUS:
        m.ctrl_status.state = (lm_can_ctrl_state)(b[0] % 3u);
        m.ctrl_status.controller = (lm_ctrl_kind)(b[1] % 4u);
        m.ctrl_status.stage = b[2];
        m.ctrl_status.legs = b[3];
        m.node = 0;
        break;
    case LM_MSG_LEG_FB:
        m.node = (uint8_t)(m.node % 8u + 1u);
        m.leg_fb.fb.h1 = (b[0] & 1u) != 0u;
        m.leg_fb.fb.h2 = (b[0] & 2u) != 0u;
        m.leg_fb.fb.h3 = (b[0] & 4u) != 0u;
        m.leg_fb.fb.knee_raised = (b[0] & 8u) != 0u;
        m.leg_fb.fb.knee_lowered = (b[0] & 16u) != 0u;
        m.leg_fb.fb.contact = (b[0] & 32u) != 0u;
        m.leg_fb.holding = (b[0] & 64u) != 0u;
        m.leg_fb.hip_state = (lm_joint_cmd)(b[1] % 3u);
        m.leg_fb.knee_state = (lm_joint_cmd)((b[1] >> 2) % 3u);
        m.leg_fb.fb.hip_mrad = (int16_t)((int)(b[2] | (b[3] << 8)) - 32768);
        m.leg_fb.fb.knee_mrad = (int16_t)((int)(b[4] | (b[5] << 8)) - 32768);
        m.leg_fb.seq = b[6];
        break;
    case LM_MSG_ACT_CMD:
        m.node = (uint8_t)(m.node % 8u + 1u);
        m.act_cmd.cmd.hip = (lm_joint_cmd)(b[0] % 3u);
        m.act_cmd.cmd.knee = (lm_joint_cmd)(b[1] % 3u);
        break;
    case LM_MSG_HEARTBEAT:
        m.heartbeat.state = (lm_can_node_state)(b[0] % 4u);
        m.heartbeat.active = (uint16_t)((b[1] | (b[2] << 8)) & LM_CAN_FAULT_MASK_VALID);
        break;
    case LM_MSG_KIND_COUNT:
        break;
    }
    inject_msg(&m);
}

static void op_command(fz_in *in)
{
    lm_msg m;
    memset(&m, 0, sizeof m);
    m.kind = LM_MSG_CTRL_CMD;
    m.node = 0;
    uint8_t c = fz_u8(in);
    m.ctrl_cmd.command = (lm_can_command)(c % 5u + 1u);
    if (m.ctrl_cmd.command == LM_CAN_CMD_SELECT || m.ctrl_cmd.command == LM_CAN_CMD_SET_CYCLE) {
        uint8_t g = fz_u8(in);
        /* mostly catalog gaits (and the custom id), sometimes anything */
        m.ctrl_cmd.gait_id = (g & 0x80u) ? g : (uint8_t)(g % (lm_gait_catalog_count() + 1u));
        m.ctrl_cmd.controller = (lm_ctrl_kind)(fz_u8(in) % 4u);
        uint8_t t = fz_u8(in);
        m.ctrl_cmd.cycle_time_ms = (t & 1u) ? fz_u16(in) : (uint16_t)((t >> 1) * 50u);
        if (m.ctrl_cmd.command == LM_CAN_CMD_SET_CYCLE && m.ctrl_cmd.cycle_time_ms == 0u) {
            m.ctrl_cmd.cycle_time_ms = 1200u;
        }
    }
    inject_msg(&m);
}

static uint32_t op_dt(fz_in *in)
{
    uint8_t mode = fz_u8(in);
    switch (mode & 3u) {
    case 0:
        return 0u;
    case 1:
        return (uint32_t)fz_u8(in) * 100u;
    case 2:
        return fz_u16(in);
    default:
        return fz_u32(in);
    }
}

static void plant_step(uint32_t dt)
{
    leg_model_step(&plant, dt);
    now += dt;
    plant_report();
    check_step();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz_in in = {data, size};
    static const lm_ctrl_kind boot_kinds[3] = {LM_CTRL_SYNC, LM_CTRL_ASYNC, LM_CTRL_ASYNC_ROBUST};
    fz_hal_reset();
    memset(&pb, 0, sizeof pb);
    int crawl = lm_gait_catalog_find("crawl");
    FZ_CHECK(crawl >= 0);
    uint8_t b0 = fz_u8(&in);
    uint8_t b1 = fz_u8(&in);
    lm_ctrlnode_config cfg = {
        .port = fz_port(0),
        .controller = boot_kinds[b0 % 3u],
        .gait_id = (uint8_t)crawl,
        .cycle_time_ms = (b1 & 0x0Fu) == 0u ? 0u : (uint16_t)((b1 & 0x0Fu) * 300u),
        .transfer_timeout_us = (uint32_t)(b1 >> 4) * 250000u,
    };
    now = fz_u32(&in);
    lm_err e = lm_ctrlnode_init(&cn, &cfg, now);
    FZ_CHECK(e == LM_OK); /* every boot configuration above is a valid one */
    leg_model_init(&plant, LEGS);
    FZ_CHECK(leg_model_place_from_gait(&plant, &lm_gait_catalog_get((uint8_t)crawl)->gait));

    if (max_steps == 0u) {
        max_steps = fz_env_limit("FUZZ_MAX_STEPS", MAX_STEPS);
    }
    steps = 0;
    for (unsigned ops = 0; ops < MAX_OPS && steps < max_steps && !fz_done(&in); ops++) {
        uint8_t op = fz_u8(&in);
        switch (op % 9u) {
        case 0:
            op_raw(&in);
            break;
        case 1:
            op_message(&in);
            break;
        case 2:
            op_command(&in);
            break;
        case 3: {
            uint32_t dt = op_dt(&in);
            now += dt;
            check_step();
            break;
        }
        case 4: {
            unsigned n = (fz_u8(&in) & 0x3Fu) + 1u;
            uint32_t dt = ((uint32_t)(fz_u8(&in) & 0x0Fu) + 1u) * 1000u;
            for (unsigned i = 0; i < n && steps < max_steps; i++) {
                plant_step(dt);
            }
            break;
        }
        case 5:
            fz_hal_set_refuse(fz_port(0), (fz_u8(&in) & 1u) != 0u);
            break;
        case 6: {
            uint8_t v = fz_u8(&in);
            if (v & 0x80u) {
                pb.holding = v & 0x0Fu;
            } else {
                pb.muted = v & 0x0Fu;
            }
            break;
        }
        case 7: {
            uint8_t v = fz_u8(&in);
            unsigned leg = v & 3u, bit = (v >> 2) & 7u;
            if (bit >= 6u) {
                pb.stuck_mask[leg] = 0u; /* free every bit of the leg */
            } else {
                pb.stuck_mask[leg] = (uint8_t)(pb.stuck_mask[leg] | (1u << bit));
                pb.stuck_val[leg] = (uint8_t)((pb.stuck_val[leg] & ~(1u << bit)) |
                                              (((v >> 5) & 1u) << bit));
            }
            break;
        }
        case 8: {
            uint8_t v = fz_u8(&in);
            uint8_t leg = (uint8_t)((v & 3u) + 1u);
            double scale = (double)((v >> 3) & 7u) / 4.0; /* 0 (jammed) .. 1.75 */
            if (v & 4u) {
                leg_model_set_knee_scale(&plant, leg, scale);
            } else {
                leg_model_set_rate_scale(&plant, leg, scale);
            }
            break;
        }
        default:
            break;
        }
    }
    if (fz_trace()) { /* FUZZ_TRACE=1 build/fuzz/fuzz_ctrlnode FILE: how the run ended */
        fprintf(stderr, "ctrlnode: %u steps, t = %u us, %s, controller %u, faults 0x%04x, "
                        "%u controller steps, %u cycles\n",
                steps, (unsigned)now, lm_safety_state_name(lm_ctrlnode_get_state(&cn)),
                (unsigned)cn.kind, (unsigned)lm_ctrlnode_active_faults(&cn),
                (unsigned)cn.stats.controller_steps, (unsigned)cn.cycle_count);
    }
    return 0;
}

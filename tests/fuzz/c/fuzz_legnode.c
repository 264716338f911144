/**
 * libFuzzer harness: the leg node's frame intake (firmware/src/legnode.c).
 *
 * Byte 0 picks the leg (1..8), bytes 1-4 the start time (any uint32: the clock wraps).  Then
 * operations until the input ends:
 *   0 a raw frame (any id, dlc 0..15, data)
 *   1 an ACT_CMD to this leg (joint values 0..3: 3 is invalid) or to another leg
 *   2 a well-formed frame of any other kind     3 one step after dt, with sensors from the input
 *   4 1..64 steps of 1..16 ms with an ACT_CMD refresh before each (the controller is alive)
 *   5 the bus refuses / accepts sends
 * An independent model of legnode.h's table (WAITING / FOLLOWING / HOLDING, the 100 ms command
 * watchdog), fed with the frames the node took from its port this step and classified by the
 * frame layout of docs/can_protocol.md (not by the codec), predicts every step:
 *  - the state, and the joint commands returned (the command when FOLLOWING, both locked
 *    otherwise);
 *  - the frames sent: only this node's LEG_FB, HEARTBEAT and FAULT, each decoding; at most one
 *    LEG_FB and one HEARTBEAT per step; LEG_FB carries exactly the sensors given and the
 *    joints applied, `holding` iff HOLDING; HEARTBEAT's node state is the documented one for
 *    the state; FAULT codes only COMMAND_TIMEOUT (one per entry into HOLDING) and BUS_TX;
 *  - LEG_FB goes out at once when its binary fields change and at least every 40 ms, whenever
 *    the bus accepts it; active faults only COMMAND_TIMEOUT and BUS_TX.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_support.h"
#include "locomata/can_proto.h"
#include "locomata/legnode.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Node steps per input by default; FUZZ_MAX_STEPS=N (1..MAX_STEPS) in the environment sets a
 * smaller limit (docs/fuzzing.md). */
#define MAX_STEPS 2048u
static unsigned max_steps;

static lm_legnode node;

typedef struct {
    lm_legnode_state state;
    lm_leg_cmd cmd;
    uint32_t last_cmd_us;
    uint32_t holds;            /* entries into HOLDING */
    uint32_t timeouts_sent;    /* COMMAND_TIMEOUT FAULT frames seen */
    bool fb_sent_ever;
    uint32_t fb_sent_at;
    uint16_t fb_bits_sent;     /* bytes 0-1 of the latest LEG_FB seen */
} model;

static model md;
static uint32_t now;
static unsigned steps;

/* A valid ACT_CMD for leg `leg`, by the frame layout alone. */
static bool valid_act_cmd(const lm_can_frame *f, uint8_t leg, lm_leg_cmd *cmd)
{
    if (f->id != 0x200u + leg || f->dlc != 2u) {
        return false;
    }
    unsigned hip = f->data[0] & 3u, knee = (f->data[0] >> 2) & 3u;
    if ((f->data[0] & 0xF0u) != 0u || hip == 3u || knee == 3u) {
        return false;
    }
    cmd->hip = (lm_joint_cmd)hip;
    cmd->knee = (lm_joint_cmd)knee;
    return true;
}

static void step(uint32_t dt, const lm_leg_feedback *sensors)
{
    lm_hal_port *port = fz_port(0);
    steps++;
    now += dt;
    fz_hal_clear_sent(port);
    lm_leg_cmd act = {(lm_joint_cmd)7, (lm_joint_cmd)7};
    lm_legnode_step(&node, now, sensors, &act);

    /* the model: the frames taken, then the watchdog */
    for (size_t i = 0; i < fz_hal_taken_count(port); i++) {
        lm_leg_cmd c;
        if (valid_act_cmd(fz_hal_taken(port, i), node.leg, &c)) {
            md.cmd = c;
            md.last_cmd_us = now;
            md.state = LM_LEGNODE_FOLLOWING;
        }
    }
    if (md.state != LM_LEGNODE_HOLDING && (uint32_t)(now - md.last_cmd_us) > LM_COMMAND_TIMEOUT_US) {
        md.state = LM_LEGNODE_HOLDING;
        md.holds++;
    }
    FZ_CHECK(fz_hal_taken_count(port) <= LM_LEGNODE_RX_PER_STEP);
    FZ_CHECK(lm_legnode_get_state(&node) == md.state);
    FZ_CHECK(node.stats.holds == md.holds);
    lm_leg_cmd want = {LM_JOINT_LOCKED, LM_JOINT_LOCKED};
    if (md.state == LM_LEGNODE_FOLLOWING) {
        want = md.cmd;
    }
    FZ_CHECK(act.hip == want.hip && act.knee == want.knee);
    FZ_CHECK((node.active & ~(LM_FAULT_BIT(LM_FAULT_COMMAND_TIMEOUT) |
                              LM_FAULT_BIT(LM_FAULT_BUS_TX))) == 0u);
    lm_can_node_state ns = md.state == LM_LEGNODE_WAITING  ? LM_CAN_NODE_BOOT
                           : md.state == LM_LEGNODE_HOLDING ? LM_CAN_NODE_SAFE
                           : (want.hip == LM_JOINT_LOCKED && want.knee == LM_JOINT_LOCKED)
                               ? LM_CAN_NODE_STOPPED
                               : LM_CAN_NODE_OPERATIONAL;
    FZ_CHECK(lm_legnode_node_state(&node) == ns);

    /* what it sent */
    lm_can_codec codec;
    lm_can_codec_init(&codec);
    unsigned fbs = 0, hbs = 0;
    for (size_t i = 0; i < fz_hal_sent_count(port); i++) {
        const lm_can_frame *f = fz_hal_sent(port, i);
        lm_msg m;
        FZ_CHECK(lm_can_decode(&codec, f, &m) == LM_OK);
        FZ_CHECK(m.node == node.leg);
        switch (m.kind) {
        case LM_MSG_LEG_FB: {
            fbs++;
            const lm_leg_feedback *fb = &m.leg_fb.fb;
            FZ_CHECK(fb->h1 == sensors->h1 && fb->h2 == sensors->h2 && fb->h3 == sensors->h3);
            FZ_CHECK(fb->knee_raised == sensors->knee_raised &&
                     fb->knee_lowered == sensors->knee_lowered && fb->contact == sensors->contact);
            FZ_CHECK(fb->hip_mrad == sensors->hip_mrad && fb->knee_mrad == sensors->knee_mrad);
            FZ_CHECK(m.leg_fb.hip_state == act.hip && m.leg_fb.knee_state == act.knee);
            FZ_CHECK(m.leg_fb.holding == (md.state == LM_LEGNODE_HOLDING));
            md.fb_sent_ever = true;
            md.fb_sent_at = now;
            md.fb_bits_sent = (uint16_t)(f->data[0] | (f->data[1] << 8));
            break;
        }
        case LM_MSG_HEARTBEAT:
            hbs++;
            FZ_CHECK(m.heartbeat.state == ns);
            FZ_CHECK(m.heartbeat.active == node.active);
            break;
        case LM_MSG_FAULT:
            FZ_CHECK(m.fault.code == LM_FAULT_COMMAND_TIMEOUT || m.fault.code == LM_FAULT_BUS_TX);
            FZ_CHECK(m.fault.leg == node.leg);
            if (m.fault.code == LM_FAULT_COMMAND_TIMEOUT) {
                md.timeouts_sent++;
            }
            break;
        case LM_MSG_CTRL_CMD:
        case LM_MSG_CTRL_STATUS:
        case LM_MSG_ACT_CMD:
        case LM_MSG_KIND_COUNT:
            fz_fail(__FILE__, __LINE__, "a leg node sent a frame only the controller sends");
        }
    }
    FZ_CHECK(fbs <= 1u && hbs <= 1u);
    FZ_CHECK(md.timeouts_sent <= md.holds);
    if (fz_hal_refused_count(port) == 0u) {
        /* the sending rule: on change of the binary fields, else every 40 ms */
        uint16_t bits = (uint16_t)((sensors->h1 ? 1u : 0u) | (sensors->h2 ? 2u : 0u) |
                                   (sensors->h3 ? 4u : 0u) | (sensors->knee_raised ? 8u : 0u) |
                                   (sensors->knee_lowered ? 16u : 0u) |
                                   (sensors->contact ? 32u : 0u) |
                                   (((unsigned)act.hip | ((unsigned)act.knee << 2) |
                                     (md.state == LM_LEGNODE_HOLDING ? 16u : 0u))
                                    << 8));
        if (fbs == 0u) {
            FZ_CHECK(md.fb_sent_ever && bits == md.fb_bits_sent &&
                     (uint32_t)(now - md.fb_sent_at) < LM_CAN_LEG_FB_PERIOD_US);
        }
    }
}

static void sensors_from(fz_in *in, lm_leg_feedback *s)
{
    uint8_t b = fz_u8(in);
    s->h1 = (b & 1u) != 0u;
    s->h2 = (b & 2u) != 0u;
    s->h3 = (b & 4u) != 0u;
    s->knee_raised = (b & 8u) != 0u;
    s->knee_lowered = (b & 16u) != 0u;
    s->contact = (b & 32u) != 0u;
    if (b & 64u) {
        s->hip_mrad = (int16_t)((int)fz_u16(in) - 32768);
        s->knee_mrad = (int16_t)((int)fz_u16(in) - 32768);
    }
}

static void act_cmd_frame(uint8_t leg, uint8_t joints, uint8_t seq)
{
    lm_can_frame f = {.id = (uint16_t)(0x200u + leg), .dlc = 2u, .data = {joints, seq}};
    (void)fz_hal_inject(fz_port(0), &f);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz_in in = {data, size};
    fz_hal_reset();
    uint8_t leg = (uint8_t)(fz_u8(&in) % 8u + 1u);
    now = fz_u32(&in);
    FZ_CHECK(lm_legnode_init(&node, fz_port(0), leg, now) == LM_OK);
    memset(&md, 0, sizeof md);
    md.state = LM_LEGNODE_WAITING;
    md.last_cmd_us = now;
    lm_leg_feedback sensors;
    memset(&sensors, 0, sizeof sensors);
    uint8_t seq = 0;
    if (max_steps == 0u) {
        max_steps = fz_env_limit("FUZZ_MAX_STEPS", MAX_STEPS);
    }
    steps = 0;
    while (!fz_done(&in) && steps < max_steps) {
        uint8_t op = fz_u8(&in);
        switch (op % 6u) {
        case 0: {
            lm_can_frame f;
            f.id = (uint16_t)(fz_u16(&in) & 0x7FFu);
            f.dlc = (uint8_t)(fz_u8(&in) & 0x0Fu);
            fz_bytes(&in, f.data, sizeof f.data);
            (void)fz_hal_inject(fz_port(0), &f);
            break;
        }
        case 1: {
            uint8_t v = fz_u8(&in);
            uint8_t to = (v & 0x80u) ? (uint8_t)((v >> 4) % 9u) : leg; /* 0..8: others too */
            uint8_t joints = (v & 0x40u) ? fz_u8(&in) : (uint8_t)(v & 0x0Fu);
            act_cmd_frame(to, joints, seq++);
            break;
        }
        case 2: {
            lm_msg m;
            memset(&m, 0, sizeof m);
            uint8_t k = fz_u8(&in);
            m.kind = (lm_msg_kind)(k % (unsigned)LM_MSG_KIND_COUNT);
            m.node = (uint8_t)((k >> 4) % 9u);
            if (m.kind == LM_MSG_LEG_FB || m.kind == LM_MSG_ACT_CMD) {
                m.node = (uint8_t)(m.node % 8u + 1u);
            }
            if (m.kind == LM_MSG_CTRL_CMD) {
                m.ctrl_cmd.command = LM_CAN_CMD_STOP;
                m.node = 0;
            }
            if (m.kind == LM_MSG_FAULT) {
                m.fault.code = LM_FAULT_FEEDBACK_TIMEOUT;
            }
            if (m.kind == LM_MSG_CTRL_STATUS) {
                m.node = 0;
            }
            lm_can_frame f;
            if (lm_can_encode(&m, &f) == LM_OK) {
                (void)fz_hal_inject(fz_port(0), &f);
            }
            break;
        }
        case 3: {
            uint8_t mode = fz_u8(&in);
            uint32_t dt = (mode & 3u) == 0u   ? 0u
                          : (mode & 3u) == 1u ? (uint32_t)fz_u8(&in) * 1000u
                          : (mode & 3u) == 2u ? fz_u16(&in)
                                              : fz_u32(&in);
            sensors_from(&in, &sensors);
            step(dt, &sensors);
            break;
        }
        case 4: {
            uint8_t v = fz_u8(&in);
            unsigned n = (v & 0x3Fu) + 1u;
            uint32_t dt = ((uint32_t)(fz_u8(&in) & 0x0Fu) + 1u) * 1000u;
            uint8_t joints = (uint8_t)(fz_u8(&in) & 0x0Fu);
            for (unsigned i = 0; i < n && steps < max_steps; i++) {
                act_cmd_frame(leg, joints, seq++);
                step(dt, &sensors);
            }
            break;
        }
        case 5:
            fz_hal_set_refuse(fz_port(0), (fz_u8(&in) & 1u) != 0u);
            break;
        default:
            break;
        }
    }
    if (fz_trace()) { /* FUZZ_TRACE=1 build/fuzz/fuzz_legnode FILE: how the run ended */
        fprintf(stderr, "legnode: leg %u, %u steps, t = %u us, model state %u, %u holds\n", (unsigned)leg,
                steps, (unsigned)now, (unsigned)md.state, (unsigned)md.holds);
    }
    return 0;
}

/**
 * @file can_codec.c
 * @brief The one encoder/decoder for every locomata CAN frame (can_proto.h).
 *
 * Decoding is done in two passes: the frame is first parsed into a local lm_msg while
 * every field is checked, and only a frame that passed every check is copied to the
 * caller's output.  So a rejected frame never touches *out, whatever the cause.
 * Encoding validates with the same per-field rules, so encode never produces a frame
 * that decode would reject (the unit tests check encode(decode(x)) == x).
 */
#include "locomata/can_proto.h"

#include <stddef.h>
#include <stdint.h>

/* ---------------------------------------------------------------------------------------- */
/* Every enum this file casts to or from a wire byte, against the protocol's values
 * (can_proto.h, "Wire values"; docs/can_protocol.md).  The range checks below rely on them. */

_Static_assert(LM_JOINT_LOCKED == LM_CAN_JOINT_LOCKED, "lm_joint_cmd LOCKED is wire value 0");
_Static_assert(LM_JOINT_FORWARD == LM_CAN_JOINT_FORWARD, "lm_joint_cmd FORWARD is wire value 1");
_Static_assert(LM_JOINT_REARWARD == LM_CAN_JOINT_REARWARD, "lm_joint_cmd REARWARD is wire value 2");

_Static_assert(LM_CTRL_SYNC == LM_CAN_CONTROLLER_SYNC, "lm_ctrl_kind SYNC is wire value 0");
_Static_assert(LM_CTRL_COMBINATIONAL == LM_CAN_CONTROLLER_COMBINATIONAL,
               "lm_ctrl_kind COMBINATIONAL is wire value 1");
_Static_assert(LM_CTRL_ASYNC == LM_CAN_CONTROLLER_ASYNC, "lm_ctrl_kind ASYNC is wire value 2");
_Static_assert(LM_CTRL_ASYNC_ROBUST == LM_CAN_CONTROLLER_ASYNC_ROBUST,
               "lm_ctrl_kind ASYNC_ROBUST is wire value 3");
_Static_assert(LM_CTRL_KIND_COUNT == LM_CAN_CONTROLLER_COUNT,
               "every controller kind has a wire value, and no more");

_Static_assert(LM_FAULT_NONE == 0, "fault code 0 is no fault (never sent)");
_Static_assert(LM_FAULT_STOP_COMMANDED == LM_CAN_FAULT_STOP_COMMANDED, "fault code 1");
_Static_assert(LM_FAULT_FEEDBACK_TIMEOUT == LM_CAN_FAULT_FEEDBACK_TIMEOUT, "fault code 2");
_Static_assert(LM_FAULT_HEARTBEAT_TIMEOUT == LM_CAN_FAULT_HEARTBEAT_TIMEOUT, "fault code 3");
_Static_assert(LM_FAULT_H3_WITHOUT_H2 == LM_CAN_FAULT_H3_WITHOUT_H2, "fault code 4");
_Static_assert(LM_FAULT_HBITS_BACKWARDS == LM_CAN_FAULT_HBITS_BACKWARDS, "fault code 5");
_Static_assert(LM_FAULT_TRANSFER_TIMEOUT == LM_CAN_FAULT_TRANSFER_TIMEOUT, "fault code 6");
_Static_assert(LM_FAULT_TRANSFER_TOO_SHORT == LM_CAN_FAULT_TRANSFER_TOO_SHORT, "fault code 7");
_Static_assert(LM_FAULT_KNEE_TIMEOUT == LM_CAN_FAULT_KNEE_TIMEOUT, "fault code 8");
_Static_assert(LM_FAULT_SEQUENCE == LM_CAN_FAULT_SEQUENCE, "fault code 9");
_Static_assert(LM_FAULT_BAD_CONFIG == LM_CAN_FAULT_BAD_CONFIG, "fault code 10");
_Static_assert(LM_FAULT_COMMAND_TIMEOUT == LM_CAN_FAULT_COMMAND_TIMEOUT, "fault code 11");
_Static_assert(LM_FAULT_BUS_TX == LM_CAN_FAULT_BUS_TX, "fault code 12");
_Static_assert(LM_FAULT_KNEE_IMPLAUSIBLE == LM_CAN_FAULT_KNEE_IMPLAUSIBLE, "fault code 13");
_Static_assert(LM_FAULT_CONTACT == LM_CAN_FAULT_CONTACT, "fault code 14");
_Static_assert(LM_FAULT_HIP_ANGLE == LM_CAN_FAULT_HIP_ANGLE, "fault code 15");
_Static_assert(LM_FAULT_COUNT == LM_CAN_FAULT_CODE_COUNT, "every fault code has a wire value");
_Static_assert(LM_FAULT_COUNT <= 16, "every fault code has its bit in the 16-bit active masks");

/* The protocol's own enums (can_proto.h), written as bytes: the values the DBC tables give. */
_Static_assert(LM_CAN_CMD_START == 1 && LM_CAN_CMD_STOP == 2 && LM_CAN_CMD_CLEAR_FAULT == 3 &&
                   LM_CAN_CMD_SELECT == 4 && LM_CAN_CMD_SET_CYCLE == 5,
               "CTRL_CMD command codes are the contiguous wire values 1..5");
_Static_assert(LM_CAN_CTRL_IDLE == 0 && LM_CAN_CTRL_RUNNING == 1 && LM_CAN_CTRL_SAFE == 2,
               "CTRL_STATUS states are the wire values 0..2");
_Static_assert(LM_CAN_NODE_BOOT == 0 && LM_CAN_NODE_OPERATIONAL == 1 &&
                   LM_CAN_NODE_STOPPED == 2 && LM_CAN_NODE_SAFE == 3,
               "node states (HEARTBEAT byte 0, FAULT byte 6) are the wire values 0..3");

/* ---------------------------------------------------------------------------------------- */
/* Little-endian field access. */

static uint16_t get_u16(const uint8_t *p)
{
    return (uint16_t)((unsigned)p[0] | ((unsigned)p[1] << 8));
}

static void put_u16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)(v >> 8);
}

/* Two's complement int16 <-> uint16 without implementation-defined conversions. */
static int16_t u16_to_i16(uint16_t u)
{
    if (u < 0x8000u) {
        return (int16_t)u;
    }
    return (int16_t)((int32_t)u - 65536);
}

static uint16_t i16_to_u16(int16_t v)
{
    if (v >= 0) {
        return (uint16_t)v;
    }
    return (uint16_t)((int32_t)v + 65536);
}

static bool bit(uint8_t byte, unsigned n)
{
    return (((unsigned)byte >> n) & 1u) != 0u;
}

/* ---------------------------------------------------------------------------------------- */
/* Value checks shared by encode and decode.  Enum values arrive as unsigned wire values
 * (decode) or as enum variables that may hold anything (encode), so both go through these. */

static bool joint_ok(unsigned v)
{
    return v <= (unsigned)LM_JOINT_REARWARD;
}

static bool command_ok(unsigned v)
{
    return v >= (unsigned)LM_CAN_CMD_START && v <= (unsigned)LM_CAN_CMD_SET_CYCLE;
}

static bool ctrl_kind_ok(unsigned v)
{
    return v < (unsigned)LM_CTRL_KIND_COUNT;
}

static bool ctrl_state_ok(unsigned v)
{
    return v <= (unsigned)LM_CAN_CTRL_SAFE;
}

static bool node_state_ok(unsigned v)
{
    return v <= (unsigned)LM_CAN_NODE_SAFE;
}

static bool fault_code_ok(unsigned v)
{
    return v >= (unsigned)LM_FAULT_STOP_COMMANDED && v < (unsigned)LM_FAULT_COUNT;
}

static bool fault_mask_ok(uint16_t mask)
{
    return (mask & (uint16_t)~LM_CAN_FAULT_MASK_VALID) == 0u;
}

static bool leg_or_none_ok(unsigned v)
{
    return v <= LM_CAN_NODE_LEG_MAX;
}

/* SET_CYCLE carries the new cycle time and 0 would mean "keep": refuse it.  In every other
 * command 0 is the documented "keep". */
static bool ctrl_cmd_ok(const lm_msg_ctrl_cmd *m)
{
    if (!command_ok((unsigned)m->command) || !ctrl_kind_ok((unsigned)m->controller)) {
        return false;
    }
    if ((unsigned)m->command == (unsigned)LM_CAN_CMD_SET_CYCLE && m->cycle_time_ms == 0u) {
        return false;
    }
    return true;
}

static bool fault_ok(const lm_msg_fault *m)
{
    return fault_code_ok((unsigned)m->code) && leg_or_none_ok(m->leg) &&
           fault_mask_ok(m->active) && node_state_ok((unsigned)m->node_state);
}

static bool ctrl_status_ok(const lm_msg_ctrl_status *m)
{
    return ctrl_state_ok((unsigned)m->state) && ctrl_kind_ok((unsigned)m->controller);
}

static bool leg_fb_ok(const lm_msg_leg_fb *m)
{
    return joint_ok((unsigned)m->hip_state) && joint_ok((unsigned)m->knee_state);
}

static bool act_cmd_ok(const lm_msg_act_cmd *m)
{
    return joint_ok((unsigned)m->cmd.hip) && joint_ok((unsigned)m->cmd.knee);
}

static bool heartbeat_ok(const lm_msg_heartbeat *m)
{
    return node_state_ok((unsigned)m->state) && fault_mask_ok(m->active);
}

/* ---------------------------------------------------------------------------------------- */
/* Identifier map. */

uint16_t lm_can_msg_id(lm_msg_kind kind, uint8_t node)
{
    switch (kind) {
    case LM_MSG_CTRL_CMD:
        return node == LM_CAN_NODE_CONTROLLER ? (uint16_t)LM_CAN_ID_CTRL_CMD : 0u;
    case LM_MSG_CTRL_STATUS:
        return node == LM_CAN_NODE_CONTROLLER ? (uint16_t)LM_CAN_ID_CTRL_STATUS : 0u;
    case LM_MSG_FAULT:
        return node <= LM_CAN_NODE_LEG_MAX ? (uint16_t)(LM_CAN_ID_FAULT_BASE + node) : 0u;
    case LM_MSG_HEARTBEAT:
        return node <= LM_CAN_NODE_LEG_MAX ? (uint16_t)(LM_CAN_ID_HEARTBEAT_BASE + node) : 0u;
    case LM_MSG_LEG_FB:
        return (node >= 1u && node <= LM_CAN_NODE_LEG_MAX)
                   ? (uint16_t)(LM_CAN_ID_LEG_FB_BASE + node)
                   : 0u;
    case LM_MSG_ACT_CMD:
        return (node >= 1u && node <= LM_CAN_NODE_LEG_MAX)
                   ? (uint16_t)(LM_CAN_ID_ACT_CMD_BASE + node)
                   : 0u;
    case LM_MSG_KIND_COUNT:
        break;
    }
    return 0u;
}

uint8_t lm_can_msg_dlc(lm_msg_kind kind)
{
    switch (kind) {
    case LM_MSG_CTRL_CMD:
        return LM_CAN_DLC_CTRL_CMD;
    case LM_MSG_FAULT:
        return LM_CAN_DLC_FAULT;
    case LM_MSG_CTRL_STATUS:
        return LM_CAN_DLC_CTRL_STATUS;
    case LM_MSG_LEG_FB:
        return LM_CAN_DLC_LEG_FB;
    case LM_MSG_ACT_CMD:
        return LM_CAN_DLC_ACT_CMD;
    case LM_MSG_HEARTBEAT:
        return LM_CAN_DLC_HEARTBEAT;
    case LM_MSG_KIND_COUNT:
        break;
    }
    return 0u;
}

const char *lm_can_msg_kind_name(lm_msg_kind kind)
{
    switch (kind) {
    case LM_MSG_CTRL_CMD:
        return "CTRL_CMD";
    case LM_MSG_FAULT:
        return "FAULT";
    case LM_MSG_CTRL_STATUS:
        return "CTRL_STATUS";
    case LM_MSG_LEG_FB:
        return "LEG_FB";
    case LM_MSG_ACT_CMD:
        return "ACT_CMD";
    case LM_MSG_HEARTBEAT:
        return "HEARTBEAT";
    case LM_MSG_KIND_COUNT:
        break;
    }
    return "?";
}

const char *lm_can_reject_name(lm_can_reject cause)
{
    switch (cause) {
    case LM_CAN_REJECT_LENGTH:
        return "length";
    case LM_CAN_REJECT_UNKNOWN_ID:
        return "unknown_id";
    case LM_CAN_REJECT_RANGE:
        return "range";
    case LM_CAN_REJECT_COUNT:
        break;
    }
    return "?";
}

/* Which message an identifier names.  False for an id outside the frame set. */
static bool classify(uint16_t id, lm_msg_kind *kind, uint8_t *node)
{
    if (id == LM_CAN_ID_CTRL_CMD) {
        *kind = LM_MSG_CTRL_CMD;
        *node = 0u;
    } else if (id == LM_CAN_ID_CTRL_STATUS) {
        *kind = LM_MSG_CTRL_STATUS;
        *node = 0u;
    } else if (id >= LM_CAN_ID_FAULT_BASE && id <= LM_CAN_ID_FAULT_BASE + LM_CAN_NODE_LEG_MAX) {
        *kind = LM_MSG_FAULT;
        *node = (uint8_t)(id - LM_CAN_ID_FAULT_BASE);
    } else if (id > LM_CAN_ID_LEG_FB_BASE && id <= LM_CAN_ID_LEG_FB_BASE + LM_CAN_NODE_LEG_MAX) {
        *kind = LM_MSG_LEG_FB;
        *node = (uint8_t)(id - LM_CAN_ID_LEG_FB_BASE);
    } else if (id > LM_CAN_ID_ACT_CMD_BASE &&
               id <= LM_CAN_ID_ACT_CMD_BASE + LM_CAN_NODE_LEG_MAX) {
        *kind = LM_MSG_ACT_CMD;
        *node = (uint8_t)(id - LM_CAN_ID_ACT_CMD_BASE);
    } else if (id >= LM_CAN_ID_HEARTBEAT_BASE &&
               id <= LM_CAN_ID_HEARTBEAT_BASE + LM_CAN_NODE_LEG_MAX) {
        *kind = LM_MSG_HEARTBEAT;
        *node = (uint8_t)(id - LM_CAN_ID_HEARTBEAT_BASE);
    } else {
        return false;
    }
    return true;
}

/* ---------------------------------------------------------------------------------------- */
/* Parsers: wire bytes -> local message, false on any out-of-range value (reserved bits
 * included).  Each reads exactly the message's dlc bytes. */

static bool parse_ctrl_cmd(const uint8_t *d, lm_msg_ctrl_cmd *m)
{
    if (d[5] != 0u || d[6] != 0u || d[7] != 0u || !command_ok(d[0]) || !ctrl_kind_ok(d[2])) {
        return false;
    }
    m->command = (lm_can_command)d[0];
    m->gait_id = d[1];
    m->controller = (lm_ctrl_kind)d[2];
    m->cycle_time_ms = get_u16(&d[3]);
    return ctrl_cmd_ok(m);
}

static bool parse_fault(const uint8_t *d, lm_msg_fault *m)
{
    if (!fault_code_ok(d[0]) || !node_state_ok(d[6])) {
        return false;
    }
    m->code = (lm_fault_code)d[0];
    m->leg = d[1];
    m->detail = get_u16(&d[2]);
    m->active = get_u16(&d[4]);
    m->node_state = (lm_can_node_state)d[6];
    m->seq = d[7];
    return fault_ok(m);
}

static bool parse_ctrl_status(const uint8_t *d, lm_msg_ctrl_status *m)
{
    if (!ctrl_state_ok(d[0]) || !ctrl_kind_ok(d[1])) {
        return false;
    }
    m->state = (lm_can_ctrl_state)d[0];
    m->controller = (lm_ctrl_kind)d[1];
    m->gait_id = d[2];
    m->stage = d[3];
    m->legs = d[4];
    m->cycle_count = get_u16(&d[5]);
    m->seq = d[7];
    return true;
}

static bool parse_leg_fb(const uint8_t *d, lm_msg_leg_fb *m)
{
    const unsigned hip = d[1] & 0x3u;
    const unsigned knee = (d[1] >> 2) & 0x3u;
    if ((d[0] & 0xC0u) != 0u || (d[1] & 0xE0u) != 0u || d[7] != 0u || !joint_ok(hip) ||
        !joint_ok(knee)) {
        return false;
    }
    m->fb.h1 = bit(d[0], 0);
    m->fb.h2 = bit(d[0], 1);
    m->fb.h3 = bit(d[0], 2);
    m->fb.knee_raised = bit(d[0], 3);
    m->fb.knee_lowered = bit(d[0], 4);
    m->fb.contact = bit(d[0], 5);
    m->hip_state = (lm_joint_cmd)hip;
    m->knee_state = (lm_joint_cmd)knee;
    m->holding = bit(d[1], 4);
    m->fb.hip_mrad = u16_to_i16(get_u16(&d[2]));
    m->fb.knee_mrad = u16_to_i16(get_u16(&d[4]));
    m->seq = d[6];
    return true;
}

static bool parse_act_cmd(const uint8_t *d, lm_msg_act_cmd *m)
{
    const unsigned hip = d[0] & 0x3u;
    const unsigned knee = (d[0] >> 2) & 0x3u;
    if ((d[0] & 0xF0u) != 0u || !joint_ok(hip) || !joint_ok(knee)) {
        return false;
    }
    m->cmd.hip = (lm_joint_cmd)hip;
    m->cmd.knee = (lm_joint_cmd)knee;
    m->seq = d[1];
    return true;
}

static bool parse_heartbeat(const uint8_t *d, lm_msg_heartbeat *m)
{
    if (!node_state_ok(d[0])) {
        return false;
    }
    m->state = (lm_can_node_state)d[0];
    m->seq = d[1];
    m->active = get_u16(&d[2]);
    return heartbeat_ok(m);
}

static void count(uint32_t *counter)
{
    if (*counter < UINT32_MAX) {
        (*counter)++;
    }
}

static lm_err reject(lm_can_codec *c, lm_can_reject cause)
{
    count(&c->rejected[cause]);
    switch (cause) {
    case LM_CAN_REJECT_LENGTH:
        return LM_E_CAN_LENGTH;
    case LM_CAN_REJECT_UNKNOWN_ID:
        return LM_E_CAN_UNKNOWN_ID;
    case LM_CAN_REJECT_RANGE:
    case LM_CAN_REJECT_COUNT:
        break;
    }
    return LM_E_CAN_RANGE;
}

void lm_can_codec_init(lm_can_codec *c)
{
    LM_ASSERT(c != NULL);
    if (c == NULL) {
        return;
    }
    c->decoded = 0u;
    for (unsigned i = 0u; i < (unsigned)LM_CAN_REJECT_COUNT; i++) {
        c->rejected[i] = 0u;
    }
}

lm_err lm_can_decode(lm_can_codec *c, const lm_can_frame *f, lm_msg *out)
{
    lm_msg m = {0};
    bool ok = false;

    LM_ASSERT(c != NULL && f != NULL && out != NULL);
    if (c == NULL || f == NULL || out == NULL) {
        return LM_E_NULL;
    }
    if (f->id > LM_CAN_ID_MAX || !classify(f->id, &m.kind, &m.node)) {
        return reject(c, LM_CAN_REJECT_UNKNOWN_ID);
    }
    if (f->dlc != lm_can_msg_dlc(m.kind)) {
        return reject(c, LM_CAN_REJECT_LENGTH);
    }
    switch (m.kind) {
    case LM_MSG_CTRL_CMD:
        ok = parse_ctrl_cmd(f->data, &m.ctrl_cmd);
        break;
    case LM_MSG_FAULT:
        ok = parse_fault(f->data, &m.fault);
        break;
    case LM_MSG_CTRL_STATUS:
        ok = parse_ctrl_status(f->data, &m.ctrl_status);
        break;
    case LM_MSG_LEG_FB:
        ok = parse_leg_fb(f->data, &m.leg_fb);
        break;
    case LM_MSG_ACT_CMD:
        ok = parse_act_cmd(f->data, &m.act_cmd);
        break;
    case LM_MSG_HEARTBEAT:
        ok = parse_heartbeat(f->data, &m.heartbeat);
        break;
    case LM_MSG_KIND_COUNT:
        break;
    }
    if (!ok) {
        return reject(c, LM_CAN_REJECT_RANGE);
    }
    *out = m;
    count(&c->decoded);
    return LM_OK;
}

/* ---------------------------------------------------------------------------------------- */
/* Encoding. */

static uint8_t joints_byte(lm_joint_cmd hip, lm_joint_cmd knee)
{
    return (uint8_t)((unsigned)hip | ((unsigned)knee << 2));
}

uint16_t lm_can_leg_fb_binary(const lm_msg_leg_fb *m)
{
    const lm_leg_feedback *fb = &m->fb;
    unsigned b0 = (unsigned)lm_leg_hbit_pattern(fb) | (fb->knee_raised ? 0x08u : 0u) |
                  (fb->knee_lowered ? 0x10u : 0u) | (fb->contact ? 0x20u : 0u);
    unsigned b1 = (unsigned)joints_byte(m->hip_state, m->knee_state) | (m->holding ? 0x10u : 0u);
    return (uint16_t)(b0 | (b1 << 8));
}

/* Check a message against its kind's rules; true when it may be encoded. */
static bool msg_ok(const lm_msg *m)
{
    switch (m->kind) {
    case LM_MSG_CTRL_CMD:
        return ctrl_cmd_ok(&m->ctrl_cmd);
    case LM_MSG_FAULT:
        return fault_ok(&m->fault);
    case LM_MSG_CTRL_STATUS:
        return ctrl_status_ok(&m->ctrl_status);
    case LM_MSG_LEG_FB:
        return leg_fb_ok(&m->leg_fb);
    case LM_MSG_ACT_CMD:
        return act_cmd_ok(&m->act_cmd);
    case LM_MSG_HEARTBEAT:
        return heartbeat_ok(&m->heartbeat);
    case LM_MSG_KIND_COUNT:
        break;
    }
    return false;
}

lm_err lm_can_encode(const lm_msg *m, lm_can_frame *f)
{
    uint8_t d[LM_CAN_DLC_MAX] = {0};
    uint16_t id;

    LM_ASSERT(m != NULL && f != NULL);
    if (m == NULL || f == NULL) {
        return LM_E_NULL;
    }
    if ((unsigned)m->kind >= (unsigned)LM_MSG_KIND_COUNT) {
        return LM_E_CAN_UNKNOWN_ID;
    }
    id = lm_can_msg_id(m->kind, m->node);
    if (id == 0u || !msg_ok(m)) {
        return LM_E_CAN_RANGE;
    }
    switch (m->kind) {
    case LM_MSG_CTRL_CMD:
        d[0] = (uint8_t)m->ctrl_cmd.command;
        d[1] = m->ctrl_cmd.gait_id;
        d[2] = (uint8_t)m->ctrl_cmd.controller;
        put_u16(&d[3], m->ctrl_cmd.cycle_time_ms);
        break;
    case LM_MSG_FAULT:
        d[0] = (uint8_t)m->fault.code;
        d[1] = m->fault.leg;
        put_u16(&d[2], m->fault.detail);
        put_u16(&d[4], m->fault.active);
        d[6] = (uint8_t)m->fault.node_state;
        d[7] = m->fault.seq;
        break;
    case LM_MSG_CTRL_STATUS:
        d[0] = (uint8_t)m->ctrl_status.state;
        d[1] = (uint8_t)m->ctrl_status.controller;
        d[2] = m->ctrl_status.gait_id;
        d[3] = m->ctrl_status.stage;
        d[4] = m->ctrl_status.legs;
        put_u16(&d[5], m->ctrl_status.cycle_count);
        d[7] = m->ctrl_status.seq;
        break;
    case LM_MSG_LEG_FB:
        put_u16(&d[0], lm_can_leg_fb_binary(&m->leg_fb));
        put_u16(&d[2], i16_to_u16(m->leg_fb.fb.hip_mrad));
        put_u16(&d[4], i16_to_u16(m->leg_fb.fb.knee_mrad));
        d[6] = m->leg_fb.seq;
        break;
    case LM_MSG_ACT_CMD:
        d[0] = joints_byte(m->act_cmd.cmd.hip, m->act_cmd.cmd.knee);
        d[1] = m->act_cmd.seq;
        break;
    case LM_MSG_HEARTBEAT:
        d[0] = (uint8_t)m->heartbeat.state;
        d[1] = m->heartbeat.seq;
        put_u16(&d[2], m->heartbeat.active);
        break;
    case LM_MSG_KIND_COUNT:
        return LM_E_CAN_UNKNOWN_ID;
    }
    f->id = id;
    f->dlc = lm_can_msg_dlc(m->kind);
    for (unsigned i = 0u; i < LM_CAN_DLC_MAX; i++) {
        f->data[i] = d[i];
    }
    return LM_OK;
}

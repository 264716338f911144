/**
 * libFuzzer harness: the CAN codec (firmware/src/can_codec.c, can_proto.h).
 *
 * Input: byte 0 picks the direction, the rest is the frame or the message.
 *  - frame -> message -> frame (byte 0 even): id (2 bytes, any 16-bit value), dlc (any byte),
 *    8 data bytes.  If the frame decodes, its id must be one of the protocol's (written out
 *    independently in fz_protocol_dlc) with that message's dlc, and encoding the message
 *    must give the same id, the same dlc and the same first dlc bytes; the bytes past dlc are
 *    the only don't-care bits of a frame (decode never reads them, encode writes 0 there), so
 *    the canonical form compared is (id, dlc, data[0..dlc), zeros).  Every other bit, the
 *    reserved ones included, is checked by decode, so no two accepted frames that differ
 *    within dlc decode to the same message.  A rejected frame must leave the output message
 *    untouched and count exactly one rejection, under the cause the return value names.
 *  - message -> frame -> message (byte 0 odd): an lm_msg with every field taken from the
 *    input (enum fields may hold any value, out of range included).  If it encodes, the
 *    frame must decode, and encoding the decoded message must give the same frame; if it does
 *    not, the output frame must be untouched.
 */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "fuzz_support.h"
#include "locomata/can_proto.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static bool same_frame(const lm_can_frame *a, const lm_can_frame *b)
{
    if (a->id != b->id || a->dlc != b->dlc) {
        return false;
    }
    for (unsigned i = 0; i < LM_CAN_DLC_MAX; i++) {
        if (a->data[i] != b->data[i]) {
            return false;
        }
    }
    return true;
}

/* An encoded frame is canonical: bytes past dlc are 0. */
static void check_canonical(const lm_can_frame *f)
{
    FZ_CHECK(f->dlc <= LM_CAN_DLC_MAX);
    for (unsigned i = f->dlc; i < LM_CAN_DLC_MAX; i++) {
        FZ_CHECK(f->data[i] == 0u);
    }
}

static void check_counts(const lm_can_codec *before, const lm_can_codec *after, lm_err e)
{
    if (e == LM_OK) {
        FZ_CHECK(after->decoded == before->decoded + 1u);
        for (unsigned i = 0; i < (unsigned)LM_CAN_REJECT_COUNT; i++) {
            FZ_CHECK(after->rejected[i] == before->rejected[i]);
        }
        return;
    }
    lm_can_reject cause = e == LM_E_CAN_LENGTH      ? LM_CAN_REJECT_LENGTH
                          : e == LM_E_CAN_UNKNOWN_ID ? LM_CAN_REJECT_UNKNOWN_ID
                                                     : LM_CAN_REJECT_RANGE;
    FZ_CHECK(e == LM_E_CAN_LENGTH || e == LM_E_CAN_UNKNOWN_ID || e == LM_E_CAN_RANGE);
    FZ_CHECK(after->decoded == before->decoded);
    for (unsigned i = 0; i < (unsigned)LM_CAN_REJECT_COUNT; i++) {
        FZ_CHECK(after->rejected[i] == before->rejected[i] + (i == (unsigned)cause ? 1u : 0u));
    }
}

/* Decode f; on success the frame must be a protocol frame and re-encode to itself. */
static lm_err decode_checked(const lm_can_frame *f, lm_msg *out)
{
    lm_can_codec c;
    lm_can_codec_init(&c);
    lm_can_codec before = c;
    lm_msg m;
    memset(&m, 0xA5, sizeof m);
    lm_msg sentinel;
    memset(&sentinel, 0xA5, sizeof sentinel);
    lm_err e = lm_can_decode(&c, f, &m);
    check_counts(&before, &c, e);
    int dlc = fz_protocol_dlc(f->id);
    if (e != LM_OK) {
        FZ_CHECK(memcmp(&m, &sentinel, sizeof m) == 0); /* a rejected frame touches nothing */
        if (dlc < 0) {
            FZ_CHECK(e == LM_E_CAN_UNKNOWN_ID);
        } else if ((int)f->dlc != dlc) {
            FZ_CHECK(e == LM_E_CAN_LENGTH);
        } else {
            FZ_CHECK(e == LM_E_CAN_RANGE);
        }
        return e;
    }
    FZ_CHECK(dlc >= 0 && (int)f->dlc == dlc);
    FZ_CHECK((unsigned)m.kind < (unsigned)LM_MSG_KIND_COUNT);
    FZ_CHECK(lm_can_msg_id(m.kind, m.node) == f->id);
    FZ_CHECK(lm_can_msg_dlc(m.kind) == f->dlc);
    lm_can_frame g;
    memset(&g, 0x5A, sizeof g);
    FZ_CHECK(lm_can_encode(&m, &g) == LM_OK);
    check_canonical(&g);
    lm_can_frame canon = *f;
    for (unsigned i = f->dlc; i < LM_CAN_DLC_MAX; i++) {
        canon.data[i] = 0u;
    }
    FZ_CHECK(same_frame(&g, &canon));
    if (m.kind == LM_MSG_LEG_FB) {
        uint16_t bin = lm_can_leg_fb_binary(&m.leg_fb);
        FZ_CHECK((bin & 0xFFu) == f->data[0] && (bin >> 8) == f->data[1]);
    }
    *out = m;
    return e;
}

static void frame_first(fz_in *in)
{
    lm_can_frame f;
    f.id = fz_u16(in);
    f.dlc = fz_u8(in);
    fz_bytes(in, f.data, sizeof f.data);
    lm_msg m;
    if (decode_checked(&f, &m) == LM_OK) {
        /* and the message survives a second trip unchanged */
        lm_can_frame g;
        FZ_CHECK(lm_can_encode(&m, &g) == LM_OK);
        lm_msg m2;
        FZ_CHECK(decode_checked(&g, &m2) == LM_OK);
        lm_can_frame h;
        FZ_CHECK(lm_can_encode(&m2, &h) == LM_OK);
        FZ_CHECK(same_frame(&g, &h));
    }
}

static void message_first(fz_in *in)
{
    lm_msg m;
    memset(&m, 0, sizeof m);
    m.kind = (lm_msg_kind)(fz_u8(in) % 8u); /* 6 and 7 are not kinds */
    m.node = fz_u8(in);
    if ((m.node & 0x80u) == 0u) {
        m.node &= 0x0Fu; /* mostly near the valid 0..8 */
    }
    switch (m.kind) {
    case LM_MSG_CTRL_CMD:
        m.ctrl_cmd.command = (lm_can_command)fz_u8(in);
        m.ctrl_cmd.gait_id = fz_u8(in);
        m.ctrl_cmd.controller = (lm_ctrl_kind)fz_u8(in);
        m.ctrl_cmd.cycle_time_ms = fz_u16(in);
        break;
    case LM_MSG_FAULT:
        m.fault.code = (lm_fault_code)fz_u8(in);
        m.fault.leg = fz_u8(in);
        m.fault.detail = fz_u16(in);
        m.fault.active = fz_u16(in);
        m.fault.node_state = (lm_can_node_state)fz_u8(in);
        m.fault.seq = fz_u8(in);
        break;
    case LM_MSG_CTRL_STATUS:
        m.ctrl_status.state = (lm_can_ctrl_state)fz_u8(in);
        m.ctrl_status.controller = (lm_ctrl_kind)fz_u8(in);
        m.ctrl_status.gait_id = fz_u8(in);
        m.ctrl_status.stage = fz_u8(in);
        m.ctrl_status.legs = fz_u8(in);
        m.ctrl_status.cycle_count = fz_u16(in);
        m.ctrl_status.seq = fz_u8(in);
        break;
    case LM_MSG_LEG_FB: {
        uint8_t b = fz_u8(in);
        m.leg_fb.fb.h1 = (b & 1u) != 0u;
        m.leg_fb.fb.h2 = (b & 2u) != 0u;
        m.leg_fb.fb.h3 = (b & 4u) != 0u;
        m.leg_fb.fb.knee_raised = (b & 8u) != 0u;
        m.leg_fb.fb.knee_lowered = (b & 16u) != 0u;
        m.leg_fb.fb.contact = (b & 32u) != 0u;
        m.leg_fb.holding = (b & 64u) != 0u;
        m.leg_fb.fb.hip_mrad = (int16_t)(fz_u16(in) - 32768);
        m.leg_fb.fb.knee_mrad = (int16_t)(fz_u16(in) - 32768);
        m.leg_fb.hip_state = (lm_joint_cmd)fz_u8(in);
        m.leg_fb.knee_state = (lm_joint_cmd)fz_u8(in);
        m.leg_fb.seq = fz_u8(in);
        break;
    }
    case LM_MSG_ACT_CMD:
        m.act_cmd.cmd.hip = (lm_joint_cmd)fz_u8(in);
        m.act_cmd.cmd.knee = (lm_joint_cmd)fz_u8(in);
        m.act_cmd.seq = fz_u8(in);
        break;
    case LM_MSG_HEARTBEAT:
        m.heartbeat.state = (lm_can_node_state)fz_u8(in);
        m.heartbeat.seq = fz_u8(in);
        m.heartbeat.active = fz_u16(in);
        break;
    case LM_MSG_KIND_COUNT:
    default:
        break;
    }
    lm_can_frame f;
    memset(&f, 0x5A, sizeof f);
    lm_can_frame sentinel;
    memset(&sentinel, 0x5A, sizeof sentinel);
    lm_err e = lm_can_encode(&m, &f);
    if (e != LM_OK) {
        FZ_CHECK(e == LM_E_CAN_UNKNOWN_ID || e == LM_E_CAN_RANGE);
        FZ_CHECK(memcmp(&f, &sentinel, sizeof f) == 0);
        FZ_CHECK(e != LM_E_CAN_UNKNOWN_ID || (unsigned)m.kind >= (unsigned)LM_MSG_KIND_COUNT);
        return;
    }
    check_canonical(&f);
    lm_msg d;
    FZ_CHECK(decode_checked(&f, &d) == LM_OK); /* encode never makes a frame decode rejects */
    FZ_CHECK(d.kind == m.kind && d.node == m.node);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz_in in = {data, size};
    if ((fz_u8(&in) & 1u) == 0u) {
        frame_first(&in);
    } else {
        message_first(&in);
    }
    return 0;
}

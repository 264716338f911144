/**
 * @file test_can_codec.c
 * @brief Unity tests of the CAN codec (firmware/src/can_codec.c).
 *
 * The shared vectors (tests/vectors/can.json, turned into can_vectors.h by
 * scripts/gen_can_vectors.py) are decoded here and by cantools in
 * tests/python/test_can_dbc.py; both must agree bit for bit.  The other tests reason from
 * the byte layouts in docs/can_protocol.md directly (exhaustive byte sweeps, every id).
 */
#include <stdint.h>
#include <string.h>

#include "can_vectors.h"
#include "hal_fake.h"
#include "locomata/can_proto.h"
#include "unity.h"

static lm_can_codec codec;

void setUp(void)
{
    hal_fake_reset();
    lm_can_codec_init(&codec);
}

void tearDown(void)
{
}

/* ---------------------------------------------------------------------------------------- */
/* Helpers */

static lm_can_frame frame_of(uint16_t id, uint8_t dlc, const uint8_t *data)
{
    lm_can_frame f;
    memset(&f, 0, sizeof f);
    f.id = id;
    f.dlc = dlc;
    if (data != NULL) {
        memcpy(f.data, data, dlc <= 8u ? dlc : 8u);
    }
    return f;
}

static uint32_t total_rejected(void)
{
    uint32_t n = 0u;
    for (unsigned i = 0u; i < (unsigned)LM_CAN_REJECT_COUNT; i++) {
        n += codec.rejected[i];
    }
    return n;
}

static void assert_msg_equal(const lm_msg *e, const lm_msg *g, const char *what)
{
    TEST_ASSERT_EQUAL_INT_MESSAGE(e->kind, g->kind, what);
    TEST_ASSERT_EQUAL_UINT8_MESSAGE(e->node, g->node, what);
    switch (e->kind) {
    case LM_MSG_CTRL_CMD:
        TEST_ASSERT_EQUAL_INT_MESSAGE(e->ctrl_cmd.command, g->ctrl_cmd.command, what);
        TEST_ASSERT_EQUAL_UINT8_MESSAGE(e->ctrl_cmd.gait_id, g->ctrl_cmd.gait_id, what);
        TEST_ASSERT_EQUAL_INT_MESSAGE(e->ctrl_cmd.controller, g->ctrl_cmd.controller, what);
        TEST_ASSERT_EQUAL_UINT16_MESSAGE(e->ctrl_cmd.cycle_time_ms, g->ctrl_cmd.cycle_time_ms,
                                         what);
        break;
    case LM_MSG_FAULT:
        TEST_ASSERT_EQUAL_INT_MESSAGE(e->fault.code, g->fault.code, what);
        TEST_ASSERT_EQUAL_UINT8_MESSAGE(e->fault.leg, g->fault.leg, what);
        TEST_ASSERT_EQUAL_UINT16_MESSAGE(e->fault.detail, g->fault.detail, what);
        TEST_ASSERT_EQUAL_HEX16_MESSAGE(e->fault.active, g->fault.active, what);
        TEST_ASSERT_EQUAL_INT_MESSAGE(e->fault.node_state, g->fault.node_state, what);
        TEST_ASSERT_EQUAL_UINT8_MESSAGE(e->fault.seq, g->fault.seq, what);
        break;
    case LM_MSG_CTRL_STATUS:
        TEST_ASSERT_EQUAL_INT_MESSAGE(e->ctrl_status.state, g->ctrl_status.state, what);
        TEST_ASSERT_EQUAL_INT_MESSAGE(e->ctrl_status.controller, g->ctrl_status.controller, what);
        TEST_ASSERT_EQUAL_UINT8_MESSAGE(e->ctrl_status.gait_id, g->ctrl_status.gait_id, what);
        TEST_ASSERT_EQUAL_UINT8_MESSAGE(e->ctrl_status.stage, g->ctrl_status.stage, what);
        TEST_ASSERT_EQUAL_HEX8_MESSAGE(e->ctrl_status.legs, g->ctrl_status.legs, what);
        TEST_ASSERT_EQUAL_UINT16_MESSAGE(e->ctrl_status.cycle_count, g->ctrl_status.cycle_count,
                                         what);
        TEST_ASSERT_EQUAL_UINT8_MESSAGE(e->ctrl_status.seq, g->ctrl_status.seq, what);
        break;
    case LM_MSG_LEG_FB:
        TEST_ASSERT_EQUAL_MESSAGE(e->leg_fb.fb.h1, g->leg_fb.fb.h1, what);
        TEST_ASSERT_EQUAL_MESSAGE(e->leg_fb.fb.h2, g->leg_fb.fb.h2, what);
        TEST_ASSERT_EQUAL_MESSAGE(e->leg_fb.fb.h3, g->leg_fb.fb.h3, what);
        TEST_ASSERT_EQUAL_MESSAGE(e->leg_fb.fb.knee_raised, g->leg_fb.fb.knee_raised, what);
        TEST_ASSERT_EQUAL_MESSAGE(e->leg_fb.fb.knee_lowered, g->leg_fb.fb.knee_lowered, what);
        TEST_ASSERT_EQUAL_MESSAGE(e->leg_fb.fb.contact, g->leg_fb.fb.contact, what);
        TEST_ASSERT_EQUAL_INT16_MESSAGE(e->leg_fb.fb.hip_mrad, g->leg_fb.fb.hip_mrad, what);
        TEST_ASSERT_EQUAL_INT16_MESSAGE(e->leg_fb.fb.knee_mrad, g->leg_fb.fb.knee_mrad, what);
        TEST_ASSERT_EQUAL_INT_MESSAGE(e->leg_fb.hip_state, g->leg_fb.hip_state, what);
        TEST_ASSERT_EQUAL_INT_MESSAGE(e->leg_fb.knee_state, g->leg_fb.knee_state, what);
        TEST_ASSERT_EQUAL_MESSAGE(e->leg_fb.holding, g->leg_fb.holding, what);
        TEST_ASSERT_EQUAL_UINT8_MESSAGE(e->leg_fb.seq, g->leg_fb.seq, what);
        break;
    case LM_MSG_ACT_CMD:
        TEST_ASSERT_EQUAL_INT_MESSAGE(e->act_cmd.cmd.hip, g->act_cmd.cmd.hip, what);
        TEST_ASSERT_EQUAL_INT_MESSAGE(e->act_cmd.cmd.knee, g->act_cmd.cmd.knee, what);
        TEST_ASSERT_EQUAL_UINT8_MESSAGE(e->act_cmd.seq, g->act_cmd.seq, what);
        break;
    case LM_MSG_HEARTBEAT:
        TEST_ASSERT_EQUAL_INT_MESSAGE(e->heartbeat.state, g->heartbeat.state, what);
        TEST_ASSERT_EQUAL_UINT8_MESSAGE(e->heartbeat.seq, g->heartbeat.seq, what);
        TEST_ASSERT_EQUAL_HEX16_MESSAGE(e->heartbeat.active, g->heartbeat.active, what);
        break;
    case LM_MSG_KIND_COUNT:
        TEST_FAIL_MESSAGE(what);
        break;
    }
}

static void assert_frame_equal(const lm_can_frame *e, const lm_can_frame *g, const char *what)
{
    TEST_ASSERT_EQUAL_HEX16_MESSAGE(e->id, g->id, what);
    TEST_ASSERT_EQUAL_UINT8_MESSAGE(e->dlc, g->dlc, what);
    TEST_ASSERT_EQUAL_HEX8_ARRAY_MESSAGE(e->data, g->data, e->dlc, what);
}

/* Decode `f`, expecting rejection with `cause`: the output must keep its sentinel bytes and
 * exactly that counter must move by one. */
static void assert_rejected(const lm_can_frame *f, lm_can_reject cause, const char *what)
{
    static const lm_err expect[LM_CAN_REJECT_COUNT] = {LM_E_CAN_LENGTH, LM_E_CAN_UNKNOWN_ID,
                                                       LM_E_CAN_RANGE};
    lm_msg out;
    lm_msg sentinel;
    uint32_t before[LM_CAN_REJECT_COUNT];
    const uint32_t decoded_before = codec.decoded;

    memset(&out, 0xA5, sizeof out);
    memset(&sentinel, 0xA5, sizeof sentinel);
    memcpy(before, codec.rejected, sizeof before);
    TEST_ASSERT_EQUAL_INT_MESSAGE(expect[cause], lm_can_decode(&codec, f, &out), what);
    TEST_ASSERT_EQUAL_MEMORY_MESSAGE(&sentinel, &out, sizeof out, what);
    for (unsigned i = 0u; i < (unsigned)LM_CAN_REJECT_COUNT; i++) {
        TEST_ASSERT_EQUAL_UINT32_MESSAGE(before[i] + (i == (unsigned)cause ? 1u : 0u),
                                         codec.rejected[i], what);
    }
    TEST_ASSERT_EQUAL_UINT32_MESSAGE(decoded_before, codec.decoded, what);
}

/* The first vector frame of a kind (a valid payload to vary). */
static const can_vec_frame *vector_of_kind(lm_msg_kind kind)
{
    for (size_t i = 0u; i < CAN_VEC_FRAMES_COUNT; i++) {
        if (CAN_VEC_FRAMES[i].msg.kind == kind) {
            return &CAN_VEC_FRAMES[i];
        }
    }
    return NULL;
}

static lm_msg decode_ok(const lm_can_frame *f)
{
    lm_msg m;
    memset(&m, 0, sizeof m);
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_can_decode(&codec, f, &m));
    return m;
}

/* ---------------------------------------------------------------------------------------- */
/* Shared vectors */

static void test_vectors_cover_every_message_kind_and_every_rejection_cause(void)
{
    unsigned kinds[LM_MSG_KIND_COUNT] = {0};
    unsigned causes[LM_CAN_REJECT_COUNT] = {0};
    for (size_t i = 0u; i < CAN_VEC_FRAMES_COUNT; i++) {
        kinds[CAN_VEC_FRAMES[i].msg.kind]++;
    }
    for (size_t i = 0u; i < CAN_VEC_REJECTED_COUNT; i++) {
        causes[CAN_VEC_REJECTED[i].cause]++;
    }
    for (unsigned k = 0u; k < (unsigned)LM_MSG_KIND_COUNT; k++) {
        TEST_ASSERT_GREATER_OR_EQUAL_UINT_MESSAGE(4u, kinds[k], lm_can_msg_kind_name((lm_msg_kind)k));
    }
    for (unsigned c = 0u; c < (unsigned)LM_CAN_REJECT_COUNT; c++) {
        TEST_ASSERT_GREATER_OR_EQUAL_UINT_MESSAGE(5u, causes[c], lm_can_reject_name((lm_can_reject)c));
    }
}

static void test_every_vector_frame_decodes_to_its_listed_fields(void)
{
    for (size_t i = 0u; i < CAN_VEC_FRAMES_COUNT; i++) {
        const can_vec_frame *v = &CAN_VEC_FRAMES[i];
        lm_msg got;
        memset(&got, 0x5A, sizeof got);
        TEST_ASSERT_EQUAL_INT_MESSAGE(LM_OK, lm_can_decode(&codec, &v->frame, &got), v->name);
        assert_msg_equal(&v->msg, &got, v->name);
    }
    TEST_ASSERT_EQUAL_UINT32(CAN_VEC_FRAMES_COUNT, codec.decoded);
    TEST_ASSERT_EQUAL_UINT32(0u, total_rejected());
}

static void test_every_vector_frame_reencodes_to_the_same_bytes(void)
{
    for (size_t i = 0u; i < CAN_VEC_FRAMES_COUNT; i++) {
        const can_vec_frame *v = &CAN_VEC_FRAMES[i];
        const lm_msg m = decode_ok(&v->frame);
        lm_can_frame again;
        memset(&again, 0xFF, sizeof again);
        TEST_ASSERT_EQUAL_INT_MESSAGE(LM_OK, lm_can_encode(&m, &again), v->name);
        assert_frame_equal(&v->frame, &again, v->name);
    }
}

static void test_encoding_every_vector_message_gives_its_frame_with_zero_padding(void)
{
    static const uint8_t zeros[8] = {0};
    for (size_t i = 0u; i < CAN_VEC_FRAMES_COUNT; i++) {
        const can_vec_frame *v = &CAN_VEC_FRAMES[i];
        lm_can_frame f;
        memset(&f, 0xFF, sizeof f);
        TEST_ASSERT_EQUAL_INT_MESSAGE(LM_OK, lm_can_encode(&v->msg, &f), v->name);
        assert_frame_equal(&v->frame, &f, v->name);
        if (f.dlc < 8u) {
            TEST_ASSERT_EQUAL_HEX8_ARRAY_MESSAGE(zeros, &f.data[f.dlc], 8u - f.dlc, v->name);
        }
    }
}

static void test_every_rejected_vector_is_rejected_with_its_cause_leaving_output_untouched(void)
{
    for (size_t i = 0u; i < CAN_VEC_REJECTED_COUNT; i++) {
        assert_rejected(&CAN_VEC_REJECTED[i].frame, CAN_VEC_REJECTED[i].cause,
                        CAN_VEC_REJECTED[i].name);
    }
    TEST_ASSERT_EQUAL_UINT32(CAN_VEC_REJECTED_COUNT, total_rejected());
}

/* ---------------------------------------------------------------------------------------- */
/* Rejection causes, one by one, and their counters */

static void test_a_wrong_length_is_counted_under_length_only(void)
{
    const uint8_t d[8] = {0x02, 0x00};
    const lm_can_frame f = frame_of(0x201u, 3u, d);
    assert_rejected(&f, LM_CAN_REJECT_LENGTH, "ACT_CMD dlc 3");
    assert_rejected(&f, LM_CAN_REJECT_LENGTH, "ACT_CMD dlc 3 again");
    TEST_ASSERT_EQUAL_UINT32(2u, codec.rejected[LM_CAN_REJECT_LENGTH]);
    TEST_ASSERT_EQUAL_UINT32(0u, codec.rejected[LM_CAN_REJECT_UNKNOWN_ID]);
    TEST_ASSERT_EQUAL_UINT32(0u, codec.rejected[LM_CAN_REJECT_RANGE]);
}

static void test_an_unknown_id_is_counted_under_unknown_id_only(void)
{
    const lm_can_frame f = frame_of(0x300u, 8u, NULL);
    assert_rejected(&f, LM_CAN_REJECT_UNKNOWN_ID, "id 0x300");
    TEST_ASSERT_EQUAL_UINT32(1u, codec.rejected[LM_CAN_REJECT_UNKNOWN_ID]);
    TEST_ASSERT_EQUAL_UINT32(1u, total_rejected());
}

static void test_an_out_of_range_value_is_counted_under_range_only(void)
{
    const uint8_t d[2] = {0x03, 0x00}; /* hip state 3 */
    const lm_can_frame f = frame_of(0x201u, 2u, d);
    assert_rejected(&f, LM_CAN_REJECT_RANGE, "hip 3");
    TEST_ASSERT_EQUAL_UINT32(1u, codec.rejected[LM_CAN_REJECT_RANGE]);
    TEST_ASSERT_EQUAL_UINT32(1u, total_rejected());
}

static void test_an_unknown_id_wins_over_a_wrong_length(void)
{
    const lm_can_frame f = frame_of(0x209u, 1u, NULL);
    assert_rejected(&f, LM_CAN_REJECT_UNKNOWN_ID, "leg 9, dlc 1");
}

static void test_a_wrong_length_wins_over_a_bad_value(void)
{
    const uint8_t d[8] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
    const lm_can_frame f = frame_of(0x700u, 8u, d);
    assert_rejected(&f, LM_CAN_REJECT_LENGTH, "heartbeat dlc 8 with state 255");
}

static void test_an_accepted_frame_counts_as_decoded_and_leaves_rejections_at_zero(void)
{
    const uint8_t d[4] = {0x01, 0x00, 0x00, 0x00};
    const lm_can_frame f = frame_of(0x700u, 4u, d);
    (void)decode_ok(&f);
    (void)decode_ok(&f);
    TEST_ASSERT_EQUAL_UINT32(2u, codec.decoded);
    TEST_ASSERT_EQUAL_UINT32(0u, total_rejected());
}

static void test_counters_saturate_instead_of_wrapping(void)
{
    const lm_can_frame bad = frame_of(0x300u, 0u, NULL);
    const uint8_t d[4] = {0x01, 0x00, 0x00, 0x00};
    const lm_can_frame good = frame_of(0x700u, 4u, d);
    lm_msg m;
    codec.rejected[LM_CAN_REJECT_UNKNOWN_ID] = UINT32_MAX;
    codec.decoded = UINT32_MAX;
    TEST_ASSERT_EQUAL_INT(LM_E_CAN_UNKNOWN_ID, lm_can_decode(&codec, &bad, &m));
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_can_decode(&codec, &good, &m));
    TEST_ASSERT_EQUAL_UINT32(UINT32_MAX, codec.rejected[LM_CAN_REJECT_UNKNOWN_ID]);
    TEST_ASSERT_EQUAL_UINT32(UINT32_MAX, codec.decoded);
}

static void test_codec_init_zeroes_every_counter(void)
{
    codec.decoded = 7u;
    codec.rejected[LM_CAN_REJECT_LENGTH] = 1u;
    codec.rejected[LM_CAN_REJECT_UNKNOWN_ID] = 2u;
    codec.rejected[LM_CAN_REJECT_RANGE] = 3u;
    lm_can_codec_init(&codec);
    TEST_ASSERT_EQUAL_UINT32(0u, codec.decoded);
    TEST_ASSERT_EQUAL_UINT32(0u, total_rejected());
}

static void test_null_arguments_return_lm_e_null_call_the_assert_hook_and_count_nothing(void)
{
    const lm_can_frame f = frame_of(0x700u, 4u, NULL);
    lm_msg m;
    memset(&m, 0, sizeof m);
    m.kind = LM_MSG_HEARTBEAT;
    TEST_ASSERT_EQUAL_INT(LM_E_NULL, lm_can_decode(NULL, &f, &m));
    TEST_ASSERT_EQUAL_INT(LM_E_NULL, lm_can_decode(&codec, NULL, &m));
    TEST_ASSERT_EQUAL_INT(LM_E_NULL, lm_can_decode(&codec, &f, NULL));
    TEST_ASSERT_EQUAL_INT(LM_E_NULL, lm_can_encode(NULL, NULL));
    TEST_ASSERT_EQUAL_UINT(4u, hal_fake_assert_count());
    TEST_ASSERT_EQUAL_UINT32(0u, codec.decoded);
    TEST_ASSERT_EQUAL_UINT32(0u, total_rejected());
}

/* ---------------------------------------------------------------------------------------- */
/* Boundaries: ids, dlc 0..8 and beyond, int16, seq */

static void test_exactly_the_36_protocol_ids_are_known_among_all_2048(void)
{
    unsigned known = 0u;
    for (unsigned id = 0u; id <= LM_CAN_ID_MAX; id++) {
        const lm_can_frame f = frame_of((uint16_t)id, 0u, NULL);
        lm_msg m;
        const lm_err e = lm_can_decode(&codec, &f, &m);
        bool expected = false;
        for (unsigned k = 0u; k < (unsigned)LM_MSG_KIND_COUNT; k++) {
            for (unsigned n = 0u; n <= LM_CAN_NODE_LEG_MAX; n++) {
                const uint16_t mid = lm_can_msg_id((lm_msg_kind)k, (uint8_t)n);
                if (mid != 0u && mid == id) { /* 0 = "no such message" */
                    expected = true;
                }
            }
        }
        /* dlc 0 is wrong for every message, so a known id is rejected for its length. */
        TEST_ASSERT_EQUAL_INT(expected ? LM_E_CAN_LENGTH : LM_E_CAN_UNKNOWN_ID, e);
        known += expected ? 1u : 0u;
    }
    TEST_ASSERT_EQUAL_UINT(36u, known);
    TEST_ASSERT_EQUAL_UINT32(36u, codec.rejected[LM_CAN_REJECT_LENGTH]);
    TEST_ASSERT_EQUAL_UINT32(2048u - 36u, codec.rejected[LM_CAN_REJECT_UNKNOWN_ID]);
}

static void test_id_0x7ff_and_ids_beyond_11_bits_are_unknown(void)
{
    const uint16_t ids[] = {0x7FFu, 0x800u, 0x880u, 0x981u, 0xFFFFu};
    for (size_t i = 0u; i < sizeof ids / sizeof ids[0]; i++) {
        const lm_can_frame f = frame_of(ids[i], 8u, NULL);
        assert_rejected(&f, LM_CAN_REJECT_UNKNOWN_ID, "id at or beyond 0x7FF");
    }
}

static void test_for_every_protocol_id_only_its_own_dlc_among_0_to_8_is_accepted(void)
{
    for (unsigned k = 0u; k < (unsigned)LM_MSG_KIND_COUNT; k++) {
        const can_vec_frame *v = vector_of_kind((lm_msg_kind)k);
        TEST_ASSERT_NOT_NULL(v);
        for (unsigned n = 0u; n <= LM_CAN_NODE_LEG_MAX; n++) {
            const uint16_t id = lm_can_msg_id((lm_msg_kind)k, (uint8_t)n);
            if (id == 0u) {
                continue;
            }
            for (unsigned dlc = 0u; dlc <= 8u; dlc++) {
                const lm_can_frame f = frame_of(id, (uint8_t)dlc, v->frame.data);
                if (dlc == v->frame.dlc) {
                    const lm_msg m = decode_ok(&f);
                    TEST_ASSERT_EQUAL_INT(k, m.kind);
                    TEST_ASSERT_EQUAL_UINT8(n, m.node);
                } else {
                    assert_rejected(&f, LM_CAN_REJECT_LENGTH, "wrong dlc");
                }
            }
        }
    }
    TEST_ASSERT_EQUAL_UINT32(36u, codec.decoded);
    TEST_ASSERT_EQUAL_UINT32(36u * 8u, codec.rejected[LM_CAN_REJECT_LENGTH]);
}

static void test_a_dlc_above_8_is_a_wrong_length(void)
{
    for (unsigned dlc = 9u; dlc <= 15u; dlc++) {
        const lm_can_frame f = frame_of(0x181u, (uint8_t)dlc, NULL);
        assert_rejected(&f, LM_CAN_REJECT_LENGTH, "dlc 9..15");
    }
    {
        const lm_can_frame f = frame_of(0x181u, 255u, NULL);
        assert_rejected(&f, LM_CAN_REJECT_LENGTH, "dlc 255");
    }
}

static void test_int16_angle_extremes_survive_the_round_trip_in_twos_complement(void)
{
    static const int16_t values[] = {INT16_MIN, -32767, -256, -1, 0, 1, 255, 256, 32767};
    static const uint8_t lo[] = {0x00, 0x01, 0x00, 0xFF, 0x00, 0x01, 0xFF, 0x00, 0xFF};
    static const uint8_t hi[] = {0x80, 0x80, 0xFF, 0xFF, 0x00, 0x00, 0x00, 0x01, 0x7F};
    for (size_t i = 0u; i < sizeof values / sizeof values[0]; i++) {
        lm_msg m;
        lm_can_frame f;
        memset(&m, 0, sizeof m);
        m.kind = LM_MSG_LEG_FB;
        m.node = 2u;
        m.leg_fb.fb.hip_mrad = values[i];
        m.leg_fb.fb.knee_mrad = (int16_t)(-1 - values[i]); /* bitwise complement */
        TEST_ASSERT_EQUAL_INT(LM_OK, lm_can_encode(&m, &f));
        TEST_ASSERT_EQUAL_HEX8(lo[i], f.data[2]);
        TEST_ASSERT_EQUAL_HEX8(hi[i], f.data[3]);
        TEST_ASSERT_EQUAL_HEX8((uint8_t)~lo[i], f.data[4]);
        TEST_ASSERT_EQUAL_HEX8((uint8_t)~hi[i], f.data[5]);
        {
            const lm_msg back = decode_ok(&f);
            TEST_ASSERT_EQUAL_INT16(values[i], back.leg_fb.fb.hip_mrad);
            TEST_ASSERT_EQUAL_INT16((int16_t)(-1 - values[i]), back.leg_fb.fb.knee_mrad);
        }
    }
}

static void test_every_seq_value_0_to_255_round_trips_in_every_message_that_has_one(void)
{
    static const lm_msg_kind kinds[] = {LM_MSG_FAULT, LM_MSG_CTRL_STATUS, LM_MSG_LEG_FB,
                                        LM_MSG_ACT_CMD, LM_MSG_HEARTBEAT};
    static const uint8_t seq_byte[] = {7u, 7u, 6u, 1u, 1u};
    for (size_t k = 0u; k < sizeof kinds / sizeof kinds[0]; k++) {
        const can_vec_frame *v = vector_of_kind(kinds[k]);
        TEST_ASSERT_NOT_NULL(v);
        for (unsigned s = 0u; s <= 255u; s++) {
            lm_can_frame f = v->frame;
            lm_can_frame again;
            f.data[seq_byte[k]] = (uint8_t)s;
            {
                const lm_msg m = decode_ok(&f);
                uint8_t got = 0u;
                switch (m.kind) {
                case LM_MSG_FAULT:
                    got = m.fault.seq;
                    break;
                case LM_MSG_CTRL_STATUS:
                    got = m.ctrl_status.seq;
                    break;
                case LM_MSG_LEG_FB:
                    got = m.leg_fb.seq;
                    break;
                case LM_MSG_ACT_CMD:
                    got = m.act_cmd.seq;
                    break;
                case LM_MSG_HEARTBEAT:
                    got = m.heartbeat.seq;
                    break;
                case LM_MSG_CTRL_CMD:
                case LM_MSG_KIND_COUNT:
                    TEST_FAIL();
                    break;
                }
                TEST_ASSERT_EQUAL_UINT8(s, got);
                TEST_ASSERT_EQUAL_INT(LM_OK, lm_can_encode(&m, &again));
                assert_frame_equal(&f, &again, "seq round trip");
            }
        }
    }
}

static void test_the_wrap_from_seq_255_to_0_and_cycle_count_65535_to_0_is_carried(void)
{
    lm_msg m;
    lm_can_frame f;
    memset(&m, 0, sizeof m);
    m.kind = LM_MSG_CTRL_STATUS;
    m.ctrl_status.state = LM_CAN_CTRL_RUNNING;
    m.ctrl_status.seq = 255u;
    m.ctrl_status.cycle_count = 65535u;
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_can_encode(&m, &f));
    TEST_ASSERT_EQUAL_HEX8(0xFF, f.data[5]);
    TEST_ASSERT_EQUAL_HEX8(0xFF, f.data[6]);
    TEST_ASSERT_EQUAL_HEX8(0xFF, f.data[7]);
    m.ctrl_status.seq = (uint8_t)(m.ctrl_status.seq + 1u);
    m.ctrl_status.cycle_count = (uint16_t)(m.ctrl_status.cycle_count + 1u);
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_can_encode(&m, &f));
    TEST_ASSERT_EQUAL_HEX8(0x00, f.data[5]);
    TEST_ASSERT_EQUAL_HEX8(0x00, f.data[6]);
    TEST_ASSERT_EQUAL_HEX8(0x00, f.data[7]);
    TEST_ASSERT_EQUAL_UINT8(0u, decode_ok(&f).ctrl_status.seq);
}

/* ---------------------------------------------------------------------------------------- */
/* Exhaustive byte sweeps against the layout in docs/can_protocol.md */

static void test_every_act_cmd_byte0_is_accepted_iff_both_joints_are_0_to_2_and_bits_4_to_7_clear(void)
{
    for (unsigned b = 0u; b <= 255u; b++) {
        const uint8_t d[2] = {(uint8_t)b, 0x33};
        const lm_can_frame f = frame_of(0x203u, 2u, d);
        const unsigned hip = b & 3u;
        const unsigned knee = (b >> 2) & 3u;
        if (hip <= 2u && knee <= 2u && (b >> 4) == 0u) {
            const lm_msg m = decode_ok(&f);
            TEST_ASSERT_EQUAL_UINT8(3u, m.node);
            TEST_ASSERT_EQUAL_INT(hip, m.act_cmd.cmd.hip);
            TEST_ASSERT_EQUAL_INT(knee, m.act_cmd.cmd.knee);
            TEST_ASSERT_EQUAL_UINT8(0x33u, m.act_cmd.seq);
        } else {
            assert_rejected(&f, LM_CAN_REJECT_RANGE, "ACT_CMD byte 0");
        }
    }
    /* 3 x 3 joint combinations are valid, the other 247 byte values are not. */
    TEST_ASSERT_EQUAL_UINT32(9u, codec.decoded);
    TEST_ASSERT_EQUAL_UINT32(247u, codec.rejected[LM_CAN_REJECT_RANGE]);
}

static void test_every_leg_fb_byte0_maps_bits_0_to_5_and_rejects_bits_6_7(void)
{
    for (unsigned b = 0u; b <= 255u; b++) {
        const uint8_t d[8] = {(uint8_t)b, 0x02, 0x10, 0x00, 0x20, 0x00, 0x05, 0x00};
        const lm_can_frame f = frame_of(0x184u, 8u, d);
        if ((b & 0xC0u) == 0u) {
            const lm_msg m = decode_ok(&f);
            TEST_ASSERT_EQUAL(((b >> 0) & 1u) != 0u, m.leg_fb.fb.h1);
            TEST_ASSERT_EQUAL(((b >> 1) & 1u) != 0u, m.leg_fb.fb.h2);
            TEST_ASSERT_EQUAL(((b >> 2) & 1u) != 0u, m.leg_fb.fb.h3);
            TEST_ASSERT_EQUAL(((b >> 3) & 1u) != 0u, m.leg_fb.fb.knee_raised);
            TEST_ASSERT_EQUAL(((b >> 4) & 1u) != 0u, m.leg_fb.fb.knee_lowered);
            TEST_ASSERT_EQUAL(((b >> 5) & 1u) != 0u, m.leg_fb.fb.contact);
            TEST_ASSERT_EQUAL_INT16(16, m.leg_fb.fb.hip_mrad);
            TEST_ASSERT_EQUAL_INT16(32, m.leg_fb.fb.knee_mrad);
        } else {
            assert_rejected(&f, LM_CAN_REJECT_RANGE, "LEG_FB byte 0 bit 6/7");
        }
    }
    TEST_ASSERT_EQUAL_UINT32(64u, codec.decoded);
    TEST_ASSERT_EQUAL_UINT32(192u, codec.rejected[LM_CAN_REJECT_RANGE]);
}

static void test_every_leg_fb_byte1_accepts_joint_states_0_to_2_and_holding_only(void)
{
    for (unsigned b = 0u; b <= 255u; b++) {
        const uint8_t d[8] = {0x33, (uint8_t)b, 0, 0, 0, 0, 0, 0};
        const lm_can_frame f = frame_of(0x181u, 8u, d);
        const unsigned hip = b & 3u;
        const unsigned knee = (b >> 2) & 3u;
        if (hip <= 2u && knee <= 2u && (b & 0xE0u) == 0u) {
            const lm_msg m = decode_ok(&f);
            TEST_ASSERT_EQUAL_INT(hip, m.leg_fb.hip_state);
            TEST_ASSERT_EQUAL_INT(knee, m.leg_fb.knee_state);
            TEST_ASSERT_EQUAL((b & 0x10u) != 0u, m.leg_fb.holding);
        } else {
            assert_rejected(&f, LM_CAN_REJECT_RANGE, "LEG_FB byte 1");
        }
    }
    /* 3 x 3 joint states x 2 holding values. */
    TEST_ASSERT_EQUAL_UINT32(18u, codec.decoded);
}

static void test_every_ctrl_cmd_command_byte_is_accepted_iff_it_is_1_to_5(void)
{
    for (unsigned b = 0u; b <= 255u; b++) {
        const uint8_t d[8] = {(uint8_t)b, 0x00, 0x00, 0x10, 0x00, 0, 0, 0}; /* cycle 16 ms */
        const lm_can_frame f = frame_of(0x010u, 8u, d);
        if (b >= 1u && b <= 5u) {
            TEST_ASSERT_EQUAL_INT(b, decode_ok(&f).ctrl_cmd.command);
        } else {
            assert_rejected(&f, LM_CAN_REJECT_RANGE, "command byte");
        }
    }
}

static void test_cycle_time_0_means_keep_in_select_but_is_refused_in_set_cycle(void)
{
    const uint8_t select[8] = {0x04, 0x00, 0x01, 0x00, 0x00, 0, 0, 0};
    const uint8_t set0[8] = {0x05, 0x00, 0x00, 0x00, 0x00, 0, 0, 0};
    const uint8_t set1[8] = {0x05, 0x00, 0x00, 0x01, 0x00, 0, 0, 0};
    const lm_can_frame f_select = frame_of(0x010u, 8u, select);
    const lm_can_frame f_set0 = frame_of(0x010u, 8u, set0);
    const lm_can_frame f_set1 = frame_of(0x010u, 8u, set1);
    TEST_ASSERT_EQUAL_UINT16(0u, decode_ok(&f_select).ctrl_cmd.cycle_time_ms);
    assert_rejected(&f_set0, LM_CAN_REJECT_RANGE, "SET_CYCLE 0");
    TEST_ASSERT_EQUAL_UINT16(1u, decode_ok(&f_set1).ctrl_cmd.cycle_time_ms);
}

static void test_fault_masks_accept_exactly_the_bits_of_codes_1_to_15(void)
{
    for (unsigned bitno = 0u; bitno < 16u; bitno++) {
        const uint16_t mask = (uint16_t)(1u << bitno);
        const uint8_t hb[4] = {0x03, 0x00, (uint8_t)(mask & 0xFFu), (uint8_t)(mask >> 8)};
        const uint8_t fa[8] = {0x02, 0x01, 0x00, 0x00, hb[2], hb[3], 0x03, 0x00};
        const lm_can_frame f_hb = frame_of(0x705u, 4u, hb);
        const lm_can_frame f_fa = frame_of(0x085u, 8u, fa);
        if (bitno >= 1u && bitno <= 15u) {
            TEST_ASSERT_EQUAL_HEX16(mask, decode_ok(&f_hb).heartbeat.active);
            TEST_ASSERT_EQUAL_HEX16(mask, decode_ok(&f_fa).fault.active);
        } else {
            assert_rejected(&f_hb, LM_CAN_REJECT_RANGE, "heartbeat mask bit");
            assert_rejected(&f_fa, LM_CAN_REJECT_RANGE, "fault mask bit");
        }
    }
    TEST_ASSERT_EQUAL_HEX16(0xFFFEu, LM_CAN_FAULT_MASK_VALID);
}

static void test_fault_leg_accepts_0_to_8_and_node_state_0_to_3(void)
{
    for (unsigned leg = 0u; leg <= 255u; leg++) {
        const uint8_t d[8] = {0x09, (uint8_t)leg, 0, 0, 0x00, 0x02, 0x01, 0x00};
        const lm_can_frame f = frame_of(0x080u, 8u, d);
        if (leg <= 8u) {
            TEST_ASSERT_EQUAL_UINT8(leg, decode_ok(&f).fault.leg);
        } else {
            assert_rejected(&f, LM_CAN_REJECT_RANGE, "fault leg");
        }
    }
    for (unsigned st = 0u; st <= 255u; st++) {
        const uint8_t d[8] = {0x09, 0x01, 0, 0, 0x00, 0x02, (uint8_t)st, 0x00};
        const lm_can_frame f = frame_of(0x080u, 8u, d);
        if (st <= 3u) {
            TEST_ASSERT_EQUAL_INT(st, decode_ok(&f).fault.node_state);
        } else {
            assert_rejected(&f, LM_CAN_REJECT_RANGE, "fault node state");
        }
    }
}

/* ---------------------------------------------------------------------------------------- */
/* Encoding validates its input */

static void assert_encode_refused(const lm_msg *m, lm_err expected, const char *what)
{
    lm_can_frame f;
    lm_can_frame sentinel;
    memset(&f, 0xC3, sizeof f);
    memset(&sentinel, 0xC3, sizeof sentinel);
    TEST_ASSERT_EQUAL_INT_MESSAGE(expected, lm_can_encode(m, &f), what);
    TEST_ASSERT_EQUAL_MEMORY_MESSAGE(&sentinel, &f, sizeof f, what);
}

static lm_msg valid_msg(lm_msg_kind kind)
{
    const can_vec_frame *v = vector_of_kind(kind);
    TEST_ASSERT_NOT_NULL(v);
    return v->msg;
}

static void test_encode_refuses_an_unknown_kind(void)
{
    lm_msg m = valid_msg(LM_MSG_HEARTBEAT);
    m.kind = LM_MSG_KIND_COUNT;
    assert_encode_refused(&m, LM_E_CAN_UNKNOWN_ID, "kind count");
    m.kind = (lm_msg_kind)99;
    assert_encode_refused(&m, LM_E_CAN_UNKNOWN_ID, "kind 99");
}

static void test_encode_refuses_a_node_the_message_does_not_have(void)
{
    lm_msg m = valid_msg(LM_MSG_LEG_FB);
    m.node = 0u;
    assert_encode_refused(&m, LM_E_CAN_RANGE, "LEG_FB node 0");
    m.node = 9u;
    assert_encode_refused(&m, LM_E_CAN_RANGE, "LEG_FB node 9");
    m = valid_msg(LM_MSG_ACT_CMD);
    m.node = 0u;
    assert_encode_refused(&m, LM_E_CAN_RANGE, "ACT_CMD node 0");
    m = valid_msg(LM_MSG_FAULT);
    m.node = 9u;
    assert_encode_refused(&m, LM_E_CAN_RANGE, "FAULT node 9");
    m = valid_msg(LM_MSG_HEARTBEAT);
    m.node = 255u;
    assert_encode_refused(&m, LM_E_CAN_RANGE, "HEARTBEAT node 255");
    m = valid_msg(LM_MSG_CTRL_CMD);
    m.node = 1u;
    assert_encode_refused(&m, LM_E_CAN_RANGE, "CTRL_CMD node 1");
    m = valid_msg(LM_MSG_CTRL_STATUS);
    m.node = 1u;
    assert_encode_refused(&m, LM_E_CAN_RANGE, "CTRL_STATUS node 1");
}

static void test_encode_refuses_every_out_of_range_field(void)
{
    lm_msg m;
    m = valid_msg(LM_MSG_ACT_CMD);
    m.act_cmd.cmd.hip = (lm_joint_cmd)3;
    assert_encode_refused(&m, LM_E_CAN_RANGE, "ACT_CMD hip 3");
    m = valid_msg(LM_MSG_ACT_CMD);
    m.act_cmd.cmd.knee = (lm_joint_cmd)4;
    assert_encode_refused(&m, LM_E_CAN_RANGE, "ACT_CMD knee 4");
    m = valid_msg(LM_MSG_LEG_FB);
    m.leg_fb.hip_state = (lm_joint_cmd)3;
    assert_encode_refused(&m, LM_E_CAN_RANGE, "LEG_FB hip state 3");
    m = valid_msg(LM_MSG_LEG_FB);
    m.leg_fb.knee_state = (lm_joint_cmd)3;
    assert_encode_refused(&m, LM_E_CAN_RANGE, "LEG_FB knee state 3");
    m = valid_msg(LM_MSG_CTRL_CMD);
    m.ctrl_cmd.command = (lm_can_command)0;
    assert_encode_refused(&m, LM_E_CAN_RANGE, "command 0");
    m.ctrl_cmd.command = (lm_can_command)6;
    assert_encode_refused(&m, LM_E_CAN_RANGE, "command 6");
    m = valid_msg(LM_MSG_CTRL_CMD);
    m.ctrl_cmd.controller = (lm_ctrl_kind)4;
    assert_encode_refused(&m, LM_E_CAN_RANGE, "controller 4");
    m.ctrl_cmd.controller = LM_CTRL_SYNC;
    m.ctrl_cmd.command = LM_CAN_CMD_SET_CYCLE;
    m.ctrl_cmd.cycle_time_ms = 0u;
    assert_encode_refused(&m, LM_E_CAN_RANGE, "SET_CYCLE 0");
    m = valid_msg(LM_MSG_FAULT);
    m.fault.code = LM_FAULT_NONE;
    assert_encode_refused(&m, LM_E_CAN_RANGE, "fault code NONE");
    m.fault.code = LM_FAULT_COUNT;
    assert_encode_refused(&m, LM_E_CAN_RANGE, "fault code COUNT");
    m = valid_msg(LM_MSG_FAULT);
    m.fault.leg = 9u;
    assert_encode_refused(&m, LM_E_CAN_RANGE, "fault leg 9");
    m = valid_msg(LM_MSG_FAULT);
    m.fault.active = 0x0001u;
    assert_encode_refused(&m, LM_E_CAN_RANGE, "fault active bit 0");
    m = valid_msg(LM_MSG_FAULT);
    m.fault.node_state = (lm_can_node_state)4;
    assert_encode_refused(&m, LM_E_CAN_RANGE, "fault node state 4");
    m = valid_msg(LM_MSG_CTRL_STATUS);
    m.ctrl_status.state = (lm_can_ctrl_state)3;
    assert_encode_refused(&m, LM_E_CAN_RANGE, "status state 3");
    m = valid_msg(LM_MSG_CTRL_STATUS);
    m.ctrl_status.controller = (lm_ctrl_kind)4;
    assert_encode_refused(&m, LM_E_CAN_RANGE, "status controller 4");
    m = valid_msg(LM_MSG_HEARTBEAT);
    m.heartbeat.state = (lm_can_node_state)4;
    assert_encode_refused(&m, LM_E_CAN_RANGE, "heartbeat state 4");
    m = valid_msg(LM_MSG_HEARTBEAT);
    m.heartbeat.active = 0x0001u;
    assert_encode_refused(&m, LM_E_CAN_RANGE, "heartbeat active bit 0");
}

static void test_a_typical_act_cmd_encodes_to_the_documented_bytes(void)
{
    /* docs/can_protocol.md: leg 3 starting transfer, hip forward, knee forward, seq 9 ->
     * 203#0509 */
    lm_msg m;
    lm_can_frame f;
    memset(&m, 0, sizeof m);
    m.kind = LM_MSG_ACT_CMD;
    m.node = 3u;
    m.act_cmd.cmd.hip = LM_JOINT_FORWARD;
    m.act_cmd.cmd.knee = LM_JOINT_FORWARD;
    m.act_cmd.seq = 9u;
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_can_encode(&m, &f));
    TEST_ASSERT_EQUAL_HEX16(0x203u, f.id);
    TEST_ASSERT_EQUAL_UINT8(2u, f.dlc);
    TEST_ASSERT_EQUAL_HEX8(0x05, f.data[0]);
    TEST_ASSERT_EQUAL_HEX8(0x09, f.data[1]);
}

/* ---------------------------------------------------------------------------------------- */
/* Id, dlc and name tables */

static void test_message_ids_follow_the_frame_table(void)
{
    TEST_ASSERT_EQUAL_HEX16(0x010u, lm_can_msg_id(LM_MSG_CTRL_CMD, 0u));
    TEST_ASSERT_EQUAL_HEX16(0x080u, lm_can_msg_id(LM_MSG_FAULT, 0u));
    TEST_ASSERT_EQUAL_HEX16(0x088u, lm_can_msg_id(LM_MSG_FAULT, 8u));
    TEST_ASSERT_EQUAL_HEX16(0x180u, lm_can_msg_id(LM_MSG_CTRL_STATUS, 0u));
    TEST_ASSERT_EQUAL_HEX16(0x181u, lm_can_msg_id(LM_MSG_LEG_FB, 1u));
    TEST_ASSERT_EQUAL_HEX16(0x188u, lm_can_msg_id(LM_MSG_LEG_FB, 8u));
    TEST_ASSERT_EQUAL_HEX16(0x201u, lm_can_msg_id(LM_MSG_ACT_CMD, 1u));
    TEST_ASSERT_EQUAL_HEX16(0x208u, lm_can_msg_id(LM_MSG_ACT_CMD, 8u));
    TEST_ASSERT_EQUAL_HEX16(0x700u, lm_can_msg_id(LM_MSG_HEARTBEAT, 0u));
    TEST_ASSERT_EQUAL_HEX16(0x708u, lm_can_msg_id(LM_MSG_HEARTBEAT, 8u));
    TEST_ASSERT_EQUAL_HEX16(0u, lm_can_msg_id(LM_MSG_LEG_FB, 0u));
    TEST_ASSERT_EQUAL_HEX16(0u, lm_can_msg_id(LM_MSG_ACT_CMD, 9u));
    TEST_ASSERT_EQUAL_HEX16(0u, lm_can_msg_id(LM_MSG_CTRL_CMD, 1u));
    TEST_ASSERT_EQUAL_HEX16(0u, lm_can_msg_id(LM_MSG_CTRL_STATUS, 2u));
    TEST_ASSERT_EQUAL_HEX16(0u, lm_can_msg_id(LM_MSG_FAULT, 9u));
    TEST_ASSERT_EQUAL_HEX16(0u, lm_can_msg_id(LM_MSG_KIND_COUNT, 0u));
}

static void test_message_dlcs_and_names_follow_the_frame_table(void)
{
    TEST_ASSERT_EQUAL_UINT8(8u, lm_can_msg_dlc(LM_MSG_CTRL_CMD));
    TEST_ASSERT_EQUAL_UINT8(8u, lm_can_msg_dlc(LM_MSG_FAULT));
    TEST_ASSERT_EQUAL_UINT8(8u, lm_can_msg_dlc(LM_MSG_CTRL_STATUS));
    TEST_ASSERT_EQUAL_UINT8(8u, lm_can_msg_dlc(LM_MSG_LEG_FB));
    TEST_ASSERT_EQUAL_UINT8(2u, lm_can_msg_dlc(LM_MSG_ACT_CMD));
    TEST_ASSERT_EQUAL_UINT8(4u, lm_can_msg_dlc(LM_MSG_HEARTBEAT));
    TEST_ASSERT_EQUAL_UINT8(0u, lm_can_msg_dlc(LM_MSG_KIND_COUNT));
    TEST_ASSERT_EQUAL_STRING("CTRL_CMD", lm_can_msg_kind_name(LM_MSG_CTRL_CMD));
    TEST_ASSERT_EQUAL_STRING("FAULT", lm_can_msg_kind_name(LM_MSG_FAULT));
    TEST_ASSERT_EQUAL_STRING("CTRL_STATUS", lm_can_msg_kind_name(LM_MSG_CTRL_STATUS));
    TEST_ASSERT_EQUAL_STRING("LEG_FB", lm_can_msg_kind_name(LM_MSG_LEG_FB));
    TEST_ASSERT_EQUAL_STRING("ACT_CMD", lm_can_msg_kind_name(LM_MSG_ACT_CMD));
    TEST_ASSERT_EQUAL_STRING("HEARTBEAT", lm_can_msg_kind_name(LM_MSG_HEARTBEAT));
    TEST_ASSERT_EQUAL_STRING("?", lm_can_msg_kind_name(LM_MSG_KIND_COUNT));
    TEST_ASSERT_EQUAL_STRING("length", lm_can_reject_name(LM_CAN_REJECT_LENGTH));
    TEST_ASSERT_EQUAL_STRING("unknown_id", lm_can_reject_name(LM_CAN_REJECT_UNKNOWN_ID));
    TEST_ASSERT_EQUAL_STRING("range", lm_can_reject_name(LM_CAN_REJECT_RANGE));
    TEST_ASSERT_EQUAL_STRING("?", lm_can_reject_name(LM_CAN_REJECT_COUNT));
}

static void test_worst_case_frame_bits_are_55_at_dlc_0_and_135_at_dlc_8(void)
{
    /* 47 + 8 s + floor((34 + 8 s - 1) / 4), worked by hand. */
    static const unsigned expected[9] = {55u, 65u, 75u, 85u, 95u, 105u, 115u, 125u, 135u};
    for (unsigned dlc = 0u; dlc <= 8u; dlc++) {
        TEST_ASSERT_EQUAL_UINT(expected[dlc], LM_CAN_FRAME_BITS_WORST(dlc));
    }
    TEST_ASSERT_EQUAL_UINT(135u, LM_CAN_FRAME_BITS_WORST(LM_CAN_DLC_LEG_FB));
    TEST_ASSERT_EQUAL_UINT(75u, LM_CAN_FRAME_BITS_WORST(LM_CAN_DLC_ACT_CMD));
    TEST_ASSERT_EQUAL_UINT(95u, LM_CAN_FRAME_BITS_WORST(LM_CAN_DLC_HEARTBEAT));
}

/* LEG_FB bytes 0-1 by hand from docs/can_protocol.md: byte 0 bit 0 h1, bit 1 h2, bit 2 h3,
 * bit 3 knee_raised, bit 4 knee_lowered, bit 5 contact; byte 1 bits 0-1 hip, bits 2-3 knee,
 * bit 4 holding. */
static void test_leg_fb_binary_fields_are_bytes_0_and_1_of_the_frame(void)
{
    lm_msg m;
    memset(&m, 0, sizeof m);
    m.kind = LM_MSG_LEG_FB;
    m.node = 3;
    TEST_ASSERT_EQUAL_HEX16(0x0000, lm_can_leg_fb_binary(&m.leg_fb));
    m.leg_fb.fb.h1 = true;
    m.leg_fb.fb.h2 = true;
    m.leg_fb.fb.contact = true;           /* byte 0 = 0x01 | 0x02 | 0x20 = 0x23 */
    m.leg_fb.hip_state = LM_JOINT_REARWARD;
    m.leg_fb.knee_state = LM_JOINT_FORWARD;
    m.leg_fb.holding = true;              /* byte 1 = 2 | 1 << 2 | 0x10 = 0x16 */
    m.leg_fb.fb.hip_mrad = -300;          /* not binary: no effect */
    m.leg_fb.seq = 77;
    TEST_ASSERT_EQUAL_HEX16(0x1623, lm_can_leg_fb_binary(&m.leg_fb));
    lm_can_frame f;
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_can_encode(&m, &f));
    TEST_ASSERT_EQUAL_HEX8(0x23, f.data[0]);
    TEST_ASSERT_EQUAL_HEX8(0x16, f.data[1]);
    m.leg_fb.fb.h1 = false;
    m.leg_fb.fb.h2 = false;
    m.leg_fb.fb.h3 = true;
    m.leg_fb.fb.knee_raised = true;
    m.leg_fb.fb.knee_lowered = true;
    m.leg_fb.fb.contact = false;          /* byte 0 = 0x04 | 0x08 | 0x10 = 0x1C */
    m.leg_fb.hip_state = LM_JOINT_LOCKED;
    m.leg_fb.knee_state = LM_JOINT_REARWARD;
    m.leg_fb.holding = false;             /* byte 1 = 2 << 2 = 0x08 */
    TEST_ASSERT_EQUAL_HEX16(0x081C, lm_can_leg_fb_binary(&m.leg_fb));
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_can_encode(&m, &f));
    TEST_ASSERT_EQUAL_HEX8(0x1C, f.data[0]);
    TEST_ASSERT_EQUAL_HEX8(0x08, f.data[1]);
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_vectors_cover_every_message_kind_and_every_rejection_cause);
    RUN_TEST(test_every_vector_frame_decodes_to_its_listed_fields);
    RUN_TEST(test_every_vector_frame_reencodes_to_the_same_bytes);
    RUN_TEST(test_encoding_every_vector_message_gives_its_frame_with_zero_padding);
    RUN_TEST(test_every_rejected_vector_is_rejected_with_its_cause_leaving_output_untouched);
    RUN_TEST(test_a_wrong_length_is_counted_under_length_only);
    RUN_TEST(test_an_unknown_id_is_counted_under_unknown_id_only);
    RUN_TEST(test_an_out_of_range_value_is_counted_under_range_only);
    RUN_TEST(test_an_unknown_id_wins_over_a_wrong_length);
    RUN_TEST(test_a_wrong_length_wins_over_a_bad_value);
    RUN_TEST(test_an_accepted_frame_counts_as_decoded_and_leaves_rejections_at_zero);
    RUN_TEST(test_counters_saturate_instead_of_wrapping);
    RUN_TEST(test_codec_init_zeroes_every_counter);
    RUN_TEST(test_null_arguments_return_lm_e_null_call_the_assert_hook_and_count_nothing);
    RUN_TEST(test_exactly_the_36_protocol_ids_are_known_among_all_2048);
    RUN_TEST(test_id_0x7ff_and_ids_beyond_11_bits_are_unknown);
    RUN_TEST(test_for_every_protocol_id_only_its_own_dlc_among_0_to_8_is_accepted);
    RUN_TEST(test_a_dlc_above_8_is_a_wrong_length);
    RUN_TEST(test_int16_angle_extremes_survive_the_round_trip_in_twos_complement);
    RUN_TEST(test_every_seq_value_0_to_255_round_trips_in_every_message_that_has_one);
    RUN_TEST(test_the_wrap_from_seq_255_to_0_and_cycle_count_65535_to_0_is_carried);
    RUN_TEST(test_every_act_cmd_byte0_is_accepted_iff_both_joints_are_0_to_2_and_bits_4_to_7_clear);
    RUN_TEST(test_every_leg_fb_byte0_maps_bits_0_to_5_and_rejects_bits_6_7);
    RUN_TEST(test_every_leg_fb_byte1_accepts_joint_states_0_to_2_and_holding_only);
    RUN_TEST(test_every_ctrl_cmd_command_byte_is_accepted_iff_it_is_1_to_5);
    RUN_TEST(test_cycle_time_0_means_keep_in_select_but_is_refused_in_set_cycle);
    RUN_TEST(test_fault_masks_accept_exactly_the_bits_of_codes_1_to_15);
    RUN_TEST(test_fault_leg_accepts_0_to_8_and_node_state_0_to_3);
    RUN_TEST(test_encode_refuses_an_unknown_kind);
    RUN_TEST(test_encode_refuses_a_node_the_message_does_not_have);
    RUN_TEST(test_encode_refuses_every_out_of_range_field);
    RUN_TEST(test_a_typical_act_cmd_encodes_to_the_documented_bytes);
    RUN_TEST(test_message_ids_follow_the_frame_table);
    RUN_TEST(test_message_dlcs_and_names_follow_the_frame_table);
    RUN_TEST(test_worst_case_frame_bits_are_55_at_dlc_0_and_135_at_dlc_8);
    RUN_TEST(test_leg_fb_binary_fields_are_bytes_0_and_1_of_the_frame);
    return UNITY_END();
}

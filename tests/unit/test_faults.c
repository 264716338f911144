/* Unity tests of faults.c: the fault names (every code has its own name, and the names are
 * the DBC value table's, tools/locomata/data/locomata.dbc, VAL_ ... code, in lower case), the
 * FAULT detail of a duration, and the fault report ring. */
#include <stdint.h>
#include <string.h>

#include "hal_fake.h"
#include "locomata/faults.h"
#include "unity.h"

void setUp(void)
{
    hal_fake_reset();
}

void tearDown(void)
{
}

static void test_fault_names_match_the_dbc_value_table(void)
{
    TEST_ASSERT_EQUAL_STRING("none", lm_fault_name(LM_FAULT_NONE));
    TEST_ASSERT_EQUAL_STRING("stop_commanded", lm_fault_name(LM_FAULT_STOP_COMMANDED));
    TEST_ASSERT_EQUAL_STRING("feedback_timeout", lm_fault_name(LM_FAULT_FEEDBACK_TIMEOUT));
    TEST_ASSERT_EQUAL_STRING("heartbeat_timeout", lm_fault_name(LM_FAULT_HEARTBEAT_TIMEOUT));
    TEST_ASSERT_EQUAL_STRING("h3_without_h2", lm_fault_name(LM_FAULT_H3_WITHOUT_H2));
    TEST_ASSERT_EQUAL_STRING("hbits_backwards", lm_fault_name(LM_FAULT_HBITS_BACKWARDS));
    TEST_ASSERT_EQUAL_STRING("transfer_timeout", lm_fault_name(LM_FAULT_TRANSFER_TIMEOUT));
    TEST_ASSERT_EQUAL_STRING("transfer_too_short", lm_fault_name(LM_FAULT_TRANSFER_TOO_SHORT));
    TEST_ASSERT_EQUAL_STRING("knee_timeout", lm_fault_name(LM_FAULT_KNEE_TIMEOUT));
    TEST_ASSERT_EQUAL_STRING("sequence", lm_fault_name(LM_FAULT_SEQUENCE));
    TEST_ASSERT_EQUAL_STRING("bad_config", lm_fault_name(LM_FAULT_BAD_CONFIG));
    TEST_ASSERT_EQUAL_STRING("command_timeout", lm_fault_name(LM_FAULT_COMMAND_TIMEOUT));
    TEST_ASSERT_EQUAL_STRING("bus_tx", lm_fault_name(LM_FAULT_BUS_TX));
}

static void test_every_code_has_a_distinct_name_and_others_are_unknown(void)
{
    for (int i = 0; i < (int)LM_FAULT_COUNT; i++) {
        TEST_ASSERT_TRUE(strcmp("unknown", lm_fault_name((lm_fault_code)i)) != 0);
        for (int j = i + 1; j < (int)LM_FAULT_COUNT; j++) {
            TEST_ASSERT_TRUE(strcmp(lm_fault_name((lm_fault_code)i), lm_fault_name((lm_fault_code)j)) != 0);
        }
    }
    TEST_ASSERT_EQUAL_STRING("unknown", lm_fault_name(LM_FAULT_COUNT));
    TEST_ASSERT_EQUAL_STRING("unknown", lm_fault_name((lm_fault_code)200));
}

/* ---- lm_fault_detail_ms ------------------------------------------------------------------ */

static void test_a_duration_becomes_whole_milliseconds_truncated(void)
{
    TEST_ASSERT_EQUAL_UINT16(0u, lm_fault_detail_ms(0u));
    TEST_ASSERT_EQUAL_UINT16(0u, lm_fault_detail_ms(999u));
    TEST_ASSERT_EQUAL_UINT16(1u, lm_fault_detail_ms(1000u));
    TEST_ASSERT_EQUAL_UINT16(100u, lm_fault_detail_ms(100999u)); /* a 100 ms watchdog, late */
    TEST_ASSERT_EQUAL_UINT16(65535u, lm_fault_detail_ms(65535999u)); /* the largest exact */
}

static void test_a_duration_past_65535_ms_saturates(void)
{
    TEST_ASSERT_EQUAL_UINT16(65535u, lm_fault_detail_ms(65536000u));
    TEST_ASSERT_EQUAL_UINT16(65535u, lm_fault_detail_ms(UINT32_MAX)); /* 71.6 min */
}

/* ---- lm_faultring ------------------------------------------------------------------------ */

static lm_fault_report report(uint8_t code, uint8_t leg, uint16_t detail)
{
    lm_fault_report r = {.code = code, .leg = leg, .detail = detail};
    return r;
}

static void assert_report(uint8_t code, uint8_t leg, uint16_t detail, lm_fault_report r)
{
    TEST_ASSERT_EQUAL_UINT8(code, r.code);
    TEST_ASSERT_EQUAL_UINT8(leg, r.leg);
    TEST_ASSERT_EQUAL_UINT16(detail, r.detail);
}

static void test_a_new_ring_is_empty_and_peek_leaves_out_untouched(void)
{
    lm_faultring ring;
    lm_fault_report slot[3];
    lm_faultring_init(&ring, 3u);
    TEST_ASSERT_EQUAL_UINT8(0u, ring.count);
    TEST_ASSERT_EQUAL_UINT8(3u, ring.capacity);
    lm_fault_report out = report(99u, 9u, 999u);
    TEST_ASSERT_FALSE(lm_faultring_peek(&ring, slot, &out));
    assert_report(99u, 9u, 999u, out);
    lm_faultring_pop(&ring); /* nothing to pop: stays empty */
    TEST_ASSERT_EQUAL_UINT8(0u, ring.count);
    TEST_ASSERT_EQUAL_UINT8(0u, ring.head);
}

static void test_reports_come_out_oldest_first_and_peek_does_not_remove(void)
{
    lm_faultring ring;
    lm_fault_report slot[3];
    lm_fault_report out;
    lm_faultring_init(&ring, 3u);
    TEST_ASSERT_TRUE(lm_faultring_push(&ring, slot, report(2u, 1u, 101u)));
    TEST_ASSERT_TRUE(lm_faultring_push(&ring, slot, report(12u, 0u, 0x184u)));
    TEST_ASSERT_TRUE(lm_faultring_peek(&ring, slot, &out));
    assert_report(2u, 1u, 101u, out);
    TEST_ASSERT_TRUE(lm_faultring_peek(&ring, slot, &out)); /* still there */
    assert_report(2u, 1u, 101u, out);
    lm_faultring_pop(&ring);
    TEST_ASSERT_TRUE(lm_faultring_peek(&ring, slot, &out));
    assert_report(12u, 0u, 0x184u, out);
    lm_faultring_pop(&ring);
    TEST_ASSERT_FALSE(lm_faultring_peek(&ring, slot, &out));
}

static void test_a_full_ring_refuses_a_push_and_keeps_what_it_holds(void)
{
    lm_faultring ring;
    lm_fault_report slot[2];
    lm_fault_report out;
    lm_faultring_init(&ring, 2u);
    TEST_ASSERT_TRUE(lm_faultring_push(&ring, slot, report(1u, 0u, 1u)));
    TEST_ASSERT_TRUE(lm_faultring_push(&ring, slot, report(2u, 3u, 2u)));
    TEST_ASSERT_FALSE(lm_faultring_push(&ring, slot, report(3u, 4u, 3u)));
    TEST_ASSERT_EQUAL_UINT8(2u, ring.count);
    TEST_ASSERT_TRUE(lm_faultring_peek(&ring, slot, &out));
    assert_report(1u, 0u, 1u, out);
    lm_faultring_pop(&ring); /* room again: a push is accepted */
    TEST_ASSERT_TRUE(lm_faultring_push(&ring, slot, report(4u, 2u, 4u)));
    TEST_ASSERT_TRUE(lm_faultring_peek(&ring, slot, &out));
    assert_report(2u, 3u, 2u, out);
}

static void test_the_ring_wraps_around_the_end_of_its_slots(void)
{
    lm_faultring ring;
    lm_fault_report slot[3];
    lm_fault_report out;
    lm_faultring_init(&ring, 3u);
    /* push and pop 7 reports one by one and 2 at a time: the head passes slot 2 twice */
    for (uint16_t i = 0; i < 7u; i++) {
        TEST_ASSERT_TRUE(lm_faultring_push(&ring, slot, report(5u, 1u, i)));
        TEST_ASSERT_TRUE(lm_faultring_push(&ring, slot, report(6u, 2u, (uint16_t)(100u + i))));
        TEST_ASSERT_TRUE(lm_faultring_peek(&ring, slot, &out));
        assert_report(5u, 1u, i, out);
        lm_faultring_pop(&ring);
        TEST_ASSERT_TRUE(lm_faultring_peek(&ring, slot, &out));
        assert_report(6u, 2u, (uint16_t)(100u + i), out);
        lm_faultring_pop(&ring);
        TEST_ASSERT_EQUAL_UINT8((uint8_t)((2u * (i + 1u)) % 3u), ring.head);
    }
    TEST_ASSERT_EQUAL_UINT8(0u, ring.count);
}

static void test_a_ring_of_no_slots_is_asserted_and_holds_one(void)
{
    lm_faultring ring;
    lm_fault_report slot[1];
    lm_faultring_init(&ring, 0u);
    TEST_ASSERT_EQUAL_UINT(1u, hal_fake_assert_count());
    TEST_ASSERT_EQUAL_UINT8(1u, ring.capacity);
    TEST_ASSERT_TRUE(lm_faultring_push(&ring, slot, report(7u, 1u, 7u)));
    TEST_ASSERT_FALSE(lm_faultring_push(&ring, slot, report(8u, 1u, 8u)));
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_fault_names_match_the_dbc_value_table);
    RUN_TEST(test_every_code_has_a_distinct_name_and_others_are_unknown);
    RUN_TEST(test_a_duration_becomes_whole_milliseconds_truncated);
    RUN_TEST(test_a_duration_past_65535_ms_saturates);
    RUN_TEST(test_a_new_ring_is_empty_and_peek_leaves_out_untouched);
    RUN_TEST(test_reports_come_out_oldest_first_and_peek_does_not_remove);
    RUN_TEST(test_a_full_ring_refuses_a_push_and_keeps_what_it_holds);
    RUN_TEST(test_the_ring_wraps_around_the_end_of_its_slots);
    RUN_TEST(test_a_ring_of_no_slots_is_asserted_and_holds_one);
    return UNITY_END();
}

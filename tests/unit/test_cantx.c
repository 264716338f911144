/* Unity tests of a node's transmit side (cantx.h, cantx.c): lm_cantx_send on the fake HAL
 * (accepted, refused, not encodable) and the sending rule of lm_txtimer (never sent, changed,
 * period elapsed, not yet, the clock's wrap). */
#include <stdint.h>
#include <string.h>

#include "hal_fake.h"
#include "locomata/cantx.h"
#include "unity.h"

void setUp(void)
{
    hal_fake_reset();
}

void tearDown(void)
{
}

static lm_msg heartbeat(uint8_t node, uint8_t seq)
{
    lm_msg m;
    memset(&m, 0, sizeof m);
    m.kind = LM_MSG_HEARTBEAT;
    m.node = node;
    m.heartbeat.state = LM_CAN_NODE_OPERATIONAL;
    m.heartbeat.seq = seq;
    m.heartbeat.active = 0x0004u; /* FEEDBACK_TIMEOUT active */
    return m;
}

/* ---- lm_cantx_send ----------------------------------------------------------------------- */

static void test_an_accepted_send_puts_the_encoded_frame_on_the_port(void)
{
    lm_hal_port *p = hal_fake_port(2);
    lm_msg m = heartbeat(2, 9);
    uint16_t id = 0xFFFFu;
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_cantx_send(p, &m, &id));
    TEST_ASSERT_EQUAL_HEX16(0x702u, id); /* HEARTBEAT of node 2: 0x700 + 2 */
    TEST_ASSERT_EQUAL_size_t(1u, hal_fake_sent_count(p));
    const lm_can_frame *f = hal_fake_sent_frame(p, 0);
    TEST_ASSERT_EQUAL_HEX32(0x702u, f->id);
    TEST_ASSERT_EQUAL_UINT8(4u, f->dlc);
    const uint8_t want[4] = {1u, 9u, 0x04u, 0x00u}; /* state, seq, active LE */
    TEST_ASSERT_EQUAL_HEX8_ARRAY(want, f->data, 4);
    TEST_ASSERT_EQUAL_UINT(0u, hal_fake_assert_count());
}

static void test_a_refused_send_says_so_and_gives_the_id(void)
{
    lm_hal_port *p = hal_fake_port(0);
    hal_fake_set_tx_refused(p, true);
    lm_msg m = heartbeat(0, 1);
    uint16_t id = 0u;
    TEST_ASSERT_EQUAL_INT(LM_E_CAN_TX_REFUSED, lm_cantx_send(p, &m, &id));
    TEST_ASSERT_EQUAL_HEX16(0x700u, id);
    TEST_ASSERT_EQUAL_size_t(0u, hal_fake_sent_count(p));
    TEST_ASSERT_EQUAL_size_t(1u, hal_fake_tx_refused_count(p));
    TEST_ASSERT_EQUAL_UINT(0u, hal_fake_assert_count()); /* a full bus is not a bug */
}

static void test_a_message_that_does_not_encode_is_asserted_and_not_sent(void)
{
    lm_hal_port *p = hal_fake_port(1);
    lm_msg m = heartbeat(9, 0); /* node 9: no such HEARTBEAT id */
    uint16_t id = 0x1234u;
    TEST_ASSERT_EQUAL_INT(LM_E_CAN_RANGE, lm_cantx_send(p, &m, &id));
    TEST_ASSERT_EQUAL_HEX16(0u, id);
    TEST_ASSERT_EQUAL_size_t(0u, hal_fake_sent_count(p));
    TEST_ASSERT_EQUAL_UINT(1u, hal_fake_assert_count());
}

static void test_the_id_may_be_omitted(void)
{
    lm_hal_port *p = hal_fake_port(3);
    lm_msg m = heartbeat(3, 0);
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_cantx_send(p, &m, NULL));
    hal_fake_set_tx_refused(p, true);
    TEST_ASSERT_EQUAL_INT(LM_E_CAN_TX_REFUSED, lm_cantx_send(p, &m, NULL));
    TEST_ASSERT_EQUAL_size_t(1u, hal_fake_sent_count(p));
}

/* ---- lm_txtimer -------------------------------------------------------------------------- */

static void test_a_message_never_sent_is_due_at_once(void)
{
    lm_txtimer t;
    memset(&t, 0xA5, sizeof t);
    lm_txtimer_init(&t);
    TEST_ASSERT_FALSE(t.sent);
    TEST_ASSERT_TRUE(lm_txtimer_due(&t, false, 0u, UINT32_MAX));
    lm_txtimer z = {0u, false}; /* a zeroed timer is the same */
    TEST_ASSERT_TRUE(lm_txtimer_due(&z, false, 12345u, 40000u));
}

static void test_after_a_send_it_is_due_when_the_period_has_passed(void)
{
    lm_txtimer t = {0u, false};
    lm_txtimer_sent(&t, 1000000u);
    TEST_ASSERT_TRUE(t.sent);
    TEST_ASSERT_EQUAL_UINT32(1000000u, t.last_us);
    TEST_ASSERT_FALSE(lm_txtimer_due(&t, false, 1000000u, 40000u));
    TEST_ASSERT_FALSE(lm_txtimer_due(&t, false, 1039999u, 40000u)); /* 1 us short */
    TEST_ASSERT_TRUE(lm_txtimer_due(&t, false, 1040000u, 40000u));  /* exactly one period */
    TEST_ASSERT_TRUE(lm_txtimer_due(&t, false, 1100000u, 40000u));
}

static void test_a_change_makes_it_due_before_the_period(void)
{
    lm_txtimer t = {0u, false};
    lm_txtimer_sent(&t, 500u);
    TEST_ASSERT_TRUE(lm_txtimer_due(&t, true, 500u, 100000u));
    TEST_ASSERT_TRUE(lm_txtimer_due(&t, true, 501u, 100000u));
}

static void test_the_period_is_measured_across_the_clock_wrap(void)
{
    lm_txtimer t = {0u, false};
    lm_txtimer_sent(&t, UINT32_MAX - 9999u); /* 10 ms before the wrap */
    TEST_ASSERT_FALSE(lm_txtimer_due(&t, false, 29999u, 40000u));   /* 39.999 ms later */
    TEST_ASSERT_TRUE(lm_txtimer_due(&t, false, 30000u, 40000u));    /* 40 ms later */
}

static void test_a_period_of_zero_is_due_at_every_call(void)
{
    lm_txtimer t = {0u, false};
    lm_txtimer_sent(&t, 7u);
    TEST_ASSERT_TRUE(lm_txtimer_due(&t, false, 7u, 0u));
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_an_accepted_send_puts_the_encoded_frame_on_the_port);
    RUN_TEST(test_a_refused_send_says_so_and_gives_the_id);
    RUN_TEST(test_a_message_that_does_not_encode_is_asserted_and_not_sent);
    RUN_TEST(test_the_id_may_be_omitted);
    RUN_TEST(test_a_message_never_sent_is_due_at_once);
    RUN_TEST(test_after_a_send_it_is_due_when_the_period_has_passed);
    RUN_TEST(test_a_change_makes_it_due_before_the_period);
    RUN_TEST(test_the_period_is_measured_across_the_clock_wrap);
    RUN_TEST(test_a_period_of_zero_is_due_at_every_call);
    return UNITY_END();
}

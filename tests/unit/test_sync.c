/* Unity tests of what the synchronous controllers share (sync.h, sync.c): the settings and
 * their defaults, starting the timing and the legs, the register's advance by ticks (values
 * worked out by hand on a 3-state table), and stepping the legs of one output state. */
#include <stdint.h>
#include <string.h>

#include "hal_fake.h"
#include "locomata/faults.h"
#include "locomata/sync.h"
#include "test_build.h"
#include "unity.h"

void setUp(void)
{
    hal_fake_reset();
}

void tearDown(void)
{
}

/* ---- settings ----------------------------------------------------------------------------- */

static void test_the_default_settings_are_the_documented_ones(void)
{
    lm_sync_config c;
    memset(&c, 0xA5, sizeof c);
    lm_sync_default_config(&c, 1200000u);
    TEST_ASSERT_EQUAL_UINT32(1200000u, c.cycle_us);
    TEST_ASSERT_EQUAL_UINT32(0u, c.tick_us);
    TEST_ASSERT_EQUAL_UINT32(1000000u, c.transfer_timeout_us); /* 1 s */
    TEST_ASSERT_EQUAL_UINT32(250000u, c.knee_timeout_us);      /* 250 ms */
}

/* ---- lm_sync_start ------------------------------------------------------------------------ */

static lm_tickgen timer;
static lm_legseq legs[LM_GAIT_MAX_LEGS];

static void test_start_gives_the_timer_the_cycle_and_every_leg_the_timeouts(void)
{
    lm_sync_config c;
    lm_sync_default_config(&c, 12000u);
    c.transfer_timeout_us = 700000u;
    c.knee_timeout_us = 90000u;
    memset(legs, 0xA5, sizeof legs);
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_sync_start(&timer, legs, 12u, &c));
    TEST_ASSERT_EQUAL_UINT32(12u, timer.tau_ticks);
    TEST_ASSERT_EQUAL_UINT32(12000u, timer.cycle_us);
    for (unsigned i = 0; i < LM_GAIT_MAX_LEGS; i++) {
        TEST_ASSERT_EQUAL(LM_LEGSEQ_SUPPORT_LOWERING, lm_legseq_get_state(&legs[i]));
        TEST_ASSERT_EQUAL_UINT32(700000u, legs[i].transfer_timeout_us);
        TEST_ASSERT_EQUAL_UINT32(90000u, legs[i].knee.timeout_us);
        TEST_ASSERT_EQUAL_UINT32(0u, legs[i].transfers);
    }
}

static void test_start_takes_the_cycle_from_the_tick_when_no_cycle_is_given(void)
{
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_sync_start(&timer, legs, 12u, test_sync_tick(100000u)));
    TEST_ASSERT_EQUAL_UINT32(1200000u, timer.cycle_us); /* 12 ticks x 100 ms */
    /* a cycle of exactly 2^31 us is the longest accepted */
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_sync_start(&timer, legs, 2u, test_sync_tick(0x40000000u)));
    TEST_ASSERT_EQUAL_UINT32(0x80000000u, timer.cycle_us);
}

static void test_start_refuses_a_cycle_out_of_range_and_changes_nothing(void)
{
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_sync_start(&timer, legs, 12u, test_sync_cycle(12000u)));
    lm_tickgen before = timer;
    /* shorter than one us per tick */
    TEST_ASSERT_EQUAL_INT(LM_E_CYCLE_RANGE, lm_sync_start(&timer, legs, 12u, test_sync_cycle(11u)));
    /* no cycle and no tick */
    TEST_ASSERT_EQUAL_INT(LM_E_CYCLE_RANGE, lm_sync_start(&timer, legs, 12u, test_sync_tick(0u)));
    /* 3 ticks x 2^30 us = 3 * 2^30 > 2^31 (and more than 32 bits would hold as 12 x 2^30) */
    TEST_ASSERT_EQUAL_INT(LM_E_CYCLE_RANGE,
                          lm_sync_start(&timer, legs, 3u, test_sync_tick(0x40000000u)));
    TEST_ASSERT_EQUAL_INT(LM_E_CYCLE_RANGE,
                          lm_sync_start(&timer, legs, 12u, test_sync_tick(0x40000000u)));
    TEST_ASSERT_EQUAL_MEMORY(&before, &timer, sizeof timer);
}

static void test_start_refuses_a_zero_timeout_and_changes_nothing(void)
{
    memset(&timer, 0x5A, sizeof timer);
    memset(legs, 0x5A, sizeof legs);
    lm_tickgen t0 = timer;
    lm_legseq l0 = legs[0];
    lm_sync_config c;
    lm_sync_default_config(&c, 12000u);
    c.transfer_timeout_us = 0u;
    TEST_ASSERT_EQUAL_INT(LM_E_ZERO_DURATION, lm_sync_start(&timer, legs, 12u, &c));
    c.transfer_timeout_us = 1u;
    c.knee_timeout_us = 0u;
    TEST_ASSERT_EQUAL_INT(LM_E_ZERO_DURATION, lm_sync_start(&timer, legs, 12u, &c));
    TEST_ASSERT_EQUAL_MEMORY(&t0, &timer, sizeof timer);
    TEST_ASSERT_EQUAL_MEMORY(&l0, &legs[0], sizeof legs[0]);
    c.knee_timeout_us = 1u; /* 1 us each is the shortest accepted */
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_sync_start(&timer, legs, 12u, &c));
}

/* ---- lm_sync_advance ---------------------------------------------------------------------
 * Three states lasting 2, 1 and 3 ticks, wired 0 -> 1 -> 2 -> 0: tau = 6.  State 5 is an
 * unreachable "don't care" of duration 0 that leads to state 0 (the combinational
 * network's convention). */

static const uint32_t dur[6] = {2u, 1u, 3u, 0u, 0u, 0u};
static const uint8_t nxt[6] = {1u, 2u, 0u, 0u, 0u, 0u};
static const lm_sync_tables tables = {.duration = dur, .next = nxt, .states = 3u, .tau_ticks = 6u};

static void test_a_state_is_left_when_its_ticks_have_passed(void)
{
    uint8_t st = 0u;
    uint32_t in = 0u, skipped = 0u;
    lm_sync_advance(&tables, 0u, &st, &in, &skipped); /* nothing passed */
    TEST_ASSERT_EQUAL_UINT8(0u, st);
    TEST_ASSERT_EQUAL_UINT32(0u, in);
    lm_sync_advance(&tables, 1u, &st, &in, &skipped); /* 1 of state 0's 2 ticks */
    TEST_ASSERT_EQUAL_UINT8(0u, st);
    TEST_ASSERT_EQUAL_UINT32(1u, in);
    lm_sync_advance(&tables, 1u, &st, &in, &skipped); /* 2 of 2: on to state 1 */
    TEST_ASSERT_EQUAL_UINT8(1u, st);
    TEST_ASSERT_EQUAL_UINT32(0u, in);
    lm_sync_advance(&tables, 1u, &st, &in, &skipped); /* state 1 lasts 1 */
    TEST_ASSERT_EQUAL_UINT8(2u, st);
    lm_sync_advance(&tables, 3u, &st, &in, &skipped); /* state 2 lasts 3: back to 0 */
    TEST_ASSERT_EQUAL_UINT8(0u, st);
    TEST_ASSERT_EQUAL_UINT32(0u, in);
    TEST_ASSERT_EQUAL_UINT32(0u, skipped); /* every state had a call inside it */
}

static void test_a_late_call_counts_the_states_it_passed_over(void)
{
    uint8_t st = 1u;
    uint32_t in = 0u, skipped = 0u;
    /* 4 ticks from state 1: state 1 (1 tick), state 2 (3 ticks), arrives in state 0 */
    lm_sync_advance(&tables, 4u, &st, &in, &skipped);
    TEST_ASSERT_EQUAL_UINT8(0u, st);
    TEST_ASSERT_EQUAL_UINT32(0u, in);
    TEST_ASSERT_EQUAL_UINT32(1u, skipped); /* state 2 came and went unseen */
}

static void test_whole_cycles_are_counted_not_played(void)
{
    uint8_t st = 0u;
    uint32_t in = 1u, skipped = 10u;
    /* 13 ticks = 2 whole cycles (3 states skipped each) + 1 tick: 1 + 1 = 2 of state 0 */
    lm_sync_advance(&tables, 13u, &st, &in, &skipped);
    TEST_ASSERT_EQUAL_UINT8(1u, st);
    TEST_ASSERT_EQUAL_UINT32(0u, in);
    TEST_ASSERT_EQUAL_UINT32(10u + 6u, skipped);
    /* exactly one cycle: the same place again, 3 states skipped */
    lm_sync_advance(&tables, 6u, &st, &in, &skipped);
    TEST_ASSERT_EQUAL_UINT8(1u, st);
    TEST_ASSERT_EQUAL_UINT32(10u + 6u + 3u, skipped);
}

static void test_a_state_of_no_duration_is_left_at_once(void)
{
    uint8_t st = 5u;
    uint32_t in = 0u, skipped = 0u;
    lm_sync_advance(&tables, 0u, &st, &in, &skipped);
    TEST_ASSERT_EQUAL_UINT8(0u, st);
    TEST_ASSERT_EQUAL_UINT32(0u, in);
    TEST_ASSERT_EQUAL_UINT32(0u, skipped);
}

/* ---- lm_sync_legs_step -------------------------------------------------------------------- */

static void test_each_leg_follows_its_bit_of_the_output_state(void)
{
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_sync_start(&timer, legs, 12u, test_sync_cycle(12000u)));
    lm_leg_feedback fb[LM_GAIT_MAX_LEGS];
    for (unsigned i = 0; i < LM_GAIT_MAX_LEGS; i++) {
        fb[i] = test_fb_level(0); /* foot down, hip at the forward limit */
    }
    lm_ctrl_output out;
    memset(&out, 0, sizeof out);
    out.leg[2].hip = LM_JOINT_REARWARD; /* a leg past `legs`: left alone */
    lm_sync_legs_step(legs, 2u, 0x02u, fb, 1000u, &out); /* leg 2 transfer, leg 1 support */
    /* leg 1: SUPPORT_LOWERING, the knee (LOWERING) sees knee_lowered: all locked */
    TEST_ASSERT_EQUAL(LM_LEGSEQ_SUPPORT_LOWERING, lm_legseq_get_state(&legs[0]));
    TEST_ASSERT_EQUAL(LM_JOINT_LOCKED, out.leg[0].hip);
    TEST_ASSERT_EQUAL(LM_JOINT_LOCKED, out.leg[0].knee);
    /* leg 2: transfer commanded: TRANSFER_RAISING, hip locked; its knee machine first
     * settles LOWERED (knee_lowered reads 1), so the knee is locked in this step ... */
    TEST_ASSERT_EQUAL(LM_LEGSEQ_TRANSFER_RAISING, lm_legseq_get_state(&legs[1]));
    TEST_ASSERT_EQUAL(LM_JOINT_LOCKED, out.leg[1].hip);
    TEST_ASSERT_EQUAL(LM_JOINT_LOCKED, out.leg[1].knee);
    TEST_ASSERT_EQUAL(LM_LEGSEQ_SUPPORT_LOWERING, lm_legseq_get_state(&legs[2]));
    TEST_ASSERT_EQUAL(LM_JOINT_REARWARD, out.leg[2].hip);
    TEST_ASSERT_EQUAL_HEX32(0u, out.faults);
    TEST_ASSERT_EQUAL_UINT8(0u, out.fault_leg);
    /* ... and raises the foot (knee forward) in the next; leg 1's hip starts pushing */
    lm_sync_legs_step(legs, 2u, 0x02u, fb, 2000u, &out);
    TEST_ASSERT_EQUAL(LM_JOINT_FORWARD, out.leg[1].knee);
    TEST_ASSERT_EQUAL(LM_JOINT_LOCKED, out.leg[1].hip);
    TEST_ASSERT_EQUAL(LM_LEGSEQ_SUPPORT_PUSHING, lm_legseq_get_state(&legs[0]));
    TEST_ASSERT_EQUAL(LM_JOINT_REARWARD, out.leg[0].hip);
}

static void test_faults_are_collected_and_the_first_leg_named(void)
{
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_sync_start(&timer, legs, 12u, test_sync_cycle(12000u)));
    lm_leg_feedback fb[LM_GAIT_MAX_LEGS];
    for (unsigned i = 0; i < LM_GAIT_MAX_LEGS; i++) {
        fb[i] = test_fb_level(0);
    }
    fb[1].h3 = true; /* legs 2 and 3 read h3 without h2 */
    fb[2].h3 = true;
    lm_ctrl_output out;
    memset(&out, 0, sizeof out);
    lm_sync_legs_step(legs, 4u, 0x00u, fb, 1000u, &out);
    TEST_ASSERT_EQUAL_HEX32(LM_FAULT_BIT(LM_FAULT_H3_WITHOUT_H2), out.faults);
    TEST_ASSERT_EQUAL_UINT8(2u, out.fault_leg);
    /* a fault_leg already named stays */
    memset(&out, 0, sizeof out);
    out.fault_leg = 4u;
    fb[1].h3 = false;
    fb[2].h2 = false; /* leg 3 still implausible, newly (its previous reading was too) */
    legs[2].prev_implausible = false;
    lm_sync_legs_step(legs, 4u, 0x00u, fb, 2000u, &out);
    TEST_ASSERT_EQUAL_HEX32(LM_FAULT_BIT(LM_FAULT_H3_WITHOUT_H2), out.faults);
    TEST_ASSERT_EQUAL_UINT8(4u, out.fault_leg);
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_the_default_settings_are_the_documented_ones);
    RUN_TEST(test_start_gives_the_timer_the_cycle_and_every_leg_the_timeouts);
    RUN_TEST(test_start_takes_the_cycle_from_the_tick_when_no_cycle_is_given);
    RUN_TEST(test_start_refuses_a_cycle_out_of_range_and_changes_nothing);
    RUN_TEST(test_start_refuses_a_zero_timeout_and_changes_nothing);
    RUN_TEST(test_a_state_is_left_when_its_ticks_have_passed);
    RUN_TEST(test_a_late_call_counts_the_states_it_passed_over);
    RUN_TEST(test_whole_cycles_are_counted_not_played);
    RUN_TEST(test_a_state_of_no_duration_is_left_at_once);
    RUN_TEST(test_each_leg_follows_its_bit_of_the_output_state);
    RUN_TEST(test_faults_are_collected_and_the_first_leg_named);
    return UNITY_END();
}

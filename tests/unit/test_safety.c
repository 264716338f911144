/* Tests of the safety supervisor (safety.h): every state, every transition of the table in
 * safety.c, every check with its boundary, and the CLEAR_FAULT rule. */
#include <string.h>

#include "hal_fake.h"
#include "locomata/safety.h"
#include "test_build.h"
#include "unity.h"

#define LEGS 4u
#define T0 1000000u

static lm_safety s;
static lm_leg_cmd cmds[LM_GAIT_MAX_LEGS];

static void set_all_hips(lm_joint_cmd hip)
{
    for (unsigned i = 0; i < LM_GAIT_MAX_LEGS; i++) {
        cmds[i].hip = hip;
        cmds[i].knee = LM_JOINT_LOCKED;
    }
}

/* Every leg sends feedback (level 0, hip locked) and a heartbeat at time t. */
static void all_legs_alive(uint32_t t)
{
    lm_leg_feedback f = test_fb_level(0);
    for (uint8_t leg = 1; leg <= LEGS; leg++) {
        lm_safety_feedback(&s, leg, &f, LM_JOINT_LOCKED, t);
        lm_safety_heartbeat(&s, leg, t);
    }
}

static unsigned report_count(void)
{
    return s.reports.count;
}

static lm_fault_report pop(void)
{
    lm_fault_report r = {0, 0, 0};
    TEST_ASSERT_TRUE_MESSAGE(lm_safety_peek_report(&s, &r), "a report is queued");
    lm_safety_pop_report(&s);
    return r;
}

void setUp(void)
{
    hal_fake_reset();
    lm_safety_config c;
    lm_safety_default_config(&c, LEGS);
    TEST_ASSERT_EQUAL(LM_OK, lm_safety_init(&s, &c, T0));
    set_all_hips(LM_JOINT_LOCKED);
}

void tearDown(void)
{
}

/* ---- init and configuration ------------------------------------------------------------ */

static void test_default_config_uses_the_timeouts_of_faults_h(void)
{
    lm_safety_config c;
    lm_safety_default_config(&c, 6);
    TEST_ASSERT_EQUAL_UINT8(6, c.legs);
    TEST_ASSERT_EQUAL_UINT32(100000u, c.feedback_timeout_us);
    TEST_ASSERT_EQUAL_UINT32(250000u, c.heartbeat_timeout_us);
    TEST_ASSERT_EQUAL_UINT32(LM_TRANSFER_TIMEOUT_US, c.transfer_timeout_us);
}

static void test_init_rejects_null_leg_count_and_zero_timeouts(void)
{
    lm_safety_config c;
    lm_safety_default_config(&c, 4);
    TEST_ASSERT_EQUAL(LM_E_NULL, lm_safety_init(NULL, &c, 0));
    TEST_ASSERT_EQUAL(LM_E_NULL, lm_safety_init(&s, NULL, 0));
    c.legs = 0;
    TEST_ASSERT_EQUAL(LM_E_LEGS_RANGE, lm_safety_init(&s, &c, 0));
    c.legs = 9;
    TEST_ASSERT_EQUAL(LM_E_LEGS_RANGE, lm_safety_init(&s, &c, 0));
    c.legs = 8;
    c.heartbeat_timeout_us = 0;
    TEST_ASSERT_EQUAL(LM_E_ZERO_DURATION, lm_safety_init(&s, &c, 0));
    lm_safety_default_config(&c, 8);
    c.feedback_timeout_us = 0;
    TEST_ASSERT_EQUAL(LM_E_ZERO_DURATION, lm_safety_init(&s, &c, 0));
    lm_safety_default_config(&c, 8);
    c.transfer_timeout_us = 0;
    TEST_ASSERT_EQUAL(LM_E_ZERO_DURATION, lm_safety_init(&s, &c, 0));
}

static void test_init_starts_idle_with_nothing_active_or_queued(void)
{
    TEST_ASSERT_EQUAL(LM_SAFETY_IDLE, lm_safety_get_state(&s));
    TEST_ASSERT_EQUAL_HEX16(0, lm_safety_active_faults(&s));
    TEST_ASSERT_EQUAL_UINT(0, report_count());
    TEST_ASSERT_TRUE(lm_safety_leg_feedback(&s, 1)->knee_lowered);
}

static void test_state_names_match_the_wire_states(void)
{
    TEST_ASSERT_EQUAL_STRING("idle", lm_safety_state_name(LM_SAFETY_IDLE));
    TEST_ASSERT_EQUAL_STRING("running", lm_safety_state_name(LM_SAFETY_RUNNING));
    TEST_ASSERT_EQUAL_STRING("safe", lm_safety_state_name(LM_SAFETY_SAFE));
    TEST_ASSERT_EQUAL_STRING("?", lm_safety_state_name((lm_safety_state)7));
    TEST_ASSERT_EQUAL_INT(0, LM_SAFETY_IDLE);
    TEST_ASSERT_EQUAL_INT(1, LM_SAFETY_RUNNING);
    TEST_ASSERT_EQUAL_INT(2, LM_SAFETY_SAFE);
}

static void test_hbit_level_and_pattern_pack_as_leg_fb_byte0(void)
{
    lm_leg_feedback f = test_fb_level(2);
    TEST_ASSERT_EQUAL_UINT8(2, lm_leg_hbit_level(&f));
    TEST_ASSERT_EQUAL_HEX8(0x03, lm_leg_hbit_pattern(&f));
    f.h2 = false;
    f.h3 = true;
    TEST_ASSERT_EQUAL_HEX8(0x05, lm_leg_hbit_pattern(&f));
}

/* ---- transitions from IDLE ------------------------------------------------------------- */

static void test_idle_start_runs(void)
{
    TEST_ASSERT_TRUE(lm_safety_command(&s, LM_SAFETY_CMD_START, T0));
    TEST_ASSERT_EQUAL(LM_SAFETY_RUNNING, lm_safety_get_state(&s));
    TEST_ASSERT_EQUAL_UINT(0, report_count());
}

static void test_idle_stop_enters_safe_and_reports_stop_commanded_from_idle(void)
{
    TEST_ASSERT_TRUE(lm_safety_command(&s, LM_SAFETY_CMD_STOP, T0));
    TEST_ASSERT_EQUAL(LM_SAFETY_SAFE, lm_safety_get_state(&s));
    TEST_ASSERT_EQUAL_HEX16(LM_FAULT_BIT(LM_FAULT_STOP_COMMANDED), lm_safety_active_faults(&s));
    lm_fault_report r = pop();
    TEST_ASSERT_EQUAL_UINT8(LM_FAULT_STOP_COMMANDED, r.code);
    TEST_ASSERT_EQUAL_UINT8(0, r.leg);
    TEST_ASSERT_EQUAL_UINT16(LM_SAFETY_IDLE, r.detail);
}

static void test_idle_clear_is_accepted_and_changes_nothing(void)
{
    TEST_ASSERT_TRUE(lm_safety_command(&s, LM_SAFETY_CMD_CLEAR_FAULT, T0));
    TEST_ASSERT_EQUAL(LM_SAFETY_IDLE, lm_safety_get_state(&s));
    TEST_ASSERT_EQUAL_UINT(0, report_count());
}

static void test_idle_fault_enters_safe(void)
{
    lm_safety_raise(&s, LM_FAULT_SEQUENCE, 2, 5);
    TEST_ASSERT_EQUAL(LM_SAFETY_SAFE, lm_safety_get_state(&s));
    TEST_ASSERT_EQUAL_HEX16(LM_FAULT_BIT(LM_FAULT_SEQUENCE), lm_safety_leg_faults(&s, 2));
    lm_fault_report r = pop();
    TEST_ASSERT_EQUAL_UINT8(LM_FAULT_SEQUENCE, r.code);
    TEST_ASSERT_EQUAL_UINT8(2, r.leg);
    TEST_ASSERT_EQUAL_UINT16(5, r.detail);
}

static void test_unknown_command_value_is_refused(void)
{
    TEST_ASSERT_FALSE(lm_safety_command(&s, (lm_safety_cmd)9, T0));
    TEST_ASSERT_EQUAL(LM_SAFETY_IDLE, lm_safety_get_state(&s));
}

/* ---- transitions from RUNNING ---------------------------------------------------------- */

static void test_running_start_is_ignored(void)
{
    lm_safety_command(&s, LM_SAFETY_CMD_START, T0);
    TEST_ASSERT_FALSE(lm_safety_command(&s, LM_SAFETY_CMD_START, T0));
    TEST_ASSERT_EQUAL(LM_SAFETY_RUNNING, lm_safety_get_state(&s));
}

static void test_running_stop_enters_safe_with_detail_running(void)
{
    lm_safety_command(&s, LM_SAFETY_CMD_START, T0);
    TEST_ASSERT_TRUE(lm_safety_command(&s, LM_SAFETY_CMD_STOP, T0));
    TEST_ASSERT_EQUAL(LM_SAFETY_SAFE, lm_safety_get_state(&s));
    lm_fault_report r = pop();
    TEST_ASSERT_EQUAL_UINT8(LM_FAULT_STOP_COMMANDED, r.code);
    TEST_ASSERT_EQUAL_UINT16(LM_SAFETY_RUNNING, r.detail);
}

static void test_running_clear_is_ignored(void)
{
    lm_safety_command(&s, LM_SAFETY_CMD_START, T0);
    TEST_ASSERT_FALSE(lm_safety_command(&s, LM_SAFETY_CMD_CLEAR_FAULT, T0));
    TEST_ASSERT_EQUAL(LM_SAFETY_RUNNING, lm_safety_get_state(&s));
}

static void test_running_fault_enters_safe(void)
{
    lm_safety_command(&s, LM_SAFETY_CMD_START, T0);
    lm_safety_raise(&s, LM_FAULT_TRANSFER_TOO_SHORT, 3, 1);
    TEST_ASSERT_EQUAL(LM_SAFETY_SAFE, lm_safety_get_state(&s));
    TEST_ASSERT_EQUAL_HEX16(LM_FAULT_BIT(LM_FAULT_TRANSFER_TOO_SHORT), lm_safety_active_faults(&s));
}

/* ---- transitions from SAFE ------------------------------------------------------------- */

static void test_safe_start_is_refused(void)
{
    lm_safety_command(&s, LM_SAFETY_CMD_STOP, T0);
    TEST_ASSERT_FALSE(lm_safety_command(&s, LM_SAFETY_CMD_START, T0));
    TEST_ASSERT_EQUAL(LM_SAFETY_SAFE, lm_safety_get_state(&s));
}

static void test_safe_stop_again_is_not_reported_twice(void)
{
    lm_safety_command(&s, LM_SAFETY_CMD_STOP, T0);
    TEST_ASSERT_TRUE(lm_safety_command(&s, LM_SAFETY_CMD_STOP, T0));
    TEST_ASSERT_EQUAL(LM_SAFETY_SAFE, lm_safety_get_state(&s));
    TEST_ASSERT_EQUAL_UINT(1, report_count());
}

static void test_safe_stop_after_a_fault_adds_stop_commanded(void)
{
    lm_safety_raise(&s, LM_FAULT_SEQUENCE, 1, 0);
    TEST_ASSERT_TRUE(lm_safety_command(&s, LM_SAFETY_CMD_STOP, T0));
    TEST_ASSERT_EQUAL_HEX16(LM_FAULT_BIT(LM_FAULT_SEQUENCE) | LM_FAULT_BIT(LM_FAULT_STOP_COMMANDED),
                            lm_safety_active_faults(&s));
    TEST_ASSERT_EQUAL_UINT(2, report_count());
}

static void test_safe_new_faults_are_reported_once_per_code_and_leg(void)
{
    lm_safety_raise(&s, LM_FAULT_SEQUENCE, 1, 0);
    lm_safety_raise(&s, LM_FAULT_SEQUENCE, 1, 9);  /* same pair: not again */
    lm_safety_raise(&s, LM_FAULT_SEQUENCE, 2, 0);  /* other leg: reported */
    lm_safety_raise(&s, LM_FAULT_KNEE_TIMEOUT, 1, 0);
    TEST_ASSERT_EQUAL(LM_SAFETY_SAFE, lm_safety_get_state(&s));
    TEST_ASSERT_EQUAL_UINT(3, report_count());
    TEST_ASSERT_EQUAL_UINT8(1, pop().leg);
    TEST_ASSERT_EQUAL_UINT8(2, pop().leg);
    TEST_ASSERT_EQUAL_UINT8(LM_FAULT_KNEE_TIMEOUT, pop().code);
    TEST_ASSERT_FALSE(lm_safety_peek_report(&s, &(lm_fault_report){0, 0, 0}));
}

static void test_safe_clear_with_causes_gone_returns_to_idle_and_clears_faults(void)
{
    lm_safety_command(&s, LM_SAFETY_CMD_START, T0);
    lm_safety_raise(&s, LM_FAULT_TRANSFER_TOO_SHORT, 2, 0);
    all_legs_alive(T0 + 50000u);
    TEST_ASSERT_TRUE(lm_safety_command(&s, LM_SAFETY_CMD_CLEAR_FAULT, T0 + 50000u));
    TEST_ASSERT_EQUAL(LM_SAFETY_IDLE, lm_safety_get_state(&s));
    TEST_ASSERT_EQUAL_HEX16(0, lm_safety_active_faults(&s));
    /* and from IDLE the machine can run again */
    TEST_ASSERT_TRUE(lm_safety_command(&s, LM_SAFETY_CMD_START, T0 + 50000u));
}

static void test_safe_clear_refused_while_a_leg_is_silent_and_the_cause_is_reported_again(void)
{
    all_legs_alive(T0);
    lm_leg_feedback f = test_fb_level(0);
    /* legs 1, 2, 4 keep talking; leg 3 falls silent */
    for (uint32_t t = T0 + 20000u; t <= T0 + 140000u; t += 20000u) {
        for (uint8_t leg = 1; leg <= LEGS; leg++) {
            if (leg != 3u) {
                lm_safety_feedback(&s, leg, &f, LM_JOINT_LOCKED, t);
                lm_safety_heartbeat(&s, leg, t);
            }
        }
        lm_safety_step(&s, t, cmds);
    }
    TEST_ASSERT_EQUAL(LM_SAFETY_SAFE, lm_safety_get_state(&s));
    lm_fault_report r = pop();
    TEST_ASSERT_EQUAL_UINT8(LM_FAULT_FEEDBACK_TIMEOUT, r.code);
    TEST_ASSERT_EQUAL_UINT8(3, r.leg);
    TEST_ASSERT_EQUAL_UINT16(120, r.detail);  /* first step past 100 ms: 120 ms of silence */

    TEST_ASSERT_FALSE(lm_safety_command(&s, LM_SAFETY_CMD_CLEAR_FAULT, T0 + 160000u));
    TEST_ASSERT_EQUAL(LM_SAFETY_SAFE, lm_safety_get_state(&s));
    TEST_ASSERT_EQUAL_UINT32(1, s.clears_refused);
    r = pop();
    TEST_ASSERT_EQUAL_UINT8(LM_FAULT_FEEDBACK_TIMEOUT, r.code);
    TEST_ASSERT_EQUAL_UINT8(3, r.leg);
    TEST_ASSERT_EQUAL_UINT16(160, r.detail);

    /* leg 3 speaks again: now the clear is accepted */
    lm_safety_feedback(&s, 3, &f, LM_JOINT_LOCKED, T0 + 170000u);
    TEST_ASSERT_TRUE(lm_safety_command(&s, LM_SAFETY_CMD_CLEAR_FAULT, T0 + 170000u));
    TEST_ASSERT_EQUAL(LM_SAFETY_IDLE, lm_safety_get_state(&s));
}

static void test_safe_clear_refused_while_a_heartbeat_is_missing(void)
{
    lm_leg_feedback f = test_fb_level(0);
    for (uint32_t t = T0; t <= T0 + 300000u; t += 20000u) {
        for (uint8_t leg = 1; leg <= LEGS; leg++) {
            lm_safety_feedback(&s, leg, &f, LM_JOINT_LOCKED, t);
            if (leg != 2u) {
                lm_safety_heartbeat(&s, leg, t);
            }
        }
        lm_safety_step(&s, t, cmds);
    }
    TEST_ASSERT_EQUAL(LM_SAFETY_SAFE, lm_safety_get_state(&s));
    pop();
    TEST_ASSERT_FALSE(lm_safety_command(&s, LM_SAFETY_CMD_CLEAR_FAULT, T0 + 300000u));
    lm_fault_report r = pop();
    TEST_ASSERT_EQUAL_UINT8(LM_FAULT_HEARTBEAT_TIMEOUT, r.code);
    TEST_ASSERT_EQUAL_UINT8(2, r.leg);
    TEST_ASSERT_EQUAL_UINT16(300, r.detail);
    lm_safety_heartbeat(&s, 2, T0 + 310000u);
    TEST_ASSERT_TRUE(lm_safety_command(&s, LM_SAFETY_CMD_CLEAR_FAULT, T0 + 310000u));
}

static void test_a_fault_for_a_leg_outside_the_machine_is_the_node_s_own(void)
{
    lm_safety_raise(&s, LM_FAULT_SEQUENCE, 7, 3);
    TEST_ASSERT_EQUAL_UINT(1, hal_fake_assert_count());
    TEST_ASSERT_EQUAL(LM_SAFETY_SAFE, lm_safety_get_state(&s));
    lm_fault_report r = pop();
    TEST_ASSERT_EQUAL_UINT8(0, r.leg);
    TEST_ASSERT_EQUAL_HEX16(LM_FAULT_BIT(LM_FAULT_SEQUENCE), lm_safety_leg_faults(&s, 0));
}

/* ---- watchdogs ------------------------------------------------------------------------- */

static void test_feedback_timeout_fires_just_after_100_ms_not_at_100_ms(void)
{
    for (uint8_t leg = 1; leg <= LEGS; leg++) {
        lm_safety_heartbeat(&s, leg, T0 + 90000u);
    }
    lm_safety_step(&s, T0 + 100000u, cmds);
    TEST_ASSERT_EQUAL(LM_SAFETY_IDLE, lm_safety_get_state(&s));
    lm_safety_step(&s, T0 + 100001u, cmds);
    TEST_ASSERT_EQUAL(LM_SAFETY_SAFE, lm_safety_get_state(&s));
    TEST_ASSERT_EQUAL_HEX16(LM_FAULT_BIT(LM_FAULT_FEEDBACK_TIMEOUT), lm_safety_active_faults(&s));
    TEST_ASSERT_EQUAL_UINT(LEGS, report_count());  /* every leg silent: one report each */
    for (uint8_t leg = 1; leg <= LEGS; leg++) {
        lm_fault_report r = pop();
        TEST_ASSERT_EQUAL_UINT8(LM_FAULT_FEEDBACK_TIMEOUT, r.code);
        TEST_ASSERT_EQUAL_UINT8(leg, r.leg);
        TEST_ASSERT_EQUAL_UINT16(100, r.detail);
    }
}

static void test_heartbeat_timeout_fires_just_after_250_ms(void)
{
    lm_leg_feedback f = test_fb_level(0);
    for (uint32_t t = T0; t <= T0 + 250001u; t += 1u) {
        if ((t - T0) % 20000u == 0u || t == T0 + 250001u) {
            for (uint8_t leg = 1; leg <= LEGS; leg++) {
                lm_safety_feedback(&s, leg, &f, LM_JOINT_LOCKED, t);
            }
        }
        if (t == T0 + 250000u) {
            lm_safety_step(&s, t, cmds);
            TEST_ASSERT_EQUAL(LM_SAFETY_IDLE, lm_safety_get_state(&s));
        }
    }
    lm_safety_step(&s, T0 + 250001u, cmds);
    TEST_ASSERT_EQUAL(LM_SAFETY_SAFE, lm_safety_get_state(&s));
    TEST_ASSERT_EQUAL_HEX16(LM_FAULT_BIT(LM_FAULT_HEARTBEAT_TIMEOUT), lm_safety_active_faults(&s));
    lm_fault_report r = pop();
    TEST_ASSERT_EQUAL_UINT8(LM_FAULT_HEARTBEAT_TIMEOUT, r.code);
    TEST_ASSERT_EQUAL_UINT8(1, r.leg);
    TEST_ASSERT_EQUAL_UINT16(250, r.detail);
}

static void test_a_timeout_is_reported_once_while_the_leg_stays_silent(void)
{
    lm_safety_step(&s, T0 + 200000u, cmds);
    unsigned n = report_count();
    lm_safety_step(&s, T0 + 300000u, cmds);
    lm_safety_step(&s, T0 + 400000u, cmds);
    /* heartbeat timeouts (4) were added at 300 ms, nothing else */
    TEST_ASSERT_EQUAL_UINT(n + LEGS, report_count());
}

static void test_watchdogs_work_across_the_32_bit_clock_wrap(void)
{
    lm_safety_config c;
    lm_safety_default_config(&c, 1);
    const uint32_t t = 0xFFFFFFFFu - 50000u;
    TEST_ASSERT_EQUAL(LM_OK, lm_safety_init(&s, &c, t));
    lm_safety_heartbeat(&s, 1, t + 60000u);  /* wrapped: 9999 */
    lm_safety_step(&s, t + 100000u, cmds);   /* 49999, exactly 100 ms after t */
    TEST_ASSERT_EQUAL(LM_SAFETY_IDLE, lm_safety_get_state(&s));
    lm_safety_step(&s, t + 100001u, cmds);
    TEST_ASSERT_EQUAL(LM_SAFETY_SAFE, lm_safety_get_state(&s));
    TEST_ASSERT_EQUAL_HEX16(LM_FAULT_BIT(LM_FAULT_FEEDBACK_TIMEOUT), lm_safety_active_faults(&s));
}

/* ---- plausibility ---------------------------------------------------------------------- */

static void test_h3_without_h2_is_implausible_in_any_state(void)
{
    lm_leg_feedback f = test_fb_level(1);
    f.h3 = true;  /* h1 h3, no h2 */
    lm_safety_feedback(&s, 2, &f, LM_JOINT_LOCKED, T0);
    TEST_ASSERT_EQUAL(LM_SAFETY_SAFE, lm_safety_get_state(&s));
    lm_fault_report r = pop();
    TEST_ASSERT_EQUAL_UINT8(LM_FAULT_H3_WITHOUT_H2, r.code);
    TEST_ASSERT_EQUAL_UINT8(2, r.leg);
    TEST_ASSERT_EQUAL_UINT16(0x05, r.detail);
}

static void test_h2_without_h1_is_implausible(void)
{
    lm_leg_feedback f = test_fb_level(0);
    f.h2 = true;
    lm_safety_command(&s, LM_SAFETY_CMD_START, T0);
    lm_safety_feedback(&s, 4, &f, LM_JOINT_REARWARD, T0);
    TEST_ASSERT_EQUAL(LM_SAFETY_SAFE, lm_safety_get_state(&s));
    lm_fault_report r = pop();
    TEST_ASSERT_EQUAL_UINT8(LM_FAULT_H3_WITHOUT_H2, r.code);
    TEST_ASSERT_EQUAL_UINT8(4, r.leg);
    TEST_ASSERT_EQUAL_UINT16(0x02, r.detail);
}

static void test_every_possible_hbit_pattern_is_accepted(void)
{
    lm_safety_command(&s, LM_SAFETY_CMD_START, T0);
    for (unsigned level = 0; level <= 3u; level++) {
        lm_leg_feedback f = test_fb_level(level);
        lm_safety_feedback(&s, 1, &f, LM_JOINT_LOCKED, T0);
    }
    TEST_ASSERT_EQUAL(LM_SAFETY_RUNNING, lm_safety_get_state(&s));
}

static void test_clear_refused_while_the_latest_hbits_are_implausible(void)
{
    all_legs_alive(T0);
    lm_leg_feedback bad = test_fb_level(0);
    bad.h3 = true;
    lm_safety_feedback(&s, 1, &bad, LM_JOINT_LOCKED, T0);
    pop();
    TEST_ASSERT_FALSE(lm_safety_command(&s, LM_SAFETY_CMD_CLEAR_FAULT, T0));
    lm_fault_report r = pop();
    TEST_ASSERT_EQUAL_UINT8(LM_FAULT_H3_WITHOUT_H2, r.code);
    TEST_ASSERT_EQUAL_UINT16(0x04, r.detail);
    lm_leg_feedback good = test_fb_level(3);
    lm_safety_feedback(&s, 1, &good, LM_JOINT_LOCKED, T0);
    TEST_ASSERT_TRUE(lm_safety_command(&s, LM_SAFETY_CMD_CLEAR_FAULT, T0));
}

static void run_with_hip(lm_joint_cmd hip, uint32_t t)
{
    set_all_hips(hip);
    lm_safety_step(&s, t, cmds);
}

static void test_hbits_falling_during_support_fault_with_highest_and_current_level(void)
{
    lm_safety_command(&s, LM_SAFETY_CMD_START, T0);
    run_with_hip(LM_JOINT_REARWARD, T0);
    lm_leg_feedback f1 = test_fb_level(1), f2 = test_fb_level(2);
    lm_safety_feedback(&s, 1, &f1, LM_JOINT_REARWARD, T0 + 1000u);
    lm_safety_feedback(&s, 1, &f2, LM_JOINT_REARWARD, T0 + 2000u);
    lm_safety_feedback(&s, 1, &f2, LM_JOINT_REARWARD, T0 + 3000u);
    TEST_ASSERT_EQUAL(LM_SAFETY_RUNNING, lm_safety_get_state(&s));
    lm_safety_feedback(&s, 1, &f1, LM_JOINT_REARWARD, T0 + 4000u);
    TEST_ASSERT_EQUAL(LM_SAFETY_SAFE, lm_safety_get_state(&s));
    lm_fault_report r = pop();
    TEST_ASSERT_EQUAL_UINT8(LM_FAULT_HBITS_BACKWARDS, r.code);
    TEST_ASSERT_EQUAL_UINT8(1, r.leg);
    TEST_ASSERT_EQUAL_HEX16(0x0201, r.detail);
}

static void test_hbits_falling_in_a_frame_sent_before_the_leg_obeyed_is_not_a_fault(void)
{
    lm_safety_command(&s, LM_SAFETY_CMD_START, T0);
    run_with_hip(LM_JOINT_REARWARD, T0);
    lm_leg_feedback f1 = test_fb_level(1), f0 = test_fb_level(0);
    /* the leg still reports forward rotation: its h-bits may fall */
    lm_safety_feedback(&s, 1, &f1, LM_JOINT_FORWARD, T0 + 1000u);
    lm_safety_feedback(&s, 1, &f0, LM_JOINT_FORWARD, T0 + 2000u);
    /* now it applies rearward rotation: tracking starts at level 0 */
    lm_safety_feedback(&s, 1, &f0, LM_JOINT_REARWARD, T0 + 3000u);
    lm_safety_feedback(&s, 1, &f1, LM_JOINT_REARWARD, T0 + 4000u);
    TEST_ASSERT_EQUAL(LM_SAFETY_RUNNING, lm_safety_get_state(&s));
}

static void test_hbits_falling_during_a_forward_transfer_are_normal(void)
{
    lm_safety_command(&s, LM_SAFETY_CMD_START, T0);
    run_with_hip(LM_JOINT_FORWARD, T0);
    for (unsigned level = 3; level <= 3u; level--) {
        lm_leg_feedback f = test_fb_level(level);
        lm_safety_feedback(&s, 2, &f, LM_JOINT_FORWARD, T0 + 1000u * (4u - level));
    }
    run_with_hip(LM_JOINT_FORWARD, T0 + 5000u);
    TEST_ASSERT_EQUAL(LM_SAFETY_RUNNING, lm_safety_get_state(&s));
}

static void test_a_new_support_phase_starts_tracking_afresh(void)
{
    lm_safety_command(&s, LM_SAFETY_CMD_START, T0);
    lm_leg_feedback f3 = test_fb_level(3), f0 = test_fb_level(0);
    run_with_hip(LM_JOINT_REARWARD, T0);
    lm_safety_feedback(&s, 1, &f3, LM_JOINT_REARWARD, T0 + 1000u);
    run_with_hip(LM_JOINT_FORWARD, T0 + 2000u);
    lm_safety_feedback(&s, 1, &f0, LM_JOINT_FORWARD, T0 + 3000u);
    run_with_hip(LM_JOINT_REARWARD, T0 + 4000u);
    lm_safety_feedback(&s, 1, &f0, LM_JOINT_REARWARD, T0 + 5000u);
    TEST_ASSERT_EQUAL(LM_SAFETY_RUNNING, lm_safety_get_state(&s));
}

static void test_transfer_that_never_reaches_the_forward_limit_times_out_after_1_s(void)
{
    all_legs_alive(T0);
    lm_safety_command(&s, LM_SAFETY_CMD_START, T0);
    lm_leg_feedback f2 = test_fb_level(2);
    for (uint32_t t = T0; t <= T0 + 1000000u; t += 10000u) {
        for (uint8_t leg = 1; leg <= LEGS; leg++) {
            lm_safety_feedback(&s, leg, &f2, LM_JOINT_FORWARD, t);
            lm_safety_heartbeat(&s, leg, t);
        }
        run_with_hip(LM_JOINT_FORWARD, t);
    }
    TEST_ASSERT_EQUAL(LM_SAFETY_RUNNING, lm_safety_get_state(&s));
    run_with_hip(LM_JOINT_FORWARD, T0 + 1000001u);
    TEST_ASSERT_EQUAL(LM_SAFETY_SAFE, lm_safety_get_state(&s));
    lm_fault_report r = pop();
    TEST_ASSERT_EQUAL_UINT8(LM_FAULT_TRANSFER_TIMEOUT, r.code);
    TEST_ASSERT_EQUAL_UINT8(1, r.leg);
    TEST_ASSERT_EQUAL_UINT16(1000, r.detail);
}

static void test_transfer_reaching_the_forward_limit_in_time_does_not_fault(void)
{
    lm_safety_command(&s, LM_SAFETY_CMD_START, T0);
    lm_leg_feedback f2 = test_fb_level(2), f0 = test_fb_level(0);
    lm_safety_feedback(&s, 1, &f2, LM_JOINT_REARWARD, T0);
    run_with_hip(LM_JOINT_FORWARD, T0);
    lm_safety_feedback(&s, 1, &f0, LM_JOINT_FORWARD, T0 + 900000u);
    for (uint8_t leg = 2; leg <= LEGS; leg++) {
        lm_safety_feedback(&s, leg, &f0, LM_JOINT_FORWARD, T0 + 900000u);
    }
    for (uint8_t leg = 1; leg <= LEGS; leg++) {
        lm_safety_heartbeat(&s, leg, T0 + 900000u);
        lm_safety_feedback(&s, leg, &f0, LM_JOINT_FORWARD, T0 + 990000u);
    }
    run_with_hip(LM_JOINT_FORWARD, T0 + 1000001u);
    TEST_ASSERT_EQUAL(LM_SAFETY_RUNNING, lm_safety_get_state(&s));
}

static void test_configured_transfer_timeout_is_used(void)
{
    lm_safety_config c;
    lm_safety_default_config(&c, 1);
    c.transfer_timeout_us = 30000u;
    TEST_ASSERT_EQUAL(LM_OK, lm_safety_init(&s, &c, T0));
    lm_safety_command(&s, LM_SAFETY_CMD_START, T0);
    lm_leg_feedback f1 = test_fb_level(1);
    lm_safety_feedback(&s, 1, &f1, LM_JOINT_FORWARD, T0);
    run_with_hip(LM_JOINT_FORWARD, T0);
    run_with_hip(LM_JOINT_FORWARD, T0 + 30000u);
    TEST_ASSERT_EQUAL(LM_SAFETY_RUNNING, lm_safety_get_state(&s));
    run_with_hip(LM_JOINT_FORWARD, T0 + 30001u);
    TEST_ASSERT_EQUAL(LM_SAFETY_SAFE, lm_safety_get_state(&s));
}

/* ---- safe commands, queue, misuse ------------------------------------------------------ */

static void test_safe_command_locks_the_hip_and_lowers_the_foot_until_down(void)
{
    lm_leg_feedback f = test_fb_level(2);
    f.knee_lowered = false;
    f.knee_raised = true;
    lm_leg_cmd c = lm_safety_safe_cmd(&f);
    TEST_ASSERT_EQUAL(LM_JOINT_LOCKED, c.hip);
    TEST_ASSERT_EQUAL(LM_JOINT_REARWARD, c.knee);
    f.knee_raised = false;
    f.knee_lowered = true;
    c = lm_safety_safe_cmd(&f);
    TEST_ASSERT_EQUAL(LM_JOINT_LOCKED, c.hip);
    TEST_ASSERT_EQUAL(LM_JOINT_LOCKED, c.knee);
}

static void test_a_full_report_queue_counts_what_it_drops(void)
{
    lm_safety_config c;
    lm_safety_default_config(&c, 8);
    TEST_ASSERT_EQUAL(LM_OK, lm_safety_init(&s, &c, T0));
    /* 8 legs x 2 watchdogs + 1 stop = 17 reports for a queue of 16 */
    lm_safety_step(&s, T0 + 300000u, cmds);
    lm_safety_command(&s, LM_SAFETY_CMD_STOP, T0 + 300000u);
    TEST_ASSERT_EQUAL_UINT(LM_SAFETY_REPORT_QUEUE, report_count());
    TEST_ASSERT_EQUAL_UINT32(1, s.reports_dropped);
    TEST_ASSERT_EQUAL_HEX16(LM_FAULT_BIT(LM_FAULT_FEEDBACK_TIMEOUT) |
                                LM_FAULT_BIT(LM_FAULT_HEARTBEAT_TIMEOUT) |
                                LM_FAULT_BIT(LM_FAULT_STOP_COMMANDED),
                            lm_safety_active_faults(&s));
}

static void test_raising_an_invalid_code_calls_the_assert_hook_and_changes_nothing(void)
{
    lm_safety_raise(&s, LM_FAULT_NONE, 0, 0);
    lm_safety_raise(&s, LM_FAULT_COUNT, 0, 0);
    TEST_ASSERT_EQUAL_UINT(2, hal_fake_assert_count());
    TEST_ASSERT_EQUAL(LM_SAFETY_IDLE, lm_safety_get_state(&s));
    TEST_ASSERT_EQUAL_UINT(0, report_count());
}

static void test_feedback_for_a_leg_outside_the_machine_is_a_caller_error(void)
{
    lm_leg_feedback f = test_fb_level(0);
    lm_safety_feedback(&s, 5, &f, LM_JOINT_LOCKED, T0);
    lm_safety_heartbeat(&s, 0, T0);
    TEST_ASSERT_EQUAL_UINT(2, hal_fake_assert_count());
    TEST_ASSERT_EQUAL(LM_SAFETY_IDLE, lm_safety_get_state(&s));
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_default_config_uses_the_timeouts_of_faults_h);
    RUN_TEST(test_init_rejects_null_leg_count_and_zero_timeouts);
    RUN_TEST(test_init_starts_idle_with_nothing_active_or_queued);
    RUN_TEST(test_state_names_match_the_wire_states);
    RUN_TEST(test_hbit_level_and_pattern_pack_as_leg_fb_byte0);
    RUN_TEST(test_idle_start_runs);
    RUN_TEST(test_idle_stop_enters_safe_and_reports_stop_commanded_from_idle);
    RUN_TEST(test_idle_clear_is_accepted_and_changes_nothing);
    RUN_TEST(test_idle_fault_enters_safe);
    RUN_TEST(test_unknown_command_value_is_refused);
    RUN_TEST(test_running_start_is_ignored);
    RUN_TEST(test_running_stop_enters_safe_with_detail_running);
    RUN_TEST(test_running_clear_is_ignored);
    RUN_TEST(test_running_fault_enters_safe);
    RUN_TEST(test_safe_start_is_refused);
    RUN_TEST(test_safe_stop_again_is_not_reported_twice);
    RUN_TEST(test_safe_stop_after_a_fault_adds_stop_commanded);
    RUN_TEST(test_safe_new_faults_are_reported_once_per_code_and_leg);
    RUN_TEST(test_safe_clear_with_causes_gone_returns_to_idle_and_clears_faults);
    RUN_TEST(test_safe_clear_refused_while_a_leg_is_silent_and_the_cause_is_reported_again);
    RUN_TEST(test_safe_clear_refused_while_a_heartbeat_is_missing);
    RUN_TEST(test_a_fault_for_a_leg_outside_the_machine_is_the_node_s_own);
    RUN_TEST(test_feedback_timeout_fires_just_after_100_ms_not_at_100_ms);
    RUN_TEST(test_heartbeat_timeout_fires_just_after_250_ms);
    RUN_TEST(test_a_timeout_is_reported_once_while_the_leg_stays_silent);
    RUN_TEST(test_watchdogs_work_across_the_32_bit_clock_wrap);
    RUN_TEST(test_h3_without_h2_is_implausible_in_any_state);
    RUN_TEST(test_h2_without_h1_is_implausible);
    RUN_TEST(test_every_possible_hbit_pattern_is_accepted);
    RUN_TEST(test_clear_refused_while_the_latest_hbits_are_implausible);
    RUN_TEST(test_hbits_falling_during_support_fault_with_highest_and_current_level);
    RUN_TEST(test_hbits_falling_in_a_frame_sent_before_the_leg_obeyed_is_not_a_fault);
    RUN_TEST(test_hbits_falling_during_a_forward_transfer_are_normal);
    RUN_TEST(test_a_new_support_phase_starts_tracking_afresh);
    RUN_TEST(test_transfer_that_never_reaches_the_forward_limit_times_out_after_1_s);
    RUN_TEST(test_transfer_reaching_the_forward_limit_in_time_does_not_fault);
    RUN_TEST(test_configured_transfer_timeout_is_used);
    RUN_TEST(test_safe_command_locks_the_hip_and_lowers_the_foot_until_down);
    RUN_TEST(test_a_full_report_queue_counts_what_it_drops);
    RUN_TEST(test_raising_an_invalid_code_calls_the_assert_hook_and_changes_nothing);
    RUN_TEST(test_feedback_for_a_leg_outside_the_machine_is_a_caller_error);
    return UNITY_END();
}

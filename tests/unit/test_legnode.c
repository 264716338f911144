/* Tests of the leg node firmware (legnode.h) through the fake HAL: every state and
 * transition, the hold policy, the sending rules and bus refusals. */
#include <string.h>

#include "hal_fake.h"
#include "locomata/can_proto.h"
#include "locomata/legnode.h"
#include "unity.h"

#define LEG 3u
#define T0 5000000u

static lm_legnode node;
static lm_hal_port *port;
static lm_leg_feedback sensors;
static lm_leg_cmd act;
static lm_can_codec check_codec;

static void step(uint32_t t)
{
    lm_legnode_step(&node, t, &sensors, &act);
}

static void inject_act(uint8_t leg, lm_joint_cmd hip, lm_joint_cmd knee)
{
    lm_msg m;
    memset(&m, 0, sizeof m);
    m.kind = LM_MSG_ACT_CMD;
    m.node = leg;
    m.act_cmd.cmd.hip = hip;
    m.act_cmd.cmd.knee = knee;
    lm_can_frame f;
    TEST_ASSERT_EQUAL(LM_OK, lm_can_encode(&m, &f));
    TEST_ASSERT_TRUE(hal_fake_inject(port, &f));
}

/* Decode the latest frame of `kind` the node sent; fails the test if there is none. */
static lm_msg last_sent(lm_msg_kind kind)
{
    const lm_can_frame *f = hal_fake_last_sent_with_id(port, lm_can_msg_id(kind, LEG));
    TEST_ASSERT_NOT_NULL_MESSAGE(f, lm_can_msg_kind_name(kind));
    lm_msg m;
    TEST_ASSERT_EQUAL(LM_OK, lm_can_decode(&check_codec, f, &m));
    return m;
}

static size_t sent(lm_msg_kind kind)
{
    return hal_fake_sent_count_with_id(port, lm_can_msg_id(kind, LEG));
}

void setUp(void)
{
    hal_fake_reset();
    port = hal_fake_port(LEG);
    lm_can_codec_init(&check_codec);
    memset(&sensors, 0, sizeof sensors);
    sensors.knee_lowered = true;
    sensors.contact = true;
    act.hip = LM_JOINT_FORWARD;  /* anything but what the node will return */
    act.knee = LM_JOINT_FORWARD;
    TEST_ASSERT_EQUAL(LM_OK, lm_legnode_init(&node, port, LEG, T0));
}

void tearDown(void)
{
}

static void test_init_rejects_null_and_leg_numbers_outside_1_to_8(void)
{
    lm_legnode n;
    TEST_ASSERT_EQUAL(LM_E_NULL, lm_legnode_init(NULL, port, 1, 0));
    TEST_ASSERT_EQUAL(LM_E_NULL, lm_legnode_init(&n, NULL, 1, 0));
    TEST_ASSERT_EQUAL(LM_E_LEGS_RANGE, lm_legnode_init(&n, port, 0, 0));
    TEST_ASSERT_EQUAL(LM_E_LEGS_RANGE, lm_legnode_init(&n, port, 9, 0));
    TEST_ASSERT_EQUAL(LM_OK, lm_legnode_init(&n, port, 8, 0));
}

static void test_state_names(void)
{
    TEST_ASSERT_EQUAL_STRING("waiting", lm_legnode_state_name(LM_LEGNODE_WAITING));
    TEST_ASSERT_EQUAL_STRING("following", lm_legnode_state_name(LM_LEGNODE_FOLLOWING));
    TEST_ASSERT_EQUAL_STRING("holding", lm_legnode_state_name(LM_LEGNODE_HOLDING));
    TEST_ASSERT_EQUAL_STRING("?", lm_legnode_state_name((lm_legnode_state)3));
}

static void test_waiting_node_locks_both_joints_and_announces_itself_at_boot(void)
{
    step(T0);
    TEST_ASSERT_EQUAL(LM_LEGNODE_WAITING, lm_legnode_get_state(&node));
    TEST_ASSERT_EQUAL(LM_JOINT_LOCKED, act.hip);
    TEST_ASSERT_EQUAL(LM_JOINT_LOCKED, act.knee);
    lm_msg hb = last_sent(LM_MSG_HEARTBEAT);
    TEST_ASSERT_EQUAL(LM_CAN_NODE_BOOT, hb.heartbeat.state);
    TEST_ASSERT_EQUAL_HEX16(0, hb.heartbeat.active);
    lm_msg fb = last_sent(LM_MSG_LEG_FB);
    TEST_ASSERT_TRUE(fb.leg_fb.fb.contact);
    TEST_ASSERT_FALSE(fb.leg_fb.holding);
    TEST_ASSERT_EQUAL(LM_JOINT_LOCKED, fb.leg_fb.hip_state);
}

static void test_waiting_an_act_cmd_for_this_leg_is_applied_at_once(void)
{
    inject_act(LEG, LM_JOINT_REARWARD, LM_JOINT_LOCKED);
    step(T0);
    TEST_ASSERT_EQUAL(LM_LEGNODE_FOLLOWING, lm_legnode_get_state(&node));
    TEST_ASSERT_EQUAL(LM_JOINT_REARWARD, act.hip);
    TEST_ASSERT_EQUAL(LM_JOINT_LOCKED, act.knee);
    TEST_ASSERT_EQUAL(LM_CAN_NODE_OPERATIONAL, last_sent(LM_MSG_HEARTBEAT).heartbeat.state);
    lm_msg fb = last_sent(LM_MSG_LEG_FB);
    TEST_ASSERT_EQUAL(LM_JOINT_REARWARD, fb.leg_fb.hip_state);
    TEST_ASSERT_EQUAL(LM_JOINT_LOCKED, fb.leg_fb.knee_state);
    TEST_ASSERT_EQUAL_UINT32(1, node.stats.commands);
}

static void test_act_cmd_for_another_leg_is_ignored_and_does_not_feed_the_watchdog(void)
{
    inject_act(LEG + 1u, LM_JOINT_FORWARD, LM_JOINT_FORWARD);
    step(T0 + 50000u);
    TEST_ASSERT_EQUAL(LM_LEGNODE_WAITING, lm_legnode_get_state(&node));
    TEST_ASSERT_EQUAL(LM_JOINT_LOCKED, act.hip);
    TEST_ASSERT_EQUAL_UINT32(1, node.stats.other_frames);
    step(T0 + 100001u);
    TEST_ASSERT_EQUAL(LM_LEGNODE_HOLDING, lm_legnode_get_state(&node));
}

static void test_waiting_without_any_command_holds_after_100_ms(void)
{
    step(T0 + 100000u);
    TEST_ASSERT_EQUAL(LM_LEGNODE_WAITING, lm_legnode_get_state(&node));
    step(T0 + 100001u);
    TEST_ASSERT_EQUAL(LM_LEGNODE_HOLDING, lm_legnode_get_state(&node));
    lm_msg f = last_sent(LM_MSG_FAULT);
    TEST_ASSERT_EQUAL(LM_FAULT_COMMAND_TIMEOUT, f.fault.code);
    TEST_ASSERT_EQUAL_UINT8(LEG, f.fault.leg);
    TEST_ASSERT_EQUAL_UINT16(100, f.fault.detail);
    TEST_ASSERT_EQUAL(LM_CAN_NODE_SAFE, f.fault.node_state);
    TEST_ASSERT_EQUAL_HEX16(LM_FAULT_BIT(LM_FAULT_COMMAND_TIMEOUT), f.fault.active);
}

static void test_following_node_holds_when_commands_stop_for_more_than_100_ms(void)
{
    inject_act(LEG, LM_JOINT_FORWARD, LM_JOINT_FORWARD);
    step(T0);
    step(T0 + 100000u);
    TEST_ASSERT_EQUAL(LM_LEGNODE_FOLLOWING, lm_legnode_get_state(&node));
    TEST_ASSERT_EQUAL(LM_JOINT_FORWARD, act.hip);
    step(T0 + 100001u);
    TEST_ASSERT_EQUAL(LM_LEGNODE_HOLDING, lm_legnode_get_state(&node));
    TEST_ASSERT_EQUAL(LM_JOINT_LOCKED, act.hip);
    TEST_ASSERT_EQUAL(LM_JOINT_LOCKED, act.knee);  /* holds: the raised foot stays raised */
    lm_msg fb = last_sent(LM_MSG_LEG_FB);
    TEST_ASSERT_TRUE(fb.leg_fb.holding);
    TEST_ASSERT_EQUAL(LM_JOINT_LOCKED, fb.leg_fb.hip_state);
    TEST_ASSERT_EQUAL_size_t(1, sent(LM_MSG_FAULT));
    TEST_ASSERT_EQUAL_UINT32(1, node.stats.holds);
}

static void test_holding_reports_the_fault_once_and_keeps_holding(void)
{
    step(T0 + 150000u);
    for (uint32_t t = T0 + 150000u; t < T0 + 600000u; t += 1000u) {
        step(t);
    }
    TEST_ASSERT_EQUAL(LM_LEGNODE_HOLDING, lm_legnode_get_state(&node));
    TEST_ASSERT_EQUAL_size_t(1, sent(LM_MSG_FAULT));
    lm_msg hb = last_sent(LM_MSG_HEARTBEAT);
    TEST_ASSERT_EQUAL(LM_CAN_NODE_SAFE, hb.heartbeat.state);
    TEST_ASSERT_EQUAL_HEX16(LM_FAULT_BIT(LM_FAULT_COMMAND_TIMEOUT), hb.heartbeat.active);
}

static void test_holding_ends_when_commands_resume(void)
{
    step(T0 + 150000u);
    TEST_ASSERT_EQUAL(LM_LEGNODE_HOLDING, lm_legnode_get_state(&node));
    inject_act(LEG, LM_JOINT_LOCKED, LM_JOINT_REARWARD);
    step(T0 + 160000u);
    TEST_ASSERT_EQUAL(LM_LEGNODE_FOLLOWING, lm_legnode_get_state(&node));
    TEST_ASSERT_EQUAL(LM_JOINT_LOCKED, act.hip);
    TEST_ASSERT_EQUAL(LM_JOINT_REARWARD, act.knee);
    lm_msg fb = last_sent(LM_MSG_LEG_FB);
    TEST_ASSERT_FALSE(fb.leg_fb.holding);
    step(T0 + 250000u);  /* next heartbeat: the fault is no longer active */
    lm_msg hb = last_sent(LM_MSG_HEARTBEAT);
    TEST_ASSERT_EQUAL_HEX16(0, hb.heartbeat.active);
    TEST_ASSERT_EQUAL(LM_CAN_NODE_OPERATIONAL, hb.heartbeat.state);
}

static void test_a_rejected_act_cmd_neither_ends_a_hold_nor_counts_as_a_command(void)
{
    step(T0 + 150000u);
    lm_can_frame bad = {.id = (uint16_t)(LM_CAN_ID_ACT_CMD_BASE + LEG), .dlc = 2,
                        .data = {0x03, 0}};  /* hip value 3: invalid */
    TEST_ASSERT_TRUE(hal_fake_inject(port, &bad));
    lm_can_frame short_frame = {.id = (uint16_t)(LM_CAN_ID_ACT_CMD_BASE + LEG), .dlc = 1,
                                .data = {0x01}};
    TEST_ASSERT_TRUE(hal_fake_inject(port, &short_frame));
    step(T0 + 160000u);
    TEST_ASSERT_EQUAL(LM_LEGNODE_HOLDING, lm_legnode_get_state(&node));
    TEST_ASSERT_EQUAL_UINT32(0, node.stats.commands);
    TEST_ASSERT_EQUAL_UINT32(1, node.codec.rejected[LM_CAN_REJECT_RANGE]);
    TEST_ASSERT_EQUAL_UINT32(1, node.codec.rejected[LM_CAN_REJECT_LENGTH]);
}

static void test_a_locked_command_is_reported_as_stopped(void)
{
    inject_act(LEG, LM_JOINT_LOCKED, LM_JOINT_LOCKED);
    step(T0);
    TEST_ASSERT_EQUAL(LM_LEGNODE_FOLLOWING, lm_legnode_get_state(&node));
    TEST_ASSERT_EQUAL(LM_CAN_NODE_STOPPED, lm_legnode_node_state(&node));
}

static void test_feedback_is_refreshed_every_40_ms_when_nothing_changes(void)
{
    inject_act(LEG, LM_JOINT_LOCKED, LM_JOINT_LOCKED);
    for (uint32_t t = T0; t < T0 + 80000u; t += 1000u) {
        if ((t - T0) % 20000u == 0u) {
            inject_act(LEG, LM_JOINT_LOCKED, LM_JOINT_LOCKED);
        }
        step(t);
    }
    /* at 0, 40 and (not yet) 80 ms */
    TEST_ASSERT_EQUAL_size_t(2, sent(LM_MSG_LEG_FB));
    step(T0 + 80000u);
    TEST_ASSERT_EQUAL_size_t(3, sent(LM_MSG_LEG_FB));
    TEST_ASSERT_EQUAL_UINT8(2, last_sent(LM_MSG_LEG_FB).leg_fb.seq);
}

static void test_a_sensor_bit_change_is_sent_at_once_but_an_angle_change_is_not(void)
{
    inject_act(LEG, LM_JOINT_REARWARD, LM_JOINT_LOCKED);
    step(T0);
    TEST_ASSERT_EQUAL_size_t(1, sent(LM_MSG_LEG_FB));
    sensors.hip_mrad = 123;
    step(T0 + 1000u);
    TEST_ASSERT_EQUAL_size_t(1, sent(LM_MSG_LEG_FB));
    sensors.h1 = true;
    step(T0 + 2000u);
    TEST_ASSERT_EQUAL_size_t(2, sent(LM_MSG_LEG_FB));
    lm_msg fb = last_sent(LM_MSG_LEG_FB);
    TEST_ASSERT_TRUE(fb.leg_fb.fb.h1);
    TEST_ASSERT_EQUAL_INT16(123, fb.leg_fb.fb.hip_mrad);
    /* and the refresh restarts from the change: next at 42 ms */
    step(T0 + 41000u);
    TEST_ASSERT_EQUAL_size_t(2, sent(LM_MSG_LEG_FB));
    step(T0 + 42000u);
    TEST_ASSERT_EQUAL_size_t(3, sent(LM_MSG_LEG_FB));
}

static void test_an_applied_command_change_is_sent_at_once(void)
{
    inject_act(LEG, LM_JOINT_REARWARD, LM_JOINT_LOCKED);
    step(T0);
    inject_act(LEG, LM_JOINT_LOCKED, LM_JOINT_FORWARD);
    step(T0 + 1000u);
    TEST_ASSERT_EQUAL_size_t(2, sent(LM_MSG_LEG_FB));
    lm_msg fb = last_sent(LM_MSG_LEG_FB);
    TEST_ASSERT_EQUAL(LM_JOINT_LOCKED, fb.leg_fb.hip_state);
    TEST_ASSERT_EQUAL(LM_JOINT_FORWARD, fb.leg_fb.knee_state);
}

static void test_heartbeat_goes_out_every_100_ms(void)
{
    for (uint32_t t = T0; t <= T0 + 300000u; t += 1000u) {
        if ((t - T0) % 20000u == 0u) {
            inject_act(LEG, LM_JOINT_LOCKED, LM_JOINT_LOCKED);
        }
        step(t);
    }
    TEST_ASSERT_EQUAL_size_t(4, sent(LM_MSG_HEARTBEAT));  /* 0, 100, 200, 300 ms */
    TEST_ASSERT_EQUAL_UINT8(3, last_sent(LM_MSG_HEARTBEAT).heartbeat.seq);
}

static void test_a_refused_send_is_counted_retried_and_reported_when_the_bus_is_back(void)
{
    inject_act(LEG, LM_JOINT_REARWARD, LM_JOINT_LOCKED);
    hal_fake_set_tx_refused(port, true);
    step(T0);
    step(T0 + 1000u);
    TEST_ASSERT_EQUAL_size_t(0, hal_fake_sent_count(port));
    TEST_ASSERT_EQUAL_UINT32(5, node.stats.tx_refused);  /* FB+HB, then FAULT+FB+HB */
    TEST_ASSERT_EQUAL_HEX16(LM_FAULT_BIT(LM_FAULT_BUS_TX), node.active);
    TEST_ASSERT_EQUAL_UINT8(1, node.fault_ring.count);  /* reported once for the episode */

    hal_fake_set_tx_refused(port, false);
    step(T0 + 2000u);
    lm_msg f = last_sent(LM_MSG_FAULT);
    TEST_ASSERT_EQUAL(LM_FAULT_BUS_TX, f.fault.code);
    TEST_ASSERT_EQUAL_UINT16(LM_CAN_ID_LEG_FB_BASE + LEG, f.fault.detail);
    TEST_ASSERT_EQUAL_size_t(1, sent(LM_MSG_LEG_FB));
    TEST_ASSERT_EQUAL_size_t(1, sent(LM_MSG_HEARTBEAT));
    TEST_ASSERT_EQUAL_UINT8(0, last_sent(LM_MSG_LEG_FB).leg_fb.seq);  /* no seq lost */
    TEST_ASSERT_EQUAL_HEX16(0, node.active);
}

static void test_a_step_takes_at_most_32_frames(void)
{
    for (unsigned i = 0; i < 40u; i++) {
        inject_act(LEG + 1u, LM_JOINT_LOCKED, LM_JOINT_LOCKED);
    }
    step(T0);
    TEST_ASSERT_EQUAL_size_t(8, hal_fake_pending(port));
    step(T0 + 1000u);
    TEST_ASSERT_EQUAL_size_t(0, hal_fake_pending(port));
    TEST_ASSERT_EQUAL_UINT32(40, node.stats.other_frames);
}

static void test_null_arguments_go_to_the_assert_hook(void)
{
    lm_legnode_step(&node, T0, NULL, &act);
    TEST_ASSERT_EQUAL_UINT(1, hal_fake_assert_count());
    TEST_ASSERT_EQUAL_size_t(0, hal_fake_sent_count(port));
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_init_rejects_null_and_leg_numbers_outside_1_to_8);
    RUN_TEST(test_state_names);
    RUN_TEST(test_waiting_node_locks_both_joints_and_announces_itself_at_boot);
    RUN_TEST(test_waiting_an_act_cmd_for_this_leg_is_applied_at_once);
    RUN_TEST(test_act_cmd_for_another_leg_is_ignored_and_does_not_feed_the_watchdog);
    RUN_TEST(test_waiting_without_any_command_holds_after_100_ms);
    RUN_TEST(test_following_node_holds_when_commands_stop_for_more_than_100_ms);
    RUN_TEST(test_holding_reports_the_fault_once_and_keeps_holding);
    RUN_TEST(test_holding_ends_when_commands_resume);
    RUN_TEST(test_a_rejected_act_cmd_neither_ends_a_hold_nor_counts_as_a_command);
    RUN_TEST(test_a_locked_command_is_reported_as_stopped);
    RUN_TEST(test_feedback_is_refreshed_every_40_ms_when_nothing_changes);
    RUN_TEST(test_a_sensor_bit_change_is_sent_at_once_but_an_angle_change_is_not);
    RUN_TEST(test_an_applied_command_change_is_sent_at_once);
    RUN_TEST(test_heartbeat_goes_out_every_100_ms);
    RUN_TEST(test_a_refused_send_is_counted_retried_and_reported_when_the_bus_is_back);
    RUN_TEST(test_a_step_takes_at_most_32_frames);
    RUN_TEST(test_null_arguments_go_to_the_assert_hook);
    return UNITY_END();
}

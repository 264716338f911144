/* Tests of the combinational controller for Markov gaits (combinational.h): the network
 * built from the theory core, equation (6)'s trot stepped by the timing generator, the crawl
 * refused with a state that has two predecessors, and the sequencers' faults. */
#include <string.h>

#include "hal_fake.h"
#include "leg_model.h"
#include "locomata/combinational.h"
#include "locomata/faults.h"
#include "synth_legs.h"
#include "theory_vectors.h"
#include "test_build.h"
#include "unity.h"

static lm_comb c;
static lm_ctrl_output out;
static synth_leg plant[LM_GAIT_MAX_LEGS];
static lm_leg_feedback fb[LM_GAIT_MAX_LEGS];
static uint32_t all_faults;

void setUp(void)
{
    hal_fake_reset();
    synth_legs_init(plant, 10, 30);
    memset(&out, 0, sizeof out);
    all_faults = 0u;
}

void tearDown(void)
{
}

/* Equation (6): 0110 / 1001 (leg 1 leftmost = bit 0), here with rows of 3 and 5 ticks. */
static lm_gait trot(void)
{
    static const lm_row rows[2] = {0x06, 0x09};
    static const uint32_t t[2] = {3, 5};
    return test_gait_table(4, 2, rows, t);
}

/* Fig. 1 (a). */
static lm_gait crawl(void)
{
    static const lm_row rows[8] = {0x00, 0x08, 0x00, 0x02, 0x00, 0x04, 0x00, 0x01};
    static const uint32_t t[8] = {2, 1, 2, 1, 2, 1, 2, 1};
    return test_gait_table(4, 8, rows, t);
}

/* A connected Markov quadruped gait (every row a different state; Theorem 6 says such gaits
 * exist, e.g. Muybridge's walk): raised sets {}, {1}, {1,4}, {4}, {2,4}, {2}, {2,3}, {3}. */
static lm_gait markov_walk(void)
{
    static const lm_row rows[8] = {0x00, 0x01, 0x09, 0x08, 0x0A, 0x02, 0x06, 0x04};
    static const uint32_t t[8] = {2, 1, 1, 2, 2, 1, 1, 2};
    return test_gait_table(4, 8, rows, t);
}

static void step_at(uint32_t t)
{
    synth_legs_feedback(plant, fb);
    lm_comb_step(&c, fb, t, &out);
    all_faults |= out.faults;
    synth_legs_apply(plant, &out);
}

/* ---- building the network ------------------------------------------------------------- */

static void test_the_network_of_every_markov_vector_gait_is_the_theory_core_successor(void)
{
    unsigned markov = 0u;
    for (size_t v = 0; v < TV_COUNT(tv_gaits); v++) {
        const tv_gait *x = &tv_gaits[v];
        if (!x->markov) {
            continue;
        }
        markov++;
        lm_gait g = test_gait_table(x->legs, x->rows, x->row, x->duration);
        TEST_ASSERT_EQUAL_INT_MESSAGE(LM_OK, lm_comb_init(&c, &g, test_sync_cycle(1000u * x->tau), NULL), x->name);
        for (unsigned i = 0; i < x->n_next; i++) {
            TEST_ASSERT_EQUAL_HEX8_MESSAGE(x->next_to[i], c.next[x->next_from[i]], x->name);
        }
        for (unsigned r = 0; r < x->rows; r++) {
            TEST_ASSERT_EQUAL_UINT32_MESSAGE(x->duration[r], c.duration[x->row[r]], x->name);
            TEST_ASSERT_EQUAL_UINT8_MESSAGE(r, c.row_of[x->row[r]], x->name);
        }
        TEST_ASSERT_EQUAL_HEX8_MESSAGE(x->row[0], c.state, x->name);
    }
    TEST_ASSERT_TRUE(markov >= 2u); /* (6) and (9) at least */
}

static void test_states_that_are_not_rows_have_no_duration_and_no_row(void)
{
    lm_gait g = trot();
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_comb_init(&c, &g, test_sync_cycle(8000u), NULL));
    unsigned rows = 0u;
    for (unsigned m = 0; m < LM_COMB_STATES; m++) {
        bool is_row = m == 0x06u || m == 0x09u;
        TEST_ASSERT_EQUAL(is_row, c.duration[m] != 0u);
        TEST_ASSERT_EQUAL(is_row, c.row_of[m] != LM_COMB_NOT_A_ROW);
        rows += is_row ? 1u : 0u;
    }
    TEST_ASSERT_EQUAL_UINT(2u, rows);
    TEST_ASSERT_EQUAL_HEX8(0x09, c.next[0x06]);
    TEST_ASSERT_EQUAL_HEX8(0x06, c.next[0x09]);
}

/* ---- refusing non-Markov gaits ------------------------------------------------------- */

static void test_the_crawl_is_refused_naming_0000_with_predecessors_1000_and_0001(void)
{
    lm_gait g = crawl();
    lm_comb_why why;
    TEST_ASSERT_EQUAL_INT(LM_E_NOT_MARKOV, lm_comb_init(&c, &g, test_sync_cycle(12000u), &why));
    TEST_ASSERT_EQUAL_HEX8(0x00, why.state);  /* 0000 */
    TEST_ASSERT_EQUAL_HEX8(0x01, why.pred[0]); /* 1000: row 7 precedes row 0 */
    TEST_ASSERT_EQUAL_HEX8(0x08, why.pred[1]); /* 0001: row 1 precedes row 2 */
    TEST_ASSERT_EQUAL_INT(LM_E_NOT_MARKOV, lm_comb_init(&c, &g, test_sync_cycle(12000u), NULL));
}

static void test_every_non_markov_vector_gait_is_refused_with_two_real_predecessors(void)
{
    unsigned refused = 0u;
    for (size_t v = 0; v < TV_COUNT(tv_gaits); v++) {
        const tv_gait *x = &tv_gaits[v];
        if (x->markov) {
            continue;
        }
        refused++;
        lm_gait g = test_gait_table(x->legs, x->rows, x->row, x->duration);
        lm_comb_why why;
        TEST_ASSERT_EQUAL_INT_MESSAGE(LM_E_NOT_MARKOV, lm_comb_init(&c, &g, test_sync_cycle(1000u * x->tau), &why),
                                      x->name);
        TEST_ASSERT_TRUE(x->has_witness);
        TEST_ASSERT_EQUAL_HEX8_MESSAGE(x->witness, why.state, x->name);
        TEST_ASSERT_NOT_EQUAL(why.pred[0], why.pred[1]);
        /* both really precede the witness somewhere in the cycle */
        for (unsigned p = 0; p < 2u; p++) {
            bool found = false;
            for (unsigned r = 0; r < x->rows; r++) {
                found = found || (x->row[r] == why.state &&
                                  x->row[(r + x->rows - 1u) % x->rows] == why.pred[p]);
            }
            TEST_ASSERT_TRUE_MESSAGE(found, x->name);
        }
    }
    TEST_ASSERT_TRUE(refused >= 3u); /* crawl, its rotation, the slow trot (7) */
}

static void test_the_slow_trot_is_refused_with_0000_after_1001_and_0110(void)
{
    static const lm_row rows[4] = {0x00, 0x06, 0x00, 0x09};
    static const uint32_t t[4] = {1, 1, 1, 1};
    lm_gait g = test_gait_table(4, 4, rows, t);
    lm_comb_why why;
    TEST_ASSERT_EQUAL_INT(LM_E_NOT_MARKOV, lm_comb_init(&c, &g, test_sync_cycle(4000u), &why));
    TEST_ASSERT_EQUAL_HEX8(0x00, why.state);
    TEST_ASSERT_EQUAL_HEX8(0x09, why.pred[0]);
    TEST_ASSERT_EQUAL_HEX8(0x06, why.pred[1]);
}

static void test_a_table_that_is_not_a_gait_is_refused_with_the_validation_error(void)
{
    static const lm_row rows[2] = {0x06, 0x0F};
    static const uint32_t t[2] = {1, 1};
    lm_gait g = test_gait_table(4, 2, rows, t);
    lm_comb_why why;
    TEST_ASSERT_EQUAL_INT(LM_E_LEG_NEVER_CHANGES, lm_comb_init(&c, &g, test_sync_cycle(2000u), &why));
    TEST_ASSERT_EQUAL_UINT8(2u, why.where.leg); /* leg 2 is raised in both rows */
    TEST_ASSERT_EQUAL_INT(LM_E_NULL, lm_comb_init(&c, NULL, test_sync_cycle(2000u), &why));
    lm_gait ok = trot();
    TEST_ASSERT_EQUAL_INT(LM_E_CYCLE_RANGE, lm_comb_init(&c, &ok, test_sync_cycle(7u), &why));
}

/* The settings' checks are lm_sync_start's (test_sync.c, test_shiftreg.c); here: that the
 * combinational controller goes through them. */
static void test_missing_settings_or_a_zero_timeout_are_refused_and_the_tick_gives_the_cycle(void)
{
    lm_gait g = trot();
    TEST_ASSERT_EQUAL_INT(LM_E_NULL, lm_comb_init(&c, &g, NULL, NULL));
    lm_sync_config s;
    lm_sync_default_config(&s, 8000u);
    s.knee_timeout_us = 0u;
    TEST_ASSERT_EQUAL_INT(LM_E_ZERO_DURATION, lm_comb_init(&c, &g, &s, NULL));
    /* cycle 0 and 3 ms per tick: this trot's 3 + 5 = 8 ticks make a 24 ms cycle */
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_comb_init(&c, &g, test_sync_tick(3000u), NULL));
    TEST_ASSERT_EQUAL_UINT32(24000u, c.timing.ticks.cycle_us);
    TEST_ASSERT_EQUAL_UINT32(1000000u, c.leg[0].transfer_timeout_us);
}

/* ---- stepping ------------------------------------------------------------------------ */

/* The settings for the trot's rows of a few ms: no make-before-break settle (its 120 ms
 * default would hold every lift past its row). */
static const lm_sync_config *fast_cfg(uint32_t cycle_us)
{
    static lm_sync_config cfg;
    cfg = *test_sync_cycle(cycle_us);
    cfg.landing_settle_us = 0u;
    return &cfg;
}

static void test_the_trot_alternates_0110_and_1001_at_the_row_durations(void)
{
    lm_gait g = trot();
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_comb_init(&c, &g, fast_cfg(8000u), NULL)); /* 1 ms ticks */
    for (uint32_t t = 0u; t < 5u * 8000u; t += 100u) {
        step_at(t);
        bool first = t % 8000u < 3000u;
        TEST_ASSERT_EQUAL_HEX8(first ? 0x06 : 0x09, out.state);
        TEST_ASSERT_EQUAL_UINT8(first ? 0u : 1u, out.stage);
    }
    TEST_ASSERT_EQUAL_HEX32(0u, all_faults);
    TEST_ASSERT_EQUAL_UINT32(0u, c.states_skipped);
    for (unsigned i = 0; i < 4u; i++) {
        TEST_ASSERT_EQUAL_UINT32(5u, c.leg[i].transfers);
    }
}

static void test_the_trot_changes_state_exactly_at_each_boundary(void)
{
    lm_gait g = trot();
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_comb_init(&c, &g, test_sync_cycle(8000u), NULL));
    const uint32_t t0 = 0xFFFFF000u; /* across the clock's wrap */
    step_at(t0);
    for (uint32_t n = 0; n < 20u; n++) {
        uint32_t cyc = t0 + n * 8000u;
        step_at(cyc + 2999u);
        TEST_ASSERT_EQUAL_HEX8(0x06, out.state);
        step_at(cyc + 3000u);
        TEST_ASSERT_EQUAL_HEX8(0x09, out.state);
        step_at(cyc + 7999u);
        TEST_ASSERT_EQUAL_HEX8(0x09, out.state);
        step_at(cyc + 8000u);
        TEST_ASSERT_EQUAL_HEX8(0x06, out.state);
    }
}

static void test_trot_legs_are_commanded_by_their_bit_of_the_state_lifts_after_landings(void)
{
    lm_gait g = trot();
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_comb_init(&c, &g, fast_cfg(8000u), NULL));
    for (uint32_t t = 0u; t < 3000u; t += 100u) {
        step_at(t);
    }
    /* legs 2 and 3 (0110) are in transfer, locked forward; 1 and 4 support at h3 */
    TEST_ASSERT_EQUAL(LM_LEGSEQ_SUPPORT_AT_LIMIT, lm_legseq_get_state(&c.leg[0]));
    TEST_ASSERT_EQUAL(LM_LEGSEQ_TRANSFER_LOCKED, lm_legseq_get_state(&c.leg[1]));
    TEST_ASSERT_EQUAL(LM_LEGSEQ_TRANSFER_LOCKED, lm_legseq_get_state(&c.leg[2]));
    TEST_ASSERT_EQUAL(LM_LEGSEQ_SUPPORT_AT_LIMIT, lm_legseq_get_state(&c.leg[3]));
    /* 1001, a singular event: 2 and 3 lower at once, 1 and 4 keep their feet down (make
     * before break, sync.h) */
    step_at(3000u);
    TEST_ASSERT_EQUAL_HEX8(0x09, out.state);
    TEST_ASSERT_EQUAL(LM_JOINT_LOCKED, out.leg[0].knee);
    TEST_ASSERT_EQUAL(LM_JOINT_REARWARD, out.leg[1].knee);
    TEST_ASSERT_EQUAL(LM_JOINT_REARWARD, out.leg[2].knee);
    TEST_ASSERT_EQUAL(LM_JOINT_LOCKED, out.leg[3].knee);
    for (unsigned i = 0; i < 4u; i++) {
        TEST_ASSERT_EQUAL(LM_JOINT_LOCKED, out.leg[i].hip);
    }
    /* the plant's feet are down after one step, the knee machines see it in the next, and
     * the wait in the one after: 1 and 4 raise at 3.2 ms */
    step_at(3100u);
    TEST_ASSERT_EQUAL(LM_JOINT_LOCKED, out.leg[0].knee);
    TEST_ASSERT_EQUAL(LM_JOINT_LOCKED, out.leg[3].knee);
    step_at(3200u);
    TEST_ASSERT_EQUAL(LM_JOINT_FORWARD, out.leg[0].knee);
    TEST_ASSERT_EQUAL(LM_JOINT_FORWARD, out.leg[3].knee);
    TEST_ASSERT_EQUAL_HEX32(0u, all_faults);
}

static void test_a_connected_markov_gait_visits_its_eight_states_in_order(void)
{
    lm_gait g = markov_walk();
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_comb_init(&c, &g, test_sync_cycle(12000u), NULL)); /* tau 12, 1 ms ticks */
    static const uint8_t row_of_tick[12] = {0, 0, 1, 2, 3, 3, 4, 4, 5, 6, 7, 7};
    for (uint32_t t = 0u; t < 3u * 12000u; t += 250u) {
        step_at(t);
        uint8_t r = row_of_tick[(t / 1000u) % 12u];
        TEST_ASSERT_EQUAL_HEX8(g.row[r], out.state);
        TEST_ASSERT_EQUAL_UINT8(r, out.stage);
    }
    TEST_ASSERT_EQUAL_HEX32(0u, all_faults);
}

static void test_the_successor_depends_on_nothing_but_the_current_state(void)
{
    /* Put the output latch into another row's state in the middle of a row: the network
     * continues from that state, with that state's duration, as if it had always been there.
     * A sequential controller with its own stage counter would not. */
    lm_gait g = markov_walk();
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_comb_init(&c, &g, test_sync_cycle(12000u), NULL));
    step_at(0u);
    step_at(500u);
    c.state = 0x0A; /* row 4, duration 2 */
    c.timing.ticks_in_state = 0u;
    step_at(1000u); /* one tick passes */
    TEST_ASSERT_EQUAL_HEX8(0x0A, out.state);
    TEST_ASSERT_EQUAL_UINT8(4u, out.stage);
    step_at(2000u); /* two ticks in 1010: fires */
    TEST_ASSERT_EQUAL_HEX8(0x02, out.state); /* next[1010] = 0100 (row 5) */
    step_at(3000u);
    TEST_ASSERT_EQUAL_HEX8(0x06, out.state);
}

static void test_a_corrupted_state_that_is_no_row_returns_to_row_0(void)
{
    lm_gait g = trot();
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_comb_init(&c, &g, test_sync_cycle(8000u), NULL));
    step_at(0u);
    c.state = 0x0F; /* not a row: duration 0, next = row 0's state */
    step_at(100u);
    TEST_ASSERT_EQUAL_HEX8(0x06, out.state);
}

static void test_stretching_and_compressing_the_cycle_rescale_the_state_durations(void)
{
    lm_gait g = trot();
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_comb_init(&c, &g, test_sync_cycle(8000u), NULL));
    step_at(0u);
    step_at(8000u); /* second cycle, 0110 begins */
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_comb_set_cycle(&c, 16000u, 8000u)); /* 2 ms ticks */
    step_at(8000u + 5999u);
    TEST_ASSERT_EQUAL_HEX8(0x06, out.state);
    step_at(8000u + 6000u);
    TEST_ASSERT_EQUAL_HEX8(0x09, out.state);
    step_at(8000u + 15999u);
    TEST_ASSERT_EQUAL_HEX8(0x09, out.state);
    step_at(8000u + 16000u);
    TEST_ASSERT_EQUAL_HEX8(0x06, out.state);
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_comb_set_cycle(&c, 800u, 24000u)); /* 100 us ticks */
    step_at(24000u + 299u);
    TEST_ASSERT_EQUAL_HEX8(0x06, out.state);
    step_at(24000u + 300u);
    TEST_ASSERT_EQUAL_HEX8(0x09, out.state);
    step_at(24000u + 800u);
    TEST_ASSERT_EQUAL_HEX8(0x06, out.state);
    TEST_ASSERT_EQUAL_INT(LM_E_CYCLE_RANGE, lm_comb_set_cycle(&c, 7u, 25000u));
}

static void test_a_caller_slower_than_a_state_counts_the_states_it_skipped(void)
{
    lm_gait g = markov_walk();
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_comb_init(&c, &g, test_sync_cycle(12000u), NULL));
    step_at(0u);
    step_at(4000u); /* ticks 0..3 passed: rows 1 and 2 never seen, now row 3 */
    TEST_ASSERT_EQUAL_HEX8(0x08, out.state);
    TEST_ASSERT_EQUAL_UINT32(2u, c.states_skipped);
    step_at(4000u + 12000u); /* one whole cycle: 8 more */
    TEST_ASSERT_EQUAL_HEX8(0x08, out.state);
    TEST_ASSERT_EQUAL_UINT32(10u, c.states_skipped);
}

/* ---- conditions and faults ----------------------------------------------------------- */

static void test_a_trot_too_fast_for_the_hip_return_is_a_tau_r_violation_on_that_leg(void)
{
    lm_gait g = trot();
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_comb_init(&c, &g, test_sync_cycle(8000u), NULL));
    plant[0].fwd_speed = 1; /* leg 1 needs 30 steps (3 ms) to return; its transfer is 5 ms */
    plant[3].fwd_speed = 1; /* leg 4 likewise */
    plant[1].fwd_speed = 1; /* leg 2: transfer in 0110, 3 ms: knee 2 steps + 30 steps > 30 */
    plant[1].pos = 30;
    uint8_t first_leg = 0u;
    for (uint32_t t = 0u; t < 8000u; t += 100u) {
        step_at(t);
        if (out.faults != 0u && first_leg == 0u) {
            first_leg = out.fault_leg;
            TEST_ASSERT_EQUAL_UINT32(3000u, t);
        }
    }
    TEST_ASSERT_EQUAL_HEX32(LM_FAULT_BIT(LM_FAULT_TRANSFER_TOO_SHORT), all_faults);
    TEST_ASSERT_EQUAL_UINT8(2u, first_leg);
}

static void test_implausible_h_bits_are_reported_with_the_leg(void)
{
    lm_gait g = trot();
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_comb_init(&c, &g, test_sync_cycle(8000u), NULL));
    step_at(0u);
    synth_legs_feedback(plant, fb);
    fb[3].h3 = true;
    lm_comb_step(&c, fb, 100u, &out);
    TEST_ASSERT_EQUAL_HEX32(LM_FAULT_BIT(LM_FAULT_H3_WITHOUT_H2), out.faults);
    TEST_ASSERT_EQUAL_UINT8(4u, out.fault_leg);
}

static void test_the_trot_on_the_kinematic_model_produces_equation_6(void)
{
    /* 1.2 s per row: the 1.1 s support stroke fits, the ~75 ms return easily. */
    static const lm_row rows[2] = {0x06, 0x09};
    static const uint32_t t[2] = {1, 1};
    lm_gait g = test_gait_table(4, 2, rows, t);
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_comb_init(&c, &g, test_sync_cycle(2400000u), NULL));
    static leg_model m;
    static leg_model_seq seq;
    leg_model_init(&m, 4u); /* all at the forward limit, feet down */
    leg_model_place(&m, 2u, LEG_MODEL_H3_MRAD, false); /* legs 2, 3 end their support now */
    leg_model_place(&m, 3u, LEG_MODEL_H3_MRAD, false);
    leg_model_seq_reset(&seq);
    lm_leg_feedback mfb[LM_GAIT_MAX_LEGS];
    for (uint32_t tt = 0u; tt < 5u * 2400000u; tt += 1000u) {
        leg_model_feedback_all(&m, mfb);
        lm_comb_step(&c, mfb, tt, &out);
        all_faults |= out.faults;
        for (uint8_t i = 1; i <= 4u; i++) {
            leg_model_command(&m, i, out.leg[i - 1u]);
        }
        leg_model_step(&m, 1000u);
        leg_model_seq_observe(&seq, leg_model_contact_row(&m), tt);
    }
    TEST_ASSERT_EQUAL_HEX32(0u, all_faults);
    TEST_ASSERT_EQUAL_UINT32(0u, seq.dropped);
    /* (6) is not connected, hence singular (Theorem 4): no physical leg changes two states
     * at one instant.  Without make before break the lifting pair left the ground at once
     * while the landing pair needed the knee's 20 ms to touch down: 0110, 1111, 1001, ...
     * with each 1111 as short as the knee travel (all four feet up).  With it (sync.h) the
     * lifts wait for the landings' contact and then the 120 ms settle, so the real sequence
     * is 0000 (start), 0110, then 0000, 1001, 0000, 0110, ...: each 0000 (all four feet down)
     * begins when the landing pair touches down, 20 ms after the change of state, and lasts
     * the settle plus two steps.  The commanded states (out.state) alternate cleanly. */
    TEST_ASSERT_TRUE(seq.count >= 12u);
    TEST_ASSERT_EQUAL_HEX8(0x06, seq.row[1]);
    for (uint32_t i = 2; i + 1u < seq.count; i++) {
        lm_row expect = (i % 2u == 0u) ? 0x00 : ((i % 4u == 3u) ? 0x09 : 0x06);
        TEST_ASSERT_EQUAL_HEX8(expect, seq.row[i]);
        if (expect == 0x00) {
            uint32_t change = ((i - 2u) / 2u + 1u) * 1200000u;
            TEST_ASSERT_UINT32_WITHIN(3000u, change + 20000u, seq.at_us[i]);
            TEST_ASSERT_UINT32_WITHIN(3000u, LM_SYNC_LANDING_SETTLE_US,
                                      seq.at_us[i + 1u] - seq.at_us[i]);
        }
    }
}

static void test_null_arguments_are_refused_or_go_to_the_assert_hook(void)
{
    lm_gait g = trot();
    TEST_ASSERT_EQUAL_INT(LM_E_NULL, lm_comb_init(NULL, &g, test_sync_cycle(8000u), NULL));
    TEST_ASSERT_EQUAL_INT(LM_E_NULL, lm_comb_set_cycle(NULL, 8000u, 0u));
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_comb_init(&c, &g, test_sync_cycle(8000u), NULL));
    lm_comb_step(&c, NULL, 0u, &out);
    TEST_ASSERT_EQUAL_UINT(1u, hal_fake_assert_count());
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_the_network_of_every_markov_vector_gait_is_the_theory_core_successor);
    RUN_TEST(test_states_that_are_not_rows_have_no_duration_and_no_row);
    RUN_TEST(test_the_crawl_is_refused_naming_0000_with_predecessors_1000_and_0001);
    RUN_TEST(test_every_non_markov_vector_gait_is_refused_with_two_real_predecessors);
    RUN_TEST(test_the_slow_trot_is_refused_with_0000_after_1001_and_0110);
    RUN_TEST(test_a_table_that_is_not_a_gait_is_refused_with_the_validation_error);
    RUN_TEST(test_missing_settings_or_a_zero_timeout_are_refused_and_the_tick_gives_the_cycle);
    RUN_TEST(test_the_trot_alternates_0110_and_1001_at_the_row_durations);
    RUN_TEST(test_the_trot_changes_state_exactly_at_each_boundary);
    RUN_TEST(test_trot_legs_are_commanded_by_their_bit_of_the_state_lifts_after_landings);
    RUN_TEST(test_a_connected_markov_gait_visits_its_eight_states_in_order);
    RUN_TEST(test_the_successor_depends_on_nothing_but_the_current_state);
    RUN_TEST(test_a_corrupted_state_that_is_no_row_returns_to_row_0);
    RUN_TEST(test_stretching_and_compressing_the_cycle_rescale_the_state_durations);
    RUN_TEST(test_a_caller_slower_than_a_state_counts_the_states_it_skipped);
    RUN_TEST(test_a_trot_too_fast_for_the_hip_return_is_a_tau_r_violation_on_that_leg);
    RUN_TEST(test_implausible_h_bits_are_reported_with_the_leg);
    RUN_TEST(test_null_arguments_are_refused_or_go_to_the_assert_hook);
    RUN_TEST(test_the_trot_on_the_kinematic_model_produces_equation_6);
    return UNITY_END();
}

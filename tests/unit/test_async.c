/* Tests of the asynchronous hip controller (async.h): the derived diagram state by state and
 * transition by transition, closed-loop runs with the kinematic leg model at many different
 * and changing rotation rates (each must reproduce Fig. 1's row sequence exactly), the tau_r
 * premise of the basic algorithm against the robust one, a 6-leg wave gait and a connected
 * gait with overlapping transfers, refusals, and every fault path. */
#include <stdio.h>
#include <string.h>

#include "leg_model.h"
#include "locomata/async.h"
#include "locomata/faults.h"
#include "unity.h"

/* Fig. 1's crawl, canonical {G, t}: 0000,0001,0000,0100,0000,0010,0000,1000 (leg 1 leftmost,
 * leg i = bit i-1). */
static const lm_gait crawl = {
    .legs = 4,
    .rows = 8,
    .row = {0x0, 0x8, 0x0, 0x2, 0x0, 0x4, 0x0, 0x1},
    .duration = {2, 1, 2, 1, 2, 1, 2, 1},
};

/* A hexapod wave gait: legs lift back to front on each side, 6,4,2,5,3,1 (one leg at a time,
 * all-support rows in between), beta = 10/12. */
static const lm_gait wave6 = {
    .legs = 6,
    .rows = 12,
    .row = {0x00, 0x20, 0x00, 0x08, 0x00, 0x02, 0x00, 0x10, 0x00, 0x04, 0x00, 0x01},
    .duration = {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1},
};

/* A connected quadruped gait with overlapping transfers (not a wave gait):
 * 0000,0001,0101,0100,0110,0010,1010,1000 -- two legs are raised in rows 2, 4 and 6. */
static const lm_gait overlap4 = {
    .legs = 4,
    .rows = 8,
    .row = {0x0, 0x8, 0xA, 0x2, 0x6, 0x4, 0x5, 0x1},
    .duration = {1, 1, 1, 1, 1, 1, 1, 1},
};

static lm_async ctl;
static lm_async_config cfg;
static lm_ctrl_output out;
static lm_leg_feedback fb[LM_GAIT_MAX_LEGS];
static leg_model model;
static leg_model_seq seq;

void setUp(void)
{
    memset(&ctl, 0, sizeof ctl);
    memset(&out, 0, sizeof out);
    memset(fb, 0, sizeof fb);
    leg_model_seq_reset(&seq);
}

void tearDown(void)
{
}

/* ------------------------------------------------------------------------------------------
 * Rendering a diagram state, to compare it with the table derived in docs/controllers.md. */

static void render_outputs(const lm_async_state *s, uint8_t legs, char *buf)
{
    for (uint8_t i = 0; i < legs; i++) {
        lm_row b = (lm_row)(1u << i);
        buf[i] = (s->locked & b) ? '0' : (s->raised & b) ? '1' : '2';
    }
    buf[legs] = '\0';
}

static void render_row(lm_row r, uint8_t legs, char *buf)
{
    for (uint8_t i = 0; i < legs; i++) {
        buf[i] = (r & (1u << i)) ? '1' : '0';
    }
    buf[legs] = '\0';
}

/* "h3_4 c_1", "h1_4'h2_4'h3_4' c_4'": h literals run together, the contact literal apart. */
static void render_condition(const lm_async_state *s, char *buf, size_t size)
{
    size_t len = 0;
    buf[0] = '\0';
    for (uint8_t i = 0; i < s->literals; i++) {
        const lm_async_literal *l = &s->lit[i];
        const char *sep = (l->signal == LM_ASYNC_SIG_CONTACT && i > 0) ? " " : "";
        int w = snprintf(buf + len, size - len, "%s%s_%u%s", sep,
                         lm_async_signal_name((lm_async_signal)l->signal), (unsigned)l->leg,
                         l->inverted ? "'" : "");
        len += (size_t)w;
    }
}

typedef struct {
    lm_async_role role;
    const char *row;
    const char *hips;
    const char *condition;
    uint8_t next;
} expected_state;

static void check_diagram(const expected_state *exp, uint8_t count)
{
    TEST_ASSERT_EQUAL_UINT8(count, ctl.states);
    for (uint8_t s = 0; s < count; s++) {
        const lm_async_state *st = lm_async_get_diagram_state(&ctl, s);
        char row[9], hips[9], cond[64], msg[32];
        snprintf(msg, sizeof msg, "state %u", (unsigned)s);
        TEST_ASSERT_NOT_NULL_MESSAGE(st, msg);
        render_row(st->raised, ctl.legs, row);
        render_outputs(st, ctl.legs, hips);
        render_condition(st, cond, sizeof cond);
        TEST_ASSERT_EQUAL_STRING_MESSAGE(lm_async_role_name(exp[s].role),
                                         lm_async_role_name(st->role), msg);
        TEST_ASSERT_EQUAL_STRING_MESSAGE(exp[s].row, row, msg);
        TEST_ASSERT_EQUAL_STRING_MESSAGE(exp[s].hips, hips, msg);
        TEST_ASSERT_EQUAL_STRING_MESSAGE(exp[s].condition, cond, msg);
        TEST_ASSERT_EQUAL_UINT8_MESSAGE(exp[s].next, st->next, msg);
    }
    TEST_ASSERT_NULL(lm_async_get_diagram_state(&ctl, count));
}

static lm_err init_kind(const lm_gait *g, lm_ctrl_kind kind, uint32_t now_us)
{
    lm_async_default_config(&cfg, kind);
    return lm_async_init(&ctl, g, &cfg, now_us, NULL);
}

static void test_crawl_async_diagram_is_the_derived_eight_state_table(void)
{
    static const expected_state exp[8] = {
        {LM_ASYNC_AWAIT_LIFT, "0000", "2222", "h3_4 c_1", 1},
        {LM_ASYNC_TRANSFER, "0001", "2221", "h2_1 c_4'", 2},
        {LM_ASYNC_AWAIT_LIFT, "0000", "2222", "h3_2 c_4", 3},
        {LM_ASYNC_TRANSFER, "0100", "2122", "h2_4 c_2'", 4},
        {LM_ASYNC_AWAIT_LIFT, "0000", "2222", "h3_3 c_2", 5},
        {LM_ASYNC_TRANSFER, "0010", "2212", "h2_2 c_3'", 6},
        {LM_ASYNC_AWAIT_LIFT, "0000", "2222", "h3_1 c_3", 7},
        {LM_ASYNC_TRANSFER, "1000", "1222", "h2_3 c_1'", 0},
    };
    TEST_ASSERT_EQUAL_INT(LM_OK, init_kind(&crawl, LM_CTRL_ASYNC, 0));
    check_diagram(exp, 8);
}

static void test_crawl_robust_diagram_adds_a_locked_forward_limit_state_per_landing(void)
{
    static const expected_state exp[12] = {
        {LM_ASYNC_AWAIT_LIFT, "0000", "2222", "h3_4 c_1", 1},
        {LM_ASYNC_TRANSFER, "0001", "2221", "h1_4'h2_4'h3_4' c_4'", 2},
        {LM_ASYNC_AT_FORWARD_LIMIT, "0001", "2220", "h2_1", 3},
        {LM_ASYNC_AWAIT_LIFT, "0000", "2222", "h3_2 c_4", 4},
        {LM_ASYNC_TRANSFER, "0100", "2122", "h1_2'h2_2'h3_2' c_2'", 5},
        {LM_ASYNC_AT_FORWARD_LIMIT, "0100", "2022", "h2_4", 6},
        {LM_ASYNC_AWAIT_LIFT, "0000", "2222", "h3_3 c_2", 7},
        {LM_ASYNC_TRANSFER, "0010", "2212", "h1_3'h2_3'h3_3' c_3'", 8},
        {LM_ASYNC_AT_FORWARD_LIMIT, "0010", "2202", "h2_2", 9},
        {LM_ASYNC_AWAIT_LIFT, "0000", "2222", "h3_1 c_3", 10},
        {LM_ASYNC_TRANSFER, "1000", "1222", "h1_1'h2_1'h3_1' c_1'", 11},
        {LM_ASYNC_AT_FORWARD_LIMIT, "1000", "0222", "h2_3", 0},
    };
    TEST_ASSERT_EQUAL_INT(LM_OK, init_kind(&crawl, LM_CTRL_ASYNC_ROBUST, 0));
    check_diagram(exp, 12);
}

static void test_without_contact_confirmation_conditions_are_pure_h_bits(void)
{
    static const expected_state exp[8] = {
        {LM_ASYNC_AWAIT_LIFT, "0000", "2222", "h3_4", 1},
        {LM_ASYNC_TRANSFER, "0001", "2221", "h2_1", 2},
        {LM_ASYNC_AWAIT_LIFT, "0000", "2222", "h3_2", 3},
        {LM_ASYNC_TRANSFER, "0100", "2122", "h2_4", 4},
        {LM_ASYNC_AWAIT_LIFT, "0000", "2222", "h3_3", 5},
        {LM_ASYNC_TRANSFER, "0010", "2212", "h2_2", 6},
        {LM_ASYNC_AWAIT_LIFT, "0000", "2222", "h3_1", 7},
        {LM_ASYNC_TRANSFER, "1000", "1222", "h2_3", 0},
    };
    lm_async_default_config(&cfg, LM_CTRL_ASYNC);
    cfg.confirm_contact = false;
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_async_init(&ctl, &crawl, &cfg, 0, NULL));
    check_diagram(exp, 8);
}

static void test_overlapping_connected_gait_diagram_uses_the_previous_landing_leg(void)
{
    /* Landings: leg 4 (end of row 2), 2 (row 4), 3 (row 6), 1 (row 7): p(4)=1, p(2)=4,
     * p(3)=2, p(1)=3.  Rows 2, 4, 6 hold two raised legs, so two hips go forward. */
    static const expected_state exp[8] = {
        {LM_ASYNC_AWAIT_LIFT, "0000", "2222", "h3_4 c_1", 1},
        {LM_ASYNC_AWAIT_LIFT, "0001", "2221", "h3_2 c_4'", 2},
        {LM_ASYNC_TRANSFER, "0101", "2121", "h2_1 c_2'", 3},
        {LM_ASYNC_AWAIT_LIFT, "0100", "2122", "h3_3 c_4", 4},
        {LM_ASYNC_TRANSFER, "0110", "2112", "h2_4 c_3'", 5},
        {LM_ASYNC_AWAIT_LIFT, "0010", "2212", "h3_1 c_2", 6},
        {LM_ASYNC_TRANSFER, "1010", "1212", "h2_2 c_1'", 7},
        {LM_ASYNC_TRANSFER, "1000", "1222", "h2_3 c_3", 0},
    };
    TEST_ASSERT_EQUAL_INT(LM_OK, init_kind(&overlap4, LM_CTRL_ASYNC, 0));
    check_diagram(exp, 8);
}

/* Read a whole text file (the docs' Graphviz source) into buf; false if it cannot be read. */
static bool read_text(const char *path, char *buf, size_t size)
{
    FILE *f = fopen(path, "r");
    if (f == NULL) {
        return false;
    }
    size_t n = fread(buf, 1, size - 1u, f);
    buf[n] = '\0';
    fclose(f);
    return n > 0u && n < size - 1u;
}

/* Every node and edge of docs/diagrams/<name>.dot is the diagram lm_async_init() builds. */
static void check_dot(const char *path)
{
    static char text[16384];
    char line[128], hips[9], row[9], cond[64];
    TEST_ASSERT_TRUE_MESSAGE(read_text(path, text, sizeof text), path);
    for (uint8_t s = 0; s < ctl.states; s++) {
        const lm_async_state *st = lm_async_get_diagram_state(&ctl, s);
        render_outputs(st, ctl.legs, hips);
        render_row(st->raised, ctl.legs, row);
        render_condition(st, cond, sizeof cond);
        snprintf(line, sizeof line, "  s%u [label=\"%u\\n(%s)\\n%s\"", (unsigned)s, (unsigned)s,
                 hips, row);
        TEST_ASSERT_NOT_NULL_MESSAGE(strstr(text, line), line);
        snprintf(line, sizeof line, "  s%u -> s%u [label=\"%s\"];", (unsigned)s,
                 (unsigned)st->next, cond);
        TEST_ASSERT_NOT_NULL_MESSAGE(strstr(text, line), line);
    }
    snprintf(line, sizeof line, "  s%u [", (unsigned)ctl.states);
    TEST_ASSERT_NULL_MESSAGE(strstr(text, line), "the .dot file has more states than the diagram");
}

static void test_the_graphviz_diagrams_in_docs_are_the_built_diagrams(void)
{
#ifdef LM_TEST_NO_FILES
    TEST_IGNORE_MESSAGE("reads docs/diagrams/*.dot: no file system on this target");
#endif
    TEST_ASSERT_EQUAL_INT(LM_OK, init_kind(&crawl, LM_CTRL_ASYNC, 0));
    check_dot("docs/diagrams/async_crawl.dot");
    TEST_ASSERT_EQUAL_INT(LM_OK, init_kind(&crawl, LM_CTRL_ASYNC_ROBUST, 0));
    check_dot("docs/diagrams/async_crawl_robust.dot");
}

static void test_role_and_signal_names_cover_every_value(void)
{
    TEST_ASSERT_EQUAL_STRING("AWAIT_LIFT", lm_async_role_name(LM_ASYNC_AWAIT_LIFT));
    TEST_ASSERT_EQUAL_STRING("TRANSFER", lm_async_role_name(LM_ASYNC_TRANSFER));
    TEST_ASSERT_EQUAL_STRING("AT_FORWARD_LIMIT", lm_async_role_name(LM_ASYNC_AT_FORWARD_LIMIT));
    TEST_ASSERT_EQUAL_STRING("?", lm_async_role_name(LM_ASYNC_ROLE_COUNT));
    TEST_ASSERT_EQUAL_STRING("h1", lm_async_signal_name(LM_ASYNC_SIG_H1));
    TEST_ASSERT_EQUAL_STRING("h2", lm_async_signal_name(LM_ASYNC_SIG_H2));
    TEST_ASSERT_EQUAL_STRING("h3", lm_async_signal_name(LM_ASYNC_SIG_H3));
    TEST_ASSERT_EQUAL_STRING("c", lm_async_signal_name(LM_ASYNC_SIG_CONTACT));
    TEST_ASSERT_EQUAL_STRING("?", lm_async_signal_name(LM_ASYNC_SIG_COUNT));
}

/* ------------------------------------------------------------------------------------------
 * A synthetic world for transition tests: each leg has an h-bit level 0..3 and a contact
 * bit, changed only in physically possible directions (support legs' levels rise, transfer
 * legs' levels fall), so the controller's supervision stays quiet. */

static uint8_t level[LM_GAIT_MAX_LEGS];
static bool contact[LM_GAIT_MAX_LEGS];

static void world_reset(void)
{
    /* Crawl, start of row 0: leg 1 just landed; legs 3, 2, 4 are further back, none at h2. */
    for (uint8_t i = 0; i < LM_GAIT_MAX_LEGS; i++) {
        level[i] = 1;
        contact[i] = true;
    }
    level[0] = 0;
}

static void world_to_fb(void)
{
    for (uint8_t i = 0; i < LM_GAIT_MAX_LEGS; i++) {
        fb[i].h1 = level[i] >= 1u;
        fb[i].h2 = level[i] >= 2u;
        fb[i].h3 = level[i] >= 3u;
        fb[i].contact = contact[i];
        fb[i].knee_lowered = contact[i];
        fb[i].knee_raised = !contact[i];
    }
}

static void satisfy(const lm_async_literal *l)
{
    uint8_t i = (uint8_t)(l->leg - 1u);
    switch ((lm_async_signal)l->signal) {
    case LM_ASYNC_SIG_H1:
    case LM_ASYNC_SIG_H2:
    case LM_ASYNC_SIG_H3: {
        uint8_t want = (uint8_t)(l->signal + 1u); /* h1 -> 1, h2 -> 2, h3 -> 3 */
        if (l->inverted) {
            if (level[i] >= want) { /* only transfer legs are asked for x': lower it */
                level[i] = (uint8_t)(want - 1u);
            }
        } else if (level[i] < want) {
            level[i] = want;
        }
        break;
    }
    case LM_ASYNC_SIG_CONTACT:
        contact[i] = !l->inverted;
        break;
    case LM_ASYNC_SIG_COUNT:
        break;
    }
}

static void step_at(uint32_t now_us)
{
    world_to_fb();
    lm_async_step(&ctl, fb, now_us, &out);
}

/* Satisfy the current state's condition (and, for the basic algorithm's TRANSFER, let the
 * transferring hip reach its forward limit first, as tau_r promises) and take one step. */
static void advance(uint32_t now_us)
{
    const lm_async_state *st = lm_async_get_diagram_state(&ctl, lm_async_get_state(&ctl));
    if (st->role == LM_ASYNC_TRANSFER) {
        level[st->leg - 1u] = 0;
    }
    for (uint8_t i = 0; i < st->literals; i++) {
        satisfy(&st->lit[i]);
    }
    step_at(now_us);
}

static uint32_t implied_skipped;

static void every_transition_needs_every_literal(const lm_gait *g, lm_ctrl_kind kind)
{
    implied_skipped = 0;
    TEST_ASSERT_EQUAL_INT(LM_OK, init_kind(g, kind, 0));
    const uint8_t states = ctl.states;
    /* Two turns round the diagram, so the last transition (back to 0) is taken from a
     * history like any other. */
    for (uint8_t target = 0; target < 2u * states; target++) {
        uint8_t s = (uint8_t)(target % states);
        const lm_async_state *st = lm_async_get_diagram_state(&ctl, s);
        for (uint8_t missing = 0; missing < st->literals; missing++) {
            char msg[48];
            snprintf(msg, sizeof msg, "state %u without literal %u", (unsigned)s,
                     (unsigned)missing);
            TEST_ASSERT_EQUAL_INT(LM_OK, init_kind(g, kind, 0));
            world_reset();
            for (uint8_t t = 0; t < target; t++) {
                advance(0);
            }
            TEST_ASSERT_EQUAL_UINT8_MESSAGE(s, lm_async_get_state(&ctl), msg);
            if (st->role == LM_ASYNC_TRANSFER && kind == LM_CTRL_ASYNC) {
                level[st->leg - 1u] = 0; /* the basic algorithm's premise: the hip is back */
            }
            for (uint8_t i = 0; i < st->literals; i++) {
                if (i != missing) {
                    satisfy(&st->lit[i]);
                }
            }
            /* Make the missing literal false: contact may be set either way; an h literal is
             * false on entry (a support leg's level cannot be lowered without a fault). */
            const lm_async_literal *m = &st->lit[missing];
            if (m->signal == LM_ASYNC_SIG_CONTACT) {
                contact[m->leg - 1u] = m->inverted;
            } else {
                uint8_t want = (uint8_t)(m->signal + 1u);
                uint8_t lv = level[m->leg - 1u];
                bool holds = m->inverted ? lv < want : lv >= want;
                if (holds && m->inverted) {
                    /* h2' and h3' follow from h1' in any plausible pattern (h3 -> h2 -> h1):
                     * with h1' satisfied they cannot be made false without a fault. */
                    implied_skipped++;
                    continue;
                }
                TEST_ASSERT_FALSE_MESSAGE(holds, msg);
            }
            step_at(0);
            TEST_ASSERT_EQUAL_UINT8_MESSAGE(s, lm_async_get_state(&ctl), msg);
            TEST_ASSERT_EQUAL_HEX32_MESSAGE(0, out.faults, msg);
            satisfy(&st->lit[missing]);
            step_at(0);
            TEST_ASSERT_EQUAL_UINT8_MESSAGE(st->next, lm_async_get_state(&ctl), msg);
            TEST_ASSERT_EQUAL_HEX32_MESSAGE(0, out.faults, msg);
        }
    }
}

static void test_crawl_async_every_transition_fires_only_when_its_whole_condition_holds(void)
{
    every_transition_needs_every_literal(&crawl, LM_CTRL_ASYNC);
    TEST_ASSERT_EQUAL_UINT32(0, implied_skipped);
}

static void test_crawl_robust_every_transition_fires_only_when_its_whole_condition_holds(void)
{
    every_transition_needs_every_literal(&crawl, LM_CTRL_ASYNC_ROBUST);
    /* h2_j' and h3_j' of the 4 TRANSFER states, on both turns round the diagram. */
    TEST_ASSERT_EQUAL_UINT32(16, implied_skipped);
}

static void test_wave6_every_transition_fires_only_when_its_whole_condition_holds(void)
{
    every_transition_needs_every_literal(&wave6, LM_CTRL_ASYNC);
    TEST_ASSERT_EQUAL_UINT32(0, implied_skipped);
    every_transition_needs_every_literal(&wave6, LM_CTRL_ASYNC_ROBUST);
    TEST_ASSERT_EQUAL_UINT32(24, implied_skipped); /* 2 per TRANSFER state, 6 of them, 2 turns */
}

static void test_overlapping_gait_every_transition_fires_only_when_its_whole_condition_holds(void)
{
    every_transition_needs_every_literal(&overlap4, LM_CTRL_ASYNC);
    TEST_ASSERT_EQUAL_UINT32(0, implied_skipped);
    every_transition_needs_every_literal(&overlap4, LM_CTRL_ASYNC_ROBUST);
    TEST_ASSERT_EQUAL_UINT32(16, implied_skipped);
}

static void test_each_state_outputs_its_row_its_hips_and_its_index_as_stage(void)
{
    static const char *const rows[8] = {"0000", "0001", "0000", "0100",
                                        "0000", "0010", "0000", "1000"};
    TEST_ASSERT_EQUAL_INT(LM_OK, init_kind(&crawl, LM_CTRL_ASYNC, 0));
    world_reset();
    step_at(0); /* the start state's outputs */
    for (uint8_t s = 0; s < 16u; s++) {
        char row[5], hips[5];
        const lm_async_state *st = lm_async_get_diagram_state(&ctl, lm_async_get_state(&ctl));
        render_row(out.state, 4, row);
        TEST_ASSERT_EQUAL_STRING(rows[s % 8u], row);
        TEST_ASSERT_EQUAL_UINT8(s % 8u, out.stage);
        for (uint8_t i = 0; i < 4; i++) {
            hips[i] = (char)('0' + (int)out.leg[i].hip);
        }
        hips[4] = '\0';
        char want[5];
        render_outputs(st, 4, want);
        TEST_ASSERT_EQUAL_STRING(want, hips);
        /* The knee machine raises exactly the transferring leg's foot. */
        for (uint8_t i = 0; i < 4; i++) {
            bool up = (out.state & (1u << i)) != 0u;
            if (up) {
                TEST_ASSERT_EQUAL_INT(LM_JOINT_FORWARD, out.leg[i].knee);
            } else {
                TEST_ASSERT_NOT_EQUAL(LM_JOINT_FORWARD, out.leg[i].knee);
            }
        }
        advance(0);
    }
    TEST_ASSERT_EQUAL_UINT32(16, ctl.transitions);
    TEST_ASSERT_EQUAL_UINT32(2, ctl.cycles);
}

static void test_sequencing_uses_no_clock_time_may_stand_still_or_jump(void)
{
    /* Two full cycles with the clock frozen at one instant, then two more with the clock
     * jumping by almost the shortest timeout between steps: the same states in the same
     * order, and no transition without a change in the feedback. */
    TEST_ASSERT_EQUAL_INT(LM_OK, init_kind(&crawl, LM_CTRL_ASYNC_ROBUST, 123456u));
    world_reset();
    for (uint8_t t = 0; t < 24u; t++) {
        uint8_t before = lm_async_get_state(&ctl);
        advance(123456u);
        TEST_ASSERT_EQUAL_UINT8(ctl.state[before].next, lm_async_get_state(&ctl));
    }
    uint32_t now = 123456u;
    for (uint8_t t = 0; t < 24u; t++) {
        uint8_t before = lm_async_get_state(&ctl);
        step_at(now); /* nothing changed in the world: no transition, however late */
        TEST_ASSERT_EQUAL_HEX32(0, out.faults);
        TEST_ASSERT_EQUAL_UINT8(before, lm_async_get_state(&ctl));
        advance(now);
        TEST_ASSERT_EQUAL_HEX32(0, out.faults);
        TEST_ASSERT_EQUAL_UINT8(ctl.state[before].next, lm_async_get_state(&ctl));
        now += cfg.knee_timeout_us - 1000u; /* just inside every timeout (the knee's is least) */
    }
    TEST_ASSERT_EQUAL_HEX32(0, out.faults);
    TEST_ASSERT_EQUAL_UINT32(4, ctl.cycles);
}

/* ------------------------------------------------------------------------------------------
 * Closed loop with the kinematic leg model, 1 ms steps. */

typedef void (*rate_plan)(uint32_t now_ms);

static uint32_t run_ms;
static uint32_t fault_bits;
static uint8_t fault_leg;
static uint32_t fault_ms;

static void closed_loop(const lm_gait *g, lm_ctrl_kind kind, uint32_t ms, rate_plan plan,
                        bool confirm_contact, uint32_t knee_timeout_us)
{
    leg_model_init(&model, g->legs);
    TEST_ASSERT_TRUE(leg_model_place_from_gait(&model, g));
    lm_async_default_config(&cfg, kind);
    cfg.confirm_contact = confirm_contact;
    cfg.knee_timeout_us = knee_timeout_us;
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_async_init(&ctl, g, &cfg, 0, NULL));
    leg_model_seq_reset(&seq);
    fault_bits = 0;
    fault_leg = 0;
    fault_ms = 0;
    for (run_ms = 0; run_ms < ms; run_ms++) {
        if (plan != NULL) {
            plan(run_ms);
        }
        leg_model_feedback_all(&model, fb);
        lm_async_step(&ctl, fb, run_ms * 1000u, &out);
        if (out.faults != 0u && fault_bits == 0u) {
            fault_bits = out.faults;
            fault_leg = out.fault_leg;
            fault_ms = run_ms;
        }
        for (uint8_t i = 1; i <= g->legs; i++) {
            leg_model_command(&model, i, out.leg[i - 1u]);
        }
        leg_model_step(&model, 1000u);
        leg_model_seq_observe(&seq, leg_model_contact_row(&model), run_ms * 1000u);
    }
}

/* The observed (contact) sequence is exactly G's rows, in order, from row 0, for at least
 * `cycles` cycles, and no fault was raised. */
static void assert_gait_observed(const lm_gait *g, uint32_t cycles)
{
    uint32_t bad = 0;
    char msg[96];
    snprintf(msg, sizeof msg, "faults 0x%lx leg %u at %lu ms; %lu rows seen",
             (unsigned long)fault_bits, (unsigned)fault_leg, (unsigned long)fault_ms,
             (unsigned long)seq.count);
    TEST_ASSERT_EQUAL_HEX32_MESSAGE(0, fault_bits, msg);
    TEST_ASSERT_EQUAL_HEX8_MESSAGE(g->row[0], seq.row[0], msg);
    bool ok = leg_model_seq_matches(&seq, 0, g, cycles, &bad);
    if (!ok) {
        snprintf(msg, sizeof msg, "row %lu of the observed sequence is 0x%x", (unsigned long)bad,
                 bad < seq.count ? (unsigned)seq.row[bad] : 0u);
    }
    TEST_ASSERT_TRUE_MESSAGE(ok, msg);
    /* The whole recording, not only its first cycles, is the gait. */
    uint32_t whole = seq.count / g->rows;
    TEST_ASSERT_TRUE(leg_model_seq_matches(&seq, 0, g, whole, NULL));
    TEST_ASSERT_EQUAL_UINT32(0, seq.dropped);
}

static double uniform_scale;
static void plan_uniform(uint32_t now_ms)
{
    if (now_ms == 0u) {
        for (uint8_t i = 1; i <= model.legs; i++) {
            leg_model_set_rate_scale(&model, i, uniform_scale);
        }
    }
}

static void test_crawl_async_at_nominal_rate_walks_fig1_sequence(void)
{
    uniform_scale = 1.0;
    closed_loop(&crawl, LM_CTRL_ASYNC, 7000, plan_uniform, true, LM_KNEE_TIMEOUT_US);
    assert_gait_observed(&crawl, 5);
    /* 1.2 s per cycle at rate 1 (11 units of 100 ms support + the transfer window). */
    TEST_ASSERT_INT_WITHIN(1, 5, (int)ctl.cycles);
}

static void test_crawl_async_at_half_rate_walks_fig1_sequence(void)
{
    uniform_scale = 0.5;
    closed_loop(&crawl, LM_CTRL_ASYNC, 14000, plan_uniform, true, LM_KNEE_TIMEOUT_US);
    assert_gait_observed(&crawl, 5);
}

static void test_crawl_async_at_double_rate_walks_fig1_sequence(void)
{
    uniform_scale = 2.0;
    closed_loop(&crawl, LM_CTRL_ASYNC, 4000, plan_uniform, true, LM_KNEE_TIMEOUT_US);
    assert_gait_observed(&crawl, 5);
}

/* The basic algorithm's premise for the crawl: a leg's support stroke plus its return must
 * fit in the time its predecessors take to reach h2 one after another (3 time units each,
 * at their own rates): 11/w_j + 0.5/f_j < 3/w_1 + 3/w_2 + 3/w_3 + 3/w_4 (units of 100 ms,
 * w rearward and f forward rate scales).  Rates 0.97, 1.05, 1.0, 1.03 with returns 3x
 * faster satisfy it for every leg (slowest leg 1: 11.17/0.97 = 11.51 < 11.86). */
static void plan_different_rates(uint32_t now_ms)
{
    static const double s[4] = {0.97, 1.05, 1.0, 1.03};
    if (now_ms == 0u) {
        for (uint8_t i = 0; i < 4; i++) {
            leg_model_set_hip_scales(&model, (uint8_t)(i + 1u), s[i], 3.0 * s[i]);
        }
    }
}

static void test_crawl_async_with_each_leg_at_a_different_rate_walks_fig1_sequence(void)
{
    closed_loop(&crawl, LM_CTRL_ASYNC, 9000, plan_different_rates, true, LM_KNEE_TIMEOUT_US);
    assert_gait_observed(&crawl, 5);
}

/* Every 250 ms every leg gets a new rate between 0.6 and 1.6 (a fixed pseudo-random plan:
 * legs speed up and slow down independently, mid-stroke). */
static uint32_t lcg;
static double next_scale(double lo, double hi)
{
    lcg = lcg * 1664525u + 1013904223u;
    return lo + (hi - lo) * (double)(lcg >> 8) / (double)(1u << 24);
}

static void plan_changing(uint32_t now_ms)
{
    if (now_ms == 0u) {
        lcg = 12345u;
    }
    if (now_ms % 250u == 0u) {
        for (uint8_t i = 1; i <= model.legs; i++) {
            leg_model_set_rate_scale(&model, i, next_scale(0.6, 1.6));
        }
    }
}

/* Every 130 ms all legs change rate together, to a new rate between 0.4x and 2.5x. */
static void plan_common_changing(uint32_t now_ms)
{
    if (now_ms == 0u) {
        lcg = 4242u;
    }
    if (now_ms % 130u == 0u) {
        double r = next_scale(0.4, 2.5);
        for (uint8_t i = 1; i <= model.legs; i++) {
            leg_model_set_rate_scale(&model, i, r);
        }
    }
}

static void test_crawl_async_with_the_rate_changing_mid_run_walks_fig1_sequence(void)
{
    closed_loop(&crawl, LM_CTRL_ASYNC, 12000, plan_common_changing, true, LM_KNEE_TIMEOUT_US);
    assert_gait_observed(&crawl, 5);
}

/* Every 200 ms each leg gets its own new rate within the premise's tolerance (0.98x..1.02x
 * rearward, returns at 3x). */
static void plan_mild_changing(uint32_t now_ms)
{
    if (now_ms == 0u) {
        lcg = 99u;
    }
    if (now_ms % 200u == 0u) {
        for (uint8_t i = 1; i <= model.legs; i++) {
            double r = next_scale(0.98, 1.02);
            leg_model_set_hip_scales(&model, i, r, 3.0 * r);
        }
    }
}

static void test_crawl_async_with_each_leg_changing_rate_mid_run_walks_fig1_sequence(void)
{
    closed_loop(&crawl, LM_CTRL_ASYNC, 9000, plan_mild_changing, true, LM_KNEE_TIMEOUT_US);
    assert_gait_observed(&crawl, 5);
}

static void test_crawl_robust_with_each_leg_changing_rate_mid_run_walks_fig1_sequence(void)
{
    closed_loop(&crawl, LM_CTRL_ASYNC_ROBUST, 12000, plan_changing, true, LM_KNEE_TIMEOUT_US);
    assert_gait_observed(&crawl, 5);
}

static void plan_wild(uint32_t now_ms)
{
    if (now_ms == 0u) {
        lcg = 777u;
    }
    if (now_ms % 170u == 0u) {
        for (uint8_t i = 1; i <= model.legs; i++) {
            double r = next_scale(0.25, 3.0);
            leg_model_set_hip_scales(&model, i, r, next_scale(0.02, 3.0));
        }
    }
}

static void test_crawl_robust_with_wild_independent_rates_walks_fig1_sequence(void)
{
    /* Rearward 0.25x..3x and forward 0.02x..3x per leg, changed every 170 ms: support often
     * begins less than tau_r after the transfer began; the robust algorithm waits. */
    closed_loop(&crawl, LM_CTRL_ASYNC_ROBUST, 20000, plan_wild, true, LM_KNEE_TIMEOUT_US);
    assert_gait_observed(&crawl, 5);
}

static void test_crawl_robust_at_half_nominal_and_double_rate_walks_fig1_sequence(void)
{
    static const double scales[3] = {0.5, 1.0, 2.0};
    for (uint8_t k = 0; k < 3; k++) {
        uniform_scale = scales[k];
        closed_loop(&crawl, LM_CTRL_ASYNC_ROBUST, (uint32_t)(7000.0 / scales[k]), plan_uniform,
                    true, LM_KNEE_TIMEOUT_US);
        assert_gait_observed(&crawl, 5);
    }
}

/* Legs 1 and 3 turn twice as fast as legs 2 and 4, and the transfers are slow (forward at
 * 0.08x: 625 ms to return): the basic algorithm's premise fails. */
static void plan_tau_r_violated(uint32_t now_ms)
{
    if (now_ms == 0u) {
        for (uint8_t i = 1; i <= 4; i++) {
            leg_model_set_hip_scales(&model, i, (i % 2u) ? 2.0 : 1.0, 0.08);
        }
    }
}

static void test_violating_tau_r_stops_the_basic_algorithm_with_transfer_too_short(void)
{
    closed_loop(&crawl, LM_CTRL_ASYNC, 6000, plan_tau_r_violated, true, LM_KNEE_TIMEOUT_US);
    TEST_ASSERT_EQUAL_HEX32(LM_FAULT_BIT(LM_FAULT_TRANSFER_TOO_SHORT), fault_bits);
    /* The first transfer is leg 4's: leg 1 reaches h2 while leg 4 is still swinging. */
    TEST_ASSERT_EQUAL_UINT8(4, fault_leg);
    TEST_ASSERT_TRUE(ctl.halted);
    TEST_ASSERT_FALSE(leg_model_seq_matches(&seq, 0, &crawl, 2, NULL));
    /* Halted: hips locked, feet down. */
    for (uint8_t i = 0; i < 4; i++) {
        TEST_ASSERT_EQUAL_INT(LM_JOINT_LOCKED, out.leg[i].hip);
    }
    TEST_ASSERT_EQUAL_HEX8(0x0, leg_model_contact_row(&model));
}

static void test_violating_tau_r_does_not_disturb_the_robust_algorithm(void)
{
    closed_loop(&crawl, LM_CTRL_ASYNC_ROBUST, 15000, plan_tau_r_violated, true,
                LM_KNEE_TIMEOUT_US);
    assert_gait_observed(&crawl, 5);
}

static void test_six_leg_wave_gait_walks_its_sequence_with_both_algorithms(void)
{
    uniform_scale = 1.0;
    closed_loop(&wave6, LM_CTRL_ASYNC, 8000, plan_uniform, true, LM_KNEE_TIMEOUT_US);
    assert_gait_observed(&wave6, 4);
    closed_loop(&wave6, LM_CTRL_ASYNC_ROBUST, 12000, plan_changing, true, LM_KNEE_TIMEOUT_US);
    assert_gait_observed(&wave6, 4);
    TEST_ASSERT_EQUAL_UINT8(18, ctl.states);
}

static void test_overlapping_connected_gait_walks_its_sequence(void)
{
    uniform_scale = 1.0;
    closed_loop(&overlap4, LM_CTRL_ASYNC, 8000, plan_uniform, true, LM_KNEE_TIMEOUT_US);
    assert_gait_observed(&overlap4, 4);
    closed_loop(&overlap4, LM_CTRL_ASYNC_ROBUST, 12000, plan_wild, true, LM_KNEE_TIMEOUT_US);
    assert_gait_observed(&overlap4, 4);
}

/* Leg 4 turns twice as fast as the others in support: it reaches h3 and waits there for
 * its turn, so its lift condition already holds when leg 1 is told to land. */
static void plan_fast_leg4(uint32_t now_ms)
{
    if (now_ms == 0u) {
        leg_model_set_hip_scales(&model, 4, 2.0, 1.0);
    }
}

static void test_contact_confirmation_keeps_the_sequence_when_a_leg_waits_to_lift(void)
{
    /* Without the interlock leg 4 lifts in the step after leg 1 is told to land, while
     * leg 1's knee is still lowering: the observed sequence shows 1001 (legs 1 and 4 up),
     * which is not a crawl row.  With it, leg 4 waits for c_1. */
    closed_loop(&crawl, LM_CTRL_ASYNC_ROBUST, 8000, plan_fast_leg4, false, LM_KNEE_TIMEOUT_US);
    uint32_t bad = 0;
    TEST_ASSERT_FALSE(leg_model_seq_matches(&seq, 0, &crawl, 2, &bad));
    TEST_ASSERT_EQUAL_HEX8(0x9, seq.row[bad]);
    closed_loop(&crawl, LM_CTRL_ASYNC_ROBUST, 8000, plan_fast_leg4, true, LM_KNEE_TIMEOUT_US);
    assert_gait_observed(&crawl, 5);
}

/* ------------------------------------------------------------------------------------------
 * Refusals. */

static void test_init_refuses_a_controller_kind_that_is_not_asynchronous(void)
{
    lm_async_default_config(&cfg, LM_CTRL_SYNC);
    TEST_ASSERT_EQUAL_INT(LM_E_ASYNC_KIND, lm_async_init(&ctl, &crawl, &cfg, 0, NULL));
    cfg.kind = LM_CTRL_COMBINATIONAL;
    TEST_ASSERT_EQUAL_INT(LM_E_ASYNC_KIND, lm_async_init(&ctl, &crawl, &cfg, 0, NULL));
}

static void test_init_refuses_null_pointers_and_zero_timeouts(void)
{
    lm_async_default_config(&cfg, LM_CTRL_ASYNC);
    TEST_ASSERT_EQUAL_INT(LM_E_NULL, lm_async_init(NULL, &crawl, &cfg, 0, NULL));
    TEST_ASSERT_EQUAL_INT(LM_E_NULL, lm_async_init(&ctl, NULL, &cfg, 0, NULL));
    TEST_ASSERT_EQUAL_INT(LM_E_NULL, lm_async_init(&ctl, &crawl, NULL, 0, NULL));
    cfg.transfer_timeout_us = 0;
    TEST_ASSERT_EQUAL_INT(LM_E_ZERO_DURATION, lm_async_init(&ctl, &crawl, &cfg, 0, NULL));
    lm_async_default_config(&cfg, LM_CTRL_ASYNC);
    cfg.state_timeout_us = 0;
    TEST_ASSERT_EQUAL_INT(LM_E_ZERO_DURATION, lm_async_init(&ctl, &crawl, &cfg, 0, NULL));
    lm_async_default_config(&cfg, LM_CTRL_ASYNC);
    cfg.knee_timeout_us = 0;
    TEST_ASSERT_EQUAL_INT(LM_E_ZERO_DURATION, lm_async_init(&ctl, &crawl, &cfg, 0, NULL));
}

static void test_init_passes_on_the_gait_validation_error_and_where(void)
{
    lm_gait g = crawl;
    g.row[2] = 0x8; /* rows 1 and 2 equal */
    lm_gait_where w;
    lm_async_default_config(&cfg, LM_CTRL_ASYNC);
    TEST_ASSERT_EQUAL_INT(LM_E_EQUAL_NEIGHBOURS, lm_async_init(&ctl, &g, &cfg, 0, &w));
    TEST_ASSERT_EQUAL_UINT8(2, w.row);
}

static void test_init_refuses_a_one_legged_gait(void)
{
    lm_gait g = {.legs = 1, .rows = 2, .row = {0x0, 0x1}, .duration = {3, 1}};
    TEST_ASSERT_EQUAL_INT(LM_E_ASYNC_LEGS, init_kind(&g, LM_CTRL_ASYNC_ROBUST, 0));
}

static void test_init_refuses_the_trot_because_it_is_not_connected(void)
{
    /* Equation (6): 0110, 1001 -- all four legs change at once. */
    lm_gait g = {.legs = 4, .rows = 2, .row = {0x6, 0x9}, .duration = {1, 1}};
    lm_gait_where w;
    lm_async_default_config(&cfg, LM_CTRL_ASYNC);
    TEST_ASSERT_EQUAL_INT(LM_E_ASYNC_NOT_CONNECTED, lm_async_init(&ctl, &g, &cfg, 0, &w));
    TEST_ASSERT_EQUAL_UINT8(1, w.row);
    /* Equation (7), the four-state slow trot: rows 1 and 2 differ in two legs. */
    lm_gait g7 = {.legs = 4, .rows = 4, .row = {0x0, 0x6, 0x0, 0x9}, .duration = {1, 1, 1, 1}};
    TEST_ASSERT_EQUAL_INT(LM_E_ASYNC_NOT_CONNECTED, lm_async_init(&ctl, &g7, &cfg, 0, &w));
    TEST_ASSERT_EQUAL_UINT8(1, w.row);
}

static void test_init_refuses_a_gait_where_no_support_leg_can_mark_a_landing(void)
{
    /* Two legs, 00 01 11 10 (strings leg 1 first: 00, 01, 11, 10 = bits 0, 2, 3, 1): leg 2
     * lifts, leg 1 lifts, leg 2 lands while leg 1 -- the leg that landed before it -- is
     * still raised. */
    lm_gait g = {.legs = 2, .rows = 4, .row = {0x0, 0x2, 0x3, 0x1}, .duration = {1, 1, 1, 1}};
    lm_gait_where w;
    lm_async_default_config(&cfg, LM_CTRL_ASYNC);
    TEST_ASSERT_EQUAL_INT(LM_E_ASYNC_NO_SENSOR, lm_async_init(&ctl, &g, &cfg, 0, &w));
    TEST_ASSERT_EQUAL_UINT8(2, w.row);
    TEST_ASSERT_EQUAL_UINT8(2, w.leg);
}

static void test_error_names_of_the_async_refusals_are_distinct(void)
{
    TEST_ASSERT_NOT_EQUAL(0, strcmp(lm_err_name(LM_E_ASYNC_KIND), lm_err_name(LM_E_ASYNC_LEGS)));
    TEST_ASSERT_NOT_EQUAL(0, strcmp(lm_err_name(LM_E_ASYNC_NOT_CONNECTED),
                                    lm_err_name(LM_E_ASYNC_NO_SENSOR)));
    TEST_ASSERT_NOT_EQUAL(0, strcmp("unknown error", lm_err_name(LM_E_ASYNC_NO_SENSOR)));
}

/* ------------------------------------------------------------------------------------------
 * Fault paths.  Each starts from the crawl's state 0 with a plausible world. */

static void start_basic(void)
{
    TEST_ASSERT_EQUAL_INT(LM_OK, init_kind(&crawl, LM_CTRL_ASYNC, 0));
    world_reset();
    step_at(0);
    TEST_ASSERT_EQUAL_HEX32(0, out.faults);
}

static void assert_halted_safe(void)
{
    TEST_ASSERT_TRUE(ctl.halted);
    TEST_ASSERT_EQUAL_HEX8(0, out.state);
    for (uint8_t i = 0; i < 4; i++) {
        TEST_ASSERT_EQUAL_INT(LM_JOINT_LOCKED, out.leg[i].hip);
        TEST_ASSERT_NOT_EQUAL(LM_JOINT_FORWARD, out.leg[i].knee);
    }
}

static void test_h3_without_h2_faults_and_halts(void)
{
    start_basic();
    fb[2].h1 = true;
    fb[2].h2 = false;
    fb[2].h3 = true;
    lm_async_step(&ctl, fb, 1000, &out);
    TEST_ASSERT_EQUAL_HEX32(LM_FAULT_BIT(LM_FAULT_H3_WITHOUT_H2), out.faults);
    TEST_ASSERT_EQUAL_UINT8(3, out.fault_leg);
    assert_halted_safe();
}

static void test_h2_without_h1_faults_too(void)
{
    start_basic();
    fb[1].h1 = false;
    fb[1].h2 = true;
    fb[1].h3 = false;
    lm_async_step(&ctl, fb, 1000, &out);
    TEST_ASSERT_EQUAL_HEX32(LM_FAULT_BIT(LM_FAULT_H3_WITHOUT_H2), out.faults);
    TEST_ASSERT_EQUAL_UINT8(2, out.fault_leg);
}

static void test_h_bits_falling_during_support_fault_as_backwards(void)
{
    start_basic();
    level[1] = 2;
    step_at(1000);
    TEST_ASSERT_EQUAL_HEX32(0, out.faults);
    level[1] = 1; /* leg 2, commanded rearward, went forward past h2 */
    step_at(2000);
    TEST_ASSERT_EQUAL_HEX32(LM_FAULT_BIT(LM_FAULT_HBITS_BACKWARDS), out.faults);
    TEST_ASSERT_EQUAL_UINT8(2, out.fault_leg);
    assert_halted_safe();
}

static void test_a_transferring_hip_moving_rearward_is_a_sequence_fault(void)
{
    start_basic();
    advance(1000); /* leg 4 lifts: hip forward from level 3 */
    TEST_ASSERT_EQUAL_UINT8(1, lm_async_get_state(&ctl));
    level[3] = 1;
    contact[3] = false;
    step_at(2000);
    TEST_ASSERT_EQUAL_HEX32(0, out.faults);
    level[3] = 2;
    step_at(3000);
    TEST_ASSERT_EQUAL_HEX32(LM_FAULT_BIT(LM_FAULT_SEQUENCE), out.faults);
    TEST_ASSERT_EQUAL_UINT8(4, out.fault_leg);
}

static void test_a_locked_hip_that_moves_is_a_sequence_fault(void)
{
    TEST_ASSERT_EQUAL_INT(LM_OK, init_kind(&crawl, LM_CTRL_ASYNC_ROBUST, 0));
    world_reset();
    advance(0);
    advance(0); /* leg 4 at its forward limit, hip locked (state 2) */
    TEST_ASSERT_EQUAL_UINT8(2, lm_async_get_state(&ctl));
    TEST_ASSERT_EQUAL_INT(LM_JOINT_LOCKED, out.leg[3].hip);
    step_at(1000);
    TEST_ASSERT_EQUAL_HEX32(0, out.faults);
    level[3] = 1;
    step_at(2000);
    TEST_ASSERT_EQUAL_HEX32(LM_FAULT_BIT(LM_FAULT_SEQUENCE), out.faults);
    TEST_ASSERT_EQUAL_UINT8(4, out.fault_leg);
}

static void test_waiting_longer_than_the_state_timeout_is_a_sequence_fault_naming_the_awaited_leg(void)
{
    start_basic();
    step_at(LM_ASYNC_STATE_TIMEOUT_US); /* exactly the timeout: still fine */
    TEST_ASSERT_EQUAL_HEX32(0, out.faults);
    step_at(LM_ASYNC_STATE_TIMEOUT_US + 1u);
    TEST_ASSERT_EQUAL_HEX32(LM_FAULT_BIT(LM_FAULT_SEQUENCE), out.faults);
    TEST_ASSERT_EQUAL_UINT8(4, out.fault_leg); /* state 0 waits for leg 4's h3 */
    assert_halted_safe();
}

static void test_a_transfer_that_never_reaches_the_forward_limit_times_out(void)
{
    start_basic();
    advance(5000); /* leg 4 lifts at 5 ms */
    level[3] = 1;  /* ... and gets stuck short of the forward limit */
    contact[3] = false;
    step_at(5000u + LM_TRANSFER_TIMEOUT_US);
    TEST_ASSERT_EQUAL_HEX32(0, out.faults);
    step_at(5001u + LM_TRANSFER_TIMEOUT_US);
    TEST_ASSERT_EQUAL_HEX32(LM_FAULT_BIT(LM_FAULT_TRANSFER_TIMEOUT), out.faults);
    TEST_ASSERT_EQUAL_UINT8(4, out.fault_leg);
}

static void test_support_commanded_before_the_hip_returned_is_transfer_too_short(void)
{
    start_basic();
    advance(1000); /* leg 4 lifts */
    level[3] = 1;  /* still short of the forward limit ... */
    contact[3] = false;
    level[0] = 2; /* ... when leg 1 reaches h2 */
    step_at(2000);
    TEST_ASSERT_EQUAL_HEX32(LM_FAULT_BIT(LM_FAULT_TRANSFER_TOO_SHORT), out.faults);
    TEST_ASSERT_EQUAL_UINT8(4, out.fault_leg);
    TEST_ASSERT_EQUAL_UINT8(1, lm_async_get_state(&ctl)); /* the transition was not taken */
    assert_halted_safe();
}

static void test_the_robust_algorithm_waits_instead_of_faulting(void)
{
    TEST_ASSERT_EQUAL_INT(LM_OK, init_kind(&crawl, LM_CTRL_ASYNC_ROBUST, 0));
    world_reset();
    advance(1000); /* leg 4 lifts */
    level[3] = 1;
    contact[3] = false;
    level[0] = 2; /* leg 1 at h2 already */
    step_at(2000);
    TEST_ASSERT_EQUAL_HEX32(0, out.faults);
    TEST_ASSERT_EQUAL_UINT8(1, lm_async_get_state(&ctl));
    TEST_ASSERT_EQUAL_INT(LM_JOINT_FORWARD, out.leg[3].hip);
    level[3] = 0;
    step_at(3000);
    TEST_ASSERT_EQUAL_UINT8(2, lm_async_get_state(&ctl));
    TEST_ASSERT_EQUAL_INT(LM_JOINT_LOCKED, out.leg[3].hip);
    TEST_ASSERT_EQUAL_HEX8(0x8, out.state); /* still transferring: foot up */
    step_at(4000);
    TEST_ASSERT_EQUAL_UINT8(3, lm_async_get_state(&ctl));
    TEST_ASSERT_EQUAL_INT(LM_JOINT_REARWARD, out.leg[3].hip);
}

static void test_a_knee_that_does_not_reach_its_limit_faults_and_halts(void)
{
    start_basic();
    advance(1000); /* leg 4 lifts: its knee starts raising */
    level[3] = 0;
    contact[3] = false;
    world_to_fb();
    fb[3].knee_raised = false; /* the knee never reaches the raised limit */
    lm_async_step(&ctl, fb, 1000u + LM_KNEE_TIMEOUT_US, &out);
    TEST_ASSERT_EQUAL_HEX32(0, out.faults);
    lm_async_step(&ctl, fb, 1001u + LM_KNEE_TIMEOUT_US, &out);
    TEST_ASSERT_EQUAL_HEX32(LM_FAULT_BIT(LM_FAULT_KNEE_TIMEOUT), out.faults);
    TEST_ASSERT_EQUAL_UINT8(4, out.fault_leg);
    TEST_ASSERT_TRUE(ctl.halted);
    for (uint8_t i = 0; i < 4; i++) {
        TEST_ASSERT_EQUAL_INT(LM_JOINT_LOCKED, out.leg[i].hip);
    }
}

static void test_a_halted_controller_takes_no_transition_and_lowers_every_foot(void)
{
    start_basic();
    advance(1000); /* leg 4 lifts */
    contact[3] = false;
    level[3] = 2;
    step_at(2000);
    level[3] = 3; /* rearward while commanded forward */
    step_at(3000);
    TEST_ASSERT_TRUE(ctl.halted);
    /* The world now satisfies every condition: nothing moves any more, no new reports. */
    for (uint8_t t = 0; t < 8u; t++) {
        advance(4000u + t);
        TEST_ASSERT_EQUAL_UINT8(1, lm_async_get_state(&ctl));
        TEST_ASSERT_EQUAL_HEX32(0, out.faults);
    }
    /* Leg 4's foot (raised) is lowered, then its knee is locked once it is down. */
    contact[3] = false;
    world_to_fb();
    lm_async_step(&ctl, fb, 5000, &out);
    TEST_ASSERT_EQUAL_INT(LM_JOINT_REARWARD, out.leg[3].knee);
    contact[3] = true;
    world_to_fb();
    lm_async_step(&ctl, fb, 6000, &out);
    TEST_ASSERT_EQUAL_INT(LM_JOINT_LOCKED, out.leg[3].knee);
    assert_halted_safe();
}

static void test_a_corrupted_state_index_halts_with_everything_locked(void)
{
    start_basic();
    ctl.current = 200;
    lm_async_step(&ctl, fb, 1000, &out);
    TEST_ASSERT_EQUAL_HEX32(LM_FAULT_BIT(LM_FAULT_SEQUENCE), out.faults);
    TEST_ASSERT_TRUE(ctl.halted);
    for (uint8_t i = 0; i < 4; i++) {
        TEST_ASSERT_EQUAL_INT(LM_JOINT_LOCKED, out.leg[i].hip);
        TEST_ASSERT_EQUAL_INT(LM_JOINT_LOCKED, out.leg[i].knee);
    }
    lm_async_step(&ctl, fb, 2000, &out);
    TEST_ASSERT_EQUAL_HEX32(0, out.faults); /* reported once */
}

static void test_init_again_recovers_from_a_halt(void)
{
    start_basic();
    fb[0].h2 = true; /* h2 without h1 */
    lm_async_step(&ctl, fb, 1000, &out);
    TEST_ASSERT_TRUE(ctl.halted);
    TEST_ASSERT_EQUAL_INT(LM_OK, init_kind(&crawl, LM_CTRL_ASYNC, 2000));
    TEST_ASSERT_FALSE(ctl.halted);
    world_reset();
    advance(3000);
    TEST_ASSERT_EQUAL_UINT8(1, lm_async_get_state(&ctl));
    TEST_ASSERT_EQUAL_HEX32(0, out.faults);
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_crawl_async_diagram_is_the_derived_eight_state_table);
    RUN_TEST(test_crawl_robust_diagram_adds_a_locked_forward_limit_state_per_landing);
    RUN_TEST(test_without_contact_confirmation_conditions_are_pure_h_bits);
    RUN_TEST(test_overlapping_connected_gait_diagram_uses_the_previous_landing_leg);
    RUN_TEST(test_the_graphviz_diagrams_in_docs_are_the_built_diagrams);
    RUN_TEST(test_role_and_signal_names_cover_every_value);
    RUN_TEST(test_crawl_async_every_transition_fires_only_when_its_whole_condition_holds);
    RUN_TEST(test_crawl_robust_every_transition_fires_only_when_its_whole_condition_holds);
    RUN_TEST(test_wave6_every_transition_fires_only_when_its_whole_condition_holds);
    RUN_TEST(test_overlapping_gait_every_transition_fires_only_when_its_whole_condition_holds);
    RUN_TEST(test_each_state_outputs_its_row_its_hips_and_its_index_as_stage);
    RUN_TEST(test_sequencing_uses_no_clock_time_may_stand_still_or_jump);
    RUN_TEST(test_crawl_async_at_nominal_rate_walks_fig1_sequence);
    RUN_TEST(test_crawl_async_at_half_rate_walks_fig1_sequence);
    RUN_TEST(test_crawl_async_at_double_rate_walks_fig1_sequence);
    RUN_TEST(test_crawl_async_with_each_leg_at_a_different_rate_walks_fig1_sequence);
    RUN_TEST(test_crawl_async_with_the_rate_changing_mid_run_walks_fig1_sequence);
    RUN_TEST(test_crawl_async_with_each_leg_changing_rate_mid_run_walks_fig1_sequence);
    RUN_TEST(test_crawl_robust_with_each_leg_changing_rate_mid_run_walks_fig1_sequence);
    RUN_TEST(test_crawl_robust_with_wild_independent_rates_walks_fig1_sequence);
    RUN_TEST(test_crawl_robust_at_half_nominal_and_double_rate_walks_fig1_sequence);
    RUN_TEST(test_violating_tau_r_stops_the_basic_algorithm_with_transfer_too_short);
    RUN_TEST(test_violating_tau_r_does_not_disturb_the_robust_algorithm);
    RUN_TEST(test_six_leg_wave_gait_walks_its_sequence_with_both_algorithms);
    RUN_TEST(test_overlapping_connected_gait_walks_its_sequence);
    RUN_TEST(test_contact_confirmation_keeps_the_sequence_when_a_leg_waits_to_lift);
    RUN_TEST(test_init_refuses_a_controller_kind_that_is_not_asynchronous);
    RUN_TEST(test_init_refuses_null_pointers_and_zero_timeouts);
    RUN_TEST(test_init_passes_on_the_gait_validation_error_and_where);
    RUN_TEST(test_init_refuses_a_one_legged_gait);
    RUN_TEST(test_init_refuses_the_trot_because_it_is_not_connected);
    RUN_TEST(test_init_refuses_a_gait_where_no_support_leg_can_mark_a_landing);
    RUN_TEST(test_error_names_of_the_async_refusals_are_distinct);
    RUN_TEST(test_h3_without_h2_faults_and_halts);
    RUN_TEST(test_h2_without_h1_faults_too);
    RUN_TEST(test_h_bits_falling_during_support_fault_as_backwards);
    RUN_TEST(test_a_transferring_hip_moving_rearward_is_a_sequence_fault);
    RUN_TEST(test_a_locked_hip_that_moves_is_a_sequence_fault);
    RUN_TEST(test_waiting_longer_than_the_state_timeout_is_a_sequence_fault_naming_the_awaited_leg);
    RUN_TEST(test_a_transfer_that_never_reaches_the_forward_limit_times_out);
    RUN_TEST(test_support_commanded_before_the_hip_returned_is_transfer_too_short);
    RUN_TEST(test_the_robust_algorithm_waits_instead_of_faulting);
    RUN_TEST(test_a_knee_that_does_not_reach_its_limit_faults_and_halts);
    RUN_TEST(test_a_halted_controller_takes_no_transition_and_lowers_every_foot);
    RUN_TEST(test_a_corrupted_state_index_halts_with_everything_locked);
    RUN_TEST(test_init_again_recovers_from_a_halt);
    return UNITY_END();
}

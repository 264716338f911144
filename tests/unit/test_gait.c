/*
 * Unity tests of the gait-theory core (firmware/src/gait.c).
 *
 * Most cases come from tests/vectors/theory.json (generated into theory_vectors.h), which
 * pytest runs through the Python implementation too, so the two can never drift.  The
 * hand-written cases below cover what JSON cannot express (row bits beyond k, overflow,
 * NULL pointers) and check the paper's worked examples once more by name.
 */
#include <stdio.h>
#include <string.h>

#include "hal_fake.h"
#include "locomata/gait.h"
#include "theory_vectors.h"
#include "test_build.h"
#include "unity.h"

void setUp(void)
{
    hal_fake_reset();
}

void tearDown(void)
{
}

static lm_gait crawl(void)
{
    /* Fig. 1 (a): leg 1 is bit 0, so the row string "0001" (leg 4 raised) is 0x08. */
    static const lm_row rows[8] = {0x00, 0x08, 0x00, 0x02, 0x00, 0x04, 0x00, 0x01};
    static const uint32_t t[8] = {2, 1, 2, 1, 2, 1, 2, 1};
    return test_gait_table(4, 8, rows, t);
}

static void assert_frac(lm_frac expected, lm_frac actual, const char *what)
{
    char msg[96];
    (void)snprintf(msg, sizeof msg, "%s: expected %u/%u, got %u/%u", what,
                   (unsigned)expected.num, (unsigned)expected.den, (unsigned)actual.num,
                   (unsigned)actual.den);
    TEST_ASSERT_TRUE_MESSAGE(expected.num == actual.num && expected.den == actual.den, msg);
}

/* ---- the shared vectors -------------------------------------------------------------- */

static void test_every_vector_gait_is_valid_and_has_the_stated_formula(void)
{
    for (size_t v = 0; v < TV_COUNT(tv_gaits); v++) {
        const tv_gait *x = &tv_gaits[v];
        lm_gait g = test_gait_table(x->legs, x->rows, x->row, x->duration);
        lm_gait_where where;
        TEST_ASSERT_EQUAL_INT_MESSAGE(LM_OK, lm_gait_validate(&g, &where), x->name);
        lm_formula f;
        uint32_t tau = 0;
        TEST_ASSERT_EQUAL_INT_MESSAGE(LM_OK, lm_gait_to_formula(&g, &f, &tau), x->name);
        TEST_ASSERT_EQUAL_UINT32_MESSAGE(x->tau, tau, x->name);
        TEST_ASSERT_EQUAL_UINT8_MESSAGE(x->legs, f.legs, x->name);
        for (unsigned i = 0; i < x->legs; i++) {
            assert_frac(x->beta[i], f.beta[i], x->name);
            assert_frac(x->phi[i], f.phi[i], x->name);
        }
    }
}

static void test_every_vector_gait_canonicalizes_as_stated(void)
{
    for (size_t v = 0; v < TV_COUNT(tv_gaits); v++) {
        const tv_gait *x = &tv_gaits[v];
        lm_gait g = test_gait_table(x->legs, x->rows, x->row, x->duration);
        TEST_ASSERT_EQUAL_MESSAGE(x->canonical, lm_gait_is_canonical(&g), x->name);
        lm_gait c;
        TEST_ASSERT_EQUAL_INT_MESSAGE(LM_OK, lm_gait_canonicalize(&g, &c), x->name);
        TEST_ASSERT_TRUE_MESSAGE(lm_gait_is_canonical(&c), x->name);
        TEST_ASSERT_EQUAL_UINT8_MESSAGE(x->rows, c.rows, x->name);
        TEST_ASSERT_EQUAL_HEX8_ARRAY_MESSAGE(x->canonical_row, c.row, x->rows, x->name);
        TEST_ASSERT_EQUAL_UINT32_ARRAY_MESSAGE(x->canonical_duration, c.duration, x->rows, x->name);
    }
}

static void test_every_vector_gait_has_the_stated_properties(void)
{
    for (size_t v = 0; v < TV_COUNT(tv_gaits); v++) {
        const tv_gait *x = &tv_gaits[v];
        lm_gait g = test_gait_table(x->legs, x->rows, x->row, x->duration);
        TEST_ASSERT_EQUAL_MESSAGE(x->connected, lm_gait_is_connected(&g), x->name);
        TEST_ASSERT_EQUAL_MESSAGE(x->singular, lm_gait_is_singular(&g), x->name);
        lm_row witness = 0xEE;
        TEST_ASSERT_EQUAL_MESSAGE(x->markov, lm_gait_is_markov(&g, &witness), x->name);
        if (x->has_witness) {
            TEST_ASSERT_EQUAL_HEX8_MESSAGE(x->witness, witness, x->name);
        }
        for (unsigned s = 0; s < x->n_next; s++) {
            lm_row next = 0xEE;
            TEST_ASSERT_EQUAL_INT_MESSAGE(LM_OK, lm_gait_markov_next(&g, x->next_from[s], &next),
                                          x->name);
            TEST_ASSERT_EQUAL_HEX8_MESSAGE(x->next_to[s], next, x->name);
        }
        if (!x->markov) {
            lm_row next = 0xEE;
            TEST_ASSERT_EQUAL_INT_MESSAGE(LM_E_NOT_MARKOV, lm_gait_markov_next(&g, x->row[0], &next),
                                          x->name);
            TEST_ASSERT_EQUAL_HEX8_MESSAGE(0xEE, next, x->name);
        }
        TEST_ASSERT_EQUAL_MESSAGE(x->regular, lm_gait_is_regular(&g), x->name);
        TEST_ASSERT_EQUAL_MESSAGE(x->symmetric, lm_gait_is_symmetric(&g, NULL), x->name);
    }
    TEST_ASSERT_EQUAL_UINT(0, hal_fake_assert_count());
}

static void test_every_invalid_vector_is_rejected_with_its_cause_and_place(void)
{
    for (size_t v = 0; v < TV_COUNT(tv_invalids); v++) {
        const tv_invalid *x = &tv_invalids[v];
        lm_gait g = test_gait_table(x->legs, x->rows, x->row, x->duration);
        lm_gait_where where = {0xEE, 0xEE};
        TEST_ASSERT_EQUAL_INT_MESSAGE(x->error, lm_gait_validate(&g, &where), x->name);
        if (x->has_row) {
            TEST_ASSERT_EQUAL_UINT8_MESSAGE(x->at_row, where.row, x->name);
        }
        if (x->has_leg) {
            TEST_ASSERT_EQUAL_UINT8_MESSAGE(x->at_leg, where.leg, x->name);
        }
        lm_formula f;
        TEST_ASSERT_EQUAL_INT_MESSAGE(x->error, lm_gait_to_formula(&g, &f, NULL), x->name);
        lm_gait c;
        TEST_ASSERT_EQUAL_INT_MESSAGE(x->error, lm_gait_canonicalize(&g, &c), x->name);
    }
}

static void test_every_formula_vector_builds_the_stated_canonical_table(void)
{
    for (size_t v = 0; v < TV_COUNT(tv_from_formulas); v++) {
        const tv_from_formula *x = &tv_from_formulas[v];
        lm_formula f;
        memset(&f, 0, sizeof f);
        f.legs = x->legs;
        for (unsigned i = 0; i < LM_GAIT_MAX_LEGS; i++) {
            f.beta[i] = x->beta[i];
            f.phi[i] = x->phi[i];
        }
        lm_gait g;
        memset(&g, 0xEE, sizeof g);
        lm_err e = lm_gait_from_formula(&f, x->tau, &g);
        TEST_ASSERT_EQUAL_INT_MESSAGE(x->error, e, x->name);
        if (e != LM_OK) {
            TEST_ASSERT_EQUAL_HEX8_MESSAGE(0xEE, g.legs, x->name); /* untouched on error */
            continue;
        }
        TEST_ASSERT_EQUAL_UINT8_MESSAGE(x->rows, g.rows, x->name);
        TEST_ASSERT_EQUAL_HEX8_ARRAY_MESSAGE(x->row, g.row, x->rows, x->name);
        TEST_ASSERT_EQUAL_UINT32_ARRAY_MESSAGE(x->duration, g.duration, x->rows, x->name);
        TEST_ASSERT_EQUAL_INT_MESSAGE(LM_OK, lm_gait_validate(&g, NULL), x->name);
        TEST_ASSERT_TRUE_MESSAGE(lm_gait_is_canonical(&g), x->name);
    }
}

/* ---- the paper's worked examples, by name ------------------------------------------- */

static void test_crawl_fig1_has_the_formula_of_fig1b(void)
{
    lm_gait g = crawl();
    lm_formula f;
    uint32_t tau = 0;
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_gait_to_formula(&g, &f, &tau));
    TEST_ASSERT_EQUAL_UINT32(12, tau);
    for (unsigned i = 0; i < 4; i++) {
        assert_frac((lm_frac){11, 12}, f.beta[i], "beta");
    }
    assert_frac((lm_frac){0, 1}, f.phi[0], "phi1");
    assert_frac((lm_frac){1, 2}, f.phi[1], "phi2");
    assert_frac((lm_frac){3, 4}, f.phi[2], "phi3");
    assert_frac((lm_frac){1, 4}, f.phi[3], "phi4");
}

static void test_crawl_is_connected_regular_symmetric_and_neither_singular_nor_markov(void)
{
    lm_gait g = crawl();
    uint8_t partner[LM_GAIT_MAX_LEGS] = {0};
    lm_row witness = 0xEE;
    TEST_ASSERT_TRUE(lm_gait_is_connected(&g));
    TEST_ASSERT_FALSE(lm_gait_is_singular(&g));
    TEST_ASSERT_FALSE(lm_gait_is_markov(&g, &witness));
    TEST_ASSERT_EQUAL_HEX8(0x00, witness); /* 0000 follows both 1000 and 0001 */
    TEST_ASSERT_TRUE(lm_gait_is_regular(&g));
    TEST_ASSERT_TRUE(lm_gait_is_symmetric(&g, partner));
    /* phi2 - phi1 = 1/2 and phi3 - phi4 = 1/2: the pairs are (1,2) and (3,4). */
    TEST_ASSERT_EQUAL_UINT8(2, partner[0]);
    TEST_ASSERT_EQUAL_UINT8(1, partner[1]);
    TEST_ASSERT_EQUAL_UINT8(4, partner[2]);
    TEST_ASSERT_EQUAL_UINT8(3, partner[3]);
}

static void test_symmetric_pairs_are_found_in_any_pairing(void)
{
    /* The crawl with legs renumbered 1,3,2,4 -> columns swapped: the symmetric pairs are now
     * (1,3) and (2,4), which a (1,2),(3,4)-only test would miss. */
    static const lm_row rows[8] = {0x00, 0x08, 0x00, 0x04, 0x00, 0x02, 0x00, 0x01};
    static const uint32_t t[8] = {2, 1, 2, 1, 2, 1, 2, 1};
    lm_gait g = test_gait_table(4, 8, rows, t);
    uint8_t partner[LM_GAIT_MAX_LEGS] = {0};
    TEST_ASSERT_TRUE(lm_gait_is_symmetric(&g, partner));
    TEST_ASSERT_EQUAL_UINT8(3, partner[0]);
    TEST_ASSERT_EQUAL_UINT8(4, partner[1]);
    TEST_ASSERT_EQUAL_UINT8(1, partner[2]);
    TEST_ASSERT_EQUAL_UINT8(2, partner[3]);
}

static void test_crawl_with_unequal_durations_is_neither_regular_nor_symmetric(void)
{
    lm_gait g = crawl();
    g.duration[1] = 2; /* leg 4's transfer now lasts 2 of 13 ticks */
    TEST_ASSERT_FALSE(lm_gait_is_regular(&g));
    TEST_ASSERT_FALSE(lm_gait_is_symmetric(&g, NULL));
    TEST_ASSERT_TRUE(lm_gait_is_connected(&g)); /* the matrix is unchanged */
}

static void test_odd_number_of_legs_is_never_symmetric(void)
{
    static const lm_row rows[6] = {0x00, 0x01, 0x00, 0x02, 0x00, 0x04};
    static const uint32_t t[6] = {1, 1, 1, 1, 1, 1};
    lm_gait g = test_gait_table(3, 6, rows, t);
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_gait_validate(&g, NULL));
    TEST_ASSERT_TRUE(lm_gait_is_regular(&g));
    TEST_ASSERT_FALSE(lm_gait_is_symmetric(&g, NULL));
}

static void test_markov_next_of_a_state_not_in_the_gait_is_an_error(void)
{
    static const lm_row rows[2] = {0x06, 0x09};
    static const uint32_t t[2] = {1, 1};
    lm_gait g = test_gait_table(4, 2, rows, t);
    lm_row next = 0xEE;
    TEST_ASSERT_EQUAL_INT(LM_E_NOT_A_ROW, lm_gait_markov_next(&g, 0x0F, &next));
    TEST_ASSERT_EQUAL_HEX8(0xEE, next);
}

static void test_a_row_bit_beyond_the_last_leg_is_rejected(void)
{
    static const lm_row rows[2] = {0x00, 0x05}; /* bit 2 = leg 3 of a 2-legged table */
    static const uint32_t t[2] = {1, 1};
    lm_gait g = test_gait_table(2, 2, rows, t);
    lm_gait_where where = {0, 0};
    TEST_ASSERT_EQUAL_INT(LM_E_ROW_BITS, lm_gait_validate(&g, &where));
    TEST_ASSERT_EQUAL_UINT8(1, where.row);
}

static void test_eight_legs_and_sixteen_rows_is_the_largest_table(void)
{
    lm_gait g;
    memset(&g, 0, sizeof g);
    g.legs = 8;
    g.rows = 16;
    for (unsigned i = 0; i < 8; i++) {
        g.row[2 * i] = 0x00;
        g.row[2 * i + 1] = (lm_row)(1u << i);
        g.duration[2 * i] = 1;
        g.duration[2 * i + 1] = 1;
    }
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_gait_validate(&g, NULL));
    TEST_ASSERT_TRUE(lm_gait_is_connected(&g));
    g.rows = 17;
    TEST_ASSERT_EQUAL_INT(LM_E_ROWS_RANGE, lm_gait_validate(&g, NULL));
}

static void test_cycle_time_overflow_is_reported(void)
{
    static const lm_row rows[2] = {0x00, 0x01};
    static const uint32_t t[2] = {UINT32_MAX, 1};
    lm_gait g = test_gait_table(1, 2, rows, t);
    uint32_t tau = 7;
    lm_formula f;
    TEST_ASSERT_EQUAL_INT(LM_E_OVERFLOW, lm_gait_cycle_ticks(&g, &tau));
    TEST_ASSERT_EQUAL_UINT32(7, tau);
    TEST_ASSERT_EQUAL_INT(LM_E_OVERFLOW, lm_gait_to_formula(&g, &f, NULL));
    g.duration[0] = UINT32_MAX - 1u;
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_gait_cycle_ticks(&g, &tau));
    TEST_ASSERT_EQUAL_UINT32(UINT32_MAX, tau);
}

static void test_large_cycle_times_keep_exact_fractions(void)
{
    /* beta = (2^32 - 2) / (2^32 - 1) needs 64-bit intermediates to stay exact. */
    static const lm_row rows[2] = {0x00, 0x01};
    static const uint32_t t[2] = {UINT32_MAX - 1u, 1};
    lm_gait g = test_gait_table(1, 2, rows, t);
    lm_formula f;
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_gait_to_formula(&g, &f, NULL));
    assert_frac((lm_frac){UINT32_MAX - 1u, UINT32_MAX}, f.beta[0], "beta");
    lm_gait back;
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_gait_from_formula(&f, UINT32_MAX, &back));
    TEST_ASSERT_EQUAL_UINT32(UINT32_MAX - 1u, back.duration[0]);
    TEST_ASSERT_EQUAL_UINT32(1, back.duration[1]);
}

static void test_theorem3_round_trip_for_every_rotation_of_the_crawl(void)
{
    lm_gait g = crawl();
    for (unsigned shift = 0; shift < 8; shift++) {
        lm_gait r = g;
        for (unsigned i = 0; i < 8; i++) {
            r.row[i] = g.row[(i + shift) % 8];
            r.duration[i] = g.duration[(i + shift) % 8];
        }
        lm_formula f;
        uint32_t tau = 0;
        TEST_ASSERT_EQUAL_INT(LM_OK, lm_gait_to_formula(&r, &f, &tau));
        lm_gait back;
        TEST_ASSERT_EQUAL_INT(LM_OK, lm_gait_from_formula(&f, tau, &back));
        TEST_ASSERT_EQUAL_HEX8_ARRAY(g.row, back.row, 8);
        TEST_ASSERT_EQUAL_UINT32_ARRAY(g.duration, back.duration, 8);
    }
}

static void test_formula_with_coincident_events_gives_a_singular_table(void)
{
    /* Two legs with beta = 1/2 and phi_2 = 1/2: both change at the same instants, so the
     * implied matrix has two rows, each differing in both columns. */
    lm_formula f;
    memset(&f, 0, sizeof f);
    f.legs = 2;
    f.beta[0] = (lm_frac){1, 2};
    f.beta[1] = (lm_frac){1, 2};
    f.phi[0] = (lm_frac){0, 1};
    f.phi[1] = (lm_frac){1, 2};
    lm_gait g;
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_gait_from_formula(&f, 2, &g));
    TEST_ASSERT_EQUAL_UINT8(2, g.rows);
    TEST_ASSERT_EQUAL_HEX8(0x02, g.row[0]);
    TEST_ASSERT_EQUAL_HEX8(0x01, g.row[1]);
    TEST_ASSERT_TRUE(lm_gait_is_singular(&g));
}

static void test_formula_errors(void)
{
    lm_formula f;
    memset(&f, 0, sizeof f);
    lm_gait g;
    f.legs = 0;
    TEST_ASSERT_EQUAL_INT(LM_E_LEGS_RANGE, lm_gait_from_formula(&f, 2, &g));
    f.legs = 9;
    TEST_ASSERT_EQUAL_INT(LM_E_LEGS_RANGE, lm_gait_from_formula(&f, 2, &g));
    f.legs = 1;
    f.beta[0] = (lm_frac){1, 0};
    TEST_ASSERT_EQUAL_INT(LM_E_BAD_FORMULA, lm_gait_from_formula(&f, 2, &g));
    f.beta[0] = (lm_frac){1, 2};
    TEST_ASSERT_EQUAL_INT(LM_E_NOT_REPRESENTABLE, lm_gait_from_formula(&f, 0, &g));
    TEST_ASSERT_EQUAL_INT(LM_E_NOT_REPRESENTABLE, lm_gait_from_formula(&f, 3, &g));
    TEST_ASSERT_EQUAL_INT(LM_OK, lm_gait_from_formula(&f, 4, &g));
}

static void test_null_pointers_are_reported_not_dereferenced(void)
{
    lm_gait g = crawl();
    lm_formula f;
    uint32_t tau;
    TEST_ASSERT_EQUAL_INT(LM_E_NULL, lm_gait_validate(NULL, NULL));
    TEST_ASSERT_EQUAL_INT(LM_E_NULL, lm_gait_canonicalize(NULL, &g));
    TEST_ASSERT_EQUAL_INT(LM_E_NULL, lm_gait_canonicalize(&g, NULL));
    TEST_ASSERT_EQUAL_INT(LM_E_NULL, lm_gait_to_formula(NULL, &f, &tau));
    TEST_ASSERT_EQUAL_INT(LM_E_NULL, lm_gait_from_formula(NULL, 12, &g));
    TEST_ASSERT_EQUAL_INT(LM_E_NULL, lm_gait_cycle_ticks(&g, NULL));
    TEST_ASSERT_EQUAL_INT(LM_E_NULL, lm_gait_markov_next(&g, 0, NULL));
    TEST_ASSERT_EQUAL_UINT(0, hal_fake_assert_count());
    TEST_ASSERT_FALSE(lm_gait_is_connected(NULL));
    TEST_ASSERT_EQUAL_UINT(1, hal_fake_assert_count()); /* a programming error is reported */
}

static void test_properties_of_an_invalid_table_are_false(void)
{
    lm_gait g = crawl();
    g.duration[0] = 0;
    TEST_ASSERT_FALSE(lm_gait_is_connected(&g));
    TEST_ASSERT_FALSE(lm_gait_is_singular(&g));
    TEST_ASSERT_FALSE(lm_gait_is_markov(&g, NULL));
    TEST_ASSERT_FALSE(lm_gait_is_regular(&g));
    TEST_ASSERT_FALSE(lm_gait_is_symmetric(&g, NULL));
}

static void test_every_error_has_a_distinct_name(void)
{
    static const lm_err all[] = {LM_OK,
                                 LM_E_LEGS_RANGE,
                                 LM_E_ROWS_RANGE,
                                 LM_E_ROW_BITS,
                                 LM_E_LEG_NEVER_CHANGES,
                                 LM_E_LEG_CHANGES_TWICE,
                                 LM_E_EQUAL_NEIGHBOURS,
                                 LM_E_ZERO_DURATION,
                                 LM_E_NOT_REPRESENTABLE,
                                 LM_E_OVERFLOW,
                                 LM_E_BAD_FORMULA,
                                 LM_E_NOT_MARKOV,
                                 LM_E_NOT_A_ROW,
                                 LM_E_NULL,
                                 LM_E_CAN_LENGTH,
                                 LM_E_CAN_UNKNOWN_ID,
                                 LM_E_CAN_RANGE};
    for (size_t i = 0; i < sizeof all / sizeof all[0]; i++) {
        for (size_t j = i + 1; j < sizeof all / sizeof all[0]; j++) {
            TEST_ASSERT_TRUE(strcmp(lm_err_name(all[i]), lm_err_name(all[j])) != 0);
        }
    }
    TEST_ASSERT_EQUAL_STRING("unknown error", lm_err_name((lm_err)-99));
}

static void test_the_same_realization_means_same_rows_and_proportional_durations(void)
{
    /* Fig. 1's crawl in ticks of 1 (t = 2,1,...) and of 1/50 (t = 100,50,...): one realization. */
    static const lm_row crawl[8] = {0x0, 0x8, 0x0, 0x2, 0x0, 0x4, 0x0, 0x1};
    static const uint32_t t1[8] = {2, 1, 2, 1, 2, 1, 2, 1};
    static const uint32_t t50[8] = {100, 50, 100, 50, 100, 50, 100, 50};
    static const uint32_t t_off[8] = {100, 50, 100, 50, 100, 50, 100, 51};
    static const lm_row other[8] = {0x0, 0x8, 0x0, 0x2, 0x0, 0x4, 0x0, 0x2};
    lm_gait a = test_gait_table(4, 8, crawl, t1);
    lm_gait b = test_gait_table(4, 8, crawl, t50);
    lm_gait c = test_gait_table(4, 8, crawl, t_off);
    lm_gait d = test_gait_table(4, 8, other, t50);
    lm_gait e = test_gait_table(4, 4, crawl, t1);
    TEST_ASSERT_TRUE(lm_gait_same_realization(&a, &b));
    TEST_ASSERT_TRUE(lm_gait_same_realization(&b, &a));
    TEST_ASSERT_FALSE(lm_gait_same_realization(&b, &c)); /* 51 : 50 is not 1 : 1 */
    TEST_ASSERT_FALSE(lm_gait_same_realization(&b, &d)); /* last row differs */
    TEST_ASSERT_FALSE(lm_gait_same_realization(&a, &e)); /* 8 rows against 4 */
    TEST_ASSERT_FALSE(lm_gait_same_realization(&a, NULL));
    TEST_ASSERT_FALSE(lm_gait_same_realization(NULL, &a));
}

static void test_min_support_is_the_fewest_feet_down_in_any_row(void)
{
    uint8_t row = 99u;
    /* Fig. 1's crawl: one leg up at a time, first in row 1 (0001): three feet down. */
    lm_gait g = crawl();
    TEST_ASSERT_EQUAL_UINT8(3, lm_gait_min_support(&g, &row));
    TEST_ASSERT_EQUAL_UINT8(1, row);
    TEST_ASSERT_EQUAL_UINT8(3, lm_gait_min_support(&g, NULL));
    /* the trot 0110,1001: two feet down in both rows; the first is row 0 */
    static const lm_row trot_rows[2] = {0x06, 0x09};
    static const uint32_t two[2] = {1, 1};
    g = test_gait_table(4, 2, trot_rows, two);
    TEST_ASSERT_EQUAL_UINT8(2, lm_gait_min_support(&g, &row));
    TEST_ASSERT_EQUAL_UINT8(0, row);
    /* a run 0111,1111,1101,1111,1011,1111,1110,1111 (rs_run_diagonal_10): flight in row 1 */
    static const lm_row run_rows[8] = {0x0E, 0x0F, 0x0B, 0x0F, 0x0D, 0x0F, 0x07, 0x0F};
    static const uint32_t ones[8] = {1, 1, 1, 1, 1, 1, 1, 1};
    g = test_gait_table(4, 8, run_rows, ones);
    TEST_ASSERT_EQUAL(LM_OK, lm_gait_validate(&g, NULL));
    TEST_ASSERT_EQUAL_UINT8(0, lm_gait_min_support(&g, &row));
    TEST_ASSERT_EQUAL_UINT8(1, row);
    /* the hexapod tripod 011001,100110: three of six feet down in either row */
    static const lm_row tripod_rows[2] = {0x26, 0x19};
    g = test_gait_table(6, 2, tripod_rows, two);
    TEST_ASSERT_EQUAL(LM_OK, lm_gait_validate(&g, NULL));
    TEST_ASSERT_EQUAL_UINT8(3, lm_gait_min_support(&g, &row));
    /* an invalid table has no support count: 0, row 0 */
    g = crawl();
    g.duration[2] = 0;
    row = 99u;
    TEST_ASSERT_EQUAL_UINT8(0, lm_gait_min_support(&g, &row));
    TEST_ASSERT_EQUAL_UINT8(0, row);
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_every_vector_gait_is_valid_and_has_the_stated_formula);
    RUN_TEST(test_every_vector_gait_canonicalizes_as_stated);
    RUN_TEST(test_every_vector_gait_has_the_stated_properties);
    RUN_TEST(test_every_invalid_vector_is_rejected_with_its_cause_and_place);
    RUN_TEST(test_every_formula_vector_builds_the_stated_canonical_table);
    RUN_TEST(test_crawl_fig1_has_the_formula_of_fig1b);
    RUN_TEST(test_crawl_is_connected_regular_symmetric_and_neither_singular_nor_markov);
    RUN_TEST(test_symmetric_pairs_are_found_in_any_pairing);
    RUN_TEST(test_crawl_with_unequal_durations_is_neither_regular_nor_symmetric);
    RUN_TEST(test_odd_number_of_legs_is_never_symmetric);
    RUN_TEST(test_markov_next_of_a_state_not_in_the_gait_is_an_error);
    RUN_TEST(test_a_row_bit_beyond_the_last_leg_is_rejected);
    RUN_TEST(test_eight_legs_and_sixteen_rows_is_the_largest_table);
    RUN_TEST(test_cycle_time_overflow_is_reported);
    RUN_TEST(test_large_cycle_times_keep_exact_fractions);
    RUN_TEST(test_theorem3_round_trip_for_every_rotation_of_the_crawl);
    RUN_TEST(test_formula_with_coincident_events_gives_a_singular_table);
    RUN_TEST(test_formula_errors);
    RUN_TEST(test_null_pointers_are_reported_not_dereferenced);
    RUN_TEST(test_properties_of_an_invalid_table_are_false);
    RUN_TEST(test_every_error_has_a_distinct_name);
    RUN_TEST(test_the_same_realization_means_same_rows_and_proportional_durations);
    RUN_TEST(test_min_support_is_the_fewest_feet_down_in_any_row);
    return UNITY_END();
}

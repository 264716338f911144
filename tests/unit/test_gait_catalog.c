/* Unity tests of the firmware gait catalog (generated from tools/locomata/data/catalog.json). */
#include <string.h>

#include "hal_fake.h"
#include "locomata/gait.h"
#include "locomata/gait_catalog.h"
#include "unity.h"

void setUp(void)
{
    hal_fake_reset();
}

void tearDown(void)
{
}

static void test_every_catalog_gait_is_a_valid_canonical_table(void)
{
    TEST_ASSERT_GREATER_OR_EQUAL_UINT8(5, lm_gait_catalog_count());
    for (uint8_t id = 0; id < lm_gait_catalog_count(); id++) {
        const lm_gait_catalog_entry *e = lm_gait_catalog_get(id);
        TEST_ASSERT_NOT_NULL(e);
        TEST_ASSERT_EQUAL_INT_MESSAGE(LM_OK, lm_gait_validate(&e->gait, NULL), e->name);
        TEST_ASSERT_TRUE_MESSAGE(lm_gait_is_canonical(&e->gait), e->name);
        TEST_ASSERT_EQUAL_INT_MESSAGE(id, lm_gait_catalog_find(e->name), e->name);
        TEST_ASSERT_TRUE_MESSAGE(strlen(e->source) > 0u, e->name);
    }
}

static void test_crawl_is_id_0_and_exactly_fig1(void)
{
    static const lm_row rows[8] = {0x00, 0x08, 0x00, 0x02, 0x00, 0x04, 0x00, 0x01};
    static const uint32_t t[8] = {2, 1, 2, 1, 2, 1, 2, 1};
    TEST_ASSERT_EQUAL_INT(0, lm_gait_catalog_find("crawl"));
    const lm_gait_catalog_entry *e = lm_gait_catalog_get(0);
    TEST_ASSERT_EQUAL_UINT8(4, e->gait.legs);
    TEST_ASSERT_EQUAL_UINT8(8, e->gait.rows);
    TEST_ASSERT_EQUAL_HEX8_ARRAY(rows, e->gait.row, 8);
    TEST_ASSERT_EQUAL_UINT32_ARRAY(t, e->gait.duration, 8);
}

static void test_trot_and_slow_trot_are_equations_6_and_7(void)
{
    static const lm_row trot[2] = {0x06, 0x09};
    static const lm_row slow[4] = {0x00, 0x06, 0x00, 0x09};
    const lm_gait_catalog_entry *e = lm_gait_catalog_get((uint8_t)lm_gait_catalog_find("trot"));
    TEST_ASSERT_EQUAL_INT(1, lm_gait_catalog_find("trot"));
    TEST_ASSERT_EQUAL_UINT8(2, e->gait.rows);
    TEST_ASSERT_EQUAL_HEX8_ARRAY(trot, e->gait.row, 2);
    TEST_ASSERT_TRUE(lm_gait_is_markov(&e->gait, NULL));
    TEST_ASSERT_FALSE(lm_gait_is_connected(&e->gait));
    e = lm_gait_catalog_get((uint8_t)lm_gait_catalog_find("slow_trot"));
    TEST_ASSERT_EQUAL_INT(2, lm_gait_catalog_find("slow_trot"));
    TEST_ASSERT_EQUAL_UINT8(4, e->gait.rows);
    TEST_ASSERT_EQUAL_HEX8_ARRAY(slow, e->gait.row, 4);
    TEST_ASSERT_FALSE(lm_gait_is_markov(&e->gait, NULL));
}

static void test_muybridge_walk_is_markov_and_connected(void)
{
    int id = lm_gait_catalog_find("walk");
    TEST_ASSERT_EQUAL_INT(3, id);
    const lm_gait_catalog_entry *e = lm_gait_catalog_get((uint8_t)id);
    TEST_ASSERT_TRUE(lm_gait_is_markov(&e->gait, NULL));
    TEST_ASSERT_TRUE(lm_gait_is_connected(&e->gait));
    TEST_ASSERT_EQUAL_UINT8(8, e->gait.rows); /* Theorem 5: connected means 2k rows */
}

static void test_unknown_names_and_ids_are_not_found(void)
{
    TEST_ASSERT_EQUAL_INT(-1, lm_gait_catalog_find("gallop_of_unicorns"));
    TEST_ASSERT_EQUAL_INT(-1, lm_gait_catalog_find("craw"));   /* a prefix is not a match */
    TEST_ASSERT_EQUAL_INT(-1, lm_gait_catalog_find("crawl2")); /* nor is an extension */
    TEST_ASSERT_EQUAL_INT(-1, lm_gait_catalog_find(""));
    TEST_ASSERT_EQUAL_INT(-1, lm_gait_catalog_find(NULL));
    TEST_ASSERT_NULL(lm_gait_catalog_get(lm_gait_catalog_count()));
    TEST_ASSERT_NULL(lm_gait_catalog_get(255));
}

/* ---- the hexapod gaits, ids 21..25 (legs 1 L1, 2 R1, 3 L2, 4 R2, 5 L3, 6 R3; leg i = bit i-1) --- */

typedef struct {
    const char *name;
    uint32_t beta_num, beta_den;   /* every leg's duty factor */
    uint32_t phi[6][2];            /* phi_1 = 0, phi_2..phi_6 as num/den */
    uint8_t rows;
    lm_row row[12];
    bool connected, markov;
} hexapod_fact;

/* Issue 11's formulas and facts; the tripod's and tetrapod's rows reasoned by hand
 * (tests/python/test_theory_catalog.py explains them): tripod [0,1/2) raises R1 L2 R3 =
 * bits 1,2,5 = 0x26, then L1 R2 L3 = 0x19; tetrapod raises (R2,L3) = 0x18, (R1,L2) = 0x06,
 * (L1,R3) = 0x21.  The wave and ripple rows are the same tables as catalog.json's. */
static const hexapod_fact hexapods[5] = {
    {"hexapod_wave", 11, 12, {{0, 1}, {1, 2}, {5, 6}, {1, 3}, {2, 3}, {1, 6}}, 12,
     {0x00, 0x20, 0x00, 0x08, 0x00, 0x02, 0x00, 0x10, 0x00, 0x04, 0x00, 0x01}, true, false},
    {"hexapod_wave_singular", 5, 6, {{0, 1}, {1, 2}, {5, 6}, {1, 3}, {2, 3}, {1, 6}}, 6,
     {0x20, 0x08, 0x02, 0x10, 0x04, 0x01}, false, true},
    {"hexapod_ripple", 3, 4, {{0, 1}, {1, 2}, {2, 3}, {1, 6}, {1, 3}, {5, 6}}, 12,
     {0x08, 0x18, 0x10, 0x12, 0x02, 0x06, 0x04, 0x24, 0x20, 0x21, 0x01, 0x09}, true, true},
    {"hexapod_tetrapod", 2, 3, {{0, 1}, {2, 3}, {2, 3}, {1, 3}, {1, 3}, {0, 1}}, 3,
     {0x18, 0x06, 0x21}, false, true},
    {"hexapod_tripod", 1, 2, {{0, 1}, {1, 2}, {1, 2}, {0, 1}, {0, 1}, {1, 2}}, 2, {0x26, 0x19},
     false, true},
};

static void test_hexapod_gaits_are_ids_21_to_25_with_issue_11s_rows_and_properties(void)
{
    TEST_ASSERT_EQUAL_UINT8(26, lm_gait_catalog_count());
    for (uint8_t i = 0; i < 5u; i++) {
        const hexapod_fact *h = &hexapods[i];
        TEST_ASSERT_EQUAL_INT_MESSAGE(21 + i, lm_gait_catalog_find(h->name), h->name);
        const lm_gait *g = &lm_gait_catalog_get((uint8_t)(21u + i))->gait;
        TEST_ASSERT_EQUAL_UINT8_MESSAGE(6, g->legs, h->name);
        TEST_ASSERT_EQUAL_UINT8_MESSAGE(h->rows, g->rows, h->name);
        TEST_ASSERT_EQUAL_HEX8_ARRAY_MESSAGE(h->row, g->row, h->rows, h->name);
        for (uint8_t r = 0; r < g->rows; r++) {
            TEST_ASSERT_EQUAL_UINT32_MESSAGE(1, g->duration[r], h->name); /* smallest whole tau */
        }
        TEST_ASSERT_EQUAL_MESSAGE(h->connected, lm_gait_is_connected(g), h->name);
        TEST_ASSERT_EQUAL_MESSAGE(h->markov, lm_gait_is_markov(g, NULL), h->name);
        TEST_ASSERT_TRUE_MESSAGE(lm_gait_is_regular(g), h->name);
    }
}

/* The firmware's own Theorem 3 (lm_gait_from_formula, k = 6) gives each catalog table from
 * its formula, and lm_gait_to_formula gives the formula back. */
static void test_hexapod_tables_are_the_firmwares_theorem_3_of_their_formulas(void)
{
    for (uint8_t i = 0; i < 5u; i++) {
        const hexapod_fact *h = &hexapods[i];
        lm_formula f;
        memset(&f, 0, sizeof f);
        f.legs = 6;
        for (uint8_t leg = 0; leg < 6u; leg++) {
            f.beta[leg].num = h->beta_num;
            f.beta[leg].den = h->beta_den;
            f.phi[leg].num = h->phi[leg][0];
            f.phi[leg].den = h->phi[leg][1];
        }
        const lm_gait *g = &lm_gait_catalog_get((uint8_t)(21u + i))->gait;
        lm_gait made;
        TEST_ASSERT_EQUAL_INT_MESSAGE(LM_OK, lm_gait_from_formula(&f, h->rows, &made), h->name);
        TEST_ASSERT_EQUAL_UINT8_MESSAGE(g->rows, made.rows, h->name);
        TEST_ASSERT_EQUAL_HEX8_ARRAY_MESSAGE(g->row, made.row, g->rows, h->name);
        TEST_ASSERT_EQUAL_UINT32_ARRAY_MESSAGE(g->duration, made.duration, g->rows, h->name);
        lm_formula back;
        uint32_t tau = 0;
        TEST_ASSERT_EQUAL_INT_MESSAGE(LM_OK, lm_gait_to_formula(g, &back, &tau), h->name);
        TEST_ASSERT_EQUAL_UINT32_MESSAGE(h->rows, tau, h->name); /* every row one tick */
        for (uint8_t leg = 0; leg < 6u; leg++) {
            TEST_ASSERT_EQUAL_UINT32_MESSAGE(h->beta_num, back.beta[leg].num, h->name);
            TEST_ASSERT_EQUAL_UINT32_MESSAGE(h->beta_den, back.beta[leg].den, h->name);
            TEST_ASSERT_EQUAL_UINT32_MESSAGE(h->phi[leg][0], back.phi[leg].num, h->name);
            TEST_ASSERT_EQUAL_UINT32_MESSAGE(h->phi[leg][1], back.phi[leg].den, h->name);
        }
    }
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_every_catalog_gait_is_a_valid_canonical_table);
    RUN_TEST(test_crawl_is_id_0_and_exactly_fig1);
    RUN_TEST(test_trot_and_slow_trot_are_equations_6_and_7);
    RUN_TEST(test_muybridge_walk_is_markov_and_connected);
    RUN_TEST(test_unknown_names_and_ids_are_not_found);
    RUN_TEST(test_hexapod_gaits_are_ids_21_to_25_with_issue_11s_rows_and_properties);
    RUN_TEST(test_hexapod_tables_are_the_firmwares_theorem_3_of_their_formulas);
    return UNITY_END();
}

/* Unity tests of the shared h-bit readings (leg.h, leg.c), on all eight patterns of
 * (h1, h2, h3).  The expected values follow from the paper's definition of the bits: going
 * rearward from the forward limit the hip passes h1, then h2, then h3, so only 000, 100, 110
 * and 111 can be real; the level counts the bits set; the pattern is LEG_FB byte 0's low bits. */
#include <stdbool.h>
#include <string.h>

#include "hal_fake.h"
#include "locomata/leg.h"
#include "unity.h"

void setUp(void)
{
    hal_fake_reset();
}

void tearDown(void)
{
}

static lm_leg_feedback hbits(bool h1, bool h2, bool h3)
{
    lm_leg_feedback f;
    memset(&f, 0, sizeof f);
    f.h1 = h1;
    f.h2 = h2;
    f.h3 = h3;
    return f;
}

/* The eight patterns, in the order of LEG_FB byte 0's value 0..7 (bit 0 h1, bit 1 h2, bit 2 h3). */
static const struct {
    bool h1, h2, h3;
    unsigned level;
    bool plausible;
} patterns[8] = {
    {false, false, false, 0u, true},  /* 0: forward limit */
    {true, false, false, 1u, true},   /* 1: past the fully extended position */
    {false, true, false, 1u, false},  /* 2: h2 without h1 */
    {true, true, false, 2u, true},    /* 3: past the following leg's support angle */
    {false, false, true, 1u, false},  /* 4: h3 alone */
    {true, false, true, 2u, false},   /* 5: h3 without h2 */
    {false, true, true, 2u, false},   /* 6: h2, h3 without h1 */
    {true, true, true, 3u, true},     /* 7: normal rearward limit */
};

static void test_the_level_counts_the_bits_set(void)
{
    for (unsigned p = 0; p < 8u; p++) {
        lm_leg_feedback f = hbits(patterns[p].h1, patterns[p].h2, patterns[p].h3);
        TEST_ASSERT_EQUAL_UINT8_MESSAGE(patterns[p].level, lm_leg_hbit_level(&f), "pattern");
    }
}

static void test_only_the_four_patterns_a_hip_can_pass_through_are_plausible(void)
{
    unsigned plausible = 0;
    for (unsigned p = 0; p < 8u; p++) {
        lm_leg_feedback f = hbits(patterns[p].h1, patterns[p].h2, patterns[p].h3);
        TEST_ASSERT_EQUAL_MESSAGE(patterns[p].plausible, lm_leg_hbits_plausible(&f), "pattern");
        plausible += lm_leg_hbits_plausible(&f) ? 1u : 0u;
    }
    TEST_ASSERT_EQUAL_UINT(4u, plausible);
}

static void test_only_h1_h2_h3_all_clear_is_the_forward_limit(void)
{
    for (unsigned p = 0; p < 8u; p++) {
        lm_leg_feedback f = hbits(patterns[p].h1, patterns[p].h2, patterns[p].h3);
        TEST_ASSERT_EQUAL_MESSAGE(p == 0u, lm_leg_at_forward_limit(&f), "pattern");
    }
}

static void test_the_pattern_packs_h1_h2_h3_into_bits_0_1_2(void)
{
    for (unsigned p = 0; p < 8u; p++) {
        lm_leg_feedback f = hbits(patterns[p].h1, patterns[p].h2, patterns[p].h3);
        TEST_ASSERT_EQUAL_HEX8(p, lm_leg_hbit_pattern(&f));
    }
}

static void test_the_other_sensors_do_not_change_any_reading(void)
{
    lm_leg_feedback f = hbits(true, true, false);
    f.knee_raised = true;
    f.knee_lowered = true;
    f.contact = true;
    f.hip_mrad = -1;
    f.knee_mrad = 32767;
    TEST_ASSERT_EQUAL_UINT8(2u, lm_leg_hbit_level(&f));
    TEST_ASSERT_TRUE(lm_leg_hbits_plausible(&f));
    TEST_ASSERT_FALSE(lm_leg_at_forward_limit(&f));
    TEST_ASSERT_EQUAL_HEX8(0x03, lm_leg_hbit_pattern(&f));
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_the_level_counts_the_bits_set);
    RUN_TEST(test_only_the_four_patterns_a_hip_can_pass_through_are_plausible);
    RUN_TEST(test_only_h1_h2_h3_all_clear_is_the_forward_limit);
    RUN_TEST(test_the_pattern_packs_h1_h2_h3_into_bits_0_1_2);
    RUN_TEST(test_the_other_sensors_do_not_change_any_reading);
    return UNITY_END();
}

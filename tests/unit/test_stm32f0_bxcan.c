/* Unity tests of the STM32F042 port's pure bxCAN parts (firmware/port/stm32f0/bxcan_config.c):
 * the bit-timing calculation and the acceptance-filter layout.  Expected values are worked
 * out by hand from RM0091 §29.7.7 (bit time = (1 + BS1 + BS2) tq, tq = (BRP+1)/PCLK, sample
 * point at the end of BS1; CAN_BTR: BRP 9:0, TS1 19:16, TS2 22:20, SJW 25:24, each the value
 * minus one) and §29.7.4 (16-bit list mode: STID << 5, FR1 15:0 / 31:16, FR2 15:0 / 31:16),
 * not by calling the code under test. */
#include <stdbool.h>
#include <stdint.h>

#include "bxcan_config.h"
#include "unity.h"

void setUp(void)
{
}

void tearDown(void)
{
}

static lm_bxcan_timing_req req(uint32_t pclk, uint32_t rate)
{
    lm_bxcan_timing_req r = {
        .pclk_hz = pclk,
        .bitrate = rate,
        .sample_permille = 875u,
        .sample_tol_permille = 25u,
        .sjw_tq = 1u,
    };
    return r;
}

static void expect_timing(const lm_bxcan_timing_req *r, unsigned prescaler, unsigned tq,
                          unsigned bs1, unsigned bs2, unsigned sjw, unsigned sample,
                          uint32_t btr)
{
    lm_bxcan_timing t;
    TEST_ASSERT_EQUAL_INT(LM_BXCAN_TIMING_OK, lm_bxcan_bit_timing(r, &t));
    TEST_ASSERT_EQUAL_UINT(prescaler, t.prescaler);
    TEST_ASSERT_EQUAL_UINT(tq, t.tq_per_bit);
    TEST_ASSERT_EQUAL_UINT(bs1, t.bs1);
    TEST_ASSERT_EQUAL_UINT(bs2, t.bs2);
    TEST_ASSERT_EQUAL_UINT(sjw, t.sjw);
    TEST_ASSERT_EQUAL_UINT(sample, t.sample_permille);
    TEST_ASSERT_EQUAL_UINT32(r->bitrate, t.bitrate);
    TEST_ASSERT_EQUAL_HEX32(btr, t.btr);
    /* the bit really takes pclk / bitrate clocks */
    TEST_ASSERT_EQUAL_UINT32(r->pclk_hz / r->bitrate, (uint32_t)t.prescaler * t.tq_per_bit);
    TEST_ASSERT_EQUAL_UINT(t.tq_per_bit, 1u + t.bs1 + t.bs2);
}

/* ---- bit timing ------------------------------------------------------------------------ */

/* The design point: 48 MHz / 500 kbit/s = 96 clocks a bit = 6 x 16 tq (24 tq would need
 * BS1 = 20 > 16); BS1 13, BS2 2: sample point 14/16 = 87.5 % exactly.
 * BTR = BRP 5 | TS1 12 << 16 | TS2 1 << 20 | SJW 0 << 24 = 0x001C0005. */
static void test_500k_from_48mhz_is_prescaler_6_16tq_875(void)
{
    lm_bxcan_timing_req r = req(48000000u, 500000u);
    expect_timing(&r, 6u, 16u, 13u, 2u, 1u, 875u, 0x001C0005u);
}

/* 8 tq (12 x 8, 7/8) also hits 87.5 %: the tie goes to more quanta per bit (16). */
static void test_250k_from_48mhz_prefers_16tq_over_8tq(void)
{
    lm_bxcan_timing_req r = req(48000000u, 250000u);
    expect_timing(&r, 12u, 16u, 13u, 2u, 1u, 875u, 0x001C000Bu);
}

static void test_1m_and_125k_from_48mhz(void)
{
    lm_bxcan_timing_req r = req(48000000u, 1000000u);  /* 48 = 3 x 16 */
    expect_timing(&r, 3u, 16u, 13u, 2u, 1u, 875u, 0x001C0002u);
    r = req(48000000u, 125000u);  /* 384 = 24 x 16 */
    expect_timing(&r, 24u, 16u, 13u, 2u, 1u, 875u, 0x001C0017u);
}

/* The PLL-failed fallback, HSI 8 MHz: 16 clocks a bit = 1 x 16 tq, the same split. */
static void test_500k_from_8mhz(void)
{
    lm_bxcan_timing_req r = req(8000000u, 500000u);
    expect_timing(&r, 1u, 16u, 13u, 2u, 1u, 875u, 0x001C0000u);
}

/* 36 MHz: 72 clocks; 16 does not divide 72.  Candidates: 8 tq (x9): 7/8 = 87.5 % exactly;
 * 9 tq: 8/9 = 88.9 %; 12 tq: 11/12 = 91.7 %; 18 tq: 16/18 = 88.9 %; 24 tq: BS1 capped at 16,
 * 17/24 = 70.8 %.  So 9 x 8 tq, BS1 6, BS2 1: BTR = 8 | 5 << 16 | 0 << 20 = 0x00050008. */
static void test_500k_from_36mhz_takes_the_exact_8tq_split(void)
{
    lm_bxcan_timing_req r = req(36000000u, 500000u);
    expect_timing(&r, 9u, 8u, 6u, 1u, 1u, 875u, 0x00050008u);
}

/* SJW 4 needs BS2 >= 4: at 16 tq the best is BS1 11, BS2 4: 12/16 = 75 % (the others are
 * worse: 24 tq 17/24, 12 tq 8/12, 8 tq 4/8), 125 per mille from the wanted point: refused at
 * a 25 per mille tolerance, taken at 125.  BTR = 5 | 10 << 16 | 3 << 20 | 3 << 24. */
static void test_sjw_never_exceeds_bs2(void)
{
    lm_bxcan_timing_req r = req(48000000u, 500000u);
    r.sjw_tq = 4u;
    lm_bxcan_timing t;
    TEST_ASSERT_EQUAL_INT(LM_BXCAN_TIMING_SAMPLE_POINT, lm_bxcan_bit_timing(&r, &t));
    r.sample_tol_permille = 125u;
    expect_timing(&r, 6u, 16u, 11u, 4u, 4u, 750u, 0x033A0005u);
}

/* Sample point 95 %: the nearest is 15/16 = 93.75 % (12.5 per mille off; 8 tq could only
 * reach 7/8 with BS2 >= 1): refused at 10 per mille, taken at 13 and reported as 938
 * (15000 / 16 = 937.5, rounded half up). */
static void test_a_sample_point_out_of_reach_is_refused(void)
{
    lm_bxcan_timing_req r = req(48000000u, 500000u);
    r.sample_permille = 950u;
    r.sample_tol_permille = 10u;
    lm_bxcan_timing t = {0};
    t.btr = 0xDEADBEEFu;
    TEST_ASSERT_EQUAL_INT(LM_BXCAN_TIMING_SAMPLE_POINT, lm_bxcan_bit_timing(&r, &t));
    TEST_ASSERT_EQUAL_HEX32(0xDEADBEEFu, t.btr); /* untouched */
    r.sample_tol_permille = 13u;
    expect_timing(&r, 6u, 16u, 14u, 1u, 1u, 938u, 0x000D0005u);
}

static void test_impossible_rates_are_refused(void)
{
    lm_bxcan_timing t;
    lm_bxcan_timing_req r = req(4000000u, 1000000u);  /* 4 clocks a bit < 8 tq */
    TEST_ASSERT_EQUAL_INT(LM_BXCAN_TIMING_NO_DIVISOR, lm_bxcan_bit_timing(&r, &t));
    r = req(48500000u, 500000u);  /* 97 clocks: a prime above 25 */
    TEST_ASSERT_EQUAL_INT(LM_BXCAN_TIMING_NO_DIVISOR, lm_bxcan_bit_timing(&r, &t));
    r = req(48000000u, 33333u);  /* not a divisor of PCLK: the rate would be off */
    TEST_ASSERT_EQUAL_INT(LM_BXCAN_TIMING_NO_DIVISOR, lm_bxcan_bit_timing(&r, &t));
    r = req(48000000u, 1000u);  /* 48000 clocks: 1920 x 25 is the least prescaler, > 1024 */
    TEST_ASSERT_EQUAL_INT(LM_BXCAN_TIMING_NO_DIVISOR, lm_bxcan_bit_timing(&r, &t));
    /* 2 kbit/s: 24000 clocks = 960 x 25 or 1000 x 24 (within BRP's 1024), BS1 capped at 16:
     * 17/25 = 68 % or 17/24 = 70.8 %, both far from 87.5 %: refused at 25 per mille, at 200
     * the nearer, 24 tq: BTR = 999 | 15 << 16 | 6 << 20 */
    r = req(48000000u, 2000u);
    TEST_ASSERT_EQUAL_INT(LM_BXCAN_TIMING_SAMPLE_POINT, lm_bxcan_bit_timing(&r, &t));
    r.sample_tol_permille = 200u;
    expect_timing(&r, 1000u, 24u, 16u, 7u, 1u, 708u, 0x006F03E7u);
}

static void test_bad_arguments_are_refused(void)
{
    lm_bxcan_timing t;
    lm_bxcan_timing_req r = req(0u, 500000u);
    TEST_ASSERT_EQUAL_INT(LM_BXCAN_TIMING_BAD_ARG, lm_bxcan_bit_timing(&r, &t));
    r = req(48000000u, 0u);
    TEST_ASSERT_EQUAL_INT(LM_BXCAN_TIMING_BAD_ARG, lm_bxcan_bit_timing(&r, &t));
    r = req(48000000u, 500000u);
    r.sample_permille = 499u;
    TEST_ASSERT_EQUAL_INT(LM_BXCAN_TIMING_BAD_ARG, lm_bxcan_bit_timing(&r, &t));
    r.sample_permille = 951u;
    TEST_ASSERT_EQUAL_INT(LM_BXCAN_TIMING_BAD_ARG, lm_bxcan_bit_timing(&r, &t));
    r.sample_permille = 875u;
    r.sjw_tq = 0u;
    TEST_ASSERT_EQUAL_INT(LM_BXCAN_TIMING_BAD_ARG, lm_bxcan_bit_timing(&r, &t));
    r.sjw_tq = 5u;
    TEST_ASSERT_EQUAL_INT(LM_BXCAN_TIMING_BAD_ARG, lm_bxcan_bit_timing(&r, &t));
    TEST_ASSERT_EQUAL_INT(LM_BXCAN_TIMING_BAD_ARG, lm_bxcan_bit_timing(NULL, &t));
    r.sjw_tq = 1u;
    TEST_ASSERT_EQUAL_INT(LM_BXCAN_TIMING_BAD_ARG, lm_bxcan_bit_timing(&r, NULL));
}

/* ---- filters --------------------------------------------------------------------------- */

/* Is id accepted by the banks?  List mode: a data frame with a standard id passes when a slot
 * of an active bank equals STID << 5 (RTR = IDE = 0, EXID bits 0). */
static bool accepts(const lm_bxcan_filters *f, uint16_t id)
{
    const uint32_t want = (uint32_t)id << 5;
    for (unsigned b = 0u; b < 14u; b++) {
        if ((f->fa1r >> b & 1u) == 0u) {
            continue;
        }
        const uint32_t slot[4] = {f->fr1[b] & 0xFFFFu, f->fr1[b] >> 16, f->fr2[b] & 0xFFFFu,
                                  f->fr2[b] >> 16};
        for (unsigned s = 0u; s < 4u; s++) {
            if (slot[s] == want) {
                return true;
            }
        }
    }
    return false;
}

static void test_slot_is_the_standard_id_shifted_by_5(void)
{
    TEST_ASSERT_EQUAL_HEX16(0x0200u, lm_bxcan_filter_slot(0x010u));
    TEST_ASSERT_EQUAL_HEX16(0xFFE0u, lm_bxcan_filter_slot(0x7FFu));
    TEST_ASSERT_EQUAL_HEX16(0xE020u, lm_bxcan_filter_slot(0x701u));
}

/* k = 4: 13 ids (0x010, 0x081-0x084, 0x181-0x184, 0x701-0x704) in 4 banks, the last three
 * slots repeating 0x704 (slot 0xE080). */
static void test_four_legs_bank_registers(void)
{
    lm_bxcan_filters f;
    TEST_ASSERT_TRUE(lm_bxcan_filters_for_legs(4u, &f));
    TEST_ASSERT_EQUAL_UINT(4u, f.banks);
    TEST_ASSERT_EQUAL_UINT(13u, f.ids);
    const uint32_t fr1[4] = {0x10200200u, 0x30201080u, 0xE0203080u, 0xE080E080u};
    const uint32_t fr2[4] = {0x10601040u, 0x30603040u, 0xE060E040u, 0xE080E080u};
    TEST_ASSERT_EQUAL_HEX32_ARRAY(fr1, f.fr1, 4);
    TEST_ASSERT_EQUAL_HEX32_ARRAY(fr2, f.fr2, 4);
    for (unsigned b = 4u; b < 14u; b++) {
        TEST_ASSERT_EQUAL_HEX32(0u, f.fr1[b]);
        TEST_ASSERT_EQUAL_HEX32(0u, f.fr2[b]);
    }
    TEST_ASSERT_EQUAL_HEX32(0x0Fu, f.fm1r);  /* list mode */
    TEST_ASSERT_EQUAL_HEX32(0x0Fu, f.fa1r);  /* active */
    TEST_ASSERT_EQUAL_HEX32(0u, f.fs1r);     /* dual 16-bit scale */
    TEST_ASSERT_EQUAL_HEX32(0u, f.ffa1r);    /* FIFO 0 */
}

/* k = 6: 19 ids in 5 banks, one padding slot (0x706 again, slot 0xE0C0). */
static void test_six_legs_bank_registers(void)
{
    lm_bxcan_filters f;
    TEST_ASSERT_TRUE(lm_bxcan_filters_for_legs(6u, &f));
    TEST_ASSERT_EQUAL_UINT(5u, f.banks);
    TEST_ASSERT_EQUAL_UINT(19u, f.ids);
    const uint32_t fr1[5] = {0x10200200u, 0x10A01080u, 0x30603040u, 0xE02030C0u, 0xE0A0E080u};
    const uint32_t fr2[5] = {0x10601040u, 0x302010C0u, 0x30A03080u, 0xE060E040u, 0xE0C0E0C0u};
    TEST_ASSERT_EQUAL_HEX32_ARRAY(fr1, f.fr1, 5);
    TEST_ASSERT_EQUAL_HEX32_ARRAY(fr2, f.fr2, 5);
    TEST_ASSERT_EQUAL_HEX32(0x1Fu, f.fm1r);
    TEST_ASSERT_EQUAL_HEX32(0x1Fu, f.fa1r);
}

/* For every k: exactly the ids the controller node takes pass, each in exactly one of the
 * first 1 + 3k slots, and the padding slots repeat the last id. */
static void test_every_id_in_exactly_one_slot_and_nothing_else_passes(void)
{
    for (uint8_t k = 1u; k <= 8u; k++) {
        lm_bxcan_filters f;
        TEST_ASSERT_TRUE(lm_bxcan_filters_for_legs(k, &f));
        const unsigned ids = 1u + 3u * k;
        TEST_ASSERT_EQUAL_UINT(ids, f.ids);
        TEST_ASSERT_EQUAL_UINT((ids + 3u) / 4u, f.banks);
        uint16_t slot[56];
        for (unsigned b = 0u; b < f.banks; b++) {
            slot[4 * b + 0] = (uint16_t)(f.fr1[b] & 0xFFFFu);
            slot[4 * b + 1] = (uint16_t)(f.fr1[b] >> 16);
            slot[4 * b + 2] = (uint16_t)(f.fr2[b] & 0xFFFFu);
            slot[4 * b + 3] = (uint16_t)(f.fr2[b] >> 16);
        }
        for (uint16_t id = 0u; id <= 0x7FFu; id++) {
            const bool wanted = id == 0x010u || (id > 0x080u && id <= 0x080u + k) ||
                                (id > 0x180u && id <= 0x180u + k) ||
                                (id > 0x700u && id <= 0x700u + k);
            TEST_ASSERT_EQUAL_MESSAGE(wanted, accepts(&f, id), "accepted set");
            if (wanted) {
                unsigned n = 0u;
                for (unsigned s = 0u; s < ids; s++) {
                    n += slot[s] == (uint16_t)(id << 5) ? 1u : 0u;
                }
                TEST_ASSERT_EQUAL_UINT_MESSAGE(1u, n, "slots holding the id");
            }
        }
        for (unsigned s = ids; s < 4u * f.banks; s++) {
            TEST_ASSERT_EQUAL_HEX16((uint16_t)((0x700u + k) << 5), slot[s]);
        }
    }
}

static void test_leg_counts_outside_1_to_8_are_refused(void)
{
    lm_bxcan_filters f;
    f.banks = 99u;
    TEST_ASSERT_FALSE(lm_bxcan_filters_for_legs(0u, &f));
    TEST_ASSERT_FALSE(lm_bxcan_filters_for_legs(9u, &f));
    TEST_ASSERT_FALSE(lm_bxcan_filters_for_legs(4u, NULL));
    TEST_ASSERT_EQUAL_UINT(99u, f.banks);  /* untouched */
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_500k_from_48mhz_is_prescaler_6_16tq_875);
    RUN_TEST(test_250k_from_48mhz_prefers_16tq_over_8tq);
    RUN_TEST(test_1m_and_125k_from_48mhz);
    RUN_TEST(test_500k_from_8mhz);
    RUN_TEST(test_500k_from_36mhz_takes_the_exact_8tq_split);
    RUN_TEST(test_sjw_never_exceeds_bs2);
    RUN_TEST(test_a_sample_point_out_of_reach_is_refused);
    RUN_TEST(test_impossible_rates_are_refused);
    RUN_TEST(test_bad_arguments_are_refused);
    RUN_TEST(test_slot_is_the_standard_id_shifted_by_5);
    RUN_TEST(test_four_legs_bank_registers);
    RUN_TEST(test_six_legs_bank_registers);
    RUN_TEST(test_every_id_in_exactly_one_slot_and_nothing_else_passes);
    RUN_TEST(test_leg_counts_outside_1_to_8_are_refused);
    return UNITY_END();
}

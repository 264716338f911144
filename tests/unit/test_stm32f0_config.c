/* Unity tests of the STM32F042 port's configuration page parser
 * (firmware/port/stm32f0/config_page.c): the CRC-32, an erased page, a valid page, and each
 * way a page can be wrong.  The pages are written out byte by byte here from the format in
 * config_page.h; their CRCs were computed independently with Python's zlib.crc32. */
#include <stdint.h>
#include <string.h>

#include "config_page.h"
#include "unity.h"

#define CATALOG_COUNT 26u  /* the firmware catalog's size (gait ids 0..25) */

void setUp(void)
{
}

void tearDown(void)
{
}

/* gait 2 (slow_trot: two feet down at the least), min_support_legs 2, 5000 us:
 * 4c4d4346 01 02 02 00 88130000, zlib.crc32 = 0xab159d99 (little-endian 99 9d 15 ab); the
 * same page tests/python/test_stm32f0_config.py expects scripts/stm32f0_config.py to write */
static const uint8_t good[16] = {0x4C, 0x4D, 0x43, 0x46, 0x01, 0x02, 0x02, 0x00,
                                 0x88, 0x13, 0x00, 0x00, 0x99, 0x9D, 0x15, 0xAB};

/* Rewrites the CRC after a field was changed, so the field's own check is the one reached. */
static void recrc(uint8_t p[16])
{
    const uint32_t c = lm_cfgpage_crc32(p, 12u);
    p[12] = (uint8_t)c;
    p[13] = (uint8_t)(c >> 8);
    p[14] = (uint8_t)(c >> 16);
    p[15] = (uint8_t)(c >> 24);
}

static lm_cfgpage_result parse(const uint8_t p[16])
{
    lm_cfgpage c = {0xAAu, 0xAAu, 0xAAAAAAAAu};
    lm_cfgpage_result r = lm_cfgpage_parse(p, CATALOG_COUNT, &c);
    if (r != LM_CFGPAGE_OK && r != LM_CFGPAGE_ERASED) {
        /* a refused page leaves the output alone */
        TEST_ASSERT_EQUAL_UINT8(0xAAu, c.gait_id);
        TEST_ASSERT_EQUAL_UINT32(0xAAAAAAAAu, c.step_period_us);
    }
    return r;
}

static void test_crc32_check_value(void)
{
    const uint8_t s[9] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
    TEST_ASSERT_EQUAL_HEX32(0xCBF43926u, lm_cfgpage_crc32(s, 9u)); /* the CRC-32 check value */
    TEST_ASSERT_EQUAL_HEX32(0x00000000u, lm_cfgpage_crc32(s, 0u));
    TEST_ASSERT_EQUAL_HEX32(0xAB159D99u, lm_cfgpage_crc32(good, 12u));
}

static void test_a_valid_page_is_read(void)
{
    lm_cfgpage c;
    TEST_ASSERT_EQUAL_INT(LM_CFGPAGE_OK, lm_cfgpage_parse(good, CATALOG_COUNT, &c));
    TEST_ASSERT_EQUAL_UINT8(2u, c.gait_id);
    TEST_ASSERT_EQUAL_UINT8(2u, c.min_support_legs);
    TEST_ASSERT_EQUAL_UINT32(5000u, c.step_period_us);
}

/* the defaults written out: gait 0, 0 legs, 1000 us; zlib.crc32 = 0x564279c8 */
static void test_a_page_with_the_defaults_written_out(void)
{
    const uint8_t p[16] = {0x4C, 0x4D, 0x43, 0x46, 0x01, 0x00, 0x00, 0x00,
                           0xE8, 0x03, 0x00, 0x00, 0xC8, 0x79, 0x42, 0x56};
    lm_cfgpage c;
    TEST_ASSERT_EQUAL_INT(LM_CFGPAGE_OK, lm_cfgpage_parse(p, CATALOG_COUNT, &c));
    TEST_ASSERT_EQUAL_UINT8(0u, c.gait_id);
    TEST_ASSERT_EQUAL_UINT32(1000u, c.step_period_us);
}

static void test_an_erased_page_gives_the_defaults(void)
{
    uint8_t p[16];
    memset(p, 0xFF, sizeof p);
    lm_cfgpage c = {9u, 9u, 9u};
    TEST_ASSERT_EQUAL_INT(LM_CFGPAGE_ERASED, lm_cfgpage_parse(p, CATALOG_COUNT, &c));
    TEST_ASSERT_EQUAL_UINT8(0u, c.gait_id);
    TEST_ASSERT_EQUAL_UINT8(0u, c.min_support_legs);
    TEST_ASSERT_EQUAL_UINT32(1000u, c.step_period_us);
    /* one byte written is no longer erased: a bad page, not the defaults */
    p[15] = 0xFEu;
    TEST_ASSERT_EQUAL_INT(LM_CFGPAGE_BAD_MAGIC, parse(p));
}

static void test_all_zero_and_bad_magic_are_refused(void)
{
    uint8_t p[16];
    memset(p, 0, sizeof p);
    TEST_ASSERT_EQUAL_INT(LM_CFGPAGE_BAD_MAGIC, parse(p));
    memcpy(p, good, sizeof p);
    p[0] = 0x46; /* "FMCF": the bytes of the magic out of order */
    p[3] = 0x4C;
    TEST_ASSERT_EQUAL_INT(LM_CFGPAGE_BAD_MAGIC, parse(p));
}

static void test_other_versions_are_refused(void)
{
    uint8_t p[16];
    memcpy(p, good, sizeof p);
    p[4] = 2u;
    recrc(p);
    TEST_ASSERT_EQUAL_INT(LM_CFGPAGE_BAD_VERSION, parse(p));
    p[4] = 0u;
    recrc(p);
    TEST_ASSERT_EQUAL_INT(LM_CFGPAGE_BAD_VERSION, parse(p));
}

static void test_any_flipped_bit_fails_the_crc(void)
{
    for (unsigned byte = 5u; byte < 16u; byte++) {  /* after magic and version */
        for (unsigned bit = 0u; bit < 8u; bit++) {
            uint8_t p[16];
            memcpy(p, good, sizeof p);
            p[byte] = (uint8_t)(p[byte] ^ (1u << bit));
            TEST_ASSERT_EQUAL_INT(LM_CFGPAGE_BAD_CRC, parse(p));
        }
    }
}

static void test_reserved_byte_must_be_zero(void)
{
    uint8_t p[16];
    memcpy(p, good, sizeof p);
    p[7] = 1u;
    recrc(p);
    TEST_ASSERT_EQUAL_INT(LM_CFGPAGE_BAD_RESERVED, parse(p));
}

static void test_gait_id_must_be_in_the_catalog(void)
{
    uint8_t p[16];
    memcpy(p, good, sizeof p);
    p[5] = (uint8_t)(CATALOG_COUNT - 1u);  /* the last gait */
    recrc(p);
    TEST_ASSERT_EQUAL_INT(LM_CFGPAGE_OK, parse(p));
    p[5] = (uint8_t)CATALOG_COUNT;
    recrc(p);
    TEST_ASSERT_EQUAL_INT(LM_CFGPAGE_BAD_GAIT, parse(p));
    p[5] = 0xFFu;  /* LM_CTRLNODE_GAIT_CUSTOM is no catalog id */
    recrc(p);
    TEST_ASSERT_EQUAL_INT(LM_CFGPAGE_BAD_GAIT, parse(p));
}

static void test_min_support_legs_at_most_8(void)
{
    uint8_t p[16];
    memcpy(p, good, sizeof p);
    p[6] = 8u;
    recrc(p);
    TEST_ASSERT_EQUAL_INT(LM_CFGPAGE_OK, parse(p));
    p[6] = 9u;
    recrc(p);
    TEST_ASSERT_EQUAL_INT(LM_CFGPAGE_BAD_SUPPORT, parse(p));
}

static void set_step(uint8_t p[16], uint32_t us)
{
    p[8] = (uint8_t)us;
    p[9] = (uint8_t)(us >> 8);
    p[10] = (uint8_t)(us >> 16);
    p[11] = (uint8_t)(us >> 24);
    recrc(p);
}

static void test_step_period_whole_ms_from_1_to_20(void)
{
    uint8_t p[16];
    memcpy(p, good, sizeof p);
    const uint32_t ok[3] = {1000u, 10000u, 20000u};
    for (unsigned i = 0u; i < 3u; i++) {
        set_step(p, ok[i]);
        lm_cfgpage c;
        TEST_ASSERT_EQUAL_INT(LM_CFGPAGE_OK, lm_cfgpage_parse(p, CATALOG_COUNT, &c));
        TEST_ASSERT_EQUAL_UINT32(ok[i], c.step_period_us);
    }
    const uint32_t bad[6] = {0u, 999u, 1500u, 21000u, 20001u, 0xFFFFFFFFu};
    for (unsigned i = 0u; i < 6u; i++) {
        set_step(p, bad[i]);
        TEST_ASSERT_EQUAL_INT(LM_CFGPAGE_BAD_STEP, parse(p));
    }
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_crc32_check_value);
    RUN_TEST(test_a_valid_page_is_read);
    RUN_TEST(test_a_page_with_the_defaults_written_out);
    RUN_TEST(test_an_erased_page_gives_the_defaults);
    RUN_TEST(test_all_zero_and_bad_magic_are_refused);
    RUN_TEST(test_other_versions_are_refused);
    RUN_TEST(test_any_flipped_bit_fails_the_crc);
    RUN_TEST(test_reserved_byte_must_be_zero);
    RUN_TEST(test_gait_id_must_be_in_the_catalog);
    RUN_TEST(test_min_support_legs_at_most_8);
    RUN_TEST(test_step_period_whole_ms_from_1_to_20);
    return UNITY_END();
}

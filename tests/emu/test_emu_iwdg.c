/* Tests of host_sim's IWDG model (host_sim/src/emu_iwdg.c) against RM0091 §23: reset values,
 * the keys (start, reload, register access), the write protection, the SR busy bits for five
 * LSI periods, the timeout = prescaler x (RL + 1) / f_LSI (the manual's timeout table), the
 * port's 50 ms configuration, the window option, a prescaler change while counting, an LSI
 * off its nominal 40 kHz. */
#include "emu_periph.h"
#include "unity.h"

#define KR 0x00u
#define PR 0x04u
#define RLR 0x08u
#define SR 0x0Cu
#define WINR 0x10u
/* 5 LSI periods at 40 kHz */
#define BUSY_NS 125000u

static emu_iwdg w;
static uint64_t now;

static uint32_t rd(uint32_t off)
{
    uint32_t v = 0xDEADBEEFu;
    emu_access a = emu_iwdg_read(&w, off, &v, now);
    TEST_ASSERT_TRUE_MESSAGE(a.ok, a.why);
    return v;
}

static void wr(uint32_t off, uint32_t v)
{
    emu_access a = emu_iwdg_write(&w, off, v, now);
    TEST_ASSERT_TRUE_MESSAGE(a.ok, a.why);
}

static void wr_refused(uint32_t off, uint32_t v)
{
    emu_access a = emu_iwdg_write(&w, off, v, now);
    TEST_ASSERT_FALSE(a.ok);
    TEST_ASSERT_NOT_NULL(a.why);
}

void setUp(void)
{
    emu_iwdg_reset(&w);
    now = 0;
}

void tearDown(void) {}

static void test_reset_values(void)
{
    TEST_ASSERT_EQUAL_HEX32(0u, rd(KR));
    TEST_ASSERT_EQUAL_HEX32(0u, rd(PR));
    TEST_ASSERT_EQUAL_HEX32(0x0FFFu, rd(RLR));
    TEST_ASSERT_EQUAL_HEX32(0u, rd(SR));
    TEST_ASSERT_EQUAL_HEX32(0x0FFFu, rd(WINR));
    TEST_ASSERT_EQUAL_UINT64(UINT64_MAX, emu_iwdg_expiry_ns(&w));
}

static void test_start_counts_down_from_0xfff_at_lsi_over_4(void)
{
    now = 1000u;
    wr(KR, 0xCCCCu);
    /* /4 at 40 kHz: 100 us a count; RL + 1 = 4096 counts: 409.6 ms (RM0091 timeout table) */
    TEST_ASSERT_EQUAL_UINT64(1000u + 409600000u, emu_iwdg_expiry_ns(&w));
    TEST_ASSERT_EQUAL_UINT32(0x0FFFu - 10u, emu_iwdg_counter(&w, 1000u + 1000000u));
    /* a second start key changes nothing */
    now = 5000000u;
    wr(KR, 0xCCCCu);
    TEST_ASSERT_EQUAL_UINT64(1000u + 409600000u, emu_iwdg_expiry_ns(&w));
    /* reload: RLR (0xFFF) again from now */
    wr(KR, 0xAAAAu);
    TEST_ASSERT_EQUAL_UINT64(5000000u + 409600000u, emu_iwdg_expiry_ns(&w));
}

static void test_registers_are_write_protected_without_key_5555(void)
{
    wr_refused(PR, 3u);
    wr_refused(RLR, 10u);
    wr_refused(WINR, 10u);
    wr(KR, 0x5555u);
    wr(PR, 3u);
    wr(KR, 0x1234u); /* any other key protects again */
    wr_refused(RLR, 10u);
    wr(KR, 0x5555u);
    wr(KR, 0xAAAAu); /* and so does a reload */
    wr_refused(RLR, 10u);
    wr_refused(SR, 0u);
    uint32_t v;
    TEST_ASSERT_FALSE(emu_iwdg_read(&w, 0x14u, &v, 0).ok);
}

static void test_busy_flags_for_five_lsi_periods_and_the_old_value_until_then(void)
{
    wr(KR, 0x5555u);
    wr(PR, 3u);
    wr(RLR, 0x123u);
    TEST_ASSERT_EQUAL_HEX32(0x3u, rd(SR)); /* PVU | RVU */
    TEST_ASSERT_EQUAL_HEX32(0u, rd(PR));
    TEST_ASSERT_EQUAL_HEX32(0xFFFu, rd(RLR));
    wr_refused(PR, 4u); /* must wait for PVU */
    now = BUSY_NS - 1u;
    TEST_ASSERT_EQUAL_HEX32(0x3u, rd(SR));
    now = BUSY_NS;
    TEST_ASSERT_EQUAL_HEX32(0u, rd(SR));
    TEST_ASSERT_EQUAL_HEX32(3u, rd(PR));
    TEST_ASSERT_EQUAL_HEX32(0x123u, rd(RLR));
    wr(WINR, 0x0FFFu);
    TEST_ASSERT_EQUAL_HEX32(0x4u, rd(SR)); /* WVU */
}

static void test_the_ports_50_ms_timeout(void)
{
    /* /4, RL = 499: 4 x 500 / 40 kHz = 50 ms */
    wr(KR, 0xCCCCu);
    wr(KR, 0x5555u);
    wr(PR, 0u);
    wr(RLR, 499u);
    now = BUSY_NS;
    TEST_ASSERT_EQUAL_HEX32(0u, rd(SR));
    wr(KR, 0xAAAAu);
    TEST_ASSERT_EQUAL_UINT64(BUSY_NS + 50000000u, emu_iwdg_expiry_ns(&w));
    /* kicked every 1 ms: never expires; stop kicking: 50 ms after the last */
    for (unsigned k = 1; k <= 100; k++) {
        now = BUSY_NS + 1000000u * k;
        TEST_ASSERT_TRUE(now < emu_iwdg_expiry_ns(&w));
        wr(KR, 0xAAAAu);
    }
    TEST_ASSERT_EQUAL_UINT64(now + 50000000u, emu_iwdg_expiry_ns(&w));
    TEST_ASSERT_EQUAL_UINT32(499u - 20u, emu_iwdg_counter(&w, now + 2000000u));
}

static void test_window_reload_too_early_resets_at_once(void)
{
    wr(KR, 0xCCCCu);
    wr(KR, 0x5555u);
    wr(RLR, 1000u);
    now = BUSY_NS;
    wr(WINR, 500u); /* refreshes the counter to 1000 (RM0091 §23.3) */
    TEST_ASSERT_EQUAL_UINT64(BUSY_NS + 1001u * 100000u, emu_iwdg_expiry_ns(&w));
    /* 400 counts later (counter 600 > 500): a reload is too early -> reset now */
    now = BUSY_NS + 400u * 100000u;
    wr(KR, 0xAAAAu);
    TEST_ASSERT_EQUAL_UINT64(now, emu_iwdg_expiry_ns(&w));
}

static void test_window_reload_inside_the_window_is_fine(void)
{
    wr(KR, 0xCCCCu);
    wr(KR, 0x5555u);
    wr(RLR, 1000u);
    now = BUSY_NS;
    wr(WINR, 500u);
    now = BUSY_NS + 600u * 100000u; /* counter 400 <= 500 */
    wr(KR, 0xAAAAu);
    TEST_ASSERT_EQUAL_UINT64(now + 1001u * 100000u, emu_iwdg_expiry_ns(&w));
}

static void test_prescaler_change_while_counting(void)
{
    wr(KR, 0xCCCCu);
    now = 1000000u; /* 10 counts: 4085 */
    wr(KR, 0x5555u);
    wr(PR, 1u); /* /8 from 1.125 ms on */
    /* until then 100 us a count: at 1.125 ms 11 whole counts (4084); then 200 us a count */
    TEST_ASSERT_EQUAL_UINT64(1125000u + 4085u * 200000u, emu_iwdg_expiry_ns(&w));
    now = 2000000u;
    TEST_ASSERT_EQUAL_HEX32(1u, rd(PR));
    TEST_ASSERT_EQUAL_UINT64(1125000u + 4085u * 200000u, emu_iwdg_expiry_ns(&w));
    TEST_ASSERT_EQUAL_UINT32(4084u - 4u, emu_iwdg_counter(&w, 2000000u));
}

static void test_prescaler_256_and_a_slow_lsi(void)
{
    emu_iwdg_set_lsi_hz(&w, 32000u); /* DS10152: 30..50 kHz */
    wr(KR, 0x5555u);
    wr(PR, 7u); /* 7 is /256 as 6 */
    now = 156250u; /* PVU: 5 periods of the 32 kHz LSI */
    TEST_ASSERT_EQUAL_HEX32(0u, rd(SR));
    wr(KR, 0xCCCCu);
    /* 256 x 4096 / 32 kHz = 32.768 s */
    TEST_ASSERT_EQUAL_UINT64(156250u + 32768000000u, emu_iwdg_expiry_ns(&w));
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_reset_values);
    RUN_TEST(test_start_counts_down_from_0xfff_at_lsi_over_4);
    RUN_TEST(test_registers_are_write_protected_without_key_5555);
    RUN_TEST(test_busy_flags_for_five_lsi_periods_and_the_old_value_until_then);
    RUN_TEST(test_the_ports_50_ms_timeout);
    RUN_TEST(test_window_reload_too_early_resets_at_once);
    RUN_TEST(test_window_reload_inside_the_window_is_fine);
    RUN_TEST(test_prescaler_change_while_counting);
    RUN_TEST(test_prescaler_256_and_a_slow_lsi);
    return UNITY_END();
}

/* Tests of host_sim's SysTick model (host_sim/src/emu_systick.c) against PM0215 §4.4: reset
 * values and CALIB, the port's 1 ms tick (CLKSOURCE = 1, RVR = 47999: exactly 48000 HCLK
 * cycles a period), COUNTFLAG cleared by a CSR read, CVR cleared by any write, TICKINT
 * gating the exception, HCLK/8 with its phase, RELOAD = 0, reserved bits, refusals. */
#include "emu_periph.h"
#include "unity.h"

#define CSR 0x0u
#define RVR 0x4u
#define CVR 0x8u
#define CALIB 0xCu

static emu_systick s;

static uint32_t rd(uint32_t off)
{
    uint32_t v = 0xDEADBEEFu;
    emu_access a = emu_systick_read(&s, off, &v);
    TEST_ASSERT_TRUE_MESSAGE(a.ok, a.why);
    return v;
}

static void wr(uint32_t off, uint32_t v)
{
    emu_access a = emu_systick_write(&s, off, v);
    TEST_ASSERT_TRUE_MESSAGE(a.ok, a.why);
}

void setUp(void) { emu_systick_reset(&s); }
void tearDown(void) {}

static void start_1ms(void)
{
    wr(RVR, 47999u);
    wr(CVR, 0u);
    wr(CSR, 0x7u); /* CLKSOURCE (HCLK), TICKINT, ENABLE */
    TEST_ASSERT_TRUE(emu_systick_enabled(&s));
}

static void test_reset_values_and_calib(void)
{
    TEST_ASSERT_EQUAL_HEX32(0u, rd(CSR));
    TEST_ASSERT_EQUAL_HEX32(0u, rd(RVR));
    TEST_ASSERT_EQUAL_HEX32(0u, rd(CVR));
    /* NOREF 0, SKEW 0, TENMS 6000 (1 ms at the 6 MHz HCLK/8 reference, RM0091) */
    TEST_ASSERT_EQUAL_HEX32(0x00001770u, rd(CALIB));
    TEST_ASSERT_EQUAL_UINT64(UINT64_MAX, emu_systick_cycles_to_wrap(&s));
    emu_systick_advance(&s, 1000000u);
    TEST_ASSERT_FALSE(emu_systick_take_pending(&s));
}

static void test_the_ports_1ms_tick_is_exactly_48000_hclk_cycles(void)
{
    start_1ms();
    /* CVR = 0: the first clock reloads 47999, then 47999 counts to 0 */
    TEST_ASSERT_EQUAL_UINT64(48000u, emu_systick_cycles_to_wrap(&s));
    emu_systick_advance(&s, 1u);
    TEST_ASSERT_EQUAL_HEX32(47999u, rd(CVR));
    emu_systick_advance(&s, 47998u);
    TEST_ASSERT_EQUAL_HEX32(1u, rd(CVR));
    TEST_ASSERT_FALSE(emu_systick_take_pending(&s));
    TEST_ASSERT_EQUAL_UINT64(1u, emu_systick_cycles_to_wrap(&s));
    emu_systick_advance(&s, 1u);
    TEST_ASSERT_EQUAL_HEX32(0u, rd(CVR));
    TEST_ASSERT_TRUE(emu_systick_take_pending(&s));
    TEST_ASSERT_FALSE(emu_systick_take_pending(&s));
    TEST_ASSERT_EQUAL_HEX32(0x00010007u, rd(CSR)); /* COUNTFLAG */
    TEST_ASSERT_EQUAL_HEX32(0x00000007u, rd(CSR)); /* cleared by the read */
    TEST_ASSERT_EQUAL_UINT64(48000u, emu_systick_cycles_to_wrap(&s));
    /* 1000 periods in one step: pending once (a level the core takes), counter back at 0 */
    emu_systick_advance(&s, 48000u * 1000u);
    TEST_ASSERT_EQUAL_HEX32(0u, rd(CVR));
    TEST_ASSERT_TRUE(emu_systick_take_pending(&s));
    /* ten periods and five cycles: reload (1 cycle) + 4 counts: 47995 */
    emu_systick_advance(&s, 48000u * 10u + 5u);
    TEST_ASSERT_EQUAL_HEX32(47995u, rd(CVR));
    TEST_ASSERT_EQUAL_UINT64(47995u, emu_systick_cycles_to_wrap(&s));
}

static void test_one_ms_ticks_in_lockstep(void)
{
    start_1ms();
    unsigned ticks = 0;
    for (unsigned k = 0; k < 5000; k++) {
        uint64_t n = emu_systick_cycles_to_wrap(&s);
        TEST_ASSERT_EQUAL_UINT64(48000u, n); /* from every tick to the next */
        emu_systick_advance(&s, n);
        ticks += emu_systick_take_pending(&s) ? 1u : 0u;
    }
    TEST_ASSERT_EQUAL_UINT(5000u, ticks);
}

static void test_tickint_0_sets_countflag_but_pends_nothing(void)
{
    wr(RVR, 99u);
    wr(CSR, 0x5u);
    emu_systick_advance(&s, 100u);
    TEST_ASSERT_FALSE(emu_systick_take_pending(&s));
    TEST_ASSERT_EQUAL_HEX32(0x00010005u, rd(CSR));
}

static void test_a_cvr_write_clears_the_counter_and_countflag(void)
{
    start_1ms();
    emu_systick_advance(&s, 48000u + 100u);
    TEST_ASSERT_EQUAL_HEX32(47999u - 99u, rd(CVR));
    wr(CVR, 12345u); /* any value: clears */
    TEST_ASSERT_EQUAL_HEX32(0u, rd(CVR));
    TEST_ASSERT_EQUAL_HEX32(0x7u, rd(CSR));
    TEST_ASSERT_EQUAL_UINT64(48000u, emu_systick_cycles_to_wrap(&s));
}

static void test_hclk_over_8_keeps_its_phase(void)
{
    wr(RVR, 5999u); /* 6000 reference clocks: 48000 HCLK cycles */
    wr(CSR, 0x3u);  /* CLKSOURCE = 0 */
    TEST_ASSERT_EQUAL_UINT64(48000u, emu_systick_cycles_to_wrap(&s));
    emu_systick_advance(&s, 7u);
    TEST_ASSERT_EQUAL_HEX32(0u, rd(CVR)); /* no reference clock yet */
    TEST_ASSERT_EQUAL_UINT64(48000u - 7u, emu_systick_cycles_to_wrap(&s));
    emu_systick_advance(&s, 1u);
    TEST_ASSERT_EQUAL_HEX32(5999u, rd(CVR)); /* the reload */
    emu_systick_advance(&s, 48000u - 8u - 1u);
    TEST_ASSERT_FALSE(emu_systick_take_pending(&s));
    emu_systick_advance(&s, 1u);
    TEST_ASSERT_TRUE(emu_systick_take_pending(&s));
}

static void test_reload_0_never_fires(void)
{
    wr(RVR, 0u);
    wr(CSR, 0x7u);
    TEST_ASSERT_EQUAL_UINT64(UINT64_MAX, emu_systick_cycles_to_wrap(&s));
    emu_systick_advance(&s, 1000u);
    TEST_ASSERT_FALSE(emu_systick_take_pending(&s));
    TEST_ASSERT_EQUAL_HEX32(0x7u, rd(CSR));
}

static void test_disabled_does_not_count_and_reserved_bits_read_0(void)
{
    wr(RVR, 0xFFFFFFFFu);
    TEST_ASSERT_EQUAL_HEX32(0x00FFFFFFu, rd(RVR));
    start_1ms();
    emu_systick_advance(&s, 10u);
    wr(CSR, 0xFFFEFFF8u); /* ENABLE etc. off; COUNTFLAG and reserved bits not writable */
    TEST_ASSERT_EQUAL_HEX32(0u, rd(CSR));
    TEST_ASSERT_FALSE(emu_systick_enabled(&s));
    emu_systick_advance(&s, 1000000u);
    TEST_ASSERT_EQUAL_HEX32(47999u - 9u, rd(CVR));
    TEST_ASSERT_EQUAL_UINT64(UINT64_MAX, emu_systick_cycles_to_wrap(&s));
}

static void test_refused_accesses(void)
{
    TEST_ASSERT_FALSE(emu_systick_write(&s, CALIB, 0u).ok);
    uint32_t v;
    TEST_ASSERT_FALSE(emu_systick_read(&s, 0x10u, &v).ok);
    TEST_ASSERT_FALSE(emu_systick_write(&s, 0x2u, 0u).ok);
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_reset_values_and_calib);
    RUN_TEST(test_the_ports_1ms_tick_is_exactly_48000_hclk_cycles);
    RUN_TEST(test_one_ms_ticks_in_lockstep);
    RUN_TEST(test_tickint_0_sets_countflag_but_pends_nothing);
    RUN_TEST(test_a_cvr_write_clears_the_counter_and_countflag);
    RUN_TEST(test_hclk_over_8_keeps_its_phase);
    RUN_TEST(test_reload_0_never_fires);
    RUN_TEST(test_disabled_does_not_count_and_reserved_bits_read_0);
    RUN_TEST(test_refused_accesses);
    return UNITY_END();
}

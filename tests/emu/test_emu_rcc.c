/* Tests of host_sim's RCC / FLASH ACR / GPIO model (host_sim/src/emu_rcc.c) against RM0091
 * §6, §3.5.1 and §8: reset values, the port's clock set-up (HSE 8 MHz -> PLL x6 -> 48 MHz with
 * LATENCY 1 and the prefetch buffer), oscillator start-up times, the switch that waits for
 * its clock, PLL configuration locked while PLLON, the HSI/2 x12 fallback on a board without
 * a crystal, prescalers, clocks that cannot be stopped while in use, FLASH_ACR rules, GPIO
 * storage (BSRR/BRR, IDR) and the CAN pins, RCC_CSR reset flags and the LSI. */
#include "emu_periph.h"
#include "unity.h"

#define RCC_CR      (EMU_RCC_BASE + 0x00u)
#define RCC_CFGR    (EMU_RCC_BASE + 0x04u)
#define RCC_APB1RSTR (EMU_RCC_BASE + 0x10u)
#define RCC_AHBENR  (EMU_RCC_BASE + 0x14u)
#define RCC_APB1ENR (EMU_RCC_BASE + 0x1Cu)
#define RCC_CSR     (EMU_RCC_BASE + 0x24u)
#define RCC_CFGR2   (EMU_RCC_BASE + 0x2Cu)
#define RCC_CR2     (EMU_RCC_BASE + 0x34u)
#define FLASH_ACR   (EMU_FLASH_BASE + 0x00u)
#define GPIOA(o)    (EMU_GPIOA_BASE + (o))
#define GPIOB(o)    (EMU_GPIOB_BASE + (o))

static emu_rcc rcc;
static uint64_t now;

static uint32_t rd(uint32_t addr)
{
    uint32_t v = 0xDEADBEEFu;
    emu_access a = emu_rcc_read(&rcc, addr, &v, now);
    TEST_ASSERT_TRUE_MESSAGE(a.ok, a.why);
    return v;
}

static void wr(uint32_t addr, uint32_t v)
{
    emu_access a = emu_rcc_write(&rcc, addr, v, now);
    TEST_ASSERT_TRUE_MESSAGE(a.ok, a.why);
}

static void wr_refused(uint32_t addr, uint32_t v)
{
    emu_access a = emu_rcc_write(&rcc, addr, v, now);
    TEST_ASSERT_FALSE(a.ok);
    TEST_ASSERT_NOT_NULL(a.why);
}

static void at(uint64_t t)
{
    now = t;
    emu_rcc_advance(&rcc, now);
}

void setUp(void)
{
    emu_rcc_reset(&rcc);
    now = 0;
}

void tearDown(void) {}

/* PLLSRC = HSE/PREDIV (10), PLLMUL x6 (0100) */
#define CFGR_PLL_HSE_X6 0x00110000u
/* PLLSRC = HSI/2 (00), PLLMUL x12 (1010) */
#define CFGR_PLL_HSI2_X12 0x00280000u

static void test_reset_values(void)
{
    TEST_ASSERT_EQUAL_HEX32(0x00000083u, rd(RCC_CR)); /* HSION, HSIRDY, HSITRIM 16 */
    TEST_ASSERT_EQUAL_HEX32(0u, rd(RCC_CFGR));
    TEST_ASSERT_EQUAL_HEX32(0x00000014u, rd(RCC_AHBENR));
    TEST_ASSERT_EQUAL_HEX32(0u, rd(RCC_APB1ENR));
    TEST_ASSERT_EQUAL_HEX32(0x0C000000u, rd(RCC_CSR)); /* PORRSTF, PINRSTF */
    TEST_ASSERT_EQUAL_HEX32(0u, rd(RCC_CFGR2));
    TEST_ASSERT_EQUAL_HEX32(0x00000080u, rd(RCC_CR2));
    TEST_ASSERT_EQUAL_HEX32(0x00000030u, rd(FLASH_ACR)); /* PRFTBE, PRFTBS */
    TEST_ASSERT_EQUAL_UINT32(8000000u, emu_rcc_sysclk_hz(&rcc));
    TEST_ASSERT_EQUAL_UINT32(8000000u, emu_rcc_hclk_hz(&rcc));
    TEST_ASSERT_EQUAL_UINT32(8000000u, emu_rcc_pclk_hz(&rcc));
    TEST_ASSERT_EQUAL_UINT(0u, emu_rcc_flash_latency(&rcc));
    TEST_ASSERT_TRUE(emu_rcc_prefetch(&rcc));
    TEST_ASSERT_FALSE(emu_rcc_can_clocked(&rcc));
    TEST_ASSERT_FALSE(emu_rcc_can_pins(&rcc));
    TEST_ASSERT_EQUAL_UINT64(UINT64_MAX, emu_rcc_next_event_ns(&rcc));
    wr(RCC_AHBENR, 0x00060014u); /* IOPAEN, IOPBEN */
    TEST_ASSERT_EQUAL_HEX32(0x28000000u, rd(GPIOA(0x00)));
    TEST_ASSERT_EQUAL_HEX32(0x0C000000u, rd(GPIOA(0x08)));
    TEST_ASSERT_EQUAL_HEX32(0x24000000u, rd(GPIOA(0x0C)));
    TEST_ASSERT_EQUAL_HEX32(0u, rd(GPIOB(0x00)));
}

static void test_the_ports_clock_sequence_hse_pll_x6_48mhz(void)
{
    now = 1000u;
    wr(RCC_CR, 0x00010083u); /* HSEON */
    TEST_ASSERT_EQUAL_UINT64(1000u + 2000000u, emu_rcc_next_event_ns(&rcc));
    at(1000u + 1999999u);
    TEST_ASSERT_EQUAL_HEX32(0x00010083u, rd(RCC_CR));
    at(1000u + 2000000u);
    TEST_ASSERT_EQUAL_HEX32(0x00030083u, rd(RCC_CR)); /* HSERDY */
    TEST_ASSERT_EQUAL_UINT64(UINT64_MAX, emu_rcc_next_event_ns(&rcc));
    wr(FLASH_ACR, 0x00000011u); /* LATENCY 1, PRFTBE */
    TEST_ASSERT_EQUAL_HEX32(0x00000031u, rd(FLASH_ACR));
    wr(RCC_CFGR2, 0u);
    wr(RCC_CFGR, CFGR_PLL_HSE_X6);
    TEST_ASSERT_EQUAL_HEX32(CFGR_PLL_HSE_X6, rd(RCC_CFGR));
    wr(RCC_CR, 0x01030083u); /* PLLON */
    uint64_t lock = now + 200000u;
    TEST_ASSERT_EQUAL_UINT64(lock, emu_rcc_next_event_ns(&rcc));
    at(lock - 1u);
    TEST_ASSERT_EQUAL_HEX32(0x01030083u, rd(RCC_CR));
    at(lock);
    TEST_ASSERT_EQUAL_HEX32(0x03030083u, rd(RCC_CR)); /* PLLRDY */
    wr(RCC_CFGR, CFGR_PLL_HSE_X6 | 0x2u);             /* SW = PLL */
    TEST_ASSERT_EQUAL_HEX32(CFGR_PLL_HSE_X6 | 0xAu, rd(RCC_CFGR)); /* SWS = PLL */
    TEST_ASSERT_EQUAL_UINT32(48000000u, emu_rcc_sysclk_hz(&rcc));
    TEST_ASSERT_EQUAL_UINT32(48000000u, emu_rcc_hclk_hz(&rcc));
    TEST_ASSERT_EQUAL_UINT32(48000000u, emu_rcc_pclk_hz(&rcc));
    TEST_ASSERT_EQUAL_UINT(1u, emu_rcc_flash_latency(&rcc));
    TEST_ASSERT_TRUE(emu_rcc_prefetch(&rcc));
    TEST_ASSERT_EQUAL_UINT(2u, emu_rcc_sysclk_source(&rcc));
    TEST_ASSERT_EQUAL_UINT(2u, emu_rcc_pll_source(&rcc));
}

static void test_a_switch_to_a_clock_not_ready_waits_for_it(void)
{
    /* PLL configured and on, SW = PLL before PLLRDY: SWS stays HSI until the lock */
    wr(RCC_CFGR, CFGR_PLL_HSI2_X12);
    wr(RCC_CR, 0x01000083u);
    wr(FLASH_ACR, 0x11u);
    wr(RCC_CFGR, CFGR_PLL_HSI2_X12 | 0x2u);
    TEST_ASSERT_EQUAL_HEX32(CFGR_PLL_HSI2_X12 | 0x2u, rd(RCC_CFGR)); /* SWS = HSI */
    TEST_ASSERT_EQUAL_UINT32(8000000u, emu_rcc_hclk_hz(&rcc));
    TEST_ASSERT_EQUAL_UINT64(200000u, emu_rcc_next_event_ns(&rcc));
    at(200000u);
    TEST_ASSERT_EQUAL_HEX32(CFGR_PLL_HSI2_X12 | 0xAu, rd(RCC_CFGR));
    TEST_ASSERT_EQUAL_UINT32(48000000u, emu_rcc_hclk_hz(&rcc));
    /* HSI48 selected while off: no switch; on: switch after its start-up */
    wr(RCC_CFGR, CFGR_PLL_HSI2_X12 | 0x3u);
    TEST_ASSERT_EQUAL_HEX32(CFGR_PLL_HSI2_X12 | 0xBu, rd(RCC_CFGR) | 0x3u);
    TEST_ASSERT_EQUAL_UINT32(8u, rd(RCC_CFGR) & 0xCu); /* SWS still PLL */
    wr(RCC_CR2, 0x00010080u);                          /* HSI48ON */
    TEST_ASSERT_EQUAL_UINT64(now + 6000u, emu_rcc_next_event_ns(&rcc));
    at(now + 6000u);
    TEST_ASSERT_EQUAL_HEX32(0x00030080u, rd(RCC_CR2));
    TEST_ASSERT_EQUAL_UINT32(0xCu, rd(RCC_CFGR) & 0xCu); /* SWS = HSI48 */
    TEST_ASSERT_EQUAL_UINT32(48000000u, emu_rcc_sysclk_hz(&rcc));
}

static void test_pll_configuration_is_locked_while_pllon(void)
{
    wr(RCC_CFGR, CFGR_PLL_HSI2_X12);
    wr(RCC_CR, 0x01000083u);
    wr_refused(RCC_CFGR, CFGR_PLL_HSE_X6);
    wr_refused(RCC_CFGR, CFGR_PLL_HSI2_X12 | 0x00020000u); /* PLLXTPRE */
    wr_refused(RCC_CFGR2, 1u);
    TEST_ASSERT_EQUAL_HEX32(CFGR_PLL_HSI2_X12, rd(RCC_CFGR));
    TEST_ASSERT_EQUAL_HEX32(0u, rd(RCC_CFGR2));
    wr(RCC_CFGR, CFGR_PLL_HSI2_X12 | 0x80u); /* other bits: fine */
    wr(RCC_CR, 0x00000083u);                 /* PLL off: writable again */
    TEST_ASSERT_EQUAL_HEX32(0x00000083u, rd(RCC_CR));
    wr(RCC_CFGR, CFGR_PLL_HSE_X6);
    wr(RCC_CFGR2, 1u); /* PREDIV /2, the same bit as PLLXTPRE */
    TEST_ASSERT_EQUAL_HEX32(CFGR_PLL_HSE_X6 | 0x00020000u, rd(RCC_CFGR));
}

static void test_pll_out_of_range_is_refused(void)
{
    wr(RCC_CR, 0x00010083u);
    at(2000000u);
    wr(RCC_CFGR, 0x00190000u); /* HSE x8 = 64 MHz */
    wr_refused(RCC_CR, 0x01030083u);
    wr(RCC_CFGR, 0u);
    wr(RCC_CFGR2, 0xFu);       /* HSI/16 = 0.5 MHz input */
    wr(RCC_CFGR, 0x00088000u); /* PLLSRC HSI/PREDIV, x4 */
    wr_refused(RCC_CR, 0x01030083u);
    TEST_ASSERT_EQUAL_HEX32(0x00030083u, rd(RCC_CR));
}

static void test_a_board_without_a_crystal_never_gets_hserdy_and_falls_back_to_hsi2_x12(void)
{
    emu_rcc_set_hse_present(&rcc, false);
    wr(RCC_CR, 0x00010083u);
    TEST_ASSERT_EQUAL_UINT64(UINT64_MAX, emu_rcc_next_event_ns(&rcc));
    at(100000000u); /* 100 ms */
    TEST_ASSERT_EQUAL_HEX32(0x00010083u, rd(RCC_CR));
    /* a PLL from the missing HSE never locks */
    wr(RCC_CFGR, CFGR_PLL_HSE_X6);
    wr(RCC_CR, 0x01010083u);
    TEST_ASSERT_EQUAL_UINT64(UINT64_MAX, emu_rcc_next_event_ns(&rcc));
    /* fallback: HSE off, PLL off, HSI/2 x 12 */
    wr(RCC_CR, 0x00000083u);
    wr(RCC_CFGR, CFGR_PLL_HSI2_X12);
    wr(RCC_CR, 0x01000083u);
    TEST_ASSERT_EQUAL_UINT64(now + 200000u, emu_rcc_next_event_ns(&rcc));
    at(now + 200000u);
    wr(FLASH_ACR, 0x11u);
    wr(RCC_CFGR, CFGR_PLL_HSI2_X12 | 2u);
    TEST_ASSERT_EQUAL_HEX32(CFGR_PLL_HSI2_X12 | 0xAu, rd(RCC_CFGR));
    TEST_ASSERT_EQUAL_UINT32(48000000u, emu_rcc_pclk_hz(&rcc));
}

static void test_bus_prescalers(void)
{
    wr(RCC_CFGR, CFGR_PLL_HSI2_X12);
    wr(RCC_CR, 0x01000083u);
    at(200000u);
    wr(FLASH_ACR, 0x11u);
    wr(RCC_CFGR, CFGR_PLL_HSI2_X12 | 0x580u | 2u); /* HPRE /2 (1000), PPRE /4 (101) */
    TEST_ASSERT_EQUAL_UINT32(48000000u, emu_rcc_sysclk_hz(&rcc));
    TEST_ASSERT_EQUAL_UINT32(24000000u, emu_rcc_hclk_hz(&rcc));
    TEST_ASSERT_EQUAL_UINT32(6000000u, emu_rcc_pclk_hz(&rcc));
    wr(RCC_CFGR, CFGR_PLL_HSI2_X12 | 0x7F0u | 2u); /* HPRE /512 (1111), PPRE /16 (111) */
    TEST_ASSERT_EQUAL_UINT32(93750u, emu_rcc_hclk_hz(&rcc));
    TEST_ASSERT_EQUAL_UINT32(5859u, emu_rcc_pclk_hz(&rcc));
    wr(RCC_CFGR, CFGR_PLL_HSI2_X12 | 0xC0u | 2u); /* HPRE /64 (1100) */
    TEST_ASSERT_EQUAL_UINT32(750000u, emu_rcc_hclk_hz(&rcc));
    TEST_ASSERT_EQUAL_UINT32(750000u, emu_rcc_pclk_hz(&rcc));
}

static void test_clocks_in_use_cannot_be_stopped(void)
{
    wr(RCC_CR, 0x00010083u);
    at(2000000u);
    wr(RCC_CFGR, CFGR_PLL_HSE_X6);
    wr(RCC_CR, 0x01030083u);
    at(2200000u);
    wr(FLASH_ACR, 0x11u);
    wr(RCC_CFGR, CFGR_PLL_HSE_X6 | 2u);
    wr(RCC_CR, 0x00000000u); /* try to stop HSI, HSE and the PLL */
    /* HSE and PLL stay (SYSCLK = PLL from HSE); HSI is free to stop */
    TEST_ASSERT_EQUAL_HEX32(0x03030000u, rd(RCC_CR));
    TEST_ASSERT_EQUAL_UINT32(48000000u, emu_rcc_hclk_hz(&rcc));
    /* HSEBYP cannot change while HSEON */
    wr_refused(RCC_CR, 0x03070000u);
}

static void test_flash_acr_rules(void)
{
    wr_refused(FLASH_ACR, 0x12u); /* LATENCY 2: reserved */
    wr(FLASH_ACR, 0x01u);         /* prefetch off */
    TEST_ASSERT_EQUAL_HEX32(0x01u, rd(FLASH_ACR));
    TEST_ASSERT_FALSE(emu_rcc_prefetch(&rcc));
    wr(FLASH_ACR, 0x11u);
    wr(RCC_CFGR, CFGR_PLL_HSI2_X12);
    wr(RCC_CR, 0x01000083u);
    at(200000u);
    wr(RCC_CFGR, CFGR_PLL_HSI2_X12 | 2u);
    wr_refused(FLASH_ACR, 0x10u); /* 0 WS at 48 MHz */
    TEST_ASSERT_EQUAL_HEX32(0x31u, rd(FLASH_ACR));
    uint32_t v;
    TEST_ASSERT_FALSE(emu_rcc_read(&rcc, EMU_FLASH_BASE + 0x0Cu, &v, now).ok); /* FLASH_SR */
    TEST_ASSERT_FALSE(emu_rcc_read(&rcc, EMU_FLASH_BASE + 0x3FCu, &v, now).ok);
}

static void test_gpio_storage_bsrr_brr_idr_and_clock_gate(void)
{
    uint32_t v;
    TEST_ASSERT_FALSE(emu_rcc_read(&rcc, GPIOA(0x00), &v, 0).ok); /* IOPAEN = 0 */
    TEST_ASSERT_FALSE(emu_rcc_write(&rcc, GPIOB(0x14), 1u, 0).ok);
    wr(RCC_AHBENR, 0x00020014u);
    wr(GPIOA(0x00), 0x28000001u);  /* PA0 output */
    wr(GPIOA(0x0C), 0x24000004u);  /* PA1 pull-up */
    wr(GPIOA(0x18), 0x00010001u);  /* BSRR: set and reset PA0: set wins */
    TEST_ASSERT_EQUAL_HEX32(0x0001u, rd(GPIOA(0x14)));
    TEST_ASSERT_EQUAL_HEX32(0u, rd(GPIOA(0x18))); /* write-only: reads 0 */
    /* IDR: PA0 output 1, PA1 pull-up 1, PA13 pull-up (reset) 1, the rest 0 */
    TEST_ASSERT_EQUAL_HEX32(0x2003u, rd(GPIOA(0x10)));
    wr(GPIOA(0x18), 0x00010000u); /* reset PA0 */
    TEST_ASSERT_EQUAL_HEX32(0u, rd(GPIOA(0x14)));
    wr(GPIOA(0x14), 0xFFFFFFFFu); /* ODR: 16 bits */
    TEST_ASSERT_EQUAL_HEX32(0xFFFFu, rd(GPIOA(0x14)));
    wr(GPIOA(0x28), 0x00008001u); /* BRR */
    TEST_ASSERT_EQUAL_HEX32(0x7FFEu, rd(GPIOA(0x14)));
    TEST_ASSERT_FALSE(emu_rcc_write(&rcc, GPIOA(0x10), 0u, now).ok); /* IDR read-only */
    TEST_ASSERT_FALSE(emu_rcc_write(&rcc, GPIOA(0x1C), 0u, now).ok); /* LCKR */
    TEST_ASSERT_FALSE(emu_rcc_read(&rcc, GPIOA(0x2C), &v, now).ok);
    TEST_ASSERT_FALSE(emu_rcc_read(&rcc, GPIOB(0x00), &v, now).ok); /* IOPBEN = 0 */
}

static void test_can_pins_pa11_pa12_or_pb8_pb9_af4_with_the_clock(void)
{
    wr(RCC_AHBENR, 0x00020014u);
    wr(GPIOA(0x00), 0x2A800000u); /* PA11, PA12 alternate function (10) */
    TEST_ASSERT_FALSE(emu_rcc_can_pins(&rcc)); /* AF0 */
    wr(GPIOA(0x24), 0x00044000u); /* AFRH: PA11 AF4, PA12 AF4 */
    TEST_ASSERT_TRUE(emu_rcc_can_pins(&rcc));
    wr(GPIOA(0x24), 0x00041000u); /* PA11 AF1 */
    TEST_ASSERT_FALSE(emu_rcc_can_pins(&rcc));
    wr(GPIOA(0x24), 0x00044000u);
    wr(RCC_AHBENR, 0x00000014u); /* GPIOA clock off */
    TEST_ASSERT_FALSE(emu_rcc_can_pins(&rcc));
    wr(RCC_AHBENR, 0x00040014u); /* GPIOB */
    wr(GPIOB(0x00), 0x000A0000u);
    wr(GPIOB(0x24), 0x00000044u);
    TEST_ASSERT_TRUE(emu_rcc_can_pins(&rcc));
    /* the bxCAN clock and reset bits */
    wr(RCC_APB1ENR, 1u << 25);
    TEST_ASSERT_TRUE(emu_rcc_can_clocked(&rcc));
    wr(RCC_APB1RSTR, 1u << 25);
    TEST_ASSERT_TRUE(emu_rcc_can_in_reset(&rcc));
    wr(RCC_APB1RSTR, 0u);
    TEST_ASSERT_FALSE(emu_rcc_can_in_reset(&rcc));
}

static void test_cfgr_writable_bits_and_the_pllxtpre_alias(void)
{
    wr(RCC_CFGR, 0xFFFFFFFFu); /* PLL off: all writable; SW = HSI48 (off): SWS stays HSI */
    TEST_ASSERT_EQUAL_HEX32(0xFF3FC7F3u, rd(RCC_CFGR));
    TEST_ASSERT_EQUAL_HEX32(0x1u, rd(RCC_CFGR2)); /* PLLXTPRE is PREDIV[0] */
    wr(RCC_CFGR2, 0xFFFFFFFEu);
    TEST_ASSERT_EQUAL_HEX32(0xEu, rd(RCC_CFGR2));
    TEST_ASSERT_EQUAL_HEX32(0xFF3DC7F3u, rd(RCC_CFGR));
}

static void test_reset_flags_rmvf_and_system_reset(void)
{
    wr(RCC_CSR, 0x01000000u); /* RMVF */
    TEST_ASSERT_EQUAL_HEX32(0u, rd(RCC_CSR));
    emu_rcc_system_reset(&rcc, EMU_RCC_CSR_IWDGRSTF | EMU_RCC_CSR_PINRSTF);
    TEST_ASSERT_EQUAL_HEX32(0x24000000u, rd(RCC_CSR));
    emu_rcc_system_reset(&rcc, EMU_RCC_CSR_SFTRSTF | EMU_RCC_CSR_PINRSTF);
    TEST_ASSERT_EQUAL_HEX32(0x34000000u, rd(RCC_CSR)); /* accumulated until RMVF */
    /* the crystal's absence survives a system reset */
    emu_rcc_set_hse_present(&rcc, false);
    emu_rcc_system_reset(&rcc, 0);
    wr(RCC_CR, 0x00010083u);
    TEST_ASSERT_EQUAL_UINT64(UINT64_MAX, emu_rcc_next_event_ns(&rcc));
}

static void test_lsi_start_up_and_the_iwdg_forcing_it(void)
{
    wr(RCC_CSR, 0x0C000001u); /* LSION */
    TEST_ASSERT_EQUAL_UINT64(85000u, emu_rcc_next_event_ns(&rcc));
    at(84999u);
    TEST_ASSERT_EQUAL_HEX32(0x0C000001u, rd(RCC_CSR));
    at(85000u);
    TEST_ASSERT_EQUAL_HEX32(0x0C000003u, rd(RCC_CSR));
    wr(RCC_CSR, 0x0C000000u);
    TEST_ASSERT_EQUAL_HEX32(0x0C000000u, rd(RCC_CSR));
    emu_rcc_force_lsi(&rcc, 100000u);
    at(185000u);
    TEST_ASSERT_EQUAL_HEX32(0x0C000002u, rd(RCC_CSR)); /* LSIRDY, LSION stays 0 */
    wr(RCC_CSR, 0x0C000000u);                          /* cannot stop it */
    TEST_ASSERT_EQUAL_HEX32(0x0C000002u, rd(RCC_CSR));
}

static void test_the_pll_unlocks_when_its_input_stops(void)
{
    wr(RCC_CR, 0x00010083u);
    at(2000000u);
    wr(RCC_CFGR, CFGR_PLL_HSE_X6);
    wr(RCC_CR, 0x01030083u);
    at(2200000u);
    TEST_ASSERT_EQUAL_HEX32(0x03030083u, rd(RCC_CR));
    wr(RCC_CR, 0x01000083u); /* HSE off (SYSCLK is HSI): the PLL loses its input */
    TEST_ASSERT_EQUAL_HEX32(0x01000083u, rd(RCC_CR));
    wr(RCC_CR, 0x01010083u); /* HSE on again: 2 ms start-up, then 200 us lock */
    TEST_ASSERT_EQUAL_UINT64(now + 2000000u, emu_rcc_next_event_ns(&rcc));
    at(now + 2000000u);
    TEST_ASSERT_EQUAL_HEX32(0x01030083u, rd(RCC_CR));
    TEST_ASSERT_EQUAL_UINT64(now + 200000u, emu_rcc_next_event_ns(&rcc));
    at(now + 200000u);
    TEST_ASSERT_EQUAL_HEX32(0x03030083u, rd(RCC_CR));
}

static void test_hsi14_and_hsi_restart_times(void)
{
    wr(RCC_CR2, 0x00000081u); /* HSI14ON */
    TEST_ASSERT_EQUAL_UINT64(2000u, emu_rcc_next_event_ns(&rcc));
    at(1999u);
    TEST_ASSERT_EQUAL_HEX32(0x00000081u, rd(RCC_CR2));
    at(2000u);
    TEST_ASSERT_EQUAL_HEX32(0x00000083u, rd(RCC_CR2)); /* HSI14RDY */
    wr(RCC_CR2, 0x00000080u);
    TEST_ASSERT_EQUAL_HEX32(0x00000080u, rd(RCC_CR2));
    /* HSI stopped while SYSCLK runs on HSE, then restarted: HSIRDY after 2 us */
    wr(RCC_CR, 0x00010083u);
    at(2002000u);
    wr(RCC_CFGR, 0x1u); /* SW = HSE */
    TEST_ASSERT_EQUAL_HEX32(0x5u, rd(RCC_CFGR));
    wr(RCC_CR, 0x00030080u); /* HSION = 0 (HSITRIM kept) */
    TEST_ASSERT_EQUAL_HEX32(0x00030080u, rd(RCC_CR));
    wr(RCC_CR, 0x00030081u);
    TEST_ASSERT_EQUAL_UINT64(now + 2000u, emu_rcc_next_event_ns(&rcc));
    at(now + 2000u);
    TEST_ASSERT_EQUAL_HEX32(0x00030083u, rd(RCC_CR));
    /* back to HSI; now HSE can be stopped */
    wr(RCC_CFGR, 0x0u);
    TEST_ASSERT_EQUAL_HEX32(0x0u, rd(RCC_CFGR));
    wr(RCC_CR, 0x00000083u);
    TEST_ASSERT_EQUAL_HEX32(0x00000083u, rd(RCC_CR));
}

static void test_reserved_offsets_are_refused(void)
{
    uint32_t v;
    TEST_ASSERT_FALSE(emu_rcc_read(&rcc, EMU_RCC_BASE + 0x38u, &v, 0).ok);
    TEST_ASSERT_FALSE(emu_rcc_write(&rcc, EMU_RCC_BASE + 0x3FCu, 0, 0).ok);
    TEST_ASSERT_FALSE(emu_rcc_read(&rcc, EMU_RCC_BASE + 0x02u, &v, 0).ok);
    TEST_ASSERT_TRUE(emu_rcc_owns(EMU_RCC_BASE + 0x3FCu));
    TEST_ASSERT_TRUE(emu_rcc_owns(EMU_GPIOB_BASE));
    TEST_ASSERT_FALSE(emu_rcc_owns(EMU_GPIOB_BASE + 0x400u));
    TEST_ASSERT_FALSE(emu_rcc_owns(EMU_BXCAN_BASE));
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_reset_values);
    RUN_TEST(test_the_ports_clock_sequence_hse_pll_x6_48mhz);
    RUN_TEST(test_a_switch_to_a_clock_not_ready_waits_for_it);
    RUN_TEST(test_pll_configuration_is_locked_while_pllon);
    RUN_TEST(test_pll_out_of_range_is_refused);
    RUN_TEST(test_a_board_without_a_crystal_never_gets_hserdy_and_falls_back_to_hsi2_x12);
    RUN_TEST(test_bus_prescalers);
    RUN_TEST(test_clocks_in_use_cannot_be_stopped);
    RUN_TEST(test_flash_acr_rules);
    RUN_TEST(test_gpio_storage_bsrr_brr_idr_and_clock_gate);
    RUN_TEST(test_can_pins_pa11_pa12_or_pb8_pb9_af4_with_the_clock);
    RUN_TEST(test_cfgr_writable_bits_and_the_pllxtpre_alias);
    RUN_TEST(test_reset_flags_rmvf_and_system_reset);
    RUN_TEST(test_lsi_start_up_and_the_iwdg_forcing_it);
    RUN_TEST(test_the_pll_unlocks_when_its_input_stops);
    RUN_TEST(test_hsi14_and_hsi_restart_times);
    RUN_TEST(test_reserved_offsets_are_refused);
    return UNITY_END();
}

/**
 * @file emu_rcc.c
 * @brief RCC (RM0091 §6), the FLASH interface's ACR (RM0091 §3) and GPIOA/GPIOB (RM0091 §8)
 *        of the STM32F042, as register models.
 *
 * RCC at 0x40021000 (RM0091 §6.4, offsets; every other offset refused):
 *   0x00 RCC_CR      §6.4.1  HSION 0, HSIRDY 1 (r), HSITRIM 7:3, HSICAL 15:8 (r), HSEON 16,
 *                            HSERDY 17 (r), HSEBYP 18, CSSON 19, PLLON 24, PLLRDY 25 (r).
 *                            Reset 0x0000xx83 (HSICAL, factory-trimmed: the model reads 0x00).
 *   0x04 RCC_CFGR    §6.4.2  SW 1:0, SWS 3:2 (r), HPRE 7:4, PPRE 10:8, ADCPRE 14, PLLSRC 16:15,
 *                            PLLXTPRE 17 (= CFGR2.PREDIV[0]), PLLMUL 21:18, MCO 27:24,
 *                            MCOPRE 30:28, PLLNODIV 31.  Reset 0.
 *   0x08 RCC_CIR     §6.4.3  the ready-interrupt enables are stored; the flags are not
 *                            modelled (read 0) - the port polls the ready bits.
 *   0x0C RCC_APB2RSTR, 0x10 RCC_APB1RSTR (CANRST 25), 0x14 RCC_AHBENR (reset 0x00000014:
 *                            SRAMEN, FLITFEN; IOPAEN 17, IOPBEN 18), 0x18 RCC_APB2ENR,
 *                            0x1C RCC_APB1ENR (CANEN 25), 0x28 RCC_AHBRSTR, 0x30 RCC_CFGR3:
 *                            storage (§6.4.4..§6.4.13).
 *   0x20 RCC_BDCR    §6.4.9  storage; LSERDY never sets (no 32 kHz crystal on the board).
 *   0x24 RCC_CSR     §6.4.10 LSION 0, LSIRDY 1 (r), RMVF 24 (write 1: clear the reset flags),
 *                            OBLRSTF 25, PINRSTF 26, PORRSTF 27, SFTRSTF 28, IWDGRSTF 29,
 *                            WWDGRSTF 30, LPWRRSTF 31 (r).  After power-on 0x0C000000.
 *   0x2C RCC_CFGR2   §6.4.12 PREDIV 3:0 (divide by PREDIV + 1).
 *   0x34 RCC_CR2     §6.4.14 HSI14ON 0, HSI14RDY 1 (r), HSI14DIS 2, HSI14TRIM 7:3, HSI14CAL
 *                            15:8 (r), HSI48ON 16, HSI48RDY 17 (r), HSI48CAL 31:24 (r).
 *                            Reset 0x00000080 (calibration values: 0 here).
 * Rules (§6.2): a switch (SW) to a clock that is not ready happens when it becomes ready
 * (§6.2.6: "If a clock source which is not yet ready is selected, the switch will occur when
 * the clock source becomes ready"); HSION, HSEON, HSI48ON and PLLON cannot be cleared while
 * that clock drives SYSCLK directly or through the PLL (the write's clear is ignored, as the
 * hardware does); PLLSRC, PLLXTPRE, PLLMUL and PREDIV "can be written only when the PLL is
 * disabled" (a change while PLLON = 1 is refused); HSEBYP only while HSEON = 0 (refused
 * otherwise); PLLON with an output above 48 MHz or an input outside 1..24 MHz (DS10152
 * PLL characteristics) is refused.  Start-up times are EMU_RCC_*_STARTUP_NS in the header.
 * SYSCLK: HSI 8 MHz, HSE 8 MHz, PLL, HSI48 48 MHz; HCLK = SYSCLK / HPRE; PCLK = HCLK / PPRE.
 *
 * FLASH at 0x40022000 (RM0091 §3.5.1): 0x00 FLASH_ACR LATENCY 2:0 (000 zero wait states up to
 * 24 MHz, 001 one wait state above; other values reserved: refused, as is LATENCY 0 while
 * SYSCLK is above 24 MHz), PRFTBE 4, PRFTBS 5 (r, follows PRFTBE at once).  Reset 0x00000030.
 * The flash programming registers (KEYR, OPTKEYR, SR, CR, AR, OBR, WRPR) are not modelled:
 * refused.
 *
 * GPIOA 0x48000000 / GPIOB 0x48000400 (RM0091 §8.4), storage: MODER 0x00 (reset GPIOA
 * 0x28000000: PA13/PA14 SWD, GPIOB 0), OTYPER 0x04, OSPEEDR 0x08 (GPIOA 0x0C000000), PUPDR 0x0C
 * (GPIOA 0x24000000), IDR 0x10 (r), ODR 0x14, BSRR 0x18 (w, reads 0: bits 15:0 set, 31:16
 * reset, set wins), AFRL 0x20, AFRH 0x24, BRR 0x28 (w, reads 0).  LCKR 0x1C is not modelled
 * (refused).  IDR: no external circuit is modelled - an output pin reads its ODR bit, a pin
 * with pull-up reads 1, every other pin 0.  An access while the port's clock is off
 * (AHBENR.IOPxEN = 0) is refused (on silicon it reads 0 and writes are lost).
 */
#include "emu_periph.h"

/* RCC_CR */
#define CR_HSION   (1u << 0)
#define CR_HSIRDY  (1u << 1)
#define CR_HSITRIM (0x1Fu << 3)
#define CR_HSEON   (1u << 16)
#define CR_HSERDY  (1u << 17)
#define CR_HSEBYP  (1u << 18)
#define CR_CSSON   (1u << 19)
#define CR_PLLON   (1u << 24)
#define CR_PLLRDY  (1u << 25)
/* RCC_CFGR */
#define CFGR_SW       0x3u
#define CFGR_SWS      (0x3u << 2)
#define CFGR_PLLBITS  0x003F8000u /* PLLSRC, PLLXTPRE, PLLMUL */
#define CFGR_PLLXTPRE (1u << 17)
#define CFGR_RW       0xFF3FC7F3u
#define SW_HSI 0u
#define SW_HSE 1u
#define SW_PLL 2u
#define SW_HSI48 3u
/* RCC_CR2 */
#define CR2_HSI14ON  (1u << 0)
#define CR2_HSI14RDY (1u << 1)
#define CR2_HSI48ON  (1u << 16)
#define CR2_HSI48RDY (1u << 17)
/* RCC_CSR */
#define CSR_LSION  (1u << 0)
#define CSR_LSIRDY (1u << 1)
#define CSR_RMVF   (1u << 24)
#define CSR_FLAGS  0xFE000000u
/* RCC_AHBENR / APB1ENR / APB1RSTR */
#define AHBENR_IOPAEN (1u << 17)
#define AHBENR_IOPBEN (1u << 18)
#define APB1_CAN      (1u << 25)
/* FLASH_ACR */
#define ACR_LATENCY 0x7u
#define ACR_PRFTBE  (1u << 4)
#define ACR_PRFTBS  (1u << 5)

#define NEVER UINT64_MAX

static emu_access ok(void) { return (emu_access){true, 0}; }
static emu_access refuse(const char *why) { return (emu_access){false, why}; }

static uint64_t after(uint64_t t, uint64_t d)
{
    return t >= NEVER - d ? NEVER : t + d;
}

/* ---------------------------------------------------------------------------------- */
/* clocks                                                                              */

static uint32_t sws(const emu_rcc *r) { return (r->cfgr >> 2) & 3u; }
static uint32_t pllsrc(const emu_rcc *r) { return (r->cfgr >> 15) & 3u; }

static uint32_t pll_mul(uint32_t cfgr)
{
    uint32_t m = ((cfgr >> 18) & 0xFu) + 2u;
    return m > 16u ? 16u : m;
}

/* PLL input frequency for the configuration (cfgr, cfgr2) */
static uint32_t pll_in_hz(uint32_t cfgr, uint32_t cfgr2)
{
    uint32_t div = (cfgr2 & 0xFu) + 1u;
    switch ((cfgr >> 15) & 3u) {
    case 0:
        return EMU_RCC_HSI_HZ / 2u; /* PLLSRC 00: HSI/2 (PREDIV not used) */
    case 1:
        return EMU_RCC_HSI_HZ / div;
    case 2:
        return EMU_RCC_HSE_HZ / div;
    default:
        return EMU_RCC_HSI48_HZ / div;
    }
}

static uint32_t pll_out_hz(uint32_t cfgr, uint32_t cfgr2)
{
    return pll_in_hz(cfgr, cfgr2) * pll_mul(cfgr);
}

/* when the PLL's input is ready */
static uint64_t pll_input_ready(const emu_rcc *r)
{
    switch (pllsrc(r)) {
    case 0:
    case 1:
        return r->hsi_ready_ns;
    case 2:
        return r->hse_ready_ns;
    default:
        return r->hsi48_ready_ns;
    }
}

static uint64_t pll_ready_time(const emu_rcc *r)
{
    if (r->pll_on_ns == NEVER)
        return NEVER;
    uint64_t in = pll_input_ready(r);
    if (in == NEVER)
        return NEVER;
    return after(in > r->pll_on_ns ? in : r->pll_on_ns, EMU_RCC_PLL_LOCK_NS);
}

static bool ready_at(uint64_t t, uint64_t now) { return t != NEVER && now >= t; }

static uint32_t source_hz(const emu_rcc *r, uint32_t sw)
{
    switch (sw) {
    case SW_HSI:
        return EMU_RCC_HSI_HZ;
    case SW_HSE:
        return EMU_RCC_HSE_HZ;
    case SW_PLL:
        return pll_out_hz(r->cfgr, r->cfgr2);
    default:
        return EMU_RCC_HSI48_HZ;
    }
}

uint32_t emu_rcc_sysclk_hz(const emu_rcc *r) { return source_hz(r, sws(r)); }
unsigned emu_rcc_sysclk_source(const emu_rcc *r) { return sws(r); }
unsigned emu_rcc_pll_source(const emu_rcc *r) { return pllsrc(r); }

uint32_t emu_rcc_hclk_hz(const emu_rcc *r)
{
    static const uint32_t shift[8] = {1, 2, 3, 4, 6, 7, 8, 9}; /* /2 /4 /8 /16 /64 ../512 */
    uint32_t hpre = (r->cfgr >> 4) & 0xFu;
    uint32_t sys = emu_rcc_sysclk_hz(r);
    return hpre < 8u ? sys : sys >> shift[hpre - 8u];
}

uint32_t emu_rcc_pclk_hz(const emu_rcc *r)
{
    uint32_t ppre = (r->cfgr >> 8) & 7u;
    uint32_t h = emu_rcc_hclk_hz(r);
    return ppre < 4u ? h : h >> (ppre - 3u);
}

/* is clock `sw` ready now (the oscillator's RDY bit)? */
static bool source_ready(const emu_rcc *r, uint32_t sw)
{
    switch (sw) {
    case SW_HSI:
        return (r->cr & CR_HSIRDY) != 0;
    case SW_HSE:
        return (r->cr & CR_HSERDY) != 0;
    case SW_PLL:
        return (r->cr & CR_PLLRDY) != 0;
    default:
        return (r->cr2 & CR2_HSI48RDY) != 0;
    }
}

void emu_rcc_advance(emu_rcc *r, uint64_t now_ns)
{
    if (now_ns > r->now_ns)
        r->now_ns = now_ns;
    uint64_t now = r->now_ns;
    if ((r->cr & CR_HSION) && ready_at(r->hsi_ready_ns, now))
        r->cr |= CR_HSIRDY;
    if ((r->cr & CR_HSEON) && ready_at(r->hse_ready_ns, now))
        r->cr |= CR_HSERDY;
    if ((r->cr2 & CR2_HSI14ON) && ready_at(r->hsi14_ready_ns, now))
        r->cr2 |= CR2_HSI14RDY;
    if ((r->cr2 & CR2_HSI48ON) && ready_at(r->hsi48_ready_ns, now))
        r->cr2 |= CR2_HSI48RDY;
    if (((r->csr & CSR_LSION) || r->lsi_forced) && ready_at(r->lsi_ready_ns, now))
        r->csr |= CSR_LSIRDY;
    /* the PLL is locked while on with its input running (an input stopped while the PLL is
     * on - allowed when the PLL is not SYSCLK - unlocks it; it relocks after its input) */
    if ((r->cr & CR_PLLON) && ready_at(pll_ready_time(r), now))
        r->cr |= CR_PLLRDY;
    else
        r->cr &= ~CR_PLLRDY;
    /* a pending switch happens when its clock is ready (§6.2.6) */
    uint32_t sw = r->cfgr & CFGR_SW;
    if (sw != sws(r) && source_ready(r, sw))
        r->cfgr = (r->cfgr & ~CFGR_SWS) | (sw << 2);
}

uint64_t emu_rcc_next_event_ns(const emu_rcc *r)
{
    uint64_t t = NEVER;
    uint64_t c[6] = {NEVER, NEVER, NEVER, NEVER, NEVER, NEVER};
    if ((r->cr & CR_HSION) && !(r->cr & CR_HSIRDY))
        c[0] = r->hsi_ready_ns;
    if ((r->cr & CR_HSEON) && !(r->cr & CR_HSERDY))
        c[1] = r->hse_ready_ns;
    if ((r->cr2 & CR2_HSI14ON) && !(r->cr2 & CR2_HSI14RDY))
        c[2] = r->hsi14_ready_ns;
    if ((r->cr2 & CR2_HSI48ON) && !(r->cr2 & CR2_HSI48RDY))
        c[3] = r->hsi48_ready_ns;
    if (((r->csr & CSR_LSION) || r->lsi_forced) && !(r->csr & CSR_LSIRDY))
        c[4] = r->lsi_ready_ns;
    if ((r->cr & CR_PLLON) && !(r->cr & CR_PLLRDY))
        c[5] = pll_ready_time(r);
    for (unsigned i = 0; i < 6; i++)
        if (c[i] < t)
            t = c[i];
    return t;
}

/* ---------------------------------------------------------------------------------- */
/* reset                                                                               */

static void gpio_reset(emu_rcc *r)
{
    r->gpio[0] = (emu_gpio){0x28000000u, 0, 0x0C000000u, 0x24000000u, 0, 0, 0};
    r->gpio[1] = (emu_gpio){0, 0, 0, 0, 0, 0, 0};
}

static void registers_reset(emu_rcc *r)
{
    r->cr = 0x00000083u;
    r->cfgr = 0;
    r->cir = 0;
    r->apb2rstr = r->apb1rstr = 0;
    r->ahbenr = 0x00000014u;
    r->apb2enr = r->apb1enr = 0;
    r->bdcr = 0;
    r->ahbrstr = 0;
    r->cfgr2 = r->cfgr3 = 0;
    r->cr2 = 0x00000080u;
    r->flash_acr = 0x00000030u;
    gpio_reset(r);
    r->lsi_forced = false;
    r->hse_ready_ns = r->hsi14_ready_ns = r->hsi48_ready_ns = r->lsi_ready_ns = NEVER;
    r->hsi_ready_ns = 0; /* HSI runs from reset */
    r->pll_on_ns = NEVER;
    r->now_ns = 0;
}

void emu_rcc_reset(emu_rcc *r)
{
    registers_reset(r);
    r->csr = EMU_RCC_CSR_PORRSTF | EMU_RCC_CSR_PINRSTF; /* 0x0C000000 */
    r->hse_present = true;
}

void emu_rcc_system_reset(emu_rcc *r, uint32_t flags)
{
    uint32_t keep = r->csr & CSR_FLAGS;
    bool hse = r->hse_present;
    registers_reset(r);
    r->csr = keep | (flags & CSR_FLAGS);
    r->hse_present = hse;
}

void emu_rcc_set_hse_present(emu_rcc *r, bool present)
{
    r->hse_present = present;
    if (!present) {
        r->hse_ready_ns = NEVER;
        r->cr &= ~CR_HSERDY;
    }
}

void emu_rcc_force_lsi(emu_rcc *r, uint64_t now_ns)
{
    emu_rcc_advance(r, now_ns);
    if (!r->lsi_forced && !(r->csr & CSR_LSION))
        r->lsi_ready_ns = after(r->now_ns, EMU_RCC_LSI_STARTUP_NS);
    r->lsi_forced = true;
}

/* ---------------------------------------------------------------------------------- */
/* getters                                                                             */

unsigned emu_rcc_flash_latency(const emu_rcc *r) { return r->flash_acr & ACR_LATENCY; }
bool emu_rcc_prefetch(const emu_rcc *r) { return (r->flash_acr & ACR_PRFTBS) != 0; }
bool emu_rcc_can_clocked(const emu_rcc *r) { return (r->apb1enr & APB1_CAN) != 0; }
bool emu_rcc_can_in_reset(const emu_rcc *r) { return (r->apb1rstr & APB1_CAN) != 0; }

static bool pin_af(const emu_gpio *g, unsigned pin, uint32_t af)
{
    uint32_t mode = (g->moder >> (2u * pin)) & 3u;
    uint32_t afr = pin < 8u ? g->afrl : g->afrh;
    return mode == 2u && ((afr >> (4u * (pin & 7u))) & 0xFu) == af;
}

bool emu_rcc_can_pins(const emu_rcc *r)
{
    /* DS10152 Table 14/15: PA11 CAN_RX / PA12 CAN_TX, PB8 CAN_RX / PB9 CAN_TX, all AF4 */
    bool a = (r->ahbenr & AHBENR_IOPAEN) && pin_af(&r->gpio[0], 11, 4) &&
             pin_af(&r->gpio[0], 12, 4);
    bool b = (r->ahbenr & AHBENR_IOPBEN) && pin_af(&r->gpio[1], 8, 4) &&
             pin_af(&r->gpio[1], 9, 4);
    return a || b;
}

bool emu_rcc_owns(uint32_t addr)
{
    return (addr >= EMU_RCC_BASE && addr < EMU_RCC_BASE + EMU_PERIPH_SPAN) ||
           (addr >= EMU_FLASH_BASE && addr < EMU_FLASH_BASE + EMU_PERIPH_SPAN) ||
           (addr >= EMU_GPIOA_BASE && addr < EMU_GPIOA_BASE + EMU_PERIPH_SPAN) ||
           (addr >= EMU_GPIOB_BASE && addr < EMU_GPIOB_BASE + EMU_PERIPH_SPAN);
}

/* ---------------------------------------------------------------------------------- */
/* RCC registers                                                                       */

static const char *const RCC_RESERVED = "RCC: reserved offset (RM0091 §6.4.15 register map)";

static emu_access rcc_read(const emu_rcc *r, uint32_t off, uint32_t *v)
{
    switch (off) {
    case 0x00: *v = r->cr; return ok();
    case 0x04: *v = r->cfgr | ((r->cfgr2 & 1u) << 17); return ok();
    case 0x08: *v = r->cir; return ok();
    case 0x0C: *v = r->apb2rstr; return ok();
    case 0x10: *v = r->apb1rstr; return ok();
    case 0x14: *v = r->ahbenr; return ok();
    case 0x18: *v = r->apb2enr; return ok();
    case 0x1C: *v = r->apb1enr; return ok();
    case 0x20: *v = r->bdcr; return ok();
    case 0x24: *v = r->csr; return ok();
    case 0x28: *v = r->ahbrstr; return ok();
    case 0x2C: *v = r->cfgr2; return ok();
    case 0x30: *v = r->cfgr3; return ok();
    case 0x34: *v = r->cr2; return ok();
    default: return refuse(RCC_RESERVED);
    }
}

/* does SYSCLK come from the oscillator (bit in CR / CR2) directly or through the PLL? */
static bool drives_sysclk(const emu_rcc *r, uint32_t sw_direct, uint32_t pll_srcs)
{
    uint32_t s = sws(r);
    return s == sw_direct || (s == SW_PLL && ((pll_srcs >> pllsrc(r)) & 1u));
}

static emu_access write_cr(emu_rcc *r, uint32_t v)
{
    uint64_t now = r->now_ns;
    uint32_t old = r->cr;
    /* clears that the hardware ignores while the clock is in use (§6.4.1) */
    if (!(v & CR_HSION) && drives_sysclk(r, SW_HSI, 0x3u))
        v |= CR_HSION;
    if (!(v & CR_HSEON) && drives_sysclk(r, SW_HSE, 0x4u))
        v |= CR_HSEON;
    if (!(v & CR_PLLON) && sws(r) == SW_PLL)
        v |= CR_PLLON;
    if ((v & CR_HSEBYP) != (old & CR_HSEBYP) && (old & CR_HSEON))
        return refuse("RCC_CR.HSEBYP changed while HSEON = 1 (RM0091 §6.4.1: written only "
                      "while the HSE oscillator is disabled)");
    if ((v & CR_PLLON) && !(old & CR_PLLON)) {
        uint32_t in = pll_in_hz(r->cfgr, r->cfgr2);
        if (in < 1000000u || in > 24000000u)
            return refuse("RCC: PLLON with a PLL input outside 1..24 MHz (DS10152 PLL "
                          "characteristics)");
        if (pll_out_hz(r->cfgr, r->cfgr2) > EMU_RCC_PLL_MAX_HZ)
            return refuse("RCC: PLLON with a PLL output above 48 MHz (RM0091 §6.2.3)");
    }
    uint32_t cr = (old & (CR_HSIRDY | CR_HSERDY | CR_PLLRDY | 0xFF00u)) |
                  (v & (CR_HSION | CR_HSITRIM | CR_HSEON | CR_HSEBYP | CR_CSSON | CR_PLLON));
    /* HSI */
    if (!(cr & CR_HSION)) {
        cr &= ~CR_HSIRDY;
        r->hsi_ready_ns = NEVER;
    } else if (!(old & CR_HSION)) {
        r->hsi_ready_ns = after(now, EMU_RCC_HSI_STARTUP_NS);
    }
    /* HSE */
    if (!(cr & CR_HSEON)) {
        cr &= ~CR_HSERDY;
        r->hse_ready_ns = NEVER;
    } else if (!(old & CR_HSEON)) {
        r->hse_ready_ns = !r->hse_present ? NEVER
                          : (cr & CR_HSEBYP) ? after(now, EMU_RCC_HSEBYP_STARTUP_NS)
                                             : after(now, EMU_RCC_HSE_STARTUP_NS);
    }
    /* PLL */
    if (!(cr & CR_PLLON)) {
        cr &= ~CR_PLLRDY;
        r->pll_on_ns = NEVER;
    } else if (!(old & CR_PLLON)) {
        r->pll_on_ns = now;
    }
    r->cr = cr;
    return ok();
}

static emu_access write_cfgr(emu_rcc *r, uint32_t v)
{
    uint32_t cur = r->cfgr | ((r->cfgr2 & 1u) << 17);
    if ((r->cr & CR_PLLON) && ((v ^ cur) & CFGR_PLLBITS))
        return refuse("RCC_CFGR: PLLSRC/PLLXTPRE/PLLMUL changed while PLLON = 1 (RM0091 "
                      "§6.4.2: written only while the PLL is disabled)");
    r->cfgr = (r->cfgr & CFGR_SWS) | (v & CFGR_RW & ~CFGR_PLLXTPRE);
    r->cfgr2 = (r->cfgr2 & ~1u) | ((v >> 17) & 1u); /* PLLXTPRE is PREDIV[0] */
    return ok();
}

static emu_access rcc_write(emu_rcc *r, uint32_t off, uint32_t v)
{
    switch (off) {
    case 0x00:
        return write_cr(r, v);
    case 0x04:
        return write_cfgr(r, v);
    case 0x08:
        r->cir = v & 0x00007F00u; /* enables; flags and clear bits not modelled */
        return ok();
    case 0x0C: r->apb2rstr = v; return ok();
    case 0x10: r->apb1rstr = v; return ok();
    case 0x14: r->ahbenr = v; return ok();
    case 0x18: r->apb2enr = v; return ok();
    case 0x1C: r->apb1enr = v; return ok();
    case 0x20:
        r->bdcr = v & ~2u; /* LSERDY never: no LSE crystal */
        return ok();
    case 0x24: {
        uint32_t flags = (v & CSR_RMVF) ? 0u : (r->csr & CSR_FLAGS);
        bool was_on = (r->csr & CSR_LSION) || r->lsi_forced;
        uint32_t csr = flags | (v & CSR_LSION) | (r->csr & CSR_LSIRDY);
        bool on = (csr & CSR_LSION) || r->lsi_forced;
        if (!on) {
            csr &= ~CSR_LSIRDY;
            r->lsi_ready_ns = NEVER;
        } else if (!was_on) {
            r->lsi_ready_ns = after(r->now_ns, EMU_RCC_LSI_STARTUP_NS);
        }
        r->csr = csr;
        return ok();
    }
    case 0x28: r->ahbrstr = v; return ok();
    case 0x2C:
        if ((r->cr & CR_PLLON) && ((v ^ r->cfgr2) & 0xFu))
            return refuse("RCC_CFGR2.PREDIV changed while PLLON = 1 (RM0091 §6.4.12: written "
                          "only while the PLL is disabled)");
        r->cfgr2 = v & 0xFu;
        return ok();
    case 0x30: r->cfgr3 = v; return ok();
    case 0x34: {
        uint32_t old = r->cr2;
        if (!(v & CR2_HSI48ON) && drives_sysclk(r, SW_HSI48, 0x8u))
            v |= CR2_HSI48ON;
        uint32_t cr2 = (old & (CR2_HSI14RDY | CR2_HSI48RDY | 0xFF00FF00u)) |
                       (v & (CR2_HSI14ON | 0x4u | 0xF8u | CR2_HSI48ON));
        if (!(cr2 & CR2_HSI14ON)) {
            cr2 &= ~CR2_HSI14RDY;
            r->hsi14_ready_ns = NEVER;
        } else if (!(old & CR2_HSI14ON)) {
            r->hsi14_ready_ns = after(r->now_ns, EMU_RCC_HSI14_STARTUP_NS);
        }
        if (!(cr2 & CR2_HSI48ON)) {
            cr2 &= ~CR2_HSI48RDY;
            r->hsi48_ready_ns = NEVER;
        } else if (!(old & CR2_HSI48ON)) {
            r->hsi48_ready_ns = after(r->now_ns, EMU_RCC_HSI48_STARTUP_NS);
        }
        r->cr2 = cr2;
        return ok();
    }
    default:
        return refuse(RCC_RESERVED);
    }
}

/* ---------------------------------------------------------------------------------- */
/* FLASH and GPIO                                                                      */

static emu_access flash_access(emu_rcc *r, uint32_t off, uint32_t *rv, const uint32_t *wv)
{
    if (off != 0x00)
        return refuse(off <= 0x20u ? "FLASH: only FLASH_ACR is modelled (the flash "
                                     "programming registers of RM0091 §3.5 are not)"
                                   : "FLASH: reserved offset (RM0091 §3.5.8 register map)");
    if (rv) {
        *rv = r->flash_acr;
        return ok();
    }
    uint32_t lat = *wv & ACR_LATENCY;
    if (lat > 1u)
        return refuse("FLASH_ACR.LATENCY > 1 is reserved (RM0091 §3.5.1)");
    if (lat == 0u && emu_rcc_sysclk_hz(r) > 24000000u)
        return refuse("FLASH_ACR.LATENCY = 0 with SYSCLK above 24 MHz (RM0091 §3.5.1: zero "
                      "wait states only up to 24 MHz)");
    uint32_t pre = *wv & ACR_PRFTBE;
    r->flash_acr = lat | pre | (pre ? ACR_PRFTBS : 0u);
    return ok();
}

static uint32_t gpio_idr(const emu_gpio *g)
{
    uint32_t idr = 0;
    for (unsigned p = 0; p < 16; p++) {
        uint32_t mode = (g->moder >> (2u * p)) & 3u;
        uint32_t pupd = (g->pupdr >> (2u * p)) & 3u;
        uint32_t bit = 0;
        if (mode == 1u)
            bit = (g->odr >> p) & 1u;
        else if (pupd == 1u)
            bit = 1u;
        idr |= bit << p;
    }
    return idr;
}

static emu_access gpio_access(emu_rcc *r, unsigned port, uint32_t off, uint32_t *rv,
                              const uint32_t *wv)
{
    if (!(r->ahbenr & (port == 0 ? AHBENR_IOPAEN : AHBENR_IOPBEN)))
        return refuse(port == 0 ? "GPIOA accessed with its clock off (RCC_AHBENR.IOPAEN = 0, "
                                  "RM0091 §6.4.6)"
                                : "GPIOB accessed with its clock off (RCC_AHBENR.IOPBEN = 0, "
                                  "RM0091 §6.4.6)");
    emu_gpio *g = &r->gpio[port];
    uint32_t *reg = 0;
    switch (off) {
    case 0x00: reg = &g->moder; break;
    case 0x04: reg = &g->otyper; break;
    case 0x08: reg = &g->ospeedr; break;
    case 0x0C: reg = &g->pupdr; break;
    case 0x14: reg = &g->odr; break;
    case 0x20: reg = &g->afrl; break;
    case 0x24: reg = &g->afrh; break;
    case 0x10:
        if (wv)
            return refuse("GPIOx_IDR is read-only (RM0091 §8.4.5)");
        *rv = gpio_idr(g);
        return ok();
    case 0x18:
    case 0x28:
        if (rv) {
            *rv = 0; /* write-only registers read 0 */
            return ok();
        }
        if (off == 0x18) /* BSRR: set wins over reset (§8.4.7) */
            g->odr = ((g->odr & ~(*wv >> 16)) | *wv) & 0xFFFFu;
        else
            g->odr &= ~*wv & 0xFFFFu;
        return ok();
    case 0x1C:
        return refuse("GPIOx_LCKR (the lock sequence) is not modelled (RM0091 §8.4.8)");
    default:
        return refuse("GPIO: reserved offset (RM0091 §8.4.12 register map)");
    }
    if (rv) {
        *rv = *reg;
        return ok();
    }
    uint32_t v = *wv;
    if (off == 0x04 || off == 0x14)
        v &= 0xFFFFu; /* OTYPER, ODR: 16 bits */
    *reg = v;
    return ok();
}

static emu_access dispatch(emu_rcc *r, uint32_t addr, uint32_t *rv, const uint32_t *wv,
                           uint64_t now_ns)
{
    emu_rcc_advance(r, now_ns);
    if (addr & 3u)
        return refuse("RCC/FLASH/GPIO: unaligned word access");
    if (addr >= EMU_RCC_BASE && addr < EMU_RCC_BASE + EMU_PERIPH_SPAN) {
        emu_access a = rv ? rcc_read(r, addr - EMU_RCC_BASE, rv)
                          : rcc_write(r, addr - EMU_RCC_BASE, *wv);
        emu_rcc_advance(r, now_ns); /* e.g. a switch to a clock that is already ready */
        return a;
    }
    if (addr >= EMU_FLASH_BASE && addr < EMU_FLASH_BASE + EMU_PERIPH_SPAN)
        return flash_access(r, addr - EMU_FLASH_BASE, rv, wv);
    if (addr >= EMU_GPIOA_BASE && addr < EMU_GPIOA_BASE + EMU_PERIPH_SPAN)
        return gpio_access(r, 0, addr - EMU_GPIOA_BASE, rv, wv);
    if (addr >= EMU_GPIOB_BASE && addr < EMU_GPIOB_BASE + EMU_PERIPH_SPAN)
        return gpio_access(r, 1, addr - EMU_GPIOB_BASE, rv, wv);
    return refuse("not an RCC, FLASH, GPIOA or GPIOB address");
}

emu_access emu_rcc_read(emu_rcc *r, uint32_t addr, uint32_t *value, uint64_t now_ns)
{
    return dispatch(r, addr, value, 0, now_ns);
}

emu_access emu_rcc_write(emu_rcc *r, uint32_t addr, uint32_t value, uint64_t now_ns)
{
    return dispatch(r, addr, 0, &value, now_ns);
}

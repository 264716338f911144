/**
 * @file emu_systick.c
 * @brief SysTick model (PM0215 §4.4, the Cortex-M0 system timer; ARMv6-M ARM §B3.3).
 *
 * Registers at 0xE000E010 (offsets from there):
 *   0x0 STK_CSR   (PM0215 §4.4.1) ENABLE bit 0, TICKINT bit 1, CLKSOURCE bit 2 (1 = HCLK,
 *                 0 = the external reference, HCLK/8 on the STM32F0: RM0091 §6.2 clock
 *                 tree), COUNTFLAG bit 16 (read-only, cleared by a read of CSR and by any
 *                 write to CVR).  Reset value 0x00000000.
 *   0x4 STK_RVR   (§4.4.2) RELOAD bits 23:0; reset value unknown (the model: 0).
 *   0x8 STK_CVR   (§4.4.3) CURRENT bits 23:0; any write clears it and COUNTFLAG; reset value
 *                 unknown (the model: 0).
 *   0xC STK_CALIB (§4.4.4) read-only.  The F0's value is not in PM0215 (implementation
 *                 defined); RM0091 states that the SysTick calibration value is 6000, a 1 ms
 *                 base at the 6 MHz HCLK/8 reference (48 MHz / 8).  Chosen:
 *                 NOREF = 0 (the reference clock exists), SKEW = 0, TENMS = 6000 = 0x1770.
 *                 (TENMS nominally means 10 ms; ST's value gives 1 ms - the model reports
 *                 what the part's manual says, no driver here reads it.)
 *
 * Counting (ARMv6-M ARM B3.3.1): when enabled the counter decrements once per SysTick clock;
 * the count from 1 to 0 sets COUNTFLAG and, with TICKINT, pends the exception; the clock
 * after reaching 0 loads RELOAD.  So the period is RELOAD + 1 clocks, and RELOAD = 0 never
 * fires.  The count is exact in HCLK cycles; with CLKSOURCE = 0 a divide-by-8 phase is kept
 * so that every 8th HCLK cycle is a SysTick clock.
 * Reserved bits read as 0, writes to them are ignored (PM0215: "must be kept cleared").
 */
#include "emu_periph.h"

#define CSR_ENABLE    (1u << 0)
#define CSR_TICKINT   (1u << 1)
#define CSR_CLKSOURCE (1u << 2)
#define CSR_COUNTFLAG (1u << 16)
#define MASK24        0x00FFFFFFu

static emu_access ok(void) { return (emu_access){true, 0}; }
static emu_access refuse(const char *why) { return (emu_access){false, why}; }

void emu_systick_reset(emu_systick *s)
{
    s->csr = 0;
    s->rvr = 0;
    s->cvr = 0;
    s->div8_phase = 0;
    s->pending = false;
}

emu_access emu_systick_read(emu_systick *s, uint32_t off, uint32_t *v)
{
    switch (off) {
    case 0x0:
        *v = s->csr;
        s->csr &= ~CSR_COUNTFLAG; /* PM0215 §4.4.1: COUNTFLAG cleared by a read */
        return ok();
    case 0x4:
        *v = s->rvr;
        return ok();
    case 0x8:
        *v = s->cvr;
        return ok();
    case 0xC:
        *v = EMU_SYSTICK_CALIB;
        return ok();
    default:
        return refuse("SysTick: no register at this offset (PM0215 §4.4: 0x0..0xC)");
    }
}

emu_access emu_systick_write(emu_systick *s, uint32_t off, uint32_t v)
{
    switch (off) {
    case 0x0: {
        uint32_t keep = s->csr & CSR_COUNTFLAG;
        if ((v & CSR_CLKSOURCE) != (s->csr & CSR_CLKSOURCE))
            s->div8_phase = 0;
        s->csr = keep | (v & (CSR_ENABLE | CSR_TICKINT | CSR_CLKSOURCE));
        return ok();
    }
    case 0x4:
        s->rvr = v & MASK24;
        return ok();
    case 0x8:
        s->cvr = 0; /* PM0215 §4.4.3: a write of any value clears it */
        s->csr &= ~CSR_COUNTFLAG;
        return ok();
    case 0xC:
        return refuse("SysTick: STK_CALIB is read-only (PM0215 §4.4.4)");
    default:
        return refuse("SysTick: no register at this offset (PM0215 §4.4: 0x0..0xC)");
    }
}

static void fire(emu_systick *s)
{
    s->csr |= CSR_COUNTFLAG;
    if (s->csr & CSR_TICKINT)
        s->pending = true;
}

/* n SysTick clocks */
static void count(emu_systick *s, uint64_t n)
{
    if (n == 0)
        return;
    if (s->cvr > 0) {
        if (n < s->cvr) {
            s->cvr -= (uint32_t)n;
            return;
        }
        n -= s->cvr;
        s->cvr = 0;
        fire(s);
    }
    /* at 0: each further clock either reloads (from 0) or counts down */
    if (n == 0 || s->rvr == 0)
        return; /* RELOAD = 0: reloads 0, never fires again (PM0215 §4.4.2) */
    n -= 1; /* the reload clock */
    uint64_t period = (uint64_t)s->rvr + 1u;
    if (n < s->rvr) {
        s->cvr = s->rvr - (uint32_t)n;
        return;
    }
    n -= s->rvr; /* counted RVR .. 0 */
    fire(s);
    n %= period; /* whole further periods each end at 0 with a fire, already flagged */
    if (n == 0) {
        s->cvr = 0;
        return;
    }
    /* one reload clock, then n - 1 counts */
    s->cvr = s->rvr - (uint32_t)(n - 1u);
}

void emu_systick_advance(emu_systick *s, uint64_t hclk_cycles)
{
    if (!(s->csr & CSR_ENABLE))
        return;
    if (s->csr & CSR_CLKSOURCE) {
        count(s, hclk_cycles);
        return;
    }
    uint64_t total = (uint64_t)s->div8_phase + hclk_cycles;
    s->div8_phase = (uint32_t)(total % 8u);
    count(s, total / 8u);
}

uint64_t emu_systick_cycles_to_wrap(const emu_systick *s)
{
    if (!(s->csr & CSR_ENABLE))
        return UINT64_MAX;
    uint64_t ticks;
    if (s->cvr > 0)
        ticks = s->cvr;
    else if (s->rvr == 0)
        return UINT64_MAX;
    else
        ticks = 1u + (uint64_t)s->rvr; /* reload, then RVR counts to 0 */
    if (s->csr & CSR_CLKSOURCE)
        return ticks;
    return ticks * 8u - s->div8_phase;
}

bool emu_systick_take_pending(emu_systick *s)
{
    bool p = s->pending;
    s->pending = false;
    return p;
}

bool emu_systick_enabled(const emu_systick *s)
{
    return (s->csr & CSR_ENABLE) != 0;
}

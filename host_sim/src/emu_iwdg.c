/**
 * @file emu_iwdg.c
 * @brief Independent watchdog model (RM0091 §23, IWDG), software-started (WDG_SW option).
 *
 * Registers at 0x40003000 (RM0091 §23.4):
 *   0x00 IWDG_KR   (§23.4.1) write-only, reads 0.  KEY 0xCCCC starts the watchdog (and forces
 *                  the LSI on: the core calls emu_rcc_force_lsi), 0xAAAA reloads the counter
 *                  from RLR, 0x5555 enables access to PR/RLR/WINR; any other key (and 0xAAAA,
 *                  0xCCCC) write-protects them again (§23.3).
 *   0x04 IWDG_PR   (§23.4.2) PR[2:0]: /4 /8 /16 /32 /64 /128 /256 /256.  Reset 0.
 *   0x08 IWDG_RLR  (§23.4.3) RL[11:0].  Reset 0x0FFF.
 *   0x0C IWDG_SR   (§23.4.4) PVU bit 0, RVU bit 1, WVU bit 2: an update of PR/RLR/WINR is
 *                  under way in the VDD domain (up to 5 LSI periods; the model: exactly
 *                  EMU_IWDG_UPDATE_LSI_CYCLES).  Read-only.  Reset 0.
 *   0x10 IWDG_WINR (§23.4.5) WIN[11:0].  Reset 0x0FFF.  Writing it reloads the counter
 *                  (§23.3 "Window option"); a reload while the counter is above WIN resets.
 *
 * Counter: 12 bits, down at LSI / prescaler.  Timeout = prescaler x (RL + 1) / f_LSI (the
 * manual's timeout table: /4, RL = 0 gives 0.1 ms, RL = 0xFFF 409.6 ms at 40 kHz).  The
 * model starts a prescaled period at each reload (the real prescaler's phase is not
 * modelled: on silicon the first period after a reload can be up to one LSI period short).
 * A write to PR/RLR/WINR takes effect (and the SR busy bit clears) after the update time;
 * reading the register before then returns the old value (§23.4.2: "the value read ... is
 * valid only when PVU is reset").  A reload uses the RLR in effect.
 *
 * Refused (emu_access false): PR/RLR/WINR written without the 0x5555 key (hardware ignores
 * the write; here it is the driver's bug) or while the same register's update is under way
 * (§23.3 says software must wait for the busy bit), writes to SR, reserved offsets.
 */
#include "emu_periph.h"

#define KEY_START  0xCCCCu
#define KEY_RELOAD 0xAAAAu
#define KEY_ACCESS 0x5555u

static emu_access ok(void) { return (emu_access){true, 0}; }
static emu_access refuse(const char *why) { return (emu_access){false, why}; }

void emu_iwdg_reset(emu_iwdg *w)
{
    w->started = false;
    w->unlocked = false;
    w->pr = w->pr_new = 0;
    w->rlr = w->rlr_new = 0x0FFFu;
    w->winr = w->winr_new = 0x0FFFu;
    w->pr_done_ns = w->rlr_done_ns = w->winr_done_ns = UINT64_MAX;
    w->count0 = 0x0FFFu;
    w->t0_ns = 0;
    w->reset_ns = UINT64_MAX;
    w->lsi_hz = EMU_IWDG_LSI_HZ;
}

void emu_iwdg_set_lsi_hz(emu_iwdg *w, uint32_t hz)
{
    if (hz > 0)
        w->lsi_hz = hz;
}

static uint32_t prescaler(uint32_t pr)
{
    uint32_t p = pr & 7u;
    if (p > 6u)
        p = 6u;
    return 4u << p;
}

/* one counter period, ns, rounded to the nearest ns */
static uint64_t tick_ns(const emu_iwdg *w, uint32_t pr)
{
    return ((uint64_t)prescaler(pr) * 1000000000u + w->lsi_hz / 2u) / w->lsi_hz;
}

static uint64_t lsi_ns(const emu_iwdg *w, uint32_t n)
{
    return ((uint64_t)n * 1000000000u + w->lsi_hz - 1u) / w->lsi_hz;
}

/* The counter at `now`, given the prescaler in effect since t0. */
static uint32_t counter_at(const emu_iwdg *w, uint32_t pr, uint64_t now)
{
    if (!w->started || now <= w->t0_ns)
        return w->count0;
    uint64_t ticks = (now - w->t0_ns) / tick_ns(w, pr);
    return ticks >= w->count0 ? 0u : w->count0 - (uint32_t)ticks;
}

/* Apply updates of PR/RLR/WINR that completed by `now`.  A prescaler change restarts the
 * count from the counter's value at that instant with the new rate. */
static void settle(emu_iwdg *w, uint64_t now)
{
    if (w->pr_done_ns != UINT64_MAX && now >= w->pr_done_ns) {
        uint64_t t = w->pr_done_ns;
        if (w->started) {
            w->count0 = counter_at(w, w->pr, t);
            w->t0_ns = t;
        }
        w->pr = w->pr_new;
        w->pr_done_ns = UINT64_MAX;
    }
    if (w->rlr_done_ns != UINT64_MAX && now >= w->rlr_done_ns) {
        w->rlr = w->rlr_new;
        w->rlr_done_ns = UINT64_MAX;
    }
    if (w->winr_done_ns != UINT64_MAX && now >= w->winr_done_ns) {
        w->winr = w->winr_new;
        w->winr_done_ns = UINT64_MAX;
    }
}

static void reload(emu_iwdg *w, uint64_t now)
{
    /* §23.3: a reload while the counter is above the window value resets the part */
    if (w->started && w->winr < 0x0FFFu && counter_at(w, w->pr, now) > w->winr &&
        w->reset_ns == UINT64_MAX)
        w->reset_ns = now;
    w->count0 = w->rlr;
    w->t0_ns = now;
}

uint32_t emu_iwdg_counter(const emu_iwdg *w, uint64_t now_ns)
{
    emu_iwdg tmp = *w;
    settle(&tmp, now_ns);
    return counter_at(&tmp, tmp.pr, now_ns);
}

emu_access emu_iwdg_read(emu_iwdg *w, uint32_t off, uint32_t *v, uint64_t now_ns)
{
    settle(w, now_ns);
    switch (off) {
    case 0x00:
        *v = 0; /* write-only: reads 0x0000 */
        return ok();
    case 0x04:
        *v = w->pr;
        return ok();
    case 0x08:
        *v = w->rlr;
        return ok();
    case 0x0C:
        *v = (w->pr_done_ns != UINT64_MAX ? 1u : 0u) | (w->rlr_done_ns != UINT64_MAX ? 2u : 0u) |
             (w->winr_done_ns != UINT64_MAX ? 4u : 0u);
        return ok();
    case 0x10:
        *v = w->winr;
        return ok();
    default:
        return refuse("IWDG: no register at this offset (RM0091 §23.4.6: 0x00..0x10)");
    }
}

emu_access emu_iwdg_write(emu_iwdg *w, uint32_t off, uint32_t v, uint64_t now_ns)
{
    settle(w, now_ns);
    uint64_t busy = lsi_ns(w, EMU_IWDG_UPDATE_LSI_CYCLES);
    switch (off) {
    case 0x00:
        switch (v & 0xFFFFu) {
        case KEY_START:
            w->unlocked = false;
            if (!w->started) {
                w->started = true;
                w->count0 = 0x0FFFu; /* §23.3: counts down from the reset value 0xFFF */
                w->t0_ns = now_ns;
            }
            break;
        case KEY_RELOAD:
            w->unlocked = false;
            reload(w, now_ns);
            break;
        case KEY_ACCESS:
            w->unlocked = true;
            break;
        default:
            w->unlocked = false;
            break;
        }
        return ok();
    case 0x04:
    case 0x08:
    case 0x10:
        if (!w->unlocked)
            return refuse("IWDG: PR/RLR/WINR are write-protected until KR = 0x5555 "
                          "(RM0091 §23.3)");
        if (off == 0x04) {
            if (w->pr_done_ns != UINT64_MAX)
                return refuse("IWDG_PR written while SR.PVU = 1 (RM0091 §23.4.4: wait for "
                              "the update to finish)");
            w->pr_new = v & 7u;
            w->pr_done_ns = now_ns + busy;
        } else if (off == 0x08) {
            if (w->rlr_done_ns != UINT64_MAX)
                return refuse("IWDG_RLR written while SR.RVU = 1 (RM0091 §23.4.4: wait for "
                              "the update to finish)");
            w->rlr_new = v & 0x0FFFu;
            w->rlr_done_ns = now_ns + busy;
        } else {
            if (w->winr_done_ns != UINT64_MAX)
                return refuse("IWDG_WINR written while SR.WVU = 1 (RM0091 §23.4.4: wait for "
                              "the update to finish)");
            w->winr_new = v & 0x0FFFu;
            w->winr_done_ns = now_ns + busy;
            /* §23.3: writing the window value refreshes the counter (with the window
             * check against the window in effect) */
            if (w->started)
                reload(w, now_ns);
        }
        return ok();
    case 0x0C:
        return refuse("IWDG_SR is read-only (RM0091 §23.4.4)");
    default:
        return refuse("IWDG: no register at this offset (RM0091 §23.4.6: 0x00..0x10)");
    }
}

uint64_t emu_iwdg_expiry_ns(const emu_iwdg *w)
{
    if (!w->started)
        return UINT64_MAX;
    if (w->reset_ns != UINT64_MAX)
        return w->reset_ns;
    /* a prescaler update under way changes the rate at pr_done_ns */
    uint64_t t0 = w->t0_ns;
    uint32_t c0 = w->count0;
    uint32_t pr = w->pr;
    if (w->pr_done_ns != UINT64_MAX) {
        uint64_t end_old = t0 + ((uint64_t)c0 + 1u) * tick_ns(w, pr);
        if (end_old <= w->pr_done_ns)
            return end_old;
        c0 = counter_at(w, pr, w->pr_done_ns);
        t0 = w->pr_done_ns;
        pr = w->pr_new;
    }
    /* the counter reaches 0 after c0 periods; the reset comes at the end of that period
     * (RM0091 timeout = prescaler x (RL + 1) / f_LSI) */
    return t0 + ((uint64_t)c0 + 1u) * tick_ns(w, pr);
}

/**
 * @file emu_mcu.c
 * @brief The emulated STM32F042 (emu_mcu.h): unicorn's Cortex-M0 with the part's memory map,
 *        NVIC and SCB, exception entry and return, WFI, the cycle model and the dispatch of
 *        peripheral accesses to the register models of emu_periph.h.
 *
 * Why unicorn's C library from the pinned PyPI wheel (unicorn 2.1.4, tools/requirements.lock)
 * and not Debian's libunicorn-dev (2.0.1): the same pinned core as tests/m0/emulator.py, and
 * in lockstep with the physics a per-instruction hook costs tens of ns in C (about a
 * microsecond in Python).
 *
 * Exceptions (PM0215 §2.3.7): unicorn runs the core in thread mode only (its IPSR stays 0);
 * this file keeps the NVIC's pending/enable/priority state and its own stack of active
 * exceptions.  In the UC_HOOK_CODE hook, before the instruction at PC runs, an exception
 * that may preempt (priority strictly below the execution priority; PRIMASK boosts it to 0;
 * ties to the lower exception number) is entered: the 8-word frame r0-r3, r12, lr, pc, xpsr
 * pushed on the MSP (8-byte aligned, xPSR bit 9 telling, PM0215 §2.3.7 "Exception entry"),
 * LR = EXC_RETURN (0xFFFFFFF9 from thread, 0xFFFFFFF1 from handler mode), PC = the vector.
 * A branch to an EXC_RETURN value reaches unicorn as UC_HOOK_INTR number 8
 * (EXCP_EXCEPTION_EXIT) at PC 0xFFFFFFF0/0xFFFFFFF8: the frame is unstacked there, or a
 * pending exception that may preempt the returned-to priority is tail-chained (entered
 * without unstacking).  SCR.SLEEPONEXIT sleeps at a return to thread mode.
 *
 * Cycle model: each instruction's Cortex-M0 cycles (Cortex-M0 TRM r0p0 Table 3-1) from the
 * table scripts/gen_m0_cycles.py generates from tests/m0/emulator.py (decoded with capstone
 * as there): conditional branches 1 not taken / 3 taken; plus the flash wait states of
 * FLASH_ACR (RM0091 §3.5.1): with LATENCY = 1 and the prefetch buffer on, +1 cycle per taken
 * branch (the prefetch refills) and per data load from flash; LATENCY = 1 without the
 * prefetch buffer, +1 per instruction (every fetch waits: an upper bound); LATENCY = 0 with
 * HCLK above 24 MHz is an emulation error.  Exception entry and return: EMU_EXC_*_CYCLES.
 * WFI: 2 cycles (TRM Table 3-1), then time jumps to the next event that can wake the part.
 */
#define _POSIX_C_SOURCE 200809L
#include "emu_mcu.h"

#include <errno.h>
#include <fcntl.h>
#include <gelf.h>
#include <libelf.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <capstone/capstone.h>
#include <unicorn/unicorn.h>

#include "emu_m0_cycles.h"

__extension__ typedef unsigned __int128 emu_u128;

#define NONE_U64 UINT64_MAX
/* a hook for uc_hook_add (which takes void *) */
#define FN(f) ((void *)(uintptr_t)(f))
#define SCS_BASE 0xE000E000u
#define EXC_RETURN_PAGE 0xFFFFF000u
#define RAM_END (EMU_RAM_ADDR + EMU_RAM_SIZE)
#define NEXC 48u /* exception numbers 0..47: 16 system + 32 IRQs */
#define WIRE_DEPTH 256u
#define CORTEX_M0_CPUID 0x410CC200u /* PM0215 §4.3.1: r0p0 */
#define CCR_VALUE 0x00000208u       /* PM0215 §4.3.7: STKALIGN, UNALIGN_TRP */
#define WFI_CYCLES 2u
#define MAX_HZ_ZERO_WS 24000000u   /* RM0091 §3.5.1: 0 wait states up to 24 MHz */

/* instruction kinds (the decode cache) */
enum {
    K_DECODED = 1u,  /* the entry is filled */
    K_COND = 2u,     /* a conditional branch: 1 / 3 */
    K_BRANCH = 4u,   /* always changes the flow (B, BL, BX, BLX, POP {pc}, MOV/ADD pc) */
    K_WFI = 8u,
    K_NOTIME = 16u,  /* no timing in the table: an error when executed */
    K_PRIMASK = 32u, /* CPSIE/CPSID/MSR: the execution priority may change */
    K_WFE = 64u,
    K_BKPT = 128u,
    K_UNDECODABLE = 256u, /* capstone cannot decode it */
};

typedef struct {
    uint8_t size, cycles;
    uint16_t kind;
} insn_info;

typedef struct {
    char *name;
    uint32_t value, size;
} elf_sym;

typedef struct {
    uint64_t push_ns, fifo_ns;
} rx_mark;

/* which model answers a peripheral region (RCC also holds the FLASH interface and GPIO) */
typedef enum { R_RCC, R_IWDG, R_CAN } periph_region;

/* a memory-mapped peripheral region: the user data of its unicorn MMIO callbacks */
typedef struct {
    emu_mcu *m;
    periph_region model;
    uint32_t base, span;
    const char *name;
} mmio_region;

#define MMIO_REGIONS 5u

struct emu_mcu {
    mmio_region mmio[MMIO_REGIONS]; /* RCC, FLASH interface, GPIOA/B, IWDG, bxCAN */
    uint64_t tx_retry_ns;           /* a failed transmission's retry is due then (0: none) */
    uc_engine *uc;
    csh cs;
    emu_mcu_config cfg;
    char path[512];
    uint8_t *flash; /* EMU_FLASH_SIZE, mapped at 0 and at 0x08000000 */
    insn_info *icache; /* per flash half-word */
    elf_sym *syms;
    size_t nsyms;
    uint32_t measure_addr; /* 0: none */
    /* the models */
    emu_rcc rcc;
    emu_systick systick;
    emu_iwdg iwdg;
    emu_bxcan can;
    bool can_was_reset;
    /* time: ns = ns_base + (cyc - cyc_base) * 1e9 / hz */
    uint64_t cyc, cyc_base, ns_base;
    uint32_t hz;
    uint64_t st_cyc;        /* SysTick model advanced up to this cycle */
    uint64_t deadline_ns, deadline_cyc;
    uint64_t next_cyc;      /* the hook services the models at this cycle (events, deadline) */
    bool stop_on_systick;
    /* NVIC / SCB */
    uint32_t iser, ispr;
    uint8_t ipr[32];
    uint32_t shpr2, shpr3, scr;
    bool pend_systick, pend_pendsv, pend_nmi;
    uint64_t pend_cyc[NEXC];
    uint8_t active[NEXC];
    unsigned nactive;
    bool irq_check;         /* re-evaluate the exceptions at the next instruction */
    bool reset_req;         /* AIRCR.SYSRESETREQ */
    bool sleep_on_exit;     /* SLEEPONEXIT at a return to thread mode */
    /* the instruction being executed and the one before */
    uint32_t pc;            /* address of the current instruction (for messages) */
    uint32_t prev_pc, prev_next;
    uint16_t prev_kind;
    bool have_prev;
    /* run control */
    bool stop_req, failed, halted, systick_seen;
    char err[1024];
    /* the wire */
    lm_can_frame wire[WIRE_DEPTH];
    uint64_t wire_push_ns[WIRE_DEPTH];
    unsigned wire_head, wire_count;
    uint32_t wire_lost;
    rx_mark fifo_marks[EMU_BXCAN_FIFO_DEPTH];
    unsigned nmarks;
    /* measurements */
    emu_mcu_stats st;
    uint64_t step_wrap_cyc;
    uint64_t step_wrap_ns;
    bool measuring;
    uint32_t measure_ret;
    uint64_t measure_cyc0;
    uc_hook h_code, h_intr, h_unmapped, h_flash0, h_flash8, h_invalid;
};

static uint64_t now_ns(const emu_mcu *m);

/* ---- errors ------------------------------------------------------------------------- */

static void fail(emu_mcu *m, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

static void fail(emu_mcu *m, const char *fmt, ...)
{
    if (m->failed) {
        return; /* the first error is the one reported */
    }
    char msg[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    snprintf(m->err, sizeof m->err, "%.400s: emulation error at PC 0x%08x (t = %.3f us): %s",
             m->path, (unsigned)m->pc, (double)now_ns(m) * 1e-3, msg);
    m->failed = true;
    uc_emu_stop(m->uc);
}

/* ---- time --------------------------------------------------------------------------- */

static uint64_t now_ns(const emu_mcu *m)
{
    return m->ns_base + (uint64_t)((emu_u128)(m->cyc - m->cyc_base) * 1000000000u / m->hz);
}

/* the first cycle at or after t_ns (the current cycle for a time already past) */
static uint64_t cyc_at(const emu_mcu *m, uint64_t t_ns)
{
    if (t_ns == NONE_U64) {
        return NONE_U64;
    }
    if (t_ns <= m->ns_base) {
        return m->cyc_base;
    }
    emu_u128 d = (emu_u128)(t_ns - m->ns_base) * m->hz;
    uint64_t c = (uint64_t)((d + 999999999u) / 1000000000u);
    return m->cyc_base + c;
}

static uint64_t cyc_to_ns_from(const emu_mcu *m, uint64_t c)
{
    return m->ns_base + (uint64_t)((emu_u128)(c - m->cyc_base) * 1000000000u / m->hz);
}

/* HCLK may have changed (a clock switch, a reset): rebase the time; check the flash rule */
static void clock_update(emu_mcu *m)
{
    uint32_t hz = emu_rcc_hclk_hz(&m->rcc);
    if (hz == 0) {
        fail(m, "HCLK is 0 Hz (RCC)");
        return;
    }
    if (hz != m->hz) {
        m->ns_base = now_ns(m);
        m->cyc_base = m->cyc;
        m->hz = hz;
        m->deadline_cyc = cyc_at(m, m->deadline_ns);
    }
    if (hz > MAX_HZ_ZERO_WS && emu_rcc_flash_latency(&m->rcc) == 0) {
        fail(m, "HCLK %u Hz with FLASH_ACR.LATENCY = 0: zero wait states only up to 24 MHz "
                "(RM0091 §3.5.1: set LATENCY before the switch)",
             (unsigned)hz);
    }
}

/* ---- the exception model --------------------------------------------------------------- */

static int exc_priority(const emu_mcu *m, unsigned exc)
{
    switch (exc) {
    case 2:
        return -2; /* NMI */
    case 3:
        return -1; /* HardFault */
    case 11:
        return (int)((m->shpr2 >> 30) & 3u) << 6;
    case 14:
        return (int)((m->shpr3 >> 22) & 3u) << 6;
    case 15:
        return (int)((m->shpr3 >> 30) & 3u) << 6;
    default:
        return exc >= EMU_EXC_IRQ0 ? (int)(m->ipr[exc - EMU_EXC_IRQ0] & 0xC0u) : 256;
    }
}

static bool exc_is_active(const emu_mcu *m, unsigned exc)
{
    for (unsigned i = 0; i < m->nactive; i++) {
        if (m->active[i] == exc) {
            return true;
        }
    }
    return false;
}

/* the execution priority (PM0215 §2.3.6): the highest active, boosted to 0 by PRIMASK */
static int exec_priority(const emu_mcu *m, bool with_primask)
{
    int p = 256;
    for (unsigned i = 0; i < m->nactive; i++) {
        int q = exc_priority(m, m->active[i]);
        p = q < p ? q : p;
    }
    if (with_primask) {
        uint32_t pm = 0;
        uc_reg_read(m->uc, UC_ARM_REG_PRIMASK, &pm);
        if ((pm & 1u) != 0 && p > 0) {
            p = 0;
        }
    }
    return p;
}

/* the pending exception of the highest priority (ties: the lower number), 0: none */
static unsigned exc_best_pending(const emu_mcu *m, int *prio)
{
    unsigned best = 0;
    int bp = 257;
    unsigned cand[4] = {m->pend_nmi ? 2u : 0u, m->pend_pendsv ? 14u : 0u,
                        m->pend_systick ? 15u : 0u, 0u};
    for (unsigned i = 0; i < 3; i++) {
        if (cand[i] != 0) {
            int p = exc_priority(m, cand[i]);
            if (p < bp) {
                bp = p;
                best = cand[i];
            }
        }
    }
    uint32_t irqs = m->ispr & m->iser;
    for (unsigned n = 0; n < 32 && irqs != 0; n++) {
        if ((irqs >> n) & 1u) {
            int p = exc_priority(m, EMU_EXC_IRQ0 + n);
            if (p < bp) {
                bp = p;
                best = EMU_EXC_IRQ0 + n;
            }
        }
    }
    *prio = bp;
    return best;
}

static void exc_clear_pending(emu_mcu *m, unsigned exc)
{
    if (exc == 2) {
        m->pend_nmi = false;
    } else if (exc == 14) {
        m->pend_pendsv = false;
    } else if (exc == 15) {
        m->pend_systick = false;
    } else if (exc >= EMU_EXC_IRQ0) {
        m->ispr &= ~(1u << (exc - EMU_EXC_IRQ0));
    }
}

static void stat_add(emu_stat *s, uint64_t v)
{
    if (s->n == 0 || v < s->min) {
        s->min = v;
    }
    if (s->n == 0 || v > s->max) {
        s->max = v;
    }
    s->n++;
    s->sum += (double)v;
}

/* the CAN interrupt is level sensitive (RM0091 §29.8: the bxCAN's four lines ORed into
 * IRQ 30 on the F042): pending while a line is high and the handler is not active */
static void can_irq_update(emu_mcu *m)
{
    unsigned lines = emu_bxcan_irq_lines(&m->can);
    uint32_t bit = 1u << EMU_IRQ_CAN;
    if (lines != 0 && (m->ispr & bit) == 0 && !exc_is_active(m, EMU_EXC_IRQ0 + EMU_IRQ_CAN)) {
        m->ispr |= bit;
        m->pend_cyc[EMU_EXC_IRQ0 + EMU_IRQ_CAN] = m->cyc;
        m->irq_check = true;
    }
}

static void record_latency(emu_mcu *m, unsigned exc)
{
    uint64_t lat = m->cyc - m->pend_cyc[exc];
    if (exc == EMU_EXC_SYSTICK) {
        stat_add(&m->st.latency_systick, lat);
    } else if (exc == EMU_EXC_IRQ0 + EMU_IRQ_CAN) {
        stat_add(&m->st.latency_can, lat);
    }
}

static bool read_vector(emu_mcu *m, unsigned exc, uint32_t *pc)
{
    uint32_t v;
    memcpy(&v, m->flash + 4u * exc, 4);
    bool in_flash = ((v & ~1u) >= EMU_FLASH_ADDR && (v & ~1u) < EMU_FLASH_ADDR + EMU_FLASH_SIZE) ||
                    (v & ~1u) < EMU_FLASH_SIZE;
    if ((v & 1u) == 0 || !in_flash) {
        fail(m, "the vector of exception %u is 0x%08x: not a Thumb address in flash", exc,
             (unsigned)v);
        return false;
    }
    *pc = v;
    return true;
}

static uint32_t wait_states_branch(const emu_mcu *m)
{
    return emu_rcc_flash_latency(&m->rcc) > 0 ? 1u : 0u;
}

/* Enter exception `exc` with the return address `ret` (the instruction not yet run). */
static void exc_enter(emu_mcu *m, unsigned exc, uint32_t ret)
{
    uint32_t control = 0;
    uc_reg_read(m->uc, UC_ARM_REG_CONTROL, &control);
    if ((control & 2u) != 0) {
        fail(m, "exception %u with CONTROL.SPSEL = 1 (the process stack is not modelled)", exc);
        return;
    }
    uint32_t vec;
    if (!read_vector(m, exc, &vec)) {
        return;
    }
    uint32_t r[8];
    static const int regs[6] = {UC_ARM_REG_R0, UC_ARM_REG_R1, UC_ARM_REG_R2,
                                UC_ARM_REG_R3, UC_ARM_REG_R12, UC_ARM_REG_LR};
    for (int i = 0; i < 6; i++) {
        uc_reg_read(m->uc, regs[i], &r[i]);
    }
    uint32_t xpsr = 0, sp = 0;
    uc_reg_read(m->uc, UC_ARM_REG_XPSR, &xpsr);
    uc_reg_read(m->uc, UC_ARM_REG_SP, &sp);
    uint32_t ipsr = m->nactive > 0 ? m->active[m->nactive - 1] : 0u;
    uint32_t align = (sp & 4u) != 0 ? 1u : 0u;
    sp = (sp & ~7u) - 32u;
    r[6] = ret & ~1u;
    r[7] = (xpsr & 0xF0000000u) | (1u << 24) | (align << 9) | ipsr;
    if (sp < EMU_RAM_ADDR || sp + 32u > RAM_END) {
        fail(m, "exception %u: the stack frame at 0x%08x is outside RAM (stack overflow; "
                "on the part: a HardFault lockup)",
             exc, (unsigned)sp);
        return;
    }
    if (uc_mem_write(m->uc, sp, r, sizeof r) != UC_ERR_OK) {
        fail(m, "exception %u: the stack frame could not be written at 0x%08x", exc, (unsigned)sp);
        return;
    }
    uint32_t lr = m->nactive > 0 ? 0xFFFFFFF1u : 0xFFFFFFF9u;
    uc_reg_write(m->uc, UC_ARM_REG_SP, &sp);
    uc_reg_write(m->uc, UC_ARM_REG_LR, &lr);
    uc_reg_write(m->uc, UC_ARM_REG_PC, &vec);
    exc_clear_pending(m, exc);
    m->active[m->nactive++] = (uint8_t)exc;
    m->cyc += EMU_EXC_ENTRY_CYCLES + wait_states_branch(m);
    m->st.exceptions++;
    record_latency(m, exc);
    m->have_prev = false;
    m->irq_check = true;
}

/* Take the best pending exception if it may preempt now.  @return true when entered. */
static bool exc_maybe_take(emu_mcu *m, uint32_t pc)
{
    int p;
    unsigned exc = exc_best_pending(m, &p);
    if (exc == 0 || p >= exec_priority(m, true)) {
        return false;
    }
    exc_enter(m, exc, pc);
    return true;
}

/* ---- the models' time ------------------------------------------------------------------ */

static void on_wrap(emu_mcu *m, uint64_t at_cyc)
{
    if (m->st.systick_enabled_ns == NONE_U64) {
        return;
    }
    m->st.wraps++;
    if (m->st.systick_first_wrap_ns == NONE_U64) {
        m->st.systick_first_wrap_ns = cyc_to_ns_from(m, at_cyc);
    }
    uint32_t per = m->cfg.step_period_us >= 1000u ? m->cfg.step_period_us / 1000u : 1u;
    if ((m->st.wraps - 1u) % per == 0u) {
        if (!m->st.in_step) {
            m->step_wrap_cyc = at_cyc;
            m->step_wrap_ns = cyc_to_ns_from(m, at_cyc);
        }
        m->st.in_step = true;
    }
    if (emu_systick_take_pending(&m->systick)) {
        if (!m->pend_systick) {
            m->pend_cyc[EMU_EXC_SYSTICK] = at_cyc;
        }
        m->pend_systick = true;
        m->irq_check = true;
    }
}

static void systick_sync(emu_mcu *m)
{
    uint64_t elapsed = m->cyc - m->st_cyc;
    while (elapsed > 0) {
        uint64_t w = emu_systick_cycles_to_wrap(&m->systick);
        if (w == NONE_U64 || w > elapsed) {
            emu_systick_advance(&m->systick, elapsed);
            break;
        }
        emu_systick_advance(&m->systick, w);
        elapsed -= w;
        on_wrap(m, m->cyc - elapsed);
    }
    m->st_cyc = m->cyc;
}

static void fifo_mark_push(emu_mcu *m, uint64_t push_ns, uint64_t t)
{
    if (m->nmarks < EMU_BXCAN_FIFO_DEPTH) {
        m->fifo_marks[m->nmarks].push_ns = push_ns;
        m->fifo_marks[m->nmarks].fifo_ns = t;
        m->nmarks++;
    }
}

/* frames waiting on the wire enter the FIFO while it has room */
static void wire_deliver(emu_mcu *m)
{
    uint64_t t = now_ns(m);
    while (m->wire_count > 0 && emu_bxcan_rx_has_room(&m->can, &m->wire[m->wire_head])) {
        unsigned before = m->can.fifo[0].fmp;
        emu_bxcan_wire_rx(&m->can, &m->wire[m->wire_head], t);
        if (m->can.fifo[0].fmp > before) {
            fifo_mark_push(m, m->wire_push_ns[m->wire_head], t);
        }
        m->wire_head = (m->wire_head + 1u) % WIRE_DEPTH;
        m->wire_count--;
    }
}

/* Bit times a failed transmission attempt keeps the wire before the retransmission: the bit
 * in error, the error flag (6), its delimiter (8) and the intermission (3); an error-passive
 * transmitter then also suspends transmission for 8 (ISO 11898-1, fault confinement; RM0091
 * §29.7.6).  A frame that goes through has no bit time on this wire. */
#define TX_ERROR_BITS 18u
#define TX_SUSPEND_BITS 8u

/* the node's frames go onto the wire at once (no bit time); after a failed attempt the next
 * waits for the error to end, so the driver's interrupts run between attempts as on silicon */
static void can_tx_drain(emu_mcu *m)
{
    lm_can_frame f;
    unsigned mb;
    for (unsigned guard = 0; guard < 4096u; guard++) {
        uint64_t t = now_ns(m);
        if (m->tx_retry_ns != 0 && t < m->tx_retry_ns) {
            return;
        }
        m->tx_retry_ns = 0;
        if (!emu_bxcan_wire_take(&m->can, &f, &mb)) {
            const char *why = emu_bxcan_wire_unsupported(&m->can);
            if (why != NULL) {
                fail(m, "bxCAN: %s", why);
            }
            return;
        }
        emu_tx_outcome o = m->cfg.tx != NULL ? m->cfg.tx(m->cfg.tx_user, &f, t) : EMU_TX_OK;
        bool passive = m->can.tec > 127u;
        emu_bxcan_wire_done(&m->can, mb, o, t);
        if (o != EMU_TX_OK) {
            uint64_t bits = TX_ERROR_BITS + (passive ? TX_SUSPEND_BITS : 0u);
            m->tx_retry_ns = t + bits * emu_bxcan_bit_ns(&m->can, emu_rcc_pclk_hz(&m->rcc));
            return;
        }
    }
    fail(m, "bxCAN: 4096 frames went onto the wire at one instant");
}

static void can_update(emu_mcu *m)
{
    if (emu_rcc_can_in_reset(&m->rcc)) {
        if (!m->can_was_reset) {
            emu_bxcan_reset(&m->can);
            m->nmarks = 0;
        }
        m->can_was_reset = true;
        return;
    }
    m->can_was_reset = false;
    emu_bxcan_advance(&m->can, now_ns(m), emu_rcc_pclk_hz(&m->rcc));
    can_tx_drain(m);
    wire_deliver(m);
    can_irq_update(m);
}

static void part_reset(emu_mcu *m, uint32_t flags);

/* the next event's cycle: SysTick wrap, IWDG expiry, RCC ready/switch, bxCAN timed event */
static uint64_t next_event_cyc(emu_mcu *m)
{
    uint64_t n = NONE_U64;
    uint64_t w = emu_systick_cycles_to_wrap(&m->systick);
    if (w != NONE_U64) {
        n = m->st_cyc + w;
    }
    uint64_t t[4] = {emu_iwdg_expiry_ns(&m->iwdg), emu_rcc_next_event_ns(&m->rcc),
                     emu_bxcan_next_event_ns(&m->can, emu_rcc_pclk_hz(&m->rcc)),
                     m->tx_retry_ns != 0 ? m->tx_retry_ns : NONE_U64};
    for (int i = 0; i < 4; i++) {
        uint64_t c = cyc_at(m, t[i]);
        n = c < n ? c : n;
    }
    return n;
}

/* Bring every model to the current cycle; reset the part when the IWDG expired. */
static void service(emu_mcu *m)
{
    systick_sync(m);
    uint64_t t = now_ns(m);
    if (t >= emu_iwdg_expiry_ns(&m->iwdg)) {
        m->st.resets_iwdg++;
        part_reset(m, EMU_RCC_CSR_IWDGRSTF);
        return;
    }
    emu_rcc_advance(&m->rcc, t);
    clock_update(m);
    can_update(m);
    uint64_t e = next_event_cyc(m);
    m->next_cyc = e < m->deadline_cyc ? e : m->deadline_cyc;
}

/* ---- reset ---------------------------------------------------------------------------- */

static bool load_reset_vector(emu_mcu *m)
{
    uint32_t sp, pc;
    memcpy(&sp, m->flash, 4);
    memcpy(&pc, m->flash + 4, 4);
    if (sp < EMU_RAM_ADDR + 8u || sp > RAM_END || (sp & 3u) != 0) {
        snprintf(m->err, sizeof m->err,
                 "%s: the initial stack pointer 0x%08x (vector table word 0) is not in the "
                 "part's RAM 0x%08x..0x%08x",
                 m->path, (unsigned)sp, (unsigned)EMU_RAM_ADDR, (unsigned)RAM_END);
        return false;
    }
    bool in_flash = (pc & ~1u) >= EMU_FLASH_ADDR && (pc & ~1u) < EMU_CONFIG_PAGE;
    if ((pc & 1u) == 0 || !in_flash) {
        snprintf(m->err, sizeof m->err,
                 "%s: the reset vector 0x%08x (vector table word 1) is not a Thumb address in "
                 "the part's flash",
                 m->path, (unsigned)pc);
        return false;
    }
    static const int gp[] = {UC_ARM_REG_R0, UC_ARM_REG_R1, UC_ARM_REG_R2, UC_ARM_REG_R3,
                             UC_ARM_REG_R4, UC_ARM_REG_R5, UC_ARM_REG_R6, UC_ARM_REG_R7,
                             UC_ARM_REG_R8, UC_ARM_REG_R9, UC_ARM_REG_R10, UC_ARM_REG_R11,
                             UC_ARM_REG_R12};
    uint32_t zero = 0, lr = 0xFFFFFFFFu;
    for (size_t i = 0; i < sizeof gp / sizeof gp[0]; i++) {
        uc_reg_write(m->uc, gp[i], &zero);
    }
    uc_reg_write(m->uc, UC_ARM_REG_PRIMASK, &zero);
    uc_reg_write(m->uc, UC_ARM_REG_CONTROL, &zero);
    uc_reg_write(m->uc, UC_ARM_REG_LR, &lr);
    uc_reg_write(m->uc, UC_ARM_REG_SP, &sp);
    uc_reg_write(m->uc, UC_ARM_REG_PC, &pc);
    return true;
}

/* A system reset (RM0091 §6.1.2): the core and the peripherals at their reset values, the
 * reset flags kept and `flags` added; the RAM keeps its contents; time goes on. */
static void part_reset(emu_mcu *m, uint32_t flags)
{
    emu_rcc_system_reset(&m->rcc, flags);
    emu_systick_reset(&m->systick);
    emu_iwdg_reset(&m->iwdg);
    emu_bxcan_reset(&m->can);
    m->iser = m->ispr = 0;
    memset(m->ipr, 0, sizeof m->ipr);
    m->shpr2 = m->shpr3 = m->scr = 0;
    m->pend_systick = m->pend_pendsv = m->pend_nmi = false;
    m->nactive = 0;
    m->nmarks = 0;
    m->tx_retry_ns = 0;
    m->st.in_step = false;
    m->sleep_on_exit = false;
    m->have_prev = false;
    m->measuring = false;
    m->st_cyc = m->cyc;
    clock_update(m);
    if (!load_reset_vector(m)) {
        m->failed = true;
        uc_emu_stop(m->uc);
        return;
    }
    m->irq_check = true;
    m->next_cyc = m->cyc; /* service at the next instruction */
}

/* ---- decode and cost --------------------------------------------------------------------- */

static int timing_cmp(const void *key, const void *elem)
{
    return strcmp((const char *)key, ((const emu_m0_timing *)elem)->mnemonic);
}

/* Decode the instruction at addr with capstone, as tests/m0/emulator.py's cost() does. */
static insn_info decode(emu_mcu *m, uint32_t addr, char *mn, size_t mlen)
{
    insn_info ii = {0, 0, K_DECODED};
    uint8_t code[4];
    if (uc_mem_read(m->uc, addr, code, sizeof code) != UC_ERR_OK &&
        uc_mem_read(m->uc, addr, code, 2) != UC_ERR_OK) {
        ii.kind |= K_NOTIME;
        return ii;
    }
    cs_insn *insn = NULL;
    size_t n = cs_disasm(m->cs, code, sizeof code, addr, 1, &insn);
    if (n == 0) {
        ii.size = 2;
        ii.kind |= K_NOTIME | K_UNDECODABLE;
        if (mn != NULL) {
            snprintf(mn, mlen, "(undecodable)");
        }
        return ii;
    }
    ii.size = (uint8_t)insn->size;
    const char *name = insn->mnemonic;
    if (mn != NULL) {
        snprintf(mn, mlen, "%s %s", insn->mnemonic, insn->op_str);
    }
    if (strcmp(name, "wfi") == 0) {
        ii.cycles = WFI_CYCLES;
        ii.kind |= K_WFI;
    } else if (strcmp(name, "wfe") == 0) {
        ii.kind |= K_WFE | K_NOTIME;
    } else if (strcmp(name, "bkpt") == 0) {
        ii.kind |= K_BKPT | K_NOTIME;
    } else {
        const emu_m0_timing *t =
            bsearch(name, emu_m0_timings, sizeof emu_m0_timings / sizeof emu_m0_timings[0],
                    sizeof emu_m0_timings[0], timing_cmp);
        if (t == NULL) {
            ii.kind |= K_NOTIME;
        } else {
            const cs_arm *arm = &insn->detail->arm;
            unsigned nreg = 0;
            bool pc_in_list = false;
            for (unsigned i = 0; i < arm->op_count; i++) {
                if (arm->operands[i].type == ARM_OP_REG) {
                    nreg++;
                    pc_in_list = pc_in_list || arm->operands[i].reg == ARM_REG_PC;
                }
            }
            switch (t->cls) {
            case EMU_M0_COND:
                ii.kind |= K_COND;
                break;
            case EMU_M0_ONE:
                if ((strcmp(name, "mov") == 0 || strcmp(name, "add") == 0) &&
                    strncmp(insn->op_str, "pc,", 3) == 0) {
                    ii.cycles = 3;
                    ii.kind |= K_BRANCH;
                } else {
                    ii.cycles = 1;
                }
                if (strncmp(name, "cps", 3) == 0) {
                    ii.kind |= K_PRIMASK;
                }
                break;
            case EMU_M0_LDST:
                ii.cycles = 2;
                break;
            case EMU_M0_MULTI: {
                unsigned regs = nreg - (strncmp(name, "ldm", 3) == 0 || strncmp(name, "stm", 3) == 0
                                            ? 1u
                                            : 0u);
                if (strcmp(name, "pop") == 0 && pc_in_list) {
                    ii.cycles = (uint8_t)(4u + regs);
                    ii.kind |= K_BRANCH;
                } else {
                    ii.cycles = (uint8_t)(1u + regs);
                }
                break;
            }
            case EMU_M0_FIXED:
                ii.cycles = (uint8_t)t->cycles;
                if (name[0] == 'b') {
                    ii.kind |= K_BRANCH;
                }
                if (strcmp(name, "msr") == 0) {
                    ii.kind |= K_PRIMASK;
                }
                break;
            case EMU_M0_NONE:
                ii.kind |= K_NOTIME;
                break;
            }
        }
    }
    cs_free(insn, n);
    return ii;
}

static insn_info *cached(emu_mcu *m, uint32_t addr)
{
    uint32_t off;
    if (addr >= EMU_FLASH_ADDR && addr < EMU_FLASH_ADDR + EMU_FLASH_SIZE) {
        off = addr - EMU_FLASH_ADDR;
    } else if (addr < EMU_FLASH_SIZE) {
        off = addr;
    } else {
        return NULL;
    }
    insn_info *ii = &m->icache[off / 2u];
    if ((ii->kind & K_DECODED) == 0) {
        *ii = decode(m, addr, NULL, 0);
    }
    return ii;
}

unsigned emu_mcu_insn_cost(emu_mcu *m, uint32_t addr, unsigned *cycles, unsigned *taken,
                           char *mnemonic, size_t mlen)
{
    insn_info ii = decode(m, addr, mnemonic, mlen);
    *cycles = (ii.kind & K_NOTIME) != 0 ? 0u : (ii.kind & K_COND) != 0 ? 1u : ii.cycles;
    *taken = (ii.kind & K_NOTIME) != 0 ? 0u : (ii.kind & K_COND) != 0 ? 3u : ii.cycles;
    return (ii.kind & K_UNDECODABLE) != 0 ? 0u : ii.size;
}

/* ---- the hooks ------------------------------------------------------------------------- */

/* WFI: the part sleeps until an exception that would preempt with PRIMASK clear is pending
 * (ARMv6-M ARM B1.5.19); time jumps from event to event. */
typedef enum { SLEEP_WOKE, SLEEP_STAY, SLEEP_RESET } sleep_result;

static sleep_result sleep_until_wake(emu_mcu *m)
{
    for (;;) {
        int p;
        unsigned exc = exc_best_pending(m, &p);
        if (exc != 0 && p < exec_priority(m, false)) {
            return SLEEP_WOKE;
        }
        uint64_t e = next_event_cyc(m);
        if (e == NONE_U64) {
            fail(m, "WFI with nothing that can wake the part (no SysTick, IWDG, oscillator or "
                    "bxCAN event, no interrupt enabled and pending)");
            return SLEEP_STAY;
        }
        if (e >= m->deadline_cyc) {
            m->cyc = m->cyc > m->deadline_cyc ? m->cyc : m->deadline_cyc;
            return SLEEP_STAY;
        }
        m->cyc = e > m->cyc ? e : m->cyc;
        uint32_t resets = m->st.resets_iwdg;
        service(m);
        if (m->failed) {
            return SLEEP_STAY;
        }
        if (m->st.resets_iwdg != resets) {
            return SLEEP_RESET;
        }
    }
}

static void hook_code(uc_engine *uc, uint64_t address, uint32_t size, void *user)
{
    (void)uc;
    (void)size;
    emu_mcu *m = user;
    uint32_t a = (uint32_t)address;
    if (a >= 0xF0000000u) {
        return; /* EXC_RETURN: hook_intr */
    }
    m->pc = a;
    /* the previous instruction's flow: a conditional branch taken or not, wait states */
    if (m->have_prev) {
        bool taken = a != m->prev_next;
        if ((m->prev_kind & K_COND) != 0) {
            m->cyc += taken ? 3u : 1u;
        }
        if (taken && (m->prev_kind & (K_COND | K_BRANCH)) != 0) {
            m->cyc += wait_states_branch(m);
        }
        if ((m->prev_kind & K_PRIMASK) != 0) {
            m->irq_check = true;
        }
        m->have_prev = false;
    }
    if (m->failed || m->stop_req) {
        uc_emu_stop(m->uc);
        return;
    }
    if (m->reset_req) {
        m->reset_req = false;
        m->st.resets_software++;
        part_reset(m, EMU_RCC_CSR_SFTRSTF);
        return; /* PC is the reset vector now */
    }
    if (m->cyc >= m->next_cyc) {
        uint32_t resets = m->st.resets_iwdg;
        service(m);
        if (m->failed) {
            return;
        }
        if (m->st.resets_iwdg != resets) {
            return;
        }
    }
    if (m->cyc >= m->deadline_cyc) {
        uc_emu_stop(m->uc);
        return;
    }
    if (m->irq_check) {
        m->irq_check = false;
        if (exc_maybe_take(m, a)) {
            return;
        }
    }
    if (m->sleep_on_exit) {
        m->sleep_on_exit = false;
        sleep_result r = sleep_until_wake(m);
        if (r == SLEEP_STAY) {
            m->sleep_on_exit = !m->failed;
            uc_emu_stop(m->uc);
            return;
        }
        if (r == SLEEP_RESET || exc_maybe_take(m, a)) {
            return;
        }
    }
    insn_info *ii = cached(m, a);
    insn_info tmp;
    if (ii == NULL) {
        tmp = decode(m, a, NULL, 0);
        ii = &tmp;
    }
    if ((ii->kind & K_NOTIME) != 0) {
        char mn[96];
        (void)decode(m, a, mn, sizeof mn);
        if ((ii->kind & K_BKPT) != 0 && m->cfg.bkpt_halts) {
            m->halted = true;
            uc_emu_stop(m->uc);
            return;
        }
        fail(m, "no Cortex-M0 timing (or no model) for '%s'", mn);
        return;
    }
    if (m->measure_addr != 0) {
        if (!m->measuring && a == m->measure_addr) {
            uint32_t lr = 0;
            uc_reg_read(m->uc, UC_ARM_REG_LR, &lr);
            m->measuring = true;
            m->measure_ret = lr & ~1u;
            m->measure_cyc0 = m->cyc;
        } else if (m->measuring && a == m->measure_ret) {
            m->measuring = false;
            if (m->st.nmeasured < EMU_MEASURE_MAX) {
                m->st.measured[m->st.nmeasured++] = m->cyc - m->measure_cyc0;
            }
        }
    }
    if ((ii->kind & K_WFI) != 0) {
        if (m->nactive == 0 && m->st.in_step) {
            m->st.in_step = false;
            stat_add(&m->st.step_cycles, m->cyc - m->step_wrap_cyc);
            stat_add(&m->st.step_ns, now_ns(m) - m->step_wrap_ns);
        }
        sleep_result r = sleep_until_wake(m);
        if (r == SLEEP_STAY) {
            uc_emu_stop(m->uc);
            return;
        }
        if (r == SLEEP_RESET) {
            return;
        }
        /* woken: the WFI completes; the exception is taken before the next instruction */
        m->cyc += WFI_CYCLES;
        m->irq_check = true;
        uint32_t next = (a + 2u) | 1u;
        uc_reg_write(m->uc, UC_ARM_REG_PC, &next);
        m->st.instructions++;
        return;
    }
    m->cyc += ii->cycles;
    if (emu_rcc_flash_latency(&m->rcc) > 0 && !emu_rcc_prefetch(&m->rcc)) {
        m->cyc += 1u;
    }
    m->st.instructions++;
    m->prev_kind = ii->kind;
    m->prev_next = a + ii->size;
    m->have_prev = true;
}

static void hook_flash_read(uc_engine *uc, uc_mem_type type, uint64_t address, int size,
                            int64_t value, void *user)
{
    (void)uc;
    (void)type;
    (void)address;
    (void)size;
    (void)value;
    emu_mcu *m = user;
    m->cyc += emu_rcc_flash_latency(&m->rcc); /* a data load from flash waits */
}

static bool hook_unmapped(uc_engine *uc, uc_mem_type type, uint64_t address, int size,
                          int64_t value, void *user)
{
    (void)uc;
    (void)value;
    emu_mcu *m = user;
    const char *what = type == UC_MEM_WRITE_UNMAPPED || type == UC_MEM_WRITE_PROT ? "write"
                       : type == UC_MEM_FETCH_UNMAPPED || type == UC_MEM_FETCH_PROT
                           ? "instruction fetch"
                           : "read";
    const char *why = type == UC_MEM_WRITE_PROT ? " (flash is read-only: programming it "
                                                  "through the FLASH interface is not modelled)"
                      : type == UC_MEM_FETCH_PROT ? " (not executable)"
                                                  : " (nothing is modelled there)";
    fail(m, "HardFault: %s of %d bytes at 0x%08x%s", what, size, (unsigned)address, why);
    return false;
}

static bool hook_invalid(uc_engine *uc, void *user)
{
    (void)uc;
    emu_mcu *m = user;
    fail(m, "HardFault: an undefined instruction");
    return false;
}

static void exc_return(emu_mcu *m, uint32_t exc_ret)
{
    if (m->nactive == 0) {
        fail(m, "exception return (EXC_RETURN 0x%08x) in thread mode: on the part a "
                "HardFault",
             (unsigned)exc_ret);
        return;
    }
    if (exc_ret != 0xFFFFFFF1u && exc_ret != 0xFFFFFFF9u) {
        fail(m, "EXC_RETURN 0x%08x: only 0xFFFFFFF1 and 0xFFFFFFF9 are modelled (no process "
                "stack)",
             (unsigned)exc_ret);
        return;
    }
    m->nactive--;
    bool to_thread = exc_ret == 0xFFFFFFF9u;
    if (to_thread != (m->nactive == 0)) {
        fail(m, "EXC_RETURN 0x%08x returns to %s mode with %u exception(s) still active: on "
                "the part a HardFault (PM0215 §2.3.7)",
             (unsigned)exc_ret, to_thread ? "thread" : "handler", m->nactive);
        return;
    }
    m->cyc += EMU_EXC_RETURN_CYCLES;
    can_irq_update(m); /* a level still high pends again */
    /* tail-chaining: a pending exception that may preempt what we return to is entered
     * without unstacking and restacking (PM0215 §2.3.7) */
    int p;
    unsigned exc = exc_best_pending(m, &p);
    if (exc != 0 && p < exec_priority(m, true)) {
        uint32_t vec;
        if (!read_vector(m, exc, &vec)) {
            return;
        }
        exc_clear_pending(m, exc);
        m->active[m->nactive++] = (uint8_t)exc;
        uc_reg_write(m->uc, UC_ARM_REG_LR, &exc_ret);
        uc_reg_write(m->uc, UC_ARM_REG_PC, &vec);
        m->st.exceptions++;
        m->st.tail_chains++;
        record_latency(m, exc);
        m->have_prev = false;
        m->irq_check = true;
        return;
    }
    uint32_t sp = 0, r[8];
    uc_reg_read(m->uc, UC_ARM_REG_SP, &sp);
    if (sp < EMU_RAM_ADDR || sp + 32u > RAM_END || uc_mem_read(m->uc, sp, r, sizeof r) != UC_ERR_OK) {
        fail(m, "exception return: the stack frame at 0x%08x is outside RAM", (unsigned)sp);
        return;
    }
    static const int regs[6] = {UC_ARM_REG_R0, UC_ARM_REG_R1, UC_ARM_REG_R2,
                                UC_ARM_REG_R3, UC_ARM_REG_R12, UC_ARM_REG_LR};
    for (int i = 0; i < 6; i++) {
        uc_reg_write(m->uc, regs[i], &r[i]);
    }
    sp += 32u + (((r[7] >> 9) & 1u) != 0 ? 4u : 0u);
    uint32_t flags = r[7] & 0xF8000000u;
    uint32_t pc = r[6] | 1u;
    uc_reg_write(m->uc, UC_ARM_REG_SP, &sp);
    uc_reg_write(m->uc, UC_ARM_REG_APSR_NZCVQ, &flags);
    uc_reg_write(m->uc, UC_ARM_REG_PC, &pc);
    m->have_prev = false;
    m->irq_check = true;
    if (to_thread && (m->scr & 2u) != 0) {
        m->sleep_on_exit = true;
    }
}

static void hook_intr(uc_engine *uc, uint32_t intno, void *user)
{
    emu_mcu *m = user;
    uint32_t pc = 0;
    uc_reg_read(uc, UC_ARM_REG_PC, &pc);
    if (intno == 8u) { /* EXCP_EXCEPTION_EXIT */
        exc_return(m, pc | 1u);
        return;
    }
    if (intno == 7u && m->cfg.bkpt_halts) { /* EXCP_BKPT */
        m->halted = true;
        uc_emu_stop(uc);
        return;
    }
    static const char *const names[] = {[1] = "an undefined instruction (UDF)",
                                        [2] = "SVC (not modelled)",
                                        [3] = "a prefetch abort",
                                        [4] = "a data abort",
                                        [7] = "BKPT",
                                        [18] = "an invalid state (Thumb bit clear)",
                                        [22] = "an unaligned access"};
    const char *what = intno < sizeof names / sizeof names[0] && names[intno] != NULL
                           ? names[intno]
                           : "an exception unicorn raised";
    fail(m, "HardFault: %s (unicorn exception %u)", what, (unsigned)intno);
}

/* ---- peripheral accesses ------------------------------------------------------------ */

static bool word_only(emu_mcu *m, uint32_t addr, unsigned size, bool write)
{
    if (size == 4u && (addr & 3u) == 0) {
        return true;
    }
    fail(m, "%s of %u byte(s) at 0x%08x: the peripherals are modelled for word accesses only",
         write ? "write" : "read", size, (unsigned)addr);
    return false;
}

static void refused(emu_mcu *m, uint32_t addr, bool write, uint32_t v, emu_access r)
{
    if (write) {
        fail(m, "write of 0x%08x to 0x%08x refused: %s", (unsigned)v, (unsigned)addr,
             r.why != NULL ? r.why : "(no reason given)");
    } else {
        fail(m, "read of 0x%08x refused: %s", (unsigned)addr, r.why != NULL ? r.why : "");
    }
}

/* the bxCAN's RX FIFO 0 output mailbox released (RF0R.RFOM0, RM0091 §29.9.2) */
static void can_rfom0(emu_mcu *m, uint64_t t)
{
    if (m->nmarks > 0) {
        stat_add(&m->st.rx_fifo_ns, t - m->fifo_marks[0].fifo_ns);
        stat_add(&m->st.rx_wire_ns, t - m->fifo_marks[0].push_ns);
        memmove(&m->fifo_marks[0], &m->fifo_marks[1], (m->nmarks - 1u) * sizeof m->fifo_marks[0]);
        m->nmarks--;
    }
}

static uint64_t periph_read(emu_mcu *m, periph_region reg, uint32_t addr, unsigned size)
{
    if (!word_only(m, addr, size, false)) {
        return 0;
    }
    uint64_t t = now_ns(m);
    uint32_t v = 0;
    emu_access r;
    switch (reg) {
    case R_RCC:
        emu_rcc_advance(&m->rcc, t);
        r = emu_rcc_read(&m->rcc, addr, &v, t);
        break;
    case R_IWDG:
        r = emu_iwdg_read(&m->iwdg, addr - EMU_IWDG_BASE, &v, t);
        break;
    case R_CAN:
    default:
        if (!emu_rcc_can_clocked(&m->rcc)) {
            fail(m, "read of 0x%08x: the bxCAN's clock is off (RCC_APB1ENR.CANEN = 0, RM0091 "
                    "§6.4.8)",
                 (unsigned)addr);
            return 0;
        }
        emu_bxcan_advance(&m->can, t, emu_rcc_pclk_hz(&m->rcc));
        r = emu_bxcan_read(&m->can, addr - EMU_BXCAN_BASE, &v, t);
        break;
    }
    if (!r.ok) {
        refused(m, addr, false, 0, r);
    }
    return v;
}

static void periph_write(emu_mcu *m, periph_region reg, uint32_t addr, unsigned size, uint32_t v)
{
    if (!word_only(m, addr, size, true)) {
        return;
    }
    uint64_t t = now_ns(m);
    emu_access r;
    switch (reg) {
    case R_RCC:
        emu_rcc_advance(&m->rcc, t);
        r = emu_rcc_write(&m->rcc, addr, v, t);
        break;
    case R_IWDG: {
        bool was = emu_iwdg_expiry_ns(&m->iwdg) != NONE_U64;
        r = emu_iwdg_write(&m->iwdg, addr - EMU_IWDG_BASE, v, t);
        if (!was && emu_iwdg_expiry_ns(&m->iwdg) != NONE_U64) {
            emu_rcc_force_lsi(&m->rcc, t);
        }
        break;
    }
    case R_CAN:
    default:
        if (!emu_rcc_can_clocked(&m->rcc)) {
            fail(m, "write of 0x%08x to 0x%08x: the bxCAN's clock is off (RCC_APB1ENR.CANEN "
                    "= 0, RM0091 §6.4.8)",
                 (unsigned)v, (unsigned)addr);
            return;
        }
        emu_bxcan_advance(&m->can, t, emu_rcc_pclk_hz(&m->rcc));
        {
            unsigned before = m->can.fifo[0].fmp;
            r = emu_bxcan_write(&m->can, addr - EMU_BXCAN_BASE, v, t);
            if (r.ok && addr - EMU_BXCAN_BASE == 0x0Cu && (v & (1u << 5)) != 0 &&
                m->can.fifo[0].fmp < before) {
                can_rfom0(m, t);
            }
        }
        break;
    }
    if (!r.ok) {
        refused(m, addr, true, v, r);
        return;
    }
    if (reg == R_RCC) {
        clock_update(m);
    }
    can_update(m);
    m->next_cyc = m->cyc; /* the events may have changed: service at the next instruction */
}

/* the unicorn MMIO callbacks of every peripheral region (user: its mmio_region) */
static uint64_t mmio_periph_read(uc_engine *uc, uint64_t off, unsigned size, void *user)
{
    (void)uc;
    const mmio_region *r = user;
    return periph_read(r->m, r->model, r->base + (uint32_t)off, size);
}
static void mmio_periph_write(uc_engine *uc, uint64_t off, unsigned size, uint64_t v, void *user)
{
    (void)uc;
    const mmio_region *r = user;
    periph_write(r->m, r->model, r->base + (uint32_t)off, size, (uint32_t)v);
}

/* ---- the System Control Space: SysTick, NVIC, SCB (PM0215 §4) ---------------------------- */

static uint32_t icsr_read(emu_mcu *m)
{
    int p;
    unsigned pend = exc_best_pending(m, &p);
    uint32_t v = m->nactive > 0 ? m->active[m->nactive - 1] : 0u;
    v |= (uint32_t)pend << 12;
    if ((m->ispr & m->iser) != 0) {
        v |= 1u << 22;
    }
    v |= m->pend_systick ? 1u << 26 : 0u;
    v |= m->pend_pendsv ? 1u << 28 : 0u;
    v |= m->pend_nmi ? 1u << 31 : 0u;
    return v;
}

static uint64_t mmio_scs_read(uc_engine *uc, uint64_t off64, unsigned size, void *user)
{
    (void)uc;
    emu_mcu *m = user;
    uint32_t off = (uint32_t)off64, addr = SCS_BASE + off;
    if (!word_only(m, addr, size, false)) {
        return 0;
    }
    if (off >= 0x010u && off < 0x020u) {
        systick_sync(m);
        uint32_t v = 0;
        emu_access r = emu_systick_read(&m->systick, off - 0x010u, &v);
        if (!r.ok) {
            refused(m, addr, false, 0, r);
        }
        return v;
    }
    if (off >= 0x400u && off < 0x420u) {
        unsigned k = (off - 0x400u);
        return (uint32_t)m->ipr[k] | (uint32_t)m->ipr[k + 1] << 8 |
               (uint32_t)m->ipr[k + 2] << 16 | (uint32_t)m->ipr[k + 3] << 24;
    }
    switch (off) {
    case 0x100:
    case 0x180:
        return m->iser;
    case 0x200:
    case 0x280:
        return m->ispr;
    case 0xD00:
        return CORTEX_M0_CPUID;
    case 0xD04:
        return icsr_read(m);
    case 0xD0C:
        return 0xFA050000u; /* VECTKEYSTAT, little-endian */
    case 0xD10:
        return m->scr;
    case 0xD14:
        return CCR_VALUE;
    case 0xD1C:
        return m->shpr2;
    case 0xD20:
        return m->shpr3;
    default:
        fail(m, "read of 4 bytes at 0x%08x: not a System Control Space register the model has "
                "(SysTick, NVIC ISER/ICER/ISPR/ICPR/IPR, SCB CPUID/ICSR/AIRCR/SCR/CCR/SHPR2/3)",
             (unsigned)addr);
        return 0;
    }
}

static void mmio_scs_write(uc_engine *uc, uint64_t off64, unsigned size, uint64_t v64, void *user)
{
    (void)uc;
    emu_mcu *m = user;
    uint32_t off = (uint32_t)off64, addr = SCS_BASE + off, v = (uint32_t)v64;
    if (!word_only(m, addr, size, true)) {
        return;
    }
    m->irq_check = true;
    m->next_cyc = m->cyc;
    if (off >= 0x010u && off < 0x020u) {
        systick_sync(m);
        bool was = (m->systick.csr & 1u) != 0;
        emu_access r = emu_systick_write(&m->systick, off - 0x010u, v);
        if (!r.ok) {
            refused(m, addr, true, v, r);
            return;
        }
        if (!was && (m->systick.csr & 1u) != 0 && !m->systick_seen) {
            m->systick_seen = true;
            m->st.systick_enabled_ns = now_ns(m);
            m->st.wraps = 0;
            if (m->stop_on_systick) {
                m->stop_req = true;
            }
        }
        return;
    }
    if (off >= 0x400u && off < 0x420u) {
        unsigned k = off - 0x400u;
        for (unsigned i = 0; i < 4; i++) {
            m->ipr[k + i] = (uint8_t)((v >> (8u * i)) & 0xC0u); /* 2 priority bits */
        }
        return;
    }
    switch (off) {
    case 0x100:
        m->iser |= v;
        return;
    case 0x180:
        m->iser &= ~v;
        return;
    case 0x200:
        for (unsigned n = 0; n < 32; n++) {
            if (((v >> n) & 1u) != 0 && ((m->ispr >> n) & 1u) == 0) {
                m->pend_cyc[EMU_EXC_IRQ0 + n] = m->cyc;
            }
        }
        m->ispr |= v;
        return;
    case 0x280:
        m->ispr &= ~v;
        can_irq_update(m); /* a line still high pends again */
        return;
    case 0xD04:
        if ((v & (1u << 31)) != 0 && !m->pend_nmi) {
            m->pend_nmi = true;
            m->pend_cyc[2] = m->cyc;
        }
        if ((v & (1u << 28)) != 0 && !m->pend_pendsv) {
            m->pend_pendsv = true;
            m->pend_cyc[14] = m->cyc;
        }
        if ((v & (1u << 27)) != 0) {
            m->pend_pendsv = false;
        }
        if ((v & (1u << 26)) != 0 && !m->pend_systick) {
            m->pend_systick = true;
            m->pend_cyc[EMU_EXC_SYSTICK] = m->cyc;
        }
        if ((v & (1u << 25)) != 0) {
            m->pend_systick = false;
        }
        return;
    case 0xD0C:
        if ((v >> 16) != 0x05FAu) {
            return; /* PM0215 §4.3.5: a write without VECTKEY is ignored */
        }
        if ((v & 2u) != 0) {
            fail(m, "AIRCR.VECTCLRACTIVE written (reserved for debug, PM0215 §4.3.5)");
            return;
        }
        if ((v & 4u) != 0) {
            m->reset_req = true; /* SYSRESETREQ */
        }
        return;
    case 0xD10:
        m->scr = v & 0x16u;
        return;
    case 0xD1C:
        m->shpr2 = v & 0xC0000000u;
        return;
    case 0xD20:
        m->shpr3 = v & 0xC0C00000u;
        return;
    default:
        fail(m, "write of 0x%08x to 0x%08x: not a writable System Control Space register the "
                "model has",
             (unsigned)v, (unsigned)addr);
        return;
    }
}

/* ---- the ELF image ----------------------------------------------------------------------- */

static int load_elf(emu_mcu *m, const char *path, char *err, size_t errlen)
{
    int fd = open(path, O_RDONLY);
    if (fd < 0) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    int rc = -1;
    if (elf_version(EV_CURRENT) == EV_NONE) {
        snprintf(err, errlen, "%s: libelf: %s", path, elf_errmsg(-1));
        close(fd);
        return -1;
    }
    Elf *e = elf_begin(fd, ELF_C_READ, NULL);
    GElf_Ehdr eh;
    size_t nph = 0;
    if (e == NULL || elf_kind(e) != ELF_K_ELF) {
        snprintf(err, errlen, "%s: not an ELF file", path);
        goto out;
    }
    if (gelf_getclass(e) != ELFCLASS32 || gelf_getehdr(e, &eh) == NULL ||
        eh.e_ident[EI_DATA] != ELFDATA2LSB) {
        snprintf(err, errlen, "%s: not a 32-bit little-endian ELF (the part is a Cortex-M0)", path);
        goto out;
    }
    if (eh.e_machine != EM_ARM) {
        snprintf(err, errlen, "%s: ELF machine %u, not ARM (EM_ARM = %u): not an image for the "
                              "part's Cortex-M0",
                 path, (unsigned)eh.e_machine, (unsigned)EM_ARM);
        goto out;
    }
    if (eh.e_type != ET_EXEC) {
        snprintf(err, errlen, "%s: not an executable (ELF type %u): link the image", path,
                 (unsigned)eh.e_type);
        goto out;
    }
    if (elf_getphdrnum(e, &nph) != 0 || nph == 0) {
        snprintf(err, errlen, "%s: no program headers", path);
        goto out;
    }
    uint32_t flash_used = 0, ram_top = 0;
    for (size_t i = 0; i < nph; i++) {
        GElf_Phdr ph;
        if (gelf_getphdr(e, (int)i, &ph) == NULL || ph.p_type != PT_LOAD) {
            continue;
        }
        uint64_t va = ph.p_vaddr, pa = ph.p_paddr, fsz = ph.p_filesz, msz = ph.p_memsz;
        if (va >= EMU_RAM_ADDR && va < EMU_RAM_ADDR + 0x10000000u) {
            if (va + msz > RAM_END) {
                snprintf(err, errlen,
                         "%s: segment %zu needs RAM 0x%08llx..0x%08llx: the part has 6 KB "
                         "(0x%08x..0x%08x)",
                         path, i, (unsigned long long)va, (unsigned long long)(va + msz),
                         (unsigned)EMU_RAM_ADDR, (unsigned)RAM_END);
                goto out;
            }
            ram_top = (uint32_t)(va + msz) > ram_top ? (uint32_t)(va + msz) : ram_top;
        }
        if (fsz == 0) {
            continue;
        }
        uint64_t base = pa >= EMU_FLASH_ADDR ? pa - EMU_FLASH_ADDR : pa;
        bool in = (pa >= EMU_FLASH_ADDR || pa < EMU_FLASH_SIZE) &&
                  base + fsz <= EMU_CONFIG_PAGE - EMU_FLASH_ADDR;
        if (!in) {
            snprintf(err, errlen,
                     "%s: segment %zu (%llu bytes at 0x%08llx) does not fit the part's flash: 31 "
                     "KB at 0x%08x (32 KB, the last page 0x%08x kept for the configuration)",
                     path, i, (unsigned long long)fsz, (unsigned long long)pa,
                     (unsigned)EMU_FLASH_ADDR, (unsigned)EMU_CONFIG_PAGE);
            goto out;
        }
        Elf_Data *d = elf_getdata_rawchunk(e, (int64_t)ph.p_offset, (size_t)fsz, ELF_T_BYTE);
        if (d == NULL || d->d_size != fsz) {
            snprintf(err, errlen, "%s: segment %zu cannot be read: %s", path, i, elf_errmsg(-1));
            goto out;
        }
        memcpy(m->flash + base, d->d_buf, (size_t)fsz);
        flash_used = (uint32_t)(base + fsz) > flash_used ? (uint32_t)(base + fsz) : flash_used;
    }
    if (flash_used < 8u) {
        snprintf(err, errlen, "%s: nothing to load into flash (no vector table)", path);
        goto out;
    }
    /* the symbols */
    Elf_Scn *scn = NULL;
    while ((scn = elf_nextscn(e, scn)) != NULL) {
        GElf_Shdr sh;
        if (gelf_getshdr(scn, &sh) == NULL || sh.sh_type != SHT_SYMTAB || sh.sh_entsize == 0) {
            continue;
        }
        Elf_Data *d = elf_getdata(scn, NULL);
        size_t n = (size_t)(sh.sh_size / sh.sh_entsize);
        m->syms = calloc(n, sizeof *m->syms);
        if (d == NULL || m->syms == NULL) {
            snprintf(err, errlen, "%s: the symbol table cannot be read", path);
            goto out;
        }
        for (size_t k = 0; k < n; k++) {
            GElf_Sym s;
            if (gelf_getsym(d, (int)k, &s) == NULL) {
                continue;
            }
            const char *name = elf_strptr(e, sh.sh_link, s.st_name);
            if (name == NULL || name[0] == '\0') {
                continue;
            }
            m->syms[m->nsyms].name = strdup(name);
            m->syms[m->nsyms].value = (uint32_t)s.st_value;
            m->syms[m->nsyms].size = (uint32_t)s.st_size;
            if (m->syms[m->nsyms].name != NULL) {
                m->nsyms++;
            }
        }
        break;
    }
    rc = 0;
out:
    if (e != NULL) {
        elf_end(e);
    }
    close(fd);
    return rc;
}

/* ---- the machine ----------------------------------------------------------------------- */

static bool map_ok(emu_mcu *m, uc_err e, const char *what, char *err, size_t errlen)
{
    if (e != UC_ERR_OK) {
        snprintf(err, errlen, "%s: unicorn: %s: %s", m->path, what, uc_strerror(e));
        return false;
    }
    return true;
}

/* Map the peripheral regions, each to the model that answers it. */
static bool map_periph(emu_mcu *m, char *err, size_t errlen)
{
    const mmio_region regions[MMIO_REGIONS] = {
        {m, R_RCC, EMU_RCC_BASE, EMU_PERIPH_SPAN, "RCC"},
        {m, R_RCC, EMU_FLASH_BASE, EMU_PERIPH_SPAN, "FLASH interface"},
        {m, R_RCC, EMU_GPIOA_BASE, 2u * EMU_PERIPH_SPAN, "GPIO"},
        {m, R_IWDG, EMU_IWDG_BASE, EMU_PERIPH_SPAN, "IWDG"},
        {m, R_CAN, EMU_BXCAN_BASE, EMU_PERIPH_SPAN, "bxCAN"},
    };
    for (unsigned i = 0u; i < MMIO_REGIONS; i++) {
        m->mmio[i] = regions[i];
        mmio_region *r = &m->mmio[i];
        if (!map_ok(m, uc_mmio_map(m->uc, r->base, r->span, mmio_periph_read, r, mmio_periph_write, r),
                    r->name, err, errlen)) {
            return false;
        }
    }
    return true;
}

emu_mcu *emu_mcu_open(const char *path, const emu_mcu_config *cfg, char *err, size_t errlen)
{
    emu_mcu *m = calloc(1, sizeof *m);
    if (m == NULL) {
        snprintf(err, errlen, "%s: out of memory", path);
        return NULL;
    }
    m->cfg = *cfg;
    snprintf(m->path, sizeof m->path, "%s", path);
    m->flash = malloc(EMU_FLASH_SIZE);
    m->icache = calloc(EMU_FLASH_SIZE / 2u, sizeof *m->icache);
    if (m->flash == NULL || m->icache == NULL) {
        snprintf(err, errlen, "%s: out of memory", path);
        emu_mcu_close(m);
        return NULL;
    }
    memset(m->flash, 0xFF, EMU_FLASH_SIZE); /* erased */
    if (load_elf(m, path, err, errlen) != 0) {
        emu_mcu_close(m);
        return NULL;
    }
    if (cfg->config != NULL) {
        size_t n = cfg->config_len < EMU_CONFIG_PAGE_SIZE ? cfg->config_len : EMU_CONFIG_PAGE_SIZE;
        memcpy(m->flash + (EMU_CONFIG_PAGE - EMU_FLASH_ADDR), cfg->config, n);
    }
    if (cfg->measure != NULL && !emu_mcu_symbol(m, cfg->measure, &m->measure_addr, NULL)) {
        snprintf(err, errlen, "%s: no symbol '%s' to measure", path, cfg->measure);
        emu_mcu_close(m);
        return NULL;
    }
    m->measure_addr &= ~1u;
    uc_err e = uc_open(UC_ARCH_ARM, UC_MODE_THUMB | UC_MODE_MCLASS, &m->uc);
    if (!map_ok(m, e, "open", err, errlen)) {
        m->uc = NULL;
        emu_mcu_close(m);
        return NULL;
    }
    bool ok = map_ok(m, uc_ctl_set_cpu_model(m->uc, UC_CPU_ARM_CORTEX_M0), "Cortex-M0 model", err,
                     errlen) &&
              map_ok(m, uc_mem_map_ptr(m->uc, 0, EMU_FLASH_SIZE, UC_PROT_READ | UC_PROT_EXEC, m->flash),
                     "flash alias at 0", err, errlen) &&
              map_ok(m, uc_mem_map_ptr(m->uc, EMU_FLASH_ADDR, EMU_FLASH_SIZE,
                                       UC_PROT_READ | UC_PROT_EXEC, m->flash),
                     "flash", err, errlen) &&
              map_ok(m, uc_mem_map(m->uc, EMU_RAM_ADDR, EMU_RAM_SIZE, UC_PROT_ALL), "RAM", err,
                     errlen) &&
              map_ok(m, uc_mem_map(m->uc, EXC_RETURN_PAGE, 0x1000u, UC_PROT_ALL), "EXC_RETURN page",
                     err, errlen) &&
              map_periph(m, err, errlen) &&
              map_ok(m, uc_mmio_map(m->uc, SCS_BASE, 0x1000u, mmio_scs_read, m, mmio_scs_write, m),
                     "System Control Space", err, errlen) &&
              map_ok(m, uc_hook_add(m->uc, &m->h_code, UC_HOOK_CODE, FN(hook_code), m, 1, 0),
                     "code hook", err, errlen) &&
              map_ok(m, uc_hook_add(m->uc, &m->h_intr, UC_HOOK_INTR, FN(hook_intr), m, 1, 0),
                     "interrupt hook", err, errlen) &&
              map_ok(m, uc_hook_add(m->uc, &m->h_unmapped, UC_HOOK_MEM_INVALID, FN(hook_unmapped),
                                    m, 1, 0),
                     "memory hook", err, errlen) &&
              map_ok(m, uc_hook_add(m->uc, &m->h_invalid, UC_HOOK_INSN_INVALID, FN(hook_invalid),
                                    m, 1, 0),
                     "instruction hook", err, errlen) &&
              map_ok(m, uc_hook_add(m->uc, &m->h_flash0, UC_HOOK_MEM_READ, FN(hook_flash_read),
                                    m, 0, EMU_FLASH_SIZE - 1u),
                     "flash read hook", err, errlen) &&
              map_ok(m, uc_hook_add(m->uc, &m->h_flash8, UC_HOOK_MEM_READ, FN(hook_flash_read),
                                    m, EMU_FLASH_ADDR, EMU_FLASH_ADDR + EMU_FLASH_SIZE - 1u),
                     "flash read hook", err, errlen);
    if (!ok) {
        emu_mcu_close(m);
        return NULL;
    }
    if (cs_open(CS_ARCH_ARM, (cs_mode)(CS_MODE_THUMB | CS_MODE_MCLASS), &m->cs) != CS_ERR_OK ||
        cs_option(m->cs, CS_OPT_DETAIL, CS_OPT_ON) != CS_ERR_OK) {
        snprintf(err, errlen, "%s: capstone cannot be opened", path);
        m->cs = 0;
        emu_mcu_close(m);
        return NULL;
    }
    /* power-on */
    m->hz = EMU_RCC_HSI_HZ;
    m->deadline_ns = m->deadline_cyc = 0;
    m->st.systick_enabled_ns = NONE_U64;
    m->st.systick_first_wrap_ns = NONE_U64;
    emu_rcc_reset(&m->rcc);
    emu_rcc_set_hse_present(&m->rcc, !cfg->hse_absent);
    emu_systick_reset(&m->systick);
    emu_iwdg_reset(&m->iwdg);
    emu_bxcan_reset(&m->can);
    m->hz = emu_rcc_hclk_hz(&m->rcc);
    if (!load_reset_vector(m)) {
        snprintf(err, errlen, "%s", m->err);
        emu_mcu_close(m);
        return NULL;
    }
    m->err[0] = '\0';
    uint32_t pc = 0;
    uc_reg_read(m->uc, UC_ARM_REG_PC, &pc);
    m->pc = pc;
    return m;
}

void emu_mcu_close(emu_mcu *m)
{
    if (m == NULL) {
        return;
    }
    if (m->uc != NULL) {
        uc_close(m->uc);
    }
    if (m->cs != 0) {
        cs_close(&m->cs);
    }
    for (size_t i = 0; i < m->nsyms; i++) {
        free(m->syms[i].name);
    }
    free(m->syms);
    free(m->icache);
    free(m->flash);
    free(m);
}

emu_run_result emu_mcu_run(emu_mcu *m, uint64_t until_ns, bool stop_on_systick)
{
    if (m->failed) {
        return EMU_RUN_ERROR;
    }
    if (m->halted) {
        return EMU_RUN_HALTED;
    }
    m->deadline_ns = until_ns;
    m->deadline_cyc = cyc_at(m, until_ns);
    m->stop_on_systick = stop_on_systick && !m->systick_seen;
    m->stop_req = false;
    m->next_cyc = m->cyc; /* service first: frames pushed since the last run */
    while (!m->failed && !m->halted && !m->stop_req && m->cyc < m->deadline_cyc) {
        uint32_t pc = 0;
        uc_reg_read(m->uc, UC_ARM_REG_PC, &pc);
        m->pc = pc;
        uc_err e = uc_emu_start(m->uc, pc | 1u, 0xFFFFFFFFu, 0, 0);
        if (e != UC_ERR_OK && !m->failed) {
            fail(m, "unicorn: %s", uc_strerror(e));
        }
        if (m->stop_req) {
            break;
        }
        if (!m->failed && !m->halted && m->cyc < m->deadline_cyc) {
            continue; /* a stop for a sleep that woke, or a reset: go on */
        }
    }
    if (m->failed) {
        return EMU_RUN_ERROR;
    }
    if (m->halted) {
        return EMU_RUN_HALTED;
    }
    if (m->stop_req) {
        m->stop_req = false;
        return EMU_RUN_SYSTICK_ENABLED;
    }
    systick_sync(m);
    return EMU_RUN_DEADLINE;
}

const char *emu_mcu_error(const emu_mcu *m)
{
    return m->err;
}

bool emu_mcu_wire_push(emu_mcu *m, const lm_can_frame *f)
{
    if (m->wire_count >= WIRE_DEPTH) {
        m->wire_lost++;
        return false;
    }
    unsigned k = (m->wire_head + m->wire_count) % WIRE_DEPTH;
    m->wire[k] = *f;
    m->wire_push_ns[k] = now_ns(m);
    m->wire_count++;
    return true;
}

unsigned emu_mcu_wire_waiting(const emu_mcu *m)
{
    return m->wire_count;
}

uint64_t emu_mcu_now_ns(const emu_mcu *m)
{
    return now_ns(m);
}

void emu_mcu_stats_get(const emu_mcu *m, emu_mcu_stats *s)
{
    *s = m->st;
    s->cycles = m->cyc;
    s->now_ns = now_ns(m);
    s->hclk_hz = m->hz;
    s->pclk_hz = emu_rcc_pclk_hz(&m->rcc);
    s->flash_latency = emu_rcc_flash_latency(&m->rcc);
    s->can = emu_bxcan_get_stats(&m->can);
}

bool emu_mcu_symbol(const emu_mcu *m, const char *name, uint32_t *addr, uint32_t *size)
{
    for (size_t i = 0; i < m->nsyms; i++) {
        if (strcmp(m->syms[i].name, name) == 0) {
            if (addr != NULL) {
                *addr = m->syms[i].value;
            }
            if (size != NULL) {
                *size = m->syms[i].size;
            }
            return true;
        }
    }
    return false;
}

bool emu_mcu_read(const emu_mcu *m, uint32_t addr, void *buf, size_t n)
{
    return uc_mem_read(m->uc, addr, buf, n) == UC_ERR_OK;
}

uint32_t emu_mcu_reg(const emu_mcu *m, int reg)
{
    uint32_t v = 0;
    uc_reg_read(m->uc, reg, &v);
    return v;
}

const char *emu_mcu_clock_source(const emu_mcu *m, bool *from_hse)
{
    static const char *const sws[4] = {"HSI", "HSE", "PLL", "HSI48"};
    static const char *const pll[4] = {"PLL from HSI/2", "PLL from HSI/PREDIV",
                                       "PLL from HSE/PREDIV", "PLL from HSI48/PREDIV"};
    unsigned s = (m->rcc.cfgr >> 2) & 3u, src = (m->rcc.cfgr >> 15) & 3u;
    *from_hse = s == 1u || (s == 2u && src == 2u);
    return s == 2u ? pll[src] : sws[s];
}

const emu_bxcan *emu_mcu_bxcan(const emu_mcu *m)
{
    return &m->can;
}

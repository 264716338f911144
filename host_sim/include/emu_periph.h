/**
 * @file emu_periph.h
 * @brief Register-level models of the STM32F042 peripherals the port uses: RCC (with the
 *        FLASH interface's ACR and GPIOA/GPIOB storage), SysTick, IWDG and bxCAN.
 *
 * Written from RM0091 (STM32F0x1/x2/x8 reference manual: FLASH §3, RCC §6, GPIO §8, IWDG §23
 * (§25 is the RTC chapter, §26 I2C), bxCAN §29) and PM0215 (Cortex-M0
 * programming manual, SysTick §4.4).  Pure C: no unicorn, no I/O, no allocation; every
 * model is a caller-owned struct (defined here so that callers allocate it statically) and
 * functions that take the emulated time.
 *
 * Time: emulated nanoseconds since reset (uint64_t) unless said.  Accesses: 32-bit words;
 * the core refuses narrower ones before calling these functions.  A refused access returns
 * emu_access{false, why}; the core turns it into an emulation error naming the address, the
 * PC and `why`.  Where hardware would silently ignore a write that the manual says software
 * must not do (BTR outside initialisation mode, a filter bank while active, PR/RLR without
 * the IWDG key, ...), these models refuse it too, so that a driver bug surfaces as an error
 * naming the rule instead of as a misbehaving image.
 *
 * Stepping time (what the core does):
 *  - RCC: emu_rcc_advance(r, now) before reading clocks; emu_rcc_next_event_ns() is when an
 *    oscillator becomes ready or a pending clock switch happens (UINT64_MAX: none).
 *  - SysTick: emu_systick_advance(s, hclk_cycles since the last call) before each access
 *    and at emu_systick_cycles_to_wrap(); then emu_systick_take_pending().
 *  - IWDG: the part resets at emu_iwdg_expiry_ns() (UINT64_MAX: not started).
 *  - bxCAN: emu_bxcan_advance(c, now, pclk) at emu_bxcan_next_event_ns() and whenever PCLK
 *    changes; read/write also apply whatever fell due, with the last PCLK given.
 */
#ifndef HOST_SIM_EMU_PERIPH_H
#define HOST_SIM_EMU_PERIPH_H

#include <stdbool.h>
#include <stdint.h>

#include "locomata/hal.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Result of a register access: ok, or refused with a reason naming the manual's rule. */
typedef struct {
    bool ok;
    const char *why; /**< NULL when ok; a static string otherwise */
} emu_access;

/* ------------------------------------------------------------------------------------- */
/* Memory map (DS10152 §5 / RM0091 §2.2.2)                                                */
#define EMU_RCC_BASE     0x40021000u /**< RCC, 1 KB */
#define EMU_FLASH_BASE   0x40022000u /**< FLASH interface, 1 KB */
#define EMU_GPIOA_BASE   0x48000000u /**< GPIOA, 1 KB */
#define EMU_GPIOB_BASE   0x48000400u /**< GPIOB, 1 KB */
#define EMU_IWDG_BASE    0x40003000u /**< IWDG, 1 KB */
#define EMU_BXCAN_BASE   0x40006400u /**< bxCAN, 1 KB */
#define EMU_SYSTICK_BASE 0xE000E010u /**< SysTick, 16 bytes */
#define EMU_PERIPH_SPAN  0x400u      /**< size of each APB/AHB peripheral's window */

/* ------------------------------------------------------------------------------------- */
/* RCC + FLASH ACR + GPIOA/B                                                              */

/** The board's HSE crystal (issue 16: 8 MHz). */
#define EMU_RCC_HSE_HZ 8000000u
/** HSI RC oscillator (RM0091 §6.2.2): 8 MHz. */
#define EMU_RCC_HSI_HZ 8000000u
/** HSI48 RC oscillator (RM0091 §6.2.3, F04x): 48 MHz. */
#define EMU_RCC_HSI48_HZ 48000000u
/** Start-up times (DS10152 §6.3.6/§6.3.7 "oscillator characteristics", as datasheet-like
 *  constants): HSE crystal 2 ms (the datasheet's typical t_SU(HSE) for an 8 MHz crystal),
 *  PLL lock 200 us (t_LOCK max), HSI 2 us, HSI14 2 us, HSI48 6 us, LSI 85 us (t_SU(LSI)
 *  max).  HSE in bypass mode (an external clock) is taken as ready after 1 us. */
#define EMU_RCC_HSE_STARTUP_NS   2000000u
#define EMU_RCC_HSEBYP_STARTUP_NS   1000u
#define EMU_RCC_PLL_LOCK_NS       200000u
#define EMU_RCC_HSI_STARTUP_NS      2000u
#define EMU_RCC_HSI14_STARTUP_NS    2000u
#define EMU_RCC_HSI48_STARTUP_NS    6000u
#define EMU_RCC_LSI_STARTUP_NS     85000u
/** RM0091 §6.2.3: "The PLL output frequency must not exceed 48 MHz". */
#define EMU_RCC_PLL_MAX_HZ 48000000u

/** RCC_CSR reset flags (RM0091 §6.4.10), for emu_rcc_system_reset(). */
#define EMU_RCC_CSR_OBLRSTF  (1u << 25)
#define EMU_RCC_CSR_PINRSTF  (1u << 26)
#define EMU_RCC_CSR_PORRSTF  (1u << 27)
#define EMU_RCC_CSR_SFTRSTF  (1u << 28)
#define EMU_RCC_CSR_IWDGRSTF (1u << 29)
#define EMU_RCC_CSR_WWDGRSTF (1u << 30)
#define EMU_RCC_CSR_LPWRRSTF (1u << 31)

/** One GPIO port's registers (RM0091 §8.4), as storage. */
typedef struct {
    uint32_t moder, otyper, ospeedr, pupdr, odr, afrl, afrh;
} emu_gpio;

/** The RCC, FLASH-ACR and GPIO model.  Fields are the model's state; tests and the core use
 *  the register interface and the getters. */
typedef struct emu_rcc {
    uint32_t cr;       /**< RCC_CR as software sees it (ready bits included) */
    uint32_t cfgr;     /**< RCC_CFGR (SWS included; PLLXTPRE mirrors CFGR2.PREDIV[0]) */
    uint32_t cir;      /**< RCC_CIR: interrupt enables only (ready flags not modelled) */
    uint32_t apb2rstr, apb1rstr, ahbenr, apb2enr, apb1enr, bdcr, csr, ahbrstr;
    uint32_t cfgr2, cfgr3, cr2;
    uint32_t flash_acr; /**< FLASH_ACR (LATENCY, PRFTBE, PRFTBS) */
    emu_gpio gpio[2];   /**< GPIOA, GPIOB */
    bool hse_present;   /**< a crystal is fitted (emu_rcc_set_hse_present) */
    bool lsi_forced;    /**< the IWDG forces the LSI on (emu_rcc_force_lsi) */
    /* when each oscillator is (or was) ready; UINT64_MAX: off, or never coming */
    uint64_t hse_ready_ns, hsi_ready_ns, hsi14_ready_ns, hsi48_ready_ns, lsi_ready_ns;
    uint64_t pll_on_ns; /**< when PLLON was set (UINT64_MAX: off); it locks EMU_RCC_PLL_LOCK_NS
                             after that or after its input is ready, whichever is later */
    uint64_t now_ns;    /**< the time of the last advance */
} emu_rcc;

/** Power-on reset: every register at its reset value, CSR = PORRSTF | PINRSTF, HSE present. */
void emu_rcc_reset(emu_rcc *r);
/** System reset (RM0091 §6.1.2): every register at its reset value except RCC_CSR's reset
 *  flags, which are kept and get `flags` (EMU_RCC_CSR_*RSTF) added; hse_present kept. */
void emu_rcc_system_reset(emu_rcc *r, uint32_t flags);
/** Is `addr` one of this model's registers' windows (RCC, FLASH, GPIOA, GPIOB)? */
bool emu_rcc_owns(uint32_t addr);
/** Read/write one word at absolute address `addr` (RCC, FLASH or GPIOA/B window). */
emu_access emu_rcc_read(emu_rcc *r, uint32_t addr, uint32_t *value, uint64_t now_ns);
emu_access emu_rcc_write(emu_rcc *r, uint32_t addr, uint32_t value, uint64_t now_ns);
/** Apply what fell due by `now_ns` (oscillators ready, pending clock switch). */
void emu_rcc_advance(emu_rcc *r, uint64_t now_ns);
/** SYSCLK, HCLK (8 MHz HSI after reset) and PCLK, from SWS and the prescalers. */
uint32_t emu_rcc_sysclk_hz(const emu_rcc *r);
uint32_t emu_rcc_hclk_hz(const emu_rcc *r);
uint32_t emu_rcc_pclk_hz(const emu_rcc *r);
/** RCC_CFGR.SWS (0 HSI, 1 HSE, 2 PLL, 3 HSI48) and PLLSRC (0 HSI/2, 1 HSI/PREDIV,
 *  2 HSE/PREDIV, 3 HSI48/PREDIV). */
unsigned emu_rcc_sysclk_source(const emu_rcc *r);
unsigned emu_rcc_pll_source(const emu_rcc *r);
/** FLASH_ACR.LATENCY (wait states) and PRFTBS (prefetch buffer on). */
unsigned emu_rcc_flash_latency(const emu_rcc *r);
bool emu_rcc_prefetch(const emu_rcc *r);
/** APB1ENR.CANEN (RM0091 §6.4.8) */
bool emu_rcc_can_clocked(const emu_rcc *r);
/** APB1RSTR.CANRST (RM0091 §6.4.5): the bxCAN is held in reset (the core resets its model
 *  while this is true). */
bool emu_rcc_can_in_reset(const emu_rcc *r);
/** PA11/PA12 in alternate function 4 (CAN_RX/CAN_TX, DS10152 Table 14) with IOPAEN, or
 *  PB8/PB9 in AF4 with IOPBEN. */
bool emu_rcc_can_pins(const emu_rcc *r);
/** When the next oscillator becomes ready or a pending switch happens; UINT64_MAX: none. */
uint64_t emu_rcc_next_event_ns(const emu_rcc *r);
/** A board without a crystal: HSERDY never comes (HSE bypass too: no external clock). */
void emu_rcc_set_hse_present(emu_rcc *r, bool present);
/** The IWDG forces the LSI on when started (RM0091 §23.3): the core calls this when the
 *  IWDG model has started; LSIRDY then follows after the LSI start-up time. */
void emu_rcc_force_lsi(emu_rcc *r, uint64_t now_ns);

/* ------------------------------------------------------------------------------------- */
/* SysTick (PM0215 §4.4), 0xE000E010..0xE000E01F                                           */

/** STK_CALIB as chosen for the F042 (see emu_systick.c): NOREF = 0 (the HCLK/8 reference
 *  exists), SKEW = 0, TENMS = 6000 (RM0091: 1 ms at the 6 MHz HCLK/8 reference). */
#define EMU_SYSTICK_CALIB 0x00001770u

typedef struct emu_systick {
    uint32_t csr;      /**< ENABLE, TICKINT, CLKSOURCE, COUNTFLAG */
    uint32_t rvr;      /**< RELOAD, 24 bit */
    uint32_t cvr;      /**< CURRENT, 24 bit */
    uint32_t div8_phase; /**< HCLK cycles into the current HCLK/8 period (CLKSOURCE = 0) */
    bool pending;      /**< a 1 -> 0 count with TICKINT since the last take */
} emu_systick;

void emu_systick_reset(emu_systick *s);
/** Read/write at offset `off` from 0xE000E010 (0x0 CSR, 0x4 RVR, 0x8 CVR, 0xC CALIB). */
emu_access emu_systick_read(emu_systick *s, uint32_t off, uint32_t *v);
emu_access emu_systick_write(emu_systick *s, uint32_t off, uint32_t v);
/** Count `hclk_cycles` HCLK cycles (the time since the last call). */
void emu_systick_advance(emu_systick *s, uint64_t hclk_cycles);
/** HCLK cycles until the counter next counts from 1 to 0 (COUNTFLAG set; the exception
 *  pended if TICKINT); UINT64_MAX when disabled or RVR = 0 with the counter at 0. */
uint64_t emu_systick_cycles_to_wrap(const emu_systick *s);
/** A 1 -> 0 count with TICKINT since the last take (clears it). */
bool emu_systick_take_pending(emu_systick *s);
/** STK_CSR.ENABLE */
bool emu_systick_enabled(const emu_systick *s);

/* ------------------------------------------------------------------------------------- */
/* IWDG (RM0091 §23), 0x40003000                                                          */

/** LSI nominal frequency (RM0091 §23.3; DS10152: 30..50 kHz). */
#define EMU_IWDG_LSI_HZ 40000u
/** PVU/RVU/WVU stay set this many LSI periods after a write (RM0091 §23.4.4: "up to five
 *  RC 40 kHz cycles"; the model takes the worst case). */
#define EMU_IWDG_UPDATE_LSI_CYCLES 5u

typedef struct emu_iwdg {
    bool started;          /**< KR = 0xCCCC seen */
    bool unlocked;         /**< KR = 0x5555 seen since the last other key */
    uint32_t pr, rlr, winr;   /**< the values in effect (VDD domain) */
    uint32_t pr_new, rlr_new, winr_new; /**< written, in effect at *_done_ns */
    uint64_t pr_done_ns, rlr_done_ns, winr_done_ns; /**< UINT64_MAX: no update under way */
    uint32_t count0;       /**< counter value at t0_ns */
    uint64_t t0_ns;        /**< start of the current count (reload or prescaler change) */
    uint64_t reset_ns;     /**< a window violation resets at once: that time; else UINT64_MAX */
    uint32_t lsi_hz;       /**< EMU_IWDG_LSI_HZ unless emu_iwdg_set_lsi_hz */
} emu_iwdg;

void emu_iwdg_reset(emu_iwdg *w);
/** Read/write at offset `off` from 0x40003000 (KR 0x0, PR 0x4, RLR 0x8, SR 0xC, WINR 0x10). */
emu_access emu_iwdg_read(emu_iwdg *w, uint32_t off, uint32_t *v, uint64_t now_ns);
emu_access emu_iwdg_write(emu_iwdg *w, uint32_t off, uint32_t v, uint64_t now_ns);
/** When the watchdog resets the part; UINT64_MAX: not started. */
uint64_t emu_iwdg_expiry_ns(const emu_iwdg *w);
/** The counter's value at `now_ns` (0xFFF when not started). */
uint32_t emu_iwdg_counter(const emu_iwdg *w, uint64_t now_ns);
/** An LSI off its nominal 40 kHz (DS10152: 30..50 kHz); call before starting. */
void emu_iwdg_set_lsi_hz(emu_iwdg *w, uint32_t hz);

/* ------------------------------------------------------------------------------------- */
/* bxCAN (RM0091 §29), 0x40006400, 14 filter banks                                         */

#define EMU_BXCAN_BANKS 14u
#define EMU_BXCAN_FIFO_DEPTH 3u

typedef enum { EMU_TX_OK, EMU_TX_BIT_ERROR, EMU_TX_ACK_ERROR } emu_tx_outcome;

/** Counters the closed loop reports. */
typedef struct {
    uint32_t tx_frames;       /**< transmissions completed with TXOK */
    uint32_t rx_frames;       /**< frames stored in a FIFO (overwriting ones included) */
    uint32_t rx_filtered;     /**< frames the acceptance filters rejected (or FINIT = 1) */
    uint32_t rx_overruns;     /**< frames lost to a full FIFO (FOVR events) */
    uint32_t fifo_max;        /**< most messages pending in a FIFO at once */
    uint32_t bus_off_entries; /**< times TEC went above 255 */
} emu_bxcan_stats;

/** A CAN frame as the bxCAN holds it (RM0091 §29.9.3): identifier words as in CAN_TIxR /
 *  CAN_RIxR (STID[10:0] bits 31:21, EXID[17:0] bits 20:3, IDE bit 2, RTR bit 1). */
typedef struct {
    uint32_t ir;  /**< identifier register (TXRQ bit 0 cleared) */
    uint32_t dtr; /**< DLC[3:0] (TIME and FMI/TGT per register) */
    uint32_t dlr, dhr; /**< data bytes 0..3, 4..7 */
} emu_bxcan_mailbox;

typedef struct {
    emu_bxcan_mailbox m[EMU_BXCAN_FIFO_DEPTH]; /**< m[0] is the output mailbox */
    unsigned fmp;  /**< messages pending 0..3 */
    bool full, fovr;
} emu_bxcan_fifo;

/** Operating modes (RM0091 §29.4, Figure "bxCAN operating modes"). */
typedef enum { EMU_BXCAN_SLEEP, EMU_BXCAN_INIT, EMU_BXCAN_NORMAL } emu_bxcan_mode;

typedef struct emu_bxcan {
    uint32_t mcr, ier, btr;
    uint32_t msr_flags;   /**< ERRI, WKUI, SLAKI (rc_w1) */
    uint32_t tsr_status;  /**< RQCP/TXOK/ALST/TERR and ABRQ bits of the three mailboxes */
    emu_bxcan_mode mode;  /**< the acknowledged mode (INAK/SLAK) */
    bool mode_pending;    /**< MCR requests another mode, not yet acknowledged */
    emu_bxcan_mode mode_target;
    bool mode_sync;       /**< the transition waits for 11 recessive bits (else 1 bit time) */
    uint64_t mode_req_ns; /**< when the pending transition was requested */
    /* transmit mailboxes */
    emu_bxcan_mailbox tx[3];
    bool tx_pending[3];
    uint32_t tx_seq[3];   /**< request order (TXFP = 1) */
    uint32_t tx_seq_next;
    int tx_active;        /**< the mailbox handed to the wire (-1: none) */
    /* receive FIFOs */
    emu_bxcan_fifo fifo[2];
    /* error management (RM0091 §29.7.6) */
    uint32_t tec, rec, lec;
    bool boff, ewgf, epvf;
    bool boff_inrq_cycled;   /**< ABOM = 0: software set and cleared INRQ since bus-off */
    uint64_t monitor_from_ns; /**< bus-off: counting recessive bits since then (normal mode) */
    /* filters (RM0091 §29.7.4) */
    uint32_t fmr, fm1r, fs1r, ffa1r, fa1r;
    uint32_t fr[EMU_BXCAN_BANKS][2];
    uint32_t pclk_hz;     /**< the last PCLK given to emu_bxcan_advance */
    uint64_t now_ns;      /**< the last time seen */
    emu_bxcan_stats stats;
} emu_bxcan;

void emu_bxcan_reset(emu_bxcan *c); /* MCR = 0x00010002 (sleep) etc. */
/** Read/write at offset `off` from 0x40006400. */
emu_access emu_bxcan_read(emu_bxcan *c, uint32_t off, uint32_t *v, uint64_t now_ns);
emu_access emu_bxcan_write(emu_bxcan *c, uint32_t off, uint32_t v, uint64_t now_ns);
/** Apply what fell due by `now_ns` with PCLK `pclk_hz`: mode acknowledgements (init/sleep
 *  1 bit time, leaving init 11 recessive bits), bus-off recovery (128 x 11 recessive bits),
 *  loopback-and-silent transmissions. */
void emu_bxcan_advance(emu_bxcan *c, uint64_t now_ns, uint32_t pclk_hz);
/** When emu_bxcan_advance next has something to do; UINT64_MAX: nothing. */
uint64_t emu_bxcan_next_event_ns(const emu_bxcan *c, uint32_t pclk_hz);
/** The next frame the controller transmits (with TXFP = 1 the pending mailbox requested
 *  first; with TXFP = 0 the lowest identifier, then the lowest mailbox); false when none,
 *  when not in normal mode, in bus-off, in silent mode, while a frame is already on the
 *  wire (taken, not yet done), or when the frame is not an 11-bit data frame (then
 *  emu_bxcan_wire_unsupported() says why).  The caller then reports the outcome. */
bool emu_bxcan_wire_take(emu_bxcan *c, lm_can_frame *f, unsigned *mailbox);
/** Non-NULL when the next frame to transmit is an extended (IDE) or remote (RTR) frame,
 *  which lm_can_frame (and so the simulated bus) cannot carry: an emulation error. */
const char *emu_bxcan_wire_unsupported(const emu_bxcan *c);
/** The outcome of the frame taken from `mailbox` (RM0091 §29.7.6 error counting; NART). */
void emu_bxcan_wire_done(emu_bxcan *c, unsigned mailbox, emu_tx_outcome o, uint64_t now_ns);
/** A frame from another node, as the hardware takes it: acceptance filters (rejected:
 *  counted, gone), FIFO (3 deep, FULL, FOVR with RFLM 0 = the newest overwrites the last,
 *  RFLM 1 = discarded), FMI, REC.  Ignored unless in normal mode (and not bus-off, not
 *  loopback); in sleep mode it sets WKUI (and wakes with AWUM). */
void emu_bxcan_wire_rx(emu_bxcan *c, const lm_can_frame *f, uint64_t now_ns);
/** A frame on the wire that this node received with an error (stuff/form/CRC, LEC code
 *  `lec` 1..6): REC += 1 (ISO 11898-1 rule 1), LEC, ERRI. */
void emu_bxcan_wire_rx_error(emu_bxcan *c, unsigned lec, uint64_t now_ns);
/** Would the frame land in a FIFO that has room now?  False when its FIFO is full; true
 *  when the filters reject it or the controller is not listening. */
bool emu_bxcan_rx_has_room(const emu_bxcan *c, const lm_can_frame *f);
/** Interrupt lines gated by IER: bit 0 TX, 1 RX0, 2 RX1, 3 SCE (RM0091 §29.8). */
#define EMU_BXCAN_IRQ_TX  1u
#define EMU_BXCAN_IRQ_RX0 2u
#define EMU_BXCAN_IRQ_RX1 4u
#define EMU_BXCAN_IRQ_SCE 8u
unsigned emu_bxcan_irq_lines(const emu_bxcan *c);
/** The counters. */
emu_bxcan_stats emu_bxcan_get_stats(const emu_bxcan *c);
/** Messages pending in FIFO `fifo` (0 or 1): RFxR.FMP. */
unsigned emu_bxcan_fifo_level(const emu_bxcan *c, unsigned fifo);
/** The bit time in ns from BTR and `pclk_hz` (RM0091 §29.7.7): (BRP+1) x (3+TS1+TS2) PCLK
 *  periods, rounded up. */
uint64_t emu_bxcan_bit_ns(const emu_bxcan *c, uint32_t pclk_hz);

#ifdef __cplusplus
}
#endif

#endif /* HOST_SIM_EMU_PERIPH_H */

/**
 * @file emu_bxcan.c
 * @brief bxCAN model (RM0091 §29, "Controller area network (bxCAN)"), as the driver sees it.
 *
 * Register map (RM0091 §29.9.5), offsets from 0x40006400; every other offset is refused:
 *   0x000 CAN_MCR  §29.9.2  INRQ 0, SLEEP 1, TXFP 2, RFLM 3, NART 4, AWUM 5, ABOM 6, TTCM 7,
 *                           RESET 15 (rs, reads 0), DBF 16.  Reset 0x00010002.
 *   0x004 CAN_MSR  §29.9.2  INAK 0, SLAK 1, ERRI 2, WKUI 3, SLAKI 4 (ERRI/WKUI/SLAKI rc_w1),
 *                           TXM 8, RXM 9, SAMP 10, RX 11.  Reset 0x00000C02.
 *   0x008 CAN_TSR  §29.9.2  per mailbox x (bit base 8x): RQCPx 0, TXOKx 1, ALSTx 2, TERRx 3
 *                           (rc_w1; writing 1 to RQCPx clears all four), ABRQx 7 (rs);
 *                           CODE 25:24, TME 28:26, LOW 31:29.  Reset 0x1C000000.
 *   0x00C CAN_RF0R §29.9.2  FMP0 1:0, FULL0 3 (rc_w1), FOVR0 4 (rc_w1), RFOM0 5 (rs).
 *   0x010 CAN_RF1R          the same for FIFO 1.  Reset 0.
 *   0x014 CAN_IER  §29.9.2  TMEIE 0, FMPIE0 1, FFIE0 2, FOVIE0 3, FMPIE1 4, FFIE1 5, FOVIE1 6,
 *                           EWGIE 8, EPVIE 9, BOFIE 10, LECIE 11, ERRIE 15, WKUIE 16,
 *                           SLKIE 17.  Reset 0.
 *   0x018 CAN_ESR  §29.9.2  EWGF 0, EPVF 1, BOFF 2 (r), LEC 6:4 (rw), TEC 23:16, REC 31:24.
 *   0x01C CAN_BTR  §29.9.2  BRP 9:0, TS1 19:16, TS2 22:20, SJW 25:24, LBKM 30, SILM 31;
 *                           written only in initialisation mode.  Reset 0x01230000.
 *   0x180 + 0x10 x  CAN_TIxR/TDTxR/TDLxR/TDHxR  §29.9.3  TX mailbox x = 0..2:
 *                           TIxR: TXRQ 0, RTR 1, IDE 2, EXID 20:3, STID 31:21;
 *                           TDTxR: DLC 3:0, TGT 8, TIME 31:16;  TDLxR/TDHxR: data bytes 0..7.
 *                           Write-protected while the mailbox is pending (TMEx = 0).
 *   0x1B0 + 0x10 f  CAN_RIfR/RDTfR/RDLfR/RDHfR  §29.9.3  RX FIFO f output mailbox (read-only):
 *                           RIfR: RTR 1, IDE 2, EXID 20:3, STID 31:21;
 *                           RDTfR: DLC 3:0, FMI 15:8, TIME 31:16.
 *   0x200 CAN_FMR  §29.9.4  FINIT 0; the other bits (CAN2SB of dual-CAN parts) reserved on
 *                           the F0, kept at the reset value 0x2A1C0E01.
 *   0x204 CAN_FM1R, 0x20C CAN_FS1R, 0x214 CAN_FFA1R  §29.9.4  bits 13:0, written only while
 *                           FINIT = 1;  0x21C CAN_FA1R bits 13:0, written any time.
 *   0x240 + 8 i + 4 r  CAN_FiR1/FiR2  §29.9.4  i = 0..13: written only while FINIT = 1 or
 *                           FACTi = 0.  (0x2B0..0x31C, banks 14..27 of dual-CAN parts: the
 *                           F042 has 14 banks, RM0091 §29.7.4: refused.)
 *
 * Modes (RM0091 §29.4, Figure "bxCAN operating modes"):
 *   Sleep -> Init      INRQ . ACK              Init -> Normal   !INRQ . !SLEEP . SYNC
 *   Sleep -> Normal    !INRQ . !SLEEP . SYNC   Init -> Sleep    SLEEP . !INRQ . ACK
 *   Normal -> Init     INRQ . !SLEEP . ACK     Normal -> Sleep  SLEEP . ACK
 * (so INRQ with SLEEP still set leaves sleep for init - the order ST's HAL uses - and SLEEP
 * with INRQ set in normal mode goes to sleep; the section's text asks software to clear
 * SLEEP when it sets INRQ in sleep mode, which the model does not require).
 * ACK: the manual waits for the current bus activity; the model's wire has no activity
 * between frames, and chooses a delay of one bit time (from BTR and PCLK) so that a driver
 * that does not wait for INAK/SLAK fails here as it could on silicon.  SYNC: 11 recessive
 * bits (the bus is idle in the model).  Both are measured from the MCR write that asks.
 *
 * Transmission (§29.7.1): TXRQ makes a mailbox pending; the wire (the core) takes the next
 * one: TXFP = 1 in request order, TXFP = 0 by identifier (arbitration order: lowest
 * identifier, standard before extended with the same base id, data before remote), equal
 * identifiers by lowest mailbox.  Completion: RQCP = 1, TXOK per outcome, TME = 1.  A failed
 * attempt with NART = 0 leaves the mailbox pending (automatic retransmission) and its status
 * bits untouched (they describe the last completed request); with NART = 1, or ABRQ set, it
 * completes with TXOK = 0, TERR = 1.  ABRQ of a pending mailbox not on the wire aborts at
 * once (RQCP = 1, TXOK = 0).
 *
 * Errors (§29.7.6, ISO 11898-1 §12.1.4 fault confinement): a transmit error TEC += 8 (an ACK
 * error while error passive does not count: ISO rule 3 exception 1), a success TEC -= 1; a
 * receive error REC += 1, a success REC -= 1 (from above 127 it is set to 120, within ISO's
 * 119..127).  EWGF: TEC or REC >= 96; EPVF: either > 127; BOFF: TEC > 255 (ESR shows TEC
 * 255 while bus-off: the manual does not say what the 8-bit field reads then).  LEC: a bit
 * error is code 4 ("bit recessive error", the model's choice for EMU_TX_BIT_ERROR), an ACK
 * error 3, a success 0.  ERRI is set when EWGF/EPVF/BOFF rises with EWGIE/EPVIE/BOFIE or LEC
 * gets a non-zero code with LECIE.  Bus-off recovery: 128 x 11 recessive bits monitored in
 * normal mode - from bus-off entry with ABOM = 1, from leaving init mode with ABOM = 0 after
 * software set and cleared INRQ; then TEC = REC = 0.
 *
 * Reception (§29.7.4, §29.7.5): acceptance filters (priority: 32-bit before 16-bit, list
 * before mask, then the lower filter number - compared in bank order), FMI numbered per FIFO
 * over the banks assigned to it, in bank order, 1/2/2/4 filters for 32-bit mask/32-bit
 * list/16-bit mask/16-bit list, active or not (the manual's Figure "Example of filter
 * numbering" is reproduced in tests/emu/test_emu_bxcan.c).  While FINIT = 1 reception is deactivated
 * (§29.7.4).  FIFO 3 deep: FULL when the third message is stored; a fourth: FOVR, and with
 * RFLM = 0 it overwrites the last message, with RFLM = 1 it is discarded.
 *
 * Test modes (§29.5): LBKM: own frames are received (through the filters) and ACK errors are
 * ignored; CANRX is disregarded (other nodes' frames are not received); the frames still go
 * on the wire.  SILM: nothing is sent (a request stays pending: "it cannot start a
 * transmission"); frames are received.  LBKM + SILM: own frames complete internally (at once)
 * and are received; nothing reaches the wire.
 *
 * Not modelled: the CAN timer and time stamps (TIME fields read 0; TTCM and TGT are storage),
 * DBF (debug freeze: storage), arbitration loss (ALST is never set: the simulated wire has
 * no contention), bit-level timing of frames (the wire is instantaneous: MSR.RXM is always 0,
 * TXM is 1 only between emu_bxcan_wire_take and wire_done, SAMP and RX read 1, the idle
 * recessive level), CANRX/CANTX pins, the wake-up frame's content (lost, as the manual
 * says), bus activity other than frames (error frames, overload frames: the ISO rules for
 * them are summarised by the two outcomes and emu_bxcan_wire_rx_error).
 */
#include "emu_periph.h"

/* CAN_MCR */
#define MCR_INRQ  (1u << 0)
#define MCR_SLEEP (1u << 1)
#define MCR_TXFP  (1u << 2)
#define MCR_RFLM  (1u << 3)
#define MCR_NART  (1u << 4)
#define MCR_AWUM  (1u << 5)
#define MCR_ABOM  (1u << 6)
#define MCR_TTCM  (1u << 7)
#define MCR_RESET (1u << 15)
#define MCR_DBF   (1u << 16)
#define MCR_RW    (MCR_INRQ | MCR_SLEEP | MCR_TXFP | MCR_RFLM | MCR_NART | MCR_AWUM | MCR_ABOM | \
                   MCR_TTCM | MCR_DBF)
/* CAN_MSR */
#define MSR_INAK  (1u << 0)
#define MSR_SLAK  (1u << 1)
#define MSR_ERRI  (1u << 2)
#define MSR_WKUI  (1u << 3)
#define MSR_SLAKI (1u << 4)
#define MSR_TXM   (1u << 8)
#define MSR_SAMP  (1u << 10)
#define MSR_RX    (1u << 11)
/* CAN_TSR, mailbox x at bit 8x */
#define TSR_RQCP 1u
#define TSR_TXOK 2u
#define TSR_ALST 4u
#define TSR_TERR 8u
#define TSR_ABRQ 0x80u
/* CAN_RFxR */
#define RFR_FULL (1u << 3)
#define RFR_FOVR (1u << 4)
#define RFR_RFOM (1u << 5)
/* CAN_IER */
#define IER_TMEIE  (1u << 0)
#define IER_FMPIE0 (1u << 1)
#define IER_FFIE0  (1u << 2)
#define IER_FOVIE0 (1u << 3)
#define IER_EWGIE  (1u << 8)
#define IER_EPVIE  (1u << 9)
#define IER_BOFIE  (1u << 10)
#define IER_LECIE  (1u << 11)
#define IER_ERRIE  (1u << 15)
#define IER_WKUIE  (1u << 16)
#define IER_SLKIE  (1u << 17)
#define IER_RW     0x00038F7Fu
/* CAN_BTR */
#define BTR_RW   0xC37F03FFu
#define BTR_LBKM (1u << 30)
#define BTR_SILM (1u << 31)
/* CAN_TIxR / RIxR */
#define IR_TXRQ 1u
#define IR_RTR  2u
#define IR_IDE  4u
#define FMR_FINIT 1u
#define FMR_RESET 0x2A1C0E01u
#define BANK_MASK 0x3FFFu

/* ISO 11898-1 fault confinement limits (RM0091 §29.7.6) */
#define ERR_WARNING 96u
#define ERR_PASSIVE 127u /* error passive above this */
#define ERR_BUSOFF  255u /* bus-off above this */
/* bus-off recovery: 128 occurrences of 11 consecutive recessive bits */
#define RECOVERY_BITS (128u * 11u)
#define SYNC_BITS 11u
#define ACK_BITS  1u

/* ESR.LEC codes (RM0091 §29.9.2) */
#define LEC_ACK 3u
#define LEC_BIT_RECESSIVE 4u

static emu_access ok(void) { return (emu_access){true, 0}; }
static emu_access refuse(const char *why) { return (emu_access){false, why}; }

/* ---------------------------------------------------------------------------------- */
/* time                                                                                */

static uint64_t bits_ns(const emu_bxcan *c, uint64_t bits, uint32_t pclk_hz)
{
    uint64_t brp = (c->btr & 0x3FFu) + 1u;
    uint64_t ts1 = (c->btr >> 16) & 0xFu;
    uint64_t ts2 = (c->btr >> 20) & 0x7u;
    uint64_t cycles = bits * brp * (3u + ts1 + ts2);
    if (pclk_hz == 0)
        pclk_hz = 1;
    return (cycles * 1000000000u + pclk_hz - 1u) / pclk_hz;
}

uint64_t emu_bxcan_bit_ns(const emu_bxcan *c, uint32_t pclk_hz)
{
    return bits_ns(c, 1, pclk_hz);
}

/* ---------------------------------------------------------------------------------- */
/* error state                                                                         */

static void set_lec(emu_bxcan *c, uint32_t code)
{
    c->lec = code & 7u;
    if (code != 0 && (c->ier & IER_LECIE))
        c->msr_flags |= MSR_ERRI;
}

/* Recompute EWGF/EPVF/BOFF from the counters; ERRI on a flag that rises with its enable. */
static void update_error_state(emu_bxcan *c, uint64_t now)
{
    bool ewgf = c->tec >= ERR_WARNING || c->rec >= ERR_WARNING;
    bool epvf = c->tec > ERR_PASSIVE || c->rec > ERR_PASSIVE;
    bool boff = c->boff || c->tec > ERR_BUSOFF;
    if (ewgf && !c->ewgf && (c->ier & IER_EWGIE))
        c->msr_flags |= MSR_ERRI;
    if (epvf && !c->epvf && (c->ier & IER_EPVIE))
        c->msr_flags |= MSR_ERRI;
    if (boff && !c->boff) {
        if (c->ier & IER_BOFIE)
            c->msr_flags |= MSR_ERRI;
        c->stats.bus_off_entries++;
        c->boff_inrq_cycled = false;
        c->monitor_from_ns = now;
    }
    c->ewgf = ewgf;
    c->epvf = epvf;
    c->boff = boff;
}

static void recover_from_bus_off(emu_bxcan *c)
{
    c->boff = false;
    c->boff_inrq_cycled = false;
    c->tec = 0;
    c->rec = 0;
    c->ewgf = c->epvf = false;
}

static void rx_success_counts(emu_bxcan *c, uint64_t now)
{
    if (c->rec > ERR_PASSIVE)
        c->rec = 120u;
    else if (c->rec > 0)
        c->rec--;
    c->lec = 0;
    update_error_state(c, now);
}

/* ---------------------------------------------------------------------------------- */
/* modes                                                                               */

static bool target_mode(const emu_bxcan *c, emu_bxcan_mode *t, bool *sync)
{
    bool inrq = (c->mcr & MCR_INRQ) != 0;
    bool sleep = (c->mcr & MCR_SLEEP) != 0;
    switch (c->mode) {
    case EMU_BXCAN_SLEEP:
        if (inrq) {
            *t = EMU_BXCAN_INIT;
            *sync = false;
            return true;
        }
        if (!sleep) {
            *t = EMU_BXCAN_NORMAL;
            *sync = true;
            return true;
        }
        return false;
    case EMU_BXCAN_INIT:
        if (!inrq) {
            *t = sleep ? EMU_BXCAN_SLEEP : EMU_BXCAN_NORMAL;
            *sync = !sleep;
            return true;
        }
        return false;
    case EMU_BXCAN_NORMAL:
        if (sleep || inrq) { /* SLEEP . ACK, or INRQ . !SLEEP . ACK */
            *t = sleep ? EMU_BXCAN_SLEEP : EMU_BXCAN_INIT;
            *sync = false;
            return true;
        }
        return false;
    }
    return false;
}

/* After an MCR change: (re)start, keep or cancel the pending transition. */
static void request_mode(emu_bxcan *c, uint64_t now)
{
    emu_bxcan_mode t = c->mode;
    bool sync = false;
    if (!target_mode(c, &t, &sync)) {
        c->mode_pending = false;
        return;
    }
    if (c->mode_pending && c->mode_target == t && c->mode_sync == sync)
        return; /* the same request, still under way */
    c->mode_pending = true;
    c->mode_target = t;
    c->mode_sync = sync;
    c->mode_req_ns = now;
}

static uint64_t mode_due(const emu_bxcan *c, uint32_t pclk_hz)
{
    return c->mode_req_ns + bits_ns(c, c->mode_sync ? SYNC_BITS : ACK_BITS, pclk_hz);
}

static void enter_mode(emu_bxcan *c, emu_bxcan_mode m, uint64_t at)
{
    c->mode = m;
    c->mode_pending = false;
    switch (m) {
    case EMU_BXCAN_INIT:
        if (c->boff)
            c->boff_inrq_cycled = true; /* ABOM = 0 recovery: INRQ set ... */
        break;
    case EMU_BXCAN_SLEEP:
        c->msr_flags |= MSR_SLAKI; /* §29.9.2: set when the bxCAN has entered sleep mode */
        break;
    case EMU_BXCAN_NORMAL:
        c->monitor_from_ns = at; /* monitoring CANRX again (also bus-off recovery's count) */
        break;
    }
    /* a transition can enable the next one (e.g. INRQ cleared while entering init) */
    request_mode(c, at);
}

/* ---------------------------------------------------------------------------------- */
/* transmit                                                                            */

static uint32_t arbitration_key(const emu_bxcan_mailbox *m)
{
    uint32_t stid = m->ir >> 21;
    if (m->ir & IR_IDE) /* STID, SRR = 1, IDE = 1, EXID, RTR */
        return (stid << 21) | (1u << 20) | (1u << 19) | (((m->ir >> 3) & 0x3FFFFu) << 1) |
               ((m->ir >> 1) & 1u);
    return (stid << 21) | (((m->ir >> 1) & 1u) << 20); /* STID, RTR, IDE = 0 */
}

/* does pending mailbox a go before pending mailbox b? */
static bool tx_before(const emu_bxcan *c, unsigned a, unsigned b)
{
    if (c->mcr & MCR_TXFP)
        return c->tx_seq[a] < c->tx_seq[b];
    uint32_t ka = arbitration_key(&c->tx[a]), kb = arbitration_key(&c->tx[b]);
    return ka < kb || (ka == kb && a < b);
}

/* the next pending mailbox to transmit (-1: none) */
static int tx_next(const emu_bxcan *c)
{
    int best = -1;
    for (unsigned i = 0; i < 3; i++)
        if (c->tx_pending[i] && (best < 0 || tx_before(c, i, (unsigned)best)))
            best = (int)i;
    return best;
}

/* the pending mailbox with the lowest priority (-1: none) */
static int tx_last(const emu_bxcan *c)
{
    int worst = -1;
    for (unsigned i = 0; i < 3; i++)
        if (c->tx_pending[i] && (worst < 0 || tx_before(c, (unsigned)worst, i)))
            worst = (int)i;
    return worst;
}

static void tx_complete(emu_bxcan *c, unsigned mb, bool txok)
{
    uint32_t sh = 8u * mb;
    c->tx_pending[mb] = false;
    c->tsr_status &= ~((TSR_RQCP | TSR_TXOK | TSR_ALST | TSR_TERR | TSR_ABRQ) << sh);
    c->tsr_status |= (TSR_RQCP | (txok ? TSR_TXOK : TSR_TERR)) << sh;
}

static void rx_store(emu_bxcan *c, const emu_bxcan_mailbox *m, uint64_t now);

static void tx_success(emu_bxcan *c, unsigned mb, uint64_t now)
{
    if (c->tec > 0)
        c->tec--;
    c->lec = 0;
    update_error_state(c, now);
    c->stats.tx_frames++;
    emu_bxcan_mailbox own = c->tx[mb];
    tx_complete(c, mb, true);
    if (c->btr & BTR_LBKM)
        rx_store(c, &own, now);
}

/* ---------------------------------------------------------------------------------- */
/* receive                                                                             */

static unsigned bank_filters(const emu_bxcan *c, unsigned b)
{
    bool s32 = (c->fs1r >> b) & 1u;
    bool list = (c->fm1r >> b) & 1u;
    return s32 ? (list ? 2u : 1u) : (list ? 4u : 2u);
}

/* Find the filter that takes the identifier word `ir`: true with its FIFO and FMI. */
static bool filter_match(const emu_bxcan *c, uint32_t ir, unsigned *fifo, unsigned *fmi)
{
    uint32_t id32 = ir & ~1u;
    /* 16-bit form (§29.7.4 Figure "Filter bank scale configuration"): STID[10:0] 15:5,
     * RTR 4, IDE 3, EXID[17:15] 2:0 */
    uint32_t id16 = ((ir >> 21) << 5) | (((ir >> 1) & 1u) << 4) | (((ir >> 2) & 1u) << 3) |
                    ((ir >> 18) & 7u);
    unsigned best_rank = 99, best_fifo = 0, best_fmi = 0;
    unsigned number[2] = {0, 0}; /* per-FIFO filter numbers so far */
    for (unsigned b = 0; b < EMU_BXCAN_BANKS; b++) {
        unsigned f = (c->ffa1r >> b) & 1u;
        unsigned first = number[f];
        number[f] += bank_filters(c, b);
        if (!((c->fa1r >> b) & 1u))
            continue;
        bool s32 = (c->fs1r >> b) & 1u;
        bool list = (c->fm1r >> b) & 1u;
        uint32_t r1 = c->fr[b][0], r2 = c->fr[b][1];
        int hit = -1;
        if (s32 && !list) {
            if (((id32 ^ r1) & r2 & ~1u) == 0)
                hit = 0;
        } else if (s32) {
            if (id32 == (r1 & ~1u))
                hit = 0;
            else if (id32 == (r2 & ~1u))
                hit = 1;
        } else if (!list) {
            if (((id16 ^ r1) & (r1 >> 16) & 0xFFFFu) == 0)
                hit = 0;
            else if (((id16 ^ r2) & (r2 >> 16) & 0xFFFFu) == 0)
                hit = 1;
        } else {
            uint32_t v[4] = {r1 & 0xFFFFu, r1 >> 16, r2 & 0xFFFFu, r2 >> 16};
            for (int k = 0; k < 4 && hit < 0; k++)
                if (v[k] == id16)
                    hit = k;
        }
        if (hit < 0)
            continue;
        unsigned rank = (s32 ? 0u : 2u) + (list ? 0u : 1u);
        if (rank < best_rank) { /* equal rank: the earlier bank (lower number) stays */
            best_rank = rank;
            best_fifo = f;
            best_fmi = first + (unsigned)hit;
        }
    }
    if (best_rank == 99)
        return false;
    *fifo = best_fifo;
    *fmi = best_fmi;
    return true;
}

static void rx_store(emu_bxcan *c, const emu_bxcan_mailbox *m, uint64_t now)
{
    (void)now;
    unsigned f = 0, fmi = 0;
    if ((c->fmr & FMR_FINIT) || !filter_match(c, m->ir, &f, &fmi)) {
        c->stats.rx_filtered++;
        return;
    }
    emu_bxcan_fifo *q = &c->fifo[f];
    emu_bxcan_mailbox in;
    in.ir = m->ir & ~IR_TXRQ;
    in.dtr = (m->dtr & 0xFu) | (fmi << 8);
    in.dlr = m->dlr;
    in.dhr = m->dhr;
    if (q->fmp < EMU_BXCAN_FIFO_DEPTH) {
        q->m[q->fmp++] = in;
        if (q->fmp == EMU_BXCAN_FIFO_DEPTH)
            q->full = true;
        c->stats.rx_frames++;
        if (q->fmp > c->stats.fifo_max)
            c->stats.fifo_max = q->fmp;
        return;
    }
    q->fovr = true;
    c->stats.rx_overruns++;
    if (!(c->mcr & MCR_RFLM)) {
        q->m[EMU_BXCAN_FIFO_DEPTH - 1] = in; /* the newest overwrites the last */
        c->stats.rx_frames++;
    }
}

static void frame_to_mailbox(const lm_can_frame *f, emu_bxcan_mailbox *m)
{
    unsigned dlc = f->dlc > 8u ? 8u : f->dlc;
    uint8_t d[8] = {0};
    for (unsigned i = 0; i < dlc; i++)
        d[i] = f->data[i];
    m->ir = (uint32_t)(f->id & 0x7FFu) << 21;
    m->dtr = dlc;
    m->dlr = (uint32_t)d[0] | (uint32_t)d[1] << 8 | (uint32_t)d[2] << 16 | (uint32_t)d[3] << 24;
    m->dhr = (uint32_t)d[4] | (uint32_t)d[5] << 8 | (uint32_t)d[6] << 16 | (uint32_t)d[7] << 24;
}

static bool listening(const emu_bxcan *c)
{
    return c->mode == EMU_BXCAN_NORMAL && !c->boff && !(c->btr & BTR_LBKM);
}

/* ---------------------------------------------------------------------------------- */
/* time steps                                                                          */

static bool internal_tx_mode(const emu_bxcan *c)
{
    return (c->btr & (BTR_LBKM | BTR_SILM)) == (BTR_LBKM | BTR_SILM);
}

static bool can_transmit(const emu_bxcan *c)
{
    return c->mode == EMU_BXCAN_NORMAL && !c->boff &&
           !(c->mode_pending && c->mode_target != EMU_BXCAN_NORMAL);
}

static void apply(emu_bxcan *c, uint64_t now, uint32_t pclk_hz)
{
    for (int guard = 0; guard < 8; guard++) {
        bool changed = false;
        if (c->mode_pending) {
            uint64_t due = mode_due(c, pclk_hz);
            if (now >= due) {
                enter_mode(c, c->mode_target, due);
                changed = true;
            }
        }
        if (c->mode == EMU_BXCAN_NORMAL && c->boff &&
            ((c->mcr & MCR_ABOM) || c->boff_inrq_cycled) &&
            now >= c->monitor_from_ns + bits_ns(c, RECOVERY_BITS, pclk_hz)) {
            recover_from_bus_off(c);
            changed = true;
        }
        if (!changed)
            break;
    }
    /* loopback + silent: transmissions complete internally */
    if (internal_tx_mode(c) && c->tx_active < 0) {
        while (can_transmit(c)) {
            int mb = tx_next(c);
            if (mb < 0)
                break;
            tx_success(c, (unsigned)mb, now);
        }
    }
    if (now > c->now_ns)
        c->now_ns = now;
}

void emu_bxcan_advance(emu_bxcan *c, uint64_t now_ns, uint32_t pclk_hz)
{
    c->pclk_hz = pclk_hz;
    apply(c, now_ns, pclk_hz);
}

uint64_t emu_bxcan_next_event_ns(const emu_bxcan *c, uint32_t pclk_hz)
{
    uint64_t t = UINT64_MAX;
    if (c->mode_pending)
        t = mode_due(c, pclk_hz);
    if (c->mode == EMU_BXCAN_NORMAL && c->boff && ((c->mcr & MCR_ABOM) || c->boff_inrq_cycled)) {
        uint64_t r = c->monitor_from_ns + bits_ns(c, RECOVERY_BITS, pclk_hz);
        if (r < t)
            t = r;
    }
    if (internal_tx_mode(c) && can_transmit(c) && tx_next(c) >= 0 && c->now_ns < t)
        t = c->now_ns;
    return t;
}

/* ---------------------------------------------------------------------------------- */
/* reset                                                                               */

/* Everything but the filter block (MCR.RESET, RM0091 §29.9.2: "forced master reset"). */
static void master_reset(emu_bxcan *c)
{
    c->mcr = 0x00010002u;
    c->ier = 0;
    c->btr = 0x01230000u;
    c->msr_flags = 0;
    c->tsr_status = 0;
    c->mode = EMU_BXCAN_SLEEP;
    c->mode_pending = false;
    c->mode_target = EMU_BXCAN_SLEEP;
    c->mode_sync = false;
    c->mode_req_ns = 0;
    for (unsigned i = 0; i < 3; i++) {
        c->tx[i] = (emu_bxcan_mailbox){0, 0, 0, 0};
        c->tx_pending[i] = false;
        c->tx_seq[i] = 0;
    }
    c->tx_seq_next = 0;
    c->tx_active = -1;
    for (unsigned f = 0; f < 2; f++) {
        c->fifo[f].fmp = 0;
        c->fifo[f].full = c->fifo[f].fovr = false;
        for (unsigned i = 0; i < EMU_BXCAN_FIFO_DEPTH; i++)
            c->fifo[f].m[i] = (emu_bxcan_mailbox){0, 0, 0, 0};
    }
    c->tec = c->rec = c->lec = 0;
    c->boff = c->ewgf = c->epvf = false;
    c->boff_inrq_cycled = false;
    c->monitor_from_ns = 0;
}

void emu_bxcan_reset(emu_bxcan *c)
{
    master_reset(c);
    c->fmr = FMR_RESET;
    c->fm1r = c->fs1r = c->ffa1r = c->fa1r = 0;
    for (unsigned b = 0; b < EMU_BXCAN_BANKS; b++)
        c->fr[b][0] = c->fr[b][1] = 0; /* undefined at reset (RM0091): 0 here */
    c->pclk_hz = 8000000u; /* HSI after reset until the core says otherwise */
    c->now_ns = 0;
    c->stats = (emu_bxcan_stats){0, 0, 0, 0, 0, 0};
}

/* ---------------------------------------------------------------------------------- */
/* registers                                                                           */

static uint32_t read_tsr(const emu_bxcan *c)
{
    uint32_t v = c->tsr_status;
    unsigned pending = 0;
    int first_free = -1;
    for (unsigned i = 0; i < 3; i++) {
        if (c->tx_pending[i])
            pending++;
        else {
            v |= 1u << (26 + i); /* TMEx */
            if (first_free < 0)
                first_free = (int)i;
        }
    }
    /* CODE (§29.9.2): the next free mailbox; all pending: the lowest-priority one */
    int code = first_free >= 0 ? first_free : tx_last(c);
    v |= (uint32_t)code << 24;
    if (pending > 1)
        v |= 1u << (29 + (unsigned)tx_last(c)); /* LOWx */
    return v;
}

static uint32_t read_esr(const emu_bxcan *c)
{
    uint32_t tec = c->tec > 255u ? 255u : c->tec;
    uint32_t rec = c->rec > 255u ? 255u : c->rec;
    return (rec << 24) | (tec << 16) | (c->lec << 4) | (c->boff ? 4u : 0u) |
           (c->epvf ? 2u : 0u) | (c->ewgf ? 1u : 0u);
}

static uint32_t read_rfr(const emu_bxcan *c, unsigned f)
{
    const emu_bxcan_fifo *q = &c->fifo[f];
    return q->fmp | (q->full ? RFR_FULL : 0u) | (q->fovr ? RFR_FOVR : 0u);
}

static const char *const RESERVED = "bxCAN: reserved offset (RM0091 §29.9.5 register map)";
static const char *const NO_BANK =
    "bxCAN: filter banks 14..27 do not exist on the STM32F042 (RM0091 §29.7.4: 14 banks)";

/* word `w` (0x0 IR, 0x4 DTR, 0x8 DLR, 0xC DHR) of a mailbox: TIxR..TDHxR or RIxR..RDHxR
 * (RM0091 §29.9.3) */
static uint32_t mailbox_word(const emu_bxcan_mailbox *m, unsigned w)
{
    switch (w) {
    case 0x0u:
        return m->ir;
    case 0x4u:
        return m->dtr;
    case 0x8u:
        return m->dlr;
    default:
        return m->dhr;
    }
}

emu_access emu_bxcan_read(emu_bxcan *c, uint32_t off, uint32_t *v, uint64_t now_ns)
{
    apply(c, now_ns, c->pclk_hz);
    if (off & 3u)
        return refuse("bxCAN: unaligned register offset (RM0091 §29.9: word registers)");
    switch (off) {
    case 0x000:
        *v = c->mcr;
        return ok();
    case 0x004:
        *v = c->msr_flags | MSR_SAMP | MSR_RX | (c->mode == EMU_BXCAN_INIT ? MSR_INAK : 0u) |
             (c->mode == EMU_BXCAN_SLEEP ? MSR_SLAK : 0u) | (c->tx_active >= 0 ? MSR_TXM : 0u);
        return ok();
    case 0x008:
        *v = read_tsr(c);
        return ok();
    case 0x00C:
    case 0x010:
        *v = read_rfr(c, (off - 0x00Cu) / 4u);
        return ok();
    case 0x014:
        *v = c->ier;
        return ok();
    case 0x018:
        *v = read_esr(c);
        return ok();
    case 0x01C:
        *v = c->btr;
        return ok();
    case 0x200:
        *v = c->fmr;
        return ok();
    case 0x204:
        *v = c->fm1r;
        return ok();
    case 0x20C:
        *v = c->fs1r;
        return ok();
    case 0x214:
        *v = c->ffa1r;
        return ok();
    case 0x21C:
        *v = c->fa1r;
        return ok();
    default:
        break;
    }
    if (off >= 0x180u && off < 0x1B0u) {
        unsigned mb = (off - 0x180u) / 16u;
        *v = mailbox_word(&c->tx[mb], (off - 0x180u) % 16u);
        if ((off - 0x180u) % 16u == 0u && c->tx_pending[mb]) {
            *v |= IR_TXRQ;
        }
        return ok();
    }
    if (off >= 0x1B0u && off < 0x1D0u) {
        *v = mailbox_word(&c->fifo[(off - 0x1B0u) / 16u].m[0], (off - 0x1B0u) % 16u);
        return ok();
    }
    if (off >= 0x240u && off < 0x240u + 8u * EMU_BXCAN_BANKS) {
        *v = c->fr[(off - 0x240u) / 8u][((off - 0x240u) / 4u) & 1u];
        return ok();
    }
    if (off >= 0x240u + 8u * EMU_BXCAN_BANKS && off <= 0x31Cu)
        return refuse(NO_BANK);
    return refuse(RESERVED);
}

static void write_tsr(emu_bxcan *c, uint32_t v)
{
    for (unsigned mb = 0; mb < 3; mb++) {
        uint32_t sh = 8u * mb;
        uint32_t w = (v >> sh) & 0xFFu;
        if (w & TSR_RQCP) /* §29.9.2: clearing RQCP clears TXOK, ALST and TERR */
            c->tsr_status &= ~((TSR_RQCP | TSR_TXOK | TSR_ALST | TSR_TERR) << sh);
        c->tsr_status &= ~((w & (TSR_TXOK | TSR_ALST | TSR_TERR)) << sh);
        if ((w & TSR_ABRQ) && c->tx_pending[mb]) {
            if ((int)mb == c->tx_active)
                c->tsr_status |= TSR_ABRQ << sh; /* on the wire: decided at its end */
            else {
                c->tx_pending[mb] = false;
                c->tsr_status &= ~((TSR_TXOK | TSR_ABRQ) << sh);
                c->tsr_status |= TSR_RQCP << sh;
            }
        }
    }
}

static void write_rfr(emu_bxcan *c, unsigned f, uint32_t v)
{
    emu_bxcan_fifo *q = &c->fifo[f];
    if (v & RFR_FULL)
        q->full = false;
    if (v & RFR_FOVR)
        q->fovr = false;
    if ((v & RFR_RFOM) && q->fmp > 0) { /* release the output mailbox */
        for (unsigned i = 1; i < q->fmp; i++)
            q->m[i - 1] = q->m[i];
        q->fmp--;
    }
}

emu_access emu_bxcan_write(emu_bxcan *c, uint32_t off, uint32_t v, uint64_t now_ns)
{
    apply(c, now_ns, c->pclk_hz);
    if (off & 3u)
        return refuse("bxCAN: unaligned register offset (RM0091 §29.9: word registers)");
    switch (off) {
    case 0x000: {
        if (v & MCR_RESET) {
            master_reset(c);
            return ok();
        }
        c->mcr = v & MCR_RW; /* TXFP applies to what is pending too: tx_before reads it */
        request_mode(c, now_ns);
        apply(c, now_ns, c->pclk_hz);
        return ok();
    }
    case 0x004:
        c->msr_flags &= ~(v & (MSR_ERRI | MSR_WKUI | MSR_SLAKI));
        return ok();
    case 0x008:
        write_tsr(c, v);
        return ok();
    case 0x00C:
    case 0x010:
        write_rfr(c, (off - 0x00Cu) / 4u, v);
        return ok();
    case 0x014:
        c->ier = v & IER_RW;
        return ok();
    case 0x018:
        c->lec = (v >> 4) & 7u; /* only LEC is writable (§29.9.2) */
        return ok();
    case 0x01C:
        if (c->mode != EMU_BXCAN_INIT)
            return refuse("CAN_BTR written outside initialisation mode (RM0091 §29.9.2: "
                          "accessible only while INAK = 1)");
        c->btr = v & BTR_RW;
        return ok();
    case 0x200:
        c->fmr = (FMR_RESET & ~FMR_FINIT) | (v & FMR_FINIT);
        return ok();
    case 0x204:
    case 0x20C:
    case 0x214:
        if (!(c->fmr & FMR_FINIT))
            return refuse("CAN_FM1R/FS1R/FFA1R written with FINIT = 0 (RM0091 §29.9.4: "
                          "only in filter initialisation mode)");
        if (off == 0x204)
            c->fm1r = v & BANK_MASK;
        else if (off == 0x20C)
            c->fs1r = v & BANK_MASK;
        else
            c->ffa1r = v & BANK_MASK;
        return ok();
    case 0x21C:
        c->fa1r = v & BANK_MASK;
        return ok();
    default:
        break;
    }
    if (off >= 0x180u && off < 0x1B0u) {
        unsigned mb = (off - 0x180u) / 16u;
        emu_bxcan_mailbox *m = &c->tx[mb];
        if (c->tx_pending[mb])
            return refuse("bxCAN TX mailbox written while pending (RM0091 §29.9.3: "
                          "write-protected while TMEx = 0)");
        switch ((off - 0x180u) % 16u) {
        case 0x0:
            m->ir = v & ~IR_TXRQ;
            if (v & IR_TXRQ) {
                uint32_t sh = 8u * mb;
                c->tx_pending[mb] = true;
                c->tx_seq[mb] = c->tx_seq_next++;
                /* §29.9.2: RQCP (and with it TXOK/ALST/TERR) cleared on a request */
                c->tsr_status &= ~((TSR_RQCP | TSR_TXOK | TSR_ALST | TSR_TERR | TSR_ABRQ) << sh);
                apply(c, now_ns, c->pclk_hz);
            }
            break;
        case 0x4:
            m->dtr = v & 0x10Fu; /* DLC, TGT; TIME not modelled */
            break;
        case 0x8:
            m->dlr = v;
            break;
        default:
            m->dhr = v;
            break;
        }
        return ok();
    }
    if (off >= 0x1B0u && off < 0x1D0u)
        return refuse("bxCAN RX FIFO mailbox registers are read-only (RM0091 §29.9.3)");
    if (off >= 0x240u && off < 0x240u + 8u * EMU_BXCAN_BANKS) {
        unsigned b = (off - 0x240u) / 8u;
        if (!(c->fmr & FMR_FINIT) && ((c->fa1r >> b) & 1u))
            return refuse("CAN_FiRx written while the bank is active and FINIT = 0 "
                          "(RM0091 §29.9.4: deactivate it or set FINIT first)");
        c->fr[b][((off - 0x240u) / 4u) & 1u] = v;
        return ok();
    }
    if (off >= 0x240u + 8u * EMU_BXCAN_BANKS && off <= 0x31Cu)
        return refuse(NO_BANK);
    return refuse(RESERVED);
}

/* ---------------------------------------------------------------------------------- */
/* the wire                                                                            */

static bool wire_next(const emu_bxcan *c, int *mb)
{
    if (!can_transmit(c) || (c->btr & BTR_SILM) || c->tx_active >= 0)
        return false;
    *mb = tx_next(c);
    return *mb >= 0;
}

const char *emu_bxcan_wire_unsupported(const emu_bxcan *c)
{
    int mb;
    if (!wire_next(c, &mb))
        return 0;
    if (c->tx[mb].ir & IR_IDE)
        return "bxCAN: the firmware transmits an extended (29-bit) frame; the simulated bus "
               "carries 11-bit data frames only";
    if (c->tx[mb].ir & IR_RTR)
        return "bxCAN: the firmware transmits a remote frame; the simulated bus carries data "
               "frames only";
    return 0;
}

bool emu_bxcan_wire_take(emu_bxcan *c, lm_can_frame *f, unsigned *mailbox)
{
    int mb;
    if (!wire_next(c, &mb) || emu_bxcan_wire_unsupported(c))
        return false;
    const emu_bxcan_mailbox *m = &c->tx[mb];
    uint32_t dlc = m->dtr & 0xFu;
    f->id = (uint16_t)(m->ir >> 21);
    f->dlc = (uint8_t)(dlc > 8u ? 8u : dlc); /* DLC 9..15 carry 8 bytes (ISO 11898-1) */
    for (unsigned i = 0; i < 4; i++) {
        f->data[i] = (uint8_t)(m->dlr >> (8u * i));
        f->data[4 + i] = (uint8_t)(m->dhr >> (8u * i));
    }
    *mailbox = (unsigned)mb;
    c->tx_active = mb;
    return true;
}

void emu_bxcan_wire_done(emu_bxcan *c, unsigned mailbox, emu_tx_outcome o, uint64_t now_ns)
{
    if (c->tx_active < 0 || (unsigned)c->tx_active != mailbox)
        return;
    c->tx_active = -1;
    if (now_ns > c->now_ns)
        c->now_ns = now_ns;
    if (o == EMU_TX_ACK_ERROR && (c->btr & BTR_LBKM))
        o = EMU_TX_OK; /* §29.5.2: loop back mode ignores acknowledge errors */
    uint32_t sh = 8u * mailbox;
    switch (o) {
    case EMU_TX_OK:
        tx_success(c, mailbox, now_ns);
        break;
    case EMU_TX_BIT_ERROR:
    case EMU_TX_ACK_ERROR: {
        bool passive = c->tec > ERR_PASSIVE;
        if (!(o == EMU_TX_ACK_ERROR && passive))
            c->tec += 8u; /* ISO 11898-1 rule 3 (and its exception 1 for ACK errors) */
        set_lec(c, o == EMU_TX_ACK_ERROR ? LEC_ACK : LEC_BIT_RECESSIVE);
        update_error_state(c, now_ns);
        if ((c->mcr & MCR_NART) || (c->tsr_status & (TSR_ABRQ << sh)))
            tx_complete(c, mailbox, false);
        break;
    }
    }
    apply(c, now_ns, c->pclk_hz);
}

void emu_bxcan_wire_rx(emu_bxcan *c, const lm_can_frame *f, uint64_t now_ns)
{
    apply(c, now_ns, c->pclk_hz);
    if (c->mode == EMU_BXCAN_SLEEP) {
        /* §29.4.3: bus activity in sleep mode: WKUI; with AWUM the hardware clears SLEEP.
         * The frame itself is lost (the bxCAN must first synchronise). */
        c->msr_flags |= MSR_WKUI;
        if (c->mcr & MCR_AWUM) {
            c->mcr &= ~MCR_SLEEP;
            request_mode(c, now_ns);
        }
        return;
    }
    if (!listening(c))
        return;
    rx_success_counts(c, now_ns);
    emu_bxcan_mailbox m;
    frame_to_mailbox(f, &m);
    rx_store(c, &m, now_ns);
}

void emu_bxcan_wire_rx_error(emu_bxcan *c, unsigned lec, uint64_t now_ns)
{
    apply(c, now_ns, c->pclk_hz);
    if (!listening(c))
        return;
    if (c->rec < 255u)
        c->rec++;
    set_lec(c, lec >= 1u && lec <= 6u ? lec : 6u);
    update_error_state(c, now_ns);
}

bool emu_bxcan_rx_has_room(const emu_bxcan *c, const lm_can_frame *f)
{
    if (!listening(c) || (c->fmr & FMR_FINIT))
        return true;
    emu_bxcan_mailbox m;
    frame_to_mailbox(f, &m);
    unsigned fifo = 0, fmi = 0;
    if (!filter_match(c, m.ir, &fifo, &fmi))
        return true;
    return c->fifo[fifo].fmp < EMU_BXCAN_FIFO_DEPTH;
}

unsigned emu_bxcan_irq_lines(const emu_bxcan *c)
{
    unsigned lines = 0;
    uint32_t rqcp = c->tsr_status & (TSR_RQCP | TSR_RQCP << 8 | TSR_RQCP << 16);
    if ((c->ier & IER_TMEIE) && rqcp)
        lines |= EMU_BXCAN_IRQ_TX;
    for (unsigned f = 0; f < 2; f++) {
        const emu_bxcan_fifo *q = &c->fifo[f];
        uint32_t sh = 3u * f; /* FMPIE1/FFIE1/FOVIE1 are FIFO 0's bits shifted by 3 */
        if (((c->ier & (IER_FMPIE0 << sh)) && q->fmp > 0) ||
            ((c->ier & (IER_FFIE0 << sh)) && q->full) ||
            ((c->ier & (IER_FOVIE0 << sh)) && q->fovr))
            lines |= f == 0 ? EMU_BXCAN_IRQ_RX0 : EMU_BXCAN_IRQ_RX1;
    }
    if (((c->ier & IER_ERRIE) && (c->msr_flags & MSR_ERRI)) ||
        ((c->ier & IER_WKUIE) && (c->msr_flags & MSR_WKUI)) ||
        ((c->ier & IER_SLKIE) && (c->msr_flags & MSR_SLAKI)))
        lines |= EMU_BXCAN_IRQ_SCE;
    return lines;
}

emu_bxcan_stats emu_bxcan_get_stats(const emu_bxcan *c)
{
    return c->stats;
}

unsigned emu_bxcan_fifo_level(const emu_bxcan *c, unsigned fifo)
{
    return fifo < 2u ? c->fifo[fifo].fmp : 0u;
}

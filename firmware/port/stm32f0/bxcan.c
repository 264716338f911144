/* The bxCAN driver (RM0091 §29) and the HAL's two CAN functions bound to it.
 *
 * Transmit: lm_hal_can_send turns the frame into its four mailbox words outside any critical
 * section, then, with interrupts masked, appends them to a 16-entry software queue and moves
 * queued frames into free mailboxes (TSR.CODE names the free one) while there are any.  The
 * mailbox-empty interrupt (TMEIE: RQCPx set) counts the completions, clears RQCPx and moves
 * more.  MCR.TXFP = 1: the three mailboxes leave in request order (RM0091 §29.7.1 "Transmit
 * priority"), and the queue is FIFO, so frames reach the wire in the order the node sent
 * them, as on the host build's bus.
 * Receive: FIFO 0 only (every filter bank assigns to it); FMPIE0 raises the interrupt while
 * a frame is pending; the ISR copies each into a 32-entry ring (single producer: the ISR
 * writes `rx_head`; single consumer: lm_hal_can_receive writes `rx_tail`; no critical section
 * is needed) and releases the output mailbox (RFOM).
 * Errors: ERRIE with EWGIE, EPVIE, BOFIE, LECIE; the ISR counts rising edges of EWGF, EPVF and
 * BOFF and each last error code, in lm_stm32f0_can.
 *
 * Bus-off policy: MCR.ABOM = 1 (automatic recovery after 128 occurrences of 11 recessive
 * bits, ISO 11898-1 fault confinement; RM0091 §29.7.6).  While ESR.BOFF is set
 * lm_hal_can_send returns false, so the controller node raises LM_FAULT_BUS_TX by its own
 * path and goes SAFE; the legs, hearing no ACT_CMD, hold by their own timeout.  At bus-off
 * entry the driver aborts the pending mailboxes and empties the queue: frames written before
 * the fault are stale by the time the bus is back.  Automatic recovery lets the node report
 * its SAFE state and fault (CTRL_STATUS, FAULT, HEARTBEAT) when the bus returns, and lets the
 * operator clear it with CLEAR_FAULT without a reset; a node that stayed off would be mute
 * until power-cycled.  A persistently broken node cannot flood the bus: each recovery costs
 * it 128 x 11 recessive bits (2.8 ms at 500 kbit/s) and 32 failed frames take it off again.
 *
 * Critical sections: only lm_hal_can_send masks interrupts (PRIMASK), around the queue
 * append and at most three mailbox loads: the longest path is measured in the disassembly
 * (docs/porting.md "Interrupts and critical sections"). */
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "bxcan_config.h"
#include "stm32f0_port.h"
#include "stm32f042.h"

#define TXQ_LEN 16u  /* software transmit queue, frames (a power of two) */
#define RXQ_LEN 32u  /* software receive ring, frames (a power of two) */
#define WAIT_CAN_LOOPS 50000u /* >= 6 ms at 48 MHz: entering init waits for the bus to be
                                 idle (a frame is <= 270 us at 500 kbit/s), leaving it for
                                 11 recessive bits (22 us) */

_Static_assert((TXQ_LEN & (TXQ_LEN - 1u)) == 0u && (RXQ_LEN & (RXQ_LEN - 1u)) == 0u,
               "ring sizes are powers of two");

struct lm_hal_port {
    uint32_t unused;  /* one bxCAN: the port carries nothing */
};

/* a frame in mailbox form: CAN_TIxR (without TXRQ), CAN_TDTxR, CAN_TDLxR, CAN_TDHxR */
typedef struct {
    uint32_t tir, tdtr, tdlr, tdhr;
} mailbox_words;

static lm_hal_port can_port;
static bool can_running;
__attribute__((used, externally_visible)) volatile lm_stm32f0_can_status lm_stm32f0_can;

static mailbox_words txq[TXQ_LEN];
static volatile uint8_t txq_head, txq_count;  /* touched only with interrupts masked or in the ISR */
static lm_can_frame rxq[RXQ_LEN];
static volatile uint8_t rx_head, rx_tail;     /* head: ISR only; tail: lm_hal_can_receive only */
static uint32_t esr_seen;                     /* ISR only */

lm_hal_port *lm_stm32f0_can_port(void)
{
    return &can_port;
}

/* RM0091 §9.3 "GPIO functional description", DS10152 "Alternate functions" table: PA11 = CAN_RX, PA12 = CAN_TX in AF4 (the reset speed,
 * low, is ample for 500 kbit/s edges), a pull-up on RX (recessive when no transceiver drives
 * it).  Read-modify-write: PA13/PA14 are SWD. */
void lm_stm32f0_gpio_can_pins(void)
{
    RCC_AHBENR |= RCC_AHBENR_IOPAEN;
    GPIOA_AFRH = (GPIOA_AFRH & ~((0xFu << 12) | (0xFu << 16))) |
                 (GPIO_AF4_CAN << 12) | (GPIO_AF4_CAN << 16);  /* AFRH: pin 11 bits 15:12, 12 bits 19:16 */
    GPIOA_PUPDR = (GPIOA_PUPDR & ~(3u << 22)) | (GPIO_PULL_UP << 22);
    GPIOA_MODER = (GPIOA_MODER & ~((3u << 22) | (3u << 24))) |
                  (GPIO_MODE_AF << 22) | (GPIO_MODE_AF << 24);
}

static bool wait_msr(uint32_t mask, uint32_t value)
{
    for (uint32_t i = 0u; i < WAIT_CAN_LOOPS; i++) {
        if ((CAN_MSR & mask) == value) {
            return true;
        }
    }
    return false;
}

/* RM0091 §29.4.1 "Initialization mode", §29.7.4 filters, §29.7.7 bit timing. */
bool lm_stm32f0_can_init(uint32_t pclk_hz, uint8_t legs)
{
    const lm_bxcan_timing_req req = {
        .pclk_hz = pclk_hz,
        .bitrate = 500000u,          /* LM_CAN_BITRATE */
        .sample_permille = 875u,     /* CiA 301's recommended sample point */
        .sample_tol_permille = 25u,
        .sjw_tq = 1u,
    };
    lm_bxcan_timing t;
    lm_bxcan_timing_err te = lm_bxcan_bit_timing(&req, &t);
    if (te != LM_BXCAN_TIMING_OK) {
        lm_stm32f0_halt(LM_STM32F0_HALT_BIT_TIMING, (uint32_t)te);
    }
    lm_bxcan_filters f;
    if (!lm_bxcan_filters_for_legs(legs, &f)) {
        lm_stm32f0_halt(LM_STM32F0_HALT_CONFIG, 0u);
    }
    RCC_APB1ENR |= RCC_APB1ENR_CANEN;
    /* leave sleep (the reset state) and request init mode: wait INAK = 1, SLAK = 0 */
    CAN_MCR = (CAN_MCR & ~CAN_MCR_SLEEP) | CAN_MCR_INRQ;
    if (!wait_msr(CAN_MSR_INAK | CAN_MSR_SLAK, CAN_MSR_INAK)) {
        lm_stm32f0_record_wait_timeout(LM_STM32F0_WAIT_CAN_INIT);
    }
    /* TXFP = 1, ABOM = 1; NART = 0 (retransmit until success or bus-off), RFLM = 0, AWUM = 0,
     * TTCM = 0; DBF keeps its reset value (1: frozen while a debugger halts the core) */
    CAN_MCR = (CAN_MCR & ~(CAN_MCR_NART | CAN_MCR_RFLM | CAN_MCR_AWUM | CAN_MCR_TTCM)) |
              CAN_MCR_TXFP | CAN_MCR_ABOM;
    CAN_BTR = t.btr;
    lm_stm32f0_status.btr = t.btr;
    /* filters: FINIT, deactivate, mode/scale/FIFO, banks, activate, leave FINIT */
    CAN_FMR |= CAN_FMR_FINIT;
    CAN_FA1R = 0u;
    CAN_FM1R = f.fm1r;
    CAN_FS1R = f.fs1r;
    CAN_FFA1R = f.ffa1r;
    for (unsigned b = 0u; b < f.banks; b++) {
        CAN_FR1(b) = f.fr1[b];
        CAN_FR2(b) = f.fr2[b];
    }
    CAN_FA1R = f.fa1r;
    CAN_FMR &= ~CAN_FMR_FINIT;
    CAN_IER = CAN_IER_TMEIE | CAN_IER_FMPIE0 | CAN_IER_EWGIE | CAN_IER_EPVIE | CAN_IER_BOFIE |
              CAN_IER_LECIE | CAN_IER_ERRIE;
    /* leave init mode: the bxCAN synchronises on 11 recessive bits, then INAK = 0 */
    CAN_MCR &= ~CAN_MCR_INRQ;
    if (!wait_msr(CAN_MSR_INAK, 0u)) {
        lm_stm32f0_record_wait_timeout(LM_STM32F0_WAIT_CAN_RUN);
    }
    lm_stm32f0_can.tx_queue_len = TXQ_LEN;
    lm_stm32f0_can.rx_ring_len = RXQ_LEN;
    can_running = true;
    NVIC_ICPR = 1u << IRQ_CEC_CAN;
    NVIC_ISER = 1u << IRQ_CEC_CAN;
    return true;
}

/* Moves queued frames into free mailboxes; interrupts masked or in the ISR. */
static void txq_drain(void)
{
    while (txq_count != 0u) {
        const uint32_t tsr = CAN_TSR;
        if ((tsr & CAN_TSR_TME_ALL) == 0u) {
            return;
        }
        const uint32_t m = (tsr >> CAN_TSR_CODE_SHIFT) & 3u;
        const mailbox_words *w = &txq[txq_head];
        CAN_TDTR(m) = w->tdtr;
        CAN_TDLR(m) = w->tdlr;
        CAN_TDHR(m) = w->tdhr;
        CAN_TIR(m) = w->tir | CAN_TIR_TXRQ;
        txq_head = (uint8_t)((txq_head + 1u) & (TXQ_LEN - 1u));
        txq_count = (uint8_t)(txq_count - 1u);
    }
}

bool lm_hal_can_send(lm_hal_port *port, const lm_can_frame *frame)
{
    if (port != &can_port || frame == NULL || frame->id > LM_CAN_ID_MAX ||
        frame->dlc > LM_CAN_DLC_MAX || !can_running) {
        lm_stm32f0_can.tx_refused_bad++;
        return false;
    }
    if ((CAN_ESR & CAN_ESR_BOFF) != 0u) {
        lm_stm32f0_can.tx_refused_busoff++;
        return false;
    }
    /* all eight data bytes go to the mailbox; the bxCAN sends the first dlc of them (bytes at
     * index >= dlc are unspecified in lm_can_frame, hal.h) */
    const uint8_t *b = frame->data;
    const mailbox_words w = {
        .tir = (uint32_t)frame->id << CAN_TIR_STID_SHIFT,
        .tdtr = frame->dlc,
        .tdlr = (uint32_t)b[0] | ((uint32_t)b[1] << 8) | ((uint32_t)b[2] << 16) |
                ((uint32_t)b[3] << 24),
        .tdhr = (uint32_t)b[4] | ((uint32_t)b[5] << 8) | ((uint32_t)b[6] << 16) |
                ((uint32_t)b[7] << 24),
    };
    bool ok = false;
    lm_stm32f0_irq_off();
    const uint8_t count = txq_count;
    if (count < TXQ_LEN) {
        txq[(txq_head + count) & (TXQ_LEN - 1u)] = w;
        txq_count = (uint8_t)(count + 1u);
        txq_drain();
        ok = true;
    }
    lm_stm32f0_irq_on();
    if (ok) {
        lm_stm32f0_can.tx_queued++;
    } else {
        lm_stm32f0_can.tx_refused_full++;
    }
    return ok;
}

bool lm_hal_can_receive(lm_hal_port *port, lm_can_frame *frame)
{
    if (port != &can_port || frame == NULL) {
        return false;
    }
    const uint8_t tail = rx_tail;
    if (tail == rx_head) {
        return false;
    }
    lm_stm32f0_barrier();  /* read the entry only after seeing the ISR's head */
    *frame = rxq[tail];
    lm_stm32f0_barrier();  /* ... and release it only after the copy */
    rx_tail = (uint8_t)((tail + 1u) & (RXQ_LEN - 1u));
    return true;
}

static void rx_fifo0(void)
{
    uint32_t rf;
    while (((rf = CAN_RF0R) & CAN_RFR_FMP_MASK) != 0u) {
        lm_stm32f0_can.fifo_full += (rf & CAN_RFR_FULL) >> 3;
        lm_stm32f0_can.fifo_overrun += (rf & CAN_RFR_FOVR) >> 4;
        const uint32_t rir = CAN_RI0R;
        const uint32_t rdtr = CAN_RDT0R;
        const uint32_t rdl = CAN_RDL0R;
        const uint32_t rdh = CAN_RDH0R;
        /* release the output mailbox; clear FULL/FOVR (write 1) if they were set */
        CAN_RF0R = CAN_RFR_RFOM | (rf & (CAN_RFR_FULL | CAN_RFR_FOVR));
        if ((rir & (CAN_RIR_IDE | CAN_RIR_RTR)) != 0u) {
            lm_stm32f0_can.rx_dropped_other++;
            continue;
        }
        const uint8_t head = rx_head;
        const uint8_t next = (uint8_t)((head + 1u) & (RXQ_LEN - 1u));
        if (next == rx_tail) {
            lm_stm32f0_can.rx_ring_full++;
            continue;
        }
        lm_can_frame *f = &rxq[head];
        uint32_t dlc = rdtr & CAN_RDTR_DLC_MASK;
        f->id = (uint16_t)(rir >> CAN_RIR_STID_SHIFT);
        f->dlc = (uint8_t)(dlc > LM_CAN_DLC_MAX ? LM_CAN_DLC_MAX : dlc);
        for (unsigned i = 0u; i < 4u; i++) {
            f->data[i] = (uint8_t)(rdl >> (8u * i));
            f->data[4u + i] = (uint8_t)(rdh >> (8u * i));
        }
        lm_stm32f0_barrier();  /* the entry is written before the head moves */
        rx_head = next;
        lm_stm32f0_can.rx_frames++;
    }
}

static void tx_done(void)
{
    const uint32_t tsr = CAN_TSR;
    const uint32_t done = tsr & CAN_TSR_RQCP_ALL;
    if (done == 0u) {
        return;
    }
    for (unsigned m = 0u; m < 3u; m++) {
        const uint32_t rqcp = (done >> (8u * m)) & 1u;
        const uint32_t txok = (tsr >> (8u * m + 1u)) & 1u;
        lm_stm32f0_can.tx_ok += txok & rqcp;
        lm_stm32f0_can.tx_failed += rqcp & ~txok;
    }
    CAN_TSR = done;  /* write 1 to RQCPx: clears RQCPx, TXOKx, ALSTx, TERRx */
}

/* Runs at every interrupt, not only on ERRI: the flags fall silently (recovery, TEC/REC
 * decreasing), and a later rise must be seen as one. */
static void errors(void)
{
    const uint32_t esr = CAN_ESR;
    const uint32_t rising = esr & ~esr_seen;
    lm_stm32f0_can.ewg_entries += rising & CAN_ESR_EWGF;
    lm_stm32f0_can.epv_entries += (rising & CAN_ESR_EPVF) >> 1;
    if ((rising & CAN_ESR_BOFF) != 0u) {
        lm_stm32f0_can.boff_entries++;
        /* stale frames: abort the mailboxes, drop the queue (see the bus-off policy) */
        const uint32_t pending = ~CAN_TSR & CAN_TSR_TME_ALL;
        uint32_t aborts = 0u;
        for (unsigned m = 0u; m < 3u; m++) {
            if ((pending & CAN_TSR_TME(m)) != 0u) {
                aborts |= CAN_TSR_ABRQ(m);
                lm_stm32f0_can.tx_aborted++;
            }
        }
        if (aborts != 0u) {
            CAN_TSR = aborts;
        }
        lm_stm32f0_can.tx_aborted += txq_count;
        txq_count = 0u;
    }
    esr_seen = esr & (CAN_ESR_EWGF | CAN_ESR_EPVF | CAN_ESR_BOFF);
    const uint32_t lec = esr & CAN_ESR_LEC_MASK;
    if (lec != 0u && lec != CAN_ESR_LEC_MASK) {
        lm_stm32f0_can.lec_events++;
        lm_stm32f0_can.lec_last = lec >> CAN_ESR_LEC_SHIFT;
        CAN_ESR = CAN_ESR_LEC_MASK;  /* LEC = 7 (set by software): the next code is new */
    }
    if ((CAN_MSR & CAN_MSR_ERRI) != 0u) {
        lm_stm32f0_can.esr = esr;
        CAN_MSR = CAN_MSR_ERRI;  /* write 1 to clear */
    }
}

/* IRQ 30 (CEC_CAN): every bxCAN interrupt line of the F042 (RM0091 §29.8). */
void lm_stm32f0_can_irq(void)
{
    lm_stm32f0_can.irqs++;
    rx_fifo0();
    errors();
    tx_done();
    if ((CAN_ESR & CAN_ESR_BOFF) == 0u) {
        txq_drain();
    }
}

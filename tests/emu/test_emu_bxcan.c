/* Tests of host_sim's bxCAN model (host_sim/src/emu_bxcan.c) against RM0091 §29, through
 * hand-written register sequences as a driver writes them: reset values, the initialisation
 * handshake from reset, leaving init mode (11 recessive bits), sleep and wake-up, the BTR
 * and filter write rules, the four filter scale/mode combinations with FMI numbering worked
 * out by hand, filter priority, transmission order for TXFP = 1 and TXFP = 0, TSR
 * (TME/CODE/LOW/RQCP/TXOK/TERR/ABRQ), the FIFO (1..3, FULL, FOVR with both RFLM, RFOM), the
 * interrupt lines, error counting to warning/passive/bus-off and recovery with and without
 * ABOM (timed), loopback and silent modes, refused accesses.  Every expected register value
 * is written out in the test from the manual's bit positions. */
#include <string.h>

#include "emu_periph.h"
#include "unity.h"

/* PCLK 48 MHz (issue 16's clock); 500 kbit/s: BRP = 5 (6 tq of 125 ns), TS1 = 12 (13 tq),
 * TS2 = 1 (2 tq), SJW = 0 (1 tq): 16 tq = 2000 ns per bit. */
#define PCLK 48000000u
#define BTR_500K 0x001C0005u
#define BIT_NS 2000u
/* BTR's reset value 0x01230000: BRP 0, TS1 3, TS2 2: 8 tq of 1 PCLK cycle = 166.67 ns, so one
 * bit (the model's ACK delay) rounds up to 167 ns. */
#define RESET_BIT_NS 167u

/* register offsets (RM0091 §29.9.5) */
#define MCR 0x000u
#define MSR 0x004u
#define TSR 0x008u
#define RF0R 0x00Cu
#define RF1R 0x010u
#define IER 0x014u
#define ESR 0x018u
#define BTR 0x01Cu
#define TIR(x) (0x180u + 0x10u * (x))
#define TDTR(x) (0x184u + 0x10u * (x))
#define TDLR(x) (0x188u + 0x10u * (x))
#define TDHR(x) (0x18Cu + 0x10u * (x))
#define RIR(f) (0x1B0u + 0x10u * (f))
#define RDTR(f) (0x1B4u + 0x10u * (f))
#define RDLR(f) (0x1B8u + 0x10u * (f))
#define RDHR(f) (0x1BCu + 0x10u * (f))
#define FMR 0x200u
#define FM1R 0x204u
#define FS1R 0x20Cu
#define FFA1R 0x214u
#define FA1R 0x21Cu
#define FR1(b) (0x240u + 8u * (b))
#define FR2(b) (0x244u + 8u * (b))

/* MCR bits */
#define INRQ 0x1u
#define SLEEP 0x2u
#define TXFP 0x4u
#define RFLM 0x8u
#define NART 0x10u
#define AWUM 0x20u
#define ABOM 0x40u
#define DBF 0x10000u

static emu_bxcan can;
static uint64_t now;

static uint32_t rd(uint32_t off)
{
    uint32_t v = 0xDEADBEEFu;
    emu_access a = emu_bxcan_read(&can, off, &v, now);
    TEST_ASSERT_TRUE_MESSAGE(a.ok, a.why);
    return v;
}

static void wr(uint32_t off, uint32_t v)
{
    emu_access a = emu_bxcan_write(&can, off, v, now);
    TEST_ASSERT_TRUE_MESSAGE(a.ok, a.why);
}

static void wr_refused(uint32_t off, uint32_t v)
{
    emu_access a = emu_bxcan_write(&can, off, v, now);
    TEST_ASSERT_FALSE(a.ok);
    TEST_ASSERT_NOT_NULL(a.why);
}

static void at(uint64_t t)
{
    now = t;
    emu_bxcan_advance(&can, now, PCLK);
}

/* sleep -> init (the HAL's order: INRQ, wait INAK, clear SLEEP), BTR 500k */
static void to_init(void)
{
    wr(MCR, rd(MCR) | INRQ);
    at(now + RESET_BIT_NS);
    TEST_ASSERT_EQUAL_HEX32(0x00000C01u, rd(MSR));
    wr(MCR, rd(MCR) & ~SLEEP);
    wr(BTR, BTR_500K);
}

/* init -> normal: clear INRQ, 11 bits */
static void to_normal(uint32_t mcr_options)
{
    wr(MCR, DBF | mcr_options);
    at(now + 11u * BIT_NS);
    TEST_ASSERT_EQUAL_HEX32(0x00000C00u, rd(MSR) & 0xFFFFFFE3u);
}

/* filter bank 0: 16-bit list, FIFO 0, the controller node's ids for leg 1 (issue 16) */
static void filters_list16(void)
{
    wr(FMR, 0x2A1C0E01u);
    wr(FM1R, 0x1u);
    wr(FS1R, 0x0u);
    wr(FFA1R, 0x0u);
    wr(FR1(0), ((0x081u << 5) << 16) | (0x010u << 5));
    wr(FR2(0), ((0x701u << 5) << 16) | (0x181u << 5));
    wr(FA1R, 0x1u);
    wr(FMR, 0x2A1C0E00u);
}

static lm_can_frame frame(uint16_t id, uint8_t dlc, uint8_t first)
{
    lm_can_frame f;
    memset(&f, 0, sizeof f);
    f.id = id;
    f.dlc = dlc;
    for (unsigned i = 0; i < dlc; i++)
        f.data[i] = (uint8_t)(first + i);
    return f;
}

/* queue a standard data frame in mailbox mb: id, 2 bytes {id & 0xFF, mb} */
static void request(unsigned mb, uint16_t id)
{
    wr(TDTR(mb), 2u);
    wr(TDLR(mb), (uint32_t)(id & 0xFFu) | ((uint32_t)mb << 8));
    wr(TDHR(mb), 0u);
    wr(TIR(mb), ((uint32_t)id << 21) | 1u);
}

/* take the next frame off the wire and report the outcome; returns the mailbox */
static unsigned send_one(emu_tx_outcome o, uint16_t expect_id)
{
    lm_can_frame f;
    unsigned mb = 99;
    TEST_ASSERT_TRUE(emu_bxcan_wire_take(&can, &f, &mb));
    TEST_ASSERT_EQUAL_HEX16(expect_id, f.id);
    emu_bxcan_wire_done(&can, mb, o, now);
    return mb;
}

void setUp(void)
{
    emu_bxcan_reset(&can);
    now = 0;
    emu_bxcan_advance(&can, 0, PCLK);
}

void tearDown(void) {}

/* ---------------------------------------------------------------------------------- */

static void test_reset_values_are_the_manuals(void)
{
    TEST_ASSERT_EQUAL_HEX32(0x00010002u, rd(MCR)); /* DBF, SLEEP */
    TEST_ASSERT_EQUAL_HEX32(0x00000C02u, rd(MSR)); /* RX, SAMP, SLAK */
    TEST_ASSERT_EQUAL_HEX32(0x1C000000u, rd(TSR)); /* TME2..0 */
    TEST_ASSERT_EQUAL_HEX32(0u, rd(RF0R));
    TEST_ASSERT_EQUAL_HEX32(0u, rd(RF1R));
    TEST_ASSERT_EQUAL_HEX32(0u, rd(IER));
    TEST_ASSERT_EQUAL_HEX32(0u, rd(ESR));
    TEST_ASSERT_EQUAL_HEX32(0x01230000u, rd(BTR));
    TEST_ASSERT_EQUAL_HEX32(0x2A1C0E01u, rd(FMR));
    TEST_ASSERT_EQUAL_HEX32(0u, rd(FM1R));
    TEST_ASSERT_EQUAL_HEX32(0u, rd(FS1R));
    TEST_ASSERT_EQUAL_HEX32(0u, rd(FFA1R));
    TEST_ASSERT_EQUAL_HEX32(0u, rd(FA1R));
    TEST_ASSERT_EQUAL_UINT(0u, emu_bxcan_irq_lines(&can));
    TEST_ASSERT_EQUAL_UINT64(UINT64_MAX, emu_bxcan_next_event_ns(&can, PCLK));
}

static void test_init_handshake_from_reset_sleep_inrq_inak(void)
{
    /* sleep after reset; INRQ with SLEEP still set: Sleep -> Init is INRQ . ACK */
    wr(MCR, 0x00010003u);
    TEST_ASSERT_EQUAL_UINT64(RESET_BIT_NS, emu_bxcan_next_event_ns(&can, PCLK));
    at(RESET_BIT_NS - 1u);
    TEST_ASSERT_EQUAL_HEX32(0x00000C02u, rd(MSR)); /* not yet: still SLAK */
    at(RESET_BIT_NS);
    TEST_ASSERT_EQUAL_HEX32(0x00000C01u, rd(MSR)); /* INAK = 1, SLAK = 0, no SLAKI */
    wr(MCR, 0x00010001u);                          /* clear SLEEP: stays in init */
    at(10000u);
    TEST_ASSERT_EQUAL_HEX32(0x00000C01u, rd(MSR));
    TEST_ASSERT_EQUAL_UINT64(UINT64_MAX, emu_bxcan_next_event_ns(&can, PCLK));
}

static void test_leaving_init_takes_11_recessive_bits_at_the_programmed_rate(void)
{
    to_init();
    now = 100000u;
    wr(MCR, DBF | TXFP); /* INRQ = 0, SLEEP = 0 */
    TEST_ASSERT_EQUAL_UINT64(100000u + 11u * BIT_NS, emu_bxcan_next_event_ns(&can, PCLK));
    at(100000u + 11u * BIT_NS - 1u);
    TEST_ASSERT_EQUAL_HEX32(0x00000C01u, rd(MSR));
    at(100000u + 11u * BIT_NS);
    TEST_ASSERT_EQUAL_HEX32(0x00000C00u, rd(MSR)); /* normal: INAK = SLAK = 0 */
    TEST_ASSERT_EQUAL_HEX32(0x00010004u, rd(MCR));
    /* back to init: Normal -> Init is INRQ . !SLEEP . ACK, one 2 us bit */
    wr(MCR, DBF | TXFP | INRQ);
    at(now + BIT_NS - 1u);
    TEST_ASSERT_EQUAL_HEX32(0x00000C00u, rd(MSR));
    at(now + 1u);
    TEST_ASSERT_EQUAL_HEX32(0x00000C01u, rd(MSR));
}

static void test_sleep_from_normal_sets_slak_slaki_and_the_sce_line(void)
{
    to_init();
    to_normal(0);
    wr(IER, 0x00020000u); /* SLKIE */
    wr(MCR, DBF | SLEEP);
    at(now + BIT_NS);
    TEST_ASSERT_EQUAL_HEX32(0x00000C12u, rd(MSR)); /* SLAKI | SLAK */
    TEST_ASSERT_EQUAL_UINT(EMU_BXCAN_IRQ_SCE, emu_bxcan_irq_lines(&can));
    wr(MSR, 0x10u); /* SLAKI rc_w1 */
    TEST_ASSERT_EQUAL_HEX32(0x00000C02u, rd(MSR));
    TEST_ASSERT_EQUAL_UINT(0u, emu_bxcan_irq_lines(&can));
}

static void test_bus_activity_in_sleep_sets_wkui_and_awum_wakes_after_11_bits(void)
{
    to_init();
    to_normal(AWUM);
    filters_list16();
    wr(IER, 0x00010002u); /* WKUIE, FMPIE0 */
    wr(MCR, DBF | AWUM | SLEEP);
    at(now + BIT_NS);
    TEST_ASSERT_EQUAL_HEX32(0x00000C12u, rd(MSR));
    wr(MSR, 0x10u);
    lm_can_frame f = frame(0x010, 1, 0xA0);
    emu_bxcan_wire_rx(&can, &f, now);
    TEST_ASSERT_EQUAL_HEX32(0x00000C0Au, rd(MSR)); /* WKUI | SLAK */
    TEST_ASSERT_EQUAL_HEX32(0x00010020u, rd(MCR)); /* SLEEP cleared by hardware (AWUM) */
    TEST_ASSERT_EQUAL_HEX32(0u, rd(RF0R));         /* the waking frame is lost */
    TEST_ASSERT_EQUAL_UINT(EMU_BXCAN_IRQ_SCE, emu_bxcan_irq_lines(&can));
    at(now + 11u * BIT_NS);
    TEST_ASSERT_EQUAL_HEX32(0x00000C08u, rd(MSR)); /* normal, WKUI still to clear */
    emu_bxcan_wire_rx(&can, &f, now);
    TEST_ASSERT_EQUAL_HEX32(1u, rd(RF0R));
}

static void test_sleep_with_inrq_set_in_normal_mode_goes_to_sleep(void)
{
    to_init();
    to_normal(0);
    wr(MCR, DBF | INRQ | SLEEP); /* Normal -> Sleep: SLEEP . ACK */
    at(now + BIT_NS);
    TEST_ASSERT_EQUAL_HEX32(0x00000C12u, rd(MSR));
    /* and from sleep INRQ (SLEEP still set) is Sleep -> Init */
    TEST_ASSERT_EQUAL_UINT64(now + BIT_NS, emu_bxcan_next_event_ns(&can, PCLK));
    at(now + BIT_NS);
    TEST_ASSERT_EQUAL_HEX32(0x00000C11u, rd(MSR)); /* INAK, SLAKI still to clear */
}

static void test_init_to_sleep_and_sleep_to_normal_by_software(void)
{
    to_init();
    /* Init -> Sleep: SLEEP . !INRQ . ACK (one bit) */
    wr(MCR, DBF | SLEEP);
    at(now + BIT_NS - 1u);
    TEST_ASSERT_EQUAL_HEX32(0x00000C01u, rd(MSR));
    at(now + 1u);
    TEST_ASSERT_EQUAL_HEX32(0x00000C12u, rd(MSR)); /* SLAK, SLAKI */
    wr(MSR, 0x10u);
    /* Sleep -> Normal: !INRQ . !SLEEP . SYNC (11 bits) */
    wr(MCR, DBF);
    TEST_ASSERT_EQUAL_UINT64(now + 11u * BIT_NS, emu_bxcan_next_event_ns(&can, PCLK));
    at(now + 11u * BIT_NS - 1u);
    TEST_ASSERT_EQUAL_HEX32(0x00000C02u, rd(MSR));
    at(now + 1u);
    TEST_ASSERT_EQUAL_HEX32(0x00000C00u, rd(MSR));
}

static void test_requests_that_no_transition_takes(void)
{
    to_init();
    to_normal(0);
    /* init with INRQ and SLEEP both set stays in init (Init -> Sleep needs !INRQ) */
    wr(MCR, DBF | INRQ);
    at(now + BIT_NS);
    wr(MCR, DBF | INRQ | SLEEP);
    TEST_ASSERT_EQUAL_UINT64(UINT64_MAX, emu_bxcan_next_event_ns(&can, PCLK));
    at(now + 100u * BIT_NS);
    TEST_ASSERT_EQUAL_HEX32(0x00000C01u, rd(MSR));
    to_normal(0);
    /* a request withdrawn before its acknowledgement: nothing happens */
    wr(MCR, DBF | INRQ);
    at(now + BIT_NS / 2u);
    wr(MCR, DBF);
    TEST_ASSERT_EQUAL_UINT64(UINT64_MAX, emu_bxcan_next_event_ns(&can, PCLK));
    at(now + 10u * BIT_NS);
    TEST_ASSERT_EQUAL_HEX32(0x00000C00u, rd(MSR));
    /* sleep with SLEEP still set and INRQ clear stays asleep */
    wr(MCR, DBF | SLEEP);
    at(now + BIT_NS);
    wr(MSR, 0x10u);
    at(now + 100u * BIT_NS);
    TEST_ASSERT_EQUAL_HEX32(0x00000C02u, rd(MSR));
}

static void test_fifo1_lines_and_overrun(void)
{
    to_init();
    to_normal(0);
    wr(FMR, 0x2A1C0E01u);
    wr(FM1R, 1u);
    wr(FFA1R, 1u); /* bank 0 to FIFO 1 */
    wr(FR1(0), ((0x081u << 5) << 16) | (0x010u << 5));
    wr(FR2(0), ((0x701u << 5) << 16) | (0x181u << 5));
    wr(FA1R, 1u);
    wr(FMR, 0x2A1C0E00u);
    wr(IER, 0x10u); /* FMPIE1 */
    lm_can_frame f = frame(0x181, 0, 0);
    emu_bxcan_wire_rx(&can, &f, now);
    TEST_ASSERT_EQUAL_HEX32(0u, rd(RF0R));
    TEST_ASSERT_EQUAL_HEX32(1u, rd(RF1R));
    TEST_ASSERT_EQUAL_HEX32(0x200u, rd(RDTR(1)));
    TEST_ASSERT_EQUAL_UINT(EMU_BXCAN_IRQ_RX1, emu_bxcan_irq_lines(&can));
    for (unsigned k = 0; k < 3; k++)
        emu_bxcan_wire_rx(&can, &f, now);
    TEST_ASSERT_EQUAL_HEX32(0x1Bu, rd(RF1R));
    wr(IER, 0x40u); /* FOVIE1 only */
    TEST_ASSERT_EQUAL_UINT(EMU_BXCAN_IRQ_RX1, emu_bxcan_irq_lines(&can));
    wr(RF1R, 0x10u);
    TEST_ASSERT_EQUAL_UINT(0u, emu_bxcan_irq_lines(&can));
    wr(IER, 0x20u); /* FFIE1 */
    TEST_ASSERT_EQUAL_UINT(EMU_BXCAN_IRQ_RX1, emu_bxcan_irq_lines(&can));
}

static void test_lec_interrupt_and_software_lec_7(void)
{
    to_init();
    to_normal(TXFP | NART);
    wr(IER, 0x00008800u); /* ERRIE, LECIE */
    wr(ESR, 0x70u);       /* LEC = 7: never set by hardware (the driver's "seen" marker) */
    TEST_ASSERT_EQUAL_HEX32(0x70u, rd(ESR));
    request(0, 0x010);
    send_one(EMU_TX_ACK_ERROR, 0x010);
    TEST_ASSERT_EQUAL_HEX32(0x00080030u, rd(ESR));
    TEST_ASSERT_EQUAL_HEX32(0x00000C04u, rd(MSR)); /* ERRI */
    TEST_ASSERT_EQUAL_UINT(EMU_BXCAN_IRQ_SCE, emu_bxcan_irq_lines(&can));
    wr(MSR, 0x4u);
    wr(IER, 0x00000800u); /* LECIE without ERRIE: ERRI set, no line */
    request(0, 0x010);
    send_one(EMU_TX_BIT_ERROR, 0x010);
    TEST_ASSERT_EQUAL_HEX32(0x00000C04u, rd(MSR));
    TEST_ASSERT_EQUAL_UINT(0u, emu_bxcan_irq_lines(&can));
}

static void test_btr_is_written_only_in_init_mode(void)
{
    wr_refused(BTR, BTR_500K); /* sleep */
    TEST_ASSERT_EQUAL_HEX32(0x01230000u, rd(BTR));
    wr(MCR, 0x00010001u);
    wr_refused(BTR, BTR_500K); /* INRQ set, INAK not yet */
    at(RESET_BIT_NS);
    wr(BTR, 0xFFFFFFFFu);
    TEST_ASSERT_EQUAL_HEX32(0xC37F03FFu, rd(BTR)); /* reserved bits read 0 */
    wr(BTR, BTR_500K);
    TEST_ASSERT_EQUAL_HEX32(BTR_500K, rd(BTR));
    TEST_ASSERT_EQUAL_UINT64(BIT_NS, emu_bxcan_bit_ns(&can, PCLK));
    to_normal(0);
    wr_refused(BTR, 0x01230000u);
    TEST_ASSERT_EQUAL_HEX32(BTR_500K, rd(BTR));
}

static void test_filter_registers_write_rules(void)
{
    wr(FM1R, 1u); /* FINIT = 1 after reset */
    wr(FMR, 0u);          /* reserved CAN2SB bits keep the reset value */
    TEST_ASSERT_EQUAL_HEX32(0x2A1C0E00u, rd(FMR));
    wr_refused(FM1R, 1u);
    wr_refused(FS1R, 1u);
    wr_refused(FFA1R, 1u);
    wr(FR1(3), 0x12345678u); /* bank 3 inactive: writable with FINIT = 0 */
    TEST_ASSERT_EQUAL_HEX32(0x12345678u, rd(FR1(3)));
    wr(FA1R, 0xFFFFFFFFu); /* FA1R: any time; 14 banks */
    TEST_ASSERT_EQUAL_HEX32(0x00003FFFu, rd(FA1R));
    wr_refused(FR1(3), 0u); /* now active */
    wr_refused(FR2(13), 0u);
    TEST_ASSERT_EQUAL_HEX32(0x12345678u, rd(FR1(3)));
    wr(FMR, 1u); /* FINIT: everything writable */
    wr(FR1(3), 0u);
    wr(FM1R, 0xFFFFFFFFu);
    TEST_ASSERT_EQUAL_HEX32(0x00003FFFu, rd(FM1R));
    wr(FS1R, 0x5u);
    wr(FFA1R, 0x2u);
    TEST_ASSERT_EQUAL_HEX32(0x5u, rd(FS1R));
    TEST_ASSERT_EQUAL_HEX32(0x2u, rd(FFA1R));
    /* banks 14..27 (0x2B0..0x31C) do not exist on the F042; 0x208 is reserved */
    uint32_t v;
    TEST_ASSERT_FALSE(emu_bxcan_read(&can, 0x2B0u, &v, now).ok);
    TEST_ASSERT_FALSE(emu_bxcan_write(&can, 0x31Cu, 0, now).ok);
    TEST_ASSERT_FALSE(emu_bxcan_read(&can, 0x208u, &v, now).ok);
}

static void test_list16_takes_exactly_its_four_ids_with_fmi_0_to_3(void)
{
    to_init();
    to_normal(0);
    filters_list16();
    const uint16_t ids[4] = {0x010, 0x081, 0x181, 0x701};
    for (unsigned k = 0; k < 4; k++) {
        lm_can_frame f = frame(ids[k], 3, (uint8_t)(0x10u * k));
        emu_bxcan_wire_rx(&can, &f, now);
        TEST_ASSERT_EQUAL_HEX32(1u, rd(RF0R));
        TEST_ASSERT_EQUAL_HEX32((uint32_t)ids[k] << 21, rd(RIR(0)));
        TEST_ASSERT_EQUAL_HEX32((k << 8) | 3u, rd(RDTR(0))); /* FMI k, DLC 3 */
        uint32_t b = 0x10u * k;
        TEST_ASSERT_EQUAL_HEX32(b | (b + 1u) << 8 | (b + 2u) << 16, rd(RDLR(0)));
        TEST_ASSERT_EQUAL_HEX32(0u, rd(RDHR(0)));
        wr(RF0R, 0x20u); /* RFOM0 */
        TEST_ASSERT_EQUAL_HEX32(0u, rd(RF0R));
    }
    const uint16_t others[4] = {0x011, 0x080, 0x182, 0x700};
    for (unsigned k = 0; k < 4; k++) {
        lm_can_frame f = frame(others[k], 0, 0);
        TEST_ASSERT_TRUE(emu_bxcan_rx_has_room(&can, &f));
        emu_bxcan_wire_rx(&can, &f, now);
        TEST_ASSERT_EQUAL_HEX32(0u, rd(RF0R));
    }
    emu_bxcan_stats s = emu_bxcan_get_stats(&can);
    TEST_ASSERT_EQUAL_UINT32(4u, s.rx_frames);
    TEST_ASSERT_EQUAL_UINT32(4u, s.rx_filtered);
    TEST_ASSERT_EQUAL_UINT32(1u, s.fifo_max);
}

/* Banks, scales, modes, FIFOs, worked out by hand (RM0091 §29.7.4 "Filter match index":
 * numbered per FIFO over its banks in bank order, active or not; 32-bit mask 1 filter,
 * 32-bit list 2, 16-bit mask 2, 16-bit list 4):
 *   bank 0  FIFO 0  32-bit mask  0x100..0x1FF (data)         FIFO 0 FMI 0
 *   bank 1  FIFO 1  16-bit list  0x400 0x401 0x402 0x403     FIFO 1 FMI 0..3
 *   bank 2  FIFO 0  16-bit mask  0x200..0x20F, 0x240..0x27F  FIFO 0 FMI 1, 2
 *   bank 3  FIFO 0  32-bit list  0x500 0x501, INACTIVE       FIFO 0 FMI 3, 4 (counted)
 *   bank 4  FIFO 0  16-bit list  0x600 0x601 0x602 0x150     FIFO 0 FMI 5..8
 *   bank 5  FIFO 1  32-bit list  0x300 0x1AA                 FIFO 1 FMI 4, 5
 */
static void setup_mixed_banks(void)
{
    wr(FMR, 0x2A1C0E01u);
    wr(FS1R, 0x29u);  /* banks 0, 3, 5: 32-bit */
    wr(FM1R, 0x3Au);  /* banks 1, 3, 4, 5: list */
    wr(FFA1R, 0x22u); /* banks 1, 5: FIFO 1 */
    wr(FR1(0), 0x100u << 21);
    wr(FR2(0), (0x700u << 21) | 0x6u); /* mask STID[10:8], IDE, RTR */
    wr(FR1(1), ((0x401u << 5) << 16) | (0x400u << 5));
    wr(FR2(1), ((0x403u << 5) << 16) | (0x402u << 5));
    wr(FR1(2), (((0x7F0u << 5) | 0x18u) << 16) | (0x200u << 5));
    wr(FR2(2), (((0x7C0u << 5) | 0x18u) << 16) | (0x240u << 5));
    wr(FR1(3), 0x500u << 21);
    wr(FR2(3), 0x501u << 21);
    wr(FR1(4), ((0x601u << 5) << 16) | (0x600u << 5));
    wr(FR2(4), ((0x150u << 5) << 16) | (0x602u << 5));
    wr(FR1(5), 0x300u << 21);
    wr(FR2(5), 0x1AAu << 21);
    wr(FA1R, 0x37u); /* banks 0, 1, 2, 4, 5 active; bank 3 not */
    wr(FMR, 0x2A1C0E00u);
}

/* receive id; expect FIFO fifo (0/1) with FMI fmi, or (fifo = 2) rejection */
static void expect_route(uint16_t id, unsigned fifo, unsigned fmi)
{
    lm_can_frame f = frame(id, 1, 0x5A);
    uint32_t before = emu_bxcan_get_stats(&can).rx_filtered;
    emu_bxcan_wire_rx(&can, &f, now);
    if (fifo == 2) {
        TEST_ASSERT_EQUAL_HEX32(0u, rd(RF0R));
        TEST_ASSERT_EQUAL_HEX32(0u, rd(RF1R));
        TEST_ASSERT_EQUAL_UINT32(before + 1u, emu_bxcan_get_stats(&can).rx_filtered);
        return;
    }
    uint32_t rfr = fifo == 0 ? RF0R : RF1R;
    TEST_ASSERT_EQUAL_HEX32(1u, rd(rfr));
    TEST_ASSERT_EQUAL_HEX32(0u, rd(fifo == 0 ? RF1R : RF0R));
    TEST_ASSERT_EQUAL_HEX32((uint32_t)id << 21, rd(RIR(fifo)));
    TEST_ASSERT_EQUAL_HEX32((fmi << 8) | 1u, rd(RDTR(fifo)));
    wr(rfr, 0x20u);
}

static void test_four_scale_mode_combinations_and_fmi_numbering(void)
{
    to_init();
    to_normal(0);
    setup_mixed_banks();
    /* 32-bit mask: a match and a miss */
    expect_route(0x1AB, 0, 0);
    expect_route(0x0AB, 2, 0);
    /* 16-bit list (FIFO 1): each entry, and a miss */
    expect_route(0x400, 1, 0);
    expect_route(0x403, 1, 3);
    expect_route(0x404, 2, 0);
    /* 16-bit mask: both filters of the bank, and a miss */
    expect_route(0x20A, 0, 1);
    expect_route(0x27F, 0, 2);
    expect_route(0x21A, 2, 0);
    /* 32-bit list, inactive bank: not taken; its numbers still count (bank 4 starts at 5) */
    expect_route(0x500, 2, 0);
    expect_route(0x601, 0, 6);
    expect_route(0x602, 0, 7);
    expect_route(0x603, 2, 0);
    /* 32-bit list (FIFO 1): both, and a miss */
    expect_route(0x300, 1, 4);
    expect_route(0x301, 2, 0);
}

/* RM0091 §29.7.4 Figure "Example of filter numbering", all 14 banks as the manual draws them;
 * the FMI of every filter read off the figure (per FIFO, deactivated banks counted):
 *   FIFO 0: bank 0 list32 -> 0, 1;   bank 1 mask32 -> 2;       bank 3 list16 -> 3..6;
 *           bank 5 list32 (off) -> 7, 8;  bank 6 mask16 -> 9, 10;  bank 9 list32 -> 11, 12;
 *           bank 13 mask32 -> 13
 *   FIFO 1: bank 2 mask16 -> 0, 1;   bank 4 list32 -> 2, 3;    bank 7 mask16 (off) -> 4, 5;
 *           bank 8 mask16 -> 6, 7;   bank 10 list16 (off) -> 8..11;  bank 11 list32 -> 12, 13;
 *           bank 12 mask32 -> 14
 * Each filter is given its own identifier 0x40 x bank + 4 x filter-in-bank (masks compare
 * every bit), so that exactly one filter takes it. */
typedef struct {
    unsigned bank, k;  /* filter k of the bank */
    unsigned fifo, fmi; /* from the figure; fifo 2: deactivated bank, rejected */
} fig_filter;

static const fig_filter figure[] = {
    {0, 0, 0, 0},   {0, 1, 0, 1},   {1, 0, 0, 2},   {3, 0, 0, 3},   {3, 1, 0, 4},
    {3, 2, 0, 5},   {3, 3, 0, 6},   {5, 0, 2, 7},   {5, 1, 2, 8},   {6, 0, 0, 9},
    {6, 1, 0, 10},  {9, 0, 0, 11},  {9, 1, 0, 12},  {13, 0, 0, 13}, {2, 0, 1, 0},
    {2, 1, 1, 1},   {4, 0, 1, 2},   {4, 1, 1, 3},   {7, 0, 2, 4},   {7, 1, 2, 5},
    {8, 0, 1, 6},   {8, 1, 1, 7},   {10, 0, 2, 8},  {10, 3, 2, 11}, {11, 0, 1, 12},
    {11, 1, 1, 13}, {12, 0, 1, 14},
};

static uint16_t fig_id(unsigned bank, unsigned k)
{
    return (uint16_t)(0x40u * bank + 4u * k);
}

static void test_the_manuals_filter_numbering_example(void)
{
    to_init();
    to_normal(0);
    const uint32_t s32 = (1u << 0) | (1u << 1) | (1u << 4) | (1u << 5) | (1u << 9) |
                         (1u << 11) | (1u << 12) | (1u << 13);
    const uint32_t list = (1u << 0) | (1u << 3) | (1u << 4) | (1u << 5) | (1u << 9) |
                          (1u << 10) | (1u << 11);
    const uint32_t fifo1 = (1u << 2) | (1u << 4) | (1u << 7) | (1u << 8) | (1u << 10) |
                           (1u << 11) | (1u << 12);
    const uint32_t active = 0x3FFFu & ~((1u << 5) | (1u << 7) | (1u << 10));
    wr(FMR, 0x2A1C0E01u);
    wr(FS1R, s32);
    wr(FM1R, list);
    wr(FFA1R, fifo1);
    for (unsigned b = 0; b < 14; b++) {
        bool is32 = (s32 >> b) & 1u, isl = (list >> b) & 1u;
        uint32_t r1, r2;
        if (is32 && isl) {
            r1 = (uint32_t)fig_id(b, 0) << 21;
            r2 = (uint32_t)fig_id(b, 1) << 21;
        } else if (is32) {
            r1 = (uint32_t)fig_id(b, 0) << 21;
            r2 = 0xFFE00006u; /* every STID bit, IDE, RTR */
        } else if (isl) {
            r1 = ((uint32_t)fig_id(b, 1) << 21) | ((uint32_t)fig_id(b, 0) << 5);
            r2 = ((uint32_t)fig_id(b, 3) << 21) | ((uint32_t)fig_id(b, 2) << 5);
        } else {
            r1 = (0xFFF8u << 16) | ((uint32_t)fig_id(b, 0) << 5);
            r2 = (0xFFF8u << 16) | ((uint32_t)fig_id(b, 1) << 5);
        }
        wr(FR1(b), r1);
        wr(FR2(b), r2);
    }
    wr(FA1R, active);
    wr(FMR, 0x2A1C0E00u);
    for (unsigned i = 0; i < sizeof figure / sizeof figure[0]; i++)
        expect_route(fig_id(figure[i].bank, figure[i].k), figure[i].fifo, figure[i].fmi);
    /* an identifier no filter has */
    expect_route(0x7FF, 2, 0);
}

static void test_filter_priority_scale_then_mode_then_number(void)
{
    to_init();
    to_normal(0);
    setup_mixed_banks();
    /* 0x150: bank 0 (32-bit mask) and bank 4 (16-bit list): 32-bit wins */
    expect_route(0x150, 0, 0);
    /* 0x1AA: bank 0 (32-bit mask, FIFO 0) and bank 5 (32-bit list, FIFO 1): list wins */
    expect_route(0x1AA, 1, 5);
}

static void test_16_bit_mask_without_rtr_ide_bits(void)
{
    /* a 16-bit mask with the RTR and IDE bits "don't care" (mask bits 4, 3 = 0) */
    to_init();
    to_normal(0);
    wr(FMR, 0x2A1C0E01u);
    wr(FR1(0), ((0x7F0u << 5) << 16) | (0x200u << 5));
    /* filter 1 (FR2) all zero would be "id 0, mask 0": take everything */
    wr(FR2(0), ((0x7FFu << 5) << 16) | (0x7FFu << 5));
    wr(FA1R, 1u);
    wr(FMR, 0x2A1C0E00u);
    expect_route(0x20F, 0, 0);
    expect_route(0x7FF, 0, 1);
    expect_route(0x210, 2, 0);
    /* and with FR2 all zero, that second filter takes any frame (mask 0 = don't care) */
    wr(FA1R, 0u);
    wr(FR2(0), 0u);
    wr(FA1R, 1u);
    expect_route(0x210, 0, 1);
}

static void test_finit_deactivates_reception(void)
{
    to_init();
    to_normal(0);
    filters_list16();
    wr(FMR, 0x2A1C0E01u);
    lm_can_frame f = frame(0x010, 0, 0);
    emu_bxcan_wire_rx(&can, &f, now);
    TEST_ASSERT_EQUAL_HEX32(0u, rd(RF0R));
    TEST_ASSERT_EQUAL_UINT32(1u, emu_bxcan_get_stats(&can).rx_filtered);
}

static void test_txfp1_transmits_in_request_order(void)
{
    to_init();
    to_normal(TXFP);
    request(1, 0x300);
    request(0, 0x100);
    request(2, 0x200);
    /* all pending: TME = 0; CODE = the lowest-priority mailbox (the last requested, 2);
     * LOW2 */
    TEST_ASSERT_EQUAL_HEX32(0x82000000u, rd(TSR));
    TEST_ASSERT_EQUAL_HEX32((0x300u << 21) | 1u, rd(TIR(1))); /* TXRQ reads 1 while pending */
    TEST_ASSERT_EQUAL_UINT(1u, send_one(EMU_TX_OK, 0x300));
    /* mailbox 1 done: RQCP1 | TXOK1, TME1; CODE 1 (free); two pending: LOW2 */
    TEST_ASSERT_EQUAL_HEX32(0x89000300u, rd(TSR));
    TEST_ASSERT_EQUAL_HEX32(0x300u << 21, rd(TIR(1)));
    TEST_ASSERT_EQUAL_UINT(0u, send_one(EMU_TX_OK, 0x100));
    /* one pending: no LOW bit */
    TEST_ASSERT_EQUAL_HEX32(0x0C000303u, rd(TSR));
    TEST_ASSERT_EQUAL_UINT(2u, send_one(EMU_TX_OK, 0x200));
    TEST_ASSERT_EQUAL_HEX32(0x1C030303u, rd(TSR));
    lm_can_frame f;
    unsigned mb;
    TEST_ASSERT_FALSE(emu_bxcan_wire_take(&can, &f, &mb));
    TEST_ASSERT_EQUAL_UINT32(3u, emu_bxcan_get_stats(&can).tx_frames);
}

static void test_txfp0_transmits_in_identifier_order(void)
{
    to_init();
    to_normal(0);
    request(1, 0x300);
    request(0, 0x200);
    request(2, 0x100);
    /* all pending: CODE = lowest priority = highest identifier (mailbox 1), LOW1 */
    TEST_ASSERT_EQUAL_HEX32(0x41000000u, rd(TSR));
    TEST_ASSERT_EQUAL_UINT(2u, send_one(EMU_TX_OK, 0x100));
    TEST_ASSERT_EQUAL_UINT(0u, send_one(EMU_TX_OK, 0x200));
    TEST_ASSERT_EQUAL_UINT(1u, send_one(EMU_TX_OK, 0x300));
    /* equal identifiers: the lower mailbox first */
    request(2, 0x123);
    request(1, 0x123);
    TEST_ASSERT_EQUAL_UINT(1u, send_one(EMU_TX_OK, 0x123));
    TEST_ASSERT_EQUAL_UINT(2u, send_one(EMU_TX_OK, 0x123));
}

static void test_wire_frame_carries_the_mailbox_contents(void)
{
    to_init();
    to_normal(TXFP);
    wr(TDTR(0), 8u);
    wr(TDLR(0), 0x44332211u);
    wr(TDHR(0), 0x88776655u);
    wr(TIR(0), (0x181u << 21) | 1u);
    lm_can_frame f;
    unsigned mb = 9;
    TEST_ASSERT_TRUE(emu_bxcan_wire_take(&can, &f, &mb));
    TEST_ASSERT_EQUAL_UINT(0u, mb);
    TEST_ASSERT_EQUAL_HEX16(0x181, f.id);
    TEST_ASSERT_EQUAL_UINT8(8, f.dlc);
    const uint8_t want[8] = {0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77, 0x88};
    TEST_ASSERT_EQUAL_HEX8_ARRAY(want, f.data, 8);
    /* on the wire: TXM, no second take */
    TEST_ASSERT_EQUAL_HEX32(0x00000D00u, rd(MSR));
    TEST_ASSERT_FALSE(emu_bxcan_wire_take(&can, &f, &mb));
    emu_bxcan_wire_done(&can, 0, EMU_TX_OK, now);
    TEST_ASSERT_EQUAL_HEX32(0x00000C00u, rd(MSR));
}

static void test_tme_rqcp_txok_and_the_tx_interrupt_line(void)
{
    to_init();
    to_normal(TXFP);
    wr(IER, 0x1u); /* TMEIE */
    request(0, 0x010);
    TEST_ASSERT_EQUAL_HEX32(0x19000000u, rd(TSR)); /* TME2, TME1; CODE 1 (next free) */
    TEST_ASSERT_EQUAL_UINT(0u, emu_bxcan_irq_lines(&can));
    /* the mailbox is write-protected while pending */
    wr_refused(TDLR(0), 0u);
    wr_refused(TIR(0), 0u);
    send_one(EMU_TX_OK, 0x010);
    TEST_ASSERT_EQUAL_HEX32(0x1C000003u, rd(TSR)); /* RQCP0 | TXOK0, all empty, CODE 0 */
    TEST_ASSERT_EQUAL_UINT(EMU_BXCAN_IRQ_TX, emu_bxcan_irq_lines(&can));
    wr(TSR, 0x1u); /* RQCP0 rc_w1 clears TXOK0 too */
    TEST_ASSERT_EQUAL_HEX32(0x1C000000u, rd(TSR));
    TEST_ASSERT_EQUAL_UINT(0u, emu_bxcan_irq_lines(&can));
    /* TMEIE off: no line even with RQCP */
    request(0, 0x010);
    send_one(EMU_TX_OK, 0x010);
    wr(IER, 0u);
    TEST_ASSERT_EQUAL_UINT(0u, emu_bxcan_irq_lines(&can));
    /* a new request clears the mailbox's status bits */
    request(0, 0x011);
    TEST_ASSERT_EQUAL_HEX32(0x19000000u, rd(TSR));
}

static void test_nart_completes_a_failed_attempt_with_terr(void)
{
    to_init();
    to_normal(TXFP | NART);
    request(0, 0x080);
    send_one(EMU_TX_ACK_ERROR, 0x080);
    /* RQCP0 | TERR0, TXOK0 = 0, mailbox empty */
    TEST_ASSERT_EQUAL_HEX32(0x1C000009u, rd(TSR));
    TEST_ASSERT_EQUAL_HEX32(0x00080030u, rd(ESR)); /* TEC 8, LEC 3 (ACK) */
    lm_can_frame f;
    unsigned mb;
    TEST_ASSERT_FALSE(emu_bxcan_wire_take(&can, &f, &mb));
}

static void test_automatic_retransmission_keeps_the_mailbox_pending(void)
{
    to_init();
    to_normal(TXFP);
    request(0, 0x080);
    send_one(EMU_TX_BIT_ERROR, 0x080);
    TEST_ASSERT_EQUAL_HEX32(0x18000000u | 0x01000000u, rd(TSR)); /* pending, no status */
    TEST_ASSERT_EQUAL_HEX32(0x00080040u, rd(ESR));               /* TEC 8, LEC 4 */
    send_one(EMU_TX_OK, 0x080);                                  /* the retry */
    TEST_ASSERT_EQUAL_HEX32(0x1C000003u, rd(TSR));
    TEST_ASSERT_EQUAL_HEX32(0x00070000u, rd(ESR)); /* TEC 7, LEC 0 */
}

static void test_abort_request(void)
{
    to_init();
    to_normal(TXFP);
    request(1, 0x100);
    wr(TSR, 0x8000u); /* ABRQ1: not on the wire: aborted at once */
    TEST_ASSERT_EQUAL_HEX32(0x1C000100u, rd(TSR)); /* RQCP1, TXOK1 = 0, TME1 */
    lm_can_frame f;
    unsigned mb;
    TEST_ASSERT_FALSE(emu_bxcan_wire_take(&can, &f, &mb));
    /* on the wire: decided at its end; an error then ends it without retransmission */
    wr(TSR, 0x100u);
    request(1, 0x100);
    TEST_ASSERT_TRUE(emu_bxcan_wire_take(&can, &f, &mb));
    wr(TSR, 0x8000u);
    TEST_ASSERT_EQUAL_HEX32(0x14008000u, rd(TSR)); /* ABRQ1 set, still pending; CODE 0 */
    emu_bxcan_wire_done(&can, mb, EMU_TX_BIT_ERROR, now);
    TEST_ASSERT_EQUAL_HEX32(0x1C000900u, rd(TSR)); /* RQCP1 | TERR1 */
}

static void test_fifo_fills_1_to_3_full_then_overrun_overwrites_with_rflm0(void)
{
    to_init();
    to_normal(0);
    filters_list16();
    wr(IER, 0x0000000Eu); /* FMPIE0, FFIE0, FOVIE0 */
    const uint16_t ids[3] = {0x010, 0x081, 0x181};
    for (unsigned k = 0; k < 3; k++) {
        lm_can_frame f = frame(ids[k], 1, (uint8_t)k);
        TEST_ASSERT_TRUE(emu_bxcan_rx_has_room(&can, &f));
        emu_bxcan_wire_rx(&can, &f, now);
        TEST_ASSERT_EQUAL_HEX32(k + 1u == 3u ? 0x0Bu : k + 1u, rd(RF0R)); /* FMP, FULL at 3 */
        TEST_ASSERT_EQUAL_UINT(EMU_BXCAN_IRQ_RX0, emu_bxcan_irq_lines(&can));
    }
    TEST_ASSERT_EQUAL_UINT(3u, emu_bxcan_fifo_level(&can, 0));
    TEST_ASSERT_EQUAL_UINT(0u, emu_bxcan_fifo_level(&can, 1));
    lm_can_frame late = frame(0x701, 1, 9);
    TEST_ASSERT_FALSE(emu_bxcan_rx_has_room(&can, &late));
    emu_bxcan_wire_rx(&can, &late, now);
    TEST_ASSERT_EQUAL_HEX32(0x1Bu, rd(RF0R)); /* FOVR | FULL | FMP 3 */
    /* read out: 0x010, 0x081, then the newest (0x701, FMI 3) in place of 0x181 */
    TEST_ASSERT_EQUAL_HEX32(0x010u << 21, rd(RIR(0)));
    wr(RF0R, 0x20u);
    TEST_ASSERT_EQUAL_HEX32(0x1Au, rd(RF0R)); /* FULL and FOVR stay until written 1 */
    TEST_ASSERT_EQUAL_HEX32(0x081u << 21, rd(RIR(0)));
    wr(RF0R, 0x20u);
    TEST_ASSERT_EQUAL_HEX32(0x701u << 21, rd(RIR(0)));
    TEST_ASSERT_EQUAL_HEX32(0x301u, rd(RDTR(0)));
    TEST_ASSERT_EQUAL_HEX32(9u, rd(RDLR(0)));
    wr(RF0R, 0x20u);
    TEST_ASSERT_EQUAL_HEX32(0x18u, rd(RF0R));
    TEST_ASSERT_EQUAL_UINT(EMU_BXCAN_IRQ_RX0, emu_bxcan_irq_lines(&can)); /* FULL, FOVR */
    wr(RF0R, 0x18u);
    TEST_ASSERT_EQUAL_HEX32(0u, rd(RF0R));
    TEST_ASSERT_EQUAL_UINT(0u, emu_bxcan_irq_lines(&can));
    wr(RF0R, 0x20u); /* releasing an empty FIFO: nothing */
    TEST_ASSERT_EQUAL_HEX32(0u, rd(RF0R));
    emu_bxcan_stats s = emu_bxcan_get_stats(&can);
    TEST_ASSERT_EQUAL_UINT32(4u, s.rx_frames);
    TEST_ASSERT_EQUAL_UINT32(1u, s.rx_overruns);
    TEST_ASSERT_EQUAL_UINT32(3u, s.fifo_max);
}

static void test_overrun_with_rflm1_discards_the_new_frame(void)
{
    to_init();
    to_normal(RFLM);
    filters_list16();
    const uint16_t ids[4] = {0x010, 0x081, 0x181, 0x701};
    for (unsigned k = 0; k < 4; k++) {
        lm_can_frame f = frame(ids[k], 0, 0);
        emu_bxcan_wire_rx(&can, &f, now);
    }
    TEST_ASSERT_EQUAL_HEX32(0x1Bu, rd(RF0R));
    wr(RF0R, 0x20u);
    wr(RF0R, 0x20u);
    TEST_ASSERT_EQUAL_HEX32(0x181u << 21, rd(RIR(0))); /* the third stayed */
    TEST_ASSERT_EQUAL_HEX32(0x200u, rd(RDTR(0)));
    emu_bxcan_stats s = emu_bxcan_get_stats(&can);
    TEST_ASSERT_EQUAL_UINT32(3u, s.rx_frames);
    TEST_ASSERT_EQUAL_UINT32(1u, s.rx_overruns);
}

static void test_rx_interrupt_line_is_gated_by_ier(void)
{
    to_init();
    to_normal(0);
    filters_list16();
    lm_can_frame f = frame(0x010, 0, 0);
    emu_bxcan_wire_rx(&can, &f, now);
    TEST_ASSERT_EQUAL_UINT(0u, emu_bxcan_irq_lines(&can));
    wr(IER, 0x2u);
    TEST_ASSERT_EQUAL_UINT(EMU_BXCAN_IRQ_RX0, emu_bxcan_irq_lines(&can));
    wr(IER, 0x10u); /* FMPIE1 only: FIFO 0's message raises nothing */
    TEST_ASSERT_EQUAL_UINT(0u, emu_bxcan_irq_lines(&can));
}

/* transmit errors with NART = 0 (retries) until bus-off; ESR at each threshold */
static void test_error_counters_warning_passive_bus_off_and_the_sce_line(void)
{
    to_init();
    to_normal(TXFP);
    wr(IER, 0x00008700u); /* ERRIE, BOFIE, EPVIE, EWGIE */
    request(0, 0x080);
    for (unsigned k = 1; k <= 11; k++)
        send_one(EMU_TX_BIT_ERROR, 0x080);
    TEST_ASSERT_EQUAL_HEX32(0x00580040u, rd(ESR)); /* TEC 88 */
    TEST_ASSERT_EQUAL_UINT(0u, emu_bxcan_irq_lines(&can));
    send_one(EMU_TX_BIT_ERROR, 0x080);
    TEST_ASSERT_EQUAL_HEX32(0x00600041u, rd(ESR)); /* TEC 96: EWGF */
    TEST_ASSERT_EQUAL_HEX32(0x00000C04u, rd(MSR)); /* ERRI */
    TEST_ASSERT_EQUAL_UINT(EMU_BXCAN_IRQ_SCE, emu_bxcan_irq_lines(&can));
    wr(MSR, 0x4u);
    TEST_ASSERT_EQUAL_UINT(0u, emu_bxcan_irq_lines(&can));
    for (unsigned k = 13; k <= 16; k++)
        send_one(EMU_TX_BIT_ERROR, 0x080);
    TEST_ASSERT_EQUAL_HEX32(0x00800043u, rd(ESR)); /* TEC 128: EPVF (above 127) */
    TEST_ASSERT_EQUAL_UINT(EMU_BXCAN_IRQ_SCE, emu_bxcan_irq_lines(&can));
    wr(MSR, 0x4u);
    /* an ACK error while error passive does not count (ISO 11898-1 rule 3 exception 1) */
    send_one(EMU_TX_ACK_ERROR, 0x080);
    TEST_ASSERT_EQUAL_HEX32(0x00800033u, rd(ESR));
    for (unsigned k = 17; k <= 31; k++)
        send_one(EMU_TX_BIT_ERROR, 0x080);
    TEST_ASSERT_EQUAL_HEX32(0x00F80043u, rd(ESR)); /* TEC 248 */
    TEST_ASSERT_EQUAL_UINT(0u, emu_bxcan_irq_lines(&can));
    send_one(EMU_TX_BIT_ERROR, 0x080);             /* TEC 256 > 255 */
    TEST_ASSERT_EQUAL_HEX32(0x00FF0047u, rd(ESR)); /* BOFF, TEC shown as 255 */
    TEST_ASSERT_EQUAL_UINT(EMU_BXCAN_IRQ_SCE, emu_bxcan_irq_lines(&can));
    /* bus-off: nothing goes on the wire; the request stays pending */
    lm_can_frame f;
    unsigned mb;
    TEST_ASSERT_FALSE(emu_bxcan_wire_take(&can, &f, &mb));
    TEST_ASSERT_EQUAL_HEX32(0x18000000u | 0x01000000u, rd(TSR));
    TEST_ASSERT_EQUAL_UINT32(1u, emu_bxcan_get_stats(&can).bus_off_entries);
    /* and frames from the bus are not received */
    filters_list16();
    lm_can_frame in = frame(0x010, 0, 0);
    TEST_ASSERT_TRUE(emu_bxcan_rx_has_room(&can, &in));
    emu_bxcan_wire_rx(&can, &in, now);
    TEST_ASSERT_EQUAL_HEX32(0u, rd(RF0R));
}

static void test_success_decrements_tec_and_clears_lec(void)
{
    to_init();
    to_normal(TXFP);
    request(0, 0x080);
    for (unsigned k = 0; k < 12; k++)
        send_one(EMU_TX_BIT_ERROR, 0x080);
    send_one(EMU_TX_OK, 0x080);
    TEST_ASSERT_EQUAL_HEX32(0x005F0000u, rd(ESR)); /* TEC 95: below warning again */
}

static void test_receive_errors_count_rec(void)
{
    to_init();
    to_normal(0);
    filters_list16();
    for (unsigned k = 0; k < 96; k++)
        emu_bxcan_wire_rx_error(&can, 6, now); /* CRC error */
    TEST_ASSERT_EQUAL_HEX32(0x60000061u, rd(ESR)); /* REC 96, LEC 6, EWGF */
    for (unsigned k = 96; k < 128; k++)
        emu_bxcan_wire_rx_error(&can, 1, now); /* stuff error */
    TEST_ASSERT_EQUAL_HEX32(0x80000013u, rd(ESR)); /* REC 128: EPVF */
    lm_can_frame f = frame(0x010, 0, 0);
    emu_bxcan_wire_rx(&can, &f, now);
    TEST_ASSERT_EQUAL_HEX32(0x78000001u, rd(ESR)); /* REC 120 (ISO: 119..127), LEC 0 */
    emu_bxcan_wire_rx(&can, &f, now);
    TEST_ASSERT_EQUAL_HEX32(0x77000001u, rd(ESR)); /* REC 119 */
}

static void bus_off_now(uint32_t mcr_options)
{
    to_init();
    to_normal(TXFP | mcr_options);
    request(0, 0x080);
    for (unsigned k = 0; k < 32; k++)
        send_one(EMU_TX_BIT_ERROR, 0x080);
    TEST_ASSERT_EQUAL_HEX32(0x00FF0047u, rd(ESR));
}

static void test_abom_recovers_after_128_x_11_recessive_bits(void)
{
    bus_off_now(ABOM);
    uint64_t t_off = now;
    uint64_t t_rec = t_off + 128u * 11u * BIT_NS; /* 2.816 ms */
    TEST_ASSERT_EQUAL_UINT64(t_rec, emu_bxcan_next_event_ns(&can, PCLK));
    at(t_rec - 1u);
    TEST_ASSERT_EQUAL_HEX32(0x00FF0047u, rd(ESR));
    at(t_rec);
    TEST_ASSERT_EQUAL_HEX32(0x00000040u, rd(ESR)); /* error active, TEC = REC = 0 */
    TEST_ASSERT_EQUAL_UINT64(UINT64_MAX, emu_bxcan_next_event_ns(&can, PCLK));
    send_one(EMU_TX_OK, 0x080); /* the pending request goes out */
    TEST_ASSERT_EQUAL_HEX32(0x1C000003u, rd(TSR));
}

static void test_without_abom_recovery_needs_inrq_set_and_cleared_then_128_x_11_bits(void)
{
    bus_off_now(0);
    TEST_ASSERT_EQUAL_UINT64(UINT64_MAX, emu_bxcan_next_event_ns(&can, PCLK));
    at(now + 10u * 128u * 11u * BIT_NS);
    TEST_ASSERT_EQUAL_HEX32(0x00FF0047u, rd(ESR)); /* no recovery by itself */
    wr(MCR, DBF | TXFP | INRQ);
    at(now + BIT_NS);
    TEST_ASSERT_EQUAL_HEX32(0x00000C01u, rd(MSR));
    TEST_ASSERT_EQUAL_HEX32(0x00FF0047u, rd(ESR)); /* init mode does not monitor CANRX */
    at(now + 1000000u);
    wr(MCR, DBF | TXFP);
    uint64_t t_normal = now + 11u * BIT_NS;
    uint64_t t_rec = t_normal + 128u * 11u * BIT_NS;
    TEST_ASSERT_EQUAL_UINT64(t_normal, emu_bxcan_next_event_ns(&can, PCLK));
    at(t_normal);
    TEST_ASSERT_EQUAL_HEX32(0x00000C00u, rd(MSR));
    TEST_ASSERT_EQUAL_UINT64(t_rec, emu_bxcan_next_event_ns(&can, PCLK));
    at(t_rec - 1u);
    TEST_ASSERT_EQUAL_HEX32(0x00FF0047u, rd(ESR));
    at(t_rec);
    TEST_ASSERT_EQUAL_HEX32(0x00000040u, rd(ESR));
    send_one(EMU_TX_OK, 0x080);
}

static void test_loopback_receives_own_frames_and_ignores_ack_errors(void)
{
    to_init();
    wr(BTR, BTR_500K | 0x40000000u); /* LBKM */
    to_normal(TXFP);
    filters_list16();
    request(0, 0x181);
    send_one(EMU_TX_ACK_ERROR, 0x181); /* still on the wire (CANTX), ACK ignored */
    TEST_ASSERT_EQUAL_HEX32(0x1C000003u, rd(TSR));
    TEST_ASSERT_EQUAL_HEX32(0u, rd(ESR));
    TEST_ASSERT_EQUAL_HEX32(1u, rd(RF0R));
    TEST_ASSERT_EQUAL_HEX32(0x181u << 21, rd(RIR(0)));
    TEST_ASSERT_EQUAL_HEX32(0x202u, rd(RDTR(0))); /* FMI 2, DLC 2 */
    TEST_ASSERT_EQUAL_HEX32(0x81u, rd(RDLR(0)));
    /* CANRX is disregarded: another node's frame does not arrive */
    lm_can_frame f = frame(0x010, 0, 0);
    emu_bxcan_wire_rx(&can, &f, now);
    TEST_ASSERT_EQUAL_HEX32(1u, rd(RF0R));
}

static void test_loopback_silent_completes_internally_and_silent_sends_nothing(void)
{
    to_init();
    wr(BTR, BTR_500K | 0xC0000000u); /* LBKM | SILM */
    to_normal(TXFP);
    filters_list16();
    request(0, 0x010);
    lm_can_frame f;
    unsigned mb;
    TEST_ASSERT_FALSE(emu_bxcan_wire_take(&can, &f, &mb));
    TEST_ASSERT_EQUAL_HEX32(0x1C000003u, rd(TSR));
    TEST_ASSERT_EQUAL_HEX32(1u, rd(RF0R));
    /* silent alone: the request stays pending, nothing on the wire; reception works */
    wr(MCR, DBF | TXFP | INRQ);
    at(now + BIT_NS);
    wr(BTR, BTR_500K | 0x80000000u);
    to_normal(TXFP);
    request(1, 0x081);
    TEST_ASSERT_FALSE(emu_bxcan_wire_take(&can, &f, &mb));
    TEST_ASSERT_EQUAL_HEX32(0x14000003u, rd(TSR)); /* mailbox 1 pending, CODE 0 */
    lm_can_frame in = frame(0x701, 0, 0);
    emu_bxcan_wire_rx(&can, &in, now);
    TEST_ASSERT_EQUAL_HEX32(2u, rd(RF0R));
}

static void test_not_listening_outside_normal_mode(void)
{
    filters_list16();
    lm_can_frame f = frame(0x010, 0, 0);
    to_init(); /* init mode: neither transmits nor receives */
    emu_bxcan_wire_rx(&can, &f, now);
    TEST_ASSERT_EQUAL_HEX32(0u, rd(RF0R));
    request(0, 0x010);
    lm_can_frame out;
    unsigned mb;
    TEST_ASSERT_FALSE(emu_bxcan_wire_take(&can, &out, &mb));
    to_normal(0);
    TEST_ASSERT_TRUE(emu_bxcan_wire_take(&can, &out, &mb));
}

static void test_master_reset_keeps_the_filters(void)
{
    to_init();
    to_normal(0);
    filters_list16();
    wr(IER, 0x2u);
    wr(MCR, 0x8000u); /* RESET */
    TEST_ASSERT_EQUAL_HEX32(0x00010002u, rd(MCR));
    TEST_ASSERT_EQUAL_HEX32(0x00000C02u, rd(MSR));
    TEST_ASSERT_EQUAL_HEX32(0u, rd(IER));
    TEST_ASSERT_EQUAL_HEX32(0x01230000u, rd(BTR));
    TEST_ASSERT_EQUAL_HEX32(1u, rd(FM1R));
    TEST_ASSERT_EQUAL_HEX32(1u, rd(FA1R));
    TEST_ASSERT_EQUAL_HEX32(((0x081u << 5) << 16) | (0x010u << 5), rd(FR1(0)));
}

static void test_reserved_and_read_only_accesses_are_refused(void)
{
    uint32_t v;
    TEST_ASSERT_FALSE(emu_bxcan_read(&can, 0x020u, &v, 0).ok);
    TEST_ASSERT_FALSE(emu_bxcan_read(&can, 0x17Cu, &v, 0).ok);
    TEST_ASSERT_FALSE(emu_bxcan_read(&can, 0x1D0u, &v, 0).ok);
    TEST_ASSERT_FALSE(emu_bxcan_read(&can, 0x3FCu, &v, 0).ok);
    TEST_ASSERT_FALSE(emu_bxcan_read(&can, 0x002u, &v, 0).ok);
    wr_refused(RIR(0), 0u);
    wr_refused(RDTR(1), 0u);
    wr_refused(0x23Cu, 0u);
}

static void test_extended_frames_are_reported_as_unsupported_by_the_wire(void)
{
    to_init();
    to_normal(TXFP);
    TEST_ASSERT_NULL(emu_bxcan_wire_unsupported(&can));
    wr(TDTR(0), 0u);
    wr(TIR(0), (0x12345u << 3) | 0x4u | 1u); /* IDE */
    TEST_ASSERT_NOT_NULL(emu_bxcan_wire_unsupported(&can));
    lm_can_frame f;
    unsigned mb;
    TEST_ASSERT_FALSE(emu_bxcan_wire_take(&can, &f, &mb));
}

static void test_identifier_order_puts_standard_before_extended_of_the_same_base(void)
{
    to_init();
    to_normal(0);
    wr(TDTR(0), 0u);
    wr(TIR(0), (0x100u << 21) | (1u << 3) | 0x4u | 1u); /* extended, base 0x100 */
    request(1, 0x100);                                  /* standard 0x100 */
    TEST_ASSERT_EQUAL_UINT(1u, send_one(EMU_TX_OK, 0x100));
    TEST_ASSERT_NOT_NULL(emu_bxcan_wire_unsupported(&can));
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_reset_values_are_the_manuals);
    RUN_TEST(test_init_handshake_from_reset_sleep_inrq_inak);
    RUN_TEST(test_leaving_init_takes_11_recessive_bits_at_the_programmed_rate);
    RUN_TEST(test_sleep_from_normal_sets_slak_slaki_and_the_sce_line);
    RUN_TEST(test_bus_activity_in_sleep_sets_wkui_and_awum_wakes_after_11_bits);
    RUN_TEST(test_init_to_sleep_and_sleep_to_normal_by_software);
    RUN_TEST(test_sleep_with_inrq_set_in_normal_mode_goes_to_sleep);
    RUN_TEST(test_requests_that_no_transition_takes);
    RUN_TEST(test_btr_is_written_only_in_init_mode);
    RUN_TEST(test_filter_registers_write_rules);
    RUN_TEST(test_list16_takes_exactly_its_four_ids_with_fmi_0_to_3);
    RUN_TEST(test_four_scale_mode_combinations_and_fmi_numbering);
    RUN_TEST(test_the_manuals_filter_numbering_example);
    RUN_TEST(test_filter_priority_scale_then_mode_then_number);
    RUN_TEST(test_16_bit_mask_without_rtr_ide_bits);
    RUN_TEST(test_finit_deactivates_reception);
    RUN_TEST(test_txfp1_transmits_in_request_order);
    RUN_TEST(test_txfp0_transmits_in_identifier_order);
    RUN_TEST(test_wire_frame_carries_the_mailbox_contents);
    RUN_TEST(test_tme_rqcp_txok_and_the_tx_interrupt_line);
    RUN_TEST(test_nart_completes_a_failed_attempt_with_terr);
    RUN_TEST(test_automatic_retransmission_keeps_the_mailbox_pending);
    RUN_TEST(test_abort_request);
    RUN_TEST(test_fifo_fills_1_to_3_full_then_overrun_overwrites_with_rflm0);
    RUN_TEST(test_overrun_with_rflm1_discards_the_new_frame);
    RUN_TEST(test_rx_interrupt_line_is_gated_by_ier);
    RUN_TEST(test_fifo1_lines_and_overrun);
    RUN_TEST(test_lec_interrupt_and_software_lec_7);
    RUN_TEST(test_error_counters_warning_passive_bus_off_and_the_sce_line);
    RUN_TEST(test_success_decrements_tec_and_clears_lec);
    RUN_TEST(test_receive_errors_count_rec);
    RUN_TEST(test_abom_recovers_after_128_x_11_recessive_bits);
    RUN_TEST(test_without_abom_recovery_needs_inrq_set_and_cleared_then_128_x_11_bits);
    RUN_TEST(test_loopback_receives_own_frames_and_ignores_ack_errors);
    RUN_TEST(test_loopback_silent_completes_internally_and_silent_sends_nothing);
    RUN_TEST(test_not_listening_outside_normal_mode);
    RUN_TEST(test_master_reset_keeps_the_filters);
    RUN_TEST(test_reserved_and_read_only_accesses_are_refused);
    RUN_TEST(test_extended_frames_are_reported_as_unsupported_by_the_wire);
    RUN_TEST(test_identifier_order_puts_standard_before_extended_of_the_same_base);
    return UNITY_END();
}

/* emu_bxcan.c: FIRST COMMIT PLACEHOLDER (compiles; not yet the model) - being written. */
#include "emu_periph.h"
static emu_access todo(void) { return (emu_access){false, "bxCAN model not written yet"}; }
void emu_bxcan_reset(emu_bxcan *c) { *c = (emu_bxcan){0}; c->tx_active = -1; }
emu_access emu_bxcan_read(emu_bxcan *c, uint32_t off, uint32_t *v, uint64_t now_ns) { (void)c; (void)off; (void)now_ns; *v = 0; return todo(); }
emu_access emu_bxcan_write(emu_bxcan *c, uint32_t off, uint32_t v, uint64_t now_ns) { (void)c; (void)off; (void)v; (void)now_ns; return todo(); }
void emu_bxcan_advance(emu_bxcan *c, uint64_t now_ns, uint32_t pclk_hz) { c->now_ns = now_ns; c->pclk_hz = pclk_hz; }
uint64_t emu_bxcan_next_event_ns(const emu_bxcan *c, uint32_t pclk_hz) { (void)c; (void)pclk_hz; return UINT64_MAX; }
bool emu_bxcan_wire_take(emu_bxcan *c, lm_can_frame *f, unsigned *mailbox) { (void)c; (void)f; (void)mailbox; return false; }
const char *emu_bxcan_wire_unsupported(const emu_bxcan *c) { (void)c; return 0; }
void emu_bxcan_wire_done(emu_bxcan *c, unsigned mailbox, emu_tx_outcome o, uint64_t now_ns) { (void)c; (void)mailbox; (void)o; (void)now_ns; }
void emu_bxcan_wire_rx(emu_bxcan *c, const lm_can_frame *f, uint64_t now_ns) { (void)c; (void)f; (void)now_ns; }
void emu_bxcan_wire_rx_error(emu_bxcan *c, unsigned lec, uint64_t now_ns) { (void)c; (void)lec; (void)now_ns; }
bool emu_bxcan_rx_has_room(const emu_bxcan *c, const lm_can_frame *f) { (void)c; (void)f; return true; }
unsigned emu_bxcan_irq_lines(const emu_bxcan *c) { (void)c; return 0; }
emu_bxcan_stats emu_bxcan_get_stats(const emu_bxcan *c) { return c->stats; }
uint64_t emu_bxcan_bit_ns(const emu_bxcan *c, uint32_t pclk_hz) { (void)c; (void)pclk_hz; return 0; }

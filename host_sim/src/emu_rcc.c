/* emu_rcc.c: FIRST COMMIT PLACEHOLDER (compiles; not yet the model) - being written. */
#include "emu_periph.h"
static emu_access todo(void) { return (emu_access){false, "RCC model not written yet"}; }
void emu_rcc_reset(emu_rcc *r) { *r = (emu_rcc){0}; r->hse_present = true; }
void emu_rcc_system_reset(emu_rcc *r, uint32_t flags) { (void)flags; emu_rcc_reset(r); }
bool emu_rcc_owns(uint32_t addr) { (void)addr; return false; }
emu_access emu_rcc_read(emu_rcc *r, uint32_t addr, uint32_t *value, uint64_t now_ns) { (void)r; (void)addr; (void)now_ns; *value = 0; return todo(); }
emu_access emu_rcc_write(emu_rcc *r, uint32_t addr, uint32_t value, uint64_t now_ns) { (void)r; (void)addr; (void)value; (void)now_ns; return todo(); }
void emu_rcc_advance(emu_rcc *r, uint64_t now_ns) { r->now_ns = now_ns; }
uint32_t emu_rcc_sysclk_hz(const emu_rcc *r) { (void)r; return EMU_RCC_HSI_HZ; }
uint32_t emu_rcc_hclk_hz(const emu_rcc *r) { (void)r; return EMU_RCC_HSI_HZ; }
uint32_t emu_rcc_pclk_hz(const emu_rcc *r) { (void)r; return EMU_RCC_HSI_HZ; }
unsigned emu_rcc_flash_latency(const emu_rcc *r) { (void)r; return 0; }
bool emu_rcc_prefetch(const emu_rcc *r) { (void)r; return true; }
bool emu_rcc_can_clocked(const emu_rcc *r) { (void)r; return false; }
bool emu_rcc_can_in_reset(const emu_rcc *r) { (void)r; return false; }
bool emu_rcc_can_pins(const emu_rcc *r) { (void)r; return false; }
uint64_t emu_rcc_next_event_ns(const emu_rcc *r) { (void)r; return UINT64_MAX; }
void emu_rcc_set_hse_present(emu_rcc *r, bool present) { r->hse_present = present; }
void emu_rcc_force_lsi(emu_rcc *r, uint64_t now_ns) { (void)r; (void)now_ns; }

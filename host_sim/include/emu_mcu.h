/**
 * @file emu_mcu.h
 * @brief The emulated STM32F042: a Cortex-M0 (unicorn 2.1.4, the pinned PyPI wheel's C
 *        library) running an image's machine code instruction by instruction, with the
 *        part's memory map, the NVIC and SCB, exceptions, WFI, a cycle model and the
 *        register models of emu_periph.h (RCC + FLASH ACR + GPIO, SysTick, IWDG, bxCAN).
 *
 * Memory (DS10152 §5, RM0091 §2.2): flash 32 KB at 0x08000000, aliased at 0 (BOOT0 = 0);
 * RAM 6 KB at 0x20000000; the peripherals' windows; the System Control Space at
 * 0xE000E000 (SysTick, NVIC, SCB).  Every other access, a narrower than word access to a
 * peripheral and every access a model refuses is an emulation error naming the address, the
 * size, read or write, and the PC; the run stops (never a silent zero).
 *
 * Time: emulated nanoseconds since power-on, from HCLK cycles (the cycle model: the Cortex-M0
 * timings of tests/m0/emulator.py, generated into build/gen/emu_m0_cycles.h, plus the flash
 * wait states of FLASH_ACR).  WFI skips to the next event that can wake the part.
 *
 * The wire: frames for the node are queued with emu_mcu_wire_push and enter the bxCAN's
 * FIFO as soon as it has room (no bit time); a frame the node transmits is handed to the
 * `tx` callback at once and its outcome fed back to the model.
 */
#ifndef HOST_SIM_EMU_MCU_H
#define HOST_SIM_EMU_MCU_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "emu_periph.h"
#include "locomata/hal.h"

#define EMU_FLASH_ADDR 0x08000000u
#define EMU_FLASH_SIZE (32u * 1024u)
#define EMU_RAM_ADDR 0x20000000u
#define EMU_RAM_SIZE (6u * 1024u)
/** The node's configuration page: the last flash page (issue 16 contract). */
#define EMU_CONFIG_PAGE 0x08007C00u
#define EMU_CONFIG_PAGE_SIZE 1024u
/** The CEC_CAN interrupt (RM0091 Table 37): IRQ 30, exception 46. */
#define EMU_IRQ_CAN 30u
/** Exception numbers (PM0215 §2.3.2). */
#define EMU_EXC_SYSTICK 15u
#define EMU_EXC_IRQ0 16u
/** Cycles of an exception entry and return (Cortex-M0 TRM §3.3: 16 cycles interrupt
 *  latency with zero wait states; the return is assumed to cost the same; a tail-chain is
 *  charged the return's cycles only: docs/simulator.md). */
#define EMU_EXC_ENTRY_CYCLES 16u
#define EMU_EXC_RETURN_CYCLES 16u
/** Calls of a measured function kept (emu_mcu_config.measure). */
#define EMU_MEASURE_MAX 64u

typedef struct emu_mcu emu_mcu;

/** A frame the node transmits: the outcome the wire gives it (EMU_TX_OK: it went). */
typedef emu_tx_outcome (*emu_mcu_tx_fn)(void *user, const lm_can_frame *f, uint64_t now_ns);

typedef struct {
    /** Bytes written at the configuration page before reset (the rest of the page erased,
     *  0xFF); NULL: the page erased. */
    const uint8_t *config;
    size_t config_len;
    bool hse_absent;          /**< a board without the 8 MHz crystal */
    emu_mcu_tx_fn tx;         /**< NULL: every frame goes (EMU_TX_OK) and is dropped */
    void *tx_user;
    /** The control step period in us (the config page's step_period_us): the SysTick wraps
     *  1, 1 + P/1000, ... after it was enabled schedule a step (cycles per step). */
    uint32_t step_period_us;
    bool bkpt_halts;          /**< BKPT ends the run cleanly (test images); else an error */
    const char *measure;      /**< a function symbol whose calls are counted (or NULL) */
} emu_mcu_config;

/** Min / sum / max / count of a measured quantity. */
typedef struct {
    uint64_t n, min, max;
    double sum;
} emu_stat;

/** What the emulation measured. */
typedef struct {
    uint64_t cycles;             /**< HCLK cycles since power-on */
    uint64_t instructions;
    uint64_t now_ns;
    uint32_t hclk_hz, pclk_hz;
    unsigned flash_latency;
    emu_stat step_cycles;        /**< a step's SysTick wrap to the WFI after it, HCLK cycles */
    emu_stat step_ns;            /**< the same in emulated ns */
    emu_stat latency_systick;    /**< pending to the handler's first instruction, cycles */
    emu_stat latency_can;
    emu_stat rx_fifo_ns;         /**< a frame's entry into the FIFO to its release (RFOM0) */
    emu_stat rx_wire_ns;         /**< a frame's push onto the wire to its release */
    uint64_t exceptions;         /**< exception entries (tail-chains included) */
    uint64_t tail_chains;
    uint32_t resets_iwdg, resets_software; /**< resets of the part after power-on */
    uint64_t systick_enabled_ns; /**< when SysTick was first enabled (UINT64_MAX: not yet) */
    uint64_t systick_first_wrap_ns; /**< when it first wraps after that (UINT64_MAX: not known) */
    uint32_t wraps;              /**< SysTick wraps since it was enabled */
    bool in_step;                /**< a step's SysTick has come and its WFI not yet */
    uint64_t measured[EMU_MEASURE_MAX]; /**< cycles of each call of cfg.measure */
    unsigned nmeasured;
    emu_bxcan_stats can;
} emu_mcu_stats;

/** How a run ended. */
typedef enum {
    EMU_RUN_DEADLINE = 0,    /**< the emulated time reached the deadline */
    EMU_RUN_SYSTICK_ENABLED, /**< SysTick was enabled for the first time (stop_on_systick) */
    EMU_RUN_HALTED,          /**< BKPT with bkpt_halts */
    EMU_RUN_ERROR = -1       /**< an emulation error: emu_mcu_error() */
} emu_run_result;

/**
 * Load an ELF image (libelf) for the part and reset it: flash image and configuration page,
 * SP and PC from the vector table.  An error (missing file, not an ELF, not a 32-bit ARM
 * executable, not fitting the part's flash and RAM, overlapping the configuration page)
 * writes a message naming the file into err and returns NULL.
 */
emu_mcu *emu_mcu_open(const char *path, const emu_mcu_config *cfg, char *err, size_t errlen);
void emu_mcu_close(emu_mcu *m);

/**
 * Run until the emulated time reaches `until_ns` (or, with stop_on_systick, until SysTick
 * is first enabled; or a halt; or an error).
 */
emu_run_result emu_mcu_run(emu_mcu *m, uint64_t until_ns, bool stop_on_systick);

/** The error of the last run (empty when none). */
const char *emu_mcu_error(const emu_mcu *m);

/** Queue a frame from the bus for the node (it enters the FIFO when there is room).
 *  @return false when the wire queue is full (the frame is lost, counted). */
bool emu_mcu_wire_push(emu_mcu *m, const lm_can_frame *f);

/** Frames waiting on the wire (not yet in the FIFO). */
unsigned emu_mcu_wire_waiting(const emu_mcu *m);

uint64_t emu_mcu_now_ns(const emu_mcu *m);
void emu_mcu_stats_get(const emu_mcu *m, emu_mcu_stats *s);

/** A symbol of the image: its address and size.  @return false when it has none. */
bool emu_mcu_symbol(const emu_mcu *m, const char *name, uint32_t *addr, uint32_t *size);

/** Read `n` bytes of the part's memory (flash, its alias or RAM).  @return false outside. */
bool emu_mcu_read(const emu_mcu *m, uint32_t addr, void *buf, size_t n);

/** A core register (UC_ARM_REG_*) of the part. */
uint32_t emu_mcu_reg(const emu_mcu *m, int reg);

/** The Cortex-M0 cycles of the instruction at `addr` as the model charges it (for a
 *  conditional branch: not taken; `taken` gets the taken cost), and its mnemonic; 0 and
 *  an empty mnemonic when the model has no timing for it (tests compare the table with
 *  tests/m0/emulator.py). @return the instruction's size (0: not decodable) */
unsigned emu_mcu_insn_cost(emu_mcu *m, uint32_t addr, unsigned *cycles, unsigned *taken,
                           char *mnemonic, size_t mlen);

/** SYSCLK's source as RCC_CFGR has it (SWS, PLLSRC: RM0091 §6.4.2): "HSI", "HSE", "HSI48",
 *  "PLL from HSI/2", "PLL from HSE", ...; *from_hse: SYSCLK comes from the crystal (directly or
 *  through the PLL). */
const char *emu_mcu_clock_source(const emu_mcu *m, bool *from_hse);

/** The bxCAN model (read only: for the closed loop's report). */
const emu_bxcan *emu_mcu_bxcan(const emu_mcu *m);

#endif /* HOST_SIM_EMU_MCU_H */

/* The STM32F042 port's internal interface and the status it keeps for a debugger or the
 * emulator (host_sim --controller-image reads these ELF symbols; docs/porting.md lists them).
 * Every field is a 32-bit word at the offset given, so a reader needs no compiler. */
#ifndef LOCOMATA_STM32F0_PORT_H
#define LOCOMATA_STM32F0_PORT_H

#include <stdbool.h>
#include <stdint.h>

#include "locomata/hal.h"

/** Layout version of both status structs (the first word of lm_stm32f0_status). */
#define LM_STM32F0_STATUS_LAYOUT 2u

/** How far main() got (lm_stm32f0_status.stage). */
typedef enum {
    LM_STM32F0_STAGE_RESET = 0,    /* .data/.bss set up, main() entered */
    LM_STM32F0_STAGE_CLOCK = 1,    /* clocks set up (see .clock) */
    LM_STM32F0_STAGE_CONFIG = 2,   /* configuration page read and accepted */
    LM_STM32F0_STAGE_CAN = 3,      /* bxCAN initialised, filters set, left init mode */
    LM_STM32F0_STAGE_WATCHDOG = 4, /* IWDG started */
    LM_STM32F0_STAGE_TICKING = 5,  /* SysTick started, waiting for the first tick */
    LM_STM32F0_STAGE_RUNNING = 6,  /* control time 0 reached: the node steps */
    LM_STM32F0_STAGE_HALTED = 7    /* stopped: see .halt */
} lm_stm32f0_stage;

/** Which clock the part runs on (lm_stm32f0_status.clock). */
typedef enum {
    LM_STM32F0_CLOCK_HSI8 = 0,        /* reset state / PLL failed: HSI 8 MHz, no PLL */
    LM_STM32F0_CLOCK_HSE_PLL48 = 1,   /* HSE 8 MHz crystal x 6 = 48 MHz (the design) */
    LM_STM32F0_CLOCK_HSI_PLL48 = 2    /* no HSERDY in time: HSI/2 x 12 = 48 MHz (fallback;
                                         HSI's +-1 % is outside CAN's tolerance over
                                         temperature: docs/porting.md) */
} lm_stm32f0_clock;

/** Why the node stopped (lm_stm32f0_status.halt; 0 while running). */
typedef enum {
    LM_STM32F0_HALT_NONE = 0,
    LM_STM32F0_HALT_CONFIG = 1,     /* bad configuration page: detail = lm_cfgpage_result */
    LM_STM32F0_HALT_BIT_TIMING = 2, /* no bit timing for the PCLK: detail = lm_bxcan_timing_err */
    LM_STM32F0_HALT_NODE_INIT = 3,  /* lm_ctrlnode_init refused the config: detail = lm_err */
    LM_STM32F0_HALT_ASSERT = 4,     /* lm_hal_assert_failed: see assert_file/assert_line */
    LM_STM32F0_HALT_FAULT = 5       /* an unexpected exception: detail = its number (IPSR) */
} lm_stm32f0_halt_reason;

/** Bounded waits that ran out (bits of lm_stm32f0_status.wait_timeouts). */
#define LM_STM32F0_WAIT_HSERDY    (1u << 0)  /* RCC_CR.HSERDY: fell back to HSI */
#define LM_STM32F0_WAIT_PLLRDY    (1u << 1)  /* RCC_CR.PLLRDY: stayed on HSI 8 MHz */
#define LM_STM32F0_WAIT_LATENCY   (1u << 2)  /* FLASH_ACR.LATENCY read back: stayed on HSI 8 MHz */
#define LM_STM32F0_WAIT_SWS       (1u << 3)  /* RCC_CFGR.SWS = PLL: stayed on HSI 8 MHz */
#define LM_STM32F0_WAIT_CAN_INIT  (1u << 4)  /* CAN_MSR.INAK = 1, SLAK = 0 on entering init */
#define LM_STM32F0_WAIT_CAN_RUN   (1u << 5)  /* CAN_MSR.INAK = 0 on leaving init (no 11
                                                recessive bits seen: no bus?); the node runs,
                                                its sends fail and it raises LM_FAULT_BUS_TX */
#define LM_STM32F0_WAIT_IWDG      (1u << 6)  /* IWDG_SR.PVU/RVU = 0 */

/** The node's status: ELF symbol `lm_stm32f0_status`, in .bss (zero at reset). */
typedef struct {
    uint32_t layout;          /*  0 LM_STM32F0_STATUS_LAYOUT once main() runs */
    uint32_t stage;           /*  4 lm_stm32f0_stage */
    uint32_t clock;           /*  8 lm_stm32f0_clock */
    uint32_t hclk_hz;         /* 12 HCLK = PCLK, Hz */
    uint32_t reset_flags;     /* 16 RCC_CSR bits 31:24 at boot (then cleared with RMVF) */
    uint32_t config;          /* 20 lm_cfgpage_result of the page */
    uint32_t gait_id;         /* 24 from the page (or the default) */
    uint32_t min_support_legs;/* 28 */
    uint32_t step_period_us;  /* 32 */
    uint32_t legs;            /* 36 k: the gait's legs, gives the filters */
    uint32_t btr;             /* 40 CAN_BTR written */
    uint32_t wait_timeouts;   /* 44 LM_STM32F0_WAIT_* bits */
    uint32_t halt;            /* 48 lm_stm32f0_halt */
    uint32_t halt_detail;     /* 52 */
    uint32_t steps;           /* 56 control steps run */
    uint32_t late_steps;      /* 60 steps that began one or more SysTicks after their time */
    uint32_t max_lag_ms;      /* 64 the largest such lag, SysTicks */
    uint32_t now_us;          /* 68 control time of the latest step */
    uint32_t assert_line;     /* 72 */
    uint32_t assert_file;     /* 76 address of the file name (a C string in flash) */
    uint32_t cycle_us;        /* 80 the node's cycle time (lm_ctrlnode.cycle_us) after the
                                    latest step: a SET_CYCLE or a gait change taken shows here */
} lm_stm32f0_node_status;

/** The bxCAN driver's counters: ELF symbol `lm_stm32f0_can`, in .bss. */
typedef struct {
    uint32_t tx_queued;       /*  0 frames lm_hal_can_send accepted */
    uint32_t tx_refused_full; /*  4 refused: the software queue (16) was full */
    uint32_t tx_refused_busoff; /* 8 refused: ESR.BOFF */
    uint32_t tx_refused_bad;  /* 12 refused: id > 0x7FF or dlc > 8, or the driver not running */
    uint32_t tx_ok;           /* 16 mailbox requests completed with TXOK */
    uint32_t tx_failed;       /* 20 completed without TXOK (aborted, or error with NART) */
    uint32_t tx_aborted;      /* 24 frames dropped at bus-off entry (mailboxes aborted + queue) */
    uint32_t tx_queue_len;    /* 28 the software queue's length, frames (16) */
    uint32_t rx_frames;       /* 32 frames taken from FIFO 0 into the ring */
    uint32_t rx_ring_full;    /* 36 frames dropped: the ring (31 frames) was full */
    uint32_t rx_dropped_other;/* 40 frames dropped: RTR or extended id (the filters pass neither) */
    uint32_t rx_ring_len;     /* 44 the ring's slots (32; it holds 31 frames) */
    uint32_t fifo_full;       /* 48 times RF0R.FULL0 was seen */
    uint32_t fifo_overrun;    /* 52 times RF0R.FOVR0 was seen (a frame was lost in hardware) */
    uint32_t ewg_entries;     /* 56 ESR.EWGF rising edges seen */
    uint32_t epv_entries;     /* 60 ESR.EPVF rising edges */
    uint32_t boff_entries;    /* 64 ESR.BOFF rising edges */
    uint32_t lec_events;      /* 68 last-error-code events (LEC set by the hardware) */
    uint32_t lec_last;        /* 72 the latest code: 1 stuff, 2 form, 3 ack, 4 bit recessive,
                                    5 bit dominant, 6 CRC */
    uint32_t esr;             /* 76 CAN_ESR at the latest error interrupt (TEC 23:16, REC 31:24) */
    uint32_t irqs;            /* 80 CEC_CAN interrupts taken */
} lm_stm32f0_can_status;

_Static_assert(sizeof(lm_stm32f0_node_status) == 84u, "status layout: offsets above");
_Static_assert(sizeof(lm_stm32f0_can_status) == 84u, "CAN status layout: offsets above");

extern volatile lm_stm32f0_node_status lm_stm32f0_status;
extern volatile lm_stm32f0_can_status lm_stm32f0_can;
/** SysTick interrupts since SysTick was enabled (ELF symbol `lm_stm32f0_ticks`). */
extern volatile uint32_t lm_stm32f0_ticks;

/* clock.c */
uint32_t lm_stm32f0_clock_init(void);  /* returns HCLK = PCLK in Hz */
void lm_stm32f0_systick_start(uint32_t hclk_hz);
void lm_stm32f0_iwdg_start(void);
void lm_stm32f0_iwdg_kick(void);

/* bxcan.c */
void lm_stm32f0_gpio_can_pins(void);
/** Brings the bxCAN up for a node with `legs` legs at PCLK pclk_hz; false (with the halt
 *  recorded) if no bit timing exists. */
bool lm_stm32f0_can_init(uint32_t pclk_hz, uint8_t legs);
lm_hal_port *lm_stm32f0_can_port(void);
void lm_stm32f0_can_irq(void);

/* main.c / startup.c */
_Noreturn void lm_stm32f0_halt(lm_stm32f0_halt_reason why, uint32_t detail);
void lm_stm32f0_record_wait_timeout(uint32_t bit);

/* PRIMASK critical sections (PM0215, "CPS" and "PRIMASK register"): short by rule, see bxcan.c */
static inline void lm_stm32f0_irq_off(void)
{
    __asm__ volatile("cpsid i" ::: "memory");
}
static inline void lm_stm32f0_irq_on(void)
{
    __asm__ volatile("cpsie i" ::: "memory");
}
static inline void lm_stm32f0_barrier(void)
{
    __asm__ volatile("" ::: "memory");
}

#endif /* LOCOMATA_STM32F0_PORT_H */

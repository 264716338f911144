/* The STM32F042's registers that the locomata port uses (and a few neighbouring bits, for
 * the reader).  Written from the reference manual RM0091 (STM32F0x1/x2/x8; section numbers as
 * in Rev 10: FLASH §3, RCC §7, GPIO §9, bxCAN §29 -- check the register's title if your
 * revision numbers differently), the Cortex-M0 programming manual PM0215 (§4 core
 * peripherals) and the STM32F042 datasheet DS10152 (memory map, alternate functions).  Each
 * block names where it comes from.  No vendor header (CMSIS, HAL) is used.
 *
 * Every peripheral register is a 32-bit word and the port only ever accesses it as a word
 * (a volatile uint32_t read or write, never a byte or half-word): the emulator's peripheral
 * models refuse narrower accesses. */
#ifndef LOCOMATA_STM32F042_H
#define LOCOMATA_STM32F042_H

#include <stdint.h>

/** A 32-bit memory-mapped register at absolute address a. */
#define LM_REG(a) (*(volatile uint32_t *)(uintptr_t)(a))

/* ---- memory map (DS10152 "Memory mapping"; RM0091 §2.2 "Memory organization") ---------- */
#define STM32_FLASH_BASE  0x08000000u  /* main flash, 32 KB (STM32F042x6) */
#define STM32_FLASH_SIZE  0x00008000u
#define STM32_FLASH_PAGE  0x00000400u  /* 1 KB pages (RM0091 §3.2 "Flash main features" / organization) */
#define STM32_SRAM_BASE   0x20000000u  /* SRAM, 6 KB */
#define STM32_SRAM_SIZE   0x00001800u
/* the node's configuration page: the last flash page (issue 16 contract) */
#define STM32_CONFIG_PAGE 0x08007C00u

/* ---- RCC: reset and clock control, 0x40021000 (RM0091 §7.4) ---------------------------- */
#define RCC_BASE      0x40021000u
#define RCC_CR        LM_REG(RCC_BASE + 0x00u)  /* §7.4.1 clock control register */
#define RCC_CR_HSION      (1u << 0)
#define RCC_CR_HSIRDY     (1u << 1)
#define RCC_CR_HSEON      (1u << 16)
#define RCC_CR_HSERDY     (1u << 17)
#define RCC_CR_HSEBYP     (1u << 18)
#define RCC_CR_CSSON      (1u << 19)
#define RCC_CR_PLLON      (1u << 24)
#define RCC_CR_PLLRDY     (1u << 25)
#define RCC_CFGR      LM_REG(RCC_BASE + 0x04u)  /* §7.4.2 clock configuration register */
#define RCC_CFGR_SW_MASK      (3u << 0)         /* system clock switch */
#define RCC_CFGR_SW_HSI       (0u << 0)
#define RCC_CFGR_SW_PLL       (2u << 0)
#define RCC_CFGR_SWS_MASK     (3u << 2)         /* system clock switch status */
#define RCC_CFGR_SWS_HSI      (0u << 2)
#define RCC_CFGR_SWS_PLL      (2u << 2)
#define RCC_CFGR_HPRE_MASK    (0xFu << 4)       /* AHB prescaler: 0xxx = /1 */
#define RCC_CFGR_PPRE_MASK    (7u << 8)         /* APB prescaler: 0xx = /1 */
#define RCC_CFGR_PLLSRC_MASK  (3u << 15)        /* PLL input (F04x: 2 bits) */
#define RCC_CFGR_PLLSRC_HSI_DIV2   (0u << 15)   /* 00: HSI/2 */
#define RCC_CFGR_PLLSRC_HSE_PREDIV (2u << 15)   /* 10: HSE/PREDIV */
#define RCC_CFGR_PLLMUL_MASK  (0xFu << 18)      /* PLL multiplication factor: x(n+2) */
#define RCC_CFGR_PLLMUL(x)    ((uint32_t)((x) - 2u) << 18)
#define RCC_APB1RSTR  LM_REG(RCC_BASE + 0x10u)  /* §7.4.5 APB peripheral reset register 1 */
#define RCC_APB1RSTR_CANRST (1u << 25)
#define RCC_AHBENR    LM_REG(RCC_BASE + 0x14u)  /* §7.4.6 AHB peripheral clock enable */
#define RCC_AHBENR_IOPAEN   (1u << 17)
#define RCC_APB1ENR   LM_REG(RCC_BASE + 0x1Cu)  /* §7.4.8 APB peripheral clock enable 1 */
#define RCC_APB1ENR_CANEN   (1u << 25)
#define RCC_CSR       LM_REG(RCC_BASE + 0x24u)  /* §7.4.10 control/status (reset flags, LSI) */
#define RCC_CSR_LSION       (1u << 0)
#define RCC_CSR_LSIRDY      (1u << 1)
#define RCC_CSR_RMVF        (1u << 24)          /* write 1: clear the reset flags */
#define RCC_CSR_RESET_FLAGS (0xFEu << 24)       /* OBLRSTF PINRSTF PORRSTF SFTRSTF IWDGRSTF WWDGRSTF LPWRRSTF */
#define RCC_CSR_IWDGRSTF    (1u << 29)
#define RCC_CFGR2     LM_REG(RCC_BASE + 0x2Cu)  /* §7.4.12 clock configuration register 2 */
#define RCC_CFGR2_PREDIV_MASK (0xFu << 0)       /* 0000: PREDIV input /1 */

/* ---- FLASH interface, 0x40022000 (RM0091 §3.5) ------------------------------------------ */
#define FLASH_IF_BASE 0x40022000u
#define FLASH_ACR     LM_REG(FLASH_IF_BASE + 0x00u) /* §3.5.1 flash access control register */
#define FLASH_ACR_LATENCY_MASK (7u << 0)  /* 000: 0 WS (SYSCLK <= 24 MHz), 001: 1 WS (24 < SYSCLK <= 48) */
#define FLASH_ACR_LATENCY_1WS  (1u << 0)
#define FLASH_ACR_PRFTBE       (1u << 4)  /* prefetch buffer enable */
#define FLASH_ACR_PRFTBS       (1u << 5)  /* prefetch buffer status (read only) */

/* ---- GPIOA, 0x48000000 (RM0091 §9.4; alternate functions: DS10152 Table 14) -------------- */
#define GPIOA_BASE    0x48000000u
#define GPIOA_MODER   LM_REG(GPIOA_BASE + 0x00u)  /* §9.4.1 mode: 2 bits per pin, 10 = AF */
#define GPIOA_OSPEEDR LM_REG(GPIOA_BASE + 0x08u)  /* §9.4.3 speed: 2 bits per pin, 11 = high */
#define GPIOA_PUPDR   LM_REG(GPIOA_BASE + 0x0Cu)  /* §9.4.4 pull-up/down: 2 bits per pin, 01 = up */
#define GPIOA_AFRH    LM_REG(GPIOA_BASE + 0x24u)  /* §9.4.10 AF of pins 8..15: 4 bits per pin */
#define GPIO_MODE_AF  2u
#define GPIO_SPEED_HIGH 3u
#define GPIO_PULL_UP  1u
#define GPIO_AF4_CAN  4u                          /* DS10152 Table 14: PA11 CAN_RX, PA12 CAN_TX = AF4 */

/* ---- IWDG: independent watchdog, 0x40003000 (RM0091 "Independent watchdog (IWDG)", IWDG registers) */
#define IWDG_BASE     0x40003000u
#define IWDG_KR       LM_REG(IWDG_BASE + 0x00u)  /* IWDG_KR, key register */
#define IWDG_KEY_RELOAD 0xAAAAu
#define IWDG_KEY_ACCESS 0x5555u                  /* enable writes to PR and RLR */
#define IWDG_KEY_START  0xCCCCu
#define IWDG_PR       LM_REG(IWDG_BASE + 0x04u)  /* IWDG_PR, prescaler: 0 = /4 ... 6 = /256 */
#define IWDG_RLR      LM_REG(IWDG_BASE + 0x08u)  /* IWDG_RLR, reload value, 12 bits */
#define IWDG_SR       LM_REG(IWDG_BASE + 0x0Cu)  /* IWDG_SR, status */
#define IWDG_SR_PVU     (1u << 0)                /* prescaler value update in progress */
#define IWDG_SR_RVU     (1u << 1)                /* reload value update in progress */

/* ---- bxCAN, 0x40006400 (RM0091 §29.9, register map §29.9.5) ---------------------------- */
#define CAN_BASE      0x40006400u
#define CAN_MCR       LM_REG(CAN_BASE + 0x000u)  /* §29.9.2 master control register */
#define CAN_MCR_INRQ      (1u << 0)    /* initialization request */
#define CAN_MCR_SLEEP     (1u << 1)    /* sleep mode request (set after reset) */
#define CAN_MCR_TXFP      (1u << 2)    /* transmit FIFO priority: 1 = by request order */
#define CAN_MCR_RFLM      (1u << 3)    /* receive FIFO locked mode */
#define CAN_MCR_NART      (1u << 4)    /* no automatic retransmission */
#define CAN_MCR_AWUM      (1u << 5)    /* automatic wakeup mode */
#define CAN_MCR_ABOM      (1u << 6)    /* automatic bus-off management */
#define CAN_MCR_TTCM      (1u << 7)    /* time triggered communication mode */
#define CAN_MCR_RESET     (1u << 15)   /* bxCAN software master reset */
#define CAN_MCR_DBF       (1u << 16)   /* debug freeze */
#define CAN_MSR       LM_REG(CAN_BASE + 0x004u)  /* §29.9.2 master status register */
#define CAN_MSR_INAK      (1u << 0)    /* initialization acknowledge */
#define CAN_MSR_SLAK      (1u << 1)    /* sleep acknowledge */
#define CAN_MSR_ERRI      (1u << 2)    /* error interrupt (write 1 to clear) */
#define CAN_MSR_WKUI      (1u << 3)
#define CAN_MSR_SLAKI     (1u << 4)
#define CAN_TSR       LM_REG(CAN_BASE + 0x008u)  /* §29.9.2 transmit status register */
#define CAN_TSR_RQCP(m)   (1u << (8u * (m)))        /* request completed, mailbox m (write 1 to clear) */
#define CAN_TSR_TXOK(m)   (1u << (8u * (m) + 1u))   /* transmission OK */
#define CAN_TSR_ALST(m)   (1u << (8u * (m) + 2u))   /* arbitration lost */
#define CAN_TSR_TERR(m)   (1u << (8u * (m) + 3u))   /* transmission error */
#define CAN_TSR_ABRQ(m)   (1u << (8u * (m) + 7u))   /* abort request */
#define CAN_TSR_RQCP_ALL  (CAN_TSR_RQCP(0) | CAN_TSR_RQCP(1) | CAN_TSR_RQCP(2))
#define CAN_TSR_CODE_SHIFT 24u                      /* CODE[1:0]: number of the next free mailbox */
#define CAN_TSR_TME(m)    (1u << (26u + (m)))       /* transmit mailbox m empty */
#define CAN_TSR_TME_ALL   (CAN_TSR_TME(0) | CAN_TSR_TME(1) | CAN_TSR_TME(2))
#define CAN_RF0R      LM_REG(CAN_BASE + 0x00Cu)  /* §29.9.2 receive FIFO 0 register */
#define CAN_RFR_FMP_MASK  (3u << 0)    /* FIFO message pending: 0..3 */
#define CAN_RFR_FULL      (1u << 3)    /* FIFO full (write 1 to clear) */
#define CAN_RFR_FOVR      (1u << 4)    /* FIFO overrun (write 1 to clear) */
#define CAN_RFR_RFOM      (1u << 5)    /* release FIFO output mailbox */
#define CAN_IER       LM_REG(CAN_BASE + 0x014u)  /* §29.9.2 interrupt enable register */
#define CAN_IER_TMEIE     (1u << 0)    /* transmit mailbox empty (RQCPx set) */
#define CAN_IER_FMPIE0    (1u << 1)    /* FIFO 0 message pending */
#define CAN_IER_FFIE0     (1u << 2)    /* FIFO 0 full */
#define CAN_IER_FOVIE0    (1u << 3)    /* FIFO 0 overrun */
#define CAN_IER_EWGIE     (1u << 8)    /* error warning */
#define CAN_IER_EPVIE     (1u << 9)    /* error passive */
#define CAN_IER_BOFIE     (1u << 10)   /* bus-off */
#define CAN_IER_LECIE     (1u << 11)   /* last error code */
#define CAN_IER_ERRIE     (1u << 15)   /* error interrupt (gates the four above) */
#define CAN_ESR       LM_REG(CAN_BASE + 0x018u)  /* §29.9.2 error status register */
#define CAN_ESR_EWGF      (1u << 0)    /* error warning flag (TEC or REC >= 96) */
#define CAN_ESR_EPVF      (1u << 1)    /* error passive flag (TEC or REC > 127) */
#define CAN_ESR_BOFF      (1u << 2)    /* bus-off flag (TEC > 255) */
#define CAN_ESR_LEC_SHIFT 4u           /* LEC[2:0]: last error code, rw; 7 = set by software */
#define CAN_ESR_LEC_MASK  (7u << 4)
#define CAN_ESR_TEC_SHIFT 16u          /* TEC[7:0] */
#define CAN_ESR_REC_SHIFT 24u          /* REC[7:0] */
#define CAN_BTR       LM_REG(CAN_BASE + 0x01Cu)  /* §29.9.2 bit timing register (writable in init mode only) */
#define CAN_BTR_BRP_SHIFT 0u           /* BRP[9:0]:  tq = (BRP+1) x tPCLK */
#define CAN_BTR_TS1_SHIFT 16u          /* TS1[3:0]:  tBS1 = tq x (TS1+1) */
#define CAN_BTR_TS2_SHIFT 20u          /* TS2[2:0]:  tBS2 = tq x (TS2+1) */
#define CAN_BTR_SJW_SHIFT 24u          /* SJW[1:0]:  tRJW = tq x (SJW+1) */
#define CAN_BTR_LBKM      (1u << 30)   /* loop back mode */
#define CAN_BTR_SILM      (1u << 31)   /* silent mode */
/* transmit mailboxes m = 0..2 (§29.9.3) */
#define CAN_TIR(m)    LM_REG(CAN_BASE + 0x180u + 0x10u * (m))  /* identifier */
#define CAN_TDTR(m)   LM_REG(CAN_BASE + 0x184u + 0x10u * (m))  /* data length and time stamp */
#define CAN_TDLR(m)   LM_REG(CAN_BASE + 0x188u + 0x10u * (m))  /* data bytes 0..3 (byte 0 in bits 7:0) */
#define CAN_TDHR(m)   LM_REG(CAN_BASE + 0x18Cu + 0x10u * (m))  /* data bytes 4..7 */
#define CAN_TIR_TXRQ      (1u << 0)    /* transmit mailbox request */
#define CAN_TIR_RTR       (1u << 1)
#define CAN_TIR_IDE       (1u << 2)
#define CAN_TIR_STID_SHIFT 21u         /* STID[10:0] in bits 31:21 */
#define CAN_TDTR_DLC_MASK 0xFu
/* receive FIFO 0 output mailbox (§29.9.3) */
#define CAN_RI0R      LM_REG(CAN_BASE + 0x1B0u)  /* identifier */
#define CAN_RDT0R     LM_REG(CAN_BASE + 0x1B4u)  /* data length, filter match index, time stamp */
#define CAN_RDL0R     LM_REG(CAN_BASE + 0x1B8u)  /* data bytes 0..3 */
#define CAN_RDH0R     LM_REG(CAN_BASE + 0x1BCu)  /* data bytes 4..7 */
#define CAN_RIR_RTR       (1u << 1)
#define CAN_RIR_IDE       (1u << 2)
#define CAN_RIR_STID_SHIFT 21u
#define CAN_RDTR_DLC_MASK 0xFu
/* filters (§29.9.4): 14 banks on the F042 */
#define CAN_FMR       LM_REG(CAN_BASE + 0x200u)  /* filter master register */
#define CAN_FMR_FINIT     (1u << 0)    /* filter init mode: filters inactive, banks writable */
#define CAN_FM1R      LM_REG(CAN_BASE + 0x204u)  /* filter mode: bit i = 1 bank i in identifier list mode */
#define CAN_FS1R      LM_REG(CAN_BASE + 0x20Cu)  /* filter scale: bit i = 0 dual 16-bit */
#define CAN_FFA1R     LM_REG(CAN_BASE + 0x214u)  /* FIFO assignment: bit i = 0 FIFO 0 */
#define CAN_FA1R      LM_REG(CAN_BASE + 0x21Cu)  /* filter activation */
#define CAN_FR1(i)    LM_REG(CAN_BASE + 0x240u + 8u * (i))  /* bank i register 1 */
#define CAN_FR2(i)    LM_REG(CAN_BASE + 0x244u + 8u * (i))  /* bank i register 2 */
#define CAN_FILTER_BANKS 14u

/* ---- Cortex-M0 system peripherals (PM0215 §4) ------------------------------------------ */
#define SYST_CSR      LM_REG(0xE000E010u)  /* §4.4.1 SysTick control and status */
#define SYST_CSR_ENABLE    (1u << 0)
#define SYST_CSR_TICKINT   (1u << 1)
#define SYST_CSR_CLKSOURCE (1u << 2)       /* 1 = processor clock (HCLK), 0 = HCLK/8 */
#define SYST_CSR_COUNTFLAG (1u << 16)
#define SYST_RVR      LM_REG(0xE000E014u)  /* §4.4.2 reload value, 24 bits */
#define SYST_CVR      LM_REG(0xE000E018u)  /* §4.4.3 current value (any write clears it) */
#define NVIC_ISER     LM_REG(0xE000E100u)  /* §4.2.2 interrupt set-enable */
#define NVIC_ICER     LM_REG(0xE000E180u)  /* §4.2.3 interrupt clear-enable */
#define NVIC_ICPR     LM_REG(0xE000E280u)  /* §4.2.5 interrupt clear-pending */

/* ---- interrupt numbers (RM0091 "Interrupts and events", vector table, STM32F04x column) -- */
#define IRQ_CEC_CAN   30u   /* HDMI-CEC and bxCAN: all four CAN interrupt lines, vector 16+30 */
#define IRQ_COUNT     32u

#endif /* LOCOMATA_STM32F042_H */

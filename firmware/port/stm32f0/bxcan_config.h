/* The bxCAN port's pure parts: the bit-timing calculation and the acceptance-filter layout.
 * No register access: these compile for the image (firmware/port/stm32f0/) and for the unit
 * tests on the host and on the emulated Cortex-M0 (tests/unit/test_stm32f0_*.c).
 * The register formats are RM0091's: BTR §29.9.2, filter banks §29.7.4 and §29.9.4. */
#ifndef LOCOMATA_STM32F0_BXCAN_CONFIG_H
#define LOCOMATA_STM32F0_BXCAN_CONFIG_H

#include <stdbool.h>
#include <stdint.h>

/* ---- bit timing (RM0091 §29.7.7 "Bit timing") ------------------------------------------
 * A bit is 1 + BS1 + BS2 time quanta: SYNC_SEG (1 tq), BS1 = PROP_SEG + PHASE_SEG1
 * (1..16 tq), BS2 = PHASE_SEG2 (1..8 tq); the sample point is at the end of BS1.
 * tq = (BRP + 1) / PCLK with BRP 0..1023.  SJW (resynchronization jump width) 1..4 tq, and
 * never more than BS2 or BS1 (ISO 11898-1: SJW <= min(PHASE_SEG1, PHASE_SEG2)). */
#define LM_BXCAN_BS1_MAX 16u
#define LM_BXCAN_BS2_MAX 8u
#define LM_BXCAN_SJW_MAX 4u
#define LM_BXCAN_BRP_MAX 1024u  /* prescaler (BRP + 1) */
#define LM_BXCAN_TQ_MIN 8u      /* fewest quanta per bit tried (CAN controllers: 8..25) */
#define LM_BXCAN_TQ_MAX 25u     /* 1 + 16 + 8 */

typedef struct {
    uint32_t pclk_hz;           /* the bxCAN's clock (APB, PCLK) */
    uint32_t bitrate;           /* wanted bit rate, bit/s: met exactly or refused */
    uint16_t sample_permille;   /* wanted sample point, per mille of the bit (e.g. 875) */
    uint16_t sample_tol_permille; /* refused if the best sample point is further away */
    uint8_t sjw_tq;             /* wanted resynchronization jump width, 1..4 tq */
} lm_bxcan_timing_req;

typedef struct {
    uint16_t prescaler;         /* BRP + 1: PCLK periods per tq */
    uint8_t tq_per_bit;         /* 1 + bs1 + bs2 */
    uint8_t bs1;                /* tq */
    uint8_t bs2;                /* tq */
    uint8_t sjw;                /* tq */
    uint16_t sample_permille;   /* achieved sample point (1 + bs1) / tq_per_bit, rounded */
    uint32_t bitrate;           /* achieved bit rate (= the request) */
    uint32_t btr;               /* CAN_BTR value: BRP, TS1 = bs1-1, TS2 = bs2-1, SJW = sjw-1;
                                   LBKM = SILM = 0 (normal mode) */
} lm_bxcan_timing;

typedef enum {
    LM_BXCAN_TIMING_OK = 0,
    LM_BXCAN_TIMING_BAD_ARG = 1,      /* pclk or bit rate 0, sample point not in 500..950 ‰,
                                          SJW not 1..4 */
    LM_BXCAN_TIMING_NO_DIVISOR = 2,   /* no prescaler x (8..25 tq) divides PCLK / bit rate */
    LM_BXCAN_TIMING_SAMPLE_POINT = 3  /* exact rates exist but none within the tolerance */
} lm_bxcan_timing_err;

/**
 * Chooses the bit timing: among prescalers 1..1024 and 8..25 tq per bit that give exactly
 * the wanted bit rate, the BS1/BS2 split whose sample point is nearest the wanted one
 * (BS1 <= 16, 1 <= BS2 <= 8, SJW <= BS2); ties go to more tq per bit (finer resynchronization),
 * then to the later sample point.  *out is written only on LM_BXCAN_TIMING_OK.
 */
lm_bxcan_timing_err lm_bxcan_bit_timing(const lm_bxcan_timing_req *req, lm_bxcan_timing *out);

/* ---- acceptance filters (RM0091 §29.7.4 "Identifier filtering") -------------------------
 * 16-bit scale, identifier-list mode: each bank holds four 16-bit identifiers, each
 * STID[10:0] << 5 | RTR << 4 | IDE << 3 | EXID[17:15] (Figure 290 "Filter bank scale
 * configuration"); FR1 bits 15:0 slot 0, 31:16 slot 1; FR2 bits 15:0 slot 2, 31:16 slot 3.
 * The ids: the ones the controller node takes (can_proto.h, ctrlnode.h): CTRL_CMD 0x010,
 * then FAULT 0x080+n, LEG_FB 0x180+n and HEARTBEAT 0x700+n for legs n = 1..k, in that
 * order (ascending); the last bank's unused slots repeat the last id (0x700+k), since a
 * slot cannot be left empty in list mode (a zero would accept id 0x000). */
#define LM_BXCAN_FILTER_IDS_MAX 25u  /* 1 + 3 x 8 legs */

typedef struct {
    uint8_t banks;                    /* banks used, 0..13 from bank 0 */
    uint8_t ids;                      /* distinct ids, 1 + 3k, in slots 0..ids-1 */
    uint32_t fr1[14];                 /* CAN_FiR1 of bank i (0 beyond `banks`) */
    uint32_t fr2[14];                 /* CAN_FiR2 */
    uint32_t fm1r;                    /* CAN_FM1R: 1 (list mode) for each used bank */
    uint32_t fs1r;                    /* CAN_FS1R: 0 (dual 16-bit) */
    uint32_t ffa1r;                   /* CAN_FFA1R: 0 (FIFO 0) */
    uint32_t fa1r;                    /* CAN_FA1R: 1 for each used bank */
} lm_bxcan_filters;

/** 16-bit filter slot value of a standard data frame with identifier id (RTR = IDE = 0). */
uint16_t lm_bxcan_filter_slot(uint16_t id);

/** The filter banks for a controller node with k legs (1..8); false (and *out untouched) for
 *  any other k. */
bool lm_bxcan_filters_for_legs(uint8_t legs, lm_bxcan_filters *out);

#endif /* LOCOMATA_STM32F0_BXCAN_CONFIG_H */

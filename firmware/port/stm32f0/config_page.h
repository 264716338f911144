/* The controller node's configuration page (the last flash page, 0x08007C00): its format
 * (docs/porting.md "The configuration page", written by scripts/stm32f0_config.py) and its
 * pure parser.  No register access: compiled for the image and for the unit tests.
 *
 *   offset 0  uint32 magic = 0x46434D4C ("LMCF" in memory order), little-endian
 *   offset 4  uint8  version = 1
 *   offset 5  uint8  gait_id           firmware catalog id (controller: synchronous, cycle 0)
 *   offset 6  uint8  min_support_legs  lm_ctrlnode_config.min_support_legs, 0..8
 *   offset 7  uint8  reserved = 0
 *   offset 8  uint32 step_period_us    control step period: a multiple of 1000, 1000..20000
 *   offset 12 uint32 crc32 of bytes 0..11 (IEEE 802.3, reflected, as zlib.crc32)
 *
 * All 16 bytes 0xFF (an erased page): the defaults (gait 0, min_support_legs 0, 1000 us).
 * Anything else that does not check is refused: the node must not run with a wrong config. */
#ifndef LOCOMATA_STM32F0_CONFIG_PAGE_H
#define LOCOMATA_STM32F0_CONFIG_PAGE_H

#include <stdint.h>

#define LM_CFGPAGE_SIZE 16u
#define LM_CFGPAGE_MAGIC 0x46434D4Cu
#define LM_CFGPAGE_VERSION 1u
#define LM_CFGPAGE_STEP_MIN_US 1000u
#define LM_CFGPAGE_STEP_MAX_US 20000u
#define LM_CFGPAGE_STEP_UNIT_US 1000u  /* the SysTick period */
#define LM_CFGPAGE_SUPPORT_MAX 8u      /* LM_GAIT_MAX_LEGS */

typedef struct {
    uint8_t gait_id;
    uint8_t min_support_legs;
    uint32_t step_period_us;
} lm_cfgpage;

/** What the parser found; the value is recorded in the port's status struct. */
typedef enum {
    LM_CFGPAGE_OK = 0,          /* a valid page */
    LM_CFGPAGE_ERASED = 1,      /* all 0xFF: the defaults */
    LM_CFGPAGE_BAD_MAGIC = 2,
    LM_CFGPAGE_BAD_VERSION = 3,
    LM_CFGPAGE_BAD_CRC = 4,
    LM_CFGPAGE_BAD_RESERVED = 5,
    LM_CFGPAGE_BAD_GAIT = 6,    /* gait_id >= the catalog's count */
    LM_CFGPAGE_BAD_SUPPORT = 7, /* min_support_legs > 8 */
    LM_CFGPAGE_BAD_STEP = 8     /* step_period_us not a multiple of 1000 in 1000..20000 */
} lm_cfgpage_result;

/** CRC-32 (IEEE 802.3: polynomial 0x04C11DB7 reflected = 0xEDB88320, initial value and final
 *  xor 0xFFFFFFFF), as zlib.crc32; check value: "123456789" -> 0xCBF43926. */
uint32_t lm_cfgpage_crc32(const uint8_t *data, uint32_t len);

/**
 * Parses the page's first 16 bytes.  Checks in this order: erased, magic, version, CRC,
 * reserved byte, gait_id < gait_count, min_support_legs, step period.  On OK and ERASED
 * *out holds the configuration (the defaults for ERASED); otherwise it is untouched.
 */
lm_cfgpage_result lm_cfgpage_parse(const uint8_t page[LM_CFGPAGE_SIZE], uint8_t gait_count,
                                   lm_cfgpage *out);

#endif /* LOCOMATA_STM32F0_CONFIG_PAGE_H */

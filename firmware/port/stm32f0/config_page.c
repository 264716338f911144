/* The configuration page parser (config_page.h): pure, no register access, no float. */
#include "config_page.h"

#include <stdbool.h>
#include <stddef.h>

uint32_t lm_cfgpage_crc32(const uint8_t *data, uint32_t len)
{
    uint32_t crc = 0xFFFFFFFFu;
    for (uint32_t i = 0u; i < len; i++) {
        crc ^= data[i];
        for (unsigned b = 0u; b < 8u; b++) {
            crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
        }
    }
    return crc ^ 0xFFFFFFFFu;
}

static uint32_t le32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) |
           ((uint32_t)p[3] << 24);
}

lm_cfgpage_result lm_cfgpage_parse(const uint8_t page[LM_CFGPAGE_SIZE], uint8_t gait_count,
                                   lm_cfgpage *out)
{
    bool erased = true;
    for (unsigned i = 0u; i < LM_CFGPAGE_SIZE; i++) {
        erased = erased && page[i] == 0xFFu;
    }
    if (erased) {
        out->gait_id = 0u;
        out->min_support_legs = 0u;
        out->step_period_us = LM_CFGPAGE_STEP_MIN_US;
        return LM_CFGPAGE_ERASED;
    }
    if (le32(&page[0]) != LM_CFGPAGE_MAGIC) {
        return LM_CFGPAGE_BAD_MAGIC;
    }
    if (page[4] != LM_CFGPAGE_VERSION) {
        return LM_CFGPAGE_BAD_VERSION;
    }
    if (lm_cfgpage_crc32(page, 12u) != le32(&page[12])) {
        return LM_CFGPAGE_BAD_CRC;
    }
    if (page[7] != 0u) {
        return LM_CFGPAGE_BAD_RESERVED;
    }
    if (page[5] >= gait_count) {
        return LM_CFGPAGE_BAD_GAIT;
    }
    if (page[6] > LM_CFGPAGE_SUPPORT_MAX) {
        return LM_CFGPAGE_BAD_SUPPORT;
    }
    const uint32_t step = le32(&page[8]);
    if (step < LM_CFGPAGE_STEP_MIN_US || step > LM_CFGPAGE_STEP_MAX_US ||
        step % LM_CFGPAGE_STEP_UNIT_US != 0u) {
        return LM_CFGPAGE_BAD_STEP;
    }
    out->gait_id = page[5];
    out->min_support_legs = page[6];
    out->step_period_us = step;
    return LM_CFGPAGE_OK;
}

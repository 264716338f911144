/* Shared test builders: see test_build.h. */
#include "test_build.h"

#include <string.h>

lm_gait test_gait_table(uint8_t legs, uint8_t rows, const lm_row *row, const uint32_t *duration)
{
    lm_gait g;
    memset(&g, 0, sizeof g);
    g.legs = legs;
    g.rows = rows;
    for (unsigned r = 0; r < rows && r < LM_GAIT_MAX_ROWS; r++) {
        g.row[r] = row[r];
        g.duration[r] = duration[r];
    }
    return g;
}

static lm_sync_config sync_cfg;

const lm_sync_config *test_sync_cycle(uint32_t cycle_us)
{
    lm_sync_default_config(&sync_cfg, cycle_us);
    return &sync_cfg;
}

const lm_sync_config *test_sync_tick(uint32_t tick_us)
{
    lm_sync_default_config(&sync_cfg, 0u);
    sync_cfg.tick_us = tick_us;
    return &sync_cfg;
}

lm_leg_feedback test_fb_level(unsigned level)
{
    lm_leg_feedback f;
    memset(&f, 0, sizeof f);
    f.h1 = level >= 1u;
    f.h2 = level >= 2u;
    f.h3 = level >= 3u;
    f.knee_lowered = true;
    f.contact = true;
    return f;
}

/**
 * @file test_build.h
 * @brief Small builders shared by the Unity tests: a gait table from arrays, the settings of
 *        a synchronous controller, and leg feedback for a foot on the ground with the hip at a
 *        given h-bit level.
 */
#ifndef LOCOMATA_TEST_BUILD_H
#define LOCOMATA_TEST_BUILD_H

#include <stdint.h>

#include "locomata/gait.h"
#include "locomata/leg.h"
#include "locomata/sync.h"

/** A table of `legs` legs and `rows` rows (at most LM_GAIT_MAX_ROWS are copied); the rest 0. */
lm_gait test_gait_table(uint8_t legs, uint8_t rows, const lm_row *row, const uint32_t *duration);

/**
 * Settings of a synchronous controller: the defaults (lm_sync_default_config) with the cycle
 * time `cycle_us`, or with cycle 0 and `tick_us` per tick.  The result lives in static
 * storage until the next call of either.
 */
const lm_sync_config *test_sync_cycle(uint32_t cycle_us);
const lm_sync_config *test_sync_tick(uint32_t tick_us);

/** Feedback of a supporting leg (knee lowered, contact) whose hip has set h1..h`level`. */
lm_leg_feedback test_fb_level(unsigned level);

#endif /* LOCOMATA_TEST_BUILD_H */

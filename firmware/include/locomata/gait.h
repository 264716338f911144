/**
 * @file gait.h
 * @brief McGhee's gait theory, exact and in integers: gait tables {G, t}, Definition 3
 *        validation, canonical form (Definition 4), Theorem 3 both ways, and the properties
 *        connected / singular (Definitions 13-14, Theorem 4), Markov (Definition 15),
 *        regular (Definition 10) and symmetric (Definitions 11-12).
 *
 * Conventions (docs/theory.md):
 *  - k legs, 1 <= k <= LM_GAIT_MAX_LEGS, numbered 1..k; leg i is bit (i-1) of a row.
 *  - A row bit is the leg's output state m: 0 = support (foot down), 1 = transfer (raised).
 *  - n rows, 1 <= n <= 2k (Theorem 2); row r lasts duration[r] > 0 ticks; the first row
 *    follows the last (the gait is periodic).
 *  - Phases are measured from leg 1's 1-to-0 transition (Definition 8); in canonical form
 *    that transition happens at the start of row 0.
 *
 * No heap, no floating point: fractions are pairs of integers in lowest terms.
 */
#ifndef LOCOMATA_GAIT_H
#define LOCOMATA_GAIT_H

#include <stdbool.h>
#include <stdint.h>

#include "locomata/err.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Most legs a gait table holds. */
#define LM_GAIT_MAX_LEGS 8u
/** Most rows a gait table holds (Theorem 2: 2k). */
#define LM_GAIT_MAX_ROWS (2u * LM_GAIT_MAX_LEGS)

/** A row of a gait matrix: bit (i-1) is leg i's state, 1 = transfer. */
typedef uint8_t lm_row;

/** A gait realization {G, t} (Definition 6). */
typedef struct {
    uint8_t legs;                            /**< k, 1..8 */
    uint8_t rows;                            /**< n, 1..2k */
    lm_row row[LM_GAIT_MAX_ROWS];            /**< G, row r = bitmask of raised legs */
    uint32_t duration[LM_GAIT_MAX_ROWS];     /**< t, ticks, each > 0 */
} lm_gait;

/** Where a validation error was found (row and/or leg, 1-based leg number; 0 = n/a). */
typedef struct {
    uint8_t row;   /**< row index 0..n-1 the error concerns (for EQUAL_NEIGHBOURS: the later row) */
    uint8_t leg;   /**< leg number 1..k the error concerns, 0 if none */
} lm_gait_where;

/** An exact non-negative fraction num/den in lowest terms, den > 0. */
typedef struct {
    uint32_t num;
    uint32_t den;
} lm_frac;

/** A gait formula g (Definition 9, equation 4). phi[0] is leg 1's phase and is always 0/1. */
typedef struct {
    uint8_t legs;                        /**< k */
    lm_frac beta[LM_GAIT_MAX_LEGS];      /**< beta_1..beta_k, each in (0,1) */
    lm_frac phi[LM_GAIT_MAX_LEGS];       /**< phi_1 = 0, phi_2..phi_k, each in [0,1) */
} lm_formula;

/**
 * Check a table against Definition 3 (and Definition 5: t_i > 0).
 * @param where if not NULL, receives the row/leg at fault
 * @return LM_OK or the first error found, in this order of checks: LM_E_LEGS_RANGE,
 *         LM_E_ROWS_RANGE, LM_E_ROW_BITS, LM_E_ZERO_DURATION, LM_E_EQUAL_NEIGHBOURS,
 *         LM_E_LEG_NEVER_CHANGES, LM_E_LEG_CHANGES_TWICE.
 */
lm_err lm_gait_validate(const lm_gait *g, lm_gait_where *where);

/** True when g is in canonical form: row 0 has leg 1 = 0 and row n-1 has leg 1 = 1. */
bool lm_gait_is_canonical(const lm_gait *g);

/**
 * Rotate the rows (and durations) of a valid table into canonical form (Definition 4).
 * `out` may equal `in`.
 */
lm_err lm_gait_canonicalize(const lm_gait *in, lm_gait *out);

/** Cycle time tau = sum of durations (equation 1), ticks. LM_E_OVERFLOW past UINT32_MAX. */
lm_err lm_gait_cycle_ticks(const lm_gait *g, uint32_t *tau);

/**
 * Theorem 3, table -> formula: duty factors beta_i = tau0_i / tau (equation 2) and phases
 * phi_i = d_i / tau (equation 3), exact and reduced.  Works on any valid table (canonical or not).
 */
lm_err lm_gait_to_formula(const lm_gait *g, lm_formula *f, uint32_t *tau_ticks);

/**
 * Theorem 3, formula + cycle time -> canonical table.
 * @return LM_E_BAD_FORMULA for a beta outside (0,1) or phi outside [0,1);
 *         LM_E_NOT_REPRESENTABLE when some beta_i*tau or phi_i*tau is not a whole number of ticks.
 */
lm_err lm_gait_from_formula(const lm_formula *f, uint32_t tau_ticks, lm_gait *out);

/** Definition 14: every row differs from the next in exactly one leg (first follows last). */
bool lm_gait_is_connected(const lm_gait *g);

/** Theorem 4: a gait is singular if and only if it is not connected. */
bool lm_gait_is_singular(const lm_gait *g);

/**
 * The fewest legs in support (state 0) in any row of the gait: the feet on the ground in its
 * worst row.  A row with fewer than three feet down has no support polygon, so no static
 * stability margin on any machine (McGhee & Frank 1968); a statically walking machine refuses
 * such a gait (lm_ctrlnode_config.min_support_legs).
 * @param row if not NULL, receives the index of the first row with that few feet down.
 * @return the number of legs in support, 0..k; 0 for an invalid gait (and *row = 0).
 */
uint8_t lm_gait_min_support(const lm_gait *g, uint8_t *row);

/**
 * Definition 15: every state that appears as a row has a unique predecessor.
 * @param witness if not NULL and the gait is not Markov, receives a state with two different
 *                predecessors (the first such row from the top).
 */
bool lm_gait_is_markov(const lm_gait *g, lm_row *witness);

/**
 * Successor function of a Markov gait: the state that follows `state`.
 * @retval LM_E_NOT_MARKOV  the gait is not Markov
 * @retval LM_E_NOT_A_ROW   `state` never occurs in the gait
 */
lm_err lm_gait_markov_next(const lm_gait *g, lm_row state, lm_row *next);

/**
 * The same realization up to the unit of time: the same legs and rows, row for row, and
 * durations in the same proportion (t_a[r] * t_b[0] == t_b[r] * t_a[0], exact in 64 bits).
 * False if either is NULL.  Compare canonical tables to ignore where the cycle starts.
 */
bool lm_gait_same_realization(const lm_gait *a, const lm_gait *b);

/** Definition 10 for this realization: every leg has the same duty factor. */
bool lm_gait_is_regular(const lm_gait *g);

/**
 * Definitions 11-12 for this realization: the legs can be partitioned into pairs with equal
 * duty factor and phase difference exactly 1/2 (any pairing, not only (1,2),(3,4)).
 * @param partner if not NULL and symmetric, partner[i] = leg number (1-based) paired with
 *                leg i+1, for i < k.
 */
bool lm_gait_is_symmetric(const lm_gait *g, uint8_t partner[LM_GAIT_MAX_LEGS]);

#ifdef __cplusplus
}
#endif

#endif /* LOCOMATA_GAIT_H */

/**
 * @file leg.h
 * @brief The leg model shared by controllers, leg nodes, the codec and the simulator.
 *
 * Each leg has a hip and a knee, each driven by a three-state actuator (paper, section
 * "Algorithmic control of connected gaits"): 0 locked, 1 forward rotation, 2 rearward rotation.
 *
 * Hip feedback bits, exactly as the paper defines them: h1 = h2 = h3 = 0 at the forward
 * mechanical limit; as the hip rotates rearward first h1, then h2, then h3 change from 0 to 1.
 *  - h1 rises at the normally fully extended leg position (where support begins),
 *  - h2 rises at the angle at which the leg following this one should enter its support phase,
 *  - h3 rises at the normal rearward limit (where transfer begins).
 *
 * Knee convention: knee FORWARD rotation (1) flexes the knee and RAISES the foot; knee
 * REARWARD rotation (2) extends it and LOWERS the foot.  Knee limit switches report
 * `knee_raised` (fully flexed, foot clear of the ground) and `knee_lowered` (fully extended).
 */
#ifndef LOCOMATA_LEG_H
#define LOCOMATA_LEG_H

#include <stdbool.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** Three-state joint actuator command (hip or knee). Values are the wire values. */
typedef enum {
    LM_JOINT_LOCKED = 0,   /**< hold the current angle */
    LM_JOINT_FORWARD = 1,  /**< rotate forward (knee: raise the foot) */
    LM_JOINT_REARWARD = 2  /**< rotate rearward (knee: lower the foot) */
} lm_joint_cmd;

/** Commands for one leg. */
typedef struct {
    lm_joint_cmd hip;
    lm_joint_cmd knee;
} lm_leg_cmd;

/** Binary (and informational analogue) feedback from one leg. */
typedef struct {
    bool h1;               /**< hip past the fully extended position */
    bool h2;               /**< hip past the "following leg may enter support" angle */
    bool h3;               /**< hip at the normal rearward limit */
    bool knee_raised;      /**< knee at its flexed limit: foot raised */
    bool knee_lowered;     /**< knee at its extended limit: foot lowered */
    bool contact;          /**< foot touches the ground: the leg's output state m = 0 */
    int16_t hip_mrad;      /**< hip angle, milliradians, positive = rearward of vertical */
    int16_t knee_mrad;     /**< knee angle, milliradians, positive = flexed */
} lm_leg_feedback;

/**
 * @name The hip's h-bits, read the one way every module reads them
 * The switches are passed in the order h1, h2, h3 as the hip rotates rearward, so a real
 * hip shows one of four patterns: h1'h2'h3' (at or before the forward limit), h1, h1h2,
 * h1h2h3.  The other four (h2 alone, h3 alone, h1h3, h2h3) are implausible: a switch or its
 * wiring is faulty (LM_FAULT_H3_WITHOUT_H2).  Defined here, inline: the controllers read
 * them for every leg in every step.  Each takes the leg's feedback (must not be NULL).
 */
/** @{ */

/**
 * The h-bit level: how many of h1, h2, h3 are set, 0..3.  For a plausible pattern it is the
 * number of thresholds the hip has passed going rearward (0 at the forward limit, 3 at the
 * normal rearward limit), so it rises during support and falls during transfer.
 */
static inline uint8_t lm_leg_hbit_level(const lm_leg_feedback *fb)
{
    return (uint8_t)((fb->h1 ? 1u : 0u) + (fb->h2 ? 1u : 0u) + (fb->h3 ? 1u : 0u));
}

/**
 * True for the four patterns a real hip can show (h2 implies h1 and h3 implies h2); false
 * for the four that LM_FAULT_H3_WITHOUT_H2 reports.
 */
static inline bool lm_leg_hbits_plausible(const lm_leg_feedback *fb)
{
    return (fb->h1 || !fb->h2) && (fb->h2 || !fb->h3); /* h2 => h1 and h3 => h2 */
}

/** True when the hip reads h1'h2'h3' = 0 0 0: at its forward limit, where a transfer ends. */
static inline bool lm_leg_at_forward_limit(const lm_leg_feedback *fb)
{
    return !fb->h1 && !fb->h2 && !fb->h3;
}

/**
 * The h-bits packed as in LEG_FB byte 0 and the H3_WITHOUT_H2 fault detail: bit 0 h1,
 * bit 1 h2, bit 2 h3; 0..7, the other bits 0.
 */
static inline uint8_t lm_leg_hbit_pattern(const lm_leg_feedback *fb)
{
    return (uint8_t)((fb->h1 ? 1u : 0u) | (fb->h2 ? 2u : 0u) | (fb->h3 ? 4u : 0u));
}

/** @} */

#ifdef __cplusplus
}
#endif

#endif /* LOCOMATA_LEG_H */

/**
 * @file legseq.h
 * @brief The per-leg hip/knee sequencer: turns a commanded output state m (Definition 1:
 *        0 support, 1 transfer) into hip and knee commands, using the leg's feedback, and
 *        checks the paper's conditions for synchronous control on that leg.
 *
 * Used by the synchronous controllers (shiftreg.h, combinational.h): they decide *when* each
 * leg's state changes; this machine decides *how* the joints move to produce it (paper,
 * "Algorithmic control of connected gaits"):
 *  - support: the knee lowers the foot, then the hip rotates REARWARD (propulsion) until h3
 *    (the normal rearward limit), where it locks and waits for the transfer command;
 *  - transfer: the knee raises the foot, then the hip rotates FORWARD to its forward limit
 *    (h1 = h2 = h3 = 0), where it locks ("every hip actuator [must] enter a locked state
 *    before initiation of the support phase of the associated leg").
 *
 * @verbatim
 *   state             | hip      | knee wants | event (checked in this order)       | next
 *   ------------------+----------+------------+-------------------------------------+------------------
 *   SUPPORT_LOWERING  | LOCKED   | lowered    | m = 1                               | TRANSFER_RAISING (*)
 *                     |          |            | knee machine LOWERED                | SUPPORT_PUSHING
 *   SUPPORT_PUSHING   | REARWARD | lowered    | m = 1                               | TRANSFER_RAISING (*)
 *                     |          |            | h3                                  | SUPPORT_AT_LIMIT
 *   SUPPORT_AT_LIMIT  | LOCKED   | lowered    | m = 1                               | TRANSFER_RAISING
 *   TRANSFER_RAISING  | LOCKED   | raised     | m = 0  [fault TRANSFER_TOO_SHORT]   | SUPPORT_LOWERING
 *                     |          |            | knee machine RAISED                 | TRANSFER_SWINGING
 *                     |          |            | > transfer timeout [fault, once]    | (stays)
 *   TRANSFER_SWINGING | FORWARD  | raised     | m = 0  [fault TRANSFER_TOO_SHORT]   | SUPPORT_LOWERING
 *                     |          |            | h1 = h2 = h3 = 0 (forward limit)    | TRANSFER_LOCKED
 *                     |          |            | > transfer timeout [fault, once]    | (stays)
 *   TRANSFER_LOCKED   | LOCKED   | raised     | m = 0                               | SUPPORT_LOWERING
 *
 *   (*) the support stroke ended before h3: counted in short_strokes (not a fault, see below).
 * @endverbatim
 *
 * Checks made every step, whatever the state (faults OR-ed into *faults):
 *  - LM_FAULT_H3_WITHOUT_H2: the h-bits read h3 without h2, or h2 without h1 (impossible for
 *    a hip whose bits rise in the order h1, h2, h3); reported when such a pattern appears.
 *  - LM_FAULT_HBITS_BACKWARDS: in a support state the hip is rotating rearward or locked, so
 *    its h-level (number of bits set, 0..3) cannot fall.  While the hip is driven rearward
 *    (SUPPORT_PUSHING) any fall is reported.  While it is locked (SUPPORT_LOWERING,
 *    SUPPORT_AT_LIMIT) a hip that stopped just past a threshold may chatter across that one
 *    threshold under load, so a fall of one level below the highest level read since it
 *    locked is tolerated and a fall of two or more levels is reported (once per excursion).
 *  - LM_FAULT_TRANSFER_TOO_SHORT (paper's tau_r condition): support was commanded before the
 *    hip had reached the forward limit and locked.
 *  - LM_FAULT_TRANSFER_TIMEOUT: a transfer has not reached the forward limit
 *    transfer_timeout_us after it began (reported once per transfer).
 *  - LM_FAULT_KNEE_TIMEOUT from the knee machine (knee.h).
 * A transfer commanded before the hip reached h3 is the paper's support-rate condition ("the
 * amount of rearward rotation that occurs before the initiation of the transfer phase is
 * compatible with the requirement for dynamic stability"): whether a shorter stroke is
 * acceptable depends on the machine's geometry, so it is counted, not faulted.
 *
 * The sequencer never refuses a command: faults are reported, the safety layer decides.
 * Within a step the sequencer's transition is taken first (on the knee machine's state as of
 * the previous step), then the knee machine steps; so a hip follows its knee one step later.
 * Cost: O(1) per step.
 */
#ifndef LOCOMATA_LEGSEQ_H
#define LOCOMATA_LEGSEQ_H

#include <stdbool.h>
#include <stdint.h>

#include "locomata/faults.h"
#include "locomata/knee.h"
#include "locomata/leg.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Sequencer states. */
typedef enum {
    LM_LEGSEQ_SUPPORT_LOWERING = 0,  /**< support: knee lowering, hip locked */
    LM_LEGSEQ_SUPPORT_PUSHING = 1,   /**< support: hip rearward until h3 */
    LM_LEGSEQ_SUPPORT_AT_LIMIT = 2,  /**< support: hip locked at h3, waiting for transfer */
    LM_LEGSEQ_TRANSFER_RAISING = 3,  /**< transfer: knee raising, hip locked */
    LM_LEGSEQ_TRANSFER_SWINGING = 4, /**< transfer: hip forward until h1 = h2 = h3 = 0 */
    LM_LEGSEQ_TRANSFER_LOCKED = 5,   /**< transfer: hip locked at the forward limit, foot up */
    LM_LEGSEQ_STATE_COUNT = 6        /**< number of states; not a state */
} lm_legseq_state;

/** One leg's sequencer.  Caller-owned; initialise with lm_legseq_init(). */
typedef struct {
    lm_legseq_state state;         /**< current state */
    lm_knee knee;                  /**< the leg's knee machine */
    uint32_t transfer_start_us;    /**< when the current transfer began */
    uint32_t transfer_timeout_us;  /**< LM_TRANSFER_TIMEOUT_US unless set */
    bool transfer_timeout_reported;/**< reported for the current transfer */
    uint8_t prev_level;            /**< h-level (0..3) at the previous plausible reading */
    bool have_prev_level;          /**< prev_level is valid */
    uint8_t hold_level;            /**< highest h-level read since the hip locked in support */
    bool prev_implausible;         /**< the previous reading was an impossible h pattern */
    uint32_t short_strokes;        /**< transfers commanded before the hip reached h3 (wraps) */
    uint32_t transfers;            /**< transfers begun (wraps) */
} lm_legseq;

/** Start in SUPPORT_LOWERING (foot down first), knee machine initialised, default timeouts. */
void lm_legseq_init(lm_legseq *s);

/** Change the transfer timeout (microseconds, >= 1). */
void lm_legseq_set_transfer_timeout(lm_legseq *s, uint32_t timeout_us);

/**
 * One step.
 * @param s        the sequencer
 * @param transfer the commanded output state m of this leg: true = 1 (transfer)
 * @param fb       this leg's latest feedback
 * @param now_us   current time, microseconds, wrapping
 * @param faults   fault bits detected in this step are OR-ed in
 * @return hip and knee commands
 */
lm_leg_cmd lm_legseq_step(lm_legseq *s, bool transfer, const lm_leg_feedback *fb,
                          uint32_t now_us, uint32_t *faults);

/** The current state. */
lm_legseq_state lm_legseq_get_state(const lm_legseq *s);

/** True for the three support states. */
bool lm_legseq_is_support(lm_legseq_state st);

/** Constant name of a state ("SUPPORT_PUSHING", ...); "?" for an out-of-range value. */
const char *lm_legseq_state_name(lm_legseq_state st);

#ifdef __cplusplus
}
#endif

#endif /* LOCOMATA_LEGSEQ_H */

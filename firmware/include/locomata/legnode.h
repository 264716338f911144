/**
 * @file legnode.h
 * @brief Leg node firmware: one leg's CAN node.  Applies the ACT_CMD addressed to it, reports
 *        its sensors in LEG_FB, sends HEARTBEATs, and holds its joints when commands stop.
 *
 * The node owns one HAL port and a leg number (1..8).  Its caller (a board's main loop, the
 * simulator, a test) reads the leg's sensors, calls lm_legnode_step() with them and the
 * current time, and drives the hip and knee actuators with the commands it returns.  Nothing
 * else: the node never reads a clock and never blocks.
 *
 * Node state machine:
 * @verbatim
 *   state      | joints        | event                                   | next
 *   -----------+---------------+-----------------------------------------+-----------
 *   WAITING    | both LOCKED   | valid ACT_CMD for this leg              | FOLLOWING
 *              |               | none for > LM_COMMAND_TIMEOUT_US        | HOLDING
 *              |               |   since init                            |  (fault COMMAND_TIMEOUT)
 *   FOLLOWING  | the command   | valid ACT_CMD for this leg              | FOLLOWING (apply it)
 *              |               | none for > LM_COMMAND_TIMEOUT_US        | HOLDING
 *              |               |                                         |  (fault COMMAND_TIMEOUT)
 *   HOLDING    | both LOCKED   | valid ACT_CMD for this leg              | FOLLOWING (apply it,
 *              |               |                                         |  fault no longer active)
 * @endverbatim
 *
 * Hold policy: holding locks BOTH joints where they are (it does not lower a raised foot:
 * with no controller the node cannot know that moving is safe) and sets the `holding` bit
 * of LEG_FB; HEARTBEAT and FAULT say node state SAFE.  The first valid ACT_CMD addressed to
 * the leg ends the hold: commands arriving again means a controller is alive and in charge
 * (the controller itself enters its own safe state when the leg's feedback was missing, so
 * what it sends after a loss is its safe command until the operator clears).  A rejected
 * frame (bad length, joint value 3, reserved bits) is not a command: it neither feeds the
 * watchdog nor ends a hold.
 *
 * Sending rules (can_proto.h): LEG_FB whenever a binary field changes (byte 0 sensor bits,
 * byte 1 applied joint states and holding) and otherwise LM_CAN_LEG_FB_PERIOD_US after the
 * previous one; HEARTBEAT every LM_CAN_HEARTBEAT_PERIOD_US; one FAULT frame per fault
 * raised.  A send the bus refuses is counted and retried on the next step, and raises
 * LM_FAULT_BUS_TX (active until a send succeeds again; reported once per episode).
 *
 * Cost: O(1) per step apart from draining received frames, at most LM_LEGNODE_RX_PER_STEP
 * per step.
 */
#ifndef LOCOMATA_LEGNODE_H
#define LOCOMATA_LEGNODE_H

#include <stdbool.h>
#include <stdint.h>

#include "locomata/can_proto.h"
#include "locomata/cantx.h"
#include "locomata/faults.h"
#include "locomata/gait.h"
#include "locomata/hal.h"
#include "locomata/leg.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Most received frames handled in one step (the rest wait for the next step). */
#define LM_LEGNODE_RX_PER_STEP 32u
/** FAULT frames that can wait to be sent. */
#define LM_LEGNODE_FAULT_QUEUE 4u

/** Leg node states. */
typedef enum {
    LM_LEGNODE_WAITING = 0,    /**< after init, no command yet: joints locked */
    LM_LEGNODE_FOLLOWING = 1,  /**< applying the latest ACT_CMD */
    LM_LEGNODE_HOLDING = 2     /**< commands stopped: joints locked, holding flag set */
} lm_legnode_state;

/** Number of lm_legnode_state values. */
#define LM_LEGNODE_STATE_COUNT 3u

/** Counters, for tests, logs and the benchmark. */
typedef struct {
    uint32_t commands;        /**< valid ACT_CMD frames for this leg */
    uint32_t other_frames;    /**< valid frames not addressed to this leg (ignored) */
    uint32_t tx_refused;      /**< sends refused by the HAL */
    uint32_t holds;           /**< times the node entered HOLDING */
    uint32_t faults_dropped;  /**< FAULT reports lost to a full queue */
} lm_legnode_stats;

/** One leg node.  Caller-owned; initialise with lm_legnode_init(). */
typedef struct {
    lm_hal_port *port;
    uint8_t leg;                    /**< 1..LM_CAN_NODE_LEG_MAX */
    lm_legnode_state state;
    lm_can_codec codec;             /**< decode counters (rejected frames per cause) */
    lm_leg_cmd cmd;                 /**< latest valid ACT_CMD */
    lm_leg_cmd applied;             /**< what the last step returned */
    uint32_t last_cmd_us;           /**< time of the latest ACT_CMD (init time before the first) */
    lm_txtimer fb_tx;               /**< when the latest LEG_FB went out */
    lm_txtimer hb_tx;               /**< when the latest HEARTBEAT went out */
    uint16_t last_fb_bits;          /**< bytes 0-1 of the latest LEG_FB sent (lm_can_leg_fb_binary) */
    uint16_t active;                /**< active faults, LM_FAULT_BIT()s */
    uint8_t fb_seq;
    uint8_t hb_seq;
    uint8_t fault_seq;
    lm_fault_report faults[LM_LEGNODE_FAULT_QUEUE]; /**< slots of `fault_ring`; leg = this
                                                      leg, detail: COMMAND_TIMEOUT silence, ms;
                                                      BUS_TX id of the refused frame */
    lm_faultring fault_ring;        /**< FAULT frames waiting to be sent */
    lm_legnode_stats stats;
} lm_legnode;

/**
 * Start a node in WAITING, joints locked.  `now_us` starts the command watchdog.
 * @retval LM_OK
 * @retval LM_E_NULL       node or port is NULL
 * @retval LM_E_LEGS_RANGE leg outside 1..LM_CAN_NODE_LEG_MAX
 */
lm_err lm_legnode_init(lm_legnode *node, lm_hal_port *port, uint8_t leg, uint32_t now_us);

/**
 * One step: take received frames, run the command watchdog, report, and return the joint
 * commands to apply now.
 * @param sensors   this leg's sensors read just now (must not be NULL)
 * @param actuators receives the hip and knee commands to drive (must not be NULL)
 */
void lm_legnode_step(lm_legnode *node, uint32_t now_us, const lm_leg_feedback *sensors,
                     lm_leg_cmd *actuators);

/** Current state. */
lm_legnode_state lm_legnode_get_state(const lm_legnode *node);

/** Node state as sent in HEARTBEAT/FAULT: WAITING boot, FOLLOWING operational (stopped when
 *  both joints are commanded locked), HOLDING safe. */
lm_can_node_state lm_legnode_node_state(const lm_legnode *node);

/** Constant name of a state ("waiting", "following", "holding"). */
const char *lm_legnode_state_name(lm_legnode_state st);

#ifdef __cplusplus
}
#endif

#endif /* LOCOMATA_LEGNODE_H */

/**
 * @file faults.h
 * @brief Fault codes: the wire values of the FAULT frame's `code` field and the bit numbers
 *        of every `faults` bitmask (controller output, heartbeat, status).
 *
 * A fault puts the node that detects it into its safe state (hips locked, feet down, stop;
 * a leg node holds its joints) and goes out on the bus in a FAULT frame.  Leaving the safe
 * state needs an explicit CLEAR_FAULT command.  docs/can_protocol.md lists each code with the
 * condition, the timeout that applies and the node that raises it.
 */
#ifndef LOCOMATA_FAULTS_H
#define LOCOMATA_FAULTS_H

#include <stdbool.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** Fault codes.  Values are wire values; never renumber, only append. */
typedef enum {
    LM_FAULT_NONE = 0,                /**< no fault */
    LM_FAULT_STOP_COMMANDED = 1,      /**< safe state entered on a STOP command (not an error) */
    LM_FAULT_FEEDBACK_TIMEOUT = 2,    /**< no LEG_FB from a leg for longer than LM_FEEDBACK_TIMEOUT_US */
    LM_FAULT_HEARTBEAT_TIMEOUT = 3,   /**< no HEARTBEAT from a leg for longer than LM_HEARTBEAT_TIMEOUT_US */
    LM_FAULT_H3_WITHOUT_H2 = 4,       /**< implausible feedback: h3 = 1 while h2 = 0 (or h2 without h1) */
    LM_FAULT_HBITS_BACKWARDS = 5,     /**< h-bits fell during support: the hip moved forward */
    LM_FAULT_TRANSFER_TIMEOUT = 6,    /**< a transfer never reached the forward limit */
    LM_FAULT_TRANSFER_TOO_SHORT = 7,  /**< support began before the hip locked forward (tau_r) */
    LM_FAULT_KNEE_TIMEOUT = 8,        /**< the knee did not reach its raised/lowered limit in time */
    LM_FAULT_SEQUENCE = 9,            /**< feedback inconsistent with the controller's state */
    LM_FAULT_BAD_CONFIG = 10,         /**< the selected gait/controller cannot run (e.g. not Markov) */
    LM_FAULT_COMMAND_TIMEOUT = 11,    /**< leg node: no ACT_CMD for longer than LM_COMMAND_TIMEOUT_US */
    LM_FAULT_BUS_TX = 12,             /**< a frame could not be queued for transmission */
    LM_FAULT_KNEE_IMPLAUSIBLE = 13,   /**< both knee limit switches set at once (docs/safety.md) */
    LM_FAULT_CONTACT = 14,            /**< contact disagrees with the knee: a raised foot touches, or
                                           a pushing foot with its knee lowered does not */
    LM_FAULT_HIP_ANGLE = 15,          /**< an h-bit disagrees with the hip angle, or a hip driven
                                           rearward does not turn, rests at h3 too long, or
                                           falls behind another pushing hip */
    LM_FAULT_COUNT = 16               /**< number of codes; not a fault (16: the masks are full) */
} lm_fault_code;

/**
 * The fault's short name: the DBC value table's name in lower case ("feedback_timeout",
 * ...); "unknown" for a value that is not a code.
 */
const char *lm_fault_name(lm_fault_code code);

/** The bit of `code` in a faults bitmask. */
#define LM_FAULT_BIT(code) (1ul << (uint32_t)(code))

/** Leg feedback silence after which the controller faults (moteus: 100 ms watchdog). */
#define LM_FEEDBACK_TIMEOUT_US 100000u
/** Heartbeat silence after which the controller faults (heartbeats every 100 ms). */
#define LM_HEARTBEAT_TIMEOUT_US 250000u
/** Actuator-command silence after which a leg node holds its joints. */
#define LM_COMMAND_TIMEOUT_US 100000u
/**
 * Longest a hip commanded forward (a transfer) may take to reach its forward limit
 * h1'h2'h3', us: the one default of every transfer timeout (LM_FAULT_TRANSFER_TIMEOUT): the
 * synchronous controllers' sequencers (lm_sync_config, legseq.h), the asynchronous
 * controller (lm_async_config) and the safety supervisor (lm_safety_config).  The
 * controller node gives all three the same value (lm_ctrlnode_config.transfer_timeout_us).
 */
#define LM_TRANSFER_TIMEOUT_US 1000000u

/**
 * @name The safety supervisor's cross-checks (safety.h, docs/safety.md)
 * Each bound is stated in docs/safety.md with the worst case measured in healthy host_sim
 * walks and the margin over it.
 */
/** @{ */
/** A raised foot (knee_raised) may report contact this long before LM_FAULT_CONTACT, us. */
#define LM_RAISED_CONTACT_US 40000u
/** A hip pushing (rearward) may lack contact this long, us (LM_FAULT_CONTACT). */
#define LM_SUPPORT_CONTACT_US 500000u
/**
 * A hip pushing (rearward) may do so with its knee flexed more than LM_SUPPORT_KNEE_MRAD
 * this long, us (LM_FAULT_KNEE_TIMEOUT).
 */
#define LM_SUPPORT_KNEE_US 250000u
/** Knee angle, mrad, above which a pushing leg's foot is not down. */
#define LM_SUPPORT_KNEE_MRAD 150
/** A hip driven rearward must turn at least LM_HIP_STALL_MRAD within this, us (LM_FAULT_HIP_ANGLE). */
#define LM_HIP_STALL_US 500000u
/** A hip may push with h3 set (resting against its rear stop) this long, us (LM_FAULT_HIP_ANGLE). */
#define LM_HIP_AT_H3_US 1000000u
/** The progress, mrad, a pushing hip must make within LM_HIP_STALL_US. */
#define LM_HIP_STALL_MRAD 10
/**
 * How far, mrad, the hip angle may pass the angle at which an h-bit was last seen to rise
 * (while the hip turned rearward) with that bit still 0, or fall short of it with the bit
 * still 1, before LM_FAULT_HIP_ANGLE.
 */
#define LM_HBIT_ANGLE_MARGIN_MRAD 20
/**
 * How far, mrad, two hips pushing together (both driven rearward, both reporting it) may
 * drift apart in their rearward progress since both began pushing, before
 * LM_FAULT_HIP_ANGLE names the one that lags (a jammed or weak hip whose foot, and every
 * other support foot, is being dragged).
 */
#define LM_HIP_DRIFT_MRAD 30
/** @} */

/**
 * A duration as the 16-bit `detail` of a FAULT frame (the timeouts' "silence, ms", "time,
 * ms"): whole milliseconds, truncated, saturating at 65535 (a duration of 65.535 s or more
 * reads 65535).
 * @param us the duration, microseconds, 0..UINT32_MAX
 * @return us / 1000 if that is at most 0xFFFF, else 0xFFFF
 */
uint16_t lm_fault_detail_ms(uint32_t us);

/** One fault report waiting to go out in a FAULT frame (the sender adds mask, state, seq). */
typedef struct {
    uint8_t code;     /**< lm_fault_code, LM_FAULT_STOP_COMMANDED..LM_FAULT_COUNT-1 */
    uint8_t leg;      /**< leg concerned 1..8, 0 = the node itself */
    uint16_t detail;  /**< code-specific (docs/can_protocol.md), e.g. lm_fault_detail_ms() */
} lm_fault_report;

/**
 * A first-in first-out ring of fault reports, over an array of `capacity` slots that the
 * owner keeps beside it (the ring holds indices only, so the owner's struct stays copyable
 * and sized by the owner: the safety supervisor 16 slots, a leg node 4).  Every call that
 * touches the slots takes that array.  A report pushed into a full ring is dropped (the
 * owner counts it); the oldest report is read with peek and removed with pop once sent.
 * Caller-owned; initialise with lm_faultring_init().
 */
typedef struct {
    uint8_t head;      /**< slot of the oldest report, 0..capacity-1 */
    uint8_t count;     /**< reports waiting, 0..capacity */
    uint8_t capacity;  /**< slots of the owner's array, 1..255 */
} lm_faultring;

/** Empty ring over `capacity` slots (1..255; 0 is taken as 1 and asserted). */
void lm_faultring_init(lm_faultring *r, uint8_t capacity);

/**
 * Append `report` behind the newest one.
 * @param slot the owner's array of r->capacity reports
 * @return true if queued; false if the ring was full (nothing changed: the report is dropped)
 */
bool lm_faultring_push(lm_faultring *r, lm_fault_report slot[], lm_fault_report report);

/**
 * The oldest report, left in the ring.
 * @param slot the owner's array of r->capacity reports
 * @param out  receives the report; untouched when the ring is empty
 * @return false when the ring is empty
 */
bool lm_faultring_peek(const lm_faultring *r, const lm_fault_report slot[],
                       lm_fault_report *out);

/** Remove the oldest report (after it was sent); nothing when the ring is empty. */
void lm_faultring_pop(lm_faultring *r);

#ifdef __cplusplus
}
#endif

#endif /* LOCOMATA_FAULTS_H */

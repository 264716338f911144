/**
 * @file can_proto.h
 * @brief The locomata CAN protocol: identifiers, message structs and the one codec.
 *
 * Classic CAN 2.0A (11-bit ids), 500 kbit/s, multi-byte fields little-endian (Intel).
 * Node ids: 0 = controller, 1..8 = leg nodes (node id = leg number).  Operator / host
 * tools are not nodes.  docs/can_protocol.md is the full reference (every field, sending
 * rules, timeouts, fault codes, bus load); tools/locomata/data/locomata.dbc describes the
 * same frames for cantools, and tests/vectors/can.json keeps the two bit-identical.
 *
 * | id            | message     | sender -> receiver    | dlc |
 * |---------------|-------------|-----------------------|-----|
 * | 0x010         | CTRL_CMD    | operator -> controller| 8   |
 * | 0x080 + node  | FAULT       | node -> all           | 8   |
 * | 0x180         | CTRL_STATUS | controller -> all     | 8   |
 * | 0x180 + leg   | LEG_FB      | leg -> controller     | 8   |
 * | 0x200 + leg   | ACT_CMD     | controller -> leg     | 2   |
 * | 0x700 + node  | HEARTBEAT   | node -> all           | 4   |
 *
 * Decoding (lm_can_decode) rejects a frame whose id is not in this set, whose dlc differs
 * from the message's, or which carries a value outside its field's range (an invalid enum
 * value such as joint state 3, a nonzero reserved bit, a command code outside the table,
 * a leg number outside 0..8 / 1..8, cycle time 0 in SET_CYCLE, a fault bit for no code).
 * On rejection the output message is not touched and the codec counts the frame under its
 * cause.  Plausibility (h3 without h2, ...) is NOT the codec's business: such frames decode
 * and the controller raises the fault.
 *
 * Freestanding: no heap, no floating point, no library calls.
 */
#ifndef LOCOMATA_CAN_PROTO_H
#define LOCOMATA_CAN_PROTO_H

#include <stdbool.h>
#include <stdint.h>

#include "locomata/controller.h"
#include "locomata/faults.h"
#include "locomata/gait.h"
#include "locomata/hal.h"
#include "locomata/leg.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------------------------------- */
/** @name Identifiers */
/** @{ */
#define LM_CAN_ID_CTRL_CMD 0x010u        /**< operator -> controller command */
#define LM_CAN_ID_FAULT_BASE 0x080u      /**< FAULT from node n: 0x080 + n, n = 0..8 */
#define LM_CAN_ID_CTRL_STATUS 0x180u     /**< controller status */
#define LM_CAN_ID_LEG_FB_BASE 0x180u     /**< LEG_FB from leg n: 0x180 + n, n = 1..8 */
#define LM_CAN_ID_ACT_CMD_BASE 0x200u    /**< ACT_CMD to leg n: 0x200 + n, n = 1..8 */
#define LM_CAN_ID_HEARTBEAT_BASE 0x700u  /**< HEARTBEAT from node n: 0x700 + n, n = 0..8 */
/** @} */

/** Node id of the controller. */
#define LM_CAN_NODE_CONTROLLER 0u
/** Highest leg node id (= highest leg number). */
#define LM_CAN_NODE_LEG_MAX 8u

/** @name Data length of each message, bytes (a frame with any other dlc is rejected) */
/** @{ */
#define LM_CAN_DLC_CTRL_CMD 8u
#define LM_CAN_DLC_FAULT 8u
#define LM_CAN_DLC_CTRL_STATUS 8u
#define LM_CAN_DLC_LEG_FB 8u
#define LM_CAN_DLC_ACT_CMD 2u
#define LM_CAN_DLC_HEARTBEAT 4u
/** @} */

/**
 * @name Sending periods (docs/can_protocol.md, "Sending rules")
 * Periodic refresh: a sender transmits the message again when this long has passed since
 * its previous transmission of it; event-driven messages (on change) are sent at once and
 * restart the period.
 */
/** @{ */
#define LM_CAN_LEG_FB_PERIOD_US 40000u       /**< LEG_FB refresh (timeout 100 ms = 2.5 periods) */
#define LM_CAN_ACT_CMD_PERIOD_US 40000u      /**< ACT_CMD refresh (timeout 100 ms = 2.5 periods) */
#define LM_CAN_CTRL_STATUS_PERIOD_US 100000u /**< CTRL_STATUS refresh */
#define LM_CAN_HEARTBEAT_PERIOD_US 100000u   /**< HEARTBEAT period (timeout 250 ms) */
/** @} */

/** Bus bit rate, bit/s. */
#define LM_CAN_BITRATE 500000u

/**
 * Worst-case bits on the wire of a classic 11-bit-id data frame of `dlc` data bytes, bit
 * stuffing and the 3-bit intermission included: 47 + 8 dlc + floor((34 + 8 dlc - 1) / 4)
 * (Davis et al., Real-Time Systems 35(3), 2007).  55 bits at dlc 0, 135 at dlc 8.  Use it to
 * turn counted frames into a worst-case bus load (docs/can_protocol.md, "Bus load").
 */
#define LM_CAN_FRAME_BITS_WORST(dlc) \
    (47u + 8u * (unsigned)(dlc) + (34u + 8u * (unsigned)(dlc) - 1u) / 4u)

/**
 * @name Stated worst-case bus load (docs/can_protocol.md, "Bus load"; `locomata busload`)
 * A 4-leg crawl at the controller application's default cycle (12 ticks x 100 ms = 1.2 s):
 * every periodic frame plus every on-change frame, each counted as a separate frame of
 * LM_CAN_FRAME_BITS_WORST bits.  39450 bit/s = 7.89 % of LM_CAN_BITRATE, under the 10 % limit.
 * Cite these (e.g. next to a measured load); a pytest keeps them equal to the calculator's.
 */
/** @{ */
#define LM_CAN_BUSLOAD_CRAWL4_CYCLE_MS 1200u   /**< crawl cycle of the statement, ms */
#define LM_CAN_BUSLOAD_CRAWL4_WORST_BPS 39450u /**< worst-case load, bit/s */
#define LM_CAN_BUSLOAD_LIMIT_PERCENT 10u       /**< the limit the protocol is designed for */
/** @} */

/** Bits of a 16-bit active-faults field that may be set: one per code 1..LM_FAULT_COUNT-1. */
#define LM_CAN_FAULT_MASK_VALID ((uint16_t)(((1u << (unsigned)LM_FAULT_COUNT) - 1u) & ~1u))

/**
 * @name Wire values of the fields whose C enum lives in another header
 * The protocol's numbers (docs/can_protocol.md; the DBC's value tables).  lm_joint_cmd
 * (leg.h), lm_ctrl_kind (controller.h) and lm_fault_code (faults.h) are cast to and from
 * these bytes; can_codec.c checks every enumerator against them with _Static_assert, so
 * renumbering an enum cannot change the protocol unnoticed.
 */
/** @{ */
#define LM_CAN_JOINT_LOCKED 0u             /**< ACT_CMD / LEG_FB 2-bit joint field: hold */
#define LM_CAN_JOINT_FORWARD 1u            /**< rotate forward (knee: raise the foot) */
#define LM_CAN_JOINT_REARWARD 2u           /**< rotate rearward (knee: lower the foot); 3 invalid */
#define LM_CAN_CONTROLLER_SYNC 0u          /**< CTRL_CMD byte 2, CTRL_STATUS byte 1 */
#define LM_CAN_CONTROLLER_COMBINATIONAL 1u /**< combinational controller */
#define LM_CAN_CONTROLLER_ASYNC 2u         /**< asynchronous controller */
#define LM_CAN_CONTROLLER_ASYNC_ROBUST 3u  /**< robust asynchronous controller */
#define LM_CAN_CONTROLLER_COUNT 4u         /**< controller values are 0..3; 4..255 rejected */
#define LM_CAN_FAULT_STOP_COMMANDED 1u     /**< FAULT byte 0; bit 1 of an active mask */
#define LM_CAN_FAULT_FEEDBACK_TIMEOUT 2u   /**< code 2 */
#define LM_CAN_FAULT_HEARTBEAT_TIMEOUT 3u  /**< code 3 */
#define LM_CAN_FAULT_H3_WITHOUT_H2 4u      /**< code 4 */
#define LM_CAN_FAULT_HBITS_BACKWARDS 5u    /**< code 5 */
#define LM_CAN_FAULT_TRANSFER_TIMEOUT 6u   /**< code 6 */
#define LM_CAN_FAULT_TRANSFER_TOO_SHORT 7u /**< code 7 */
#define LM_CAN_FAULT_KNEE_TIMEOUT 8u       /**< code 8 */
#define LM_CAN_FAULT_SEQUENCE 9u           /**< code 9 */
#define LM_CAN_FAULT_BAD_CONFIG 10u        /**< code 10 */
#define LM_CAN_FAULT_COMMAND_TIMEOUT 11u   /**< code 11 */
#define LM_CAN_FAULT_BUS_TX 12u            /**< code 12 */
#define LM_CAN_FAULT_KNEE_IMPLAUSIBLE 13u  /**< code 13 */
#define LM_CAN_FAULT_CONTACT 14u           /**< code 14 */
#define LM_CAN_FAULT_HIP_ANGLE 15u         /**< code 15 */
#define LM_CAN_FAULT_CODE_COUNT 16u        /**< codes are 1..15; 0 and 16..255 rejected */
/** @} */

/* ---------------------------------------------------------------------------------------- */
/** CTRL_CMD command codes (byte 0).  Wire values. */
typedef enum {
    LM_CAN_CMD_START = 1,        /**< start walking the selected gait with the selected controller */
    LM_CAN_CMD_STOP = 2,         /**< enter the safe state (hips locked, feet down, stop) */
    LM_CAN_CMD_CLEAR_FAULT = 3,  /**< leave the safe state (the only way out); controller -> idle */
    LM_CAN_CMD_SELECT = 4,       /**< select gait_id and controller (and cycle time if != 0) */
    LM_CAN_CMD_SET_CYCLE = 5     /**< set the cycle time, cycle_time_ms must be 1..65535 */
} lm_can_command;

/** Controller state reported in CTRL_STATUS byte 0.  Wire values. */
typedef enum {
    LM_CAN_CTRL_IDLE = 0,     /**< not walking, no fault (after boot, after CLEAR_FAULT) */
    LM_CAN_CTRL_RUNNING = 1,  /**< a controller is sequencing the legs */
    LM_CAN_CTRL_SAFE = 2      /**< safe state: fault or commanded stop */
} lm_can_ctrl_state;

/** Node state in HEARTBEAT byte 0 and FAULT byte 6.  Wire values. */
typedef enum {
    LM_CAN_NODE_BOOT = 0,         /**< initialising, not yet sending/obeying commands */
    LM_CAN_NODE_OPERATIONAL = 1,  /**< controller: running; leg: following ACT_CMD */
    LM_CAN_NODE_STOPPED = 2,      /**< controller: idle; leg: obeying (locked) commands */
    LM_CAN_NODE_SAFE = 3          /**< fault or commanded stop; a leg node is holding */
} lm_can_node_state;

/* ---------------------------------------------------------------------------------------- */
/** CTRL_CMD (0x010, dlc 8): operator -> controller.  node is always 0. */
typedef struct {
    lm_can_command command;   /**< byte 0, 1..5 */
    uint8_t gait_id;          /**< byte 1, firmware gait catalog index (SELECT; else 0) */
    lm_ctrl_kind controller;  /**< byte 2, 0..3 (SELECT; else 0) */
    uint16_t cycle_time_ms;   /**< bytes 3-4, ms, 0 = keep (not allowed in SET_CYCLE) */
} lm_msg_ctrl_cmd;            /* bytes 5-7 reserved 0 */

/** FAULT (0x080 + node, dlc 8): node -> all, when the node raises a fault. */
typedef struct {
    lm_fault_code code;           /**< byte 0, 1..LM_FAULT_COUNT-1 */
    uint8_t leg;                  /**< byte 1, leg concerned 1..8, 0 = none */
    uint16_t detail;              /**< bytes 2-3, code-specific (docs/can_protocol.md) */
    uint16_t active;              /**< bytes 4-5, active faults: LM_FAULT_BIT(code) bits */
    lm_can_node_state node_state; /**< byte 6 */
    uint8_t seq;                  /**< byte 7, +1 per FAULT frame from this node, wraps */
} lm_msg_fault;

/** CTRL_STATUS (0x180, dlc 8): controller -> all, on every state/stage change + every 100 ms. */
typedef struct {
    lm_can_ctrl_state state;  /**< byte 0, 0..2 */
    lm_ctrl_kind controller;  /**< byte 1, 0..3 */
    uint8_t gait_id;          /**< byte 2 */
    uint8_t stage;            /**< byte 3, sync/combinational: row index; async: diagram state */
    lm_row legs;              /**< byte 4, commanded leg states, bit i-1 = 1: leg i transfer */
    uint16_t cycle_count;     /**< bytes 5-6, completed gait cycles, wraps */
    uint8_t seq;              /**< byte 7, +1 per CTRL_STATUS frame, wraps */
} lm_msg_ctrl_status;

/** LEG_FB (0x180 + leg, dlc 8): leg -> controller, on change of the binary fields + refresh. */
typedef struct {
    lm_leg_feedback fb;       /**< byte 0 bits 0-5 (h1 h2 h3 knee_raised knee_lowered contact),
                                   bytes 2-3 hip_mrad, bytes 4-5 knee_mrad (int16, mrad) */
    lm_joint_cmd hip_state;   /**< byte 1 bits 0-1, hip actuator state being applied, 0..2 */
    lm_joint_cmd knee_state;  /**< byte 1 bits 2-3, knee actuator state being applied, 0..2 */
    bool holding;             /**< byte 1 bit 4, leg node in its hold/safe state */
    uint8_t seq;              /**< byte 6, +1 per LEG_FB frame from this leg, wraps */
} lm_msg_leg_fb;              /* byte 0 bits 6-7, byte 1 bits 5-7, byte 7: reserved 0 */

/** ACT_CMD (0x200 + leg, dlc 2): controller -> leg, on change + refresh. */
typedef struct {
    lm_leg_cmd cmd;  /**< byte 0 bits 0-1 hip, bits 2-3 knee, each 0..2; bits 4-7 reserved 0 */
    uint8_t seq;     /**< byte 1, +1 per ACT_CMD frame to this leg, wraps */
} lm_msg_act_cmd;

/** HEARTBEAT (0x700 + node, dlc 4): node -> all, every 100 ms. */
typedef struct {
    lm_can_node_state state;  /**< byte 0, 0..3 */
    uint8_t seq;              /**< byte 1, +1 per HEARTBEAT from this node, wraps */
    uint16_t active;          /**< bytes 2-3, active faults: LM_FAULT_BIT(code) bits */
} lm_msg_heartbeat;

/** Which message an lm_msg holds. */
typedef enum {
    LM_MSG_CTRL_CMD = 0,
    LM_MSG_FAULT = 1,
    LM_MSG_CTRL_STATUS = 2,
    LM_MSG_LEG_FB = 3,
    LM_MSG_ACT_CMD = 4,
    LM_MSG_HEARTBEAT = 5,
    LM_MSG_KIND_COUNT = 6  /**< number of kinds; not a message */
} lm_msg_kind;

/**
 * Any protocol message.  `node` is the node the id carries: FAULT and HEARTBEAT 0..8
 * (sender), LEG_FB 1..8 (sending leg), ACT_CMD 1..8 (addressed leg), CTRL_CMD and
 * CTRL_STATUS 0.
 */
typedef struct {
    lm_msg_kind kind;
    uint8_t node;
    union {
        lm_msg_ctrl_cmd ctrl_cmd;
        lm_msg_fault fault;
        lm_msg_ctrl_status ctrl_status;
        lm_msg_leg_fb leg_fb;
        lm_msg_act_cmd act_cmd;
        lm_msg_heartbeat heartbeat;
    };
} lm_msg;

/* ---------------------------------------------------------------------------------------- */
/** Why a frame was rejected; index into lm_can_codec.rejected[]. */
typedef enum {
    LM_CAN_REJECT_LENGTH = 0,      /**< dlc differs from the message's (LM_E_CAN_LENGTH) */
    LM_CAN_REJECT_UNKNOWN_ID = 1,  /**< id not in the frame set (LM_E_CAN_UNKNOWN_ID) */
    LM_CAN_REJECT_RANGE = 2,       /**< a field value out of range (LM_E_CAN_RANGE) */
    LM_CAN_REJECT_COUNT = 3        /**< number of causes; not a cause */
} lm_can_reject;

/** Decoder state: counters only.  Caller-owned; lm_can_codec_init() zeroes it. */
typedef struct {
    uint32_t decoded;                        /**< frames accepted (saturates at UINT32_MAX) */
    uint32_t rejected[LM_CAN_REJECT_COUNT];  /**< frames rejected, per cause (saturating) */
} lm_can_codec;

/** Zero all counters. */
void lm_can_codec_init(lm_can_codec *c);

/**
 * Encode a message into a frame (id, dlc, data; bytes past dlc are set to 0).
 * @retval LM_OK               *f holds the frame
 * @retval LM_E_NULL           m or f is NULL (*f untouched)
 * @retval LM_E_CAN_UNKNOWN_ID m->kind is not a message kind (*f untouched)
 * @retval LM_E_CAN_RANGE      m->node or a field is outside its range (*f untouched)
 */
lm_err lm_can_encode(const lm_msg *m, lm_can_frame *f);

/**
 * Decode and validate a received frame.  Checks, in order: id (LM_E_CAN_UNKNOWN_ID, also for
 * id > 0x7FF), dlc (LM_E_CAN_LENGTH, also for dlc > 8), field ranges (LM_E_CAN_RANGE).
 * On any rejection *out is not touched and c->rejected[cause] is incremented; on success
 * c->decoded is incremented.
 * @param c   counters (must not be NULL)
 * @retval LM_OK  *out holds the message
 * @retval LM_E_NULL  c, f or out is NULL (nothing touched, nothing counted)
 */
lm_err lm_can_decode(lm_can_codec *c, const lm_can_frame *f, lm_msg *out);

/**
 * The identifier of message `kind` for `node`, or 0 when the pair does not exist
 * (e.g. LEG_FB for node 0).  0 is never a protocol id.
 */
uint16_t lm_can_msg_id(lm_msg_kind kind, uint8_t node);

/**
 * LEG_FB's binary fields, bytes 0-1 of its frame as the little-endian uint16 the encoder
 * writes: byte 0 bits 0-5 h1 h2 h3 knee_raised knee_lowered contact (bits 0-2 are
 * lm_leg_hbit_pattern()), byte 1 bits 0-1 hip_state, bits 2-3 knee_state, bit 4 holding.
 * A leg node sends LEG_FB at once when this value changes.  The joint states are not range
 * checked here (lm_can_encode does that).
 */
uint16_t lm_can_leg_fb_binary(const lm_msg_leg_fb *m);

/** The data length of message `kind` (0 for an invalid kind). */
uint8_t lm_can_msg_dlc(lm_msg_kind kind);

/** Constant name of a message kind as in the DBC without the node suffix ("LEG_FB", ...). */
const char *lm_can_msg_kind_name(lm_msg_kind kind);

/** Constant name of a rejection cause ("length", "unknown_id", "range"). */
const char *lm_can_reject_name(lm_can_reject cause);

#ifdef __cplusplus
}
#endif

#endif /* LOCOMATA_CAN_PROTO_H */

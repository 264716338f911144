/**
 * @file cantx.h
 * @brief A node's transmit side, shared by the controller node (ctrlnode.h) and the leg
 *        nodes (legnode.h): encode a message and hand it to the port, and decide when a
 *        message is due under the protocol's sending rules.
 *
 * Sending rules (can_proto.h, docs/can_protocol.md): a periodic message goes out at once
 * when what it carries changed, and otherwise when its period (LM_CAN_*_PERIOD_US) has
 * passed since it was last sent; the first one goes out at once.  lm_txtimer is that rule,
 * for one message of one node: the owner says whether the content changed and records each
 * send the port accepted.  A refused send is not recorded, so it is due again next step.
 *
 * Pure apart from lm_cantx_send()'s one call to lm_hal_can_send(); never blocks, no heap.
 */
#ifndef LOCOMATA_CANTX_H
#define LOCOMATA_CANTX_H

#include <stdbool.h>
#include <stdint.h>

#include "locomata/can_proto.h"
#include "locomata/err.h"
#include "locomata/hal.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * When one message was last sent.  All zero (as after the owner's memset) = never sent, so
 * no init call is needed; lm_txtimer_init() exists for owners that do not zero.
 */
typedef struct {
    uint32_t last_us;  /**< caller's clock, us, of the latest accepted send (valid once `sent`) */
    bool sent;         /**< at least one send was accepted */
} lm_txtimer;

/** Never sent. */
void lm_txtimer_init(lm_txtimer *t);

/**
 * Is the message due at `now_us`?  (Inline: a node asks for every message in every step.)
 * @param t         its timer
 * @param changed   the content differs from what was last sent
 * @param now_us    current time, us, wrapping uint32 (now - last is taken modulo 2^32)
 * @param period_us refresh period, us, 0..UINT32_MAX (0: due at every call)
 * @return true when it was never sent, when `changed`, or when now_us - last_us >= period_us
 */
static inline bool lm_txtimer_due(const lm_txtimer *t, bool changed, uint32_t now_us,
                                  uint32_t period_us)
{
    return !t->sent || changed || (uint32_t)(now_us - t->last_us) >= period_us;
}

/** Record a send the port accepted at `now_us`. */
static inline void lm_txtimer_sent(lm_txtimer *t, uint32_t now_us)
{
    t->last_us = now_us;
    t->sent = true;
}

/**
 * Encode `m` (lm_can_encode) and give the frame to `port` (lm_hal_can_send).
 * @param id if not NULL, receives the frame's identifier once `m` encoded (a refused
 *           frame's id is BUS_TX's fault detail), 0 if it did not
 * @retval LM_OK                the port accepted the frame
 * @retval LM_E_CAN_TX_REFUSED  the port refused it (queue full, bus off): nothing was sent;
 *                              the caller counts it, raises LM_FAULT_BUS_TX, tries again later
 * @retval LM_E_NULL, LM_E_CAN_UNKNOWN_ID, LM_E_CAN_RANGE  `m` does not encode (a bug in the
 *                              caller, reported to the assert hook): nothing was sent
 */
lm_err lm_cantx_send(lm_hal_port *port, const lm_msg *m, uint16_t *id);

#ifdef __cplusplus
}
#endif

#endif /* LOCOMATA_CANTX_H */

/* Fault names, the FAULT detail of a duration, and the fault report ring: see faults.h.
 * The names are kept beside the enum so a new code cannot go unnamed (-Wswitch-enum). */
#include "locomata/faults.h"

#include <stddef.h>

#include "locomata/hal.h"

const char *lm_fault_name(lm_fault_code code)
{
    switch (code) {
    case LM_FAULT_NONE:
        return "none";
    case LM_FAULT_STOP_COMMANDED:
        return "stop_commanded";
    case LM_FAULT_FEEDBACK_TIMEOUT:
        return "feedback_timeout";
    case LM_FAULT_HEARTBEAT_TIMEOUT:
        return "heartbeat_timeout";
    case LM_FAULT_H3_WITHOUT_H2:
        return "h3_without_h2";
    case LM_FAULT_HBITS_BACKWARDS:
        return "hbits_backwards";
    case LM_FAULT_TRANSFER_TIMEOUT:
        return "transfer_timeout";
    case LM_FAULT_TRANSFER_TOO_SHORT:
        return "transfer_too_short";
    case LM_FAULT_KNEE_TIMEOUT:
        return "knee_timeout";
    case LM_FAULT_SEQUENCE:
        return "sequence";
    case LM_FAULT_BAD_CONFIG:
        return "bad_config";
    case LM_FAULT_COMMAND_TIMEOUT:
        return "command_timeout";
    case LM_FAULT_BUS_TX:
        return "bus_tx";
    case LM_FAULT_KNEE_IMPLAUSIBLE:
        return "knee_implausible";
    case LM_FAULT_CONTACT:
        return "contact";
    case LM_FAULT_HIP_ANGLE:
        return "hip_angle";
    case LM_FAULT_COUNT:
        break;
    }
    return "unknown";
}

uint16_t lm_fault_detail_ms(uint32_t us)
{
    uint32_t ms = us / 1000u;
    return (ms > 0xFFFFu) ? 0xFFFFu : (uint16_t)ms;
}

void lm_faultring_init(lm_faultring *r, uint8_t capacity)
{
    LM_ASSERT(r != NULL && capacity >= 1u);
    if (r == NULL) {
        return;
    }
    r->head = 0u;
    r->count = 0u;
    r->capacity = capacity >= 1u ? capacity : 1u;
}

bool lm_faultring_push(lm_faultring *r, lm_fault_report slot[], lm_fault_report report)
{
    if (r->count >= r->capacity) {
        return false;
    }
    unsigned tail = (unsigned)r->head + r->count; /* < 2 * capacity: one wrap at most */
    if (tail >= r->capacity) {
        tail -= r->capacity;
    }
    slot[tail] = report;
    r->count++;
    return true;
}

bool lm_faultring_peek(const lm_faultring *r, const lm_fault_report slot[],
                       lm_fault_report *out)
{
    if (r->count == 0u) {
        return false;
    }
    *out = slot[r->head];
    return true;
}

void lm_faultring_pop(lm_faultring *r)
{
    if (r->count == 0u) {
        return;
    }
    r->head = (uint8_t)(r->head + 1u < r->capacity ? r->head + 1u : 0u);
    r->count--;
}

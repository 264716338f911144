/* A node's transmit side: see cantx.h. */
#include "locomata/cantx.h"

#include <stddef.h>

void lm_txtimer_init(lm_txtimer *t)
{
    LM_ASSERT(t != NULL);
    if (t == NULL) {
        return;
    }
    t->last_us = 0u;
    t->sent = false;
}

lm_err lm_cantx_send(lm_hal_port *port, const lm_msg *m, uint16_t *id)
{
    lm_can_frame f;
    if (id != NULL) {
        *id = 0u;
    }
    lm_err e = lm_can_encode(m, &f);
    LM_ASSERT(e == LM_OK);
    if (e != LM_OK) {
        return e;
    }
    if (id != NULL) {
        *id = f.id;
    }
    return lm_hal_can_send(port, &f) ? LM_OK : LM_E_CAN_TX_REFUSED;
}

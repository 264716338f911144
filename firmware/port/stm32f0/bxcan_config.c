/* Pure parts of the bxCAN port (see bxcan_config.h): no register access, no float. */
#include "bxcan_config.h"

#include <stddef.h>

#include "locomata/can_proto.h"

lm_bxcan_timing_err lm_bxcan_bit_timing(const lm_bxcan_timing_req *req, lm_bxcan_timing *out)
{
    if (req == NULL || out == NULL || req->pclk_hz == 0u || req->bitrate == 0u ||
        req->sample_permille < 500u || req->sample_permille > 950u || req->sjw_tq < 1u ||
        req->sjw_tq > LM_BXCAN_SJW_MAX) {
        return LM_BXCAN_TIMING_BAD_ARG;
    }
    if (req->pclk_hz % req->bitrate != 0u) {
        return LM_BXCAN_TIMING_NO_DIVISOR;
    }
    const uint32_t clocks_per_bit = req->pclk_hz / req->bitrate;
    const uint32_t sjw = req->sjw_tq;
    uint32_t best_tq = 0u, best_bs1 = 0u, best_err = 0u;
    /* from many tq per bit down to few: a later candidate replaces the best only when
     * strictly nearer, so ties keep more tq per bit */
    for (uint32_t tq = LM_BXCAN_TQ_MAX; tq >= LM_BXCAN_TQ_MIN; tq--) {
        if (clocks_per_bit % tq != 0u || clocks_per_bit / tq > LM_BXCAN_BRP_MAX) {
            continue;
        }
        /* the sample point (1 + bs1) / tq nearest the wanted one, halves rounded up (to the
         * later point); the error is V-shaped in bs1, so clamping the rounded value into
         * the allowed range gives the best allowed split */
        uint32_t bs1 = (req->sample_permille * tq + 500u) / 1000u - 1u;
        uint32_t bs2 = tq - 1u - bs1;
        const uint32_t bs2_min = sjw;  /* >= 1 */
        if (bs2 < bs2_min) {
            bs2 = bs2_min;
        } else if (bs2 > LM_BXCAN_BS2_MAX) {
            bs2 = LM_BXCAN_BS2_MAX;
        }
        bs1 = tq - 1u - bs2;
        if (bs1 > LM_BXCAN_BS1_MAX) {
            bs1 = LM_BXCAN_BS1_MAX;  /* then bs2 = tq - 17 <= 8 */
        }
        if (bs1 < sjw) {
            continue;
        }
        /* error in units of 1/(1000 tq) of a bit; across tq compare err_a / tq_a with
         * err_b / tq_b as err_a * tq_b < err_b * tq_a (all below 2^20) */
        const uint32_t num = (1u + bs1) * 1000u;
        const uint32_t want = req->sample_permille * tq;
        const uint32_t err = num > want ? num - want : want - num;
        if (best_tq == 0u || err * best_tq < best_err * tq) {
            best_tq = tq;
            best_bs1 = bs1;
            best_err = err;
        }
    }
    if (best_tq == 0u) {
        return LM_BXCAN_TIMING_NO_DIVISOR;
    }
    if (best_err > (uint32_t)req->sample_tol_permille * best_tq) {
        return LM_BXCAN_TIMING_SAMPLE_POINT;
    }
    const uint32_t prescaler = clocks_per_bit / best_tq;
    const uint32_t bs2 = best_tq - 1u - best_bs1;
    out->prescaler = (uint16_t)prescaler;
    out->tq_per_bit = (uint8_t)best_tq;
    out->bs1 = (uint8_t)best_bs1;
    out->bs2 = (uint8_t)bs2;
    out->sjw = (uint8_t)sjw;
    out->sample_permille = (uint16_t)(((1u + best_bs1) * 1000u + best_tq / 2u) / best_tq);
    out->bitrate = req->pclk_hz / (prescaler * best_tq);
    out->btr = ((prescaler - 1u) << 0) | ((best_bs1 - 1u) << 16) | ((bs2 - 1u) << 20) |
               ((sjw - 1u) << 24);
    return LM_BXCAN_TIMING_OK;
}

uint16_t lm_bxcan_filter_slot(uint16_t id)
{
    return (uint16_t)((uint32_t)(id & 0x7FFu) << 5);
}

/* The id in slot i of the list: 0x010, then FAULT, LEG_FB and HEARTBEAT of legs 1..k; slots
 * past the list repeat its last id. */
static uint16_t slot_id(unsigned i, unsigned legs)
{
    static const uint16_t base[3] = {LM_CAN_ID_FAULT_BASE, LM_CAN_ID_LEG_FB_BASE,
                                     LM_CAN_ID_HEARTBEAT_BASE};
    if (i == 0u) {
        return (uint16_t)LM_CAN_ID_CTRL_CMD;
    }
    if (i > 3u * legs) {
        i = 3u * legs;
    }
    i -= 1u;
    return (uint16_t)(base[i / legs] + i % legs + 1u);
}

bool lm_bxcan_filters_for_legs(uint8_t legs, lm_bxcan_filters *out)
{
    if (out == NULL || legs < 1u || legs > LM_CAN_NODE_LEG_MAX) {
        return false;
    }
    const unsigned ids = 1u + 3u * legs;
    lm_bxcan_filters f = {0};
    f.ids = (uint8_t)ids;
    f.banks = (uint8_t)((ids + 3u) / 4u);
    for (unsigned b = 0u; b < f.banks; b++) {
        uint32_t slot[4];
        for (unsigned s = 0u; s < 4u; s++) {
            slot[s] = lm_bxcan_filter_slot(slot_id(4u * b + s, legs));
        }
        f.fr1[b] = slot[0] | (slot[1] << 16);
        f.fr2[b] = slot[2] | (slot[3] << 16);
    }
    f.fm1r = (1u << f.banks) - 1u;
    f.fa1r = f.fm1r;
    *out = f;
    return true;
}

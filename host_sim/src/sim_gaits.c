/* Gait selection (catalog name or file) and --list-gaits. */
#include "sim_gaits.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <math.h>

#include <cjson/cJSON.h>

#include "locomata/async.h"
#include "locomata/combinational.h"
#include "locomata/ctrlnode.h"
#include "locomata/gait_catalog.h"
#include "locomata/shiftreg.h"
#include "locomata/tickgen.h"
#include "sim_cli.h"
#include "sim_err.h"
#include "sim_gaitfile.h"
#include "sim_metrics.h"

const char *sim_gaits_default(const sim_machine *m)
{
    if (m->legs == 4) {
        return SIM_DEFAULT_GAIT;
    }
    if (m->legs == 6) {
        return SIM_DEFAULT_GAIT_HEXAPOD;
    }
    for (unsigned id = 0; id < lm_gait_catalog_count(); id++) {
        const lm_gait_catalog_entry *e = lm_gait_catalog_get((uint8_t)id);
        if ((int)e->gait.legs == m->legs) {
            return e->name;
        }
    }
    return NULL;
}

/* The reason a firmware controller's own init gives for refusing g, in words; 0 if it takes
 * it.  The controllers are initialised in scratch storage exactly as the controller node
 * does at SELECT (ctrlnode.c's ctrl_init: default settings, the cycle given). */
int sim_gaits_refusal(const lm_gait *g, lm_ctrl_kind kind, uint32_t cycle_us, char *why,
                      size_t why_size)
{
    static lm_shiftreg sreg;
    static lm_comb comb;
    static lm_async async;
    char a[LM_GAIT_MAX_LEGS + 1], b[LM_GAIT_MAX_LEGS + 1], c[LM_GAIT_MAX_LEGS + 1];
    lm_gait_where where;
    memset(&where, 0, sizeof where);
    lm_err e = LM_OK;
    switch (kind) {
    case LM_CTRL_SYNC:
    case LM_CTRL_COMBINATIONAL: {
        lm_sync_config sc;
        lm_sync_default_config(&sc, cycle_us);
        if (kind == LM_CTRL_SYNC) {
            e = lm_shiftreg_init(&sreg, g, &sc, &where);
            break;
        }
        lm_comb_why cw;
        e = lm_comb_init(&comb, g, &sc, &cw);
        if (e == LM_E_NOT_MARKOV) {
            sim_row_string(cw.state, g->legs, a);
            sim_row_string(cw.pred[0], g->legs, b);
            sim_row_string(cw.pred[1], g->legs, c);
            snprintf(why, why_size,
                     "it is not Markov (Definition 15): state %s has two predecessors, %s and "
                     "%s, so no combinational network next = f(state) exists",
                     a, b, c);
            return -1;
        }
        where = cw.where;
        break;
    }
    case LM_CTRL_ASYNC:
    case LM_CTRL_ASYNC_ROBUST: {
        lm_async_config ac;
        lm_async_default_config(&ac, kind);
        e = lm_async_init(&async, g, &ac, 0u, &where);
        unsigned n = g->rows;
        if (e == LM_E_ASYNC_NOT_CONNECTED && where.row < n) {
            unsigned r = where.row, p = (r + n - 1u) % n;
            sim_row_string(g->row[p], g->legs, a);
            sim_row_string(g->row[r], g->legs, b);
            unsigned changed = 0;
            for (unsigned i = 0; i < g->legs; i++) {
                changed += ((g->row[p] ^ g->row[r]) >> i) & 1u;
            }
            snprintf(why, why_size,
                     "it is not connected (Definition 14): row %u %s follows row %u %s with %u "
                     "legs changing at once, a simultaneous event (a singular gait, Theorem 4) "
                     "that no sequence of single h-bit events produces",
                     r, b, p, a, changed);
            return -1;
        }
        if (e == LM_E_ASYNC_NO_SENSOR && where.row < n) {
            sim_row_string(g->row[where.row], g->legs, a);
            snprintf(why, why_size,
                     "no sensor position: when leg %u lands (at the end of row %u %s) the leg that "
                     "landed before it is raised, so no h2 switch can mark the landing",
                     (unsigned)where.leg, (unsigned)where.row, a);
            return -1;
        }
        if (e == LM_E_ASYNC_LEGS) {
            snprintf(why, why_size, "it has %u leg: no other leg's h2 can mark its landing",
                     (unsigned)g->legs);
            return -1;
        }
        break;
    }
    case LM_CTRL_KIND_COUNT:
        snprintf(why, why_size, "not a controller");
        return -1;
    }
    if (e == LM_OK) {
        return 0;
    }
    snprintf(why, why_size, "%s (row %u, leg %u)", lm_err_name(e), (unsigned)where.row,
             (unsigned)where.leg);
    return -1;
}

int sim_gaits_support_refusal(const lm_gait *g, const sim_machine *mach, char *why,
                              size_t why_size)
{
    uint8_t row = 0;
    unsigned feet = lm_gait_min_support(g, &row);
    if (feet >= (unsigned)mach->min_support_legs) {
        return 0;
    }
    char s[LM_GAIT_MAX_LEGS + 1];
    sim_row_string(g->row[row], g->legs, s);
    snprintf(why, why_size,
             "row %u %s has %u feet down; the machine '%s' walks statically and stands on "
             "at least %u (its min_support_legs: no support polygon with fewer)",
             (unsigned)row, s, feet, mach->name, (unsigned)mach->min_support_legs);
    return -1;
}

void sim_gaits_choose(const char *name, const char *file, const sim_machine *mach,
                      const char *machine_arg, double cycle_s, sim_gait_choice *out)
{
    char list[600];
    snprintf(list, sizeof list, "host_sim --list-gaits%s%s lists the catalog gaits it walks",
             machine_arg != NULL ? " --machine " : "", machine_arg != NULL ? machine_arg : "");
    const int legs = mach->legs;
    memset(out, 0, sizeof *out);
    const char *ticks_field = NULL;
    if (file != NULL) {
        char err[512];
        if (sim_gaitfile_read_ticks(file, &out->gait, &ticks_field, err, sizeof err) != 0) {
            sim_fail(2, "--gait-file %s", err);
        }
        out->id = -1;
        for (unsigned id = 0; id < lm_gait_catalog_count(); id++) {
            const lm_gait_catalog_entry *e = lm_gait_catalog_get((uint8_t)id);
            if (lm_gait_same_realization(&e->gait, &out->gait)) {
                out->id = (int)id;
                out->label = e->name;
                break;
            }
        }
        if (out->id < 0) {
            /* not a catalog gait: the controller node boots with it as its custom gait */
            out->id = LM_CTRLNODE_GAIT_CUSTOM;
            out->custom = true;
            out->label = file;
        }
    } else {
        int id = lm_gait_catalog_find(name);
        if (id < 0) {
            sim_fail(2, "--gait: unknown gait '%s' (%s)", name, list);
        }
        out->id = id;
        out->gait = lm_gait_catalog_get((uint8_t)id)->gait;
        out->label = lm_gait_catalog_get((uint8_t)id)->name;
    }
    uint64_t ticks = 0;
    for (unsigned r = 0; r < out->gait.rows; r++) {
        ticks += out->gait.duration[r];
    }
    /* the cycle time goes over CAN in whole ms (sim_operator.c): a tick must last >= 1 us */
    uint64_t cycle_us = (uint64_t)llround(cycle_s * 1000.0) * 1000u;
    if (file != NULL && (ticks > cycle_us ||
                         (out->custom && ticks > LM_TICKGEN_CYCLE_MAX_US / LM_CTRLNODE_DEFAULT_TICK_US))) {
        sim_fail(2, "--gait-file %s: field '%s': a cycle of %llu ticks is too many for the "
                    "controller node (a tick must last at least 1 us at --cycle-time %g s, and "
                    "the node boots with %u us ticks: at most %llu ticks)",
                 file, ticks_field, (unsigned long long)ticks, cycle_s,
                 (unsigned)LM_CTRLNODE_DEFAULT_TICK_US,
                 (unsigned long long)(cycle_us < LM_TICKGEN_CYCLE_MAX_US / LM_CTRLNODE_DEFAULT_TICK_US
                                          ? cycle_us
                                          : LM_TICKGEN_CYCLE_MAX_US / LM_CTRLNODE_DEFAULT_TICK_US));
    }
    if ((int)out->gait.legs != legs) {
        sim_fail(2, "gait '%s' has %u legs; the machine '%s' has %d (%s)", out->label,
                 (unsigned)out->gait.legs, mach->name, legs, list);
    }
    char why[512];
    if (sim_gaits_support_refusal(&out->gait, mach, why, sizeof why) != 0) {
        sim_fail(2, "gait '%s' refused: %s (%s)", out->label, why, list);
    }
}

void sim_gaits_check_controller(const sim_gait_choice *g, lm_ctrl_kind kind, double cycle_s)
{
    char why[512];
    uint32_t cycle_us = (uint32_t)llround(cycle_s * 1000.0) * 1000u;
    if (sim_gaits_refusal(&g->gait, kind, cycle_us, why, sizeof why) != 0) {
        sim_fail(2, "--controller %s refuses gait '%s': %s", sim_ctrl_name(kind), g->label, why);
    }
}

void sim_gaits_list(bool json, const sim_machine *mach, double cycle_s)
{
    unsigned n = lm_gait_catalog_count();
    uint32_t cycle_us = (uint32_t)llround(cycle_s * 1000.0) * 1000u;
    cJSON *arr = json ? cJSON_CreateArray() : NULL;
    if (!json) {
        printf("gaits of the %d-legged machine '%s'\n", mach->legs, mach->name);
        printf("%-3s  %-38s %-5s  %-40s %s\n", "id", "name", "rows", "controllers",
               "matrix / durations");
    }
    for (unsigned id = 0; id < n; id++) {
        const lm_gait_catalog_entry *e = lm_gait_catalog_get((uint8_t)id);
        if ((int)e->gait.legs != mach->legs) {
            continue;
        }
        char rows[LM_GAIT_MAX_ROWS * (LM_GAIT_MAX_LEGS + 1) + 1] = "";
        char durs[LM_GAIT_MAX_ROWS * 12] = "";
        char ctrls[64] = "";
        cJSON *m = NULL, *d = NULL, *cs = NULL, *refused = NULL;
        if (json) {
            m = cJSON_CreateArray();
            d = cJSON_CreateArray();
            cs = cJSON_CreateArray();
            refused = cJSON_CreateObject();
        }
        char support[512];
        bool stands = sim_gaits_support_refusal(&e->gait, mach, support, sizeof support) == 0;
        for (unsigned k = 0; k < (unsigned)LM_CTRL_KIND_COUNT; k++) {
            char why[512];
            const char *cn = sim_ctrl_name((lm_ctrl_kind)k);
            if (!stands) {
                snprintf(why, sizeof why, "%s", support);
                if (json) {
                    cJSON_AddStringToObject(refused, cn, why);
                }
            } else if (sim_gaits_refusal(&e->gait, (lm_ctrl_kind)k, cycle_us, why, sizeof why) == 0) {
                if (json) {
                    cJSON_AddItemToArray(cs, cJSON_CreateString(cn));
                } else {
                    strcat(ctrls, ctrls[0] ? "," : "");
                    strcat(ctrls, cn);
                }
            } else if (json) {
                cJSON_AddStringToObject(refused, cn, why);
            }
        }
        if (!stands && !json) {
            snprintf(ctrls, sizeof ctrls, "none: %u feet down in a row",
                     (unsigned)lm_gait_min_support(&e->gait, NULL));
        }
        for (unsigned r = 0; r < e->gait.rows; r++) {
            char s[LM_GAIT_MAX_LEGS + 1];
            sim_row_string(e->gait.row[r], e->gait.legs, s);
            if (json) {
                cJSON_AddItemToArray(m, cJSON_CreateString(s));
                cJSON_AddItemToArray(d, cJSON_CreateNumber((double)e->gait.duration[r]));
            } else {
                char t[16];
                strcat(rows, r ? "," : "");
                strcat(rows, s);
                snprintf(t, sizeof t, "%s%u", r ? "," : "", (unsigned)e->gait.duration[r]);
                strcat(durs, t);
            }
        }
        if (json) {
            cJSON *o = cJSON_CreateObject();
            cJSON_AddNumberToObject(o, "id", id);
            cJSON_AddStringToObject(o, "name", e->name);
            cJSON_AddStringToObject(o, "source", e->source);
            cJSON_AddNumberToObject(o, "legs", e->gait.legs);
            cJSON_AddItemToObject(o, "matrix", m);
            cJSON_AddItemToObject(o, "durations", d);
            cJSON_AddBoolToObject(o, "connected", lm_gait_is_connected(&e->gait));
            cJSON_AddBoolToObject(o, "markov", lm_gait_is_markov(&e->gait, NULL));
            cJSON_AddItemToObject(o, "controllers", cs);
            cJSON_AddItemToObject(o, "refused", refused);
            cJSON_AddItemToArray(arr, o);
        } else {
            printf("%-3u  %-38s %-5u  %-40s %s / %s\n", id, e->name, (unsigned)e->gait.rows, ctrls,
                   rows, durs);
        }
    }
    if (json) {
        char *s = cJSON_Print(arr);
        printf("%s\n", s);
        free(s);
        cJSON_Delete(arr);
    }
}

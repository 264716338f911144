/* Gait selection (catalog name or file) and --list-gaits. */
#include "sim_gaits.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <math.h>

#include <cjson/cJSON.h>

#include "locomata/ctrlnode.h"
#include "locomata/gait_catalog.h"
#include "locomata/tickgen.h"
#include "sim_err.h"
#include "sim_gaitfile.h"
#include "sim_metrics.h"

void sim_gaits_choose(const char *name, const char *file, int legs, double cycle_s,
                      sim_gait_choice *out)
{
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
            sim_fail(2, "--gait: unknown gait '%s' (host_sim --list-gaits lists the %u catalog gaits)",
                     name, (unsigned)lm_gait_catalog_count());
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
        sim_fail(2, "gait '%s' has %u legs; the simulated machine has %d", out->label,
                 (unsigned)out->gait.legs, legs);
    }
}

void sim_gaits_list(bool json)
{
    unsigned n = lm_gait_catalog_count();
    cJSON *arr = json ? cJSON_CreateArray() : NULL;
    if (!json) {
        printf("%-3s  %-38s %-5s  %s\n", "id", "name", "rows", "matrix / durations");
    }
    for (unsigned id = 0; id < n; id++) {
        const lm_gait_catalog_entry *e = lm_gait_catalog_get((uint8_t)id);
        char rows[LM_GAIT_MAX_ROWS * (LM_GAIT_MAX_LEGS + 1) + 1] = "";
        char durs[LM_GAIT_MAX_ROWS * 12] = "";
        cJSON *m = NULL, *d = NULL;
        if (json) {
            m = cJSON_CreateArray();
            d = cJSON_CreateArray();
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
            cJSON_AddItemToObject(o, "matrix", m);
            cJSON_AddItemToObject(o, "durations", d);
            cJSON_AddItemToArray(arr, o);
        } else {
            printf("%-3u  %-38s %-5u  %s / %s\n", id, e->name, (unsigned)e->gait.rows, rows, durs);
        }
    }
    if (json) {
        char *s = cJSON_Print(arr);
        printf("%s\n", s);
        free(s);
        cJSON_Delete(arr);
    }
}

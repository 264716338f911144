/* --schedule: parse the entries and check them against the machine (sim_schedule.h). */
#define _POSIX_C_SOURCE 200809L
#include "sim_schedule.h"
#include "sim_spec.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "locomata/gait_catalog.h"

/* The longest spec taken (a copy is cut into entries). */
#define SIM_SCHED_SPEC_MAX 2048

static long tau_ms(double tau_s)
{
    return lround(tau_s * 1000.0);
}

static int parse_entry(const sim_spec_ctx *c, int k, char *tok, int legs, double max_t_s,
                       sim_sched_entry *e)
{
    char text[128];
    snprintf(text, sizeof text, "%.100s", tok);
    char *f[3] = {tok, NULL, NULL};
    int nf = 1;
    for (char *p = tok; *p != '\0'; p++) {
        if (*p == ':') {
            if (nf == 3) {
                return sim_spec_bad(c, "entry %d '%s': more than T:GAIT:TAU", k + 1, text);
            }
            *p = '\0';
            f[nf++] = p + 1;
        }
    }
    if (nf < 2) {
        return sim_spec_bad(c, "entry %d '%s': not T:GAIT[:TAU] (e.g. 0:crawl:6,20:crawl:4)",
                            k + 1, text);
    }
    char what[64];
    snprintf(what, sizeof what, "entry %d T", k + 1);
    if (sim_spec_number(c, what, f[0], 0.0, max_t_s, &e->t_s) != 0) {
        return -1;
    }
    if (f[1][0] == '\0') {
        return sim_spec_bad(c, "entry %d '%s': GAIT is empty", k + 1, text);
    }
    int id = lm_gait_catalog_find(f[1]);
    if (id < 0) {
        return sim_spec_bad(c, "entry %d '%s': GAIT '%s' is not a catalog gait "
                               "(host_sim --list-gaits)",
                            k + 1, text, f[1]);
    }
    const lm_gait_catalog_entry *ce = lm_gait_catalog_get((uint8_t)id);
    if (ce->gait.legs != legs) {
        return sim_spec_bad(c, "entry %d '%s': GAIT '%s' has %d legs, the machine %d", k + 1, text,
                            f[1], ce->gait.legs, legs);
    }
    e->gait_id = id;
    e->gait = ce->name;
    e->tau_given = nf == 3;
    e->tau_s = 0.0;
    if (e->tau_given) {
        snprintf(what, sizeof what, "entry %d TAU", k + 1);
        if (sim_spec_number(c, what, f[2], SIM_SCHED_TAU_MIN_S, SIM_SCHED_TAU_MAX_S, &e->tau_s) !=
            0) {
            return -1;
        }
    }
    return 0;
}

int sim_schedule_parse(const char *spec, int legs, double max_t_s, sim_schedule *out, char *err,
                       size_t size)
{
    sim_spec_ctx c = {"--schedule", spec, err, size};
    memset(out, 0, sizeof *out);
    if (strlen(spec) >= SIM_SCHED_SPEC_MAX) {
        return sim_spec_bad(&c, "longer than %d characters", SIM_SCHED_SPEC_MAX - 1);
    }
    char buf[SIM_SCHED_SPEC_MAX];
    snprintf(buf, sizeof buf, "%s", spec);
    /* entries are cut at every ',' (an empty one is an error, not skipped as strtok would) */
    char *p = buf;
    for (int k = 0;; k++) {
        char *comma = strchr(p, ',');
        if (comma != NULL) {
            *comma = '\0';
        }
        if (*p == '\0') {
            return sim_spec_bad(&c, "entry %d is empty", k + 1);
        }
        if (k >= SIM_SCHED_MAX) {
            return sim_spec_bad(&c, "more than %d entries", SIM_SCHED_MAX);
        }
        sim_sched_entry *e = &out->e[k];
        if (parse_entry(&c, k, p, legs, max_t_s, e) != 0) {
            return -1;
        }
        if (k == 0 && e->t_s != 0.0) {
            return sim_spec_bad(&c, "entry 1: T %g: the first entry must be at T 0 (the initial "
                                    "gait and cycle time)",
                                e->t_s);
        }
        if (k > 0 && !(e->t_s > out->e[k - 1].t_s)) {
            return sim_spec_bad(&c, "entry %d: T %g: the times must strictly increase (entry %d "
                                    "is at %g)",
                                k + 1, e->t_s, k, out->e[k - 1].t_s);
        }
        out->n = k + 1;
        if (comma == NULL) {
            break;
        }
        p = comma + 1;
    }
    return 0;
}

int sim_schedule_resolve(const char *spec, double cycle_s, sim_schedule *s, char *err, size_t size)
{
    sim_spec_ctx c = {"--schedule", spec, err, size};
    for (int k = 0; k < s->n; k++) {
        sim_sched_entry *e = &s->e[k];
        if (!e->tau_given) {
            e->tau_s = k == 0 ? cycle_s : s->e[k - 1].tau_s;
        }
        if (k > 0 && e->gait_id == s->e[k - 1].gait_id &&
            tau_ms(e->tau_s) == tau_ms(s->e[k - 1].tau_s)) {
            return sim_spec_bad(&c, "entry %d: %s at %g s changes neither the gait nor TAU "
                                    "(%g s)",
                                k + 1, e->gait, e->t_s, e->tau_s);
        }
    }
    return 0;
}

bool sim_schedule_is_gait(const sim_schedule *s, int k)
{
    return k > 0 && s->e[k].gait_id != s->e[k - 1].gait_id;
}

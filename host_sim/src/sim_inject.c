/* --inject: parse the specs and apply the active ones each step (sim_inject.h). */
#define _POSIX_C_SOURCE 200809L
#include "sim_inject.h"
#include "sim_spec.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim_model.h"

static const char *const signal_names[SIM_SIG_COUNT] = {
    "h1", "h2", "h3", "contact", "knee_raised", "knee_lowered",
};

const char *sim_signal_name(sim_signal s)
{
    return (unsigned)s < SIM_SIG_COUNT ? signal_names[s] : "?";
}



static int whole(const sim_spec_ctx *c, const char *what, const char *v, int lo, int hi, int *out)
{
    char *end = NULL;
    if (!(v[0] >= '0' && v[0] <= '9')) {
        return sim_spec_bad(c, "%s '%s' is not a whole number %d..%d", what, v, lo, hi);
    }
    errno = 0;
    long x = strtol(v, &end, 10);
    if (*end != '\0' || errno != 0 || x < lo || x > hi) {
        return sim_spec_bad(c, "%s '%s' is not a whole number %d..%d", what, v, lo, hi);
    }
    *out = (int)x;
    return 0;
}

/* node=legN|controller */
static int node_of(const sim_spec_ctx *c, const char *v, int legs, int *out)
{
    if (strcmp(v, "controller") == 0) {
        *out = 0;
        return 0;
    }
    if (strncmp(v, "leg", 3) == 0 && v[3] >= '1' && v[3] <= '9' && v[4] == '\0' &&
        v[3] - '0' <= legs) {
        *out = v[3] - '0';
        return 0;
    }
    return sim_spec_bad(c, "node '%s' is not controller or leg1..leg%d", v, legs);
}

static int when(const sim_spec_ctx *c, const char *w, sim_injection *o)
{
    char buf[64];
    if (strlen(w) >= sizeof buf) {
        return sim_spec_bad(c, "time '%s' is too long", w);
    }
    strcpy(buf, w);
    char *dots = strstr(buf, "..");
    double t0 = 0, t1 = 0;
    if (dots != NULL) {
        *dots = '\0';
        if (sim_spec_number(c, "start time", buf, 0, SIM_INJECT_MAX_T_S, &t0) != 0 ||
            sim_spec_number(c, "end time", dots + 2, 0, SIM_INJECT_MAX_T_S, &t1) != 0) {
            return -1;
        }
        if (!(t1 > t0)) {
            return sim_spec_bad(c, "time range %s: the end must come after the start", w);
        }
        o->has_end = true;
        o->t1_us = (uint64_t)llround(t1 * 1e6);
    } else {
        if (sim_spec_number(c, "time", buf, 0, SIM_INJECT_MAX_T_S, &t0) != 0) {
            return -1;
        }
        o->has_end = false;
        o->t1_us = UINT64_MAX;
    }
    o->t0_us = (uint64_t)llround(t0 * 1e6);
    return 0;
}

/* The parameters each kind takes (all required). */
typedef struct {
    const char *kind;
    sim_inj_kind k;
    const char *keys[4];
} kind_def;

static const kind_def kinds[] = {
    {"stuck", SIM_INJ_STUCK, {"leg", "signal", "value", NULL}},
    {"silent", SIM_INJ_SILENT, {"node", NULL, NULL, NULL}},
    {"busoff", SIM_INJ_BUSOFF, {"node", NULL, NULL, NULL}},
    {"drop", SIM_INJ_DROP, {"rate", NULL, NULL, NULL}},
    {"garbage", SIM_INJ_GARBAGE, {"rate", NULL, NULL, NULL}},
    {"delay", SIM_INJ_DELAY, {"node", "ms", NULL, NULL}},
    {"slow", SIM_INJ_SLOW, {"leg", "joint", "scale", NULL}},
    {"jam", SIM_INJ_JAM, {"leg", "joint", NULL, NULL}},
};

static int param(const sim_spec_ctx *c, const kind_def *kd, const char *key, const char *v, int legs,
                 sim_injection *o)
{
    if (strcmp(key, "leg") == 0) {
        return whole(c, "leg", v, 1, legs, &o->leg);
    }
    if (strcmp(key, "node") == 0) {
        return node_of(c, v, legs, &o->node);
    }
    if (strcmp(key, "signal") == 0) {
        for (int s = 0; s < SIM_SIG_COUNT; s++) {
            if (strcmp(v, signal_names[s]) == 0) {
                o->signal = (sim_signal)s;
                return 0;
            }
        }
        return sim_spec_bad(c, "signal '%s' is not one of h1 h2 h3 contact knee_raised knee_lowered", v);
    }
    if (strcmp(key, "value") == 0) {
        if (strcmp(v, "0") != 0 && strcmp(v, "1") != 0) {
            return sim_spec_bad(c, "value '%s' is not 0 or 1", v);
        }
        o->value = v[0] - '0';
        return 0;
    }
    if (strcmp(key, "rate") == 0) {
        return sim_spec_number(c, "rate", v, 0.0, 1.0, &o->rate);
    }
    if (strcmp(key, "ms") == 0) {
        if (sim_spec_number(c, "ms", v, 1.0, SIM_INJECT_MAX_DELAY_MS, &o->ms) != 0) {
            return -1;
        }
        return 0;
    }
    if (strcmp(key, "joint") == 0) {
        if (strcmp(v, "hip") == 0) {
            o->joint = 0;
        } else if (strcmp(v, "knee") == 0) {
            o->joint = 1;
        } else {
            return sim_spec_bad(c, "joint '%s' is not hip or knee", v);
        }
        return 0;
    }
    if (strcmp(key, "scale") == 0) {
        return sim_spec_number(c, "scale", v, 0.01, 1.0, &o->scale);
    }
    (void)kd;
    return sim_spec_bad(c, "unknown parameter '%s'", key);
}

int sim_inject_parse(const char *spec, int legs, sim_injection *out, char *err, size_t size)
{
    sim_spec_ctx c = {"--inject", spec, err, size};
    memset(out, 0, sizeof *out);
    out->spec = spec;
    char buf[256];
    if (strlen(spec) >= sizeof buf) {
        return sim_spec_bad(&c, "longer than %zu characters", sizeof buf - 1);
    }
    strcpy(buf, spec);
    char *colon = strchr(buf, ':');
    if (colon == NULL) {
        return sim_spec_bad(&c, "expected KIND:PARAMS@TIME (KIND one of stuck silent busoff drop garbage "
                       "delay slow jam)");
    }
    *colon = '\0';
    const kind_def *kd = NULL;
    for (size_t i = 0; i < sizeof kinds / sizeof kinds[0]; i++) {
        if (strcmp(buf, kinds[i].kind) == 0) {
            kd = &kinds[i];
        }
    }
    if (kd == NULL) {
        return sim_spec_bad(&c, "kind '%s' is not one of stuck silent busoff drop garbage delay slow jam",
                   buf);
    }
    out->kind = kd->k;
    char *at = strrchr(colon + 1, '@');
    if (at == NULL) {
        return sim_spec_bad(&c, "no '@TIME' (e.g. @8 or @8..12, simulation seconds)");
    }
    *at = '\0';
    if (when(&c, at + 1, out) != 0) {
        return -1;
    }
    bool seen[4] = {false, false, false, false};
    char *save = NULL;
    if (colon[1] == '\0') {
        return sim_spec_bad(&c, "no parameters (%s takes %s%s%s%s%s)", kd->kind, kd->keys[0],
                   kd->keys[1] ? "," : "", kd->keys[1] ? kd->keys[1] : "", kd->keys[2] ? "," : "",
                   kd->keys[2] ? kd->keys[2] : "");
    }
    for (char *tok = strtok_r(colon + 1, ",", &save); tok != NULL; tok = strtok_r(NULL, ",", &save)) {
        char *eq = strchr(tok, '=');
        if (eq == NULL) {
            return sim_spec_bad(&c, "parameter '%s' is not KEY=VALUE", tok);
        }
        *eq = '\0';
        int slot = -1;
        for (int k = 0; k < 4 && kd->keys[k] != NULL; k++) {
            if (strcmp(tok, kd->keys[k]) == 0) {
                slot = k;
            }
        }
        if (slot < 0) {
            return sim_spec_bad(&c, "%s takes no parameter '%s'", kd->kind, tok);
        }
        if (seen[slot]) {
            return sim_spec_bad(&c, "parameter '%s' given twice", tok);
        }
        seen[slot] = true;
        if (param(&c, kd, tok, eq + 1, legs, out) != 0) {
            return -1;
        }
    }
    for (int k = 0; k < 4 && kd->keys[k] != NULL; k++) {
        if (!seen[k]) {
            return sim_spec_bad(&c, "%s needs '%s='", kd->kind, kd->keys[k]);
        }
    }
    return 0;
}

static lm_hal_port *port_of(sim_nodes *nodes, int node)
{
    if (node == 0) {
        return nodes->have_ctrl ? nodes->ctrl_port : NULL;
    }
    return node <= nodes->legs ? nodes->leg_port[node - 1] : NULL;
}

void sim_inject_apply(const sim_injection *inj, int n, uint64_t t_us, sim_nodes *nodes,
                      sim_bus *bus, int legs, bool have_plant)
{
    /* recomputed from scratch every step: the faults of the injections active now */
    double scale[SIM_MAX_LEGS][2];
    bool jam[SIM_MAX_LEGS][2];
    for (int i = 0; i < SIM_MAX_LEGS; i++) {
        nodes->stuck_mask[i] = 0;
        nodes->stuck_value[i] = 0;
        scale[i][0] = scale[i][1] = 1.0;
        jam[i][0] = jam[i][1] = false;
    }
    for (int p = 0; p < bus->ports; p++) {
        memset(&bus->port[p].fault, 0, sizeof bus->port[p].fault);
    }
    double keep_drop = 1.0, keep_clean = 1.0;
    for (int k = 0; k < n; k++) {
        const sim_injection *x = &inj[k];
        if (t_us < x->t0_us || t_us >= x->t1_us) {
            continue;
        }
        lm_hal_port *port = NULL;
        switch (x->kind) {
        case SIM_INJ_STUCK:
            nodes->stuck_mask[x->leg - 1] |= (uint8_t)(1u << x->signal);
            if (x->value) {
                nodes->stuck_value[x->leg - 1] |= (uint8_t)(1u << x->signal);
            } else {
                nodes->stuck_value[x->leg - 1] &= (uint8_t)~(1u << x->signal);
            }
            break;
        case SIM_INJ_SILENT:
        case SIM_INJ_BUSOFF:
        case SIM_INJ_DELAY:
            port = port_of(nodes, x->node);
            if (port == NULL) {
                break; /* not hosted here (checked at setup) */
            }
            if (x->kind == SIM_INJ_SILENT) {
                port->fault.silent = true;
            } else if (x->kind == SIM_INJ_BUSOFF) {
                port->fault.busoff = true;
            } else {
                uint32_t d = (uint32_t)llround(x->ms * 1000.0);
                port->fault.delay_us = d > port->fault.delay_us ? d : port->fault.delay_us;
            }
            break;
        case SIM_INJ_DROP:
            keep_drop *= 1.0 - x->rate;
            break;
        case SIM_INJ_GARBAGE:
            keep_clean *= 1.0 - x->rate;
            break;
        case SIM_INJ_SLOW:
            scale[x->leg - 1][x->joint] *= x->scale;
            break;
        case SIM_INJ_JAM:
            jam[x->leg - 1][x->joint] = true;
            break;
        }
    }
    bus->drop_rate = 1.0 - keep_drop;
    bus->garbage_rate = 1.0 - keep_clean;
    if (have_plant) {
        for (int i = 0; i < legs; i++) {
            for (int j = 0; j < 2; j++) {
                sim_model_set_joint_fault(i, j, scale[i][j], jam[i][j]);
            }
        }
    }
}

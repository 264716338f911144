/* --hip-rate-profile: parse a profile and evaluate r(t) (sim_rate.h). */
#define _POSIX_C_SOURCE 200809L
#include "sim_rate.h"
#include "sim_spec.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>



static int parse_steps(const sim_spec_ctx *c, char *body, sim_rate *o)
{
    char *save = NULL;
    for (char *tok = strtok_r(body, ",", &save); tok != NULL; tok = strtok_r(NULL, ",", &save)) {
        char *eq = strchr(tok, '=');
        if (eq == NULL) {
            return sim_spec_bad(c, "step '%s' is not T=S (time in seconds = rate)", tok);
        }
        *eq = '\0';
        if (o->nsteps >= SIM_RATE_MAX_STEPS) {
            return sim_spec_bad(c, "more than %d steps", SIM_RATE_MAX_STEPS);
        }
        int k = o->nsteps;
        char what[48];
        snprintf(what, sizeof what, "step %d time", k + 1);
        if (sim_spec_number(c, what, tok, 0.0, SIM_RATE_MAX_T_S, &o->step_t[k]) != 0) {
            return -1;
        }
        if (k == 0 && o->step_t[0] != 0.0) {
            return sim_spec_bad(c, "step 1 time %s: the first step must be at time 0", tok);
        }
        if (k > 0 && !(o->step_t[k] > o->step_t[k - 1])) {
            return sim_spec_bad(c, "step %d time %s: the times must strictly increase (step %d is at %g)",
                       k + 1, tok, k, o->step_t[k - 1]);
        }
        snprintf(what, sizeof what, "step %d rate", k + 1);
        if (sim_spec_number(c, what, eq + 1, SIM_RATE_MIN, SIM_RATE_MAX, &o->step_r[k]) != 0) {
            return -1;
        }
        o->nsteps++;
    }
    if (o->nsteps == 0) {
        return sim_spec_bad(c, "steps: needs at least one T=S, e.g. steps:0=1,10=1.3");
    }
    return 0;
}

/* KEY=VALUE parameters of sine: and walk:. */
typedef struct {
    const char *key;
    bool required;
    double lo, hi;
    double *out;
    bool seen;
} kv_def;

static int parse_kv(const sim_spec_ctx *c, const char *kind, char *body, kv_def *defs, int ndefs)
{
    char *save = NULL;
    for (char *tok = strtok_r(body, ",", &save); tok != NULL; tok = strtok_r(NULL, ",", &save)) {
        char *eq = strchr(tok, '=');
        if (eq == NULL) {
            return sim_spec_bad(c, "field '%s' is not KEY=VALUE", tok);
        }
        *eq = '\0';
        kv_def *d = NULL;
        for (int k = 0; k < ndefs; k++) {
            if (strcmp(tok, defs[k].key) == 0) {
                d = &defs[k];
            }
        }
        if (d == NULL) {
            return sim_spec_bad(c, "%s: takes no field '%s'", kind, tok);
        }
        if (d->seen) {
            return sim_spec_bad(c, "field '%s' given twice", tok);
        }
        d->seen = true;
        if (sim_spec_number(c, d->key, eq + 1, d->lo, d->hi, d->out) != 0) {
            return -1;
        }
    }
    for (int k = 0; k < ndefs; k++) {
        if (defs[k].required && !defs[k].seen) {
            return sim_spec_bad(c, "%s: needs '%s='", kind, defs[k].key);
        }
    }
    return 0;
}

static int parse_sine(const sim_spec_ctx *c, char *body, sim_rate *o)
{
    o->phase = 0.0;
    kv_def defs[] = {
        {"mean", true, SIM_RATE_MIN, SIM_RATE_MAX, &o->mean, false},
        {"amp", true, 0.0, SIM_RATE_MAX, &o->amp, false},
        {"period", true, 0.0, SIM_RATE_MAX_T_S, &o->period, false},
        {"phase", false, 0.0, 1.0, &o->phase, false},
    };
    if (parse_kv(c, "sine", body, defs, (int)(sizeof defs / sizeof defs[0])) != 0) {
        return -1;
    }
    if (!(o->period > 0.0)) {
        return sim_spec_bad(c, "period %g: must be more than 0 s", o->period);
    }
    if (o->mean - o->amp < SIM_RATE_MIN || o->mean + o->amp > SIM_RATE_MAX) {
        return sim_spec_bad(c, "amp %g: mean %g +- amp leaves %g..%g", o->amp, o->mean, SIM_RATE_MIN,
                   SIM_RATE_MAX);
    }
    return 0;
}

static int parse_walk(const sim_spec_ctx *c, char *body, unsigned long default_seed, sim_rate *o)
{
    double seed = -1.0;
    o->start = -1.0;
    kv_def defs[] = {
        {"lo", true, SIM_RATE_MIN, SIM_RATE_MAX, &o->lo, false},
        {"hi", true, SIM_RATE_MIN, SIM_RATE_MAX, &o->hi, false},
        {"sigma", true, 0.0, SIM_RATE_MAX, &o->sigma, false},
        {"dt", true, SIM_RATE_MIN_DT_S, SIM_RATE_MAX_T_S, &o->dt, false},
        {"start", false, SIM_RATE_MIN, SIM_RATE_MAX, &o->start, false},
        {"seed", false, 0.0, 4294967295.0, &seed, false},
    };
    if (parse_kv(c, "walk", body, defs, (int)(sizeof defs / sizeof defs[0])) != 0) {
        return -1;
    }
    if (!(o->hi >= o->lo)) {
        return sim_spec_bad(c, "hi %g is below lo %g", o->hi, o->lo);
    }
    if (defs[4].seen) {
        if (o->start < o->lo || o->start > o->hi) {
            return sim_spec_bad(c, "start %g is outside lo..hi = %g..%g", o->start, o->lo, o->hi);
        }
    } else {
        o->start = 0.5 * (o->lo + o->hi);
    }
    if (defs[5].seen) {
        if (seed != floor(seed)) {
            return sim_spec_bad(c, "seed %g is not a whole number", seed);
        }
        o->seed = (uint64_t)seed;
    } else {
        o->seed = (uint64_t)default_seed;
    }
    return 0;
}

int sim_rate_parse(const char *spec, unsigned long default_seed, sim_rate *out, char *err,
                   size_t size)
{
    sim_spec_ctx c = {"--hip-rate-profile", spec, err, size};
    memset(out, 0, sizeof *out);
    out->spec = spec;
    char buf[1024];
    if (strlen(spec) >= sizeof buf) {
        return sim_spec_bad(&c, "longer than %zu characters", sizeof buf - 1);
    }
    strcpy(buf, spec);
    char *colon = strchr(buf, ':');
    if (colon == NULL) {
        return sim_spec_bad(&c, "expected FORM:FIELDS (FORM one of steps sine walk)");
    }
    *colon = '\0';
    char *body = colon + 1;
    int rc;
    if (strcmp(buf, "steps") == 0) {
        out->kind = SIM_RATE_STEPS;
        rc = parse_steps(&c, body, out);
    } else if (strcmp(buf, "sine") == 0) {
        out->kind = SIM_RATE_SINE;
        rc = parse_sine(&c, body, out);
    } else if (strcmp(buf, "walk") == 0) {
        out->kind = SIM_RATE_WALK;
        rc = parse_walk(&c, body, default_seed, out);
    } else {
        return sim_spec_bad(&c, "form '%s' is not one of steps sine walk", buf);
    }
    if (rc != 0) {
        return rc;
    }
    sim_rate_reset(out);
    return 0;
}

/* splitmix64 (Steele, Lea & Flood 2014): the walk's own generator. */
static uint64_t splitmix64(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

/* uniform in (0, 1): 53 random bits, never 0 */
static double uniform(uint64_t *s)
{
    return ((double)(splitmix64(s) >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

/* one standard normal draw (Box-Muller, the cosine branch) */
static double normal(uint64_t *s)
{
    double u1 = uniform(s), u2 = uniform(s);
    return sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * u2);
}

/* x reflected into [lo, hi] (as often as it takes) */
static double reflect(double x, double lo, double hi)
{
    if (hi <= lo) {
        return lo;
    }
    for (int n = 0; n < 64 && (x < lo || x > hi); n++) {
        x = x < lo ? 2.0 * lo - x : 2.0 * hi - x;
    }
    return x < lo ? lo : (x > hi ? hi : x);
}

/* the walk's next point: the last one plus a normal(0, sigma) step, reflected into [lo, hi] */
static double walk_next(sim_rate *p, double from)
{
    return reflect(from + p->sigma * normal(&p->rng), p->lo, p->hi);
}

void sim_rate_reset(sim_rate *p)
{
    /* the walk's stream: its seed mixed once, so that seeds 0, 1, 2 ... start far apart */
    p->rng = p->seed ^ 0x6C6F636F6D617461ull; /* "locomata" */
    (void)splitmix64(&p->rng);
    p->k = 0;
    p->r = p->start;
    p->r_next = p->kind == SIM_RATE_WALK ? walk_next(p, p->start) : p->start;
}

double sim_rate_at(sim_rate *p, double t_s)
{
    switch (p->kind) {
    case SIM_RATE_NONE:
        return 1.0;
    case SIM_RATE_STEPS: {
        int k = 0;
        while (k + 1 < p->nsteps && t_s >= p->step_t[k + 1]) {
            k++;
        }
        return p->step_r[k];
    }
    case SIM_RATE_SINE:
        return p->mean + p->amp * sin(6.283185307179586 * (t_s / p->period + p->phase));
    case SIM_RATE_WALK: {
        /* the walk's points r_k at t = k dt, r linear between them: a continuous rate (a
         * jump of the support speed is a jolt the machine feels, docs/simulator.md) */
        double f = t_s > 0.0 ? t_s / p->dt : 0.0;
        double kf = floor(f);
        uint64_t k = kf < 1.8e19 ? (uint64_t)kf : UINT64_MAX;
        while (p->k < k) {
            p->r = p->r_next;
            p->r_next = walk_next(p, p->r);
            p->k++;
        }
        double x = p->r + (p->r_next - p->r) * (f - kf);
        return x < p->lo ? p->lo : (x > p->hi ? p->hi : x);
    }
    }
    return 1.0;
}

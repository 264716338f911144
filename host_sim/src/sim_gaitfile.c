#define _POSIX_C_SOURCE 200809L
#include "sim_gaitfile.h"
#include "sim_jsonfile.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

typedef sim_jsonfile_ctx ctx;

/** Largest gait file read, bytes. */
#define SIM_GAITFILE_MAX_FILE (1u << 24)

static uint64_t gcd(uint64_t a, uint64_t b)
{
    while (b != 0) {
        uint64_t t = a % b;
        a = b;
        b = t;
    }
    return a;
}

/* A non-negative rational from an integer JSON number or a "p/q" / "p" string. */
static int get_frac(const ctx *c, const cJSON *v, const char *field, int idx, uint64_t *num,
                    uint64_t *den)
{
    if (cJSON_IsNumber(v)) {
        double d = v->valuedouble;
        if (d < 0 || d > 1e9 || floor(d) != d) {
            return sim_jsonfile_fail(c, "field '%s'[%d]: %g is not a whole number >= 0 (write fractions as "
                           "\"p/q\" strings)",
                        field, idx, d);
        }
        *num = (uint64_t)d;
        *den = 1;
        return 0;
    }
    if (!cJSON_IsString(v)) {
        return sim_jsonfile_fail(c, "field '%s'[%d]: expected a number or a \"p/q\" string", field, idx);
    }
    const char *s = v->valuestring;
    char *end = NULL;
    errno = 0;
    if (s[0] == '-' || s[0] == '+' || s[0] == ' ') {
        return sim_jsonfile_fail(c, "field '%s'[%d]: '%s' is not a fraction p/q with p, q >= 0", field, idx, s);
    }
    unsigned long long p = strtoull(s, &end, 10), q = 1;
    if (end == s || errno != 0 || p > 1000000000ull) {
        return sim_jsonfile_fail(c, "field '%s'[%d]: '%s' is not a fraction p/q", field, idx, s);
    }
    if (*end == '/') {
        const char *qs = end + 1;
        if (*qs == '-' || *qs == '+' || *qs == ' ') {
            return sim_jsonfile_fail(c, "field '%s'[%d]: '%s' is not a fraction p/q", field, idx, s);
        }
        q = strtoull(qs, &end, 10);
        if (end == qs || errno != 0 || q > 1000000000ull) {
            return sim_jsonfile_fail(c, "field '%s'[%d]: '%s' is not a fraction p/q", field, idx, s);
        }
        if (q == 0) {
            return sim_jsonfile_fail(c, "field '%s'[%d]: '%s' has a zero denominator", field, idx, s);
        }
    }
    if (*end != '\0') {
        return sim_jsonfile_fail(c, "field '%s'[%d]: '%s' is not a fraction p/q", field, idx, s);
    }
    uint64_t g = gcd(p, q);
    *num = p / (g ? g : 1);
    *den = q / (g ? g : 1);
    return 0;
}

static int read_matrix(const ctx *c, const cJSON *root, lm_gait *g)
{
    const cJSON *m = cJSON_GetObjectItemCaseSensitive(root, "matrix");
    const cJSON *d = cJSON_GetObjectItemCaseSensitive(root, "durations");
    if (!cJSON_IsArray(m)) {
        return sim_jsonfile_fail(c, "field 'matrix': expected a list of row strings like \"0001\"");
    }
    if (!cJSON_IsArray(d)) {
        return sim_jsonfile_fail(c, "field 'durations': missing or not a list (one duration per row of "
                       "'matrix')");
    }
    int rows = cJSON_GetArraySize(m);
    if (rows < 1 || rows > (int)LM_GAIT_MAX_ROWS) {
        return sim_jsonfile_fail(c, "field 'matrix': %d rows (a gait has 1..%u rows)", rows, LM_GAIT_MAX_ROWS);
    }
    if (cJSON_GetArraySize(d) != rows) {
        return sim_jsonfile_fail(c, "field 'durations': %d entries for %d rows of 'matrix'",
                    cJSON_GetArraySize(d), rows);
    }
    memset(g, 0, sizeof *g);
    size_t legs = 0;
    for (int r = 0; r < rows; r++) {
        const cJSON *row = cJSON_GetArrayItem(m, r);
        if (!cJSON_IsString(row)) {
            return sim_jsonfile_fail(c, "field 'matrix'[%d]: expected a string of '0'/'1'", r);
        }
        size_t n = strlen(row->valuestring);
        if (r == 0) {
            legs = n;
            if (legs < 1 || legs > LM_GAIT_MAX_LEGS) {
                return sim_jsonfile_fail(c, "field 'matrix'[0]: '%s' has %zu legs (1..%u)", row->valuestring,
                            n, LM_GAIT_MAX_LEGS);
            }
        } else if (n != legs) {
            return sim_jsonfile_fail(c, "field 'matrix'[%d]: '%s' has %zu characters, row 0 has %zu", r,
                        row->valuestring, n, legs);
        }
        lm_row bits = 0;
        for (size_t i = 0; i < n; i++) {
            char ch = row->valuestring[i];
            if (ch != '0' && ch != '1') {
                return sim_jsonfile_fail(c, "field 'matrix'[%d]: '%s': character %zu is '%c', not '0' or '1'",
                            r, row->valuestring, i + 1, ch);
            }
            if (ch == '1') {
                bits = (lm_row)(bits | (1u << i));
            }
        }
        g->row[r] = bits;
    }
    g->legs = (uint8_t)legs;
    g->rows = (uint8_t)rows;
    /* durations as exact fractions, then scaled to whole ticks by the lcm of denominators */
    uint64_t num[LM_GAIT_MAX_ROWS], den[LM_GAIT_MAX_ROWS], lcm = 1;
    for (int r = 0; r < rows; r++) {
        if (get_frac(c, cJSON_GetArrayItem(d, r), "durations", r, &num[r], &den[r]) != 0) {
            return -1;
        }
        if (num[r] == 0) {
            return sim_jsonfile_fail(c, "field 'durations'[%d]: a duration must be > 0 (Definition 5)", r);
        }
        lcm = lcm / gcd(lcm, den[r]) * den[r];
        if (lcm > 1000000u) {
            return sim_jsonfile_fail(c, "field 'durations': denominators too large to express in ticks");
        }
    }
    for (int r = 0; r < rows; r++) {
        uint64_t t = num[r] * (lcm / den[r]);
        if (t > UINT32_MAX / LM_GAIT_MAX_ROWS) {
            return sim_jsonfile_fail(c, "field 'durations'[%d]: too large", r);
        }
        g->duration[r] = (uint32_t)t;
    }
    return 0;
}

static int read_formula(const ctx *c, const cJSON *root, lm_gait *g)
{
    const cJSON *b = cJSON_GetObjectItemCaseSensitive(root, "beta");
    const cJSON *p = cJSON_GetObjectItemCaseSensitive(root, "phi");
    const cJSON *t = cJSON_GetObjectItemCaseSensitive(root, "tau");
    if (!cJSON_IsArray(b)) {
        return sim_jsonfile_fail(c, "field 'beta': expected a list of duty factors like \"11/12\"");
    }
    int k = cJSON_GetArraySize(b);
    if (k < 1 || k > (int)LM_GAIT_MAX_LEGS) {
        return sim_jsonfile_fail(c, "field 'beta': %d legs (1..%u)", k, LM_GAIT_MAX_LEGS);
    }
    if (!cJSON_IsArray(p) || cJSON_GetArraySize(p) != k - 1) {
        return sim_jsonfile_fail(c, "field 'phi': expected a list of %d phases (phi_2..phi_%d)", k - 1, k);
    }
    lm_formula f;
    memset(&f, 0, sizeof f);
    f.legs = (uint8_t)k;
    uint64_t lcm = 1;
    for (int i = 0; i < 2 * k - 1; i++) {
        bool is_beta = i < k;
        const char *field = is_beta ? "beta" : "phi";
        int idx = is_beta ? i : i - k;
        uint64_t n, d;
        if (get_frac(c, cJSON_GetArrayItem(is_beta ? b : p, idx), field, idx, &n, &d) != 0) {
            return -1;
        }
        if (is_beta && (n == 0 || n >= d)) {
            return sim_jsonfile_fail(c, "field 'beta'[%d]: %llu/%llu is outside (0, 1)", idx,
                        (unsigned long long)n, (unsigned long long)d);
        }
        if (!is_beta && n >= d) {
            return sim_jsonfile_fail(c, "field 'phi'[%d]: %llu/%llu is outside [0, 1)", idx,
                        (unsigned long long)n, (unsigned long long)d);
        }
        lm_frac fr = {(uint32_t)n, (uint32_t)d};
        if (is_beta) {
            f.beta[i] = fr;
        } else {
            f.phi[idx + 1] = fr;
        }
        lcm = lcm / gcd(lcm, d) * d;
        if (lcm > 1000000u) {
            return sim_jsonfile_fail(c, "fields 'beta'/'phi': denominators too large to express in ticks");
        }
    }
    f.phi[0].num = 0;
    f.phi[0].den = 1;
    uint64_t tau = lcm;
    if (t != NULL) {
        uint64_t n, d;
        if (get_frac(c, t, "tau", 0, &n, &d) != 0) {
            return -1;
        }
        if (n == 0) {
            return sim_jsonfile_fail(c, "field 'tau': must be > 0");
        }
        /* tau in the file fixes the tick count when it is whole and every beta*tau, phi*tau is
         * whole; the cycle time in seconds is --cycle-time's */
        if (d == 1 && n % lcm == 0 && n <= 1000000u) {
            tau = n;
        }
    }
    lm_err e = lm_gait_from_formula(&f, (uint32_t)tau, g);
    if (e != LM_OK) {
        return sim_jsonfile_fail(c, "fields 'beta'/'phi'/'tau': not a gait formula: %s", lm_err_name(e));
    }
    return 0;
}

/* Both forms given (as `locomata theory convert --json` prints them): they must be the same
 * gait, else the file contradicts itself. */
static int check_forms_agree(const ctx *c, const cJSON *root, const lm_gait *from_matrix)
{
    lm_gait f, cf, cm;
    if (read_formula(c, root, &f) != 0) {
        return -1;
    }
    if (lm_gait_canonicalize(from_matrix, &cm) != LM_OK || lm_gait_canonicalize(&f, &cf) != LM_OK ||
        !lm_gait_same_realization(&cm, &cf)) {
        return sim_jsonfile_fail(c, "fields 'matrix'/'durations' and 'beta'/'phi' describe different gaits "
                       "(give one form, or both of the same gait)");
    }
    return 0;
}

int sim_gaitfile_read(const char *path, lm_gait *out, char *err, size_t err_size)
{
    return sim_gaitfile_read_ticks(path, out, NULL, err, err_size);
}

int sim_gaitfile_read_ticks(const char *path, lm_gait *out, const char **ticks_field, char *err,
                            size_t err_size)
{
    ctx c = {path, err, err_size};
    if (ticks_field != NULL) {
        *ticks_field = "durations";
    }
    char *text = NULL;
    if (sim_jsonfile_read(&c, SIM_GAITFILE_MAX_FILE, "a gait file", &text) != 0) {
        return -1;
    }
    cJSON *root = NULL;
    if (sim_jsonfile_parse(&c, text, 256,
                           "expected a JSON object with 'matrix'/'durations' or 'beta'/'phi'",
                           &root) != 0) {
        free(text);
        return -1;
    }
    int rc;
    if (cJSON_GetObjectItemCaseSensitive(root, "matrix") != NULL) {
        rc = read_matrix(&c, root, out);
        if (rc == 0 && cJSON_GetObjectItemCaseSensitive(root, "beta") != NULL) {
            rc = check_forms_agree(&c, root, out);
        }
    } else if (cJSON_GetObjectItemCaseSensitive(root, "beta") != NULL) {
        rc = read_formula(&c, root, out);
        if (ticks_field != NULL) {
            *ticks_field = cJSON_GetObjectItemCaseSensitive(root, "tau") != NULL ? "tau"
                                                                                  : "beta'/'phi";
        }
    } else {
        rc = sim_jsonfile_fail(&c, "no 'matrix' (with 'durations') and no 'beta' (with 'phi') field");
    }
    cJSON_Delete(root);
    free(text);
    if (rc != 0) {
        return rc;
    }
    lm_gait_where w = {0, 0};
    lm_err e = lm_gait_validate(out, &w);
    if (e != LM_OK) {
        if (w.leg != 0) {
            return sim_jsonfile_fail(&c, "not a gait (Definition 3): %s (row %u, leg %u)", lm_err_name(e),
                        (unsigned)w.row, (unsigned)w.leg);
        }
        return sim_jsonfile_fail(&c, "not a gait (Definition 3): %s (row %u)", lm_err_name(e), (unsigned)w.row);
    }
    lm_gait canon;
    e = lm_gait_canonicalize(out, &canon);
    if (e != LM_OK) {
        return sim_jsonfile_fail(&c, "cannot put in canonical form: %s", lm_err_name(e));
    }
    *out = canon;
    return 0;
}

/* The machine description: JSON (cJSON) -> sim_machine, every field checked and named. */
#define _POSIX_C_SOURCE 200809L
#include "sim_machine.h"
#include "sim_jsonfile.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

/* machines/NAME.json, built in ($(BUILD)/gen/sim_machines_builtin.c, made by the Makefile
 * from the files, so the binary runs from any directory) */
extern const unsigned char sim_machine_quadruped_json[];
extern const size_t sim_machine_quadruped_json_len;
extern const unsigned char sim_machine_hexapod_json[];
extern const size_t sim_machine_hexapod_json_len;

const char sim_machine_default_path[] = "machines/quadruped.json";

typedef struct {
    const char *name;           /* --machine NAME */
    const char *path;           /* the file it was built from, for messages and machine_file */
    const unsigned char *json;
    const size_t *len;
} builtin;

static const builtin builtins[] = {
    {"quadruped", "machines/quadruped.json", sim_machine_quadruped_json,
     &sim_machine_quadruped_json_len},
    {"hexapod", "machines/hexapod.json", sim_machine_hexapod_json, &sim_machine_hexapod_json_len},
};
#define NBUILTINS (sizeof builtins / sizeof builtins[0])

static const builtin *find_builtin(const char *arg)
{
    if (arg == NULL) {
        return &builtins[0];
    }
    for (size_t i = 0; i < NBUILTINS; i++) {
        if (strcmp(arg, builtins[i].name) == 0) {
            return &builtins[i];
        }
    }
    return NULL;
}

const char *sim_machine_file(const char *arg)
{
    const builtin *b = find_builtin(arg);
    return b != NULL ? b->path : arg;
}

const char *sim_machine_builtin_names(void)
{
    return "quadruped, hexapod";
}

/** Largest machine description file read, bytes. */
#define SIM_MACHINE_MAX_FILE (1u << 20)

typedef sim_jsonfile_ctx ctx;

/* How a number is bounded. */
typedef enum {
    POS,      /* > 0 */
    NONNEG,   /* >= 0 */
    ANY       /* any finite number */
} bound;

typedef struct {
    const char *group; /* object the key is in, NULL = top level */
    const char *key;
    size_t offset;     /* of the double in sim_machine */
    bound b;
} field;

#define F(g, k, member, b) {g, k, offsetof(sim_machine, member), b}
static const field fields[] = {
    F("torso", "length_m", torso_len_m, POS),
    F("torso", "width_m", torso_width_m, POS),
    F("torso", "height_m", torso_height_m, POS),
    F("torso", "mass_kg", torso_mass_kg, POS),
    F("torso", "com_ahead_of_hips_m", com_ahead_m, ANY),
    F("thigh", "length_m", thigh_len_m, POS),
    F("thigh", "radius_m", thigh_radius_m, POS),
    F("thigh", "mass_kg", thigh_mass_kg, POS),
    F("shank", "length_m", shank_len_m, POS),
    F("shank", "radius_m", shank_radius_m, POS),
    F("shank", "mass_kg", shank_mass_kg, POS),
    F("foot", "radius_m", foot_radius_m, POS),
    F("foot", "mass_kg", foot_mass_kg, POS),
    F("foot", "switch_travel_m", switch_travel_m, NONNEG),
    F("foot", "switch_debounce_s", contact_debounce_s, NONNEG),
    F("foot", "pad_stiffness_n_per_m", foot_k_n_per_m, POS),
    F("foot", "pad_damping_ns_per_m", foot_c_ns_per_m, NONNEG),
    F("foot", "friction_mu", mu, NONNEG),
    F("cam", "disengaged_knee_rad", cam_knee_rad, POS),
    F("cam", "dead_knee_rad", cam_dead_rad, NONNEG),
    F("cam", "lift_m", cam_lift_m, NONNEG),
    F("cam", "lift_fade_hip_rad", cam_lift_rad, POS),
    F("cam", "latch_knee_rad", cam_latch_rad, POS),
    F("hip", "forward_limit_rad", hip_fwd_limit_rad, ANY),
    F("hip", "rear_limit_rad", hip_rear_limit_rad, ANY),
    F("hip", "h1_rad", hip_h1_rad, ANY),
    F("hip", "h3_rad", hip_h3_rad, ANY),
    F("hip", "h2_margin_rad", h2_margin_rad, NONNEG),
    F("hip", "swing_rest_rad", hip_rest_rad, ANY),
    F("hip", "forward_speed_radps", hip_fwd_speed_rad_s, POS),
    F("hip", "swing_accel_radps2", hip_accel_rad_s2, POS),
    F("hip", "swing_decel_radps2", hip_decel_rad_s2, POS),
    F("hip", "torque_nm", hip_torque_nm, POS),
    F("knee", "raised_rad", knee_raised_rad, POS),
    F("knee", "raised_switch_rad", knee_switch_rad, NONNEG),
    F("knee", "lowered_switch_rad", knee_lowered_switch_rad, NONNEG),
    F("knee", "overtravel_rad", knee_overtravel_rad, NONNEG),
    F("knee", "speed_radps", knee_speed_rad_s, POS),
    F("knee", "decel_radps2", knee_decel_rad_s2, POS),
    F("knee", "torque_nm", knee_torque_nm, POS),
    F("knee", "hold_torque_nm", knee_hold_torque_nm, POS),
    F(NULL, "hold_gain_per_s", hold_gain_per_s, POS),
    F(NULL, "min_support_legs", min_support_legs, NONNEG),
    F(NULL, "sim_step_s", sim_step_s, POS),
};
#undef F
#define NFIELDS (sizeof fields / sizeof fields[0])

static const char *const groups[] = {"torso", "thigh", "shank", "foot", "cam", "hip", "knee"};
#define NGROUPS (sizeof groups / sizeof groups[0])

static int get_number(const ctx *c, const cJSON *v, const char *name, bound b, double *out)
{
    if (v == NULL) {
        return sim_jsonfile_fail(c, "field '%s': missing", name);
    }
    if (!cJSON_IsNumber(v) || !isfinite(v->valuedouble)) {
        return sim_jsonfile_fail(c, "field '%s': expected a number", name);
    }
    double x = v->valuedouble;
    if (b == POS && !(x > 0.0)) {
        return sim_jsonfile_fail(c, "field '%s': %g must be > 0", name, x);
    }
    if (b == NONNEG && !(x >= 0.0)) {
        return sim_jsonfile_fail(c, "field '%s': %g must be >= 0", name, x);
    }
    *out = x;
    return 0;
}

static bool known_top(const char *k)
{
    if (strcmp(k, "name") == 0 || strcmp(k, "description") == 0 || strcmp(k, "legs") == 0) {
        return true;
    }
    for (size_t g = 0; g < NGROUPS; g++) {
        if (strcmp(k, groups[g]) == 0) {
            return true;
        }
    }
    for (size_t i = 0; i < NFIELDS; i++) {
        if (fields[i].group == NULL && strcmp(k, fields[i].key) == 0) {
            return true;
        }
    }
    return false;
}

static bool known_in_group(const char *g, const char *k)
{
    for (size_t i = 0; i < NFIELDS; i++) {
        if (fields[i].group != NULL && strcmp(g, fields[i].group) == 0 &&
            strcmp(k, fields[i].key) == 0) {
            return true;
        }
    }
    return false;
}

static int read_legs(const ctx *c, const cJSON *legs, sim_machine *m)
{
    if (legs == NULL) {
        return sim_jsonfile_fail(c, "field 'legs': missing");
    }
    if (!cJSON_IsArray(legs)) {
        return sim_jsonfile_fail(c, "field 'legs': expected an array of {\"name\", \"hip_x_m\", \"hip_y_m\"}");
    }
    int n = cJSON_GetArraySize(legs);
    if (n < 1 || n > SIM_MAX_LEGS) {
        return sim_jsonfile_fail(c, "field 'legs': %d legs; a machine has 1..%d", n, SIM_MAX_LEGS);
    }
    m->legs = n;
    for (int i = 0; i < n; i++) {
        const cJSON *l = cJSON_GetArrayItem(legs, i);
        char name[40];
        if (!cJSON_IsObject(l)) {
            return sim_jsonfile_fail(c, "field 'legs[%d]': expected an object", i);
        }
        for (const cJSON *k = l->child; k != NULL; k = k->next) {
            if (strcmp(k->string, "name") != 0 && strcmp(k->string, "hip_x_m") != 0 &&
                strcmp(k->string, "hip_y_m") != 0) {
                return sim_jsonfile_fail(c, "field 'legs[%d].%s': unknown field", i, k->string);
            }
        }
        const cJSON *nm = cJSON_GetObjectItemCaseSensitive(l, "name");
        if (!cJSON_IsString(nm) || nm->valuestring[0] == '\0' ||
            strlen(nm->valuestring) >= sizeof m->leg[i].name) {
            return sim_jsonfile_fail(c, "field 'legs[%d].name': expected a name of 1..%zu characters", i,
                        sizeof m->leg[i].name - 1);
        }
        snprintf(m->leg[i].name, sizeof m->leg[i].name, "%s", nm->valuestring);
        snprintf(name, sizeof name, "legs[%d].hip_x_m", i);
        if (get_number(c, cJSON_GetObjectItemCaseSensitive(l, "hip_x_m"), name, ANY,
                       &m->leg[i].hip_x_m) != 0) {
            return -1;
        }
        snprintf(name, sizeof name, "legs[%d].hip_y_m", i);
        if (get_number(c, cJSON_GetObjectItemCaseSensitive(l, "hip_y_m"), name, ANY,
                       &m->leg[i].hip_y_m) != 0) {
            return -1;
        }
    }
    return 0;
}

/* Relations between fields that the model relies on. */
static int check_relations(const ctx *c, const sim_machine *m)
{
    if (!(m->hip_fwd_limit_rad < m->hip_rest_rad && m->hip_rest_rad < m->hip_h1_rad &&
          m->hip_h1_rad < m->hip_h3_rad && m->hip_h3_rad < m->hip_rear_limit_rad)) {
        return sim_jsonfile_fail(c, "field 'hip': the angles must increase forward_limit_rad < swing_rest_rad "
                       "< h1_rad < h3_rad < rear_limit_rad (got %g, %g, %g, %g, %g)",
                    m->hip_fwd_limit_rad, m->hip_rest_rad, m->hip_h1_rad, m->hip_h3_rad,
                    m->hip_rear_limit_rad);
    }
    if (!(m->hip_h3_rad - m->hip_h1_rad > 0.04)) {
        return sim_jsonfile_fail(c, "field 'hip': h3_rad - h1_rad must exceed 0.04 rad (h2 is kept 0.02 rad "
                       "inside them)");
    }
    if (!(m->hip_h1_rad > -1.5 && m->hip_h3_rad < 1.5)) {
        return sim_jsonfile_fail(c, "field 'hip': h1_rad and h3_rad must lie within (-1.5, 1.5) rad (the "
                       "foot cam divides by cos theta)");
    }
    if (!(m->cam_dead_rad < m->cam_knee_rad)) {
        return sim_jsonfile_fail(c, "field 'cam': dead_knee_rad (%g) must be below disengaged_knee_rad (%g)",
                    m->cam_dead_rad, m->cam_knee_rad);
    }
    if (!(m->knee_switch_rad < m->knee_raised_rad)) {
        return sim_jsonfile_fail(c, "field 'knee': raised_switch_rad (%g) must be below raised_rad (%g)",
                    m->knee_switch_rad, m->knee_raised_rad);
    }
    return 0;
}

int sim_machine_parse(const char *path, const char *text, sim_machine *m, char *err,
                      size_t err_size)
{
    ctx c = {path, err, err_size};
    memset(m, 0, sizeof *m);
    cJSON *root = NULL;
    if (sim_jsonfile_parse(&c, text, 256, "expected a JSON object (a machine description)",
                           &root) != 0) {
        return -1;
    }
    int rc = -1;
    for (const cJSON *k = root->child; k != NULL; k = k->next) {
        if (!known_top(k->string)) {
            sim_jsonfile_fail(&c, "unknown field '%s'", k->string);
            goto out;
        }
    }
    for (size_t g = 0; g < NGROUPS; g++) {
        const cJSON *o = cJSON_GetObjectItemCaseSensitive(root, groups[g]);
        if (o == NULL) {
            sim_jsonfile_fail(&c, "field '%s': missing", groups[g]);
            goto out;
        }
        if (!cJSON_IsObject(o)) {
            sim_jsonfile_fail(&c, "field '%s': expected an object", groups[g]);
            goto out;
        }
        for (const cJSON *k = o->child; k != NULL; k = k->next) {
            if (!known_in_group(groups[g], k->string)) {
                sim_jsonfile_fail(&c, "field '%s.%s': unknown field", groups[g], k->string);
                goto out;
            }
        }
    }
    const cJSON *nm = cJSON_GetObjectItemCaseSensitive(root, "name");
    if (!cJSON_IsString(nm) || nm->valuestring[0] == '\0' ||
        strlen(nm->valuestring) >= sizeof m->name) {
        sim_jsonfile_fail(&c, "field 'name': expected a name of 1..%zu characters", sizeof m->name - 1);
        goto out;
    }
    snprintf(m->name, sizeof m->name, "%s", nm->valuestring);
    const cJSON *desc = cJSON_GetObjectItemCaseSensitive(root, "description");
    if (desc != NULL && !cJSON_IsString(desc)) {
        sim_jsonfile_fail(&c, "field 'description': expected a string");
        goto out;
    }
    if (read_legs(&c, cJSON_GetObjectItemCaseSensitive(root, "legs"), m) != 0) {
        goto out;
    }
    for (size_t i = 0; i < NFIELDS; i++) {
        const field *f = &fields[i];
        const cJSON *o = f->group ? cJSON_GetObjectItemCaseSensitive(root, f->group) : root;
        char name[64];
        snprintf(name, sizeof name, "%s%s%s", f->group ? f->group : "", f->group ? "." : "",
                 f->key);
        if (get_number(&c, cJSON_GetObjectItemCaseSensitive(o, f->key), name, f->b,
                       (double *)(void *)((char *)m + f->offset)) != 0) {
            goto out;
        }
    }
    if (m->min_support_legs != floor(m->min_support_legs) || m->min_support_legs > m->legs) {
        sim_jsonfile_fail(&c, "field 'min_support_legs': %g must be a whole number of legs, 0..%d",
                          m->min_support_legs, m->legs);
        goto out;
    }
    rc = check_relations(&c, m);
out:
    cJSON_Delete(root);
    return rc;
}

int sim_machine_load(const char *path, sim_machine *m, char *err, size_t err_size)
{
    const builtin *b = find_builtin(path);
    if (b != NULL) {
        char *text = malloc(*b->len + 1);
        if (text == NULL) {
            snprintf(err, err_size, "%s: out of memory", b->path);
            return -1;
        }
        memcpy(text, b->json, *b->len);
        text[*b->len] = '\0';
        int rc = sim_machine_parse(b->path, text, m, err, err_size);
        free(text);
        return rc;
    }
    ctx c = {path, err, err_size};
    char *text = NULL;
    if (sim_jsonfile_read(&c, SIM_MACHINE_MAX_FILE, "a machine description", &text) != 0) {
        return -1;
    }
    int rc = sim_machine_parse(path, text, m, err, err_size);
    free(text);
    return rc;
}

double sim_machine_mass_kg(const sim_machine *m)
{
    return m->torso_mass_kg + m->legs * (m->thigh_mass_kg + m->shank_mass_kg + m->foot_mass_kg);
}

double sim_machine_leg_reach_m(const sim_machine *m)
{
    return m->thigh_len_m + m->shank_len_m + m->foot_radius_m;
}

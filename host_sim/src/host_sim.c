/*
 * host_sim: the firmware's controller node and four leg nodes on a virtual CAN bus, the legs
 * bound to an ODE quadruped.  docs/simulator.md is the manual.
 *
 * One simulation step (in-process, role both), at simulation time t:
 *   1. each leg node: read its sensors from the model, lm_legnode_step(), drive the joints
 *      with what it returns;
 *   2. the controller node steps (sim_ctrl.c: the firmware's ctrlnode);
 *   3. the operator script sends its CTRL_CMD frames when their time comes;
 *   4. ODE advances by one step;
 *   5. the bus monitor is drained: candump log, frame/bit counts, CTRL_STATUS and FAULT;
 *   6. metrics (distance, stability margin, contacts) are recorded.
 * Nodes learn about each other only through frames: the leg nodes see ACT_CMD, the
 * controller sees LEG_FB and HEARTBEAT.  The metrics read the model directly, but nothing
 * they compute flows back into a node.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <cjson/cJSON.h>

#include "locomata/can_proto.h"
#include "locomata/faults.h"
#include "locomata/gait.h"
#include "locomata/gait_catalog.h"
#include "locomata/legnode.h"
#include "sim_bus.h"
#include "sim_cli.h"
#include "sim_ctrl.h"
#include "sim_gaitfile.h"
#include "sim_log.h"
#include "sim_metrics.h"
#include "sim_model.h"
#include "sim_plan.h"

/** Hip FORWARD speed of the plant at scale 1 (docs/simulator.md), rad/s. */
#define SIM_HIP_FWD_SPEED 3.5
/** Default cycle time, s. */
#define SIM_DEFAULT_CYCLE_S 6.0
/** Faults kept for the summary. */
#define SIM_MAX_FAULTS 64
/** Plant role: how long to wait for a controller to start walking, s (wall clock). */
#define SIM_WAIT_CONTROLLER_S 120.0

typedef struct {
    double t_s;
    uint8_t node;
    uint8_t code;
    uint8_t leg;
    uint16_t detail;
    bool walking; /* raised after START (before it: e.g. legs that ran before the controller) */
} sim_fault_rec;

typedef struct {
    sim_options opt;
    lm_gait gait;              /* canonical commanded table */
    int gait_id;               /* catalog id, or LM_CTRLNODE_GAIT_CUSTOM */
    bool gait_custom;          /* --gait-file table not in the catalog */
    const char *gait_label;
    double cycle_s;
    sim_plan plan;
    sim_model_config mcfg;
    bool have_plant, have_ctrl;
    sim_bus bus;
    lm_hal_port *leg_port[SIM_LEGS];
    lm_hal_port *ctrl_port;
    lm_hal_port *op_port;
    lm_legnode leg[SIM_LEGS];
    FILE *log;
    FILE *trace;
    lm_can_codec codec;        /* the monitor's decoder */
    /* bus statistics */
    uint64_t frames, bits, frames_walking, bits_walking;
    uint32_t monitor_rejects;
    bool legs_seen[SIM_LEGS];
    /* controller status as seen on the bus */
    bool running;
    double running_since_s;
    uint8_t ctrl_state, stage;
    lm_row cmd_legs;
    uint16_t cycle_count;
    uint64_t last_clear_us;    /* operator: last CLEAR_FAULT */
    unsigned clear_faults_sent;
    /* faults */
    sim_fault_rec faults[SIM_MAX_FAULTS];
    unsigned nfaults, faults_total, faults_walking;
    /* time accounting, wall seconds */
    double w_ode, w_fw, w_bus, w_other;
    /* the walk */
    uint64_t t_us;
    double start_s;            /* START sent (both/controller) or first RUNNING seen (plant) */
    bool started;
    sim_metrics met;
    double nominal_height;
    size_t nsteps;             /* physics steps taken */
    uint8_t *replay;           /* --bench: recorded leg commands, SIM_LEGS bytes per step */
    size_t replay_cap;
    double final_x;            /* CoM x at the end of the run */
    double bare_wall_s;        /* --bench: wall time of the bare replay */
    double bare_cpu_s;         /* --bench: CPU time of the bare replay */
    double cpu_s;              /* CPU time of the run loop */
    double bare_final_x;       /* --bench: CoM x at the end of the replay */
} sim_run;

/* CPU time of this process, s: with other jobs on the machine, wall time measures them too */
static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double wall_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void die(const char *fmt, ...) __attribute__((format(printf, 1, 2), noreturn));
static void die(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("host_sim: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    exit(1);
}

/* ---- gait selection ------------------------------------------------------------------- */

static bool same_gait(const lm_gait *a, const lm_gait *b)
{
    if (a->legs != b->legs || a->rows != b->rows) {
        return false;
    }
    /* equal rows and proportional durations: the same realization up to the tick unit */
    for (unsigned r = 0; r < a->rows; r++) {
        if (a->row[r] != b->row[r] ||
            (uint64_t)a->duration[r] * b->duration[0] != (uint64_t)b->duration[r] * a->duration[0]) {
            return false;
        }
    }
    return true;
}

static void list_gaits(bool json)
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

static void select_gait(sim_run *R)
{
    const sim_options *o = &R->opt;
    if (o->gait_file != NULL) {
        char err[512];
        if (sim_gaitfile_read(o->gait_file, &R->gait, err, sizeof err) != 0) {
            fprintf(stderr, "host_sim: --gait-file %s\n", err);
            exit(2);
        }
        R->gait_id = -1;
        for (unsigned id = 0; id < lm_gait_catalog_count(); id++) {
            const lm_gait_catalog_entry *e = lm_gait_catalog_get((uint8_t)id);
            if (same_gait(&e->gait, &R->gait)) {
                R->gait_id = (int)id;
                R->gait_label = e->name;
                break;
            }
        }
        if (R->gait_id < 0) {
            /* not a catalog gait: the controller node boots with it as its custom gait */
            R->gait_id = LM_CTRLNODE_GAIT_CUSTOM;
            R->gait_custom = true;
            R->gait_label = o->gait_file;
        }
    } else {
        int id = lm_gait_catalog_find(o->gait_name);
        if (id < 0) {
            fprintf(stderr,
                    "host_sim: --gait: unknown gait '%s' (host_sim --list-gaits lists the %u "
                    "catalog gaits)\n",
                    o->gait_name, (unsigned)lm_gait_catalog_count());
            exit(2);
        }
        R->gait_id = id;
        R->gait = lm_gait_catalog_get((uint8_t)id)->gait;
        R->gait_label = lm_gait_catalog_get((uint8_t)id)->name;
    }
    if (R->gait.legs != SIM_LEGS) {
        fprintf(stderr, "host_sim: gait '%s' has %u legs; the simulated machine has %d\n",
                R->gait_label, (unsigned)R->gait.legs, SIM_LEGS);
        exit(2);
    }
}

/* ---- bus monitor ---------------------------------------------------------------------- */

static void record_fault(sim_run *R, const lm_msg *m)
{
    R->faults_total++;
    if (R->started) {
        R->faults_walking++;
    }
    if (R->nfaults < SIM_MAX_FAULTS) {
        sim_fault_rec *f = &R->faults[R->nfaults++];
        f->t_s = (double)R->t_us * 1e-6;
        f->node = m->node;
        f->code = (uint8_t)m->fault.code;
        f->leg = m->fault.leg;
        f->detail = m->fault.detail;
        f->walking = R->started;
    }
}

static void drain_monitor(sim_run *R)
{
    lm_can_frame f;
    while (sim_bus_monitor(&R->bus, &f)) {
        unsigned bits = LM_CAN_FRAME_BITS_WORST(f.dlc);
        R->frames++;
        R->bits += bits;
        if (R->started) {
            R->frames_walking++;
            R->bits_walking += bits;
        }
        if (R->log != NULL) {
            sim_log_write(R->log, R->t_us, R->bus.iface, &f);
        }
        lm_msg m;
        if (lm_can_decode(&R->codec, &f, &m) != LM_OK) {
            R->monitor_rejects++;
            continue;
        }
        switch (m.kind) {
        case LM_MSG_CTRL_STATUS:
            R->ctrl_state = (uint8_t)m.ctrl_status.state;
            R->stage = m.ctrl_status.stage;
            R->cmd_legs = m.ctrl_status.legs;
            R->cycle_count = m.ctrl_status.cycle_count;
            if (m.ctrl_status.state == LM_CAN_CTRL_RUNNING && !R->running) {
                R->running = true;
                R->running_since_s = (double)R->t_us * 1e-6;
            }
            break;
        case LM_MSG_FAULT:
            record_fault(R, &m);
            break;
        case LM_MSG_LEG_FB:
            if (m.node >= 1 && m.node <= SIM_LEGS) {
                R->legs_seen[m.node - 1] = true;
            }
            break;
        case LM_MSG_CTRL_CMD:
        case LM_MSG_ACT_CMD:
        case LM_MSG_HEARTBEAT:
        case LM_MSG_KIND_COUNT:
            break;
        }
    }
}

/* ---- operator ------------------------------------------------------------------------- */

static void operator_send(sim_run *R, lm_can_command cmd)
{
    lm_msg m;
    memset(&m, 0, sizeof m);
    m.kind = LM_MSG_CTRL_CMD;
    m.node = 0;
    m.ctrl_cmd.command = cmd;
    if (cmd == LM_CAN_CMD_SELECT) {
        m.ctrl_cmd.gait_id = (uint8_t)R->gait_id;
        m.ctrl_cmd.controller = R->opt.controller;
        m.ctrl_cmd.cycle_time_ms = (uint16_t)lround(R->cycle_s * 1000.0);
    }
    lm_can_frame f;
    if (lm_can_encode(&m, &f) != LM_OK || !lm_hal_can_send(R->op_port, &f)) {
        die("the operator could not send CTRL_CMD %d", (int)cmd);
    }
}

/* ---- progress line -------------------------------------------------------------------- */

static void progress(const sim_run *R, const sim_model_obs *obs, bool final)
{
    char legs[LM_GAIT_MAX_LEGS + 1];
    sim_row_string(R->cmd_legs, SIM_LEGS, legs);
    double t = (double)R->t_us * 1e-6;
    if (R->have_plant && obs != NULL) {
        double dist = R->started ? obs->com[0] - R->met.start_x : 0.0;
        fprintf(stderr, "\r  t %7.2f s  distance %6.3f m  row %2u %s  cycle %5u  %-8s", t, dist,
                (unsigned)R->stage, legs, (unsigned)R->cycle_count,
                R->ctrl_state == LM_CAN_CTRL_RUNNING ? "running"
                : R->ctrl_state == LM_CAN_CTRL_SAFE  ? "SAFE"
                                                     : "idle");
    } else {
        fprintf(stderr, "\r  t %7.2f s  row %2u %s  cycle %5u  frames %8llu", t, (unsigned)R->stage,
                legs, (unsigned)R->cycle_count, (unsigned long long)R->frames);
    }
    if (final) {
        fprintf(stderr, "\r%*s\r", 79, "");
    }
    fflush(stderr);
}

/* ---- summary -------------------------------------------------------------------------- */

static cJSON *matrix_json(const lm_gait *g)
{
    cJSON *a = cJSON_CreateArray();
    for (unsigned r = 0; r < g->rows; r++) {
        char s[LM_GAIT_MAX_LEGS + 1];
        sim_row_string(g->row[r], g->legs, s);
        cJSON_AddItemToArray(a, cJSON_CreateString(s));
    }
    return a;
}

static double round_to(double x, double q)
{
    return round(x / q) * q;
}

static void summary(sim_run *R, double wall_s)
{
    const sim_options *o = &R->opt;
    sim_metrics *M = &R->met;
    double sim_walk = R->started ? (double)R->t_us * 1e-6 - R->start_s : 0.0;
    double sim_total = (double)R->t_us * 1e-6;
    double stride = sim_plan_stride_m(&sim_model_default_params);
    double distance = R->have_plant && R->started ? M->last_x - M->start_x : 0.0;
    double predicted = stride * M->cycles;
    bool matches = R->have_plant && M->have_observed && M->steady_cycles > 0 &&
                   M->matching_cycles == M->steady_cycles;
    double bus_load = sim_walk > 0 ? 100.0 * (double)R->bits_walking / (500000.0 * sim_walk) : 0.0;
    double wsum = R->w_ode + R->w_fw + R->w_bus + R->w_other;
    if (wsum <= 0) {
        wsum = 1;
    }

    cJSON *j = cJSON_CreateObject();
    cJSON_AddStringToObject(j, "gait", R->gait_label);
    cJSON_AddNumberToObject(j, "gait_id", R->gait_id);
    cJSON_AddStringToObject(j, "controller", sim_ctrl_name(o->controller));
    cJSON_AddStringToObject(j, "role", o->role == SIM_ROLE_BOTH         ? "both"
                                       : o->role == SIM_ROLE_CONTROLLER ? "controller"
                                                                        : "plant");
    cJSON_AddStringToObject(j, "bus", R->bus.api->name);
    cJSON_AddNumberToObject(j, "cycle_time_s", R->cycle_s);
    cJSON *sc = cJSON_CreateArray();
    for (int i = 0; i < SIM_LEGS; i++) {
        cJSON_AddItemToArray(sc, cJSON_CreateNumber(o->speed_scale[i]));
    }
    cJSON_AddItemToObject(j, "hip_speed_scale", sc);
    cJSON_AddNumberToObject(j, "seed", (double)o->seed);
    cJSON_AddNumberToObject(j, "step_s", o->step_s);
    cJSON_AddNumberToObject(j, "sim_time_s", round_to(sim_walk, 1e-6));
    cJSON_AddNumberToObject(j, "sim_total_s", round_to(sim_total, 1e-6));
    cJSON_AddNumberToObject(j, "wall_time_s", wall_s);
    cJSON_AddNumberToObject(j, "realtime_factor", wall_s > 0 ? sim_total / wall_s : 0.0);
    cJSON_AddNumberToObject(j, "cpu_time_s", R->cpu_s);
    cJSON_AddNumberToObject(j, "cpu_realtime_factor", R->cpu_s > 0 ? sim_total / R->cpu_s : 0.0);
    if (R->have_plant) {
        cJSON_AddNumberToObject(j, "distance_m", distance);
        cJSON_AddNumberToObject(j, "mean_speed_mps", sim_walk > 0 ? distance / sim_walk : 0.0);
        cJSON_AddNumberToObject(j, "min_stability_margin_m", M->min_margin);
        cJSON_AddNumberToObject(j, "min_stability_margin_t_s", M->min_margin_t_s);
        char mr[LM_GAIT_MAX_LEGS + 1];
        sim_row_string(M->min_margin_row, SIM_LEGS, mr);
        cJSON_AddStringToObject(j, "min_stability_margin_row", mr);
        cJSON_AddBoolToObject(j, "fell", M->fell);
        if (M->fell) {
            cJSON_AddNumberToObject(j, "fell_t_s", M->fell_t_s);
        }
        cJSON_AddNumberToObject(j, "stride_m", stride);
        cJSON_AddNumberToObject(j, "cycles", M->cycles);
        cJSON_AddNumberToObject(j, "cycles_distance_m", M->cycle_distance_m);
        cJSON_AddNumberToObject(j, "predicted_distance_m", predicted);
        cJSON_AddNumberToObject(j, "distance_ratio",
                                predicted > 0 ? M->cycle_distance_m / predicted : 0.0);
        cJSON_AddNumberToObject(j, "observed_cycle_s",
                                M->cycles > 0 ? M->cycles_time_s / M->cycles : 0.0);
    } else {
        cJSON_AddNullToObject(j, "distance_m");
        cJSON_AddNullToObject(j, "mean_speed_mps");
        cJSON_AddNullToObject(j, "min_stability_margin_m");
        cJSON_AddNullToObject(j, "fell");
    }
    cJSON_AddNumberToObject(j, "frames", (double)R->frames);
    cJSON_AddNumberToObject(j, "bus_load_pct", bus_load);
    cJSON_AddItemToObject(j, "commanded_matrix", matrix_json(&R->gait));
    cJSON *cd = cJSON_CreateArray();
    for (unsigned r = 0; r < R->gait.rows; r++) {
        cJSON_AddItemToArray(cd, cJSON_CreateNumber((double)R->gait.duration[r] * R->plan.tick_s));
    }
    cJSON_AddItemToObject(j, "commanded_durations_s", cd);
    if (R->have_plant && M->have_observed) {
        cJSON_AddItemToObject(j, "observed_matrix", matrix_json(&M->observed));
        cJSON *od = cJSON_CreateArray();
        for (unsigned r = 0; r < M->observed.rows; r++) {
            cJSON_AddItemToArray(od, cJSON_CreateNumber(round_to(M->observed_s[r], 1e-6)));
        }
        cJSON_AddItemToObject(j, "observed_durations_s", od);
    } else {
        cJSON_AddNullToObject(j, "observed_matrix");
        cJSON_AddNullToObject(j, "observed_durations_s");
    }
    cJSON_AddBoolToObject(j, "observed_matches_commanded", matches);
    cJSON_AddNumberToObject(j, "steady_cycles", M->steady_cycles);
    cJSON_AddNumberToObject(j, "matching_cycles", M->matching_cycles);
    cJSON *fa = cJSON_CreateArray();
    for (unsigned i = 0; i < R->nfaults; i++) {
        const sim_fault_rec *f = &R->faults[i];
        cJSON *x = cJSON_CreateObject();
        cJSON_AddNumberToObject(x, "t_s", f->t_s);
        cJSON_AddNumberToObject(x, "node", f->node);
        cJSON_AddNumberToObject(x, "code", f->code);
        cJSON_AddStringToObject(x, "name", lm_fault_name((lm_fault_code)f->code));
        cJSON_AddNumberToObject(x, "leg", f->leg);
        cJSON_AddNumberToObject(x, "detail", f->detail);
        cJSON_AddBoolToObject(x, "walking", f->walking);
        cJSON_AddItemToArray(fa, x);
    }
    cJSON_AddItemToObject(j, "faults", fa);
    cJSON_AddNumberToObject(j, "faults_total", R->faults_total);
    cJSON_AddNumberToObject(j, "faults_walking", R->faults_walking);
    if (R->started) {
        cJSON_AddNumberToObject(j, "start_s", round_to(R->start_s, 1e-6));
    } else {
        cJSON_AddNullToObject(j, "start_s");
    }
    cJSON_AddNumberToObject(j, "operator_clear_faults", R->clear_faults_sent);
    cJSON *ts = cJSON_CreateObject();
    cJSON_AddNumberToObject(ts, "ode", R->w_ode / wsum);
    cJSON_AddNumberToObject(ts, "firmware", R->w_fw / wsum);
    cJSON_AddNumberToObject(ts, "bus", R->w_bus / wsum);
    cJSON_AddNumberToObject(ts, "other", R->w_other / wsum);
    cJSON_AddItemToObject(j, "time_share", ts);
    if (R->replay != NULL) {
        cJSON *b = cJSON_CreateObject();
        cJSON_AddNumberToObject(b, "bare_wall_s", R->bare_wall_s);
        cJSON_AddNumberToObject(b, "bare_realtime_factor",
                                R->bare_wall_s > 0 ? sim_total / R->bare_wall_s : 0.0);
        cJSON_AddNumberToObject(b, "loop_over_bare", R->bare_wall_s > 0 ? wall_s / R->bare_wall_s : 0.0);
        cJSON_AddNumberToObject(b, "bare_cpu_s", R->bare_cpu_s);
        cJSON_AddNumberToObject(b, "bare_cpu_realtime_factor",
                                R->bare_cpu_s > 0 ? sim_total / R->bare_cpu_s : 0.0);
        cJSON_AddNumberToObject(b, "cpu_loop_over_bare", R->bare_cpu_s > 0 ? R->cpu_s / R->bare_cpu_s : 0.0);
        cJSON_AddNumberToObject(b, "steps", (double)R->nsteps);
        cJSON_AddNumberToObject(b, "replay_final_x_m", R->bare_final_x);
        cJSON_AddNumberToObject(b, "run_final_x_m", R->final_x);
        cJSON_AddBoolToObject(b, "replay_reproduces_run", R->bare_final_x == R->final_x);
        cJSON_AddItemToObject(j, "bench", b);
    }

    if (o->json) {
        char *s = cJSON_Print(j);
        printf("%s\n", s);
        free(s);
        cJSON_Delete(j);
        return;
    }
    cJSON_Delete(j);
    printf("host_sim: %s, %s controller, %s bus\n", R->gait_label, sim_ctrl_name(o->controller),
           R->bus.api->name);
    printf("  %-28s %.3f s walking (%.3f s total), %.3f s wall, %.1fx real time\n", "time",
           sim_walk, sim_total, wall_s, wall_s > 0 ? sim_total / wall_s : 0.0);
    if (R->have_plant) {
        printf("  %-28s %.3f m (%.4f m/s)\n", "distance", distance,
               sim_walk > 0 ? distance / sim_walk : 0.0);
        printf("  %-28s %d cycles x %.4f m stride = %.3f m predicted; walked %.3f m (%.0f %%)\n",
               "kinematic prediction", M->cycles, stride, predicted, M->cycle_distance_m,
               predicted > 0 ? 100.0 * M->cycle_distance_m / predicted : 0.0);
        char mr[LM_GAIT_MAX_LEGS + 1];
        sim_row_string(M->min_margin_row, SIM_LEGS, mr);
        printf("  %-28s %+.4f m (at t = %.2f s, legs raised %s)\n", "min stability margin",
               M->min_margin, M->min_margin_t_s, mr);
        if (M->fell) {
            printf("  %-28s yes, at t = %.2f s\n", "fell", M->fell_t_s);
        } else {
            printf("  %-28s no\n", "fell");
        }
    }
    printf("  %-28s %llu (%.2f %% of 500 kbit/s, worst-case stuffing)\n", "frames",
           (unsigned long long)R->frames, bus_load);
    printf("  %-28s", "commanded G / t (s)");
    for (unsigned r = 0; r < R->gait.rows; r++) {
        char s[LM_GAIT_MAX_LEGS + 1];
        sim_row_string(R->gait.row[r], R->gait.legs, s);
        printf(" %s/%.3f", s, (double)R->gait.duration[r] * R->plan.tick_s);
    }
    printf("\n");
    if (R->have_plant) {
        printf("  %-28s", "observed G / t (s)");
        if (M->have_observed) {
            for (unsigned r = 0; r < M->observed.rows; r++) {
                char s[LM_GAIT_MAX_LEGS + 1];
                sim_row_string(M->observed.row[r], M->observed.legs, s);
                printf(" %s/%.3f", s, M->observed_s[r]);
            }
        } else {
            printf(" (no complete cycle)");
        }
        printf("\n  %-28s %s (%d of %d steady cycles)\n", "observed matches commanded",
               matches ? "yes" : "NO", M->matching_cycles, M->steady_cycles);
    }
    printf("  %-28s %u (%u while walking)", "faults", R->faults_total, R->faults_walking);
    for (unsigned i = 0; i < R->nfaults && i < 8; i++) {
        const sim_fault_rec *f = &R->faults[i];
        printf("%s node %u %s (leg %u, detail %u) at %.3f s%s", i ? ";" : ":",
               (unsigned)f->node, lm_fault_name((lm_fault_code)f->code), (unsigned)f->leg,
               (unsigned)f->detail, f->t_s, f->walking ? "" : " before START");
    }
    printf("%s\n", R->nfaults > 8 ? " ..." : "");
    printf("  %-28s ODE %.0f %%, firmware %.0f %%, bus %.0f %%, other %.0f %%\n", "time share",
           100 * R->w_ode / wsum, 100 * R->w_fw / wsum, 100 * R->w_bus / wsum,
           100 * R->w_other / wsum);
    if (R->replay != NULL) {
        printf("  %-28s %.3f s wall (%.1fx real time); whole loop / bare = %.3f; replay %s\n",
               "bare ODE replay", R->bare_wall_s, R->bare_wall_s > 0 ? sim_total / R->bare_wall_s : 0.0,
               R->bare_wall_s > 0 ? wall_s / R->bare_wall_s : 0.0,
               R->bare_final_x == R->final_x ? "reproduces the run" : "DIFFERS from the run");
    }
}

/* ---- the run -------------------------------------------------------------------------- */

static void open_bus(sim_run *R)
{
    const sim_options *o = &R->opt;
    int rc = o->can_iface != NULL ? sim_bus_socketcan_open(&R->bus, o->can_iface)
                                  : sim_bus_inproc_open(&R->bus, "vcan0");
    if (rc != 0) {
        exit(1);
    }
    static const char *const leg_names[SIM_LEGS] = {"leg 1", "leg 2", "leg 3", "leg 4"};
    if (R->have_plant) {
        for (int i = 0; i < SIM_LEGS; i++) {
            R->leg_port[i] = sim_bus_add_port(&R->bus, leg_names[i]);
            if (R->leg_port[i] == NULL) {
                sim_bus_close(&R->bus);
                exit(1);
            }
        }
    }
    if (R->have_ctrl) {
        R->ctrl_port = sim_bus_add_port(&R->bus, "controller");
        R->op_port = sim_bus_add_port(&R->bus, "operator");
        if (R->ctrl_port == NULL || R->op_port == NULL) {
            sim_bus_close(&R->bus);
            exit(1);
        }
    }
}

/* --bench: ODE alone.  Rebuild the same world (same seed) and step it with the leg commands
 * recorded in the run, with no firmware, no bus, no metrics: the cost of the physics by
 * itself.  The physics is deterministic, so the replay must end where the run ended. */
static void bare_replay(sim_run *R)
{
    sim_model_destroy();
    if (sim_model_create(&R->mcfg) != 0) {
        die("--bench: cannot rebuild the model");
    }
    size_t n = R->nsteps < R->replay_cap ? R->nsteps : R->replay_cap;
    double t0 = wall_now(), c0 = cpu_now();
    for (size_t k = 0; k < n; k++) {
        for (int i = 0; i < SIM_LEGS; i++) {
            uint8_t b = R->replay[k * SIM_LEGS + (size_t)i];
            lm_leg_cmd c = {(lm_joint_cmd)(b & 3u), (lm_joint_cmd)((b >> 2) & 3u)};
            sim_model_set_cmd(i, c);
        }
        sim_model_step();
    }
    R->bare_wall_s = wall_now() - t0;
    R->bare_cpu_s = cpu_now() - c0;
    sim_model_obs obs;
    sim_model_observe(&obs);
    R->bare_final_x = obs.com[0];
}

static void pace(double t0_wall, double sim_s)
{
    double ahead = sim_s - (wall_now() - t0_wall);
    if (ahead > 0.0005) {
        struct timespec ts;
        ts.tv_sec = (time_t)ahead;
        ts.tv_nsec = (long)((ahead - (double)ts.tv_sec) * 1e9);
        nanosleep(&ts, NULL);
    }
}

static int run(sim_run *R)
{
    const sim_options *o = &R->opt;
    const uint64_t step_us = (uint64_t)llround(o->step_s * 1e6);
    const uint64_t settle_us = (uint64_t)llround(o->settle_s * 1e6);
    const uint64_t walk_us = (uint64_t)llround(o->duration_s * 1e6);
    sim_model_obs obs;
    memset(&obs, 0, sizeof obs);
    lm_can_codec_init(&R->codec);

    if (R->have_plant) {
        if (sim_model_create(&R->mcfg) != 0) {
            return 1;
        }
        const sim_model_params *p = &sim_model_default_params;
        R->nominal_height = p->thigh_len_m + p->shank_len_m + p->foot_radius_m;
        for (int i = 0; i < SIM_LEGS; i++) {
            if (lm_legnode_init(&R->leg[i], R->leg_port[i], (uint8_t)(i + 1), 0) != LM_OK) {
                die("lm_legnode_init failed for leg %d", i + 1);
            }
        }
    }
    if (R->have_ctrl && sim_ctrl_init(R->ctrl_port, 0, (uint8_t)R->gait_id,
                                      R->gait_custom ? &R->gait : NULL, o->controller) != 0) {
        return 1;
    }

    double t0 = wall_now(), last_progress = t0, c0 = cpu_now();
    double wait_deadline = t0 + SIM_WAIT_CONTROLLER_S;
    bool select_sent = false;
    for (;;) {
        double a = wall_now();
        /* 1. leg nodes */
        if (R->have_plant) {
            for (int i = 0; i < SIM_LEGS; i++) {
                lm_leg_feedback fb;
                lm_leg_cmd cmd;
                sim_model_sense(i, &fb);
                lm_legnode_step(&R->leg[i], (uint32_t)R->t_us, &fb, &cmd);
                sim_model_set_cmd(i, cmd);
                if (R->replay != NULL && R->nsteps < R->replay_cap) {
                    R->replay[R->nsteps * SIM_LEGS + (size_t)i] =
                        (uint8_t)((unsigned)cmd.hip | ((unsigned)cmd.knee << 2));
                }
            }
        }
        /* 2. controller node */
        if (R->have_ctrl) {
            sim_ctrl_step((uint32_t)R->t_us);
        }
        double b = wall_now();
        R->w_fw += b - a;
        /* 3. operator: SELECT at t = 0.1 s, START once standing has settled (and, in the
         *    controller role, once every leg has been heard from).  Before START, a
         *    controller in its safe state (e.g. it saw legs that had been holding because the
         *    plant ran before it) is sent CLEAR_FAULT, at most every 200 ms, then SELECT
         *    again: the only way out of the safe state, as on the real machine. */
        if (R->have_ctrl) {
            if (!R->started && R->ctrl_state == LM_CAN_CTRL_SAFE && R->clear_faults_sent < 5u &&
                R->t_us >= R->last_clear_us + 200000u) {
                operator_send(R, LM_CAN_CMD_CLEAR_FAULT);
                R->last_clear_us = R->t_us;
                R->clear_faults_sent++;
                R->ctrl_state = LM_CAN_CTRL_IDLE; /* until the next CTRL_STATUS says otherwise */
                select_sent = false;
            }
            if (!select_sent && R->t_us >= 100000u) {
                operator_send(R, LM_CAN_CMD_SELECT);
                select_sent = true;
            }
            bool legs_ok = true;
            for (int i = 0; i < SIM_LEGS; i++) {
                legs_ok = legs_ok && R->legs_seen[i];
            }
            if (select_sent && !R->started && R->t_us >= settle_us && legs_ok) {
                operator_send(R, LM_CAN_CMD_START);
                R->started = true;
                R->start_s = (double)R->t_us * 1e-6;
                if (R->have_plant) {
                    sim_model_observe(&obs);
                    sim_metrics_init(&R->met, R->start_s, &obs);
                }
            }
        }
        double c = wall_now();
        R->w_bus += c - b;
        /* 4. physics */
        if (R->have_plant) {
            sim_model_step();
        }
        R->t_us += step_us;
        R->nsteps++;
        double d = wall_now();
        R->w_ode += d - c;
        /* 5. bus monitor */
        drain_monitor(R);
        double e = wall_now();
        R->w_bus += e - d;
        /* plant role: the walk starts when the controller says it is running */
        if (!R->have_ctrl && !R->started && R->running) {
            R->started = true;
            R->start_s = (double)R->t_us * 1e-6;
            sim_model_observe(&obs);
            sim_metrics_init(&R->met, R->start_s, &obs);
        }
        /* 6. metrics */
        if (R->have_plant && R->started) {
            sim_model_observe(&obs);
            if (R->trace != NULL) {
                fprintf(R->trace, "%.3f,%.4f,%.4f,%.4f,%d%d%d%d", (double)R->t_us * 1e-6, obs.com[0],
                        obs.com[1], obs.torso_pos[2], obs.contact[0], obs.contact[1],
                        obs.contact[2], obs.contact[3]);
                for (int i = 0; i < SIM_LEGS; i++) {
                    fprintf(R->trace, ",%.3f,%.3f,%d%d", obs.hip_rad[i], obs.knee_rad[i],
                            (int)R->leg[i].applied.hip, (int)R->leg[i].applied.knee);
                }
                fprintf(R->trace, ",%.4f,%u,%.1f,%.1f,%.1f,%.1f,%.4f\n", sim_stability_margin(&obs),
                        (unsigned)R->stage, obs.foot_force_n[0], obs.foot_force_n[1],
                        obs.foot_force_n[2], obs.foot_force_n[3], obs.torso_up_z);
            }
            sim_metrics_step(&R->met, (double)R->t_us * 1e-6, &obs, R->nominal_height);
        }
        double f = wall_now();
        R->w_other += f - e;
        if (o->progress && f - last_progress > 0.2) {
            if (R->have_plant) {
                sim_model_observe(&obs);
            }
            progress(R, &obs, false);
            last_progress = f;
        }
        if (R->started && (double)R->t_us * 1e-6 >= R->start_s + (double)walk_us * 1e-6 - 1e-9) {
            break;
        }
        if (!R->started && !R->have_ctrl && f > wait_deadline) {
            if (o->progress) {
                progress(R, &obs, true);
            }
            fprintf(stderr,
                    "host_sim: --role plant: no controller started walking within %.0f s (no "
                    "CTRL_STATUS 'running' on %s)\n",
                    SIM_WAIT_CONTROLLER_S, R->bus.iface);
            return 1;
        }
        if (o->realtime) {
            pace(t0, (double)R->t_us * 1e-6);
        }
    }
    double wall = wall_now() - t0;
    R->cpu_s = cpu_now() - c0;
    if (o->progress) {
        progress(R, &obs, true);
    }
    if (R->have_plant) {
        sim_model_observe(&obs);
        R->final_x = obs.com[0];
        sim_metrics_finish(&R->met, &R->gait);
        if (R->replay != NULL) {
            bare_replay(R);
        }
    }
    if (R->log != NULL && fflush(R->log) != 0) {
        die("--log %s: write failed: %s", o->log_path, strerror(errno));
    }
    summary(R, wall);
    return 0;
}

int main(int argc, char **argv)
{
    static sim_run R;
    memset(&R, 0, sizeof R);
    sim_cli_parse(argc, argv, &R.opt);
    if (R.opt.list_gaits) {
        list_gaits(R.opt.json);
        return 0;
    }
    select_gait(&R);
    R.cycle_s = R.opt.cycle_s > 0 ? R.opt.cycle_s : SIM_DEFAULT_CYCLE_S;
    if (sim_plan_make(&R.gait, R.cycle_s, &R.plan) != 0) {
        fprintf(stderr, "host_sim: gait '%s' cannot be planned\n", R.gait_label);
        return 2;
    }
    R.have_plant = R.opt.role != SIM_ROLE_CONTROLLER;
    R.have_ctrl = R.opt.role != SIM_ROLE_PLANT;
    memset(&R.mcfg, 0, sizeof R.mcfg);
    R.mcfg.step_s = R.opt.step_s;
    R.mcfg.iterations = R.opt.iterations;
    R.mcfg.seed = R.opt.seed;
    sim_plan_configure(&R.plan, &sim_model_default_params, SIM_HIP_FWD_SPEED, R.opt.speed_scale,
                       &R.mcfg);
    open_bus(&R);
    if (R.opt.bench && R.have_plant) {
        /* one byte per leg per step: the commands the bare-physics replay applies */
        size_t steps = (size_t)((R.opt.settle_s + R.opt.duration_s + 1.0) / R.opt.step_s) + 16u;
        R.replay_cap = steps;
        R.replay = calloc(steps * SIM_LEGS, 1);
        if (R.replay == NULL) {
            fprintf(stderr, "host_sim: --bench: out of memory\n");
            return 1;
        }
    }
    if (R.opt.log_path != NULL) {
        R.log = fopen(R.opt.log_path, "w");
        if (R.log == NULL) {
            fprintf(stderr, "host_sim: --log %s: cannot create: %s\n", R.opt.log_path,
                    strerror(errno));
            sim_bus_close(&R.bus);
            return 2;
        }
        static char logbuf[1 << 16];
        setvbuf(R.log, logbuf, _IOFBF, sizeof logbuf);
    }
    if (R.opt.trace_path != NULL) {
        R.trace = fopen(R.opt.trace_path, "w");
        if (R.trace == NULL) {
            fprintf(stderr, "host_sim: --trace %s: cannot create: %s\n", R.opt.trace_path,
                    strerror(errno));
            return 2;
        }
        fputs("t_s,com_x,com_y,torso_z,contacts", R.trace);
        for (int i = 1; i <= SIM_LEGS; i++) {
            fprintf(R.trace, ",hip%d_rad,knee%d_rad,cmd%d", i, i, i);
        }
        fputs(",margin_m,stage,f1_n,f2_n,f3_n,f4_n,torso_up_z\n", R.trace);
    }
    int rc = run(&R);
    if (R.trace != NULL) {
        fclose(R.trace);
    }
    if (R.log != NULL && fclose(R.log) != 0) {
        fprintf(stderr, "host_sim: --log %s: close failed: %s\n", R.opt.log_path, strerror(errno));
        rc = 1;
    }
    if (R.have_plant) {
        sim_metrics_free(&R.met);
        sim_model_destroy();
    }
    free(R.replay);
    sim_bus_close(&R.bus);
    return rc;
}

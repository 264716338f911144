/*
 * host_sim: the firmware's controller node and one leg node per leg on a virtual CAN bus, the
 * legs bound to an ODE model of a machine description.  docs/simulator.md is the manual.
 *
 * This file wires the parts together and runs the loop; each part does one thing:
 *   sim_machine  the machine as data (machines/quadruped.json, --machine FILE)
 *   sim_model    the ODE model of that machine: actuators, sensors, observation
 *   sim_plan     what the plant derives from the gait (support speeds, h2, posture)
 *   sim_nodes    the firmware's leg nodes and controller node, each on a bus port
 *   sim_operator the operator's CTRL_CMD script (SELECT, START, CLEAR_FAULT)
 *   sim_monitor  the bus monitor: candump log, frame/bit counts, what the frames say
 *   sim_metrics  distance, stability margin, falls, observed gait (from the model)
 *   sim_trace    --trace CSV (the model and the bus)
 *   sim_record   --record: the motion as JSON Lines for `locomata view` (the model and the bus)
 *   sim_report   the results struct rendered as JSON and as text
 *   sim_inject   --inject: faults put into the sensing, the bus and the actuators
 *   sim_rate     --hip-rate-profile: the common support rate r(t)
 *   sim_schedule --schedule: speed and gait changes while walking (sent by the operator)
 *   sim_out      the output files: whole lines, checked writes, temporary file + rename
 *   sim_bus      the bus (in-process or SocketCAN) and the HAL
 *   sim_image    --controller-image: the controller node as an STM32F042 image on the
 *                emulated MCU (emu_mcu, emu_periph), in lockstep with the ticks
 *
 * One control tick (--control-period; role both), at simulation time t:
 *   0. with --inject: the injections active at t are applied (stuck inputs, port and bus
 *      faults, joint faults) and delayed frames that are due go onto the bus;
 *   1. each leg node: read its sensors from the model, lm_legnode_step(), drive the joints
 *      with what it returns;
 *   2. the controller node steps;
 *   3. the operator sends its CTRL_CMD frames when their time comes; the walk begins (metrics
 *      start) when START has been sent, or in the plant role when the monitor has seen the
 *      controller report "running";
 *   4. on the last tick of each physics step (--step = ticks_per_step ticks), ODE advances
 *      by one step; the sensors the nodes read change only then;
 *   5. the bus monitor is drained;
 *   6. after a physics step, metrics (and the trace) are recorded; with --inject, the safe state and the margin
 *      since each injection.
 * With --time-every N the parts of every Nth step are timed with the monotonic clock
 * (collision and solver inside sim_model_step_timed, the model, the firmware, the bus, the
 * rest) and the run's phases (start, setup, build, settle, walk, finish) are timed in wall and
 * CPU time: docs/simulator.md "Where the time goes" and "Runs per CPU-second".
 * SIGINT/SIGTERM end the loop after the step in progress (the summary is printed).
 * Nodes learn about each other only through frames: the leg nodes see ACT_CMD, the
 * controller sees LEG_FB and HEARTBEAT.  The metrics read the model directly, but nothing
 * they compute flows back into a node.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <cjson/cJSON.h>

#include "locomata/can_proto.h"
#include "locomata/controller.h"
#include "locomata/gait_catalog.h"
#include "sim_bus.h"
#include "sim_cli.h"
#include "sim_err.h"
#include "sim_gaits.h"
#include "sim_image.h"
#include "sim_inject.h"
#include "sim_log.h"
#include "sim_machine.h"
#include "sim_metrics.h"
#include "sim_model.h"
#include "sim_monitor.h"
#include "sim_nodes.h"
#include "sim_operator.h"
#include "sim_out.h"
#include "sim_plan.h"
#include "sim_rate.h"
#include "sim_record.h"
#include "sim_report.h"
#include "sim_schedule.h"
#include "sim_trace.h"

/** Plant role: how long to wait for a controller to start walking, s (wall clock). */
#define SIM_WAIT_CONTROLLER_S 120.0

/** Bins of solver time by foot contacts: 0 .. SIM_CONTACT_BINS - 1 (more: the last). */
#define SIM_CONTACT_BINS (SIM_MAX_LEGS + 1)

/* A histogram of step times for their medians: a step the scheduler interrupted (milliseconds
 * on a busy machine) moves a mean, not a median.  Buckets 1/16 octave wide from 0.125 us, so
 * a median is within 2.2 % (the bucket's geometric middle); beyond 8 ms: the last. */
#define SIM_HIST_BUCKETS 256
#define SIM_HIST_LO_S 0.125e-6
#define SIM_HIST_PER_OCTAVE 16.0

typedef struct {
    uint32_t n[SIM_HIST_BUCKETS];
    uint64_t total;
} sim_hist;

static void hist_add(sim_hist *h, double s)
{
    double b = s > SIM_HIST_LO_S ? SIM_HIST_PER_OCTAVE * log2(s / SIM_HIST_LO_S) : 0.0;
    size_t k = b < SIM_HIST_BUCKETS - 1 ? (size_t)b : SIM_HIST_BUCKETS - 1;
    h->n[k]++;
    h->total++;
}

/* The median, s (0 when empty): the middle of the bucket holding it. */
static double hist_median(const sim_hist *h)
{
    uint64_t acc = 0;
    for (size_t k = 0; k < SIM_HIST_BUCKETS && h->total > 0; k++) {
        acc += h->n[k];
        if (2 * acc >= h->total) {
            return SIM_HIST_LO_S * exp2(((double)k + 0.5) / SIM_HIST_PER_OCTAVE);
        }
    }
    return 0.0;
}

typedef struct {
    sim_options opt;
    sim_machine machine;
    sim_gait_choice gait;
    sim_plan plan;
    sim_model_config mcfg;
    bool have_plant, have_ctrl;
    sim_bus bus;
    sim_nodes nodes;
    sim_image img;             /* --controller-image */
    bool have_image;
    uint32_t image_period_us;
    lm_hal_port *op_port;
    sim_operator op;
    sim_monitor mon;
    sim_out log_out, trace_out;
    sim_out *log;              /* &log_out with --log, else NULL */
    sim_out *trace;            /* &trace_out with --trace, else NULL */
    /* --record: the file, the FAULT frames and --schedule phases already noted in it */
    sim_record rec;
    sim_record *record;        /* &rec with --record, else NULL */
    unsigned rec_faults;       /* FAULT frames noted (the monitor's faults_total then) */
    bool rec_started[SIM_SCHED_MAX], rec_completed[SIM_SCHED_MAX];
    /* --inject */
    sim_injection inj[SIM_MAX_INJECT];
    int ninj;
    sim_inject_result inj_res[SIM_MAX_INJECT];
    /* --hip-rate-profile: r(t), and r over the walk's physics steps */
    sim_rate rate;
    double rate_min, rate_max, rate_sum;
    size_t rate_steps;
    /* --schedule: the entries; what became of entry k+1 in tr[k]; the plant's support rate
     * from the speed changes taken since the plant's gait was last set (the product of
     * tau_old / tau_new), times r(t) */
    sim_schedule sched;
    bool have_sched;
    int ntr;
    sim_transition_result tr[SIM_SCHED_MAX];
    uint8_t tr_stage[SIM_SCHED_MAX];   /* the row (CTRL_STATUS stage) when tr[k] was taken */
    uint32_t tr_status[SIM_SCHED_MAX]; /* the monitor's CTRL_STATUS count then */
    unsigned tr_faults_seen;           /* FAULT records looked at for refusals */
    uint32_t sched_cycle_us;           /* the controller node's cycle time, last seen */
    double sched_rate;
    /* the gait the plant walks (--schedule's gait changes): its plan at the cycle time it
     * began with, the cycle time now (after speed changes); a new support speed and h2 per
     * leg to take at the next physics step */
    sim_plan walk_plan;
    double walk_cycle_s;
    bool plant_new;
    double plant_rear[SIM_MAX_LEGS], plant_h2[SIM_MAX_LEGS];
    int interrupted;           /* the signal that stopped the run, 0: none */
    /* where the time goes (--time-every N): wall seconds of the timed steps, by phase; the
     * solver's time and the steps by the number of foot contacts in the step's solve */
    double w_collide, w_solve, w_model, w_fw, w_bus, w_other;
    size_t timed_steps;
    double bin_solve_s[SIM_CONTACT_BINS], bin_collide_s[SIM_CONTACT_BINS];
    double bin_rows[SIM_CONTACT_BINS];
    size_t bin_steps[SIM_CONTACT_BINS];
    sim_hist h_part[SIM_SPLIT_PARTS], h_total, h_bin_solve[SIM_CONTACT_BINS];
    double clock_read_s;       /* the cost of one wall_now(), measured at the start */
    double clock_reads;        /* wall_now() calls in the loop */
    /* the run's phases (phase_s, phase_cpu_s): [SIM_PH_*] */
    double ph_wall[SIM_PHASES], ph_cpu[SIM_PHASES];
    double mark_wall, mark_cpu;
    /* the walk */
    uint64_t t_us;
    bool started;              /* the walk has begun (walk_begin) */
    double start_s;
    sim_metrics met;
    size_t nsteps;             /* control ticks taken (the physics steps every ticks_per_step) */
    uint8_t *replay;           /* --bench: recorded leg commands, one byte per leg per step */
    size_t replay_cap;
    double final_x;            /* CoM x at the end of the run */
    double wall_s, cpu_s;      /* of the run loop */
    double bare_wall_s;        /* --bench: wall time of the bare replay */
    double bare_cpu_s;         /* --bench: CPU time of the bare replay */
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

/* The run's phases: the time since the last mark goes to phase ph. */
static void phase_mark(sim_run *R, int ph)
{
    double w = wall_now(), c = cpu_now();
    if (ph >= 0) {
        R->ph_wall[ph] += w - R->mark_wall;
        R->ph_cpu[ph] += c - R->mark_cpu;
    }
    R->mark_wall = w;
    R->mark_cpu = c;
}

/* The cost of one wall_now(), s: the timing's own overhead is this times the reads. */
static double clock_read_cost(void)
{
    enum { N = 2000 };
    double t0 = wall_now(), x = 0.0;
    for (int i = 0; i < N; i++) {
        x += wall_now();
    }
    double t1 = wall_now();
    return x > 0.0 ? (t1 - t0) / N : 0.0;
}

static const char *role_name(sim_role r)
{
    return r == SIM_ROLE_BOTH ? "both" : r == SIM_ROLE_CONTROLLER ? "controller" : "plant";
}

/* ---- progress line -------------------------------------------------------------------- */

static void progress(const sim_run *R, const sim_model_obs *obs, bool final)
{
    const sim_monitor *mon = &R->mon;
    char legs[LM_GAIT_MAX_LEGS + 1];
    sim_row_string(mon->cmd_legs, (unsigned)R->machine.legs, legs);
    double t = (double)R->t_us * 1e-6;
    if (R->have_plant && obs != NULL) {
        double dist = R->started ? obs->com[0] - R->met.start_x : 0.0;
        fprintf(stderr, "\r  t %7.2f s  distance %6.3f m  row %2u %s  cycle %5u  %-8s", t, dist,
                (unsigned)mon->stage, legs, (unsigned)mon->cycle_count,
                mon->ctrl_state == LM_CAN_CTRL_RUNNING ? "running"
                : mon->ctrl_state == LM_CAN_CTRL_SAFE  ? "SAFE"
                                                       : "idle");
    } else {
        fprintf(stderr, "\r  t %7.2f s  row %2u %s  cycle %5u  frames %8llu", t,
                (unsigned)mon->stage, legs, (unsigned)mon->cycle_count,
                (unsigned long long)mon->frames);
    }
    if (final) {
        fprintf(stderr, "\r%*s\r", 79, "");
    }
    fflush(stderr);
}

/* ---- the results ---------------------------------------------------------------------- */

static double round_to(double x, double q);

/* ---- signals: SIGINT/SIGTERM stop the run at the end of a step -------------------------- */

static volatile sig_atomic_t stop_signal;

static void on_signal(int sig)
{
    stop_signal = sig;
}

static void catch_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    /* past a file-size limit a write fails with EFBIG (reported, exit 1) instead of killing
     * the process with the temporary files left behind */
    signal(SIGXFSZ, SIG_IGN);
}

/* ---- injections: what followed each one (from the bus and the model) --------------------- */

static void inject_begin(sim_run *R)
{
    for (int k = 0; k < R->ninj; k++) {
        sim_inject_result *x = &R->inj_res[k];
        memset(x, 0, sizeof *x);
        x->spec = R->inj[k].spec;
        x->t_s = (double)R->inj[k].t0_us * 1e-6;
        x->min_margin_after_m = 1e300;
    }
}

/* After a step at R->t_us: the safe state (sim_monitor_safe) and the margin since each
 * injection began. */
static void inject_track(sim_run *R)
{
    for (int k = 0; k < R->ninj; k++) {
        sim_inject_result *x = &R->inj_res[k];
        if (R->t_us < R->inj[k].t0_us) {
            continue;
        }
        bool walking = R->have_plant && R->started;
        if (walking && R->met.last_margin < x->min_margin_after_m) {
            x->min_margin_after_m = R->met.last_margin;
            x->have_min_margin = true;
        }
        if (!x->safe && sim_monitor_safe(&R->mon, R->t_us)) {
            x->safe = true;
            x->safe_s = (double)R->t_us * 1e-6 - x->t_s;
            x->margin_at_stop_m = walking ? R->met.last_margin : 0.0;
        }
    }
}

static void inject_finish(sim_run *R)
{
    for (int k = 0; k < R->ninj; k++) {
        sim_inject_result *x = &R->inj_res[k];
        for (unsigned i = 0; i < R->mon.nfaults; i++) {
            if (R->mon.faults[i].t_s >= x->t_s - 1e-9) {
                x->first_fault = &R->mon.faults[i];
                x->detect_s = round_to(x->first_fault->t_s - x->t_s, 1e-6);
                break;
            }
        }
        x->safe_s = round_to(x->safe_s, 1e-6);
        if (R->have_plant && R->met.fell && R->met.fell_t_s >= x->t_s - 1e-9) {
            x->fell_after = true;
            x->fell_after_s = round_to(R->met.fell_t_s - x->t_s, 1e-6);
        }
    }
}

static double round_to(double x, double q)
{
    return round(x / q) * q;
}

/* Every number of the summary, computed once; sim_report renders it as JSON or text. */
static void collect_results(const sim_run *R, sim_results *r)
{
    const sim_options *o = &R->opt;
    const sim_metrics *M = &R->met;
    const sim_monitor *mon = &R->mon;
    memset(r, 0, sizeof *r);
    double sim_walk = R->started ? (double)R->t_us * 1e-6 - R->start_s : 0.0;
    double sim_total = (double)R->t_us * 1e-6;
    double wall_s = R->wall_s;
    r->gait = R->gait.label;
    r->gait_id = R->gait.id;
    r->controller = sim_ctrl_name(o->controller);
    r->role = role_name(o->role);
    r->bus = R->bus.api->name;
    r->machine = R->machine.name;
    r->machine_file = sim_machine_file(o->machine_path);
    r->legs = R->machine.legs;
    r->tau_s = R->plan.cycle_s;
    memcpy(r->hip_speed_scale, o->speed_scale, sizeof r->hip_speed_scale);
    memcpy(r->transfer_speed_scale, o->transfer_scale, sizeof r->transfer_speed_scale);
    r->hip_rate_profile = o->rate_profile;
    r->hip_rate_min = R->rate_steps > 0 ? R->rate_min : 1.0;
    r->hip_rate_max = R->rate_steps > 0 ? R->rate_max : 1.0;
    r->hip_rate_mean = R->rate_steps > 0 ? R->rate_sum / (double)R->rate_steps : 1.0;
    r->seed = o->seed;
    r->step_s = o->step_s;
    r->iterations = o->iterations;
    r->control_period_s = o->control_s;
    r->duration_s = o->duration_s;
    r->settle_s = o->settle_s;
    r->realtime = o->realtime;
    r->log_epoch_s = o->log_epoch_s;
    r->sim_time_s = round_to(sim_walk, 1e-6);
    r->sim_total_s = round_to(sim_total, 1e-6);
    r->wall_time_s = wall_s;
    r->realtime_factor = wall_s > 0 ? sim_total / wall_s : 0.0;
    r->cpu_time_s = R->cpu_s;
    r->cpu_realtime_factor = R->cpu_s > 0 ? sim_total / R->cpu_s : 0.0;
    r->have_plant = R->have_plant;
    if (R->have_plant) {
        double distance = R->started ? M->last_x - M->start_x : 0.0;
        r->stride_m = sim_plan_stride_m(&R->machine);
        /* each leg's foot passes its stroke once a cycle in beta tau, so the body moves one
         * stride per beta tau of support: stride / beta per cycle (the crawl 1.09 strides,
         * the tripod 2) */
        double beta = 0.0;
        for (int i = 0; i < R->plan.legs; i++) {
            beta += R->plan.beta[i] / R->plan.legs;
        }
        r->beta = beta;
        r->predicted_distance_m = beta > 0 ? r->stride_m * M->cycles / beta : 0.0;
        r->distance_m = distance;
        r->mean_speed_mps = sim_walk > 0 ? distance / sim_walk : 0.0;
        r->min_margin_m = M->min_margin;
        r->min_margin_t_s = M->min_margin_t_s;
        r->min_margin_row = M->min_margin_row;
        r->fell = M->fell;
        r->fell_t_s = M->fell_t_s;
        r->cycles = M->cycles;
        r->cycles_distance_m = M->cycle_distance_m;
        r->distance_ratio =
            r->predicted_distance_m > 0 ? M->cycle_distance_m / r->predicted_distance_m : 0.0;
        r->observed_cycle_s = M->cycles > 0 ? M->cycles_time_s / M->cycles : 0.0;
        if (M->have_observed) {
            r->observed = &M->observed;
            for (unsigned k = 0; k < M->observed.rows; k++) {
                r->observed_s[k] = round_to(M->observed_s[k], 1e-6);
            }
        }
        r->matches = M->have_observed && M->steady_cycles > 0 &&
                     M->matching_cycles == M->steady_cycles;
    }
    r->steady_cycles = M->steady_cycles;
    r->simultaneous_s = M->simultaneous_s;
    r->matching_cycles = M->matching_cycles;
    r->frames = mon->frames;
    r->bus_load = sim_monitor_bus_load(mon, sim_walk);
    r->commanded = &R->gait.gait;
    for (unsigned k = 0; k < R->gait.gait.rows; k++) {
        r->commanded_s[k] = (double)R->gait.gait.duration[k] * R->plan.tick_s;
    }
    r->faults = mon->faults;
    r->nfaults = mon->nfaults;
    r->faults_total = mon->faults_total;
    r->faults_walking = mon->faults_walking;
    r->started = R->started;
    r->start_s = round_to(R->start_s, 1e-6);
    r->operator_clear_faults = R->op.clear_faults_sent;
    r->injections = R->inj_res;
    r->ninjections = R->ninj;
    r->schedule = o->schedule;
    r->transitions = R->tr;
    r->ntransitions = R->ntr;
    r->final_margin_m = R->have_plant && R->started ? M->last_margin : 0.0;
    r->inj_lost = R->bus.inj_lost;
    r->inj_dropped = R->bus.inj_dropped;
    r->inj_garbage = R->bus.inj_garbage;
    r->inj_delayed = R->bus.inj_delayed;
    r->inj_delay_overflow = R->bus.inj_delay_overflow;
    r->interrupted = R->interrupted == SIGINT    ? "SIGINT"
                     : R->interrupted == SIGTERM ? "SIGTERM"
                                                 : NULL;
    double wsum = R->w_collide + R->w_solve + R->w_model + R->w_fw + R->w_bus + R->w_other;
    sim_time_split *ts = &r->split;
    ts->present = R->timed_steps > 0 && wsum > 0;
    ts->every = o->time_every;
    ts->timed_steps = (double)R->timed_steps;
    if (ts->present) {
        double n = (double)R->timed_steps;
        double w[SIM_SPLIT_PARTS] = {R->w_collide, R->w_solve, R->w_model,
                                     R->w_fw,      R->w_bus,   R->w_other};
        for (int k = 0; k < SIM_SPLIT_PARTS; k++) {
            ts->share[k] = w[k] / wsum;
            ts->step_us[k] = 1e6 * w[k] / n;
            ts->median_us[k] = 1e6 * hist_median(&R->h_part[k]);
        }
        ts->total_us = 1e6 * wsum / n;
        ts->total_median_us = 1e6 * hist_median(&R->h_total);
        ts->nbins = 0;
        for (int c = 0; c < SIM_CONTACT_BINS; c++) {
            if (R->bin_steps[c] == 0) {
                continue;
            }
            sim_contact_bin *b = &ts->bins[ts->nbins++];
            double bn = (double)R->bin_steps[c];
            b->contacts = c;
            b->steps = bn;
            b->rows = R->bin_rows[c] / bn;
            b->solver_us = 1e6 * R->bin_solve_s[c] / bn;
            b->solver_median_us = 1e6 * hist_median(&R->h_bin_solve[c]);
            b->collision_us = 1e6 * R->bin_collide_s[c] / bn;
        }
    }
    ts->clock_read_us = 1e6 * R->clock_read_s;
    ts->overhead = R->cpu_s > 0 ? R->clock_reads * R->clock_read_s / R->cpu_s : 0.0;
    for (int k = 0; k < SIM_PHASES; k++) {
        r->phase_s[k] = R->ph_wall[k];
        r->phase_cpu_s[k] = R->ph_cpu[k];
    }
    if (R->have_image) {
        sim_image_results_get(&R->img, &r->image);
    }
    if (R->replay != NULL) {
        sim_bench_results *b = &r->bench;
        b->present = true;
        b->bare_wall_s = R->bare_wall_s;
        b->bare_realtime_factor = R->bare_wall_s > 0 ? sim_total / R->bare_wall_s : 0.0;
        b->loop_over_bare = R->bare_wall_s > 0 ? wall_s / R->bare_wall_s : 0.0;
        b->bare_cpu_s = R->bare_cpu_s;
        b->bare_cpu_realtime_factor = R->bare_cpu_s > 0 ? sim_total / R->bare_cpu_s : 0.0;
        b->cpu_loop_over_bare = R->bare_cpu_s > 0 ? R->cpu_s / R->bare_cpu_s : 0.0;
        b->steps = (double)(R->nsteps / R->opt.ticks_per_step);
        b->replay_final_x_m = R->bare_final_x;
        b->run_final_x_m = R->final_x;
        b->replay_reproduces_run = R->bare_final_x == R->final_x;
    }
}

/* ---- the run -------------------------------------------------------------------------- */

/* Ports in a fixed order: the leg nodes, the controller node, the operator. */
static void open_bus(sim_run *R)
{
    const sim_options *o = &R->opt;
    int rc = o->can_iface != NULL ? sim_bus_socketcan_open(&R->bus, o->can_iface)
                                  : sim_bus_inproc_open(&R->bus, "vcan0");
    if (rc != 0) {
        sim_exit(1);
    }
    if ((R->have_plant && sim_nodes_attach_legs(&R->nodes, &R->bus, R->machine.legs) != 0) ||
        (R->have_ctrl && sim_nodes_attach_ctrl(&R->nodes, &R->bus) != 0)) {
        sim_bus_close(&R->bus);
        sim_exit(1);
    }
    if (R->have_ctrl) {
        R->op_port = sim_bus_add_port(&R->bus, "operator");
        if (R->op_port == NULL) {
            sim_bus_close(&R->bus);
            sim_exit(1);
        }
    }
    /* --inject garbage: the random frames come from a port of their own (added last, so the
     * other ports are as in a healthy run) */
    bool garbage = false;
    for (int k = 0; k < R->ninj; k++) {
        garbage = garbage || R->inj[k].kind == SIM_INJ_GARBAGE;
    }
    if (garbage) {
        R->bus.injector = sim_bus_add_port(&R->bus, "injector");
        if (R->bus.injector == NULL) {
            sim_bus_close(&R->bus);
            sim_exit(1);
        }
    }
    sim_bus_seed(&R->bus, (uint64_t)o->seed);
}

/* --bench: ODE alone.  Rebuild the same world (same seed) and step it with the leg commands
 * recorded in the run, with no firmware, no bus, no metrics: the cost of the physics by
 * itself.  The physics is deterministic, so the replay must end where the run ended. */
static int bare_replay(sim_run *R)
{
    const size_t legs = (size_t)R->machine.legs;
    sim_model_destroy();
    if (sim_model_create(&R->mcfg) != 0) {
        sim_err("--bench: cannot rebuild the model");
        return -1;
    }
    size_t n = R->nsteps < R->replay_cap ? R->nsteps : R->replay_cap;
    const uint64_t tick_us = (uint64_t)llround(R->opt.control_s * 1e6);
    sim_rate_reset(&R->rate);
    double t0 = wall_now(), c0 = cpu_now();
    for (size_t k = 0; k < n; k++) {
        for (size_t i = 0; i < legs; i++) {
            uint8_t b = R->replay[k * legs + i];
            lm_leg_cmd c = {(lm_joint_cmd)(b & 3u), (lm_joint_cmd)((b >> 2) & 3u)};
            sim_model_set_cmd((int)i, c);
        }
        if (k % R->opt.ticks_per_step == R->opt.ticks_per_step - 1) {
            if (R->rate.kind != SIM_RATE_NONE) {
                /* the run's r(t) at the same tick (the run's clock: tick k at k ticks) */
                sim_model_set_support_rate(sim_rate_at(&R->rate, (double)(k * tick_us) * 1e-6));
            }
            sim_model_step();
        }
    }
    R->bare_wall_s = wall_now() - t0;
    R->bare_cpu_s = cpu_now() - c0;
    sim_model_obs obs;
    sim_model_observe(&obs);
    R->bare_final_x = obs.com[0];
    return 0;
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

/* The walk begins: the one place where walking time and the metrics start. */
static void walk_begin(sim_run *R, sim_model_obs *obs)
{
    phase_mark(R, SIM_PH_SETTLE);
    R->started = true;
    R->start_s = (double)R->t_us * 1e-6;
    if (R->have_plant) {
        sim_model_observe(obs);
        sim_metrics_init(&R->met, R->start_s, obs);
    }
}

/* ---- --schedule: what the controller node made of each change ------------------------- */

/* A BAD_CONFIG reason (bits 12-15 of the FAULT's detail, lm_ctrlnode_config_reason) by the
 * enumerator's name in lower case, as the faults' names (lm_fault_name). */
static const char *config_reason_name(unsigned why)
{
    static const char *const names[] = {
        [1] = "unknown_gait", [2] = "leg_count", [3] = "controller", [4] = "running",
        [5] = "cycle",        [6] = "support",   [7] = "no_plan",    [8] = "too_fast",
        [9] = "busy",         [10] = "controller_change",
    };
    return why < sizeof names / sizeof names[0] && names[why] != NULL ? names[why] : "unknown";
}

/* The change sent and not yet taken (the operator sends one at a time, in order), or -1;
 * gait >= 0: the first such of that kind (1 a gait change, 0 a speed change) only. */
static int schedule_pending(const sim_run *R, int gait)
{
    for (int k = 0; k < R->ntr; k++) {
        if (R->op.sched_next > k + 1 && !R->tr[k].started &&
            (gait < 0 || sim_schedule_is_gait(&R->sched, k + 1) == (gait == 1))) {
            return k;
        }
    }
    return -1;
}

/* The plant's gait becomes catalog gait `id` at cycle_s: its support speeds and h2 from the
 * next physics step (sim_plan_make, sim_plan_configure: as for the run's gait at the start),
 * no speed change since. */
static void plant_take_gait(sim_run *R, int id, double cycle_s)
{
    const lm_gait *g = &lm_gait_catalog_get((uint8_t)id)->gait;
    if (sim_plan_make(g, cycle_s, &R->walk_plan) != 0) {
        return; /* not reached: every catalog gait has rows */
    }
    R->walk_cycle_s = cycle_s;
    sim_model_config c = R->mcfg;
    sim_plan_configure(&R->walk_plan, &R->machine, R->opt.speed_scale, R->opt.transfer_scale, &c);
    memcpy(R->plant_rear, c.hip_rear_speed_rad_s, sizeof R->plant_rear);
    memcpy(R->plant_h2, c.hip_h2_rad, sizeof R->plant_h2);
    R->plant_new = true;
    R->sched_rate = 1.0;
}

/* A transition plan from the plant's gait to catalog gait `id` at cycle_s begins: every
 * support hip at one stroke per s_T = max(beta_A tau_A, beta_B tau_B) (the plan's speed, the
 * firmware's transition.h); h2 stays the old gait's until the entry. */
static void plant_take_plan(sim_run *R, int id, double cycle_s)
{
    sim_plan b;
    if (sim_plan_make(&lm_gait_catalog_get((uint8_t)id)->gait, cycle_s, &b) != 0) {
        return; /* not reached */
    }
    double s_a = sim_plan_support_s(&R->walk_plan) / R->walk_plan.cycle_s * R->walk_cycle_s;
    double s_b = sim_plan_support_s(&b);
    sim_plan_transition_speeds(&R->machine, R->machine.legs, s_a > s_b ? s_a : s_b,
                               R->opt.speed_scale, R->plant_rear);
    R->plant_new = true;
    R->sched_rate = 1.0;
}

/* After the controller node's step at t_us: a new cycle time in the node is the pending speed
 * change taken (started_s); from then on the plant's support rate is times tau_old/tau_new. */
static void schedule_track_node(sim_run *R, uint64_t t_us)
{
    uint32_t now = R->nodes.ctrl.cycle_us;
    if (R->have_image && !sim_image_cycle_us(&R->img, &now)) {
        return; /* not reached: an image without the word stops the run (the tick loop) */
    }
    if (now == R->sched_cycle_us) {
        return;
    }
    int k = schedule_pending(R, 0);
    if (k >= 0) {
        sim_transition_result *x = &R->tr[k];
        x->started = true;
        x->started_s = (double)t_us * 1e-6;
        R->tr_stage[k] = R->mon.stage;
        R->tr_status[k] = R->mon.status_frames;
        R->sched_rate *= (double)R->sched_cycle_us / (double)now; /* applied at the physics */
        R->walk_cycle_s = (double)now * 1e-6;
    }
    R->sched_cycle_us = now;
}

/* The gait change sent and not taken whose gait is `gait_id`, or else the first change sent
 * and not taken, or -1: what a FAULT BAD_CONFIG refused (its detail names the gait asked
 * for; a SELECT refused BUSY while an earlier one waits for its row names the later one). */
static int schedule_refused(const sim_run *R, unsigned gait_id)
{
    for (int k = 0; k < R->ntr; k++) {
        if (R->op.sched_next > k + 1 && !R->tr[k].started &&
            sim_schedule_is_gait(&R->sched, k + 1) &&
            (unsigned)R->sched.e[k + 1].gait_id == gait_id) {
            return k;
        }
    }
    return schedule_pending(R, -1);
}

/* After the bus monitor has drained at t_us:
 *  - a FAULT BAD_CONFIG from the controller node is that change refused (the node keeps
 *    walking the old gait: the plant too);
 *  - a gait change sent: the first CTRL_STATUS with the new gait while running is the switch
 *    (started_s): with stage 0x80 | step a transition plan plays (the plant's support speed
 *    the plan's, plant_take_plan); the first with the new gait and stage < 0x80 is the new
 *    gait entered (completed_s; at once for an async splice): the plant takes the new gait
 *    (plant_take_gait);
 *  - a speed change taken: the first CTRL_STATUS of another row while running is the new
 *    cycle in effect (completed_s). */
static void schedule_track_bus(sim_run *R, uint64_t t_us)
{
    for (; R->tr_faults_seen < R->mon.nfaults; R->tr_faults_seen++) {
        const sim_fault_rec *f = &R->mon.faults[R->tr_faults_seen];
        if (f->node != 0 || f->code != (uint8_t)LM_FAULT_BAD_CONFIG) {
            continue;
        }
        int k = schedule_refused(R, (unsigned)f->detail & 0xFFu);
        if (k < 0) {
            continue;
        }
        sim_transition_result *x = &R->tr[k];
        x->started = true;
        x->started_s = f->t_s;
        x->refused = true;
        x->fault = lm_fault_name((lm_fault_code)f->code);
        x->reason = config_reason_name((unsigned)f->detail >> 12);
    }
    const bool running = R->mon.ctrl_state == LM_CAN_CTRL_RUNNING;
    const bool in_plan = (R->mon.stage & LM_CTRL_STAGE_TRANSITION) != 0;
    int g = schedule_pending(R, 1);
    if (g >= 0 && running && R->mon.gait_id == (uint8_t)R->sched.e[g + 1].gait_id) {
        sim_transition_result *x = &R->tr[g];
        x->started = true;
        x->started_s = (double)t_us * 1e-6;
        if (in_plan) {
            plant_take_plan(R, R->sched.e[g + 1].gait_id, x->to_tau_s);
        }
    }
    for (int k = 0; k < R->ntr; k++) {
        sim_transition_result *x = &R->tr[k];
        if (!sim_schedule_is_gait(&R->sched, k + 1) || !x->started || x->refused ||
            x->completed) {
            continue;
        }
        if (running && R->mon.gait_id == (uint8_t)R->sched.e[k + 1].gait_id && !in_plan) {
            x->completed = true;
            x->completed_s = (double)t_us * 1e-6;
            plant_take_gait(R, R->sched.e[k + 1].gait_id, x->to_tau_s);
        }
    }
    for (int k = 0; k < R->ntr; k++) {
        sim_transition_result *x = &R->tr[k];
        if (sim_schedule_is_gait(&R->sched, k + 1)) {
            continue;
        }
        if (x->started && !x->refused && !x->completed &&
            R->mon.status_frames != R->tr_status[k] && R->mon.ctrl_state == LM_CAN_CTRL_RUNNING &&
            R->mon.stage != R->tr_stage[k]) {
            x->completed = true;
            x->completed_s = (double)t_us * 1e-6;
        }
    }
}

/* ---- --record ----------------------------------------------------------------------- */

/* After a tick: the FAULT frames the monitor has seen since the last call, and the --schedule
 * changes that were taken (a speed change's new cycle in the node, a gait change's switch),
 * refused or completed (the new cycle or gait in effect), noted as events of the next
 * sample.  The monitor keeps the latest SIM_MONITOR_RECENT_FAULTS frames, far more than the
 * FAULT frames one tick can carry. */
static void record_note(sim_run *R)
{
    const sim_monitor *mon = &R->mon;
    if (mon->faults_total - R->rec_faults > SIM_MONITOR_RECENT_FAULTS) {
        R->rec_faults = mon->faults_total - SIM_MONITOR_RECENT_FAULTS; /* not reached */
    }
    for (; R->rec_faults < mon->faults_total; R->rec_faults++) {
        sim_record_fault(R->record, &mon->recent[R->rec_faults % SIM_MONITOR_RECENT_FAULTS]);
    }
    for (int k = 0; k < R->ntr; k++) {
        const sim_transition_result *x = &R->tr[k];
        if (x->started && !R->rec_started[k]) {
            R->rec_started[k] = true;
            sim_record_transition(R->record, x->from, x->to, x->refused ? "refused" : "switched");
        }
        if (x->completed && !R->rec_completed[k]) {
            R->rec_completed[k] = true;
            sim_record_transition(R->record, x->from, x->to, "entered");
        }
    }
}

/* The samples due before simulation time limit_us (inclusive: up to it), all of the state
 * now: the model's (after its last step) and the bus monitor's. */
static void record_samples(sim_run *R, uint64_t limit_us, bool inclusive)
{
    if (!sim_record_due(R->record, limit_us, inclusive)) {
        return;
    }
    sim_model_obs obs;
    double pose[SIM_MODEL_MAX_BODIES][7];
    sim_model_observe(&obs);
    int n = sim_model_body_poses(pose);
    while (sim_record_due(R->record, limit_us, inclusive)) {
        (void)sim_record_sample(R->record, &obs, (const double(*)[7])pose, n, &R->mon);
    }
}

static int run(sim_run *R)
{
    const sim_options *o = &R->opt;
    const int legs = R->machine.legs;
    /* one pass of the loop is one control tick (--control-period); the physics steps every
     * ticks_per_step ticks, on the last tick of its step */
    const uint64_t tick_us = (uint64_t)llround(o->control_s * 1e6);
    const size_t ticks = o->ticks_per_step;
    const uint64_t walk_us = (uint64_t)llround(o->duration_s * 1e6);
    sim_model_obs obs;
    memset(&obs, 0, sizeof obs);
    sim_monitor_init(&R->mon, &R->bus, legs, R->log, o->log_epoch_s * 1000000u);

    if (R->have_plant) {
        if (sim_model_create(&R->mcfg) != 0 || sim_nodes_boot_legs(&R->nodes, 0) != 0) {
            return 1;
        }
    }
    if (R->have_ctrl) {
        if (!R->have_image &&
            sim_nodes_boot_ctrl(&R->nodes, 0, (uint8_t)R->gait.id,
                                R->gait.custom ? &R->gait.gait : NULL,
                                (uint8_t)R->machine.min_support_legs) != 0) {
            return 1;
        }
        sim_operator_init(&R->op, R->op_port, (uint8_t)R->gait.id, o->controller,
                          R->plan.cycle_s, o->settle_s);
        if (R->have_sched) {
            sim_operator_schedule(&R->op, &R->sched);
        }
    }

    phase_mark(R, SIM_PH_BUILD);
    const size_t every = (size_t)o->time_every;
    double part[SIM_SPLIT_PARTS] = {0}, part_total = 0.0; /* the timed step so far */
    double t0 = wall_now(), last_progress = t0, c0 = cpu_now();
    double wait_deadline = t0 + SIM_WAIT_CONTROLLER_S;
    inject_begin(R);
    for (;;) {
        if (stop_signal != 0) {
            R->interrupted = (int)stop_signal;
            break;
        }
        /* --record: the samples from now until the next tick hold the state now (a sample
         * at the end of the run is written after the loop) */
        if (R->record != NULL) {
            record_samples(R, R->t_us + tick_us, false);
        }
        /* --time-every: this step's phases are timed (9 clock reads, 11 when walking, else 1);
         * the clock is only read, so the physics and every output but the times are the
         * same */
        const bool timed = every > 0 && (R->nsteps / ticks) % every == 0;
        double a = timed ? wall_now() : 0.0;
        /* 0. injected faults active now; delayed frames that are due */
        if (R->ninj > 0) {
            sim_bus_tick(&R->bus, R->t_us);
            sim_inject_apply(R->inj, R->ninj, R->t_us, &R->nodes, &R->bus, legs, R->have_plant);
        }
        /* 1. leg nodes */
        if (R->have_plant) {
            lm_leg_cmd cmd[SIM_MAX_LEGS];
            sim_nodes_step_legs(&R->nodes, (uint32_t)R->t_us, cmd);
            if (R->replay != NULL && R->nsteps < R->replay_cap) {
                for (int i = 0; i < legs; i++) {
                    R->replay[R->nsteps * (size_t)legs + (size_t)i] =
                        (uint8_t)((unsigned)cmd[i].hip | ((unsigned)cmd[i].knee << 2));
                }
            }
        }
        /* 2. controller node */
        if (R->have_image) {
            /* the image: this tick's frames onto its wire, the emulator to D_{k+1} */
            if (sim_image_tick(&R->img, R->nsteps) != 0) {
                return 1;
            }
            uint32_t cycle_us;
            if (R->have_sched && R->op.start_sent) {
                if (!sim_image_cycle_us(&R->img, &cycle_us)) {
                    sim_err("--controller-image %s: --schedule follows the node's cycle time in "
                            "the port's status (lm_stm32f0_status layout 2, cycle_us); this "
                            "image has none",
                            R->img.path);
                    return 1;
                }
                schedule_track_node(R, R->t_us);
            }
        } else if (R->have_ctrl) {
            sim_nodes_step_ctrl(&R->nodes, (uint32_t)R->t_us);
            if (R->have_sched && R->op.start_sent) {
                schedule_track_node(R, R->t_us);
            }
        }
        double b = timed ? wall_now() : 0.0;
        /* 3. operator; the walk begins at START (or, plant only, once the controller says
         *    it is running) */
        if (R->have_ctrl && sim_operator_step(&R->op, R->t_us, &R->mon) != 0) {
            return 1;
        }
        if (!R->started && (R->have_ctrl ? R->op.start_sent : R->mon.running)) {
            walk_begin(R, &obs);
        }
        double c = timed ? wall_now() : 0.0;
        /* 4. physics, on the last tick of its step */
        const bool physics = R->nsteps % ticks == ticks - 1;
        sim_model_step_times st = {0.0, 0.0, 0, 0};
        const bool profile = R->rate.kind != SIM_RATE_NONE;
        if (R->have_plant && physics && (profile || R->have_sched)) {
            /* the support rate of this step: --hip-rate-profile's r at this tick (the step's
             * last, on the clock of the log and --inject; 1 without a profile) times the
             * --schedule's speed changes taken since the plant's gait was set (1 without a
             * schedule); a gait change's new support speeds and h2 (a transition plan's, the
             * new gait's) from this step on */
            if (R->plant_new) {
                sim_model_set_support(R->plant_rear, R->plant_h2);
                R->plant_new = false;
            }
            double rate = profile ? sim_rate_at(&R->rate, (double)R->t_us * 1e-6) : 1.0;
            sim_model_set_support_rate(rate * R->sched_rate);
            if (profile && R->started) {
                R->rate_min = R->rate_steps == 0 || rate < R->rate_min ? rate : R->rate_min;
                R->rate_max = R->rate_steps == 0 || rate > R->rate_max ? rate : R->rate_max;
                R->rate_sum += rate;
                R->rate_steps++;
            }
        }
        if (R->have_plant && physics) {
            if (timed) {
                sim_model_step_timed(&st, wall_now);
            } else {
                sim_model_step();
            }
        }
        R->t_us += tick_us;
        R->nsteps++;
        double d = timed ? wall_now() : 0.0;
        /* 5. bus monitor */
        sim_monitor_drain(&R->mon, R->t_us, R->started);
        if (R->mon.log_failed) {
            break; /* reported by the caller (sim_out_close) */
        }
        if (R->have_sched) {
            schedule_track_bus(R, R->t_us);
        }
        double e = timed ? wall_now() : 0.0;
        /* 6. metrics and trace after each physics step (the observation is the model's:
         *    timed apart) */
        double observe_s = 0.0;
        if (R->have_plant && R->started && physics) {
            double o0 = timed ? wall_now() : 0.0;
            sim_model_observe(&obs);
            if (timed) {
                observe_s = wall_now() - o0;
                R->clock_reads += 2.0;
            }
            if (R->trace != NULL && sim_trace_row(R->trace, (double)R->t_us * 1e-6, &obs,
                                                  R->mon.act_cmd, R->mon.stage) != 0) {
                break; /* reported by the caller (sim_out_close) */
            }
            sim_metrics_step(&R->met, (double)R->t_us * 1e-6, &obs,
                             sim_machine_leg_reach_m(&R->machine));
        }
        if (R->ninj > 0) {
            inject_track(R);
        }
        if (R->record != NULL) {
            record_note(R);
        }
        double f = wall_now();
        R->clock_reads += timed ? 9.0 : 1.0;
        if (timed) {
            /* a step's parts are summed over its ticks (the firmware and the bus tick
             * ticks_per_step times a physics step) and counted when the step ends */
            double tick_part[SIM_SPLIT_PARTS] = {st.collision_s, st.solver_s,
                                                 (d - c) - st.collision_s - st.solver_s + observe_s,
                                                 b - a, (c - b) + (e - d), (f - e) - observe_s};
            for (int k = 0; k < SIM_SPLIT_PARTS; k++) {
                part[k] += tick_part[k];
            }
            part_total += f - a;
        }
        if (timed && (physics || !R->have_plant)) {
            R->timed_steps++;
            R->w_collide += part[SIM_SPLIT_COLLISION];
            R->w_solve += part[SIM_SPLIT_SOLVER];
            R->w_model += part[SIM_SPLIT_MODEL];
            R->w_fw += part[SIM_SPLIT_FIRMWARE];
            R->w_bus += part[SIM_SPLIT_BUS];
            R->w_other += part[SIM_SPLIT_OTHER];
            for (int k = 0; k < SIM_SPLIT_PARTS; k++) {
                hist_add(&R->h_part[k], part[k]);
            }
            hist_add(&R->h_total, part_total);
            if (R->have_plant) {
                int k = st.contacts < SIM_CONTACT_BINS ? st.contacts : SIM_CONTACT_BINS - 1;
                R->bin_steps[k]++;
                hist_add(&R->h_bin_solve[k], st.solver_s);
                R->bin_solve_s[k] += st.solver_s;
                R->bin_collide_s[k] += st.collision_s;
                R->bin_rows[k] += st.rows;
            }
            for (int k = 0; k < SIM_SPLIT_PARTS; k++) {
                part[k] = 0.0;
            }
            part_total = 0.0;
        }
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
            sim_err("--role plant: no controller started walking within %.0f s (no CTRL_STATUS "
                    "'running' on %s)",
                    SIM_WAIT_CONTROLLER_S, R->bus.iface);
            return 1;
        }
        if (o->realtime) {
            pace(t0, (double)R->t_us * 1e-6);
        }
    }
    R->wall_s = wall_now() - t0;
    R->cpu_s = cpu_now() - c0;
    if (R->record != NULL) {
        /* the sample at the end (when the end is on the samples' grid) and the end line; a
         * failed write shows at the close */
        record_samples(R, R->t_us, true);
        (void)sim_record_end(R->record, (double)R->t_us * 1e-6, R->started && R->met.fell);
    }
    phase_mark(R, R->started ? SIM_PH_WALK : SIM_PH_SETTLE);
    if (o->progress) {
        progress(R, &obs, true);
    }
    if (R->have_plant) {
        sim_model_observe(&obs);
        R->final_x = obs.com[0];
        sim_metrics_finish(&R->met, &R->gait.gait,
                           sim_metrics_simultaneous_s(&R->gait.gait, R->plan.tick_s));
        if (R->replay != NULL && bare_replay(R) != 0) {
            return 1;
        }
    }
    inject_finish(R);
    for (int k = 0; k < R->ntr; k++) {
        R->tr[k].sent = R->op.sched_next > k + 1;
    }
    return 0;
}

/* The summary, on stdout.  @return 0, or 1 when stdout could not be written. */
static int print_summary(const sim_run *R)
{
    sim_results res;
    collect_results(R, &res);
    if (R->opt.json) {
        cJSON *j = sim_report_json(&res);
        char *s = cJSON_Print(j);
        if (s != NULL) {
            printf("%s\n", s);
        }
        free(s);
        cJSON_Delete(j);
    } else {
        sim_report_text(&res, stdout);
    }
    if (fflush(stdout) != 0 || ferror(stdout)) {
        sim_err("the summary could not be written to stdout: %s", strerror(errno));
        return 1;
    }
    return 0;
}

/* --inject: each SPEC parsed for this machine and checked against the roles hosted here. */
static void setup_injections(sim_run *R)
{
    const sim_options *o = &R->opt;
    bool plant = o->role != SIM_ROLE_CONTROLLER, ctrl = o->role != SIM_ROLE_PLANT;
    char err[512];
    for (int k = 0; k < o->ninject; k++) {
        sim_injection *x = &R->inj[k];
        if (sim_inject_parse(o->inject[k], R->machine.legs, x, err, sizeof err) != 0) {
            sim_usage_error("%s", err);
        }
        bool needs_plant = x->kind == SIM_INJ_STUCK || x->kind == SIM_INJ_SLOW ||
                           x->kind == SIM_INJ_JAM ||
                           ((x->kind == SIM_INJ_SILENT || x->kind == SIM_INJ_BUSOFF ||
                             x->kind == SIM_INJ_DELAY) && x->node != 0);
        bool needs_ctrl = (x->kind == SIM_INJ_SILENT || x->kind == SIM_INJ_BUSOFF ||
                           x->kind == SIM_INJ_DELAY) && x->node == 0;
        if ((needs_plant && !plant) || (needs_ctrl && !ctrl)) {
            sim_usage_error("--inject '%s': that part is not hosted in --role %s", x->spec,
                            role_name(o->role));
        }
    }
    R->ninj = o->ninject;
    if (R->ninj > 0 && o->bench) {
        sim_usage_error("--bench replays a healthy run: not with --inject");
    }
}

/* --machine NAME|FILE (NULL: the default) into *m; an error exits 2 naming the file and the
 * field, and a name that is neither a built-in nor a file lists the built-in names. */
static void load_machine(const char *arg, sim_machine *m)
{
    char err[512];
    if (sim_machine_load(arg, m, err, sizeof err) != 0) {
        bool bare = arg != NULL && strchr(arg, '/') == NULL && strstr(err, "cannot open") != NULL;
        sim_fail(2, "--machine %s%s%s%s", err, bare ? " (not a built-in machine either: " : "",
                 bare ? sim_machine_builtin_names() : "", bare ? ")" : "");
    }
}

/* --schedule: parsed for this machine; entry 1 is the run's gait and cycle time (--gait and
 * --cycle-time, when given, must agree with it); each later entry a change tracked in tr[]. */
static void setup_schedule(sim_run *R)
{
    sim_options *o = &R->opt;
    char err[512];
    if (sim_schedule_parse(o->schedule, R->machine.legs, o->settle_s + o->duration_s, &R->sched,
                           err, sizeof err) != 0) {
        sim_usage_error("%s", err);
    }
    const sim_sched_entry *e0 = &R->sched.e[0];
    if (o->gait_name != NULL && strcmp(o->gait_name, e0->gait) != 0) {
        sim_usage_error("--schedule '%s': entry 1 GAIT %s disagrees with --gait %s (give one, "
                        "or the same)",
                        o->schedule, e0->gait, o->gait_name);
    }
    if (o->cycle_given && e0->tau_given && lround(e0->tau_s * 1000.0) != lround(o->cycle_s * 1000.0)) {
        sim_usage_error("--schedule '%s': entry 1 TAU %g disagrees with --cycle-time %g (give "
                        "one, or the same)",
                        o->schedule, e0->tau_s, o->cycle_s);
    }
    if (sim_schedule_resolve(o->schedule, o->cycle_s, &R->sched, err, sizeof err) != 0) {
        sim_usage_error("%s", err);
    }
    o->gait_name = e0->gait;
    o->cycle_s = e0->tau_s;
    R->have_sched = true;
    R->sched_cycle_us = (uint32_t)lround(e0->tau_s * 1000.0) * 1000u;
    R->ntr = R->sched.n - 1;
    for (int k = 0; k < R->ntr; k++) {
        const sim_sched_entry *a = &R->sched.e[k], *b = &R->sched.e[k + 1];
        sim_transition_result *x = &R->tr[k];
        x->t_s = b->t_s;
        x->from = a->gait;
        x->to = b->gait;
        x->from_tau_s = a->tau_s;
        x->to_tau_s = b->tau_s;
        x->kind = sim_schedule_is_gait(&R->sched, k + 1) ? "gait" : "speed";
    }
}

/* Everything before the loop: machine, gait, plan, bus, files.  Errors exit. */
static void setup(sim_run *R)
{
    const sim_options *o = &R->opt;
    load_machine(o->machine_path, &R->machine);
    sim_cli_speed_scale(&R->opt, R->machine.legs);
    if (o->rate_profile != NULL) {
        char rerr[512];
        if (sim_rate_parse(o->rate_profile, o->seed, &R->rate, rerr, sizeof rerr) != 0) {
            sim_usage_error("%s", rerr);
        }
    }
    sim_cli_timing(&R->opt, R->machine.sim_step_s, R->machine.name);
    R->sched_rate = 1.0; /* no speed change taken (setup_schedule keeps it) */
    if (o->schedule != NULL) {
        setup_schedule(R);
    }
    if (o->iterations > 0) {
        /* QuickStep is a research switch, not in --help (docs/simulator.md, "Solver, step and
         * speed"): it does not hold most of this project's walks */
        fprintf(stderr, "host_sim: warning: --iterations %d (QuickStep) does not hold most walking "
                        "gaits of these machines: a fault or a different walk is QuickStep's, "
                        "not the firmware's (docs/simulator.md, \"Solver, step and speed\")\n",
                o->iterations);
    }
    const char *gait_name = o->gait_name;
    if (gait_name == NULL && o->gait_file == NULL) {
        gait_name = sim_gaits_default(&R->machine);
        if (gait_name == NULL) {
            sim_fail(2, "no catalog gait has the %d legs of machine '%s': give --gait-file",
                     R->machine.legs, R->machine.name);
        }
    }
    sim_gaits_choose(gait_name, o->gait_file, &R->machine, o->machine_path, o->cycle_s,
                     &R->gait);
    /* a controller that would refuse the gait at SELECT is refused here, before the walk,
     * with the firmware controller's own reason */
    sim_gaits_check_controller(&R->gait, o->controller, o->cycle_s);
    setup_injections(R);
    if (o->controller_image != NULL) {
        R->have_image = true;
        R->image_period_us = sim_cli_image_period_us(o);
    }
    if (sim_plan_make(&R->gait.gait, o->cycle_s, &R->plan) != 0) {
        sim_fail(2, "gait '%s' cannot be planned", R->gait.label);
    }
    R->have_plant = o->role != SIM_ROLE_CONTROLLER;
    R->have_ctrl = o->role != SIM_ROLE_PLANT;
    memset(&R->mcfg, 0, sizeof R->mcfg);
    R->mcfg.machine = &R->machine;
    R->mcfg.step_s = o->step_s;
    R->mcfg.iterations = o->iterations;
    R->mcfg.seed = o->seed;
    sim_plan_configure(&R->plan, &R->machine, o->speed_scale, o->transfer_scale, &R->mcfg);
    R->walk_plan = R->plan;
    R->walk_cycle_s = R->plan.cycle_s;
    memcpy(R->plant_h2, R->mcfg.hip_h2_rad, sizeof R->plant_h2);
    open_bus(R);
    if (R->have_image) {
        /* the image boots from its configuration page: the catalog gait, the machine's
         * min_support_legs, the control period as its step period; a file that is not an
         * image for the part is a usage error naming it */
        if (sim_image_open(&R->img, o->controller_image, R->nodes.ctrl_port, (uint8_t)R->gait.id,
                           (uint8_t)R->machine.min_support_legs, R->image_period_us,
                           (uint32_t)lround(o->image_guard_s * 1e6), o->image_no_hse) != 0) {
            sim_bus_close(&R->bus);
            sim_exit(2);
        }
    }
    if (o->bench && R->have_plant) {
        /* one byte per leg per step: the commands the bare-physics replay applies */
        size_t steps = (size_t)((o->settle_s + o->duration_s + 1.0) / o->control_s) + 16u;
        R->replay_cap = steps;
        R->replay = calloc(steps * (size_t)R->machine.legs, 1);
        if (R->replay == NULL) {
            sim_fail(1, "--bench: out of memory");
        }
    }
    char msg[1024];
    if (o->log_path != NULL) {
        if (sim_out_open(&R->log_out, "--log", o->log_path, msg, sizeof msg) != 0) {
            sim_bus_close(&R->bus);
            sim_fail(2, "%s", msg);
        }
        R->log = &R->log_out;
    }
    if (o->trace_path != NULL) {
        if (sim_out_open(&R->trace_out, "--trace", o->trace_path, msg, sizeof msg) != 0) {
            sim_fail(2, "%s", msg);
        }
        R->trace = &R->trace_out;
        (void)sim_trace_header(R->trace, R->machine.legs); /* a failure shows at the close */
    }
    if (o->record_path != NULL) {
        /* the source: a built-in description by name (or the default), else the file */
        bool builtin =
            o->machine_path == NULL || sim_machine_file(o->machine_path) != o->machine_path;
        sim_record_info info = {
            .rate_hz = o->record_rate_hz,
            .t0_s = (double)o->log_epoch_s, /* the log's timestamps: epoch + simulation time */
            .machine = &R->machine,
            .source = builtin ? "built-in" : o->machine_path,
            .stride_m = sim_plan_stride_m(&R->machine),
            .gait = R->gait.label,
            .controller = sim_ctrl_name(o->controller),
            .cycle_s = R->plan.cycle_s,
            .schedule = R->have_sched ? &R->sched : NULL,
        };
        if (sim_record_open(&R->rec, o->record_path, &info, msg, sizeof msg) != 0) {
            sim_fail(2, "%s", msg);
        }
        R->record = &R->rec;
    }
}

int main(int argc, char **argv)
{
    static sim_run R;
    memset(&R, 0, sizeof R);
    /* phase_cpu_s.to_main: the CPU time the process took before main (exec, the dynamic
     * linking of ODE, cJSON and libc, their initialisers) */
    phase_mark(&R, -1);
    R.ph_cpu[SIM_PH_TO_MAIN] = R.mark_cpu;
    sim_cli_parse(argc, argv, &R.opt);
    if (R.opt.list_gaits) {
        load_machine(R.opt.machine_path, &R.machine);
        sim_gaits_list(R.opt.json, &R.machine, R.opt.cycle_s);
        if (fflush(stdout) != 0 || ferror(stdout)) {
            sim_fail(1, "--list-gaits: stdout could not be written: %s", strerror(errno));
        }
        return 0;
    }
    catch_signals();
    setup(&R);
    R.clock_read_s = clock_read_cost();
    phase_mark(&R, SIM_PH_SETUP);
    int rc = run(&R);
    /* the outputs: committed (renamed into place) after a completed or interrupted run,
     * removed after an error; a failed write or close is an error (exit 1) */
    char msg[1024];
    if (R.trace != NULL && sim_out_close(R.trace, rc == 0, msg, sizeof msg) != 0 && rc == 0) {
        sim_err("%s", msg);
        rc = 1;
    }
    if (R.record != NULL && sim_record_close(R.record, rc == 0, msg, sizeof msg) != 0 &&
        rc == 0) {
        sim_err("%s", msg);
        rc = 1;
    }
    if (R.log != NULL && sim_out_close(R.log, rc == 0, msg, sizeof msg) != 0 && rc == 0) {
        sim_err("%s", msg);
        rc = 1;
    }
    if (rc != 0 && R.trace != NULL) {
        (void)sim_out_close(R.trace, false, msg, sizeof msg);
    }
    if (rc != 0 && R.record != NULL) {
        (void)sim_record_close(R.record, false, msg, sizeof msg);
    }
    if (rc == 0) {
        phase_mark(&R, SIM_PH_FINISH);
        rc = print_summary(&R);
    }
    if (rc == 0 && R.interrupted != 0) {
        rc = 128 + R.interrupted;
    }
    if (R.have_plant) {
        sim_metrics_free(&R.met);
        sim_model_destroy();
    }
    free(R.replay);
    if (R.have_image) {
        sim_image_close(&R.img);
    }
    sim_bus_close(&R.bus);
    if (R.interrupted != 0 && rc == 128 + R.interrupted) {
        /* stopped on request: the summary was printed, no error object follows it */
        fflush(stdout);
        exit(rc);
    }
    sim_exit(rc);
}

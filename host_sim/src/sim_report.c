/* The summary, rendered from one sim_results: JSON (cJSON) and text. */
#include "sim_report.h"

#include <string.h>

#include "locomata/can_proto.h"
#include "locomata/faults.h"
#include "sim_metrics.h"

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

static cJSON *numbers_json(const double *x, unsigned n)
{
    cJSON *a = cJSON_CreateArray();
    for (unsigned i = 0; i < n; i++) {
        cJSON_AddItemToArray(a, cJSON_CreateNumber(x[i]));
    }
    return a;
}

static cJSON *bench_json(const sim_bench_results *b)
{
    cJSON *o = cJSON_CreateObject();
    cJSON_AddNumberToObject(o, "bare_wall_s", b->bare_wall_s);
    cJSON_AddNumberToObject(o, "bare_realtime_factor", b->bare_realtime_factor);
    cJSON_AddNumberToObject(o, "loop_over_bare", b->loop_over_bare);
    cJSON_AddNumberToObject(o, "bare_cpu_s", b->bare_cpu_s);
    cJSON_AddNumberToObject(o, "bare_cpu_realtime_factor", b->bare_cpu_realtime_factor);
    cJSON_AddNumberToObject(o, "cpu_loop_over_bare", b->cpu_loop_over_bare);
    cJSON_AddNumberToObject(o, "steps", b->steps);
    cJSON_AddNumberToObject(o, "replay_final_x_m", b->replay_final_x_m);
    cJSON_AddNumberToObject(o, "run_final_x_m", b->run_final_x_m);
    cJSON_AddBoolToObject(o, "replay_reproduces_run", b->replay_reproduces_run);
    return o;
}

static const char *const split_names[SIM_SPLIT_PARTS] = {"collision", "solver",   "model",
                                                          "firmware",  "bus",      "other"};
static const char *const phase_names[SIM_PHASES] = {"to_main", "setup", "build",
                                                    "settle",  "walk",  "finish"};

/* time_share (fractions; "ode" = collision + solver + model, the key before the split),
 * step_us (mean us per timed step), solver_by_contacts, timing; null / [] without timing */
static void split_json(cJSON *j, const sim_time_split *t)
{
    if (t->present) {
        cJSON *ts = cJSON_CreateObject(), *us = cJSON_CreateObject();
        cJSON *md = cJSON_CreateObject();
        for (int k = 0; k < SIM_SPLIT_PARTS; k++) {
            cJSON_AddNumberToObject(ts, split_names[k], t->share[k]);
            cJSON_AddNumberToObject(us, split_names[k], t->step_us[k]);
            cJSON_AddNumberToObject(md, split_names[k], t->median_us[k]);
        }
        cJSON_AddNumberToObject(md, "total", t->total_median_us);
        cJSON_AddNumberToObject(ts, "ode", t->share[SIM_SPLIT_COLLISION] +
                                               t->share[SIM_SPLIT_SOLVER] +
                                               t->share[SIM_SPLIT_MODEL]);
        cJSON_AddNumberToObject(us, "total", t->total_us);
        cJSON_AddItemToObject(j, "time_share", ts);
        cJSON_AddItemToObject(j, "step_us", us);
        cJSON_AddItemToObject(j, "step_median_us", md);
    } else {
        cJSON_AddNullToObject(j, "time_share");
        cJSON_AddNullToObject(j, "step_us");
        cJSON_AddNullToObject(j, "step_median_us");
    }
    cJSON *bins = cJSON_CreateArray();
    for (int i = 0; i < t->nbins && t->present; i++) {
        const sim_contact_bin *b = &t->bins[i];
        cJSON *o = cJSON_CreateObject();
        cJSON_AddNumberToObject(o, "contacts", b->contacts);
        cJSON_AddNumberToObject(o, "steps", b->steps);
        cJSON_AddNumberToObject(o, "rows", b->rows);
        cJSON_AddNumberToObject(o, "solver_us", b->solver_us);
        cJSON_AddNumberToObject(o, "solver_median_us", b->solver_median_us);
        cJSON_AddNumberToObject(o, "collision_us", b->collision_us);
        cJSON_AddItemToArray(bins, o);
    }
    cJSON_AddItemToObject(j, "solver_by_contacts", bins);
    cJSON *tm = cJSON_CreateObject();
    cJSON_AddNumberToObject(tm, "every", t->every);
    cJSON_AddNumberToObject(tm, "timed_steps", t->timed_steps);
    cJSON_AddNumberToObject(tm, "clock_read_us", t->clock_read_us);
    cJSON_AddNumberToObject(tm, "overhead", t->overhead);
    cJSON_AddItemToObject(j, "timing", tm);
}

static cJSON *fault_json(const sim_fault_rec *f)
{
    cJSON *x = cJSON_CreateObject();
    cJSON_AddNumberToObject(x, "t_s", f->t_s);
    cJSON_AddNumberToObject(x, "node", f->node);
    cJSON_AddNumberToObject(x, "code", f->code);
    cJSON_AddStringToObject(x, "name", lm_fault_name((lm_fault_code)f->code));
    cJSON_AddNumberToObject(x, "leg", f->leg);
    cJSON_AddNumberToObject(x, "detail", f->detail);
    cJSON_AddBoolToObject(x, "walking", f->walking);
    return x;
}

static void number_or_null(cJSON *o, const char *key, bool have, double x)
{
    if (have) {
        cJSON_AddNumberToObject(o, key, x);
    } else {
        cJSON_AddNullToObject(o, key);
    }
}

static cJSON *injection_json(const sim_inject_result *x, bool plant)
{
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "spec", x->spec);
    cJSON_AddNumberToObject(o, "t_s", x->t_s);
    if (x->first_fault != NULL) {
        cJSON_AddItemToObject(o, "first_fault", fault_json(x->first_fault));
    } else {
        cJSON_AddNullToObject(o, "first_fault");
    }
    number_or_null(o, "detect_s", x->first_fault != NULL, x->detect_s);
    number_or_null(o, "safe_s", x->safe, x->safe_s);
    number_or_null(o, "margin_at_stop_m", x->safe && plant, x->margin_at_stop_m);
    number_or_null(o, "min_margin_after_m", x->have_min_margin, x->min_margin_after_m);
    if (plant) {
        cJSON_AddBoolToObject(o, "fell", x->fell_after);
    } else {
        cJSON_AddNullToObject(o, "fell");
    }
    number_or_null(o, "fell_s", x->fell_after, x->fell_after_s);
    return o;
}

/* One --schedule change: null where it did not happen (not sent, not taken, not in effect). */
static void add_time_or_null(cJSON *o, const char *key, bool have, double t_s)
{
    if (have) {
        cJSON_AddNumberToObject(o, key, t_s);
    } else {
        cJSON_AddNullToObject(o, key);
    }
}

static cJSON *transition_json(const sim_transition_result *x)
{
    cJSON *o = cJSON_CreateObject();
    cJSON_AddNumberToObject(o, "t_s", x->t_s);
    cJSON_AddStringToObject(o, "from", x->from);
    cJSON_AddStringToObject(o, "to", x->to);
    cJSON_AddNumberToObject(o, "from_tau_s", x->from_tau_s);
    cJSON_AddNumberToObject(o, "to_tau_s", x->to_tau_s);
    cJSON_AddStringToObject(o, "kind", x->kind);
    add_time_or_null(o, "started_s", x->started, x->started_s);
    add_time_or_null(o, "completed_s", x->completed, x->completed_s);
    if (x->refused) {
        cJSON *f = cJSON_CreateObject();
        cJSON_AddStringToObject(f, "fault", x->fault);
        cJSON_AddStringToObject(f, "reason", x->reason);
        cJSON_AddItemToObject(o, "refused", f);
    } else {
        cJSON_AddNullToObject(o, "refused");
    }
    return o;
}

/* --controller-image (sim_image.h) */
static cJSON *image_json(const sim_image_results *m)
{
    cJSON *j = cJSON_CreateObject();
    cJSON_AddStringToObject(j, "file", m->file);
    cJSON *st = cJSON_CreateObject();
    cJSON_AddNumberToObject(st, "steps", m->steps);
    cJSON_AddNumberToObject(st, "min", m->cycles_per_step_min);
    cJSON_AddNumberToObject(st, "mean", m->cycles_per_step_mean);
    cJSON_AddNumberToObject(st, "max", m->cycles_per_step_max);
    cJSON_AddItemToObject(j, "cycles_per_step", st);
    cJSON_AddNumberToObject(j, "step_mean_s", m->step_mean_s);
    cJSON_AddNumberToObject(j, "step_max_s", m->step_max_s);
    cJSON *lat = cJSON_CreateObject();
    const char *names[2] = {"systick", "can"};
    double n[2] = {m->irqs_systick, m->irqs_can};
    double mx[2] = {m->latency_systick_max_cycles, m->latency_can_max_cycles};
    double mean[2] = {m->latency_systick_mean_cycles, m->latency_can_mean_cycles};
    double mxs[2] = {m->latency_systick_max_s, m->latency_can_max_s};
    for (int k = 0; k < 2; k++) {
        cJSON *o = cJSON_CreateObject();
        cJSON_AddNumberToObject(o, "entries", n[k]);
        cJSON_AddNumberToObject(o, "max_cycles", mx[k]);
        cJSON_AddNumberToObject(o, "mean_cycles", mean[k]);
        cJSON_AddNumberToObject(o, "max_s", mxs[k]);
        cJSON_AddItemToObject(lat, names[k], o);
    }
    cJSON_AddItemToObject(j, "irq_latency", lat);
    cJSON *rx = cJSON_CreateObject();
    cJSON_AddNumberToObject(rx, "frames_read", m->rx_frames_read);
    cJSON_AddNumberToObject(rx, "fifo_to_read_max_s", m->rx_fifo_max_s);
    cJSON_AddNumberToObject(rx, "wire_to_read_max_s", m->rx_wire_max_s);
    cJSON_AddItemToObject(j, "rx", rx);
    cJSON *tx = cJSON_CreateObject();
    cJSON_AddNumberToObject(tx, "frames", m->tx_frames);
    cJSON_AddNumberToObject(tx, "refused", m->tx_refused);
    if (m->have_tx) {
        cJSON_AddNumberToObject(tx, "after_tick_min_s", m->tx_after_tick_min_s);
        cJSON_AddNumberToObject(tx, "after_tick_max_s", m->tx_after_tick_max_s);
    } else {
        cJSON_AddNullToObject(tx, "after_tick_min_s");
        cJSON_AddNullToObject(tx, "after_tick_max_s");
    }
    cJSON_AddItemToObject(j, "tx", tx);
    cJSON_AddNumberToObject(j, "overruns", m->overruns);
    cJSON_AddNumberToObject(j, "watchdog_resets", m->watchdog_resets);
    cJSON_AddNumberToObject(j, "software_resets", m->software_resets);
    cJSON_AddNumberToObject(j, "wire_lost", m->wire_lost);
    cJSON *c = cJSON_CreateObject();
    cJSON_AddNumberToObject(c, "tx_frames", m->can_tx_frames);
    cJSON_AddNumberToObject(c, "rx_frames", m->can_rx_frames);
    cJSON_AddNumberToObject(c, "rx_filtered", m->can_rx_filtered);
    cJSON_AddNumberToObject(c, "rx_overruns", m->can_rx_overruns);
    cJSON_AddNumberToObject(c, "fifo_max", m->can_fifo_max);
    cJSON_AddNumberToObject(c, "bus_off_entries", m->can_bus_off_entries);
    cJSON_AddItemToObject(j, "bxcan", c);
    cJSON_AddBoolToObject(j, "hse_fallback", m->hse_fallback);
    if (m->have_status) {
        cJSON *ns = cJSON_CreateObject();
        cJSON_AddStringToObject(ns, "stage", m->node_stage);
        cJSON_AddNumberToObject(ns, "clock", m->node_clock);
        cJSON_AddNumberToObject(ns, "halt", m->node_halt);
        cJSON_AddNumberToObject(ns, "halt_detail", m->node_halt_detail);
        cJSON_AddNumberToObject(ns, "steps", m->node_steps);
        cJSON_AddNumberToObject(ns, "late_steps", m->node_late_steps);
        cJSON_AddNumberToObject(ns, "wait_timeouts", m->node_wait_timeouts);
        cJSON_AddNumberToObject(ns, "config", m->node_config);
        cJSON_AddNumberToObject(ns, "gait_id", m->node_gait_id);
        cJSON_AddNumberToObject(ns, "min_support_legs", m->node_min_support_legs);
        cJSON_AddNumberToObject(ns, "step_period_us", m->node_step_period_us);
        cJSON_AddItemToObject(j, "node_status", ns);
    } else {
        cJSON_AddNullToObject(j, "node_status");
    }
    if (m->have_can_status) {
        cJSON *d = cJSON_CreateObject();
        cJSON_AddNumberToObject(d, "irqs", m->drv_irqs);
        cJSON_AddNumberToObject(d, "tx_refused_busoff", m->drv_tx_refused_busoff);
        cJSON_AddNumberToObject(d, "tx_refused_full", m->drv_tx_refused_full);
        cJSON_AddNumberToObject(d, "rx_ring_full", m->drv_rx_ring_full);
        cJSON_AddNumberToObject(d, "fifo_overrun", m->drv_fifo_overrun);
        cJSON_AddNumberToObject(d, "boff_entries", m->drv_boff_entries);
        cJSON_AddItemToObject(j, "driver", d);
    } else {
        cJSON_AddNullToObject(j, "driver");
    }
    cJSON_AddStringToObject(j, "clock", m->clock);
    cJSON_AddNumberToObject(j, "hclk_hz", m->hclk_hz);
    cJSON_AddNumberToObject(j, "flash_latency", m->flash_latency);
    cJSON_AddNumberToObject(j, "instructions", m->instructions);
    cJSON_AddNumberToObject(j, "cycles", m->cycles);
    cJSON_AddNumberToObject(j, "emulated_s", m->emulated_s);
    cJSON_AddNumberToObject(j, "cpu_time_s", m->cpu_s);
    cJSON_AddNumberToObject(j, "emulated_per_cpu", m->emulated_per_cpu);
    return j;
}

cJSON *sim_report_json(const sim_results *r)
{
    cJSON *j = cJSON_CreateObject();
    cJSON_AddStringToObject(j, "gait", r->gait);
    cJSON_AddNumberToObject(j, "gait_id", r->gait_id);
    cJSON_AddStringToObject(j, "controller", r->controller);
    cJSON_AddStringToObject(j, "role", r->role);
    cJSON_AddStringToObject(j, "bus", r->bus);
    cJSON_AddNumberToObject(j, "tau_s", r->tau_s);
    cJSON_AddItemToObject(j, "hip_speed_scale", numbers_json(r->hip_speed_scale, (unsigned)r->legs));
    cJSON_AddItemToObject(j, "transfer_speed_scale",
                          numbers_json(r->transfer_speed_scale, (unsigned)r->legs));
    if (r->hip_rate_profile != NULL) {
        cJSON_AddStringToObject(j, "hip_rate_profile", r->hip_rate_profile);
    } else {
        cJSON_AddNullToObject(j, "hip_rate_profile");
    }
    cJSON_AddNumberToObject(j, "hip_rate_min", r->hip_rate_min);
    cJSON_AddNumberToObject(j, "hip_rate_max", r->hip_rate_max);
    cJSON_AddNumberToObject(j, "hip_rate_mean", r->hip_rate_mean);
    cJSON_AddNumberToObject(j, "seed", (double)r->seed);
    cJSON_AddNumberToObject(j, "step_s", r->step_s);
    cJSON_AddStringToObject(j, "machine", r->machine);
    cJSON_AddStringToObject(j, "machine_file", r->machine_file);
    cJSON_AddNumberToObject(j, "legs", r->legs);
    cJSON_AddNumberToObject(j, "duration_s", r->duration_s);
    cJSON_AddNumberToObject(j, "settle_s", r->settle_s);
    cJSON_AddNumberToObject(j, "iterations", r->iterations);
    cJSON_AddNumberToObject(j, "control_period_s", r->control_period_s);
    cJSON_AddBoolToObject(j, "realtime", r->realtime);
    cJSON_AddNumberToObject(j, "log_epoch_s", (double)r->log_epoch_s);
    cJSON_AddNumberToObject(j, "sim_time_s", r->sim_time_s);
    cJSON_AddNumberToObject(j, "sim_total_s", r->sim_total_s);
    cJSON_AddNumberToObject(j, "wall_time_s", r->wall_time_s);
    cJSON_AddNumberToObject(j, "realtime_factor", r->realtime_factor);
    cJSON_AddNumberToObject(j, "cpu_time_s", r->cpu_time_s);
    cJSON_AddNumberToObject(j, "cpu_realtime_factor", r->cpu_realtime_factor);
    if (r->have_plant) {
        char mr[LM_GAIT_MAX_LEGS + 1];
        sim_row_string(r->min_margin_row, (unsigned)r->legs, mr);
        cJSON_AddNumberToObject(j, "distance_m", r->distance_m);
        cJSON_AddNumberToObject(j, "mean_speed_mps", r->mean_speed_mps);
        cJSON_AddNumberToObject(j, "min_stability_margin_m", r->min_margin_m);
        cJSON_AddNumberToObject(j, "min_stability_margin_t_s", r->min_margin_t_s);
        cJSON_AddStringToObject(j, "min_stability_margin_row", mr);
        cJSON_AddBoolToObject(j, "fell", r->fell);
        if (r->fell) {
            cJSON_AddNumberToObject(j, "fell_t_s", r->fell_t_s);
        }
        cJSON_AddNumberToObject(j, "stride_m", r->stride_m);
        cJSON_AddNumberToObject(j, "beta", r->beta);
        cJSON_AddNumberToObject(j, "cycles", r->cycles);
        cJSON_AddNumberToObject(j, "cycles_distance_m", r->cycles_distance_m);
        cJSON_AddNumberToObject(j, "predicted_distance_m", r->predicted_distance_m);
        cJSON_AddNumberToObject(j, "distance_ratio", r->distance_ratio);
        cJSON_AddNumberToObject(j, "observed_cycle_s", r->observed_cycle_s);
    } else {
        cJSON_AddNullToObject(j, "distance_m");
        cJSON_AddNullToObject(j, "mean_speed_mps");
        cJSON_AddNullToObject(j, "min_stability_margin_m");
        cJSON_AddNullToObject(j, "fell");
    }
    cJSON_AddNumberToObject(j, "frames", (double)r->frames);
    cJSON_AddNumberToObject(j, "bus_load", r->bus_load);
    cJSON_AddItemToObject(j, "commanded_matrix", matrix_json(r->commanded));
    cJSON_AddItemToObject(j, "commanded_durations_s", numbers_json(r->commanded_s, r->commanded->rows));
    if (r->observed != NULL) {
        cJSON_AddItemToObject(j, "observed_matrix", matrix_json(r->observed));
        cJSON_AddItemToObject(j, "observed_durations_s", numbers_json(r->observed_s, r->observed->rows));
    } else {
        cJSON_AddNullToObject(j, "observed_matrix");
        cJSON_AddNullToObject(j, "observed_durations_s");
    }
    cJSON_AddBoolToObject(j, "observed_matches_commanded", r->matches);
    cJSON_AddNumberToObject(j, "steady_cycles", r->steady_cycles);
    cJSON_AddNumberToObject(j, "matching_cycles", r->matching_cycles);
    if (r->have_plant) {
        cJSON_AddNumberToObject(j, "simultaneous_s", r->simultaneous_s);
    }
    cJSON *fa = cJSON_CreateArray();
    for (unsigned i = 0; i < r->nfaults; i++) {
        cJSON_AddItemToArray(fa, fault_json(&r->faults[i]));
    }
    cJSON_AddItemToObject(j, "faults", fa);
    cJSON_AddNumberToObject(j, "faults_total", r->faults_total);
    cJSON_AddNumberToObject(j, "faults_walking", r->faults_walking);
    if (r->started) {
        cJSON_AddNumberToObject(j, "start_s", r->start_s);
    } else {
        cJSON_AddNullToObject(j, "start_s");
    }
    cJSON_AddNumberToObject(j, "operator_clear_faults", r->operator_clear_faults);
    if (r->have_plant && r->started) {
        cJSON_AddNumberToObject(j, "final_stability_margin_m", r->final_margin_m);
    } else {
        cJSON_AddNullToObject(j, "final_stability_margin_m");
    }
    cJSON *ia = cJSON_CreateArray();
    for (int i = 0; i < r->ninjections; i++) {
        cJSON_AddItemToArray(ia, injection_json(&r->injections[i], r->have_plant));
    }
    cJSON_AddItemToObject(j, "injections", ia);
    if (r->schedule != NULL) {
        cJSON_AddStringToObject(j, "schedule", r->schedule);
    } else {
        cJSON_AddNullToObject(j, "schedule");
    }
    cJSON *ta = cJSON_CreateArray();
    for (int i = 0; i < r->ntransitions; i++) {
        cJSON_AddItemToArray(ta, transition_json(&r->transitions[i]));
    }
    cJSON_AddItemToObject(j, "transitions", ta);
    cJSON *fr = cJSON_CreateObject();
    cJSON_AddNumberToObject(fr, "lost", r->inj_lost);
    cJSON_AddNumberToObject(fr, "dropped", r->inj_dropped);
    cJSON_AddNumberToObject(fr, "garbage", r->inj_garbage);
    cJSON_AddNumberToObject(fr, "delayed", r->inj_delayed);
    cJSON_AddNumberToObject(fr, "delay_overflow", r->inj_delay_overflow);
    cJSON_AddItemToObject(j, "injected_frames", fr);
    if (r->interrupted != NULL) {
        cJSON_AddStringToObject(j, "interrupted", r->interrupted);
    } else {
        cJSON_AddNullToObject(j, "interrupted");
    }
    split_json(j, &r->split);
    cJSON *ph = cJSON_CreateObject(), *pc = cJSON_CreateObject();
    for (int k = 0; k < SIM_PHASES; k++) {
        if (k != SIM_PH_TO_MAIN) {
            cJSON_AddNumberToObject(ph, phase_names[k], r->phase_s[k]);
        }
        cJSON_AddNumberToObject(pc, phase_names[k], r->phase_cpu_s[k]);
    }
    cJSON_AddItemToObject(j, "phase_s", ph);
    cJSON_AddItemToObject(j, "phase_cpu_s", pc);
    if (r->bench.present) {
        cJSON_AddItemToObject(j, "bench", bench_json(&r->bench));
    }
    if (r->image.present) {
        cJSON_AddItemToObject(j, "image", image_json(&r->image));
    }
    return j;
}

static void table_row(FILE *fp, const lm_gait *g, const double *secs)
{
    for (unsigned k = 0; k < g->rows; k++) {
        char s[LM_GAIT_MAX_LEGS + 1];
        sim_row_string(g->row[k], g->legs, s);
        fprintf(fp, " %s/%.3f", s, secs[k]);
    }
}

void sim_report_text(const sim_results *r, FILE *fp)
{
    fprintf(fp, "host_sim: %s, %s controller, %s bus\n", r->gait, r->controller, r->bus);
    fprintf(fp, "  %-28s %.3f s walking (%.3f s total), %.3f s wall, %.1fx real time\n", "time",
            r->sim_time_s, r->sim_total_s, r->wall_time_s, r->realtime_factor);
    if (r->hip_rate_profile != NULL) {
        fprintf(fp, "  %-28s %s: min %.4f, max %.4f, mean %.4f over the walk\n",
                "hip rate profile", r->hip_rate_profile, r->hip_rate_min, r->hip_rate_max,
                r->hip_rate_mean);
    }
    bool transfer_scaled = false;
    for (int i = 0; i < r->legs; i++) {
        transfer_scaled = transfer_scaled || r->transfer_speed_scale[i] != 1.0;
    }
    if (transfer_scaled) {
        fprintf(fp, "  %-28s", "transfer speed scale");
        for (int i = 0; i < r->legs; i++) {
            fprintf(fp, "%s leg %d %g", i ? "," : "", i + 1, r->transfer_speed_scale[i]);
        }
        fprintf(fp, "\n");
    }
    if (r->have_plant) {
        fprintf(fp, "  %-28s %.3f m (%.4f m/s)\n", "distance", r->distance_m, r->mean_speed_mps);
        fprintf(fp,
                "  %-28s %d cycles x %.4f m stride / beta %.3f = %.3f m predicted; walked %.3f m "
                "(%.0f %%)\n",
                "kinematic prediction", r->cycles, r->stride_m, r->beta, r->predicted_distance_m,
                r->cycles_distance_m, 100.0 * r->distance_ratio);
        char mr[LM_GAIT_MAX_LEGS + 1];
        sim_row_string(r->min_margin_row, (unsigned)r->legs, mr);
        fprintf(fp, "  %-28s %+.4f m (at t = %.2f s, legs raised %s)\n", "min stability margin",
                r->min_margin_m, r->min_margin_t_s, mr);
        if (r->fell) {
            fprintf(fp, "  %-28s yes, at t = %.2f s\n", "fell", r->fell_t_s);
        } else {
            fprintf(fp, "  %-28s no\n", "fell");
        }
    }
    fprintf(fp, "  %-28s %llu (%.2f %% of %u kbit/s, worst-case stuffing)\n", "frames",
            (unsigned long long)r->frames, 100.0 * r->bus_load, LM_CAN_BITRATE / 1000u);
    fprintf(fp, "  %-28s", "commanded G / t (s)");
    table_row(fp, r->commanded, r->commanded_s);
    fprintf(fp, "\n");
    if (r->have_plant) {
        fprintf(fp, "  %-28s", "observed G / t (s)");
        if (r->observed != NULL) {
            table_row(fp, r->observed, r->observed_s);
        } else {
            fprintf(fp, " (no complete cycle)");
        }
        fprintf(fp, "\n  %-28s %s (%d of %d steady cycles)\n", "observed matches commanded",
                r->matches ? "yes" : "NO", r->matching_cycles, r->steady_cycles);
    }
    fprintf(fp, "  %-28s %u (%u while walking)", "faults", r->faults_total, r->faults_walking);
    for (unsigned i = 0; i < r->nfaults && i < 8; i++) {
        const sim_fault_rec *f = &r->faults[i];
        fprintf(fp, "%s node %u %s (leg %u, detail %u) at %.3f s%s", i ? ";" : ":",
                (unsigned)f->node, lm_fault_name((lm_fault_code)f->code), (unsigned)f->leg,
                (unsigned)f->detail, f->t_s, f->walking ? "" : " before START");
    }
    fprintf(fp, "%s\n", r->nfaults > 8 ? " ..." : "");
    if (r->ninjections > 0 && r->have_plant && r->started) {
        fprintf(fp, "  %-28s %+.4f m\n", "stability margin at the end", r->final_margin_m);
    }
    for (int i = 0; i < r->ninjections; i++) {
        const sim_inject_result *x = &r->injections[i];
        char label[32];
        snprintf(label, sizeof label, "injection %d", i + 1);
        fprintf(fp, "  %-28s %s (from %.3f s): ", label, x->spec, x->t_s);
        if (x->first_fault != NULL) {
            fprintf(fp, "first fault %s (node %u, leg %u) after %.3f s",
                    lm_fault_name((lm_fault_code)x->first_fault->code),
                    (unsigned)x->first_fault->node, (unsigned)x->first_fault->leg, x->detect_s);
        } else {
            fprintf(fp, "no fault");
        }
        if (x->safe) {
            fprintf(fp, "; safe state after %.3f s", x->safe_s);
            if (r->have_plant) {
                fprintf(fp, ", margin %+.4f m", x->margin_at_stop_m);
            }
        } else {
            fprintf(fp, "; safe state not reached");
        }
        if (x->have_min_margin) {
            fprintf(fp, "; min margin after %+.4f m", x->min_margin_after_m);
        }
        if (r->have_plant) {
            if (x->fell_after) {
                fprintf(fp, "; FELL %.3f s after", x->fell_after_s);
            } else {
                fprintf(fp, "; did not fall");
            }
        }
        fprintf(fp, "\n");
    }
    for (int i = 0; i < r->ntransitions; i++) {
        const sim_transition_result *x = &r->transitions[i];
        char label[32];
        snprintf(label, sizeof label, "transition %d (%s)", i + 1, x->kind);
        fprintf(fp, "  %-28s at %.3f s %s tau %g s -> %s tau %g s: ", label, x->t_s, x->from,
                x->from_tau_s, x->to, x->to_tau_s);
        if (!x->sent) {
            fprintf(fp, "not sent (the run ended first)\n");
        } else if (x->refused) {
            fprintf(fp, "REFUSED at %.3f s (FAULT %s, reason %s), walking on in %s\n",
                    x->started_s, x->fault, x->reason, x->from);
        } else if (!x->started) {
            fprintf(fp, "sent, not taken by the controller node\n");
        } else if (strcmp(x->kind, "gait") == 0 && !x->completed) {
            fprintf(fp, "switched at %.3f s, %s not entered by the end\n", x->started_s, x->to);
        } else if (strcmp(x->kind, "gait") == 0) {
            fprintf(fp, "switched at %.3f s, %s entered at %.3f s (%.3f s later)\n",
                    x->started_s, x->to, x->completed_s, x->completed_s - x->started_s);
        } else if (!x->completed) {
            fprintf(fp, "taken at %.3f s, not in effect by the end\n", x->started_s);
        } else {
            fprintf(fp, "taken at %.3f s, in effect at %.3f s (%.3f s later)\n", x->started_s,
                    x->completed_s, x->completed_s - x->started_s);
        }
    }
    if (r->interrupted != NULL) {
        fprintf(fp, "  %-28s by %s at t = %.3f s (the summary covers the run up to there)\n",
                "interrupted", r->interrupted, r->sim_total_s);
    }
    const sim_time_split *t = &r->split;
    if (t->present) {
        fprintf(fp,
                "  %-28s collision %.0f %%, solver %.0f %%, model %.0f %%, firmware %.0f %%, bus "
                "%.0f %%, other %.0f %%; a step %.1f us (median %.1f)\n",
                "time share", 100 * t->share[SIM_SPLIT_COLLISION], 100 * t->share[SIM_SPLIT_SOLVER],
                100 * t->share[SIM_SPLIT_MODEL], 100 * t->share[SIM_SPLIT_FIRMWARE],
                100 * t->share[SIM_SPLIT_BUS], 100 * t->share[SIM_SPLIT_OTHER], t->total_us,
                t->total_median_us);
    } else {
        fprintf(fp, "  %-28s not measured (--time-every 0)\n", "time share");
    }
    if (r->image.present) {
        const sim_image_results *m = &r->image;
        fprintf(fp, "  %-28s %s: %s, HCLK %.0f MHz%s, flash %u wait state(s)\n", "controller image",
                m->file, m->clock, m->hclk_hz * 1e-6, m->hse_fallback ? " (HSE FALLBACK)" : "",
                m->flash_latency);
        fprintf(fp, "  %-28s min %.0f, mean %.0f, max %.0f cycles over %.0f steps (max %.1f us)\n",
                "cycles per step", m->cycles_per_step_min, m->cycles_per_step_mean,
                m->cycles_per_step_max, m->steps, m->step_max_s * 1e6);
        fprintf(fp, "  %-28s SysTick max %.0f cycles (%.3f us), CAN max %.0f cycles (%.3f us)\n",
                "interrupt latency", m->latency_systick_max_cycles, m->latency_systick_max_s * 1e6,
                m->latency_can_max_cycles, m->latency_can_max_s * 1e6);
        fprintf(fp, "  %-28s %.0f frames read, FIFO to read max %.1f us, wire to read max %.1f us\n",
                "receive", m->rx_frames_read, m->rx_fifo_max_s * 1e6, m->rx_wire_max_s * 1e6);
        if (m->have_tx) {
            fprintf(fp, "  %-28s %.0f frames, %.0f refused, left %.1f..%.1f us after the tick\n",
                    "transmit", m->tx_frames, m->tx_refused, m->tx_after_tick_min_s * 1e6,
                    m->tx_after_tick_max_s * 1e6);
        }
        fprintf(fp, "  %-28s %u overruns, %u watchdog resets, bxCAN: %u rx filtered, %u rx "
                    "overruns, FIFO max %u, %u bus-off\n",
                "image health", m->overruns, m->watchdog_resets, m->can_rx_filtered,
                m->can_rx_overruns, m->can_fifo_max, m->can_bus_off_entries);
        if (m->have_status) {
            fprintf(fp, "  %-28s %s, %u steps (%u late), halt %u, wait timeouts 0x%x\n",
                    "node status", m->node_stage, m->node_steps, m->node_late_steps, m->node_halt,
                    m->node_wait_timeouts);
        }
        fprintf(fp, "  %-28s %.3f s emulated in %.3f s CPU (%.1fx)\n", "emulation",
                m->emulated_s, m->cpu_s, m->emulated_per_cpu);
    }
    if (r->bench.present) {
        const sim_bench_results *b = &r->bench;
        fprintf(fp, "  %-28s %.3f s wall (%.1fx real time); whole loop / bare = %.3f; replay %s\n",
                "bare ODE replay", b->bare_wall_s, b->bare_realtime_factor, b->loop_over_bare,
                b->replay_reproduces_run ? "reproduces the run" : "DIFFERS from the run");
    }
}

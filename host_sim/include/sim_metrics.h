/**
 * @file sim_metrics.h
 * @brief What the summary reports, measured on the physics (never seen by the controller):
 *        distance, static stability margin, falls, and the gait observed from foot contacts.
 */
#ifndef HOST_SIM_METRICS_H
#define HOST_SIM_METRICS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "locomata/gait.h"
#include "sim_model.h"

/**
 * Static stability margin: signed distance from the ground projection of the centre of mass
 * to the nearest edge of the support polygon (convex hull of the feet in contact); negative
 * when outside, and never positive with fewer than three feet down.
 */
double sim_stability_margin(const sim_model_obs *obs);

/** One change of the observed leg states. */
typedef struct {
    double t_s;
    lm_row row;   /**< bit i = leg i+1 raised (no contact) */
    double x;     /**< CoM x at that moment, m */
} sim_row_event;

/** Observation over a run. */
typedef struct {
    sim_row_event *ev;
    size_t n, cap;
    uint8_t legs;                /**< the machine's legs */
    double start_s;              /**< walking began (START sent) */
    double start_x, last_x;      /**< CoM x at start / latest */
    double min_margin;
    double last_margin;          /**< the margin at the latest step */
    double min_margin_t_s;
    lm_row min_margin_row;
    bool fell;
    double fell_t_s;
    /* results of sim_metrics_finish */
    int cycles;                  /**< complete cycles, leg 1 touchdown to touchdown */
    int steady_cycles;           /**< cycles used for the observed matrix (all but the first) */
    int matching_cycles;         /**< steady cycles equal to the commanded matrix */
    lm_gait observed;            /**< most frequent steady cycle (canonical) */
    double observed_s[LM_GAIT_MAX_ROWS]; /**< mean row durations of the matching cycles, s */
    bool have_observed;
    bool observed_valid;         /**< the observed table passes lm_gait_validate */
    double cycle_distance_m;     /**< CoM x travelled over the complete cycles */
    double cycles_time_s;        /**< time spanned by the complete cycles */
} sim_metrics;

void sim_metrics_init(sim_metrics *m, double start_s, const sim_model_obs *obs);
/** Record a step (after the physics step at time t_s). */
void sim_metrics_step(sim_metrics *m, double t_s, const sim_model_obs *obs, double nominal_height);
/** Reconstruct the observed gait; `commanded` is the canonical commanded table. */
void sim_metrics_finish(sim_metrics *m, const lm_gait *commanded);
void sim_metrics_free(sim_metrics *m);

/** Row as a string of '0'/'1', leg 1 leftmost (buf >= legs + 1). */
void sim_row_string(lm_row row, unsigned legs, char *buf);

#endif /* HOST_SIM_METRICS_H */

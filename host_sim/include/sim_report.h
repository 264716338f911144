/**
 * @file sim_report.h
 * @brief The summary of a run: one results struct, filled once after the run (host_sim.c),
 *        and two renderings of the same data, --json (cJSON) and the text table.  Neither
 *        rendering computes anything: a value printed in both is the same number.
 *
 * Key convention (docs/simulator.md "Summary keys"): measured or physical quantities carry
 * their SI unit in the key (_s, _us, _m, _mps), fractions are 0..1 without a suffix (bus_load,
 * time_share), ratios without a unit have none (realtime_factor, distance_ratio).
 */
#ifndef HOST_SIM_REPORT_H
#define HOST_SIM_REPORT_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include <cjson/cJSON.h>

#include "locomata/gait.h"
#include "sim_machine.h"
#include "sim_monitor.h"

/** --bench: the bare-ODE replay. */
typedef struct {
    bool present;
    double bare_wall_s, bare_realtime_factor, loop_over_bare;
    double bare_cpu_s, bare_cpu_realtime_factor, cpu_loop_over_bare;
    double steps;
    double replay_final_x_m, run_final_x_m;
    bool replay_reproduces_run;
} sim_bench_results;

/** --controller-image: what the emulated MCU measured (sim_image.h; docs/simulator.md "The
 *  controller image on the simulated machine"). */
typedef struct {
    bool present;
    const char *file;
    double steps;                       /**< control steps measured */
    double cycles_per_step_min, cycles_per_step_mean, cycles_per_step_max; /**< HCLK cycles from
                                           the step's SysTick to the WFI after it */
    double step_mean_s, step_max_s;     /**< the same in emulated time */
    double latency_systick_max_cycles, latency_systick_mean_cycles, latency_systick_max_s;
    double latency_can_max_cycles, latency_can_mean_cycles, latency_can_max_s;
    double irqs_systick, irqs_can;      /**< exception entries measured */
    double rx_fifo_max_s;               /**< a frame's entry into the FIFO to its release */
    double rx_wire_max_s;               /**< its push onto the wire (at D_k) to its release */
    double rx_frames_read;
    bool have_tx;
    double tx_after_tick_min_s, tx_after_tick_max_s; /**< a frame's leaving - E_k */
    double tx_frames, tx_refused;       /**< refused: bus-off (bit errors) */
    unsigned overruns, watchdog_resets, software_resets;
    unsigned wire_lost;
    /* the bxCAN model's counters */
    unsigned can_tx_frames, can_rx_frames, can_rx_filtered, can_rx_overruns, can_fifo_max,
        can_bus_off_entries;
    bool hse_fallback;                  /**< the port fell back from the HSE crystal (its
                                             status word; without it: SYSCLK not from HSE) */
    bool have_status;                   /**< the image has the port's lm_stm32f0_status */
    const char *node_stage;             /**< its stage ("running", "halted", ...) */
    unsigned node_halt, node_halt_detail, node_steps, node_late_steps, node_wait_timeouts;
    unsigned node_clock;                /**< lm_stm32f0_clock */
    unsigned node_config, node_gait_id, node_min_support_legs, node_step_period_us; /**< the
                                           configuration page as the node read it */
    bool have_can_status;               /**< the image has the driver's lm_stm32f0_can */
    unsigned drv_tx_refused_busoff, drv_tx_refused_full, drv_rx_ring_full, drv_fifo_overrun,
        drv_boff_entries, drv_irqs;
    const char *clock;                  /**< SYSCLK's source, as the RCC model has it */
    double hclk_hz;
    unsigned flash_latency;
    double instructions, cycles, emulated_s, cpu_s;
    double emulated_per_cpu;            /**< emulated seconds per CPU second of the emulator */
} sim_image_results;

/** The parts of a step (time_share, step_us), in this order. */
enum { SIM_SPLIT_COLLISION, SIM_SPLIT_SOLVER, SIM_SPLIT_MODEL, SIM_SPLIT_FIRMWARE, SIM_SPLIT_BUS,
       SIM_SPLIT_OTHER, SIM_SPLIT_PARTS };

/** The solver's time in the steps with one number of foot contacts. */
typedef struct {
    int contacts;                /**< foot contact joints in the step's solve */
    double steps;                /**< timed steps with that many */
    double rows;                 /**< their mean constraint rows (hinges + contacts) */
    double solver_us, collision_us; /**< their mean solver and collision time, us */
    double solver_median_us;     /**< the median of their solver times, us */
} sim_contact_bin;

/** Where the time goes (--time-every N): the timed steps' wall time by part. */
typedef struct {
    bool present;                /**< some step was timed */
    int every;                   /**< --time-every */
    double timed_steps;
    double share[SIM_SPLIT_PARTS];   /**< 0..1, summing to 1 */
    double step_us[SIM_SPLIT_PARTS]; /**< mean per timed step, us */
    double total_us;             /**< their sum */
    double median_us[SIM_SPLIT_PARTS]; /**< the median per timed step, us (robust to the
                                            scheduler's interruptions on a busy machine) */
    double total_median_us;      /**< the median of the whole step */
    sim_contact_bin bins[SIM_MAX_LEGS + 1];
    int nbins;
    double clock_read_us;        /**< one read of the monotonic clock, us (measured) */
    double overhead;             /**< the clock reads' share of the loop's CPU time */
} sim_time_split;

/** The run's phases (phase_s, phase_cpu_s), in this order. */
enum { SIM_PH_TO_MAIN, SIM_PH_SETUP, SIM_PH_BUILD, SIM_PH_SETTLE, SIM_PH_WALK, SIM_PH_FINISH,
       SIM_PHASES };

/** One --inject and what followed it (sim_inject.h; docs/simulator.md "Fault injection"). */
typedef struct {
    const char *spec;            /**< as given */
    double t_s;                  /**< when it began (simulation time) */
    const sim_fault_rec *first_fault; /**< the first FAULT frame at or after t_s, or NULL */
    double detect_s;             /**< first_fault's time - t_s */
    bool safe;                   /**< the machine reached its safe state at or after t_s */
    double safe_s;               /**< when, - t_s */
    double margin_at_stop_m;     /**< the stability margin when it did */
    double min_margin_after_m;   /**< the least margin from t_s to the end of the run */
    bool have_min_margin;        /**< walking after t_s, so min_margin_after_m is measured */
    bool fell_after;             /**< the machine fell at or after t_s */
    double fell_after_s;         /**< fell_t_s - t_s */
} sim_inject_result;

/** One --schedule entry after the first, and what the controller node made of it
 *  (docs/simulator.md "Schedules: changing speed and gait while walking"). */
typedef struct {
    double t_s;                  /**< commanded time T */
    const char *from, *to;       /**< gait names before and after */
    double from_tau_s, to_tau_s; /**< cycle times before and after */
    const char *kind;            /**< "speed" (SET_CYCLE) or "gait" (SELECT) */
    bool sent;                   /**< the operator sent it (the run lasted to T) */
    bool started;                /**< the controller node took the command */
    double started_s;            /**< when: speed: its new cycle time in the node; gait: the
                                      first CTRL_STATUS with the new gait (the switch); a
                                      refusal: its FAULT frame */
    bool completed;              /**< the new cycle / the new gait is in effect */
    double completed_s;          /**< when: speed: the first CTRL_STATUS of a new row after
                                      started_s; gait: the first CTRL_STATUS with the new gait
                                      and stage < 0x80 (the plan over, or the splice) */
    bool refused;                /**< the node refused it (FAULT BAD_CONFIG; it walks on) */
    const char *fault;           /**< the FAULT's name ("bad_config") */
    const char *reason;          /**< its reason (lm_ctrlnode_config_reason in lower case:
                                      "no_plan", "too_fast", ...) */
} sim_transition_result;

typedef struct {
    /* what was run */
    const char *gait;            /**< catalog name or the --gait-file path */
    int gait_id;
    const char *controller;
    const char *role;            /**< "both", "controller", "plant" */
    const char *bus;             /**< backend name: "in-process", "SocketCAN" */
    const char *machine;         /**< the description's name */
    const char *machine_file;    /**< its file (the built-in one: machines/quadruped.json) */
    int legs;
    double tau_s;                /**< commanded cycle time */
    double hip_speed_scale[SIM_MAX_LEGS];
    double transfer_speed_scale[SIM_MAX_LEGS]; /**< --transfer-speed-scale per leg */
    const char *hip_rate_profile; /**< --hip-rate-profile SPEC, or NULL */
    double hip_rate_min, hip_rate_max, hip_rate_mean; /**< r over the walk (1 without) */
    unsigned long seed;
    double step_s;
    int iterations;
    double control_period_s;
    double duration_s, settle_s; /**< --duration, --settle */
    bool realtime;
    uint64_t log_epoch_s;
    /* time */
    double sim_time_s;           /**< walking (from START) */
    double sim_total_s;
    double wall_time_s, realtime_factor, cpu_time_s, cpu_realtime_factor;
    /* the machine's walk (plant only) */
    bool have_plant;
    double distance_m, mean_speed_mps;
    double min_margin_m, min_margin_t_s;
    lm_row min_margin_row;
    bool fell;
    double fell_t_s;
    double stride_m;
    double beta;                 /**< mean duty factor of the commanded gait's legs */
    int cycles;
    double cycles_distance_m, predicted_distance_m, distance_ratio, observed_cycle_s;
    /* the bus */
    uint64_t frames;
    double bus_load;             /**< 0..1 of LM_CAN_BITRATE while walking */
    /* gait */
    const lm_gait *commanded;
    double commanded_s[LM_GAIT_MAX_ROWS];
    const lm_gait *observed;     /**< NULL: no complete cycle */
    double observed_s[LM_GAIT_MAX_ROWS];
    bool matches;
    int steady_cycles, matching_cycles;
    double simultaneous_s;       /**< observed rows shorter than this are passages (sim_metrics.h) */
    /* faults (the monitor's records) */
    const sim_fault_rec *faults;
    unsigned nfaults, faults_total, faults_walking;
    bool started;
    double start_s;
    unsigned operator_clear_faults;
    /* where the time goes */
    sim_time_split split;
    double phase_s[SIM_PHASES], phase_cpu_s[SIM_PHASES];
    sim_bench_results bench;
    sim_image_results image;     /**< --controller-image (present false without) */
    /* fault injection */
    const sim_inject_result *injections;
    int ninjections;
    /* --schedule */
    const char *schedule;        /**< SPEC, or NULL */
    const sim_transition_result *transitions;
    int ntransitions;
    double final_margin_m;       /**< the stability margin at the end of the run (plant) */
    /* frames the injected bus faults touched (sim_bus.h) */
    uint32_t inj_lost, inj_dropped, inj_garbage, inj_delayed, inj_delay_overflow;
    const char *interrupted;     /**< "SIGINT"/"SIGTERM": the run was stopped early, or NULL */
} sim_results;

/** The summary as one JSON object (caller cJSON_Delete()s it). */
cJSON *sim_report_json(const sim_results *r);

/** The summary as the text table. */
void sim_report_text(const sim_results *r, FILE *fp);

#endif /* HOST_SIM_REPORT_H */

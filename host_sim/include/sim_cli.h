/**
 * @file sim_cli.h
 * @brief host_sim's command line: options, parsing, --help.  Usage errors exit 2.
 */
#ifndef HOST_SIM_CLI_H
#define HOST_SIM_CLI_H

#include <stdbool.h>

#include <stdint.h>

#include "locomata/controller.h"
#include "sim_machine.h"

/* Defaults: --help prints these very values (tests/python/test_host_sim_defaults.py compares
 * the help with a run's --json summary). */
#define SIM_DEFAULT_GAIT "crawl"
/** The default gait on a six-legged machine (--machine hexapod): the ripple, connected and
 *  Markov, so every controller walks it (docs/simulator.md, "The hexapod"). */
#define SIM_DEFAULT_GAIT_HEXAPOD "hexapod_ripple"
#define SIM_DEFAULT_CONTROLLER LM_CTRL_SYNC
#define SIM_DEFAULT_CYCLE_S 6.0
#define SIM_DEFAULT_DURATION_S 60.0
#define SIM_DEFAULT_SETTLE_S 0.5
#define SIM_DEFAULT_SEED 1ul
#define SIM_DEFAULT_ITERATIONS 0
/** --step's range (its default is the machine description's sim_step_s) */
#define SIM_STEP_MIN_S 0.0001
#define SIM_STEP_MAX_S 0.02
/** The default control period: the physics step split into the fewest whole-microsecond
 *  ticks of at most this (docs/simulator.md "Control period"). */
#define SIM_DEFAULT_CONTROL_MAX_S 0.002
/** --time-every: the phases of every step are timed (docs/simulator.md "Where the time goes":
 *  the clock reads cost about 1 % of a step) */
#define SIM_DEFAULT_TIME_EVERY 1
#define SIM_DEFAULT_SPEED_SCALE 1.0
/** Log timestamps = this + simulation time (2023-11-14 22:13:20 UTC): a real epoch, so that
 *  can-utils' log2asc and other readers take the first frame as a date (at 0 log2asc treats
 *  the first second as "no start time yet"), and still the same for every run. */
#define SIM_DEFAULT_LOG_EPOCH_S 1700000000ull
/** The largest --log-epoch: epoch + any run shorter than 31 years fits candump's ten-digit
 *  seconds field. */
#define SIM_MAX_LOG_EPOCH_S 9000000000ull
/** The longest --duration, s (an hour of walking: about 1 GB of log). */
#define SIM_MAX_DURATION_S 3600.0
/** The largest --seed (ODE's dRandSetSeed takes an unsigned long; 32 bits everywhere). */
#define SIM_MAX_SEED 4294967295ull
/** --record-rate: samples per second of simulated time (default, range) */
#define SIM_DEFAULT_RECORD_RATE_HZ 50u
#define SIM_RECORD_RATE_MIN_HZ 10u
#define SIM_RECORD_RATE_MAX_HZ 1000u
/** Most --inject options. */
#define SIM_MAX_INJECT_OPTS 16

/** Which nodes this process runs. */
typedef enum {
    SIM_ROLE_BOTH = 0,       /**< controller and plant (default) */
    SIM_ROLE_CONTROLLER = 1, /**< the controller node (and the operator) only */
    SIM_ROLE_PLANT = 2       /**< the ODE machine and its leg nodes only */
} sim_role;

/** Everything the command line sets. */
typedef struct {
    const char *gait_name;       /**< --gait (NULL: the machine's default, sim_gaits_default) */
    const char *gait_file;       /**< --gait-file, or NULL */
    lm_ctrl_kind controller;     /**< --controller */
    double duration_s;           /**< --duration, simulated seconds of walking */
    double cycle_s;              /**< --cycle-time, seconds */
    bool cycle_given;            /**< --cycle-time was given */
    const char *schedule;        /**< --schedule SPEC, or NULL (sim_schedule.h) */
    const char *speed_scale_arg; /**< --hip-speed-scale as given (NULL: 1 for every leg) */
    double speed_scale[SIM_MAX_LEGS]; /**< its values per leg: sim_cli_speed_scale() */
    const char *transfer_scale_arg; /**< --transfer-speed-scale as given (NULL: 1 for every leg) */
    double transfer_scale[SIM_MAX_LEGS]; /**< its values per leg: sim_cli_speed_scale() */
    const char *rate_profile;    /**< --hip-rate-profile SPEC (NULL: none, r = 1; sim_rate.h) */
    unsigned long seed;          /**< --seed */
    const char *log_path;        /**< --log */
    uint64_t log_epoch_s;        /**< --log-epoch: log timestamps = this + simulation time */
    const char *machine_path;    /**< --machine NAME|FILE, NULL = the built-in quadruped */
    const char *can_iface;       /**< --can, NULL = in-process */
    sim_role role;               /**< --role */
    bool realtime;               /**< --realtime */
    bool json;                   /**< --json */
    bool list_gaits;             /**< --list-gaits */
    bool bench;                  /**< --bench: also time a bare-ODE replay */
    const char *trace_path;      /**< --trace, or NULL */
    const char *record_path;     /**< --record, or NULL (sim_record.h) */
    unsigned record_rate_hz;     /**< --record-rate: samples per simulated second */
    bool progress;               /**< live progress line (stderr is a TTY, not --no-progress) */
    double step_s;               /**< --step, physics step (0 until sim_cli_timing: the machine's) */
    int iterations;              /**< --iterations: 0 = dWorldStep, else QuickStep iterations */
    double control_s;            /**< --control-period: firmware and bus tick (divides step_s) */
    unsigned ticks_per_step;     /**< step_s / control_s, >= 1 */
    int time_every;              /**< --time-every: time the phases of every Nth step, 0 none */
    double settle_s;             /**< --settle, standing time before START */
    const char *controller_image; /**< --controller-image FILE, or NULL (sim_image.h) */
    bool image_no_hse;           /**< --image-no-hse: the emulated board has no crystal */
    double image_guard_s;        /**< --image-guard: a tick's frames reach the image's wire this
                                      long before its SysTick, s (default SIM_IMAGE_GUARD_US) */
    const char *inject[SIM_MAX_INJECT_OPTS]; /**< --inject SPEC, in order (sim_inject.h) */
    int ninject;
} sim_options;

/**
 * Parse argv.  Prints --help and exits 0; prints a usage error naming the option and exits 2
 * (under --json also as {"error": ...} on stdout, sim_err.h).
 */
void sim_cli_parse(int argc, char **argv, sim_options *o);

/**
 * Fill o->speed_scale and o->transfer_scale for a machine of `legs` legs from
 * --hip-speed-scale and --transfer-speed-scale (a usage error, exit 2, names a leg outside
 * 1..legs or a scale outside 0.05..20).
 */
void sim_cli_speed_scale(sim_options *o, int legs);

/**
 * The physics step and the control period, once the machine is known: --step, or the machine
 * description's sim_step_s (@p machine_step_s); --control-period, or the step split into the
 * fewest equal whole-microsecond ticks of at most SIM_DEFAULT_CONTROL_MAX_S.  A period that
 * does not divide the step, or a machine step outside --step's range, is a usage error.
 */
void sim_cli_timing(sim_options *o, double machine_step_s, const char *machine_name);

/**
 * With --controller-image: the control period as the image's step_period_us (a whole number
 * of ms, 1..20: its configuration page); anything else is a usage error naming
 * --control-period.  @return the period in us
 */
uint32_t sim_cli_image_period_us(const sim_options *o);

/** Print a usage error ("host_sim: ...") and exit 2. */
void sim_usage_error(const char *fmt, ...) __attribute__((format(printf, 1, 2), noreturn));

/** Name of a controller kind ("sync", ...). */
const char *sim_ctrl_name(lm_ctrl_kind k);

#endif /* HOST_SIM_CLI_H */

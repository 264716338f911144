/**
 * @file sim_machine.h
 * @brief The simulated machine as data: geometry, masses, joint limits, actuator speeds, sensor
 *        (h-bit) angles, leg count and leg placement, read from a JSON description
 *        (machines/quadruped.json is the default; it and machines/hexapod.json are built into
 *        host_sim as --machine quadruped|hexapod; --machine FILE reads another).  The same file is plain JSON in SI units (key suffixes _m, _kg, _s, _rad,
 *        _radps, _radps2, _nm, ...) so that other tools read it too.  docs/simulator.md
 *        ("Machine description") lists every field and gives each number's reason.
 *
 * A second machine is a second description: nothing in host_sim assumes four legs; the number
 * of legs is the description's (at most SIM_MAX_LEGS).
 */
#ifndef HOST_SIM_MACHINE_H
#define HOST_SIM_MACHINE_H

#include <stddef.h>

#include "locomata/gait.h"

/** Most legs a machine description may have (a gait's most legs). */
#define SIM_MAX_LEGS ((int)LM_GAIT_MAX_LEGS)

/** Where a leg is mounted. */
typedef struct {
    char name[16];     /**< "LF", ... (for messages and docs) */
    double hip_x_m;    /**< hip position, forward of the hips' midpoint */
    double hip_y_m;    /**< hip position, left of the hips' midpoint */
} sim_leg_mount;

/** A machine description (SI units).  JSON field in brackets. */
typedef struct {
    char name[64];                    /**< [name] */
    int legs;                         /**< number of [legs], 1..SIM_MAX_LEGS; leg i+1 = leg[i] */
    sim_leg_mount leg[SIM_MAX_LEGS];  /**< [legs][i].name, .hip_x_m, .hip_y_m */
    double torso_len_m, torso_width_m, torso_height_m, torso_mass_kg; /**< [torso] */
    double com_ahead_m;               /**< [torso.com_ahead_of_hips_m]: torso centre of mass ahead of the hips' midpoint */
    double thigh_len_m, thigh_radius_m, thigh_mass_kg; /**< [thigh] capsule */
    double shank_len_m, shank_radius_m, shank_mass_kg; /**< [shank] capsule */
    double foot_radius_m, foot_mass_kg;               /**< [foot] sphere, mass lumped at the shank's end */
    double switch_travel_m;           /**< [foot.switch_travel_m]: foot switch plunger closes within this distance of the ground */
    double contact_debounce_s;        /**< [foot.switch_debounce_s] */
    double foot_k_n_per_m, foot_c_ns_per_m; /**< [foot.pad_stiffness_n_per_m, pad_damping_ns_per_m]: compliant pad */
    double mu;                        /**< [foot.friction_mu]: Coulomb friction, foot/ground */
    double cam_knee_rad;              /**< [cam.disengaged_knee_rad]: knee flexion at which the cam is fully disengaged */
    double cam_dead_rad;              /**< [cam.dead_knee_rad]: the cam stays fully engaged up to this knee flexion */
    double cam_lift_m;                /**< [cam.lift_m]: foot lift latch */
    double cam_lift_rad;              /**< [cam.lift_fade_hip_rad]: hip travel the lift fades out over once released */
    double cam_latch_rad;             /**< [cam.latch_knee_rad]: a knee flexed past this sets the lift latch */
    double hip_fwd_limit_rad;         /**< [hip.forward_limit_rad]: forward mechanical stop (negative) */
    double hip_rear_limit_rad;        /**< [hip.rear_limit_rad]: rearward mechanical stop (positive) */
    double hip_h1_rad, hip_h3_rad;    /**< [hip.h1_rad, h3_rad]: h1 and h3 thresholds; h2 is per leg, from the gait */
    double h2_margin_rad;             /**< [hip.h2_margin_rad]: h2 placed this much behind its kinematic position */
    double hip_rest_rad;              /**< [hip.swing_rest_rad]: the swing ends here: just past h1, before the stop */
    double hip_fwd_speed_rad_s;       /**< [hip.forward_speed_radps]: transfer (FORWARD) speed at scale 1 */
    double hip_accel_rad_s2;          /**< [hip.swing_accel_radps2]: acceleration limit of the swing */
    double hip_decel_rad_s2;          /**< [hip.swing_decel_radps2]: deceleration into the rest angle */
    double hip_torque_nm;             /**< [hip.torque_nm] */
    double knee_raised_rad;           /**< [knee.raised_rad]: where a raise ends (the stop sits overtravel_rad beyond) */
    double knee_switch_rad;           /**< [knee.raised_switch_rad]: the "raised" switch closes this far below raised_rad */
    double knee_lowered_switch_rad;   /**< [knee.lowered_switch_rad]: the "lowered" switch closes below this flexion */
    double knee_overtravel_rad;       /**< [knee.overtravel_rad]: both stops sit this far beyond straight and raised_rad */
    double knee_speed_rad_s;          /**< [knee.speed_radps] */
    double knee_decel_rad_s2;         /**< [knee.decel_radps2]: deceleration into its targets */
    double knee_torque_nm;            /**< [knee.torque_nm]: the motor's torque limit while it drives */
    double knee_hold_torque_nm;       /**< [knee.hold_torque_nm]: the torque limit of a locked knee */
    double hold_gain_per_s;           /**< [hold_gain_per_s]: locked = motor velocity -gain * (angle - held angle) */
    double sim_step_s;                /**< [sim_step_s]: host_sim's default --step for this machine:
                                           the largest step at which its walking gaits keep
                                           issue 12's bounds against a 0.5 ms step */
    double min_support_legs;          /**< [min_support_legs]: the fewest feet down a row of a gait may
                                           have on this machine, a whole number 0..legs (3: it walks
                                           statically; lm_ctrlnode_config.min_support_legs) */
} sim_machine;

/** The default description's file name, for messages ("machines/quadruped.json"). */
extern const char sim_machine_default_path[];

/**
 * The file a --machine argument stands for: a built-in name ("quadruped", "hexapod") gives
 * the file it was built from ("machines/hexapod.json"), NULL the default's, anything else is
 * a file name and returned as it is.
 */
const char *sim_machine_file(const char *arg);

/** The built-in names, for help and messages: "quadruped, hexapod". */
const char *sim_machine_builtin_names(void);

/**
 * Read a machine description from JSON text.  Every field is required, unknown fields are
 * refused (a misspelt key is an error, not a silently kept default).
 * @param path  the file name used in messages
 * @param err   receives "PATH: line N: not valid JSON" or "PATH: field 'hip.h1_rad': ..."
 * @return 0, or -1 with *err set
 */
int sim_machine_parse(const char *path, const char *text, sim_machine *m, char *err,
                      size_t err_size);

/**
 * Read a description: NULL is the default (quadruped), a built-in name ("quadruped",
 * "hexapod": machines/NAME.json as built into the binary) that one, anything else a file.
 * A built-in name wins over a file of the same name in the current directory (write
 * ./hexapod for the file).  @return 0, or -1 with *err set.
 */
int sim_machine_load(const char *path, sim_machine *m, char *err, size_t err_size);

/** Total mass, kg. */
double sim_machine_mass_kg(const sim_machine *m);

/** Standing height of the hips above the feet's lowest point: thigh + shank + foot radius. */
double sim_machine_leg_reach_m(const sim_machine *m);

#endif /* HOST_SIM_MACHINE_H */

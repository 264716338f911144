/**
 * @file sim_gaits.h
 * @brief Which gait a run walks: a firmware catalog gait by name (--gait) or a table from a
 *        file (--gait-file, sim_gaitfile.h) matched against the catalog; and --list-gaits.
 */
#ifndef HOST_SIM_GAITS_H
#define HOST_SIM_GAITS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "locomata/controller.h"
#include "locomata/gait.h"
#include "sim_machine.h"

typedef struct {
    lm_gait gait;        /**< canonical commanded table */
    int id;              /**< catalog id, or LM_CTRLNODE_GAIT_CUSTOM */
    bool custom;         /**< a --gait-file table not in the catalog */
    const char *label;   /**< catalog name, or the file name */
} sim_gait_choice;

/**
 * The gait a run walks without --gait/--gait-file on machine m: SIM_DEFAULT_GAIT ("crawl")
 * with four legs, SIM_DEFAULT_GAIT_HEXAPOD ("hexapod_ripple") with six, otherwise the first
 * catalog gait with m's number of legs; NULL if there is none.
 */
const char *sim_gaits_default(const sim_machine *m);

/**
 * Choose the gait: from `file` if not NULL, else the catalog gait `name`; it must have the
 * machine's number of legs, and its cycle of Σt ticks must fit the controller node at cycle
 * time cycle_s (a tick of at least 1 us; for a custom table, also at the node's boot tick of
 * LM_CTRLNODE_DEFAULT_TICK_US).  A usage error (unknown name, bad file, wrong leg count
 * naming the gait and the machine, too many ticks, naming the field) exits 2; the messages
 * point at `host_sim --list-gaits --machine MACHINE_ARG` (machine_arg NULL: the default).
 */
void sim_gaits_choose(const char *name, const char *file, const sim_machine *m,
                      const char *machine_arg, double cycle_s, sim_gait_choice *out);

/**
 * Would the firmware's controller `kind` take gait g at cycle_us?  Asks the controller's own
 * init (lm_shiftreg_init, lm_comb_init with lm_comb_why, lm_async_init with its where) in
 * scratch storage, as the controller node does at SELECT.
 * @param why receives the reason in words when refused: "it is not Markov (Definition 15):
 *            state 0000 has two predecessors, 1000 and 0001 ...", "it is not connected
 *            (Definition 14): row 1 ... ", "no sensor position: when leg 2 lands ..."
 * @return 0 if the controller takes the gait, -1 if it refuses it
 */
int sim_gaits_refusal(const lm_gait *g, lm_ctrl_kind kind, uint32_t cycle_us, char *why,
                      size_t why_size);

/**
 * Can the machine stand on every row of gait g?  A row with fewer feet down than the machine's
 * min_support_legs (lm_gait_min_support) is refused by its controller node at init and SELECT.
 * @param why receives "row 0 0110 has 2 feet down; the machine 'quadruped' walks statically
 *            and stands on at least 3 (...)" when not
 * @return 0 if it can, -1 if not
 */
int sim_gaits_support_refusal(const lm_gait *g, const sim_machine *mach, char *why,
                              size_t why_size);

/**
 * Refuse before the walk: if controller `kind` would refuse the chosen gait, a usage error
 * naming the controller, the gait and the reason (sim_gaits_refusal) exits 2.
 */
void sim_gaits_check_controller(const sim_gait_choice *g, lm_ctrl_kind kind, double cycle_s);

/**
 * Print the catalog gaits with machine m's number of legs (a table, or a JSON array whose
 * items carry id, name, source, legs, matrix, durations, connected, markov, controllers =
 * the controllers that take the gait at cycle_s, refused = {controller: reason}).
 */
void sim_gaits_list(bool json, const sim_machine *m, double cycle_s);

#endif /* HOST_SIM_GAITS_H */

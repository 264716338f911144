/**
 * @file sim_gaits.h
 * @brief Which gait a run walks: a firmware catalog gait by name (--gait) or a table from a
 *        file (--gait-file, sim_gaitfile.h) matched against the catalog; and --list-gaits.
 */
#ifndef HOST_SIM_GAITS_H
#define HOST_SIM_GAITS_H

#include <stdbool.h>

#include "locomata/gait.h"

typedef struct {
    lm_gait gait;        /**< canonical commanded table */
    int id;              /**< catalog id, or LM_CTRLNODE_GAIT_CUSTOM */
    bool custom;         /**< a --gait-file table not in the catalog */
    const char *label;   /**< catalog name, or the file name */
} sim_gait_choice;

/**
 * Choose the gait: from `file` if not NULL, else the catalog gait `name`; it must have `legs`
 * legs, and its cycle of Σt ticks must fit the controller node at cycle time cycle_s (a tick
 * of at least 1 us; for a custom table, also at the node's boot tick of
 * LM_CTRLNODE_DEFAULT_TICK_US).  A usage error (unknown name, bad file, wrong leg count, too
 * many ticks, naming the field) exits 2.
 */
void sim_gaits_choose(const char *name, const char *file, int legs, double cycle_s,
                      sim_gait_choice *out);

/** Print the catalog (a table, or a JSON array). */
void sim_gaits_list(bool json);

#endif /* HOST_SIM_GAITS_H */

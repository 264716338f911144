/**
 * @file sim_gaitfile.h
 * @brief Read a gait from a JSON file (cJSON): {G, t} as "matrix" + "durations", or a gait
 *        formula as "beta" + "phi" (+ optional "tau"), numbers as integers or "p/q" strings —
 *        the objects `locomata theory convert --json` prints.  The table is validated by the
 *        firmware's theory core and returned in canonical form.
 */
#ifndef HOST_SIM_GAITFILE_H
#define HOST_SIM_GAITFILE_H

#include <stddef.h>

#include "locomata/gait.h"

/**
 * @param err  receives a message naming the file and the line or field at fault
 * @return 0, or -1 with *err set
 */
int sim_gaitfile_read(const char *path, lm_gait *out, char *err, size_t err_size);

/**
 * As sim_gaitfile_read(); *ticks_field (if not NULL) names the field that fixes the number of
 * ticks in a cycle ("durations", "tau", or "beta'/'phi" when tau is absent), for messages.
 * A repeated key (at any depth) is an error naming it; a file with both forms ('matrix' and
 * 'beta') must give the same gait in both.
 */
int sim_gaitfile_read_ticks(const char *path, lm_gait *out, const char **ticks_field, char *err,
                            size_t err_size);

#endif /* HOST_SIM_GAITFILE_H */

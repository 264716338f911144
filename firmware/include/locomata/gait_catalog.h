/**
 * @file gait_catalog.h
 * @brief The named gaits built into the firmware (generated from the Python catalog,
 *        tools/locomata/data/catalog.json, by scripts/gen_catalog_c.py; a test keeps the
 *        two identical).  Ids are the wire values of CTRL_CMD's gait_id.
 */
#ifndef LOCOMATA_GAIT_CATALOG_H
#define LOCOMATA_GAIT_CATALOG_H

#include <stdint.h>

#include "locomata/gait.h"

#ifdef __cplusplus
extern "C" {
#endif

/** One catalog entry: a canonical gait realization with integer durations. */
typedef struct {
    const char *name;     /**< short identifier, e.g. "crawl" */
    const char *source;   /**< where it comes from, e.g. "McGhee 1968, Fig. 1"; "" in a build
                               with -DLM_GAIT_CATALOG_NO_SOURCES (the STM32F042 image) */
    lm_gait gait;         /**< canonical {G, t} */
} lm_gait_catalog_entry;

/** Number of entries; ids are 0..count-1. */
uint8_t lm_gait_catalog_count(void);

/** Entry `id`, or NULL when id >= count. */
const lm_gait_catalog_entry *lm_gait_catalog_get(uint8_t id);

/** Id of the entry called `name` (exact match), or -1. */
int lm_gait_catalog_find(const char *name);

#ifdef __cplusplus
}
#endif

#endif /* LOCOMATA_GAIT_CATALOG_H */

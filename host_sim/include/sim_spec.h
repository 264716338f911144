/**
 * @file sim_spec.h
 * @brief What the parsers of host_sim's option specs share (--inject, --hip-rate-profile):
 *        the error message "OPTION 'SPEC': ..." and the plain decimal numbers they take.
 */
#ifndef HOST_SIM_SPEC_H
#define HOST_SIM_SPEC_H

#include <stddef.h>

/** The spec being parsed and where its error goes. */
typedef struct {
    const char *option; /**< e.g. "--inject" */
    const char *spec;   /**< the spec as given */
    char *err;          /**< the message, "OPTION 'SPEC': ..." */
    size_t size;        /**< sizeof the err buffer */
} sim_spec_ctx;

/** Write "OPTION 'SPEC': " and the formatted message into c->err; returns -1. */
int sim_spec_bad(const sim_spec_ctx *c, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/**
 * A plain decimal number: digits, one optional '.', an optional exponent; no sign, no
 * spaces, no nan/inf (strtod alone accepts " 5", "+5", "nan", "0x10"), within lo..hi.
 * `what` names the field in the message ("WHAT 'V' is not a number", "WHAT V is outside
 * LO..HI").
 * @return 0 with *out set, or -1 with the message in c->err.
 */
int sim_spec_number(const sim_spec_ctx *c, const char *what, const char *v, double lo, double hi,
                    double *out);

#endif /* HOST_SIM_SPEC_H */

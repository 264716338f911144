/**
 * @file sim_err.h
 * @brief How host_sim reports an error: "host_sim: MESSAGE" on stderr and, under --json, also
 *        one JSON object {"error": "MESSAGE"} on stdout (the project's convention for every
 *        exit status but 0), so a program reading stdout learns why there is no summary.
 */
#ifndef HOST_SIM_ERR_H
#define HOST_SIM_ERR_H

#include <stdbool.h>

/** Under --json, errors are also printed as JSON on stdout (sim_exit). */
void sim_err_json(bool on);

/** Print "host_sim: MESSAGE" on stderr; the first message is kept for sim_exit's JSON. */
void sim_err(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/** Print more lines on stderr only (hints that are not part of the error's message). */
void sim_err_hint(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/**
 * Exit with `status`.  Status != 0 under --json: first print {"error": the first message
 * given to sim_err (or a generic one naming the status)} on stdout.
 */
void sim_exit(int status) __attribute__((noreturn));

/** sim_err + sim_exit. */
void sim_fail(int status, const char *fmt, ...) __attribute__((format(printf, 2, 3), noreturn));

#endif /* HOST_SIM_ERR_H */

/**
 * @file sim_jsonfile.h
 * @brief The JSON files host_sim reads (gait files, machine descriptions): read whole, parsed
 *        with cJSON, every error a message "PATH: ..." naming the line or the key.
 */
#ifndef SIM_JSONFILE_H
#define SIM_JSONFILE_H

#include <stddef.h>

#include <cjson/cJSON.h>

/** Where a message goes: the file's path (its prefix) and the caller's buffer. */
typedef struct {
    const char *path; /**< the file's name as the user gave it */
    char *err;        /**< message buffer ("PATH: what"), always NUL-terminated */
    size_t size;      /**< size of err, bytes (> 0) */
} sim_jsonfile_ctx;

/** Write "PATH: <fmt...>" to c->err; returns -1 (so callers can `return sim_jsonfile_fail(...)`). */
int sim_jsonfile_fail(const sim_jsonfile_ctx *c, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/**
 * Read the file c->path whole (at most max_bytes) into a malloc'd NUL-terminated text.
 * `what` names the expected content in the too-large message ("a gait file").
 * @retval 0  *text holds the file (free() it)
 * @retval -1 cannot open or read it, larger than max_bytes, or it holds a NUL byte (message in c->err)
 */
int sim_jsonfile_read(const sim_jsonfile_ctx *c, size_t max_bytes, const char *what, char **text);

/**
 * Parse text as one JSON object and refuse a key that appears twice in any object (cJSON keeps
 * both, and GetObjectItem would silently take the first) or more than max_members members in one
 * object or array.
 * @retval 0  *root is the object (cJSON_Delete() it)
 * @retval -1 not valid JSON ("line N: not valid JSON"), not an object (`not_object` is the
 *            message), or a repeated key ("key 'K' appears more than once")
 */
int sim_jsonfile_parse(const sim_jsonfile_ctx *c, const char *text, int max_members,
                       const char *not_object, cJSON **root);

#endif

/* The JSON files host_sim reads (sim_jsonfile.h): one reader, one parser, one way to fail. */
#define _POSIX_C_SOURCE 200809L
#include "sim_jsonfile.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int sim_jsonfile_fail(const sim_jsonfile_ctx *c, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int n = snprintf(c->err, c->size, "%s: ", c->path);
    if (n > 0 && (size_t)n < c->size) {
        vsnprintf(c->err + n, c->size - (size_t)n, fmt, ap);
    }
    va_end(ap);
    return -1;
}

int sim_jsonfile_read(const sim_jsonfile_ctx *c, size_t max_bytes, const char *what, char **text)
{
    *text = NULL;
    FILE *fp = fopen(c->path, "rb");
    if (fp == NULL) {
        return sim_jsonfile_fail(c, "cannot open: %s", strerror(errno));
    }
    char *buf = NULL;
    size_t len = 0, cap = 0;
    int rc = 0;
    for (;;) {
        if (len + 4096 + 1 > cap) {
            cap = cap ? 2 * cap : 8192;
            char *t = realloc(buf, cap);
            if (t == NULL) {
                rc = sim_jsonfile_fail(c, "out of memory");
                break;
            }
            buf = t;
        }
        size_t n = fread(buf + len, 1, 4096, fp);
        len += n;
        if (len > max_bytes) {
            rc = sim_jsonfile_fail(c, "larger than %zu bytes: not %s", max_bytes, what);
            break;
        }
        if (n < 4096) {
            if (ferror(fp)) {
                rc = sim_jsonfile_fail(c, "read error");
            }
            break;
        }
    }
    fclose(fp);
    if (rc == 0 && memchr(buf, '\0', len) != NULL) {
        rc = sim_jsonfile_fail(c, "contains a NUL byte: not a JSON text");
    }
    if (rc != 0) {
        free(buf);
        return rc;
    }
    buf[len] = '\0';
    *text = buf;
    return 0;
}

static int line_of(const char *text, const char *at)
{
    int line = 1;
    for (const char *p = text; p < at && *p; p++) {
        line += *p == '\n';
    }
    return line;
}

/* a repeated key is an error naming it, at any depth */
static int check_members(const sim_jsonfile_ctx *c, const cJSON *obj, int max_members)
{
    int n = 0;
    for (const cJSON *a = obj->child; a != NULL; a = a->next) {
        if (++n > max_members) {
            return sim_jsonfile_fail(c, "more than %d members in one object or array", max_members);
        }
        if (cJSON_IsObject(obj) && a->string != NULL) {
            for (const cJSON *b = a->next; b != NULL; b = b->next) {
                if (b->string != NULL && strcmp(a->string, b->string) == 0) {
                    return sim_jsonfile_fail(c, "key '%s' appears more than once", a->string);
                }
            }
        }
        if ((cJSON_IsObject(a) || cJSON_IsArray(a)) && check_members(c, a, max_members) != 0) {
            return -1;
        }
    }
    return 0;
}

/* cJSON turns the escape \u0000 into a NUL inside its C string, which then ends the string
 * early: "1\u00000" would read as "1", a silently different value.  Backslashes appear only
 * inside JSON strings, each starting one escape; refuse the NUL escape by its line. */
static int check_no_nul_escape(const sim_jsonfile_ctx *c, const char *text)
{
    for (const char *p = text; *p != '\0'; p++) {
        if (*p != '\\') {
            continue;
        }
        if (p[1] == 'u' && p[2] == '0' && p[3] == '0' && p[4] == '0' && p[5] == '0') {
            return sim_jsonfile_fail(c, "line %d: a string holds \\u0000 (NUL)", line_of(text, p));
        }
        if (p[1] != '\0') {
            p++; /* the escaped character, e.g. the second backslash of "\\\\" */
        }
    }
    return 0;
}

int sim_jsonfile_parse(const sim_jsonfile_ctx *c, const char *text, int max_members,
                       const char *not_object, cJSON **root)
{
    *root = NULL;
    if (check_no_nul_escape(c, text) != 0) {
        return -1;
    }
    const char *end = NULL;
    *root = cJSON_ParseWithOpts(text, &end, 1);
    if (*root == NULL) {
        const char *at = cJSON_GetErrorPtr();
        return sim_jsonfile_fail(c, "line %d: not valid JSON", at ? line_of(text, at) : 1);
    }
    int rc = 0;
    if (!cJSON_IsObject(*root)) {
        rc = sim_jsonfile_fail(c, "%s", not_object);
    } else {
        rc = check_members(c, *root, max_members);
    }
    if (rc != 0) {
        cJSON_Delete(*root);
        *root = NULL;
    }
    return rc;
}

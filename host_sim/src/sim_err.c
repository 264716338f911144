/* Errors: stderr, and under --json the same message as a JSON object on stdout. */
#include "sim_err.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

#include <cjson/cJSON.h>

static bool json_mode;
static char first[1024];
static bool have_first;

void sim_err_json(bool on)
{
    json_mode = on;
}

static void vrecord(const char *fmt, va_list ap)
{
    va_list copy;
    va_copy(copy, ap);
    if (!have_first) {
        vsnprintf(first, sizeof first, fmt, copy);
        have_first = true;
    }
    va_end(copy);
    fputs("host_sim: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
}

void sim_err(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vrecord(fmt, ap);
    va_end(ap);
}

void sim_err_hint(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
}

void sim_exit(int status)
{
    if (status != 0 && json_mode) {
        char generic[64];
        snprintf(generic, sizeof generic, "exit status %d", status);
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "error", have_first ? first : generic);
        cJSON_AddNumberToObject(o, "exit_status", status);
        char *s = cJSON_Print(o);
        if (s != NULL) {
            fflush(stdout);
            printf("%s\n", s);
            free(s);
        }
        cJSON_Delete(o);
    }
    fflush(stdout);
    exit(status);
}

void sim_fail(int status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vrecord(fmt, ap);
    va_end(ap);
    sim_exit(status);
}

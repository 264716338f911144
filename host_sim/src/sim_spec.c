/* The spec parsers' shared error message and number syntax (sim_spec.h). */
#include "sim_spec.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>

int sim_spec_bad(const sim_spec_ctx *c, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int n = snprintf(c->err, c->size, "%s '%s': ", c->option, c->spec);
    if (n > 0 && (size_t)n < c->size) {
        vsnprintf(c->err + n, c->size - (size_t)n, fmt, ap);
    }
    va_end(ap);
    return -1;
}

static const char *digits_end(const char *p, bool *digits)
{
    while (*p >= '0' && *p <= '9') {
        p++;
        *digits = true;
    }
    return p;
}

int sim_spec_number(const sim_spec_ctx *c, const char *what, const char *v, double lo, double hi,
                    double *out)
{
    bool digits = false;
    const char *p = digits_end(v, &digits);
    if (*p == '.') {
        p = digits_end(p + 1, &digits);
    }
    if (digits && (*p == 'e' || *p == 'E')) {
        p++;
        if (*p == '-' || *p == '+') {
            p++;
        }
        bool exp_digits = false;
        p = digits_end(p, &exp_digits);
        digits = exp_digits;
    }
    if (!digits || *p != '\0') {
        return sim_spec_bad(c, "%s '%s' is not a number", what, v);
    }
    errno = 0;
    double x = strtod(v, NULL);
    if (errno != 0 || !isfinite(x) || x < lo || x > hi) {
        return sim_spec_bad(c, "%s %s is outside %g..%g", what, v, lo, hi);
    }
    *out = x;
    return 0;
}

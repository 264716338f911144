/* Output files: whole lines, checked writes, temporary file + rename (sim_out.h). */
#define _POSIX_C_SOURCE 200809L
#include "sim_out.h"

#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* Temporary files still open: removed at exit (an error exit anywhere, sim_exit()). */
#define MAX_OUTS 4
static sim_out *outs[MAX_OUTS];
static bool cleanup_registered;

static void cleanup(void)
{
    for (int i = 0; i < MAX_OUTS; i++) {
        if (outs[i] != NULL && outs[i]->tmp_path != NULL) {
            unlink(outs[i]->tmp_path);
        }
    }
}

static void forget(sim_out *o)
{
    for (int i = 0; i < MAX_OUTS; i++) {
        if (outs[i] == o) {
            outs[i] = NULL;
        }
    }
}

int sim_out_open(sim_out *o, const char *what, const char *path, char *msg, size_t size)
{
    memset(o, 0, sizeof *o);
    o->what = what;
    o->path = path;
    o->fd = -1;
    struct stat st;
    bool direct = stat(path, &st) == 0 && !S_ISREG(st.st_mode);
    if (direct) {
        if (S_ISDIR(st.st_mode)) {
            snprintf(msg, size, "%s %s: cannot create: Is a directory", what, path);
            return -1;
        }
        o->fd = open(path, O_WRONLY | O_TRUNC | O_CLOEXEC);
        if (o->fd < 0) {
            snprintf(msg, size, "%s %s: cannot create: %s", what, path, strerror(errno));
            return -1;
        }
    } else {
        size_t n = strlen(path) + sizeof ".tmp.XXXXXX";
        o->tmp_path = malloc(n);
        if (o->tmp_path == NULL) {
            snprintf(msg, size, "%s %s: out of memory", what, path);
            return -1;
        }
        snprintf(o->tmp_path, n, "%s.tmp.XXXXXX", path);
        o->fd = mkstemp(o->tmp_path);
        if (o->fd < 0) {
            int e = errno;
            free(o->tmp_path);
            o->tmp_path = NULL;
            snprintf(msg, size, "%s %s: cannot create: %s", what, path, strerror(e));
            return -1;
        }
        /* the mode a plain open(O_CREAT, 0666) would give, not mkstemp's 0600 */
        mode_t um = umask(0);
        umask(um);
        (void)fchmod(o->fd, (mode_t)(0666 & ~um));
        if (!cleanup_registered) {
            atexit(cleanup);
            cleanup_registered = true;
        }
        for (int i = 0; i < MAX_OUTS; i++) {
            if (outs[i] == NULL) {
                outs[i] = o;
                break;
            }
        }
    }
    o->open = true;
    return 0;
}

/* Write n bytes at p whole (retrying after EINTR and short writes); a failure is kept in o. */
static int write_bytes(sim_out *o, const char *p, size_t n)
{
    size_t off = 0;
    while (off < n) {
        ssize_t w = write(o->fd, p + off, n - off);
        if (w < 0 && errno == EINTR) {
            continue;
        }
        if (w <= 0) {
            o->failed = true;
            o->err = w < 0 ? errno : EIO;
            return -1;
        }
        off += (size_t)w;
    }
    return 0;
}

static int write_all(sim_out *o)
{
    if (write_bytes(o, o->buf, o->pending) != 0) {
        return -1;
    }
    o->pending = 0;
    return 0;
}

int sim_out_line(sim_out *o, const char *line, size_t n)
{
    if (o->failed) {
        return -1;
    }
    if (o->pending + n > sizeof o->buf && write_all(o) != 0) {
        return -1;
    }
    if (n > sizeof o->buf) {
        /* a line longer than the buffer (a --record sample with many events): written
         * directly, after what was buffered, so the file still gets whole lines */
        return write_bytes(o, line, n);
    }
    memcpy(o->buf + o->pending, line, n);
    o->pending += n;
    return 0;
}

int sim_out_printf(sim_out *o, const char *fmt, ...)
{
    char line[2048];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    if (n < 0 || (size_t)n >= sizeof line) {
        o->failed = true;
        o->err = EINVAL;
        return -1;
    }
    return sim_out_line(o, line, (size_t)n);
}

int sim_out_close(sim_out *o, bool keep, char *msg, size_t size)
{
    if (!o->open) {
        return 0;
    }
    o->open = false;
    int rc = 0;
    if (keep && !o->failed) {
        (void)write_all(o);
    }
    if (o->failed) {
        snprintf(msg, size, "%s %s: write failed: %s", o->what, o->path, strerror(o->err));
        rc = -1;
    }
    if (close(o->fd) != 0 && rc == 0 && keep) {
        snprintf(msg, size, "%s %s: close failed: %s", o->what, o->path, strerror(errno));
        rc = -1;
    }
    o->fd = -1;
    if (o->tmp_path != NULL) {
        if (keep && rc == 0) {
            if (rename(o->tmp_path, o->path) != 0) {
                snprintf(msg, size, "%s %s: cannot rename %s to it: %s", o->what, o->path,
                         o->tmp_path, strerror(errno));
                rc = -1;
                unlink(o->tmp_path);
            }
        } else {
            unlink(o->tmp_path);
        }
        forget(o);
        free(o->tmp_path);
        o->tmp_path = NULL;
    }
    return rc;
}

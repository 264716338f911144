/**
 * libFuzzer harness: host_sim's gait-file reader (host_sim/src/sim_gaitfile.c, cJSON), fed
 * the input as the file's bytes through a memfd (the reader takes a path: it is called as
 * host_sim calls it, unchanged).
 *
 * Checks: no crash, no sanitizer report, no leak (LeakSanitizer is on); an accepted file gives
 * a gait the firmware's theory core validates and that is already canonical (canonical form is
 * idempotent); every rejection returns -1 with a message that starts with the file's name and
 * ": ", is NUL-terminated inside the buffer and prints no NULL string; the same rejection into a
 * 24-byte buffer is truncated, never overrun (ASan guards the buffer).
 */
#define _GNU_SOURCE
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include "fuzz_support.h"
#include "locomata/gait.h"
#include "sim_gaitfile.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static int fd = -1;
static char path[64];

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (fd < 0) {
        fd = memfd_create("gaitfile", 0);
        FZ_CHECK(fd >= 0);
        snprintf(path, sizeof path, "/proc/self/fd/%d", fd);
    }
    FZ_CHECK(ftruncate(fd, 0) == 0);
    size_t done = 0;
    while (done < size) {
        ssize_t n = pwrite(fd, data + done, size - done, (off_t)done);
        FZ_CHECK(n > 0);
        done += (size_t)n;
    }
    lm_gait g;
    memset(&g, 0xA5, sizeof g);
    char err[512];
    memset(err, 'x', sizeof err);
    int rc = sim_gaitfile_read(path, &g, err, sizeof err);
    if (rc == 0) {
        FZ_CHECK(g.legs >= 1u && g.legs <= LM_GAIT_MAX_LEGS);
        FZ_CHECK(g.rows >= 1u && g.rows <= LM_GAIT_MAX_ROWS);
        FZ_CHECK(lm_gait_validate(&g, NULL) == LM_OK);
        lm_gait c;
        FZ_CHECK(lm_gait_canonicalize(&g, &c) == LM_OK);
        FZ_CHECK(c.legs == g.legs && c.rows == g.rows);
        for (unsigned r = 0; r < g.rows; r++) {
            FZ_CHECK(c.row[r] == g.row[r] && c.duration[r] == g.duration[r]);
        }
        return 0;
    }
    FZ_CHECK(rc == -1);
    size_t len = strnlen(err, sizeof err);
    FZ_CHECK(len < sizeof err);
    size_t plen = strlen(path);
    FZ_CHECK(len > plen + 2u);
    FZ_CHECK(strncmp(err, path, plen) == 0 && err[plen] == ':' && err[plen + 1u] == ' ');
    /* no NULL string printed (unless the file itself holds the text "(null)") */
    FZ_CHECK(strstr(err, "(null)") == NULL || memmem(data, size, "(null)", 6) != NULL);
    /* the same rejection into a small buffer: truncated inside it */
    char *small = malloc(24);
    FZ_CHECK(small != NULL);
    FZ_CHECK(sim_gaitfile_read(path, &g, small, 24) == -1);
    FZ_CHECK(strnlen(small, 24) < 24u);
    free(small);
    return 0;
}

/*
 * locomata._candump — the candump -l line scanner behind locomata.readers.candump.
 *
 * One pass over the text, every byte read once: each line is parsed against the strict
 * pattern (locomata.readers.candump; STRICT in tests/fuzz/candump_numpy.py is the same as a
 * regular expression)
 *
 *     "(" SECONDS "." MICROS ")" " " CHANNEL " " ID "#" DATA [" " R|r|T|t]
 *
 * SECONDS 1-10 decimal digits (a 10-digit value starts with 0-3), MICROS 6 digits, CHANNEL
 * 1-16 bytes 0x21-0x7E, ID 3 hex digits, DATA 0-8 bytes as hex pairs.  A line that is not
 * strict (anything else: remote, error, extended or FD frames, odd spacing, non-ASCII bytes,
 * garbage) is only delimited; the caller hands it to python-can, so both readers accept and
 * reject the same lines.  Lines end at LF, CRLF or a lone CR (python-can reads text with
 * universal newlines); empty lines are skipped but counted in the line numbers.
 *
 * The numpy scanner tests/fuzz/candump_numpy.py, this one's test oracle, computes the same
 * arrays (tests and make scanner-asan compare the two on mutated and random lines); this one
 * is about three times faster (on a 1,000,000-line log about 50 ms with its arrays, against
 * about 140 ms).
 *
 * Python API (buffers are numpy arrays allocated by the caller, see
 * locomata.readers.candump.scan_c):
 *     breaks(text) -> int            number of LF and CR bytes (bounds the line count)
 *     scan(text, wanted, s, e, ok, want, fid, nbytes, t_us, word, counts, lineno)
 *         -> (lines, nonempty)
 */
#define PY_SSIZE_T_CLEAN
/* Python.h redeclares some of its own functions (3.11); everything else is checked. */
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wredundant-decls"
#include <Python.h>
#pragma GCC diagnostic pop

#include <stddef.h>
#include <stdint.h>
#include <string.h>

/* Value of a hex digit, or -1. */
static int8_t hex_value[256];

static void init_tables(void)
{
    memset(hex_value, -1, sizeof hex_value);
    for (int c = 0; c < 10; c++) {
        hex_value['0' + c] = (int8_t)c;
    }
    for (int c = 0; c < 6; c++) {
        hex_value['a' + c] = (int8_t)(10 + c);
        hex_value['A' + c] = (int8_t)(10 + c);
    }
}

static int is_digit(uint8_t c)
{
    return c >= '0' && c <= '9';
}

/** A parsed strict line. */
struct frame {
    int64_t t_us;
    uint64_t word; /* data bytes, the first in the lowest byte */
    int32_t fid;
    int16_t nbytes;
};

/*
 * Parse the strict line starting at p (text ends at end).  On success returns the position
 * of the line's terminator (or end) and fills *f; on failure returns NULL.
 */
static const uint8_t *parse_strict(const uint8_t *p, const uint8_t *end, struct frame *f)
{
    if (p >= end || *p != '(') {
        return NULL;
    }
    p++;
    const uint8_t *d = p;
    uint64_t sec = 0;
    while (p < end && is_digit(*p) && p - d < 11) {
        sec = sec * 10U + (uint64_t)(*p - '0');
        p++;
    }
    ptrdiff_t nd = p - d;
    if (nd < 1 || nd > 10 || (nd == 10 && *d > '3')) {
        return NULL;
    }
    if (end - p < 9 || *p != '.') {
        return NULL;
    }
    p++;
    uint64_t us = 0;
    for (int i = 0; i < 6; i++, p++) {
        if (!is_digit(*p)) {
            return NULL;
        }
        us = us * 10U + (uint64_t)(*p - '0');
    }
    if (p[0] != ')' || p[1] != ' ') {
        return NULL;
    }
    p += 2;
    const uint8_t *ch = p;
    while (p < end && *p >= 0x21 && *p <= 0x7E && p - ch < 17) {
        p++;
    }
    ptrdiff_t chlen = p - ch;
    if (chlen < 1 || chlen > 16 || end - p < 5 || *p != ' ') {
        return NULL;
    }
    p++;
    int h0 = hex_value[p[0]];
    int h1 = hex_value[p[1]];
    int h2 = hex_value[p[2]];
    if (h0 < 0 || h1 < 0 || h2 < 0 || p[3] != '#') {
        return NULL;
    }
    f->fid = (int32_t)((h0 << 8) | (h1 << 4) | h2);
    p += 4;
    uint64_t word = 0;
    int n = 0;
    while (end - p >= 2 && n < 9) {
        int hi = hex_value[p[0]];
        if (hi < 0) {
            break;
        }
        int lo = hex_value[p[1]];
        if (lo < 0) {
            return NULL; /* an odd number of hex digits */
        }
        if (n == 8) {
            return NULL; /* more than 8 bytes */
        }
        word |= (uint64_t)((hi << 4) | lo) << (8 * n);
        n++;
        p += 2;
    }
    if (p < end && hex_value[*p] >= 0) {
        return NULL; /* a last, odd hex digit */
    }
    if (end - p >= 2 && p[0] == ' ') {
        uint8_t r = (uint8_t)(p[1] | 0x20);
        if (r != 'r' && r != 't') {
            return NULL;
        }
        p += 2;
    }
    if (p < end && *p != '\n' && *p != '\r') {
        return NULL;
    }
    f->t_us = (int64_t)(sec * 1000000U + us);
    f->word = word;
    f->nbytes = (int16_t)n;
    return p;
}

/* The terminator of the line that contains p: the first LF or CR at or after p, or end. */
static const uint8_t *line_end(const uint8_t *p, const uint8_t *end)
{
    const uint8_t *nl = memchr(p, '\n', (size_t)(end - p));
    if (nl == NULL) {
        nl = end;
    }
    const uint8_t *cr = memchr(p, '\r', (size_t)(nl - p));
    return cr != NULL ? cr : nl;
}

static PyObject *py_breaks(PyObject *self, PyObject *args)
{
    (void)self;
    Py_buffer text;
    if (!PyArg_ParseTuple(args, "y*", &text)) {
        return NULL;
    }
    const uint8_t *p = text.buf;
    const uint8_t *end = p + text.len;
    Py_ssize_t count = 0;
    Py_BEGIN_ALLOW_THREADS
    /* In blocks small enough for an 8-bit sum per lane, so that the compiler vectorises. */
    while (p < end) {
        size_t n = (size_t)(end - p) < 255U ? (size_t)(end - p) : 255U;
        uint8_t c = 0;
        for (size_t i = 0; i < n; i++) {
            c = (uint8_t)(c + (p[i] == '\n') + (p[i] == '\r'));
        }
        count += c;
        p += n;
    }
    Py_END_ALLOW_THREADS
    PyBuffer_Release(&text);
    return PyLong_FromSsize_t(count);
}

/* An output buffer of at least n items of size item, or a ValueError naming it. */
static int check_out(const Py_buffer *b, const char *name, Py_ssize_t n, Py_ssize_t item)
{
    if (b->itemsize != item || b->len < n * item) {
        PyErr_Format(PyExc_ValueError, "%s: need %zd items of %zd bytes, got %zd bytes of %zd",
                     name, n, item, b->len, b->itemsize);
        return -1;
    }
    return 0;
}

enum { OUT_S, OUT_E, OUT_OK, OUT_WANT, OUT_FID, OUT_NBYTES, OUT_TUS, OUT_WORD, OUT_COUNTS,
       OUT_LINENO, OUT_COUNT };

static PyObject *py_scan(PyObject *self, PyObject *args)
{
    (void)self;
    Py_buffer text;
    Py_buffer wanted;
    Py_buffer out[OUT_COUNT];
    if (!PyArg_ParseTuple(args, "y*y*w*w*w*w*w*w*w*w*w*w*", &text, &wanted, &out[OUT_S],
                          &out[OUT_E], &out[OUT_OK], &out[OUT_WANT], &out[OUT_FID],
                          &out[OUT_NBYTES], &out[OUT_TUS], &out[OUT_WORD], &out[OUT_COUNTS],
                          &out[OUT_LINENO])) {
        return NULL;
    }
    PyObject *result = NULL;
    /* Every line but the last ends at a break, and an empty text has no line. */
    Py_ssize_t cap = out[OUT_S].len / 8;
    static const char *const names[OUT_COUNT] = {"s", "e", "ok", "want", "fid", "nbytes",
                                                 "t_us", "word", "counts", "lineno"};
    static const Py_ssize_t sizes[OUT_COUNT] = {8, 8, 1, 1, 4, 2, 8, 8, 8, 8};
    if (wanted.len != 4096) {
        PyErr_SetString(PyExc_ValueError, "wanted: need 4096 booleans (ids 0x000-0xFFF)");
        goto done;
    }
    for (int i = 0; i < OUT_COUNT; i++) {
        if (check_out(&out[i], names[i], i == OUT_COUNTS ? 4096 : cap, sizes[i]) != 0) {
            goto done;
        }
    }
    const uint8_t *base = text.buf;
    const uint8_t *end = base + text.len;
    const uint8_t *want_id = wanted.buf;
    int64_t *s = out[OUT_S].buf;
    int64_t *e = out[OUT_E].buf;
    uint8_t *ok = out[OUT_OK].buf;
    uint8_t *want = out[OUT_WANT].buf;
    int32_t *fid = out[OUT_FID].buf;
    int16_t *nbytes = out[OUT_NBYTES].buf;
    int64_t *t_us = out[OUT_TUS].buf;
    uint64_t *word = out[OUT_WORD].buf;
    int64_t *counts = out[OUT_COUNTS].buf;
    int64_t *lineno = out[OUT_LINENO].buf;
    Py_ssize_t lines = 0;
    Py_ssize_t n = 0;
    int overflow = 0;
    Py_BEGIN_ALLOW_THREADS
    const uint8_t *p = base;
    while (p < end) {
        struct frame f;
        const uint8_t *stop = parse_strict(p, end, &f);
        int strict = stop != NULL;
        if (!strict) {
            stop = line_end(p, end);
        }
        lines++;
        if (stop > p) {
            if (n >= cap) {
                overflow = 1;
                break;
            }
            s[n] = p - base;
            e[n] = stop - base;
            lineno[n] = lines;
            ok[n] = (uint8_t)strict;
            want[n] = 0;
            if (strict) {
                fid[n] = f.fid;
                nbytes[n] = f.nbytes;
                t_us[n] = f.t_us;
                word[n] = f.word;
                counts[f.fid]++;
                want[n] = want_id[f.fid] != 0;
            } else {
                fid[n] = 0;
                nbytes[n] = 0;
                t_us[n] = 0;
                word[n] = 0;
            }
            n++;
        }
        if (stop < end && *stop == '\r' && stop + 1 < end && stop[1] == '\n') {
            stop++; /* CRLF */
        }
        p = stop + 1;
    }
    Py_END_ALLOW_THREADS
    if (overflow) {
        PyErr_SetString(PyExc_ValueError, "more lines than the output arrays hold");
        goto done;
    }
    result = Py_BuildValue("nn", lines, n);
done:
    PyBuffer_Release(&text);
    PyBuffer_Release(&wanted);
    for (int i = 0; i < OUT_COUNT; i++) {
        PyBuffer_Release(&out[i]);
    }
    return result;
}

static PyMethodDef methods[] = {
    {"breaks", py_breaks, METH_VARARGS, "Number of LF and CR bytes of the text."},
    {"scan", py_scan, METH_VARARGS,
     "scan(text, wanted, s, e, ok, want, fid, nbytes, t_us, word, counts, lineno) -> "
     "(lines, nonempty): parse every candump -l line (see locomata.readers.candump)."},
    {NULL, NULL, 0, NULL},
};

PyMODINIT_FUNC PyInit__candump(void);

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_candump", "The candump -l line scanner (C).", -1, methods,
    NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__candump(void)
{
    init_tables();
    return PyModule_Create(&module);
}

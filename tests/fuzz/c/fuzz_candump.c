/**
 * libFuzzer harness: the compiled candump scanner (tools/locomata/_candump.c).
 *
 * The scanner's source is compiled into this file unchanged (#include below), with the
 * fuzzer's coverage instrumentation, ASan and UBSan, and registered as the built-in module
 * `_candump` of an embedded CPython (the interpreter .venv is made from; PYTHONMALLOC=malloc,
 * so ASan sees every allocation).  Each input is one text, handed to the scanner exactly as
 * locomata.readers.candump.scan_c does (a buffer of exactly the input's size, output arrays sized
 * by breaks() + 1), through a read-only memoryview over libFuzzer's own copy of the input: a
 * read one byte past the text is an ASan report.
 *
 * Two oracles re-read the text independently and check every array the scanner fills: line
 * count, start/end offsets, line numbers, ok, want, frame id, data length, data word, time in
 * microseconds, and the per-id counts.
 *  - The C reference (check_c below, every input, both build flavours): the scanner's own
 *    functions called directly through the C API with output buffers of exactly breaks() + 1
 *    items (malloc'd per input, so ASan guards each one), against a second reading of the
 *    strict grammar written field by field from the pattern below (lines split at LF, CRLF or
 *    a lone CR; no code shared with the scanner).
 *  - The Python oracle (ORACLE below, plain Python, no numpy): lines split by a regular
 *    expression, each non-empty line matched against the strict pattern (STRICT, the regular
 *    expression of tests/fuzz/candump_numpy.py, copied here), the scanner called through the
 *    interpreter with array.array outputs.  On every input in the sanitized build; on one
 *    input in PY_ORACLE_EVERY in the throughput build (FUZZ_FAST), whose long runs then replay
 *    their whole working corpus through the sanitized build, so every input the fuzzer kept is
 *    checked against the regular expression too.
 * A mismatch aborts with the field that differs (C) or the Python traceback.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-prototypes"
#include "_candump.c"
#pragma GCC diagnostic pop

#include "fuzz_support.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerInitialize(int *argc, char ***argv);
const char *__asan_default_options(void);

/* The interpreter's own allocations live until exit: not leaks of the scanner (which
 * allocates nothing). */
const char *__asan_default_options(void)
{
    return "detect_leaks=0";
}

static const char ORACLE[] =
    "import array, re\n"
    "import _candump\n"
    "STRICT = re.compile(\n"
    "    rb'\\(([0-3][0-9]{9}|[0-9]{1,9})\\.([0-9]{6})\\) ([\\x21-\\x7e]{1,16}) ([0-9A-Fa-f]{3})#'\n"
    "    rb'((?:[0-9A-Fa-f]{2}){0,8})( [RrTt])?')\n"
    "BREAK = re.compile(rb'\\r\\n|\\r|\\n')\n"
    "WANTED = bytes((i * 7919) % 3 != 0 for i in range(4096))\n"
    "def check(view):\n"
    "    text = bytes(view)\n"
    "    nb = text.count(b'\\n') + text.count(b'\\r')\n"
    "    assert _candump.breaks(view) == nb, ('breaks', _candump.breaks(view), nb)\n"
    "    cap = nb + 1 if text else 0\n"
    "    s = array.array('q', bytes(8 * cap)); e = array.array('q', bytes(8 * cap))\n"
    "    ok = bytearray(cap); want = bytearray(cap)\n"
    "    fid = array.array('i', bytes(4 * cap)); nbytes = array.array('h', bytes(2 * cap))\n"
    "    t_us = array.array('q', bytes(8 * cap)); word = array.array('Q', bytes(8 * cap))\n"
    "    counts = array.array('q', bytes(8 * 4096)); lineno = array.array('q', bytes(8 * cap))\n"
    "    lines, n = _candump.scan(view, WANTED, s, e, ok, want, fid, nbytes, t_us, word,\n"
    "                             counts, lineno)\n"
    "    rows = []\n"
    "    pos = 0\n"
    "    number = 0\n"
    "    while pos < len(text):\n"
    "        m = BREAK.search(text, pos)\n"
    "        stop = m.start() if m else len(text)\n"
    "        number += 1\n"
    "        if stop > pos:\n"
    "            rows.append((pos, stop, number))\n"
    "        pos = m.end() if m else len(text)\n"
    "    assert lines == number, ('lines', lines, number)\n"
    "    assert n == len(rows), ('rows', n, len(rows))\n"
    "    want_counts = [0] * 4096\n"
    "    for i, (a, b, num) in enumerate(rows):\n"
    "        line = text[a:b]\n"
    "        assert (s[i], e[i], lineno[i]) == (a, b, num), ('place', i, s[i], e[i], lineno[i], a, b, num)\n"
    "        mt = STRICT.fullmatch(line)\n"
    "        assert ok[i] == (mt is not None), ('ok', i, line, ok[i])\n"
    "        if mt is None:\n"
    "            assert want[i] == 0, ('want', i)\n"
    "            continue\n"
    "        ident = int(mt.group(4), 16)\n"
    "        payload = bytes.fromhex(mt.group(5).decode())\n"
    "        t = int(mt.group(1)) * 1000000 + int(mt.group(2))\n"
    "        got = (fid[i], nbytes[i], word[i], t_us[i], want[i])\n"
    "        exp = (ident, len(payload), int.from_bytes(payload, 'little'), t, WANTED[ident])\n"
    "        assert got == exp, ('frame', i, line, got, exp)\n"
    "        want_counts[ident] += 1\n"
    "    assert list(counts) == want_counts, 'counts'\n";

static PyObject *check_fn;
static PyObject *wanted_obj;

/* The ids the scan is asked to want (the oracle's WANTED). */
static uint8_t wanted_id[4096];

#ifdef FUZZ_FAST
#define PY_ORACLE_EVERY 64u
#else
#define PY_ORACLE_EVERY 1u
#endif

/* ---- the C reference: the strict line, field by field ------------------------------------
 *   "(" SECONDS "." MICROS ") " CHANNEL " " ID "#" DATA [" " R|r|T|t]
 *   SECONDS [0-3][0-9]{9} | [0-9]{1,9}; MICROS [0-9]{6}; CHANNEL [\x21-\x7e]{1,16};
 *   ID [0-9A-Fa-f]{3}; DATA ([0-9A-Fa-f]{2}){0,8}; the whole line must match. */
typedef struct {
    int64_t t_us;
    uint64_t word;
    int32_t fid;
    int16_t nbytes;
} ref_frame;

/* The reference is not what is fuzzed: no coverage instrumentation (its comparisons, traced,
 * took most of a run), so the fuzzer is guided by the scanner's code alone. */
#define REF __attribute__((no_sanitize("coverage"), noinline))

REF static int ref_hex(uint8_t c)
{
    if (c >= '0' && c <= '9') {
        return c - '0';
    }
    if (c >= 'a' && c <= 'f') {
        return c - 'a' + 10;
    }
    if (c >= 'A' && c <= 'F') {
        return c - 'A' + 10;
    }
    return -1;
}

REF static size_t ref_run(const uint8_t *l, size_t i, size_t n, int (*in_class)(uint8_t))
{
    size_t j = i;
    while (j < n && in_class(l[j])) {
        j++;
    }
    return j - i;
}

REF static int ref_is_digit(uint8_t c)
{
    return c >= '0' && c <= '9';
}

REF static int ref_is_hex(uint8_t c)
{
    return ref_hex(c) >= 0;
}

REF static int ref_is_chan(uint8_t c)
{
    return c >= 0x21 && c <= 0x7e;
}

/* Whether the line l[0..n) (no LF or CR in it) is strict; if so fills *f. */
REF static bool ref_strict(const uint8_t *l, size_t n, ref_frame *f)
{
    size_t i = 0;
    if (i >= n || l[i] != '(') {
        return false;
    }
    i++;
    size_t k = ref_run(l, i, n, ref_is_digit);
    if (k < 1u || k > 10u || (k == 10u && l[i] > '3')) {
        return false;
    }
    int64_t sec = 0;
    for (size_t j = 0; j < k; j++) {
        sec = sec * 10 + (l[i + j] - '0');
    }
    i += k;
    if (i >= n || l[i] != '.') {
        return false;
    }
    i++;
    if (ref_run(l, i, n, ref_is_digit) != 6u) {
        return false;
    }
    int64_t us = 0;
    for (size_t j = 0; j < 6u; j++) {
        us = us * 10 + (l[i + j] - '0');
    }
    i += 6u;
    if (n - i < 2u || l[i] != ')' || l[i + 1u] != ' ') {
        return false;
    }
    i += 2u;
    k = ref_run(l, i, n, ref_is_chan); /* a space ends it: not in the class */
    if (k < 1u || k > 16u) {
        return false;
    }
    i += k;
    if (i >= n || l[i] != ' ') {
        return false;
    }
    i++;
    if (n - i < 4u || !ref_is_hex(l[i]) || !ref_is_hex(l[i + 1u]) || !ref_is_hex(l[i + 2u]) ||
        l[i + 3u] != '#') {
        return false;
    }
    f->fid = (int32_t)(ref_hex(l[i]) * 256 + ref_hex(l[i + 1u]) * 16 + ref_hex(l[i + 2u]));
    i += 4u;
    k = ref_run(l, i, n, ref_is_hex);
    if (k % 2u != 0u || k > 16u) {
        return false;
    }
    f->nbytes = (int16_t)(k / 2u);
    f->word = 0;
    for (size_t b = 0; b < k / 2u; b++) {
        uint64_t v = (uint64_t)(ref_hex(l[i + 2u * b]) * 16 + ref_hex(l[i + 2u * b + 1u]));
        f->word += v << (8u * b);
    }
    i += k;
    if (i < n) { /* the only thing allowed after the data: " R", " r", " T" or " t" */
        if (n - i != 2u || l[i] != ' ' ||
            (l[i + 1u] != 'R' && l[i + 1u] != 'r' && l[i + 1u] != 'T' && l[i + 1u] != 't')) {
            return false;
        }
    }
    f->t_us = sec * 1000000 + us;
    return true;
}

/* ---- calling the scanner from C ------------------------------------------------------------ */

enum { C_S, C_E, C_OK, C_WANT, C_FID, C_NBYTES, C_TUS, C_WORD, C_COUNTS, C_LINENO, C_OUTS };
static const char *const c_fmt[C_OUTS] = {"q", "q", "B", "B", "i", "h", "q", "Q", "q", "q"};
static const Py_ssize_t c_item[C_OUTS] = {8, 8, 1, 1, 4, 2, 8, 8, 8, 8};
static Py_ssize_t c_shape[C_OUTS];
static Py_ssize_t c_stride[C_OUTS];

/* A writable, typed memoryview over buf (n items). */
static PyObject *out_view(int i, void *buf, Py_ssize_t n)
{
    Py_buffer b;
    memset(&b, 0, sizeof b);
    c_shape[i] = n;
    c_stride[i] = c_item[i];
    b.buf = buf;
    b.len = n * c_item[i];
    b.itemsize = c_item[i];
    b.readonly = 0;
    b.ndim = 1;
    b.format = (char *)(uintptr_t)c_fmt[i];
    b.shape = &c_shape[i];
    b.strides = &c_stride[i];
    return PyMemoryView_FromBuffer(&b);
}

#define C_EXPECT(cond, what) \
    do { \
        if (!(cond)) { \
            fprintf(stderr, "*** candump: the scanner disagrees with the C reference: %s " \
                            "(row %zu)\n", what, row); \
            fz_fail(__FILE__, __LINE__, #cond); \
        } \
    } while (0)

/* The scanner called directly (py_breaks, py_scan), checked against ref_strict. */
REF static void check_c(PyObject *view, const uint8_t *text, size_t size)
{
    size_t row = 0;
    size_t nb = 0;
    for (size_t i = 0; i < size; i++) {
        nb += text[i] == '\n' || text[i] == '\r';
    }
    PyObject *args = PyTuple_Pack(1, view);
    FZ_CHECK(args != NULL);
    PyObject *r = py_breaks(NULL, args);
    Py_DECREF(args);
    FZ_CHECK(r != NULL);
    C_EXPECT(PyLong_AsSsize_t(r) == (Py_ssize_t)nb, "breaks()");
    Py_DECREF(r);

    Py_ssize_t cap = size > 0u ? (Py_ssize_t)nb + 1 : 0; /* as scan_c sizes them */
    Py_ssize_t items[C_OUTS];
    void *buf[C_OUTS];
    PyObject *views[C_OUTS];
    for (int i = 0; i < C_OUTS; i++) {
        items[i] = i == C_COUNTS ? 4096 : cap;
        size_t bytes = (size_t)(items[i] * c_item[i]);
        buf[i] = calloc(bytes > 0u ? bytes : 1u, 1u);
        FZ_CHECK(buf[i] != NULL);
        views[i] = out_view(i, buf[i], items[i]);
        FZ_CHECK(views[i] != NULL);
    }
    args = PyTuple_Pack(12, view, wanted_obj, views[0], views[1], views[2], views[3], views[4],
                        views[5], views[6], views[7], views[8], views[9]);
    FZ_CHECK(args != NULL);
    r = py_scan(NULL, args);
    Py_DECREF(args);
    if (r == NULL) {
        PyErr_Print();
        fz_fail(__FILE__, __LINE__, "scan() raised");
    }
    Py_ssize_t lines = 0, got_n = 0;
    FZ_CHECK(PyArg_ParseTuple(r, "nn", &lines, &got_n));
    Py_DECREF(r);

    const int64_t *s = buf[C_S], *e = buf[C_E], *t_us = buf[C_TUS], *counts = buf[C_COUNTS];
    const int64_t *lineno = buf[C_LINENO];
    const uint8_t *ok = buf[C_OK], *want = buf[C_WANT];
    const int32_t *fid = buf[C_FID];
    const int16_t *nbytes = buf[C_NBYTES];
    const uint64_t *word = buf[C_WORD];
    static int64_t want_counts[4096];
    memset(want_counts, 0, sizeof want_counts);
    size_t pos = 0;
    int64_t number = 0;
    while (pos < size) {
        size_t stop = pos;
        while (stop < size && text[stop] != '\n' && text[stop] != '\r') {
            stop++;
        }
        size_t next = stop;
        if (stop < size) {
            next = stop + ((text[stop] == '\r' && stop + 1u < size && text[stop + 1u] == '\n') ? 2u : 1u);
        }
        number++;
        if (stop > pos) {
            C_EXPECT((Py_ssize_t)row < got_n, "fewer non-empty lines");
            C_EXPECT(s[row] == (int64_t)pos && e[row] == (int64_t)stop, "line start/end");
            C_EXPECT(lineno[row] == number, "line number");
            ref_frame f;
            bool strict = ref_strict(text + pos, stop - pos, &f);
            C_EXPECT(ok[row] == (strict ? 1u : 0u), "ok (strict or not)");
            if (strict) {
                C_EXPECT(fid[row] == f.fid, "frame id");
                C_EXPECT(nbytes[row] == f.nbytes, "data length");
                C_EXPECT(word[row] == f.word, "data word");
                C_EXPECT(t_us[row] == f.t_us, "time in us");
                C_EXPECT(want[row] == wanted_id[f.fid], "want");
                want_counts[f.fid]++;
            } else {
                C_EXPECT(want[row] == 0u, "want of a line that is not strict");
            }
            row++;
        }
        pos = next;
    }
    C_EXPECT(lines == number, "line count");
    C_EXPECT(got_n == (Py_ssize_t)row, "non-empty line count");
    C_EXPECT(memcmp(counts, want_counts, sizeof want_counts) == 0, "per-id counts");
    for (int i = 0; i < C_OUTS; i++) {
        Py_DECREF(views[i]);
        free(buf[i]);
    }
}

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    PyPreConfig pre;
    PyPreConfig_InitIsolatedConfig(&pre);
    pre.allocator = PYMEM_ALLOCATOR_MALLOC;
    PyStatus st = Py_PreInitialize(&pre);
    if (PyStatus_Exception(st)) {
        Py_ExitStatusException(st);
    }
    if (PyImport_AppendInittab("_candump", PyInit__candump) != 0) {
        fz_fail(__FILE__, __LINE__, "PyImport_AppendInittab");
    }
    PyConfig cfg;
    PyConfig_InitIsolatedConfig(&cfg);
    st = Py_InitializeFromConfig(&cfg);
    PyConfig_Clear(&cfg);
    if (PyStatus_Exception(st)) {
        Py_ExitStatusException(st);
    }
    PyObject *mod = PyModule_New("candump_oracle");
    PyObject *globals = mod != NULL ? PyModule_GetDict(mod) : NULL;
    if (globals == NULL || PyDict_SetItemString(globals, "__builtins__", PyEval_GetBuiltins()) != 0) {
        PyErr_Print();
        fz_fail(__FILE__, __LINE__, "oracle module");
    }
    PyObject *r = PyRun_String(ORACLE, Py_file_input, globals, globals);
    if (r == NULL) {
        PyErr_Print();
        fz_fail(__FILE__, __LINE__, "oracle source");
    }
    Py_DECREF(r);
    check_fn = PyDict_GetItemString(globals, "check");
    if (check_fn == NULL) {
        fz_fail(__FILE__, __LINE__, "oracle check()");
    }
    Py_INCREF(check_fn);
    for (unsigned i = 0; i < 4096u; i++) {
        wanted_id[i] = (uint8_t)((i * 7919u) % 3u != 0u);
    }
    PyObject *w = PyDict_GetItemString(globals, "WANTED");
    FZ_CHECK(w != NULL && PyBytes_Check(w) && PyBytes_Size(w) == 4096);
    FZ_CHECK(memcmp(PyBytes_AsString(w), wanted_id, 4096) == 0); /* the same table as ORACLE's */
    wanted_obj = w;
    Py_INCREF(wanted_obj);
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    /* libFuzzer's buffer has exactly `size` bytes: nothing to read beyond it */
    PyObject *view = PyMemoryView_FromMemory((char *)(uintptr_t)data, (Py_ssize_t)size, PyBUF_READ);
    if (view == NULL) {
        PyErr_Print();
        fz_fail(__FILE__, __LINE__, "memoryview");
    }
    check_c(view, data, size);
    static unsigned count;
    if (count++ % PY_ORACLE_EVERY == 0u) {
        PyObject *r = PyObject_CallOneArg(check_fn, view);
        if (r == NULL) {
            PyErr_Print();
            fz_fail(__FILE__, __LINE__, "the scanner disagrees with the oracle (traceback above)");
        }
        Py_DECREF(r);
    }
    Py_DECREF(view);
    return 0;
}

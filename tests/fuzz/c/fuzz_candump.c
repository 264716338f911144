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
 * The oracle (ORACLE below, plain Python, no numpy) re-reads the text independently: lines
 * split at LF, CRLF or a lone CR, each non-empty line matched against the strict pattern
 * (STRICT, the regular expression of tests/fuzz/candump_numpy.py (STRICT), copied here), and checks every
 * array the scanner fills: line count, start/end offsets, line numbers, ok, want, frame id,
 * data length, data word, time in microseconds, and the per-id counts.  A mismatch raises,
 * and the harness aborts with the Python traceback.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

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
    PyObject *r = PyObject_CallOneArg(check_fn, view);
    if (r == NULL) {
        PyErr_Print();
        fz_fail(__FILE__, __LINE__, "the scanner disagrees with the oracle (traceback above)");
    }
    Py_DECREF(r);
    Py_DECREF(view);
    return 0;
}

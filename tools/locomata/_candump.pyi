"""Types of the compiled candump -l scanner (tools/locomata/_candump.c)."""

import numpy as np

ReadableBuffer = np.ndarray | bytes
WriteableBuffer = np.ndarray

def breaks(text: ReadableBuffer, /) -> int: ...
def scan(
    text: ReadableBuffer,
    wanted: ReadableBuffer,
    s: WriteableBuffer,
    e: WriteableBuffer,
    ok: WriteableBuffer,
    want: WriteableBuffer,
    fid: WriteableBuffer,
    nbytes: WriteableBuffer,
    t_us: WriteableBuffer,
    word: WriteableBuffer,
    counts: WriteableBuffer,
    lineno: WriteableBuffer,
    /,
) -> tuple[int, int]: ...

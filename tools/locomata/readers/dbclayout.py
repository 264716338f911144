"""The DBC's bit layout, decoded for whole arrays of frames at once (the fast reader's decoder).

cantools reads the layout of every signal from ``locomata.dbc`` (start bit, length,
signedness, range, value table, the ``LmValidMask`` attribute); :func:`decode` then takes
the data bytes of many frames as 64-bit little-endian words and gets every signal by shift
and mask, marking the frames the DBC's rules reject.  The rejected frames are decoded once
more, one by one, through :func:`locomata.dbc.decode_frame` by the caller, so the message
naming why is exactly the python-can reader's.  Little-endian raw signals only (all of the
project's are; scales 1, offsets 0).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from locomata import dbc

#: (name, start bit, length, signed, min, max, allowed values or None, valid mask or None).
Layout = list[tuple[str, int, int, bool, float, float, Any, int | None]]


@functools.cache
def layout(frame_id: int) -> Layout:
    """The layout of every signal of the message, read from the DBC by cantools."""
    out: Layout = []
    for sg in dbc.database().get_message_by_frame_id(frame_id).signals:
        if sg.byte_order != "little_endian" or sg.scale != 1 or sg.offset != 0:
            raise ValueError(f"signal {sg.name}: the fast reader decodes raw little-endian only")
        choices = np.array(sorted(sg.choices), dtype=np.int64) if sg.choices else None
        mask = None
        if sg.dbc is not None and "LmValidMask" in sg.dbc.attributes:
            mask = int(sg.dbc.attributes["LmValidMask"].value)
        out.append(
            (
                sg.name,
                sg.start,
                sg.length,
                sg.is_signed,
                -math.inf if sg.minimum is None else float(sg.minimum),
                math.inf if sg.maximum is None else float(sg.maximum),
                choices,
                mask,
            )
        )
    return out


def decode(
    layouts: dict[int, Layout],
    names: Sequence[str],
    r_fid: np.ndarray,
    r_word: np.ndarray,
    bad: np.ndarray,
) -> dict[str, np.ndarray]:
    """Decode every kept signal by shift and mask (the DBC layout) and mark in ``bad`` the
    frames the DBC rules reject (range, value table, valid mask)."""
    sig: dict[str, np.ndarray] = {nm: np.zeros(r_fid.size, np.int64) for nm in names}
    groups: dict[tuple[Any, ...], list[int]] = {}
    for mid, layout in layouts.items():
        key = tuple(
            (x[0], x[1], x[2], x[3], x[4], x[5], None if x[6] is None else tuple(x[6]), x[7])
            for x in layout
        )
        groups.setdefault(key, []).append(mid)
    single = len(groups) == 1
    for mids in groups.values():
        layout = layouts[mids[0]]
        if single:
            rows_m = None
            gw = r_word
        else:
            glut = np.zeros(4096, dtype=bool)
            glut[mids] = True
            rows_m = np.flatnonzero(glut[r_fid])
            if rows_m.size == 0:
                continue
            gw = r_word[rows_m]
        # Signals that must be 0 (reserved bits: one allowed value, 0) and are not kept are
        # checked together with one mask over the word.
        zero_bits = 0
        for nm, start, length, signed, lo, hi_, choices, mask in layout:
            if (
                nm not in sig
                and not signed
                and mask is None
                and choices is not None
                and choices.tolist() == [0]
                and lo <= 0 <= hi_
            ):
                zero_bits |= ((1 << length) - 1) << start
        if zero_bits:
            zwrong = (gw & np.uint64(zero_bits)) != 0
            if rows_m is None:
                bad |= zwrong
            else:
                bad[rows_m[zwrong]] = True
        for nm, start, length, signed, lo, hi_, choices, mask in layout:
            if zero_bits >> start & 1 and start + length <= 64:
                continue  # checked above
            full = (
                (-(1 << (length - 1)), (1 << (length - 1)) - 1)
                if signed
                else (0, (1 << length) - 1)
            )
            always = choices is None and mask is None and lo <= full[0] and hi_ >= full[1]
            if nm not in sig and always:
                continue  # neither kept nor able to be out of range
            gv = ((gw >> np.uint64(start)) & np.uint64((1 << length) - 1)).astype(np.int64)
            if signed:
                gv = np.where(gv >= (1 << (length - 1)), gv - (1 << length), gv)
            if nm in sig:
                if rows_m is None:
                    sig[nm] = gv
                else:
                    sig[nm][rows_m] = gv
            if always:
                continue  # every raw value of this signal is in range
            gwrong = (gv < lo) | (gv > hi_)
            if choices is not None and not (
                choices.size == hi_ - lo + 1 and choices[0] == lo and choices[-1] == hi_
            ):
                if length <= 16:  # a table of the allowed raw values
                    table = np.zeros(1 << length, dtype=bool)
                    table[choices - (full[0] if signed else 0)] = True
                    gwrong |= ~table[gv - full[0] if signed else gv]
                else:
                    gwrong |= ~np.isin(gv, choices)
            if mask is not None:
                gwrong |= (gv & ~mask) != 0
            if rows_m is None:
                bad |= gwrong
            else:
                bad[rows_m[gwrong]] = True
    return sig


@functools.cache
def _length_table() -> np.ndarray:
    """DBC data length by frame id (0x000-0xFFF; -1 for ids the DBC does not define)."""
    out = np.full(4096, -1, dtype=np.int64)
    for m in dbc.database().messages:
        if m.frame_id < 4096:
            out[m.frame_id] = m.length
    return out


def lengths(fids: np.ndarray) -> np.ndarray:
    """The DBC data length of each frame id (-1 for an id the DBC does not define)."""
    out: np.ndarray = _length_table()[np.minimum(fids, 4095)]
    return out

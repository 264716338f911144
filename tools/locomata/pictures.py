"""Picture files: the format comes from the file's suffix, the same way for every picture
``locomata`` writes (``theory hildebrand --plot``, ``diagram -o``).

==========  =====================================================================
suffix      what is written
==========  =====================================================================
``.png``    a raster image, ``--dpi`` pixels per inch (figure inches x dpi pixels)
``.svg``    vector graphics; text stays text (``<text>`` elements, matplotlib's
            ``svg.fonttype = "none"``), so labels can be searched and edited
``.pdf``    vector graphics, TrueType fonts embedded (``pdf.fonttype = 42``)
==========  =====================================================================

The suffix is matched case-insensitively; any other suffix, or none, is refused before
anything is drawn.  Vector files carry no creation date and SVG ids a fixed salt, so the
same picture gives the same bytes.

Only the standard library is imported here at module level: matplotlib is imported by
:func:`pyplot` and :func:`save_figure`, when a picture is drawn.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import tempfile
from pathlib import Path
from typing import Any

#: Accepted suffixes and the matplotlib format each one writes.
FORMATS: dict[str, str] = {".png": "png", ".svg": "svg", ".pdf": "pdf"}

#: Default ``--dpi`` of ``theory hildebrand --plot`` (a 10 x 10 in figure: 1200 x 1200 px).
HILDEBRAND_DPI = 120
#: Default ``--dpi`` of ``diagram -o`` (15 x 5.6 in for a quadruped, 11 x 5.6 in otherwise:
#: 1650 x 616 or 1210 x 616 px).
DIAGRAM_DPI = 110

#: ``--dpi`` bounds: below 10 the layout collapses, above 600 a figure is hundreds of MB of
#: pixels.
DPI_MIN, DPI_MAX = 10, 600


class PictureError(ValueError):
    """A picture path whose suffix names no supported format."""


def accepted() -> str:
    """``".png, .svg or .pdf"``: the accepted suffixes, for messages and help texts."""
    names = list(FORMATS)
    return ", ".join(names[:-1]) + " or " + names[-1]


def picture_format(path: str, option: str = "picture") -> str:
    """The matplotlib format of ``path`` from its suffix (``"png"``, ``"svg"``, ``"pdf"``).

    Raises :class:`PictureError` naming ``option``, the path, the suffix and the accepted
    ones when the suffix is missing or unknown.
    """
    suffix = Path(path).suffix
    fmt = FORMATS.get(suffix.lower())
    if fmt is not None:
        return fmt
    if suffix == "":
        raise PictureError(
            f"{option} {path!r}: no file suffix to take the picture format from; use {accepted()}"
        )
    raise PictureError(f"{option} {path!r}: unknown picture suffix {suffix!r}; use {accepted()}")


def _dpi(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if not DPI_MIN <= value <= DPI_MAX:
        raise argparse.ArgumentTypeError(f"{value} is outside {DPI_MIN}..{DPI_MAX}")
    return value


def add_picture_args(parser: argparse.ArgumentParser, default_dpi: int) -> None:
    """Add ``--dpi N`` (raster resolution of ``.png`` pictures) to a command's parser."""
    parser.add_argument(
        "--dpi",
        type=_dpi,
        default=default_dpi,
        metavar="N",
        help=f"pixels per inch of a .png picture, {DPI_MIN}..{DPI_MAX} (default {default_dpi}); "
        ".svg and .pdf are vector graphics and do not depend on it",
    )


def pyplot() -> Any:
    """``matplotlib.pyplot`` on the non-interactive Agg backend (imported on first use)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig: Any, path: str, dpi: int) -> None:
    """Write ``fig`` to ``path`` in the format its suffix names (see the module docstring).

    Raises :class:`PictureError` for an unknown suffix (before writing anything) and
    OSError when the file cannot be written; then nothing is left behind (the picture is
    written to a temporary file in the same directory and renamed to ``path`` when whole).
    """
    fmt = picture_format(path)
    import matplotlib

    metadata: dict[str, Any] | None = {
        "svg": {"Date": None},
        "pdf": {"CreationDate": None},
    }.get(fmt)
    # Written to a temporary file beside ``path`` and renamed over it once whole, so that a
    # failed write (a full disk) leaves neither a partial picture nor the temporary file,
    # and an existing picture is replaced only by a complete one.
    target = Path(path)
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.fchmod(fd, 0o666 & ~umask)  # the mode a plain open() would have given
        with (
            os.fdopen(fd, "wb") as f,
            matplotlib.rc_context(
                {"svg.fonttype": "none", "svg.hashsalt": "locomata", "pdf.fonttype": 42}
            ),
        ):
            fig.savefig(f, format=fmt, dpi=dpi, metadata=metadata)
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise

"""The ``locomata`` command line.

Each command group lives in its own module exposing ``register(subparsers)``; the module
adds its sub-parser and sets ``func`` (a callable taking the parsed namespace and returning
the process exit status).  Usage errors exit 2 with a message naming the offending value.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from locomata import __version__

#: Modules that contribute sub-commands, in the order ``--help`` lists them.
COMMAND_MODULES: tuple[str, ...] = (
    "locomata.cmd_theory",
    "locomata.cmd_record",
    "locomata.cmd_analyze",
    "locomata.cmd_diagram",
    "locomata.cmd_busload",
)


class UsageError(Exception):
    """Bad input from the user: printed as ``locomata: error: ...`` and exit status 2."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="locomata",
        description="McGhee's finite-state theory of legged locomotion: theory, CAN capture, "
        "gait reconstruction and gait diagrams.",
    )
    parser.add_argument("--version", action="version", version=f"locomata {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        status: int = args.func(args)
    except UsageError as exc:
        print(f"locomata: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # e.g. `locomata ... | head`
        return 0
    return status


if __name__ == "__main__":
    sys.exit(main())

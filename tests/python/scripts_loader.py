"""Import a script of scripts/ (not a package) as a module, for the tests that check it."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

SCRIPTS = Path(__file__).resolve().parents[2] / "scripts"


def load_script(relative: str, name: str) -> ModuleType:
    """scripts/RELATIVE imported as module NAME (registered in sys.modules, as dataclasses
    need)."""
    spec = importlib.util.spec_from_file_location(name, SCRIPTS / relative)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module

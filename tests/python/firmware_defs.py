"""What the Python tests read from the firmware's side: its headers' integer ``#define``s
and the shared CAN vectors (tests/vectors/can.json), read the same way everywhere."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
INCLUDE = ROOT / "firmware" / "include" / "locomata"
CAN_VECTORS: dict[str, Any] = json.loads(
    (ROOT / "tests" / "vectors" / "can.json").read_text(encoding="utf-8")
)


def header_defines(name: str) -> dict[str, int]:
    """Integer #defines of a firmware header (``#define LM_X 0x10u``)."""
    text = (INCLUDE / name).read_text(encoding="utf-8")
    pattern = r"^#define\s+(LM_\w+)\s+\(?(0x[0-9A-Fa-f]+|\d+)u?\)?"
    return {m[1]: int(m[2], 0) for m in re.finditer(pattern, text, re.MULTILINE)}

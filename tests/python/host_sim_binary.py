"""The host_sim program the Python tests run: built through the Makefile once per session."""

from __future__ import annotations

import subprocess
from functools import cache
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
HOST_SIM = ROOT / "host_sim" / "host_sim"


@cache
def built() -> Path:
    """Build the simulator through the Makefile once per session (a no-op when up to date)."""
    subprocess.run(["make", "-s", "--no-print-directory", "sim"], cwd=ROOT, check=True)
    return HOST_SIM

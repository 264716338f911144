"""The firmware's gait catalog is generated from the Python catalog and must not drift."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_committed_firmware_catalog_is_what_the_generator_makes() -> None:
    generated = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "gen_catalog_c.py")],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    committed = (ROOT / "firmware" / "src" / "gait_catalog.c").read_text(
        encoding="utf-8"
    )
    assert committed == generated, (
        "firmware/src/gait_catalog.c is stale: run `make catalog`"
    )


DUMP_C = r"""
#include <stdio.h>
#include "locomata/gait_catalog.h"
int main(void)
{
    printf("%u\n", (unsigned)lm_gait_catalog_count());
    for (unsigned id = 0; id < lm_gait_catalog_count(); id++) {
        const lm_gait_catalog_entry *e = lm_gait_catalog_get((uint8_t)id);
        printf("%s\t%s\t%u\t", e->name, e->source, (unsigned)e->gait.legs);
        for (unsigned r = 0; r < e->gait.rows; r++) {
            for (unsigned leg = 0; leg < e->gait.legs; leg++) {
                putchar((e->gait.row[r] >> leg) & 1u ? '1' : '0');
            }
            putchar(r + 1u < e->gait.rows ? ',' : '\t');
        }
        for (unsigned r = 0; r < e->gait.rows; r++) {
            printf("%lu%c", (unsigned long)e->gait.duration[r], r + 1u < e->gait.rows ? ',' : '\n');
        }
    }
    return 0;
}
"""


def test_compiled_firmware_catalog_holds_exactly_the_json_gaits(tmp_path: Path) -> None:
    """Compile firmware/src/gait_catalog.c, print every entry through the firmware's API and
    compare with catalog.json: ids, names, sources, legs (4 and 6), rows, durations."""
    src = tmp_path / "dump.c"
    src.write_text(DUMP_C, encoding="utf-8")
    exe = tmp_path / "dump"
    subprocess.run(
        [
            "gcc",  # the Makefile's CC
            "-std=c11",
            "-Wall",
            "-Werror",
            f"-I{ROOT / 'firmware' / 'include'}",
            str(src),
            str(ROOT / "firmware" / "src" / "gait_catalog.c"),
            "-o",
            str(exe),
        ],
        check=True,
    )
    lines = subprocess.run(
        [str(exe)], check=True, capture_output=True, text=True
    ).stdout.splitlines()
    doc = json.loads(
        (ROOT / "tools" / "locomata" / "data" / "catalog.json").read_text("utf-8")
    )
    gaits = doc["gaits"]
    assert int(lines[0]) == len(gaits) == 26
    for i, (line, g) in enumerate(zip(lines[1:], gaits, strict=True)):
        name, source, legs, rows, durations = line.split("\t")
        assert g["id"] == i
        assert (name, source) == (g["name"], g["source"])
        assert int(legs) == g["legs"] == len(g["matrix"][0])
        assert rows.split(",") == g["matrix"]
        assert [int(t) for t in durations.split(",")] == g["durations"]
    assert {g["legs"] for g in gaits} == {4, 6}

#!/usr/bin/env python3
"""Generate firmware/src/gait_catalog.c from tools/locomata/data/catalog.json.

The Python catalog is the source of truth for the named gaits; the firmware carries the
same tables (ids = order in the JSON) so that CTRL_CMD's gait_id, the simulator's --gait
NAME and `locomata theory catalog` all agree.  tests/python/test_catalog_c.py fails when
the committed C file is not what this script generates.  Standard library only.

Usage: gen_catalog_c.py [catalog.json] > firmware/src/gait_catalog.c
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
DEFAULT = ROOT / "tools" / "locomata" / "data" / "catalog.json"
MAX_LEGS = 8
MAX_ROWS = 16


def entries(data: Any) -> list[dict[str, Any]]:
    if isinstance(data, dict):
        data = data.get("gaits", data.get("catalog"))
    if not isinstance(data, list):
        raise SystemExit("gen_catalog_c: catalog.json must hold a list of gaits")
    return data


def c_string(s: str) -> str:
    out = s.replace("\\", "\\\\").replace('"', '\\"')
    return '"' + out.encode("ascii", "backslashreplace").decode("ascii") + '"'


def row_mask(row: str, where: str) -> int:
    if not row or any(c not in "01" for c in row):
        raise SystemExit(f"gen_catalog_c: {where}: bad row {row!r}")
    return sum(1 << i for i, c in enumerate(row) if c == "1")


def render(gaits: list[dict[str, Any]], source: str) -> str:
    lines = [
        f"/* Generated from {source} by scripts/gen_catalog_c.py. Do not edit:",
        " * change the catalog and run `make catalog`. */",
        '#include "locomata/gait_catalog.h"',
        "",
        "#include <stddef.h>",
        "",
        "/* A build for a part short of flash (-DLM_GAIT_CATALOG_NO_SOURCES: the STM32F042 image,",
        ' * docs/porting.md) leaves the literature references out; `source` is then "". */',
        "#ifdef LM_GAIT_CATALOG_NO_SOURCES",
        '#define SOURCE(s) ""',
        "#else",
        "#define SOURCE(s) s",
        "#endif",
        "",
        "static const lm_gait_catalog_entry catalog[] = {",
    ]
    if len(gaits) > 255:
        raise SystemExit("gen_catalog_c: more than 255 gaits do not fit a uint8_t id")
    for i, g in enumerate(gaits):
        name = str(g["name"])
        matrix = list(g["matrix"])
        durations = [int(d) for d in g["durations"]]
        k = len(matrix[0])
        if not 1 <= k <= MAX_LEGS or not 1 <= len(matrix) <= MAX_ROWS:
            raise SystemExit(
                f"gen_catalog_c: {name}: {k} legs / {len(matrix)} rows out of range"
            )
        if len(durations) != len(matrix) or any(d <= 0 for d in durations):
            raise SystemExit(
                f"gen_catalog_c: {name}: durations must be {len(matrix)} positive integers"
            )
        rows = ", ".join(f"0x{row_mask(r, name):02X}u" for r in matrix)
        durs = ", ".join(f"{d}u" for d in durations)
        lines.append(f"    /* {i}: {' '.join(matrix)} */")
        lines.append(
            f"    {{{c_string(name)}, SOURCE({c_string(str(g.get('source', '')))}),\n"
            f"     {{{k}u, {len(matrix)}u, {{{rows}}}, {{{durs}}}}}}},"
        )
    lines += [
        "};",
        "",
        "uint8_t lm_gait_catalog_count(void)",
        "{",
        "    return (uint8_t)(sizeof catalog / sizeof catalog[0]);",
        "}",
        "",
        "const lm_gait_catalog_entry *lm_gait_catalog_get(uint8_t id)",
        "{",
        "    return id < lm_gait_catalog_count() ? &catalog[id] : NULL;",
        "}",
        "",
        "/* Not strcmp: the firmware links without a C library (docs/firmware.md). */",
        "static bool same_name(const char *a, const char *b)",
        "{",
        "    while (*a != '\\0' && *a == *b) {",
        "        a++;",
        "        b++;",
        "    }",
        "    return *a == *b;",
        "}",
        "",
        "int lm_gait_catalog_find(const char *name)",
        "{",
        "    if (name == NULL) {",
        "        return -1;",
        "    }",
        "    for (uint8_t id = 0; id < lm_gait_catalog_count(); id++) {",
        "        if (same_name(catalog[id].name, name)) {",
        "            return id;",
        "        }",
        "    }",
        "    return -1;",
        "}",
    ]
    return "\n".join(lines) + "\n"


def main() -> None:
    path = Path(sys.argv[1]) if len(sys.argv) > 1 else DEFAULT
    with open(path, encoding="utf-8") as fh:
        data = json.load(fh)
    try:
        shown = path.resolve().relative_to(ROOT)
    except ValueError:
        shown = path
    sys.stdout.write(render(entries(data), str(shown)))


if __name__ == "__main__":
    main()

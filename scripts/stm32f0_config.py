#!/usr/bin/env python3
"""Write the STM32F042 controller node's configuration page (docs/porting.md).

The page is 16 bytes at 0x08007C00, the part's last flash page, little-endian:
magic 0x46434D4C ("LMCF"), version 1, gait_id, min_support_legs, reserved 0,
step_period_us (uint32), CRC-32 of bytes 0..11 (zlib.crc32).  The firmware
(firmware/port/stm32f0/config_page.c) refuses any page that does not check, and an erased
page (all 0xFF) means the defaults: gait 0, min_support_legs 0, 1000 us.

Flash it with:  st-flash write cfg.bin 0x08007C00
Standard library only.
"""

from __future__ import annotations

import argparse
import json
import struct
import sys
import zlib
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
CATALOG = ROOT / "tools" / "locomata" / "data" / "catalog.json"
MAGIC = 0x46434D4C
VERSION = 1
ADDRESS = 0x08007C00
STEP_MIN_US, STEP_MAX_US, STEP_UNIT_US = 1000, 20000, 1000
MAX_LEGS = 8


class ConfigError(Exception):
    pass


def load_catalog(path: Path) -> list[dict[str, Any]]:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except OSError as e:
        raise ConfigError(
            f"{path}: cannot read the gait catalog: {e.strerror}"
        ) from None
    except json.JSONDecodeError as e:
        raise ConfigError(f"{path}:{e.lineno}: not JSON: {e.msg}") from None
    gaits = data.get("gaits") if isinstance(data, dict) else None
    if not isinstance(gaits, list):
        raise ConfigError(f"{path}: no list 'gaits'")
    return gaits


def find_gait(catalog: list[dict[str, Any]], spec: str) -> tuple[int, dict[str, Any]]:
    """A gait by catalog name or by id (its index: the firmware's gait_id)."""
    if spec.isdigit():
        gid = int(spec)
        if gid >= len(catalog):
            raise ConfigError(
                f"--gait {spec}: no gait with that id (the catalog has ids 0..{len(catalog) - 1})"
            )
        return gid, catalog[gid]
    for gid, g in enumerate(catalog):
        if g.get("name") == spec:
            return gid, g
    raise ConfigError(
        f"--gait {spec!r}: no catalog gait of that name (see `locomata theory catalog`)"
    )


def min_feet_down(gait: dict[str, Any]) -> int:
    """The fewest feet in support in any row (lm_gait_min_support)."""
    legs = int(gait["legs"])
    return min(legs - str(row).count("1") for row in gait["matrix"])


def page_bytes(gait_id: int, min_support_legs: int, step_period_us: int) -> bytes:
    head = struct.pack(
        "<IBBBBI", MAGIC, VERSION, gait_id, min_support_legs, 0, step_period_us
    )
    return head + struct.pack("<I", zlib.crc32(head))


def build(
    gait_spec: str,
    min_support_legs: int,
    step_period_us: int,
    catalog_path: Path = CATALOG,
) -> tuple[bytes, dict[str, Any]]:
    gid, gait = find_gait(load_catalog(catalog_path), gait_spec)
    if gid > 0xFE:
        raise ConfigError(
            f"--gait {gait_spec}: id {gid} does not fit a byte below 0xFF"
        )
    if not 0 <= min_support_legs <= MAX_LEGS:
        raise ConfigError(
            f"--min-support-legs {min_support_legs}: must be 0..{MAX_LEGS} (feet on the ground)"
        )
    feet = min_feet_down(gait)
    if min_support_legs > feet:
        raise ConfigError(
            f"--min-support-legs {min_support_legs}: gait {gait['name']!r} has a row with only "
            f"{feet} feet down; the node would refuse it at boot and halt"
        )
    if (
        step_period_us < STEP_MIN_US
        or step_period_us > STEP_MAX_US
        or step_period_us % STEP_UNIT_US != 0
    ):
        raise ConfigError(
            f"--step-period-us {step_period_us}: must be a multiple of {STEP_UNIT_US} "
            f"(the SysTick period) in {STEP_MIN_US}..{STEP_MAX_US}"
        )
    data = page_bytes(gid, min_support_legs, step_period_us)
    info = {
        "address": f"0x{ADDRESS:08X}",
        "gait_id": gid,
        "gait": gait["name"],
        "legs": int(gait["legs"]),
        "min_support_legs": min_support_legs,
        "step_period_us": step_period_us,
        "crc32": f"0x{zlib.crc32(data[:12]):08X}",
        "bytes": data.hex(),
    }
    return data, info


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description="Write the STM32F042 controller node's 16-byte configuration page "
        f"(flash it at 0x{ADDRESS:08X}: st-flash write FILE 0x{ADDRESS:08X}).",
    )
    ap.add_argument(
        "-o",
        "--output",
        type=Path,
        required=True,
        help="the .bin file to write (16 bytes)",
    )
    ap.add_argument(
        "--gait",
        default="0",
        help="catalog gait name (e.g. crawl) or id; the node boots with it, "
        "synchronous controller (default: 0, crawl)",
    )
    ap.add_argument(
        "--min-support-legs",
        type=int,
        default=0,
        help="the fewest feet down a row of a gait may have, 0..8; 0 = no check "
        "(default: 0)",
    )
    ap.add_argument(
        "--step-period-us",
        type=int,
        default=1000,
        help="the control step period, a multiple of 1000 in 1000..20000 "
        "(default: 1000)",
    )
    ap.add_argument(
        "--json", action="store_true", help="print what was written as one JSON object"
    )
    a = ap.parse_args(argv)
    try:
        data, info = build(a.gait, a.min_support_legs, a.step_period_us)
        try:
            a.output.write_bytes(data)
        except OSError as e:
            raise ConfigError(f"{a.output}: cannot write: {e.strerror}") from None
    except ConfigError as e:
        if a.json:
            print(json.dumps({"error": str(e)}))
        print(f"stm32f0_config: {e}", file=sys.stderr)
        return 1
    info["output"] = str(a.output)
    if a.json:
        print(json.dumps(info))
    else:
        print(
            f"{a.output}: gait {info['gait_id']} ({info['gait']}), min_support_legs "
            f"{a.min_support_legs}, step {a.step_period_us} us, crc32 {info['crc32']}; "
            f"flash with: st-flash write {a.output} 0x{ADDRESS:08X}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())

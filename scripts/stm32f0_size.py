#!/usr/bin/env python3
"""Size report of the STM32F042 controller-node image (make firmware-stm32f0).

Reads the ELF's section headers (standard library only) and reports flash used of the
part's 32 KB (text + rodata + the .data load image, and the 1 KB configuration page the
linker script reserves) and RAM used of its 6 KB (.data + .bss + .noinit + the stack reserve
the linker script asserts).  Markdown by default, --json for data.
"""

from __future__ import annotations

import argparse
import json
import struct
import sys
from pathlib import Path
from typing import NamedTuple

FLASH_SIZE = 32 * 1024
RAM_SIZE = 6 * 1024
CONFIG_PAGE = 1024
FLASH_BASE = 0x08000000
RAM_BASE = 0x20000000
SHF_ALLOC = 0x2
SHT_NOBITS = 8


class Section(NamedTuple):
    name: str
    type: int
    flags: int
    addr: int
    size: int


class SizeError(Exception):
    pass


def read_sections(path: Path) -> list[Section]:
    try:
        data = path.read_bytes()
    except OSError as e:
        raise SizeError(f"{path}: cannot read: {e.strerror}") from None
    if len(data) < 52 or data[:4] != b"\x7fELF":
        raise SizeError(f"{path}: not an ELF file")
    if data[4] != 1 or data[5] != 1:
        raise SizeError(f"{path}: not a 32-bit little-endian ELF (an ARM image is)")
    (shoff,) = struct.unpack_from("<I", data, 32)
    shentsize, shnum, shstrndx = struct.unpack_from("<HHH", data, 46)
    if (
        shoff == 0
        or shentsize != 40
        or shoff + shnum * 40 > len(data)
        or shstrndx >= shnum
    ):
        raise SizeError(f"{path}: bad section header table")
    raw = [
        struct.unpack_from("<IIIIIIIIII", data, shoff + i * 40) for i in range(shnum)
    ]
    stroff = raw[shstrndx][4]

    def name(off: int) -> str:
        end = data.index(b"\0", stroff + off)
        return data[stroff + off : end].decode("ascii", "replace")

    return [Section(name(r[0]), r[1], r[2], r[3], r[5]) for r in raw]


def report(path: Path) -> dict[str, object]:
    secs = {
        s.name: s for s in read_sections(path) if s.flags & SHF_ALLOC and s.size > 0
    }
    for need in (".vectors", ".text") if ".vectors" in secs else (".text",):
        if need not in secs:
            raise SizeError(f"{path}: no {need} section: not the locomata-ctrl image")
    if ".stack" not in secs:
        raise SizeError(
            f"{path}: no .stack section (the stack reserve of stm32f042.ld)"
        )
    flash_secs = {
        n: s.size
        for n, s in secs.items()
        if FLASH_BASE <= s.addr < FLASH_BASE + FLASH_SIZE and s.type != SHT_NOBITS
    }
    data = secs[".data"].size if ".data" in secs else 0
    flash_code = sum(flash_secs.values())
    flash_image = flash_code + data
    ram = {
        n: s.size for n, s in secs.items() if RAM_BASE <= s.addr < RAM_BASE + RAM_SIZE
    }
    stack = ram.get(".stack", 0)
    ram_static = sum(v for n, v in ram.items() if n != ".stack")
    flash_used = flash_image + CONFIG_PAGE
    ram_used = ram_static + stack
    return {
        "image": str(path),
        "flash_bytes": FLASH_SIZE,
        "flash_sections": {**flash_secs, ".data (load image)": data},
        "flash_image_bytes": flash_image,
        "flash_config_page_bytes": CONFIG_PAGE,
        "flash_used_bytes": flash_used,
        "flash_free_bytes": FLASH_SIZE - flash_used,
        "flash_used": round(flash_used / FLASH_SIZE, 4),
        "ram_bytes": RAM_SIZE,
        "ram_sections": ram,
        "ram_static_bytes": ram_static,
        "ram_stack_reserve_bytes": stack,
        "ram_used_bytes": ram_used,
        "ram_free_bytes": RAM_SIZE - ram_used,
        "ram_used": round(ram_used / RAM_SIZE, 4),
    }


def row(label: str, r: dict[str, object], mem: str) -> str:
    used = r[f"{mem}_used"]
    assert isinstance(used, float)
    return (
        f"| {label} | {r[f'{mem}_bytes']} | {r[f'{mem}_used_bytes']} "
        f"| {r[f'{mem}_free_bytes']} | {100 * used:.1f} |"
    )


def markdown(r: dict[str, object]) -> str:
    fs = r["flash_sections"]
    rs = r["ram_sections"]
    assert isinstance(fs, dict) and isinstance(rs, dict)
    lines = [
        f"STM32F042 image {r['image']}",
        "",
        "| memory | part | used | free | used % |",
        "|---|---:|---:|---:|---:|",
        row("flash (incl. the 1 KB config page)", r, "flash"),
        row("RAM (.data + .bss + .noinit + stack reserve)", r, "ram"),
        "",
        "| flash section | bytes |",
        "|---|---:|",
        *[f"| {n} | {v} |" for n, v in fs.items()],
        f"| config page (reserved) | {r['flash_config_page_bytes']} |",
        "",
        "| RAM section | bytes |",
        "|---|---:|",
        *[f"| {n} | {v} |" for n, v in rs.items()],
    ]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description="Flash and RAM used by the STM32F042 controller-node image, of the "
        "part's 32 KB / 6 KB (docs/porting.md, 'Memory budget')."
    )
    ap.add_argument(
        "elf", type=Path, help="the image, e.g. build/stm32f0/locomata-ctrl.elf"
    )
    ap.add_argument(
        "--json", action="store_true", help="one JSON object instead of Markdown"
    )
    a = ap.parse_args(argv)
    try:
        r = report(a.elf)
    except SizeError as e:
        if a.json:
            print(json.dumps({"error": str(e)}))
        print(f"stm32f0_size: {e}", file=sys.stderr)
        return 1
    if a.json:
        print(json.dumps(r, indent=2))
    else:
        sys.stdout.write(markdown(r))
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Size report of the STM32F042 controller-node image (make firmware-stm32f0).

Reads the ELF's section headers (standard library only) and reports flash used of the
part's 32 KB (text + rodata + the .data load image, and the 1 KB configuration page the
linker script reserves) and RAM used of its 6 KB (.data + .bss + .noinit + the stack reserve
the linker script asserts).  With --callgraph (GCC's -fcallgraph-info=su output of the
link-time optimised image) it also works out the deepest stack: the deepest call path from
the reset handler, plus an exception frame and the deepest interrupt handler (SysTick and
CAN share one priority, so they never nest), plus a HardFault on top of that; it fails when
that exceeds the reserve.  Markdown by default, --json for data.
"""

from __future__ import annotations

import argparse
import functools
import json
import re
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


# PM0215 §2.3.7 "Exception entry": 8 words stacked, plus up to 4 bytes to align SP to 8
EXCEPTION_FRAME = 8 * 4 + 4
# a libgcc helper the call graph only names (no frame size): the deepest one in the image,
# 64-bit division (__aeabi_uldivmod -> __udivmoddi4 -> __clzdi2), pushes 72 bytes
LIBGCC_FRAME = 80
THREAD_ROOT = "lm_stm32f0_reset"
ISR_ROOTS = ("lm_stm32f0_systick_handler", "lm_stm32f0_can_handler")
FAULT_ROOT = "lm_stm32f0_default_handler"


def stack_depths(ci_path: Path) -> dict[str, object]:
    """Deepest stack by GCC's call graph (VCG text, one node per function with its frame)."""
    try:
        text = ci_path.read_text(encoding="utf-8", errors="replace")
    except OSError as e:
        raise SizeError(f"{ci_path}: cannot read: {e.strerror}") from None
    frames: dict[str, int | None] = {}
    calls: dict[str, set[str]] = {}

    def short(title: str) -> str:
        return title.rsplit(":", 1)[-1]

    for m in re.finditer(r'node: \{ title: "([^"]+)" label: "([^"]*)"', text):
        size = re.search(r"\\n(\d+) bytes", m.group(2))
        frames[short(m.group(1))] = int(size.group(1)) if size else None
    for m in re.finditer(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"', text):
        calls.setdefault(short(m.group(1)), set()).add(short(m.group(2)))
    if "dynamic" in text:
        raise SizeError(f"{ci_path}: a function with a dynamic stack frame")

    active: set[str] = set()

    @functools.cache
    def deepest(fn: str) -> tuple[int, tuple[str, ...]]:
        own = frames.get(fn)
        best: tuple[int, tuple[str, ...]] = (0, ())
        active.add(fn)
        for callee in sorted(calls.get(fn, ())):
            if callee in active:
                raise SizeError(
                    f"{ci_path}: {fn} -> {callee} closes a recursion: no bound on the stack"
                )
            best = max(best, deepest(callee))
        active.discard(fn)
        return (LIBGCC_FRAME if own is None else own) + best[0], (fn, *best[1])

    for root in (THREAD_ROOT, FAULT_ROOT, *ISR_ROOTS):
        if root not in frames:
            raise SizeError(f"{ci_path}: no function {root} in the call graph")
    thread, thread_path = deepest(THREAD_ROOT)
    isr, isr_path = max(deepest(r) for r in ISR_ROOTS)
    fault, _ = deepest(FAULT_ROOT)
    worst = thread + EXCEPTION_FRAME + isr + EXCEPTION_FRAME + fault
    return {
        "stack_thread_bytes": thread,
        "stack_thread_path": list(thread_path),
        "stack_isr_bytes": isr,
        "stack_isr_path": list(isr_path),
        "stack_fault_bytes": fault,
        "stack_exception_frame_bytes": EXCEPTION_FRAME,
        "stack_worst_bytes": worst,
    }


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


def report(path: Path, callgraph: Path | None = None) -> dict[str, object]:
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
    depths = stack_depths(callgraph) if callgraph is not None else {}
    if depths and int(str(depths["stack_worst_bytes"])) > stack:
        raise SizeError(
            f"{path}: the deepest stack, {depths['stack_worst_bytes']} bytes "
            f"(thread {depths['stack_thread_bytes']} + interrupt + fault), exceeds the "
            f"{stack}-byte reserve of stm32f042.ld"
        )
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
        **depths,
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
    if "stack_worst_bytes" in r:
        tp, ip = r["stack_thread_path"], r["stack_isr_path"]
        assert isinstance(tp, list) and isinstance(ip, list)
        frame, fault = r["stack_exception_frame_bytes"], r["stack_fault_bytes"]
        assert isinstance(frame, int) and isinstance(fault, int)
        fault_total = frame + fault
        reserve = r["ram_stack_reserve_bytes"]
        lines += [
            "",
            "| stack (GCC call graph of the image) | bytes |",
            "|---|---:|",
            f"| deepest thread path ({' > '.join(tp)}) | {r['stack_thread_bytes']} |",
            f"| exception frame | {r['stack_exception_frame_bytes']} |",
            f"| deepest interrupt ({' > '.join(ip)}) | {r['stack_isr_bytes']} |",
            f"| exception frame + HardFault handler | {fault_total} |",
            f"| worst case, of the {reserve}-byte reserve | {r['stack_worst_bytes']} |",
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
        "--callgraph",
        type=Path,
        help="GCC -fcallgraph-info=su file of the image's link: report the deepest stack "
        "and fail if it exceeds the linker script's reserve",
    )
    ap.add_argument(
        "--json", action="store_true", help="one JSON object instead of Markdown"
    )
    a = ap.parse_args(argv)
    try:
        r = report(a.elf, a.callgraph)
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

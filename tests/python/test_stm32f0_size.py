"""scripts/stm32f0_size.py: the flash/RAM arithmetic of the size report and the deepest-stack
rule, on a hand-made ELF (section headers only, as the script reads) and hand-made GCC call
graphs, so the expected numbers are worked out here, not taken from the script."""

from __future__ import annotations

import json
import struct
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "scripts" / "stm32f0_size.py"

SHT_PROGBITS, SHT_NOBITS, SHT_STRTAB = 1, 8, 3
ALLOC, EXEC, WRITE = 0x2, 0x4, 0x1


def elf(path: Path, sections: list[tuple[str, int, int, int, int]]) -> Path:
    """A 32-bit little-endian ARM ELF with these (name, type, flags, addr, size) sections."""
    names = b"\0" + b"".join(n.encode() + b"\0" for n, *_ in sections) + b".shstrtab\0"
    shoff = 52 + len(names)
    shoff += -shoff % 4
    headers = [struct.pack("<10I", 0, 0, 0, 0, 0, 0, 0, 0, 0, 0)]
    off = 1
    for name, typ, flags, addr, size in sections:
        headers.append(struct.pack("<10I", off, typ, flags, addr, 0, size, 0, 0, 4, 0))
        off += len(name) + 1
    headers.append(
        struct.pack("<10I", off, SHT_STRTAB, 0, 0, 52, len(names), 0, 0, 1, 0)
    )
    ident = b"\x7fELF\x01\x01\x01" + b"\0" * 9
    hdr = ident + struct.pack(
        "<HHIIIIIHHHHHH",
        2,
        40,
        1,
        0,
        0,
        shoff,
        0,
        52,
        0,
        0,
        40,
        len(headers),
        len(headers) - 1,
    )
    data = hdr + names
    data += b"\0" * (shoff - len(data)) + b"".join(headers)
    path.write_bytes(data)
    return path


def image(tmp_path: Path, stack: int = 1024) -> Path:
    return elf(
        tmp_path / "img.elf",
        [
            (".text", SHT_PROGBITS, ALLOC | EXEC, 0x08000000, 30000),
            (".ARM.exidx", SHT_PROGBITS, ALLOC, 0x08007530, 8),
            (".data", SHT_PROGBITS, ALLOC | WRITE, 0x20000000, 12),
            (".bss", SHT_NOBITS, ALLOC | WRITE, 0x2000000C, 4000),
            (".noinit", SHT_NOBITS, ALLOC | WRITE, 0x20000FAC, 20),
            (".stack", SHT_NOBITS, ALLOC | WRITE, 0x20000FC0, stack),
            (".comment", SHT_PROGBITS, 0, 0, 38),
        ],
    )


def callgraph(tmp_path: Path, extra: str = "") -> Path:
    def node(name: str, size: int | None) -> str:
        frame = f"\\n{size} bytes (static)" if size is not None else ""
        return (
            f'node: {{ title: "./x.o:{name}" label: "{name}\\nfile.c:1:1{frame}" }}\n'
        )

    def edge(a: str, b: str) -> str:
        return f'edge: {{ sourcename: "./x.o:{a}" targetname: "./x.o:{b}" }}\n'

    text = (
        'graph: { title: "x"\n'
        + node("lm_stm32f0_reset", 200)
        + node("init", 300)
        + node("step", 100)
        + node("deep", 250)
        + node("__aeabi_uidiv", None)
        + node("lm_stm32f0_can_handler", 32)
        + node("txq_drain", 20)
        + node("lm_stm32f0_systick_handler", 0)
        + node("lm_stm32f0_default_handler", 8)
        + edge("lm_stm32f0_reset", "init")
        + edge("lm_stm32f0_reset", "step")
        + edge("step", "deep")
        + edge("init", "__aeabi_uidiv")
        + edge("lm_stm32f0_can_handler", "txq_drain")
        + extra
        + "}\n"
    )
    p = tmp_path / "x.ci"
    p.write_text(text)
    return p


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, str(SCRIPT), *args],
        capture_output=True,
        text=True,
        check=False,
    )


def test_flash_and_ram_of_the_part(tmp_path: Path) -> None:
    r = run("--json", str(image(tmp_path)))
    assert r.returncode == 0, r.stderr
    j = json.loads(r.stdout)
    # flash: text 30000 + exidx 8 + the .data load image 12 + the 1 KB config page
    assert j["flash_image_bytes"] == 30020
    assert j["flash_used_bytes"] == 31044 and j["flash_free_bytes"] == 32768 - 31044
    assert j["flash_used"] == round(31044 / 32768, 4)
    # RAM: .data 12 + .bss 4000 + .noinit 20 + stack 1024; .comment is not allocated
    assert j["ram_static_bytes"] == 4032 and j["ram_stack_reserve_bytes"] == 1024
    assert j["ram_used_bytes"] == 5056 and j["ram_free_bytes"] == 6144 - 5056
    assert "stack_worst_bytes" not in j


def test_markdown_table(tmp_path: Path) -> None:
    r = run(str(image(tmp_path)))
    assert r.returncode == 0, r.stderr
    assert (
        "| flash (incl. the 1 KB config page) | 32768 | 31044 | 1724 | 94.7 |"
        in r.stdout
    )
    assert (
        "| RAM (.data + .bss + .noinit + stack reserve) | 6144 | 5056 | 1088 | 82.3 |"
        in (r.stdout)
    )


def test_deepest_stack_from_the_call_graph(tmp_path: Path) -> None:
    r = run("--json", "--callgraph", str(callgraph(tmp_path)), str(image(tmp_path)))
    assert r.returncode == 0, r.stderr
    j = json.loads(r.stdout)
    # thread: reset 200 + init 300 + a libgcc helper counted as 80 = 580, deeper than
    # reset 200 + step 100 + deep 250 = 550
    assert j["stack_thread_bytes"] == 580
    assert j["stack_thread_path"] == ["lm_stm32f0_reset", "init", "__aeabi_uidiv"]
    assert j["stack_isr_bytes"] == 52  # can handler 32 + drain 20 (SysTick: 0)
    assert j["stack_fault_bytes"] == 8
    # 580 + frame 36 + 52 + frame 36 + 8
    assert j["stack_worst_bytes"] == 712


def test_a_stack_beyond_the_reserve_fails(tmp_path: Path) -> None:
    r = run("--callgraph", str(callgraph(tmp_path)), str(image(tmp_path, stack=704)))
    assert r.returncode == 1
    assert "the deepest stack, 712 bytes" in r.stderr and "704-byte reserve" in r.stderr


def test_recursion_is_refused(tmp_path: Path) -> None:
    loop = 'edge: { sourcename: "./x.o:deep" targetname: "./x.o:step" }\n'
    r = run("--callgraph", str(callgraph(tmp_path, loop)), str(image(tmp_path)))
    assert r.returncode == 1 and "closes a recursion" in r.stderr


def test_bad_inputs_are_clear_errors(tmp_path: Path) -> None:
    notelf = tmp_path / "x.txt"
    notelf.write_text("hello")
    r = run("--json", str(notelf))
    assert r.returncode == 1 and json.loads(r.stdout) == {
        "error": f"{notelf}: not an ELF file"
    }
    r = run(str(tmp_path / "missing.elf"))
    assert (
        r.returncode == 1 and "cannot read" in r.stderr and "Traceback" not in r.stderr
    )
    nostack = elf(
        tmp_path / "nostack.elf",
        [(".text", SHT_PROGBITS, ALLOC | EXEC, 0x08000000, 100)],
    )
    r = run(str(nostack))
    assert r.returncode == 1 and "no .stack section" in r.stderr


def test_help_names_every_option() -> None:
    r = run("--help")
    assert r.returncode == 0
    assert "--callgraph" in r.stdout and "--json" in r.stdout

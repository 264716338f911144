"""The Cortex-M0 cycle model of tests/m0/emulator.py on hand-assembled Thumb code, and the
cross-target check of tests/m0/check_targets.py."""

from __future__ import annotations

import struct
import subprocess
import sys
from pathlib import Path
from types import ModuleType

import pytest

from tests.m0 import check_targets, emulator

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def m0() -> ModuleType:
    return emulator


def thumb(*halfwords: int) -> bytes:
    return struct.pack(f"<{len(halfwords)}H", *halfwords)


def measure(m0: ModuleType, func: bytes) -> tuple[int, int, int]:
    """Cycles, instructions and stack bytes of one call of ``func`` (placed at 0x200), made by a BL at
    0x100; emulation stops after the return."""
    code = bytearray(0x300)
    # 0x100: BL 0x200 (offset 0xFC: S=0, J1=J2=1, imm11=0x7E); 0x104, 0x106: NOP.
    code[0x100:0x108] = thumb(0xF000, 0xF87E, 0xBF00, 0xBF00)
    code[0x200 : 0x200 + len(func)] = func
    counter, _, _ = m0.emulate(bytes(code), 0x100, 0x106, {0x200})
    assert len(counter.calls) == 1
    return counter.calls[0]


def test_a_loop_charges_taken_and_untaken_branches(m0: ModuleType) -> None:
    # movs r0,#3; loop: subs r0,#1; bne loop; bx lr
    func = thumb(0x2003, 0x3801, 0xD1FD, 0x4770)
    # 1 + 3 x 1 (subs) + 2 x 3 (bne taken) + 1 (bne not taken) + 3 (bx)
    assert measure(m0, func) == (14, 8, 0)


def test_push_pop_with_pc_loads_and_moves(m0: ModuleType) -> None:
    # push {r4, lr}; movs r4,#0; ldr r0,[sp,#0]; str r0,[sp,#0]; muls r0,r4; pop {r4, pc}
    func = thumb(0xB510, 0x2400, 0x9800, 0x9000, 0x4360, 0xBD10)
    # (1 + 2) + 1 + 2 + 2 + 1 + (4 + 2); two registers pushed: 8 bytes of stack
    assert measure(m0, func) == (15, 6, 8)


def test_mov_to_pc_and_an_unconditional_branch(m0: ModuleType) -> None:
    # b +0 (to the next halfword but one); nop (skipped); mov pc, lr
    func = thumb(0xE000, 0xBF00, 0x46F7)
    # 3 (b) + 3 (mov pc)
    assert measure(m0, func) == (6, 2, 0)


def test_an_instruction_without_m0_timing_is_named(m0: ModuleType) -> None:
    # svc #0 (only supervisor code uses it; the firmware has none): no timing here.
    md = m0.capstone.Cs(m0.capstone.CS_ARCH_ARM, m0.capstone.CS_MODE_THUMB)
    md.detail = True
    insn = next(md.disasm(thumb(0xDF00), 0x40))
    with pytest.raises(
        m0.EmulatorError, match="no Cortex-M0 timing for 'svc #0' at 0x40"
    ):
        m0.cost(insn)


def test_an_instruction_the_m0_lacks_stops_the_count(m0: ModuleType) -> None:
    # sdiv r0, r0, r1 (ARMv7-M, not ARMv6-M): unicorn's Cortex-M0 model would execute it,
    # but it has no Cortex-M0 timing, so a measured step holding it is an error, not a number.
    with pytest.raises(
        m0.EmulatorError, match="no Cortex-M0 timing for 'sdiv r0, r0, r1' at 0x200"
    ):
        measure(m0, thumb(0xFB90, 0xF0F1, 0x4770))


def test_the_cross_target_check_fails_on_any_difference(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    same = {"steps": 2400, "events": 15, "faults": 0, "digest": 0x0DC30767}
    rows = [{"piece": "sync", "summary": dict(same)}]
    monkeypatch.setattr(check_targets, "host_summary", lambda _h, _p, _w: dict(same))
    assert check_targets.check(rows, Path("host"), 1) == 0
    monkeypatch.setattr(
        check_targets, "host_summary", lambda _h, _p, _w: {**same, "digest": 1}
    )
    assert check_targets.check(rows, Path("host"), 1) == 1
    out = capsys.readouterr()
    assert "sync          DIFFERENT" in out.out and "behave differently" in out.err


def test_the_stack_depth_counts_pushes_and_frames_of_callees(m0: ModuleType) -> None:
    # 0x200: push {r4-r7, lr}; sub sp, #16; bl 0x220; add sp, #16; pop {r4-r7, pc}
    # 0x220: push {r4, lr}; pop {r4, pc}          (a leaf of one block)
    # Deepest: 20 + 16 + 8 = 44 bytes below the caller's stack pointer.
    func = bytearray(0x40)
    # BL from 0x204 to 0x220: offset 0x220 - 0x208 = 0x18 -> imm11 = 0x0C.
    func[0:12] = thumb(0xB5F0, 0xB084, 0xF000, 0xF80C, 0xB004, 0xBDF0)
    func[0x20:0x24] = thumb(0xB510, 0xBD10)
    cycles, _, stack = measure(m0, bytes(func))
    assert stack == 44
    # (1+5) + 1 + 4 + [(1+2) + (4+2)] + 1 + (4+5)
    assert cycles == 6 + 1 + 4 + 9 + 1 + 9


@pytest.mark.parametrize(
    "module", ["tests.m0.run_unity", "tests.m0.check_targets", "bench.m0"]
)
def test_the_tools_on_the_emulator_run_as_modules_from_the_repository_root(
    module: str,
) -> None:
    # As the Makefile runs them: no sys.path edits, the imports resolve from the root.
    out = subprocess.run(
        [sys.executable, "-m", module, "--help"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith(f"usage: python -m {module} ")

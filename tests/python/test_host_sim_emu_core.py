"""The emulated STM32F042's CPU core (host_sim/src/emu_mcu.c) on hand-assembled images, run by
the test driver build/host_sim/emu_run_asan (tests/emu/emu_run.c, under ASan + UBSan): exception entry and return,
tail-chaining, PRIMASK, WFI, NVIC priorities and preemption, SYSRESETREQ, the watchdog's
reset, bad accesses, and the cycle model against tests/m0/emulator.py.

Expected values come from PM0215 (the Cortex-M0 programming manual) and the Cortex-M0 TRM
(16 cycles of exception entry with zero wait states, WFI 2 cycles), not from the model."""

from __future__ import annotations

import json
import os
import subprocess
from functools import cache
from pathlib import Path
from typing import Any

import pytest
from elftools.elf.elffile import ELFFile

from tests.m0 import emulator
from tests.python.host_sim_binary import ROOT, locked_make
from tests.python.host_sim_binary import assemble_image as image

#: the driver built with ASan + UBSan (make emu-run): a memory or undefined-behaviour error in
#: the emulator fails the test that runs into it
EMU_RUN = ROOT / "build" / "host_sim" / "emu_run_asan"
#: a sanitizer's report exits 98/99, apart from the driver's own 0/1/2
SANITIZERS = {
    "ASAN_OPTIONS": "exitcode=99:detect_leaks=1",
    "UBSAN_OPTIONS": "exitcode=98:halt_on_error=1:print_stacktrace=1",
}
RCC_CSR = 0x40021024
SFTRSTF = 1 << 28
IWDGRSTF = 1 << 29


@cache
def driver() -> Path:
    locked_make("emu-run")
    return EMU_RUN


def run(elf: Path, *args: str, ok: bool = True) -> dict[str, Any]:
    done = subprocess.run(
        [str(driver()), str(elf), "--bkpt-halts", *args],
        capture_output=True,
        text=True,
        check=False,
        timeout=60,
        env={**os.environ, **SANITIZERS},
    )
    assert done.returncode not in (98, 99), done.stderr  # a sanitizer's report
    out: dict[str, Any] = json.loads(done.stdout)
    if ok:
        assert done.returncode == 0 and "error" not in out, done.stderr
    else:
        assert done.returncode == 1 and "error" in out, done.stdout
    return out


# SysTick at HCLK (CLKSOURCE = 1) after reset = HSI 8 MHz: RVR 7999 -> 1 ms (PM0215 §4.4).
SYSTICK_1MS = """
  ldr r0, =0xE000E010
  ldr r1, =7999
  str r1, [r0, #4]
  movs r1, #0
  str r1, [r0, #8]
  movs r1, #7
  str r1, [r0]
"""


def test_systick_entry_and_return_keep_the_thread_state(tmp_path: Path) -> None:
    # The thread holds values in r0-r3, r12 and the flags across WFI; the handler clobbers
    # them; the stacked frame must bring them back (PM0215 §2.3.7).
    body = f"""
.thumb_func
reset:
{SYSTICK_1MS}
  movs r5, #0
loop:
  movs r0, #10
  movs r1, #11
  movs r2, #12
  movs r3, #13
  mov r12, r3
  cmp r0, r0          @ Z = 1
  wfi
  bne bad
  cmp r0, #10
  bne bad
  cmp r1, #11
  bne bad
  cmp r2, #12
  bne bad
  cmp r3, #13
  bne bad
  mov r4, r12
  cmp r4, #13
  bne bad
  adds r5, r5, #1
  cmp r5, #5
  bne loop
  ldr r0, =ok
  str r5, [r0]
  bkpt #0
bad:
  bkpt #1
.thumb_func
systick:
  ldr r0, =count
  ldr r1, [r0]
  adds r1, r1, #1
  str r1, [r0]
  movs r1, #0
  movs r2, #0
  movs r3, #0
  mov r12, r3
  cmp r1, #1          @ Z = 0
  bx lr
.bss
.global count, ok
count: .word 0
ok: .word 0
"""
    out = run(image(tmp_path, body, {15: "systick"}), "--read", "count", "--read", "ok")
    assert out["halted"] and out["read"] == {"count": [5], "ok": [5]}
    assert out["exceptions"] == 5 and out["tail_chains"] == 0
    # woken from WFI: the WFI's 2 cycles, then the 16-cycle entry (TRM): 18 from the wrap
    assert out["latency_systick"]["min"] == out["latency_systick"]["max"] == 18
    # 5 wraps at 8000 cycles (1 ms at 8 MHz): about 5 ms emulated
    assert 5_000_000 <= out["now_ns"] < 5_100_000


def test_the_frame_is_8_byte_aligned_and_sp_restored(tmp_path: Path) -> None:
    # SP = 0x200017FC (4 mod 8): the frame goes 4 bytes lower, xPSR bit 9 says so, and the
    # return restores SP (PM0215 §2.3.7 "Exception entry": STKALIGN).
    body = f"""
.thumb_func
reset:
{SYSTICK_1MS}
  wfi
  mov r0, sp
  ldr r1, =after
  str r0, [r1]
  bkpt #0
.thumb_func
systick:
  mov r0, sp
  ldr r1, =inside
  str r0, [r1]
  ldr r2, [r0, #28]   @ the stacked xPSR
  ldr r1, =xpsr
  str r2, [r1]
  movs r0, #0
  ldr r1, =0xE000E010
  str r0, [r1]        @ SysTick off
  bx lr
.bss
.global inside, after, xpsr
inside: .word 0
after: .word 0
xpsr: .word 0
"""
    out = run(
        image(tmp_path, body, {15: "systick"}, sp=0x200017FC),
        "--read", "inside", "--read", "after", "--read", "xpsr",
    )  # fmt: skip
    assert out["read"]["inside"] == [0x200017FC - 4 - 32]
    assert out["read"]["after"] == [0x200017FC]
    xpsr = out["read"]["xpsr"][0]
    assert xpsr & (1 << 9) and xpsr & (1 << 24)  # realigned; Thumb


NVIC = """
  ldr r6, =0xE000E100  @ ISER
  movs r0, #3
  str r0, [r6]         @ enable IRQ0 and IRQ1
"""


def test_tail_chaining_and_primask(tmp_path: Path) -> None:
    # With PRIMASK set both IRQs pend and nothing runs; CPSIE: IRQ0 (same priority, lower
    # number first), then IRQ1 tail-chained at IRQ0's return, without unstacking.
    body = f"""
.thumb_func
reset:
  cpsid i
{NVIC}
  ldr r6, =0xE000E200  @ ISPR
  movs r0, #3
  str r0, [r6]
  nop
  nop
  ldr r0, =idx
  ldr r1, [r0]
  ldr r2, =masked
  str r1, [r2]         @ entries while masked
  cpsie i
  nop
  bkpt #0
.thumb_func
logit:                 @ r3 = the value to log
  ldr r0, =idx
  ldr r1, [r0]
  ldr r2, =log
  lsls r4, r1, #2
  str r3, [r2, r4]
  adds r1, r1, #1
  str r1, [r0]
  bx lr
.thumb_func
irq0:
  push {{lr}}
  movs r3, #0x10
  bl logit
  pop {{pc}}
.thumb_func
irq1:
  push {{lr}}
  movs r3, #0x11
  bl logit
  pop {{pc}}
.bss
.global idx, log, masked
idx: .word 0
masked: .word 0
log: .word 0, 0, 0, 0
"""
    out = run(
        image(tmp_path, body, {16: "irq0", 17: "irq1"}),
        "--read", "log:4", "--read", "idx", "--read", "masked",
    )  # fmt: skip
    assert out["halted"]
    assert out["read"]["masked"] == [0]
    assert out["read"]["idx"] == [2] and out["read"]["log"][:2] == [0x10, 0x11]
    assert out["exceptions"] == 2 and out["tail_chains"] == 1


@pytest.mark.parametrize(
    ("prio_irq1", "expected"),
    [
        # IRQ1 more urgent (0x40 < IRQ0's 0x80): it preempts IRQ0's handler at once
        (0x40, [0x10, 0x11, 0x1F]),
        # IRQ1 less urgent (0xC0): it waits for IRQ0's return (and is tail-chained)
        (0xC0, [0x10, 0x1F, 0x11]),
    ],
)
def test_nvic_priorities_decide_preemption(
    tmp_path: Path, prio_irq1: int, expected: list[int]
) -> None:
    ipr0 = 0x80 | (prio_irq1 << 8)
    body = f"""
.thumb_func
reset:
{NVIC}
  ldr r6, =0xE000E400  @ IPR0: IRQ0 byte 0, IRQ1 byte 1
  ldr r0, ={ipr0:#x}
  str r0, [r6]
  ldr r6, =0xE000E200
  movs r0, #1
  str r0, [r6]         @ pend IRQ0
  nop
  bkpt #0
.thumb_func
logit:
  ldr r0, =idx
  ldr r1, [r0]
  ldr r2, =log
  lsls r4, r1, #2
  str r3, [r2, r4]
  adds r1, r1, #1
  str r1, [r0]
  bx lr
.thumb_func
irq0:
  push {{lr}}
  movs r3, #0x10
  bl logit
  ldr r6, =0xE000E200
  movs r0, #2
  str r0, [r6]         @ pend IRQ1 from IRQ0's handler
  nop
  movs r3, #0x1F
  bl logit
  pop {{pc}}
.thumb_func
irq1:
  push {{lr}}
  movs r3, #0x11
  bl logit
  pop {{pc}}
.bss
.global idx, log
idx: .word 0
log: .word 0, 0, 0, 0
"""
    out = run(image(tmp_path, body, {16: "irq0", 17: "irq1"}), "--read", "log:4")
    assert out["halted"] and out["read"]["log"][:3] == expected


def test_wfi_wakes_on_a_masked_pending_exception(tmp_path: Path) -> None:
    # ARMv6-M: WFI wakes on an exception that would preempt if PRIMASK were clear; with
    # PRIMASK set the thread goes on after the WFI without taking it, CPSIE takes it.
    body = f"""
.thumb_func
reset:
  cpsid i
{SYSTICK_1MS}
  wfi
  ldr r0, =count
  ldr r1, [r0]
  ldr r2, =after_wfi
  str r1, [r2]
  cpsie i
  nop
  bkpt #0
.thumb_func
systick:
  ldr r0, =count
  ldr r1, [r0]
  adds r1, r1, #1
  str r1, [r0]
  bx lr
.bss
.global count, after_wfi
count: .word 0
after_wfi: .word 0
"""
    out = run(
        image(tmp_path, body, {15: "systick"}), "--read", "count", "--read", "after_wfi"
    )
    assert out["read"] == {"count": [1], "after_wfi": [0]}
    assert 1_000_000 <= out["now_ns"] < 1_010_000  # woken by the wrap at 1 ms


BOOTS = """
.thumb_func
reset:
  ldr r0, =boots
  ldr r1, [r0]
  adds r1, r1, #1
  str r1, [r0]
  cmp r1, #2
  beq second
"""


def test_sysresetreq_resets_the_part_and_sets_sftrstf(tmp_path: Path) -> None:
    # RAM keeps its contents over a system reset: the second boot sees boots = 2, reads
    # RCC_CSR and stops (PM0215 §4.3.5 AIRCR; RM0091 §6.4.10 SFTRSTF).
    body = f"""
{BOOTS}
  ldr r0, =0xE000ED0C
  ldr r1, =0x05FA0004
  str r1, [r0]
spin:
  b spin
second:
  ldr r0, ={RCC_CSR:#x}
  ldr r1, [r0]
  ldr r0, =csr
  str r1, [r0]
  bkpt #0
.bss
.global boots, csr
boots: .word 0
csr: .word 0
"""
    out = run(image(tmp_path, body), "--read", "boots", "--read", "csr")
    assert out["halted"] and out["read"]["boots"] == [2]
    assert out["resets_software"] == 1 and out["resets_iwdg"] == 0
    assert out["read"]["csr"][0] & SFTRSTF


def test_the_watchdog_resets_the_part_when_not_kicked(tmp_path: Path) -> None:
    # IWDG (RM0091 §25): prescaler /4 (PR = 0), RLR = 19: (19 + 1) x 4 / 40 kHz = 2 ms after
    # the start; the thread spins without kicking it; the second boot reads IWDGRSTF.
    body = f"""
{BOOTS}
  ldr r0, =0x40003000
  ldr r1, =0xCCCC
  str r1, [r0]         @ start (forces the LSI on)
  ldr r1, =0x5555
  str r1, [r0]         @ unlock PR/RLR
  movs r1, #0
  str r1, [r0, #4]     @ PR = 0: /4
  movs r1, #19
  str r1, [r0, #8]     @ RLR = 19
busy:
  ldr r1, [r0, #12]    @ SR: PVU/RVU until the values are in effect (RM0091 §25.4.4)
  cmp r1, #0
  bne busy
  ldr r1, =0xAAAA
  str r1, [r0]         @ reload
spin:
  b spin
second:
  ldr r0, ={RCC_CSR:#x}
  ldr r1, [r0]
  ldr r0, =csr
  str r1, [r0]
  bkpt #0
.bss
.global boots, csr
boots: .word 0
csr: .word 0
"""
    out = run(image(tmp_path, body), "--read", "boots", "--read", "csr", "--ms", "20")
    assert out["halted"] and out["read"]["boots"] == [2]
    assert out["resets_iwdg"] == 1
    assert out["read"]["csr"][0] & IWDGRSTF
    # the reset 2 ms after the reload, which waits 5 LSI periods (125 us) for RVU
    assert 2_000_000 <= out["now_ns"] <= 2_300_000


@pytest.mark.parametrize(
    ("code", "words"),
    [
        ("ldr r0, =0x50000000\n  ldr r1, [r0]", ["read of 4 bytes", "0x50000000"]),
        ("ldr r0, =0x20001800\n  str r0, [r0]", ["write of 4 bytes", "0x20001800"]),
        (
            "ldr r0, =0xE000E100\n  ldrb r1, [r0]",
            ["read of 1 byte", "0xe000e100", "word"],
        ),
        ("ldr r0, =0x08000000\n  str r0, [r0]", ["write", "0x08000000", "read-only"]),
        ("wfi", ["WFI with nothing that can wake"]),
    ],
)
def test_bad_accesses_and_a_dead_sleep_are_errors_naming_the_pc(
    tmp_path: Path, code: str, words: list[str]
) -> None:
    body = f".thumb_func\nreset:\n  nop\n  {code}\n  bkpt #0\n"
    elf = image(tmp_path, body)
    out = run(elf, ok=False)
    for w in words:
        assert w in out["error"], out["error"]
    # the PC named is the faulting instruction's (the last before the BKPT)
    with elf.open("rb") as f:
        syms = {
            s.name: s["st_value"]
            for s in ELFFile(f).get_section_by_name(".symtab").iter_symbols()
        }
    reset = syms["reset"] & ~1
    assert "emulation error at PC 0x080000" in out["error"]
    pc = int(out["error"].split("PC ")[1].split()[0], 16)
    assert reset < pc < reset + 12


LOOP = """
.thumb_func
reset:
  bl bench_measured_loop
  nop
  bkpt #0
.global bench_measured_loop
.thumb_func
bench_measured_loop:
  push {r4, lr}
  movs r0, #5
  adr r1, table
again:
  ldr r2, [r1]
  adds r1, r1, #4
  subs r0, r0, #1
  cmp r0, #2
  beq skip
  muls r2, r2
skip:
  cmp r0, #0
  bne again
  movs r4, #0
  mov r3, lr
  pop {r4, pc}
.ltorg
.align 2
table: .word 1, 2, 3, 4, 5, 6
"""


def test_the_cycle_model_agrees_with_tests_m0_emulator(tmp_path: Path) -> None:
    # One table (scripts/gen_m0_cycles.py writes the C table from emulator.py's sets): the
    # same function costs the same cycles in both, taken and untaken branches included (the
    # part at reset: HSI 8 MHz, zero wait states).
    elf = image(tmp_path, LOOP)
    out = run(elf, "--measure", "bench_measured_loop")
    # the Python machine has flash at 0: the image's bytes from 0x08000000 there
    with elf.open("rb") as f:
        e = ELFFile(f)
        data = e.get_section_by_name(".text").data()
        syms = {
            s.name: s["st_value"]
            for s in e.get_section_by_name(".symtab").iter_symbols()
        }
    flash = data.ljust(0x1000, b"\0")
    entry = (syms["bench_measured_loop"] & ~1) - 0x08000000
    reset = (syms["reset"] & ~1) - 0x08000000
    counter, _, _ = emulator.emulate(flash, reset, reset + 6, {entry})
    assert len(counter.calls) == 1
    assert out["measured"] == [counter.calls[0][0]]
    # by hand: push 3; movs 1; adr 1; 5 x (ldr 2, adds 1, subs 1, cmp 1, beq 1|3, cmp 1,
    # bne 1|3) + 4 muls; movs 1; mov 1; pop {r4, pc} 4 + N (N = 2)
    by_hand = (
        3
        + 1
        + 1
        + 5 * (2 + 1 + 1 + 1 + 1)
        + (4 * 1 + 1 * 3)
        + 4
        + (4 * 3 + 1)
        + 1
        + 1
        + 6
    )
    assert out["measured"] == [by_hand]


def test_every_instruction_of_an_image_has_the_pythons_cost(tmp_path: Path) -> None:
    # The C decoder (capstone, as emulator.cost) and the generated table on every instruction
    # of .text: the same cycles, or both without a timing.
    elf = image(tmp_path, LOOP)
    with elf.open("rb") as f:
        text = ELFFile(f).get_section_by_name(".text")
        addr, size = text["sh_addr"], text["sh_size"]
    done = subprocess.run(
        [str(driver()), str(elf), "--cycles-of", f"{addr + 0xC0:x}:{size - 0xC0:x}"],
        capture_output=True, text=True, check=True,
    )  # fmt: skip
    rows = [json.loads(line) for line in done.stdout.splitlines()]
    import capstone

    md = capstone.Cs(
        capstone.CS_ARCH_ARM, capstone.CS_MODE_THUMB | capstone.CS_MODE_MCLASS
    )
    md.detail = True
    with elf.open("rb") as f:
        blob = ELFFile(f).get_section_by_name(".text").data()
    compared = 0
    for r in rows:
        off = r["addr"] - addr
        insn = next(md.disasm(blob[off : off + 4], r["addr"]), None)
        if insn is None:
            continue
        try:
            cyc, cond = emulator.cost(insn)
        except emulator.EmulatorError:
            assert r["cycles"] == 0, r
            continue
        assert (r["cycles"], r["taken"]) == ((1, 3) if cond else (cyc, cyc)), r
        compared += 1
    assert compared >= 15


def test_icer_and_icpr_keep_an_interrupt_from_running(tmp_path: Path) -> None:
    # ICER disables IRQ0: pending, not taken; ICPR clears it: enabling again takes nothing;
    # pending again and enabled: taken (PM0215 §4.2.3-4.2.6).
    body = f"""
.thumb_func
reset:
{NVIC}
  ldr r6, =0xE000E180  @ ICER
  movs r0, #1
  str r0, [r6]
  ldr r6, =0xE000E200  @ ISPR
  str r0, [r6]
  nop
  ldr r6, =0xE000E200
  ldr r1, [r6]         @ pending reads back
  ldr r2, =seen
  str r1, [r2]
  ldr r6, =0xE000E280  @ ICPR
  str r0, [r6]
  ldr r6, =0xE000E100
  str r0, [r6]         @ enabled again: nothing pending
  nop
  ldr r6, =count
  ldr r1, [r6]
  ldr r2, =before
  str r1, [r2]
  ldr r6, =0xE000E200
  str r0, [r6]         @ pending and enabled: taken
  nop
  bkpt #0
.thumb_func
irq0:
  ldr r0, =count
  ldr r1, [r0]
  adds r1, r1, #1
  str r1, [r0]
  bx lr
.bss
.global count, before, seen
count: .word 0
before: .word 0
seen: .word 0
"""
    out = run(
        image(tmp_path, body, {16: "irq0"}),
        "--read", "seen", "--read", "before", "--read", "count",
    )  # fmt: skip
    assert out["read"] == {"seen": [1], "before": [0], "count": [1]}


def test_shpr3_icsr_and_sleeponexit(tmp_path: Path) -> None:
    # SysTick at priority 0xC0 (SHPR3 bits 31:30), IRQ0 at 0x40: pended from the SysTick
    # handler, IRQ0 preempts it; ICSR.VECTACTIVE reads 15 in the SysTick handler and 16 in
    # IRQ0's.  SCR.SLEEPONEXIT: after the handler the thread does not run again (it would
    # count), the part sleeps to the next wrap (PM0215 §4.3.3, §4.3.6, §4.3.10).
    body = f"""
.thumb_func
reset:
{NVIC}
  ldr r6, =0xE000E400
  movs r0, #0x40
  str r0, [r6]         @ IRQ0 priority 0x40
  ldr r6, =0xE000ED20
  ldr r0, =0xC0000000
  str r0, [r6]         @ SysTick priority 0xC0
  ldr r6, =0xE000ED10
  movs r0, #2
  str r0, [r6]         @ SLEEPONEXIT
{SYSTICK_1MS}
thread:
  ldr r0, =thread_runs
  ldr r1, [r0]
  adds r1, r1, #1
  str r1, [r0]
  wfi
  b thread
.thumb_func
systick:
  push {{lr}}
  ldr r6, =0xE000ED04
  ldr r0, [r6]
  ldr r1, =vect_systick
  str r0, [r1]
  ldr r6, =0xE000E200
  movs r0, #1
  str r0, [r6]         @ pend IRQ0: it preempts
  nop
  ldr r0, =ticks
  ldr r1, [r0]
  adds r1, r1, #1
  str r1, [r0]
  cmp r1, #3
  bne 1f
  bkpt #0
1:
  pop {{pc}}
.thumb_func
irq0:
  ldr r6, =0xE000ED04
  ldr r0, [r6]
  ldr r1, =vect_irq0
  str r0, [r1]
  ldr r0, =ticks
  ldr r1, [r0]
  ldr r2, =irq_at
  str r1, [r2]         @ the SysTick handler had not counted yet
  bx lr
.bss
.global ticks, thread_runs, vect_systick, vect_irq0, irq_at
ticks: .word 0
thread_runs: .word 0
vect_systick: .word 0
vect_irq0: .word 0
irq_at: .word 0
"""
    out = run(
        image(tmp_path, body, {15: "systick", 16: "irq0"}),
        "--read", "ticks", "--read", "thread_runs", "--read", "vect_systick",
        "--read", "vect_irq0", "--read", "irq_at",
    )  # fmt: skip
    r = out["read"]
    assert out["halted"] and r["ticks"] == [3]
    assert r["thread_runs"] == [1]  # SLEEPONEXIT: the thread never ran again
    assert r["vect_systick"][0] & 0x3F == 15 and r["vect_irq0"][0] & 0x3F == 16
    assert r["irq_at"] == [
        2
    ]  # IRQ0 ran inside the 3rd SysTick handler, before its count
    assert out["tail_chains"] == 0 and out["exceptions"] == 6


def test_48_mhz_with_zero_wait_states_is_an_error(tmp_path: Path) -> None:
    # HSI/2 x 12 = 48 MHz through the PLL with FLASH_ACR.LATENCY left 0: RM0091 §3.5.1 allows
    # zero wait states only up to 24 MHz.
    body = """
.thumb_func
reset:
  ldr r6, =0x40021000  @ RCC
  ldr r0, =(10 << 18)  @ CFGR: PLLMUL x12, PLLSRC HSI/2
  str r0, [r6, #4]
  ldr r0, [r6]
  ldr r1, =(1 << 24)   @ PLLON
  orrs r0, r1
  str r0, [r6]
  ldr r1, =(1 << 25)
wait:
  ldr r0, [r6]
  tst r0, r1           @ PLLRDY
  beq wait
  ldr r0, [r6, #4]
  movs r1, #2          @ SW = PLL
  orrs r0, r1
  str r0, [r6, #4]
spin:
  b spin
"""
    out = run(image(tmp_path, body), ok=False)
    assert "RM0091 §3.5.1" in out["error"] and "LATENCY" in out["error"], out["error"]

"""host_sim --controller-image: the controller node's STM32F042 image (make firmware-stm32f0)
run instruction by instruction on the emulated MCU, on the same bus as the leg nodes, walks
with the same frames in the same order as the host-built controller node (docs/simulator.md
"The controller image on the simulated machine").

The candump logs are compared byte for byte: ids, data, order and timestamps.  The image's
frames leave 0.07..0.8 ms after its SysTick (its interrupt latency and step time, reported in
the summary), inside the host tick in which the host-built node sends its own, so the logged
timestamps (the tick's) are identical."""

from __future__ import annotations

import json
import os
import subprocess
from functools import cache
from pathlib import Path
from typing import Any

import pytest

from tests.python.host_sim_binary import ROOT, assemble_image, built, locked_make

IMAGE = ROOT / "build" / "stm32f0" / "locomata-ctrl.elf"
SHORT = ("--duration", "3", "--settle", "0.5")


@cache
def image() -> Path:
    locked_make("firmware-stm32f0")
    return IMAGE


STDERR: dict[str, str] = {}


def run(
    tmp: Path, name: str, *args: str, env: dict[str, str] | None = None
) -> tuple[bytes, dict[str, Any]]:
    log = tmp / f"{name}.log"
    done = subprocess.run(
        [str(built()), "--no-progress", *args, "--log", str(log), "--json"],
        capture_output=True,
        text=True,
        check=False,
        timeout=300,
        env={**os.environ, **(env or {})},
    )
    assert done.returncode == 0, done.stderr
    STDERR[name] = done.stderr
    return log.read_bytes(), json.loads(done.stdout)


def pair(
    tmp: Path,
    *args: str,
    env: dict[str, str] | None = None,
    image_args: tuple[str, ...] = (),
) -> tuple[bytes, dict[str, Any], bytes, dict[str, Any]]:
    """The host-built node's run and the image's, with the same arguments (and image_args for
    the image's run only)."""
    host_log, host = run(tmp, "host", *args)
    img_log, img = run(
        tmp, "image", "--controller-image", str(image()), *image_args, *args, env=env
    )
    return host_log, host, img_log, img


@pytest.mark.parametrize("controller", ["sync", "async", "async_robust"])
def test_the_crawl_walks_with_the_host_builds_frames(
    tmp_path: Path, controller: str
) -> None:
    host_log, host, img_log, img = pair(tmp_path, "--controller", controller, *SHORT)
    assert img_log == host_log  # ids, data, order and timestamps
    assert len(img_log.splitlines()) > 900
    assert img["distance_m"] == host["distance_m"] and img["distance_m"] > 0.1
    m = img["image"]
    assert m["overruns"] == 0 and m["watchdog_resets"] == 0 and m["wire_lost"] == 0
    assert m["node_status"]["stage"] == "running" and not m["hse_fallback"]
    # the configuration page host_sim wrote, as the node read it (LM_CFGPAGE_OK = 0)
    page = {k: m["node_status"][k] for k in ("config", "gait_id", "min_support_legs")}
    assert page == {"config": 0, "gait_id": img["gait_id"], "min_support_legs": 3}
    assert m["node_status"]["step_period_us"] == 2000
    assert m["clock"] == "PLL from HSE/PREDIV" and m["hclk_hz"] == 48_000_000
    assert m["flash_latency"] == 1  # RM0091 §3.5.1: 48 MHz needs one wait state
    # one step per 2 ms tick from the first SysTick (3.5 s: 1750 steps)
    assert m["cycles_per_step"]["steps"] == 1750 == m["node_status"]["steps"]
    # a step within the tick: fewer cycles than 2 ms at 48 MHz
    assert 0 < m["cycles_per_step"]["min"] <= m["cycles_per_step"]["max"] < 96_000
    assert m["irq_latency"]["systick"]["entries"] >= 3500  # every 1 ms
    assert m["irq_latency"]["can"]["entries"] > 0
    # 16 cycles of entry at least (TRM), and well under a microsecond at 48 MHz
    for irq in ("systick", "can"):
        assert 16 <= m["irq_latency"][irq]["max_cycles"] < 100
    # every frame the node sent went on the bus in the tick of its step
    assert (
        m["tx"]["frames"]
        == m["bxcan"]["tx_frames"]
        == host["frames"] - m["rx"]["frames_read"]
    )
    assert 0 < m["tx"]["after_tick_min_s"] <= m["tx"]["after_tick_max_s"] < 0.0018
    # a frame waits in the FIFO far less than the next one takes on a 500 kbit/s wire (94 us)
    assert m["rx"]["fifo_to_read_max_s"] < 94e-6
    assert m["bxcan"]["rx_overruns"] == 0 and m["driver"]["fifo_overrun"] == 0


@pytest.mark.parametrize("period", ["0.002", "0.008"])
def test_the_combinational_controller_on_a_markov_gait(
    tmp_path: Path, period: str
) -> None:
    # No quadruped gait of the catalog is Markov with three feet down (--list-gaits): the
    # hexapod's ripple is.  At the default 2 ms and at 8 ms (the hexapod's physics step) the
    # image matches the host build byte for byte.  (The step that takes the SELECT built the
    # network in about 183,000 cycles, 3.8 ms, until combinational.c stopped validating the
    # gait once per row: now about 30,000.)
    args = (
        "--machine",
        "hexapod",
        "--gait",
        "hexapod_ripple",
        "--controller",
        "combinational",
    )
    host_log, _, img_log, img = pair(
        tmp_path, *args, "--control-period", period, *SHORT
    )
    assert img_log == host_log
    assert img["image"]["overruns"] == 0
    assert img["image"]["cycles_per_step"]["max"] < 48_000  # within 1 ms at 48 MHz
    assert img["image"]["node_status"]["step_period_us"] == round(float(period) * 1e6)
    assert img["image"]["node_status"]["gait_id"] == img["gait_id"] == 23


def test_an_overrun_is_counted_and_its_frames_fall_in_the_next_tick(
    tmp_path: Path,
) -> None:
    # --image-guard 0.0017: a tick's frames reach the wire 1.7 ms before the SysTick of its
    # step, so a step has 0.3 ms (14,400 cycles) before the next tick's frames arrive: the
    # crawl's longest steps (about 17,000 cycles) run past it, counted as overruns; their
    # frames leave one tick later, the same frames otherwise.
    host_log, _, img_log, img = pair(
        tmp_path,
        *SHORT,
        env={"SIM_IMAGE_DEBUG": "1"},
        image_args=("--image-guard", "0.0017"),
    )
    m = img["image"]
    assert m["overruns"] >= 2
    # SIM_IMAGE_DEBUG names each overrun's tick (docs/simulator.md)
    assert STDERR["image"].count("overrun at tick ") == m["overruns"]
    assert "overrun" not in STDERR["host"]
    assert m["cycles_per_step"]["max"] > 14_400  # longer than the 0.3 ms left
    # the late frames leave in the next tick's window [D_k+1, D_k+2), some before its SysTick
    assert m["tx"]["after_tick_min_s"] < 0

    def frames(log: bytes) -> list[bytes]:
        return [line.split()[2] for line in log.splitlines()]

    assert sorted(frames(img_log)) == sorted(frames(host_log))
    assert img_log != host_log  # the late frames' timestamps are a tick later


@pytest.mark.parametrize(
    "spec",
    [
        "busoff:node=controller@1.5",
        "silent:node=controller@1.5",
        "delay:node=controller,ms=30@1.5",
        "drop:rate=0.1@1",
        "garbage:rate=0.2@1",
        "busoff:node=leg2@1.5",
    ],
)
def test_injected_bus_faults_reach_the_same_safe_states(
    tmp_path: Path, spec: str
) -> None:
    host_log, host, img_log, img = pair(tmp_path, "--inject", spec, *SHORT)
    assert img_log == host_log
    assert img["faults"] == host["faults"] and img["injections"] == host["injections"]
    m = img["image"]
    if spec.startswith("busoff:node=controller"):
        # every attempt a bit error (TEC += 8): bus-off, and the driver refuses sends
        assert host["faults"] and m["bxcan"]["bus_off_entries"] >= 1
        assert m["driver"]["tx_refused_busoff"] > 0 and m["tx"]["refused"] > 0
        # a failed attempt keeps the wire for its error frame (18 bit times, 36 us), so the
        # driver's interrupt sees each recovery (ABOM, 128 x 11 bits) and each new bus-off:
        # its count and the model's agree; retransmitted at once they did not (1 against 710)
        assert m["driver"]["boff_entries"] == m["bxcan"]["bus_off_entries"] > 1
        assert m["node_status"]["stage"] == "running"
    if spec.startswith("garbage"):
        # the random frames meet the hardware filters: none reaches the FIFO
        assert m["bxcan"]["rx_filtered"] == img["injected_frames"]["garbage"] > 0


@pytest.mark.parametrize(
    ("args", "changes"),
    [
        # a gait change with a transition plan (sync) and the asynchronous splice
        (("--schedule", "0:crawl:6,4:rs_walk_lateral_43:4", "--duration", "10"), 1),
        (
            ("--controller", "async", "--schedule", "0:crawl:6,4:rs_walk_lateral_43:4",
             "--duration", "8"),
            1,
        ),
        # speed alone, and a change the node refuses (no plan from the crawl to the trot)
        (("--schedule", "0:crawl:6,3:crawl:4,6:trot:4", "--duration", "8"), 1),
        # the hexapod: tripod -> ripple (a plan from the table in flash)
        (
            ("--machine", "hexapod", "--schedule", "0:hexapod_tripod:6,4:hexapod_ripple:7",
             "--duration", "12"),
            1,
        ),
    ],
)  # fmt: skip
def test_gait_and_speed_changes_while_walking_as_the_host_build(
    tmp_path: Path, args: tuple[str, ...], changes: int
) -> None:
    # --schedule follows the image's cycle time in its status word (cycle_us): the same
    # transitions, started and completed at the same instants, and the same log
    host_log, host, img_log, img = pair(tmp_path, "--settle", "0.5", *args)
    assert img_log == host_log
    assert img["transitions"] == host["transitions"]
    assert sum(t["refused"] is None for t in img["transitions"]) == changes
    refused = [t["refused"] for t in img["transitions"] if t["refused"] is not None]
    assert refused == (
        [{"fault": "bad_config", "reason": "support"}] if "trot" in str(args) else []
    )
    assert img["image"]["overruns"] == 0 and img["faults"] == host["faults"]


def test_a_board_without_the_crystal_falls_back_to_hsi(tmp_path: Path) -> None:
    host_log, _, img_log, img = pair(tmp_path, "--duration", "1", "--settle", "0.5")
    nohse_log, nohse = run(
        tmp_path, "nohse", "--controller-image", str(image()), "--image-no-hse",
        "--duration", "1", "--settle", "0.5",
    )  # fmt: skip
    assert not img["image"]["hse_fallback"]
    m = nohse["image"]
    assert m["hse_fallback"] and m["clock"] == "PLL from HSI/2"
    assert m["node_status"]["wait_timeouts"] & 1  # LM_STM32F0_WAIT_HSERDY
    assert m["hclk_hz"] == 48_000_000  # HSI/2 x 12: the same frames
    assert nohse_log == img_log == host_log


def test_bad_images_are_errors_naming_the_file(tmp_path: Path) -> None:
    text = tmp_path / "notes.txt"
    text.write_text("not an image\n")
    wrong = tmp_path / "x86.elf"
    data = bytearray(image().read_bytes())
    data[18:20] = (3).to_bytes(2, "little")  # e_machine = EM_386
    wrong.write_bytes(bytes(data))
    big = tmp_path / "big.elf"
    src = tmp_path / "big.s"
    src.write_text(
        ".syntax unified\n.thumb\n.text\n.word 0x20001800\n.word 9\n.space 33000\n"
    )
    subprocess.run(
        ["arm-none-eabi-as", "-o", str(tmp_path / "big.o"), str(src)], check=True
    )
    subprocess.run(
        ["arm-none-eabi-ld", "-Ttext=0x08000000", "-e", "0x08000008", "-o", str(big),
         str(tmp_path / "big.o")],
        check=True,
    )  # fmt: skip
    cases = [
        (tmp_path / "missing.elf", "cannot open"),
        (text, "not an ELF file"),
        (wrong, "ELF machine 3, not ARM"),
        (big, "does not fit the part's flash"),
    ]
    for path, words in cases:
        done = subprocess.run(
            [str(built()), "--controller-image", str(path), "--json", "--no-progress"],
            capture_output=True,
            text=True,
            check=False,
            timeout=60,
        )
        assert done.returncode == 2, (path, done.stderr)
        err = json.loads(done.stdout)["error"]
        assert str(path) in err and words in err, err
        assert "Traceback" not in done.stderr


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (("--gait-file", "g.json"), "not with --gait-file"),
        (("--role", "plant", "--can", "vcan0"), "--role both only"),
        (("--can", "vcan0"), "in-process bus"),
        (("--control-period", "0.0025"), "--control-period"),
        (("--image-guard", "0.002"), "shorter than the control period (2000 us)"),
        (("--image-guard", "0.0000015"), "a whole number of microseconds"),
    ],
)
def test_options_that_cannot_apply_to_an_image_are_usage_errors(
    args: tuple[str, ...], words: str
) -> None:
    done = subprocess.run(
        [str(built()), "--controller-image", str(image()), *args, "--no-progress"],
        capture_output=True,
        text=True,
        check=False,
        timeout=60,
    )
    assert done.returncode == 2 and words in done.stderr, done.stderr


@pytest.mark.parametrize("args", [("--image-no-hse",), ("--image-guard", "0.001")])
def test_image_options_need_an_image(args: tuple[str, ...]) -> None:
    done = subprocess.run(
        [str(built()), *args],
        capture_output=True,
        text=True,
        check=False,
        timeout=60,
    )
    assert done.returncode == 2 and "--controller-image" in done.stderr


def test_the_text_summary_has_the_image_section(tmp_path: Path) -> None:
    done = subprocess.run(
        [
            str(built()),
            "--controller-image",
            str(image()),
            "--duration",
            "0.5",
            "--no-progress",
        ],
        capture_output=True,
        text=True,
        check=True,
        timeout=60,
    )
    for row in ("controller image", "cycles per step", "interrupt latency", "image health",
                "node status", "emulation"):  # fmt: skip
        assert row in done.stdout, row


def test_the_cycle_model_charges_every_instruction_of_the_image_as_tests_m0(
    tmp_path: Path,
) -> None:
    # The C table (generated from tests/m0/emulator.py) and the C decoder on every instruction
    # of the port's .text, decoded linearly as capstone does (literal pools decode as whatever
    # they look like: both sides then agree on a cost or on having none).
    import capstone
    from elftools.elf.elffile import ELFFile

    from tests.m0 import emulator
    from tests.python.test_host_sim_emu_core import driver

    with image().open("rb") as f:
        text = ELFFile(f).get_section_by_name(".text")
        addr, size, blob = text["sh_addr"], text["sh_size"], text.data()
    done = subprocess.run(
        [str(driver()), str(image()), "--cycles-of", f"{addr:x}:{size:x}"],
        capture_output=True, text=True, check=True, timeout=120,
    )  # fmt: skip
    md = capstone.Cs(
        capstone.CS_ARCH_ARM, capstone.CS_MODE_THUMB | capstone.CS_MODE_MCLASS
    )
    md.detail = True
    compared = untimed = 0
    for line in done.stdout.splitlines():
        r = json.loads(line)
        off = r["addr"] - addr
        insn = next(md.disasm(blob[off : off + 4], r["addr"]), None)
        assert insn is not None and insn.size == r["size"], r
        try:
            cyc, cond = emulator.cost(insn)
        except emulator.EmulatorError:
            assert r["cycles"] == 0 or insn.mnemonic == "wfi", r
            untimed += 1
            continue
        assert (r["cycles"], r["taken"]) == ((1, 3) if cond else (cyc, cyc)), r
        compared += 1
    assert compared > 5000, (compared, untimed)


def host_sim_error(elf: Path) -> tuple[int, str]:
    done = subprocess.run(
        [
            str(built()),
            "--controller-image",
            str(elf),
            "--duration",
            "0.5",
            "--no-progress",
        ],
        capture_output=True,
        text=True,
        check=False,
        timeout=60,
    )
    return done.returncode, done.stderr


def test_an_image_that_never_starts_systick_is_an_error(tmp_path: Path) -> None:
    elf = assemble_image(tmp_path, ".thumb_func\nreset:\n  b reset\n")
    rc, err = host_sim_error(elf)
    assert (
        rc == 1 and str(elf) in err and "did not enable SysTick within 500 ms" in err
    ), err


def test_a_node_that_halts_is_an_error_naming_why(tmp_path: Path) -> None:
    # The port's status word (firmware/port/stm32f0/stm32f0_port.h): stage 7 (halted), halt 1
    # (a bad configuration page).  This image starts SysTick, then says it halted.
    body = """
.thumb_func
reset:
  ldr r0, =0xE000E010
  ldr r1, =7999
  str r1, [r0, #4]
  movs r1, #5          @ ENABLE, CLKSOURCE = HCLK, no interrupt
  str r1, [r0]
  ldr r0, =lm_stm32f0_status
  movs r1, #7
  str r1, [r0, #4]     @ stage: halted
  movs r1, #1
  str r1, [r0, #48]    @ halt: LM_STM32F0_HALT_CONFIG
loop:
  b loop
.bss
.global lm_stm32f0_status
.type lm_stm32f0_status, %object
.size lm_stm32f0_status, 80
lm_stm32f0_status: .space 80
"""
    rc, err = host_sim_error(assemble_image(tmp_path, body))
    assert rc == 1 and "the node halted: bad configuration page" in err, err


def test_the_docs_state_the_images_size_report() -> None:
    # docs/porting.md's memory budget and the README quote `make firmware-stm32f0`'s size
    # report (build/stm32f0/size.json): a change to the firmware that moves them fails here
    image()
    size = json.loads((ROOT / "build" / "stm32f0" / "size.json").read_text())
    used, free = size["flash_used_bytes"], size["flash_free_bytes"]
    porting = (ROOT / "docs" / "porting.md").read_text()
    assert f"| 32,768 | {used:,} ({used / 32768 * 100:.1f} %) | {free:,} |" in porting
    ram = size["ram_used_bytes"]
    assert (
        f"| 6,144 | {ram:,} ({ram / 6144 * 100:.1f} %) | {size['ram_free_bytes']} |"
        in porting
    )
    assert (
        f"the transition tables, the port) | {size['flash_sections']['.text']:,} |"
        in porting
    )
    assert f"**Flash.** {free:,} bytes are left" in porting
    readme = (ROOT / "README.md").read_text()
    assert f"{used:,} of 32,768 bytes of flash" in readme
    assert f"{ram:,} of 6,144 of RAM" in readme

"""scripts/run-fuzz.sh and `make fuzz`: every option docs/fuzzing.md documents does what it says.

The script is run on a fake harness (a shell script standing in for a libFuzzer binary: it
records its arguments and prints libFuzzer's final statistics), so these tests need no clang
and take well under a second; that the real harnesses honour FUZZ_MAX_STEPS is checked by
tests/fuzz/check-options.sh in suite fuzz-short, with the real binaries.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "scripts" / "run-fuzz.sh"

# A stand-in for build/fuzz/fuzz_fake: appends "NAME ARGS... steps=FUZZ_MAX_STEPS" to
# calls.log, then prints the lines run-fuzz.sh reads (executions = -runs when given, else 77;
# a -runs=0 replay prints none), and fails when $FAKE_FAIL names this binary.
FAKE = r"""#!/bin/sh
echo "$0 $* steps=${FUZZ_MAX_STEPS:-default}" >> "$FAKE_LOG"
runs=77
for a in "$@"; do case $a in -runs=*) runs=${a#-runs=} ;; esac; done
[ "$runs" = -1 ] && runs=77
if [ "${FAKE_FAIL:-}" = "$0" ]; then echo "*** invariant violated at fake.c:1: x"; exit 1; fi
[ "$runs" = 0 ] && { echo "#5	DONE   cov: 3 ft: 4 corp: 5/10b"; exit 0; }
echo "#$runs	DONE   cov: 11 ft: 22 corp: 33/100b lim: 4 exec/s: 1000 rss: 1Mb"
echo "stat::number_of_executed_units: $runs"
echo "stat::average_exec_per_sec:     1000"
"""


@pytest.fixture()
def tree(tmp_path: Path) -> Path:
    """A working directory with seeds for harness `fake` and both flavours of it built."""
    (tmp_path / "tests/fuzz/corpus/fake").mkdir(parents=True)
    (tmp_path / "tests/fuzz/corpus/fake/seed-1").write_bytes(b"x")
    for d in ("build/fuzz", "build/fuzz/fast"):
        (tmp_path / d).mkdir(parents=True, exist_ok=True)
        fake = tmp_path / d / "fuzz_fake"
        fake.write_text(FAKE, encoding="utf-8")
        fake.chmod(0o755)
    return tmp_path


def run(
    tree: Path, mode: str, name: str = "fake", **env: str
) -> tuple[subprocess.CompletedProcess[str], list[str]]:
    log = tree / "calls.log"
    log.unlink(missing_ok=True)
    e = {k: v for k, v in os.environ.items() if not k.startswith("FUZZ_")}
    e.update(env, FAKE_LOG=str(log))
    r = subprocess.run(
        ["sh", str(SCRIPT), mode, "build/fuzz", name],
        cwd=tree,
        env=e,
        capture_output=True,
        text=True,
        timeout=30,
        check=False,
    )
    calls = log.read_text(encoding="utf-8").splitlines() if log.exists() else []
    return r, calls


def args_of(call: str) -> list[str]:
    """The harness's arguments (without the steps= the fake appends)."""
    return call.split()[1:-1]


def test_the_default_is_60_seconds_and_no_run_limit(tree: Path) -> None:
    r, calls = run(tree, "long")
    assert r.returncode == 0, r.stdout + r.stderr
    assert len(calls) == 1 and calls[0].split()[0] == "build/fuzz/fuzz_fake"
    a = args_of(calls[0])
    assert "-max_total_time=60" in a and "-runs=-1" in a
    # the working corpus first (written), the committed seeds second (read)
    assert a[-2:] == ["build/fuzz/corpus/fake", "tests/fuzz/corpus/fake"]
    line = next(ln for ln in r.stdout.splitlines() if ln.startswith("  fake"))
    assert line.split()[1:3] == ["77", "execs"] and "cov    11" in line and "ok" in line
    assert "(asan, " in line


def test_fuzz_seconds_sets_the_time_limit(tree: Path) -> None:
    r, calls = run(tree, "long", FUZZ_SECONDS="7")
    assert r.returncode == 0
    a = args_of(calls[0])
    assert "-max_total_time=7" in a and "-runs=-1" in a


def test_fuzz_runs_sets_the_executions_and_lifts_the_time_limit(tree: Path) -> None:
    r, calls = run(tree, "long", FUZZ_RUNS="1234")
    assert r.returncode == 0
    a = args_of(calls[0])
    assert "-runs=1234" in a and "-max_total_time=0" in a  # 0: no time limit
    assert " 1234 execs" in r.stdout


def test_fuzz_runs_and_seconds_together_stop_at_whichever_comes_first(
    tree: Path,
) -> None:
    r, calls = run(tree, "long", FUZZ_RUNS="500", FUZZ_SECONDS="9")
    assert r.returncode == 0
    a = args_of(calls[0])
    assert "-runs=500" in a and "-max_total_time=9" in a


def test_the_fast_flavour_runs_the_fast_binary_then_replays_the_corpus_under_asan(
    tree: Path,
) -> None:
    r, calls = run(tree, "long", FUZZ_FLAVOUR="fast", FUZZ_RUNS="100")
    assert r.returncode == 0, r.stdout + r.stderr
    assert [c.split()[0] for c in calls] == [
        "build/fuzz/fast/fuzz_fake",
        "build/fuzz/fuzz_fake",
    ]
    assert "-runs=100" in args_of(calls[0])
    replay = args_of(calls[1])
    assert replay[0] == "-runs=0" and replay[-1] == "build/fuzz/corpus/fake"
    assert "tests/fuzz/corpus/fake" not in replay
    # the numbers shown are the fast run's
    assert " 100 execs" in r.stdout and "(fast, " in r.stdout


def test_a_failing_asan_replay_fails_the_run(tree: Path) -> None:
    r, _ = run(tree, "long", FUZZ_FLAVOUR="fast", FAKE_FAIL="build/fuzz/fuzz_fake")
    assert r.returncode == 1
    assert "FAIL (ASan replay of the corpus" in r.stdout
    assert "invariant violated" in r.stderr


def test_a_failing_run_fails_and_names_the_log(tree: Path) -> None:
    r, _ = run(tree, "long", FAKE_FAIL="build/fuzz/fuzz_fake")
    assert r.returncode == 1
    assert "FAIL (see build/fuzz/fake.long.log)" in r.stdout


def test_the_short_suite_always_runs_the_sanitized_build(tree: Path) -> None:
    r, calls = run(
        tree,
        "short",
        FUZZ_FLAVOUR="fast",
        FUZZ_RUNS="5",
        FUZZ_SECONDS="3",
        FUZZ_MAX_STEPS="7",
    )
    assert r.returncode == 0, r.stdout + r.stderr
    assert {c.split()[0] for c in calls} == {"build/fuzz/fuzz_fake"}
    # replay of the seeds, then the fixed runs (FUZZ_SHORT_RUNS_NAME, 10000 for others)
    assert args_of(calls[0])[0] == "-runs=0"
    assert "-runs=10000" in args_of(calls[1])
    assert not any("-max_total_time" in a for c in calls for a in args_of(c))
    assert all(
        c.endswith(" steps=default") for c in calls
    )  # FUZZ_MAX_STEPS not passed on
    # nor are bad values of the long runs' settings an error there
    r, _ = run(tree, "short", FUZZ_FLAVOUR="msan", FUZZ_RUNS="x")
    assert r.returncode == 0, r.stderr


def test_fuzz_max_steps_reaches_the_harness_in_long_runs(tree: Path) -> None:
    r, calls = run(tree, "long", FUZZ_FLAVOUR="fast", FUZZ_MAX_STEPS="384")
    assert r.returncode == 0
    assert len(calls) == 2 and all(
        c.endswith(" steps=384") for c in calls
    )  # and the replay


def test_fuzz_short_runs_name_overrides_one_harness(tree: Path) -> None:
    (tree / "tests/fuzz/corpus/ctrlnode").mkdir()
    (tree / "tests/fuzz/corpus/ctrlnode/seed-1").write_bytes(b"x")
    (tree / "build/fuzz/fuzz_ctrlnode").symlink_to(tree / "build/fuzz/fuzz_fake")
    r, calls = run(tree, "short", "ctrlnode")
    assert r.returncode == 0
    assert "-runs=20000" in args_of(calls[1])  # the default of docs/fuzzing.md
    r, calls = run(tree, "short", "ctrlnode", FUZZ_SHORT_RUNS_ctrlnode="321")
    assert r.returncode == 0
    assert "-runs=321" in args_of(calls[1])


@pytest.mark.parametrize(
    ("env", "message"),
    [
        ({"FUZZ_RUNS": "10M"}, "FUZZ_RUNS must be a number of executions, not '10M'"),
        (
            {"FUZZ_SECONDS": "1.5"},
            "FUZZ_SECONDS must be a whole number of seconds, not '1.5'",
        ),
        ({"FUZZ_FLAVOUR": "msan"}, "FUZZ_FLAVOUR must be asan or fast, not 'msan'"),
    ],
)
def test_bad_values_are_refused_by_name(
    tree: Path, env: dict[str, str], message: str
) -> None:
    r, calls = run(tree, "long", **env)
    assert r.returncode == 2 and message in r.stderr and calls == []


def test_a_missing_flavour_is_named(tree: Path) -> None:
    (tree / "build/fuzz/fast/fuzz_fake").unlink()
    r, _ = run(tree, "long", FUZZ_FLAVOUR="fast")
    assert r.returncode == 2 and "no harness build/fuzz/fast/fuzz_fake" in r.stderr


def test_make_fuzz_passes_its_variables_and_builds_the_flavour_asked_for() -> None:
    def dry(*args: str) -> str:
        e = {k: v for k, v in os.environ.items() if not k.startswith("FUZZ")}
        r = subprocess.run(
            ["make", "-n", "-B", "fuzz", *args],
            cwd=ROOT,
            env=e,
            capture_output=True,
            text=True,
            timeout=60,
            check=False,
        )
        assert r.returncode == 0, r.stderr
        return r.stdout

    out = dry("FUZZ=can_codec", "FUZZ_RUNS=5", "FUZZ_SECONDS=3", "FUZZ_FLAVOUR=fast")
    assert "FUZZ_SECONDS=3 FUZZ_RUNS=5 FUZZ_FLAVOUR=fast" in out
    assert "scripts/run-fuzz.sh long build/fuzz can_codec" in out
    assert "FUZZ-LD build/fuzz/fast/fuzz_can_codec" in out
    assert "FUZZ-LD build/fuzz/fuzz_can_codec" not in out
    out = dry("FUZZ=gaitfile")
    assert "FUZZ_SECONDS= FUZZ_RUNS= FUZZ_FLAVOUR=asan" in out
    assert "scripts/run-fuzz.sh long build/fuzz gaitfile" in out
    assert "FUZZ-LD build/fuzz/fuzz_gaitfile" in out
    assert "FUZZ-LD build/fuzz/fast/" not in out

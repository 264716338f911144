#!/usr/bin/env python3
"""Check, and regenerate, the command-line examples in README.md and docs/*.md.

The convention (also in docs/building.md, "Examples in the docs"):

* A code block (fenced, or indented by four spaces) whose first line starts with ``$ `` is an
  **example**: every line starting with ``$ `` is a command, the lines after it up to the next
  ``$ `` are what it prints (stdout and stderr together), and a last line ``[exit N]`` is its
  exit status (no such line: 0).  In the expected output a line ``...`` stands for any number
  of lines, and ``…`` (U+2026) inside a line for any text.  An output that starts with ``{``
  is JSON: it is compared as data, and ``...`` in it stands for the members or elements left
  out (``{"a": 1, ...}``, ``[1, 2, ...]``).
* A ``sh`` fenced block without ``$ `` lines is a list of commands; each must be marked.
* An HTML comment on the line before a block says what to do with it:

  ``<!-- doc-example: skip (REASON) -->``
      an illustration, not run (a synopsis, a make target that takes minutes, two terminals);
  ``<!-- doc-example: run -->``
      a command list: every line is run in order and must exit 0 (its output is not shown);
  ``<!-- doc-example: noisy=NAME,NAME -->``
      values that differ from run to run: JSON keys (at any depth), or, in text output, the
      label a line starts with (``time``, ``time share``): the rest of such a line is not
      compared (the generator keeps the value written, a real one from an earlier run, so
      that rerunning it does not rewrite the doc for noise);
  ``<!-- doc-example: setup="COMMAND" -->``
      run COMMAND first (once per doc file; its output is not shown), e.g. the host_sim run
      whose log the example analyses;
  ``<!-- doc-example: when=no-socketcan -->``
      only where the kernel has no SocketCAN (the example shows that failure);
  ``<!-- doc-example: figure=FILE:DOCPATH -->``
      the example writes FILE, a picture the doc shows: the generator copies it to DOCPATH
      (the check does not compare pictures).

  Options combine: ``<!-- doc-example: setup="..." noisy=time -->``.

Figures that come from a longer command than an example (a benchmark) are tables preceded by

  ``<!-- figures: COMMAND -> FILE "TITLE" -->``

``scripts/gen_docs.py --figures`` runs each COMMAND once from the repository root and replaces
the table after the marker with the first table under the heading containing TITLE in FILE.
Other figures carry ``<!-- from: COMMAND -->``, naming the command that measured them.

Commands run under bash in a scratch folder per doc file that holds a symbolic link to every
top-level entry of the repository (so ``.venv/bin/locomata``, ``./host_sim/host_sim`` and
``scripts/...`` work as from the repository root) and a copy of every file of tests/data/
(so ``locomata analyze crawl_small.log`` works), with ``.venv/bin`` and ``host_sim/`` first on
PATH (so ``locomata`` and ``host_sim`` work too).

Usage:
    scripts/gen_docs.py            run every example and rewrite, in place, the outputs that
                                   changed (lines that still match, wildcards included, stay)
    scripts/gen_docs.py --check    only compare; a readable diff per mismatch, exit 1
    scripts/gen_docs.py --list     list the blocks and what is done with each
    scripts/gen_docs.py --figures  also rerun the figure commands (make bench-firmware, the
                                   host_sim runs of --sim-tables: minutes), rewrite their tables
    scripts/gen_docs.py --sim-tables FILE
                                   run host_sim and write docs/simulator.md's result tables
    scripts/gen_docs.py FILE ...   only these doc files

tests/python/test_docs.py runs the same check, one test per block.
"""

from __future__ import annotations

import argparse
import difflib
import json
import os
import re
import shlex
import shutil
import socket
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
DIRECTIVE = re.compile(r"^\s*<!--\s*doc-example:\s*(.*?)\s*-->\s*$")
FENCE = re.compile(r"^(\s*)(```+|~~~+)\s*([\w+-]*)")
EXIT = re.compile(r"^\[exit (\d+)\]$")
SHELL_LANGS = {"sh", "bash", "shell", "console"}
ELLIPSIS = "\u2026"
TIMEOUT_S = 300

#: Keys renamed by the decided JSON key convention (issue 9): a pattern that still names the old
#: key is regenerated under the new one when only the new one is in the output.
RENAMED = {
    "tau": "tau_s",
    "durations": "durations_s",
    "cycle_time_s": "tau_s",
    "bus_load_pct": "bus_load",
}


class DocError(Exception):
    """A block the checker cannot understand (bad directive, unmarked command list)."""


@dataclass
class Command:
    line: int  # 1-based line of the `$ ` line in the doc
    cmd: str
    expected: list[str]  # output lines, indentation removed, `[exit N]` removed
    exit: int
    exit_shown: bool


@dataclass
class Block:
    path: Path
    line: int  # 1-based line of the first content line
    end: int  # 1-based line after the last content line
    indent: str
    kind: str  # "example", "run", "skip"
    reason: str = ""
    noisy: list[str] = field(default_factory=list)
    setup: list[str] = field(default_factory=list)
    when: str = ""
    figures: list[tuple[str, str]] = field(default_factory=list)
    commands: list[Command] = field(default_factory=list)

    @property
    def where(self) -> str:
        return f"{rel(self.path)}:{self.line}"


def rel(path: Path) -> str:
    try:
        return str(path.resolve().relative_to(ROOT))
    except ValueError:
        return str(path)


def doc_files() -> list[Path]:
    return [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


# ---------------------------------------------------------------------------------------------
# Parsing


def parse_directive(text: str, where: str) -> dict[str, Any]:
    """`skip (reason)`, `run`, `noisy=a,b`, `setup="cmd"`, `when=no-socketcan`."""
    out: dict[str, Any] = {"noisy": [], "setup": []}
    m = re.match(r"skip\b\s*(.*)$", text)
    if m:
        reason = m.group(1).strip()
        if reason.startswith("(") and reason.endswith(")"):
            reason = reason[1:-1].strip()
        if not reason:
            raise DocError(f"{where}: `doc-example: skip` needs a reason: skip (why)")
        out["kind"] = "skip"
        out["reason"] = reason
        return out
    try:
        words = shlex.split(text)
    except ValueError as e:
        raise DocError(f"{where}: bad doc-example directive {text!r}: {e}") from None
    for word in words:
        key, eq, value = word.partition("=")
        if word == "run":
            out["kind"] = "run"
        elif eq and key == "noisy":
            out["noisy"] += [v.strip() for v in value.split(",") if v.strip()]
        elif eq and key == "setup":
            out["setup"].append(value)
        elif eq and key == "when" and value == "no-socketcan":
            out["when"] = value
        elif eq and key == "figure" and ":" in value:
            src, _, dest = value.partition(":")
            out.setdefault("figures", []).append((src, dest))
        else:
            raise DocError(
                f"{where}: unknown doc-example option {word!r} (known: skip (reason), run, "
                'noisy=A,B, setup="COMMAND", when=no-socketcan, figure=FILE:DOCPATH)'
            )
    return out


def split_commands(block: Block, lines: list[str], first: int) -> None:
    """Fill block.commands from its de-indented content lines (first = doc line of lines[0])."""
    cur: Command | None = None
    for i, text in enumerate(lines):
        if text.startswith("$ "):
            cur = Command(first + i, text[2:].strip(), [], 0, False)
            block.commands.append(cur)
        elif cur is None:
            if text.strip():
                raise DocError(
                    f"{rel(block.path)}:{first + i}: output before the first `$ ` line"
                )
        else:
            cur.expected.append(text.rstrip())
    for c in block.commands:
        while c.expected and not c.expected[-1].strip():
            c.expected.pop()
        if c.expected:
            m = EXIT.match(c.expected[-1].strip())
            if m:
                c.exit, c.exit_shown = int(m.group(1)), True
                c.expected.pop()
                while c.expected and not c.expected[-1].strip():
                    c.expected.pop()


def parse(path: Path) -> list[Block]:
    """Every code block of the doc that is an example or a command list."""
    lines = path.read_text(encoding="utf-8").split("\n")
    blocks: list[Block] = []
    i = 0
    in_list_item = False
    while i < len(lines):
        text = lines[i]
        fence = FENCE.match(text)
        directive_text = None
        j = i - 1
        while j >= 0 and not lines[j].strip():
            j -= 1
        if j >= 0:
            dm = DIRECTIVE.match(lines[j])
            if dm:
                directive_text = dm.group(1)
        where = f"{rel(path)}:{i + 1}"
        if fence:
            indent, marker, lang = (
                fence.group(1),
                fence.group(2),
                fence.group(3).lower(),
            )
            k = i + 1
            while k < len(lines) and not lines[k].strip().startswith(marker):
                k += 1
            content = [ln.removeprefix(indent) for ln in lines[i + 1 : k]]
            block = make_block(
                path, i + 2, k + 1, indent, content, lang, directive_text, where
            )
            if block is not None:
                blocks.append(block)
            i = k + 1
            continue
        is_indented = (
            text.startswith("    ")
            and text.strip()
            and (i == 0 or not lines[i - 1].strip())
            and not in_list_item
        )
        if is_indented:
            k = i
            while k < len(lines) and (
                lines[k].startswith("    ") or not lines[k].strip()
            ):
                k += 1
            while k > i and not lines[k - 1].strip():
                k -= 1
            content = [ln[4:] for ln in lines[i:k]]
            if content[0].startswith("$ ") or directive_text is not None:
                block = make_block(
                    path, i + 1, k + 1, "    ", content, "", directive_text, where
                )
                if block is not None:
                    blocks.append(block)
            i = k
            continue
        stripped = text.lstrip()
        if re.match(r"([*+-]|\d+\.)\s", stripped):
            in_list_item = True
        elif stripped and not text.startswith(" "):
            in_list_item = False
        i += 1
    return blocks


def make_block(
    path: Path,
    first: int,
    end: int,
    indent: str,
    content: list[str],
    lang: str,
    directive_text: str | None,
    where: str,
) -> Block | None:
    is_example = next((ln for ln in content if ln.strip()), "").startswith("$ ")
    if directive_text is None and not is_example and lang not in SHELL_LANGS:
        return None
    opts = parse_directive(directive_text, where) if directive_text is not None else {}
    kind = opts.get("kind") or ("example" if is_example else "")
    if not kind:
        raise DocError(
            f"{where}: a `{lang}` block of commands without `$ ` lines: mark it "
            "<!-- doc-example: run --> (run each line, exit 0) or <!-- doc-example: skip (why) -->"
        )
    block = Block(
        path,
        first,
        end,
        indent,
        kind,
        reason=opts.get("reason", ""),
        noisy=opts.get("noisy", []),
        setup=opts.get("setup", []),
        when=opts.get("when", ""),
        figures=opts.get("figures", []),
    )
    if kind == "example":
        split_commands(block, content, first)
        if not block.commands:
            raise DocError(f"{where}: an example block needs `$ ` lines")
    elif kind == "run":
        for n, ln in enumerate(content):
            cmd = ln.strip()
            if cmd and not cmd.startswith("#"):
                block.commands.append(Command(first + n, cmd, [], 0, False))
    return block


# ---------------------------------------------------------------------------------------------
# Running


def has_socketcan() -> bool:
    try:
        s = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
    except (OSError, AttributeError):
        return False
    s.close()
    return True


class Runner:
    """One scratch folder per doc file; setup commands run once per folder."""

    def __init__(self, base: Path | None = None) -> None:
        self._tmp: tempfile.TemporaryDirectory[str] | None = None
        if base is None:
            self._tmp = tempfile.TemporaryDirectory(prefix="locomata-docs-")
            base = Path(self._tmp.name)
        self.base: Path = base
        self.dirs: dict[str, Path] = {}
        self.done_setup: set[tuple[str, str]] = set()
        path = os.pathsep.join([str(ROOT / ".venv" / "bin"), str(ROOT / "host_sim")])
        self.env = dict(os.environ, PATH=path + os.pathsep + os.environ.get("PATH", ""))
        self.env.update(LC_ALL="C.UTF-8", COLUMNS="100", NO_COLOR="1")
        self.env.pop("VIRTUAL_ENV", None)

    def close(self) -> None:
        if self._tmp is not None:
            self._tmp.cleanup()

    def workdir(self, block: Block) -> Path:
        key = rel(block.path)
        if key not in self.dirs:
            d = self.base / key.replace("/", "_")
            d.mkdir(parents=True, exist_ok=True)
            for entry in ROOT.iterdir():
                if entry.name not in (".git",) and not (d / entry.name).exists():
                    (d / entry.name).symlink_to(entry)
            for f in (ROOT / "tests" / "data").iterdir():
                if f.is_file() and not (d / f.name).exists():
                    shutil.copy2(f, d / f.name)
            self.dirs[key] = d
        return self.dirs[key]

    def sh(self, cmd: str, cwd: Path) -> tuple[int, str]:
        proc = subprocess.run(
            ["bash", "-c", cmd],
            cwd=cwd,
            env=self.env,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            timeout=TIMEOUT_S,
            check=False,
        )
        return proc.returncode, proc.stdout.decode("utf-8", "replace")

    def prepare(self, block: Block) -> Path:
        cwd = self.workdir(block)
        for cmd in block.setup:
            if (rel(block.path), cmd) in self.done_setup:
                continue
            status, out = self.sh(cmd, cwd)
            if status != 0:
                raise AssertionError(
                    f"{block.where}: setup command `{cmd}` exited {status}:\n{out.rstrip()}"
                )
            self.done_setup.add((rel(block.path), cmd))
        return cwd


@dataclass
class Result:
    command: Command
    status: int
    output: list[str]


def run_block(runner: Runner, block: Block) -> list[Result]:
    cwd = runner.prepare(block)
    results = []
    for c in block.commands:
        status, out = runner.sh(c.cmd, cwd)
        lines = [ln.rstrip() for ln in out.replace("\r\n", "\n").split("\n")]
        while lines and not lines[-1]:
            lines.pop()
        results.append(Result(c, status, lines))
    return results


# ---------------------------------------------------------------------------------------------
# Comparing


def is_elision(line: str) -> bool:
    return line.strip() in ("...", ELLIPSIS)


def label_of(line: str) -> str:
    """A text line's label: what it starts with, up to two spaces or a colon."""
    return re.split(r"\s{2,}|:\s|=\s", line.strip(), maxsplit=1)[0].strip()


def line_matches(expected: str, actual: str, noisy: list[str]) -> bool:
    if expected == actual:
        return True
    if noisy and label_of(expected) in noisy and label_of(actual) == label_of(expected):
        return True
    if ELLIPSIS in expected:
        pattern = ".*?".join(re.escape(part) for part in expected.split(ELLIPSIS))
        return re.fullmatch(pattern, actual) is not None
    return False


def lines_match(expected: list[str], actual: list[str], noisy: list[str]) -> bool:
    """Expected lines (with `...` lines standing for any lines) against the actual ones."""
    memo: dict[tuple[int, int], bool] = {}

    def go(i: int, j: int) -> bool:
        if (i, j) in memo:
            return memo[(i, j)]
        if i == len(expected):
            ok = j == len(actual)
        elif is_elision(expected[i]):
            ok = any(go(i + 1, k) for k in range(j, len(actual) + 1))
        else:
            ok = (
                j < len(actual)
                and line_matches(expected[i], actual[j], noisy)
                and go(i + 1, j + 1)
            )
        memo[(i, j)] = ok
        return ok

    return go(0, 0)


class More:
    """The `...` of a JSON pattern: more members or elements than shown."""

    def __repr__(self) -> str:
        return "..."


MORE_KEY = "\u2026more"


def parse_json_pattern(text: str) -> Any:
    more = json.dumps(MORE_KEY, ensure_ascii=False)
    t = re.sub(r"\{\s*\.\.\.\s*\}", "{" + more + ": null}", text)
    t = re.sub(r",\s*\.\.\.\s*\}", ", " + more + ": null}", t)
    t = re.sub(r",\s*\.\.\.\s*\]", ", " + more + "]", t)
    t = re.sub(r"\[\s*\.\.\.\s*\]", "[" + more + "]", t)
    return json.loads(t)


def json_matches(p: Any, a: Any, noisy: list[str]) -> bool:
    if isinstance(p, dict):
        if not isinstance(a, dict):
            return False
        keys = [k for k in p if k != MORE_KEY]
        if MORE_KEY not in p and set(keys) != set(a):
            return False
        return all(
            k in a and (k in noisy or json_matches(p[k], a[k], noisy)) for k in keys
        )
    if isinstance(p, list):
        if not isinstance(a, list):
            return False
        if p and p[-1] == MORE_KEY:
            head = p[:-1]
            return len(a) >= len(head) and all(
                json_matches(x, y, noisy) for x, y in zip(head, a)
            )
        return len(p) == len(a) and all(json_matches(x, y, noisy) for x, y in zip(p, a))
    if isinstance(p, bool) or isinstance(a, bool):
        return p is a
    return bool(p == a)


def is_json(expected: list[str]) -> bool:
    return bool(expected) and expected[0].lstrip().startswith("{")


def command_matches(c: Command, r: Result, noisy: list[str]) -> bool:
    if r.status != c.exit:
        return False
    if is_json(c.expected):
        try:
            pattern = parse_json_pattern("\n".join(c.expected))
            actual = json.loads("\n".join(r.output))
        except json.JSONDecodeError:
            return False
        return json_matches(pattern, actual, noisy)
    return lines_match(c.expected, r.output, noisy)


def diff(block: Block, c: Command, r: Result) -> str:
    """A readable account of one mismatch, with the doc's line numbers."""
    head = f"{rel(block.path)}:{c.line}: `{c.cmd}`"
    parts = []
    if r.status != c.exit:
        parts.append(f"{head} exited {r.status}, the doc shows {c.exit}")
    first = c.line + 1  # doc line of expected[0]
    shown = c.expected
    actual = r.output
    if is_json(c.expected):
        try:
            pattern = parse_json_pattern("\n".join(c.expected))
            shown = render_json(pattern)
            actual = render_json(
                fill_json(pattern, json.loads("\n".join(r.output)), block.noisy)
            )
        except (json.JSONDecodeError, DocError) as e:
            parts.append(f"{head}: the output is not the JSON the doc shows ({e})")
    sm = difflib.SequenceMatcher(None, shown, actual, autojunk=False)
    out_lines: list[str] = []
    for group in sm.get_grouped_opcodes(2):
        i1 = group[0][1]
        out_lines.append(f"@@ {rel(block.path)}:{first + i1} @@")
        for tag, a1, a2, b1, b2 in group:
            if tag == "equal":
                out_lines += [f"  {ln}" for ln in shown[a1:a2]]
                continue
            if tag == "replace" and a2 - a1 == b2 - b1:
                for n in range(a2 - a1):
                    x, y = shown[a1 + n], actual[b1 + n]
                    if line_matches(x, y, block.noisy):
                        out_lines.append(f"  {x}")
                    else:
                        out_lines += [
                            f"- {x}  [{rel(block.path)}:{first + a1 + n}]",
                            f"+ {y}",
                        ]
                continue
            out_lines += [
                f"- {ln}  [{rel(block.path)}:{first + n}]"
                for n, ln in enumerate(shown[a1:a2], a1)
            ]
            out_lines += [f"+ {ln}" for ln in actual[b1:b2]]
    if out_lines:
        parts.append(
            f"{head} prints something else than the doc shows (- doc, + actual):"
        )
        parts.append("\n".join(out_lines))
    return "\n".join(parts)


# ---------------------------------------------------------------------------------------------
# Regenerating


def fill_json(p: Any, a: Any, noisy: list[str]) -> Any:
    """The pattern p with the actual values a: the same members and elements, fresh values."""
    if isinstance(p, dict) and isinstance(a, dict):
        if MORE_KEY not in p:
            return {
                k: fill_json(p[k], v, noisy) if k in p and k not in noisy else v
                for k, v in a.items()
            }
        out: dict[str, Any] = {}
        for k, v in p.items():
            if k == MORE_KEY:
                continue
            key = str(k) if k in a else RENAMED.get(str(k), str(k))
            if key not in a:
                raise DocError(f"key {k!r} is not in the output any more")
            out[key] = a[key] if key in noisy else fill_json(v, a[key], noisy)
        out[MORE_KEY] = None
        return out
    if isinstance(p, list) and isinstance(a, list) and p and p[-1] == MORE_KEY:
        head = p[:-1]
        return [fill_json(x, y, noisy) for x, y in zip(head, a)] + [MORE_KEY]
    return a


def dumps_compact(v: Any) -> str:
    text = json.dumps(v, ensure_ascii=False, separators=(", ", ": "))
    text = text.replace(f', "{MORE_KEY}": null', ", ...").replace(
        f'{{"{MORE_KEY}": null}}', "{...}"
    )
    return text.replace(f', "{MORE_KEY}"', ", ...").replace(f'["{MORE_KEY}"]', "[...]")


def render_json(v: Any, width: int = 96) -> list[str]:
    """A JSON pattern as the docs show it: top-level members filling lines of `width`."""
    if not isinstance(v, dict):
        return [dumps_compact(v)]
    members = [
        "..."
        if k == MORE_KEY
        else f"{json.dumps(k, ensure_ascii=False)}: {dumps_compact(x)}"
        for k, x in v.items()
    ]
    lines: list[str] = []
    cur = "{"
    for n, m in enumerate(members):
        piece = m + ("}" if n == len(members) - 1 else ",")
        if cur not in ("{", " ") and len(cur) + 1 + len(piece) > width:
            lines.append(cur)
            cur = " "
        cur = cur + ("" if cur in ("{", " ") else " ") + piece
    lines.append(cur if members else "{}")
    return lines


def regenerate_lines(
    expected: list[str], actual: list[str], noisy: list[str]
) -> list[str]:
    """New expected output: lines that still match stay as written (wildcards and all), the
    others become the actual lines.  With `...` elisions only the lines the doc showed are kept
    (each replaced by its most similar actual line)."""
    if lines_match(expected, actual, noisy):
        return expected
    if not any(is_elision(x) for x in expected):
        out: list[str] = []
        sm = difflib.SequenceMatcher(None, expected, actual, autojunk=False)
        for tag, a1, a2, b1, b2 in sm.get_opcodes():
            if tag == "equal":
                out += expected[a1:a2]
            elif tag == "replace":
                for n in range(b2 - b1):
                    old = expected[a1 + n] if a1 + n < a2 else None
                    new = actual[b1 + n]
                    out.append(
                        old
                        if old is not None and line_matches(old, new, noisy)
                        else new
                    )
            elif tag == "insert":
                out += actual[b1:b2]
        return out
    # Elisions: each run of lines between `...` stays a run of consecutive actual lines (the
    # window most like it, anchored at the start or the end where the doc has no `...` there).
    segments: list[list[str]] = [[]]
    marks: list[str] = []
    for x in expected:
        if is_elision(x):
            segments.append([])
            marks.append(x)
        else:
            segments[-1].append(x)
    out = []
    j = 0
    for n, seg in enumerate(segments):
        if n > 0:
            out.append(marks[n - 1])
        if not seg:
            continue
        size = min(len(seg), len(actual) - j)
        if size <= 0:
            break
        if n == 0:
            starts = [0]
        elif n == len(segments) - 1:
            starts = [len(actual) - size]
        else:
            starts = list(range(j, len(actual) - size + 1))

        def score(s0: int, seg: list[str] = seg, size: int = size) -> float:
            return sum(
                2.0
                if line_matches(x, y, noisy)
                else difflib.SequenceMatcher(None, x, y, autojunk=False).ratio()
                for x, y in zip(seg[:size], actual[s0 : s0 + size])
            )

        best = max(starts, key=score) if starts else j
        window = actual[best : best + size]
        out += [x if line_matches(x, y, noisy) else y for x, y in zip(seg, window)]
        j = best + size
    if not lines_match(out, actual, noisy):
        return actual
    return out


def regenerate_command(c: Command, r: Result, noisy: list[str]) -> list[str]:
    if is_json(c.expected):
        try:
            pattern = parse_json_pattern("\n".join(c.expected))
            actual = json.loads("\n".join(r.output))
        except json.JSONDecodeError:
            body = r.output
        else:
            body = (
                c.expected
                if json_matches(pattern, actual, noisy)
                else render_json(fill_json(pattern, actual, noisy))
            )
    else:
        body = regenerate_lines(c.expected, r.output, noisy)
    if r.status != 0 or c.exit_shown:
        body = [*body, f"[exit {r.status}]"]
    return body


def rewrite(path: Path, updates: list[tuple[Block, list[Result]]]) -> bool:
    """Write the regenerated outputs of these blocks into the doc; True when it changed."""
    lines = path.read_text(encoding="utf-8").split("\n")
    changed = False
    for block, results in sorted(updates, key=lambda u: -u[0].line):
        content: list[str] = []
        for r in results:
            content.append("$ " + r.command.cmd)
            content += regenerate_command(r.command, r, block.noisy)
        new = [(block.indent + ln) if ln else "" for ln in content]
        old = lines[block.line - 1 : block.end - 1]
        # Lines that differ only in trailing blanks stay as they were (no needless diff).
        sm = difflib.SequenceMatcher(
            None, [x.rstrip() for x in old], [x.rstrip() for x in new], autojunk=False
        )
        for tag, a1, a2, b1, _b2 in sm.get_opcodes():
            if tag == "equal":
                new[b1 : b1 + (a2 - a1)] = old[a1:a2]
        if new != old:
            lines[block.line - 1 : block.end - 1] = new
            changed = True
    if changed:
        path.write_text("\n".join(lines), encoding="utf-8")
    return changed


# ---------------------------------------------------------------------------------------------
# Figure tables

FIGURES = re.compile(r'^\s*<!--\s*figures:\s*(.+?)\s*->\s*(\S+)\s+"([^"]+)"\s*-->\s*$')


@dataclass
class FigureTable:
    path: Path
    line: int  # 1-based line of the marker
    command: str
    source: str  # file the command writes, relative to the repository
    title: str


def figure_tables(path: Path) -> list[FigureTable]:
    out = []
    for n, text in enumerate(path.read_text(encoding="utf-8").split("\n"), 1):
        m = FIGURES.match(text)
        if m:
            out.append(FigureTable(path, n, m.group(1), m.group(2), m.group(3)))
    return out


def table_after(lines: list[str], start: int) -> tuple[int, int]:
    """[first, end) of the markdown table at or after lines[start] (blank lines skipped)."""
    i = start
    while i < len(lines) and not lines[i].strip():
        i += 1
    j = i
    while j < len(lines) and lines[j].lstrip().startswith("|"):
        j += 1
    return i, j


def source_table(text: str, title: str, where: str) -> list[str]:
    lines = text.split("\n")
    for n, ln in enumerate(lines):
        if ln.lstrip().startswith("#") and title in ln:
            i, j = table_after(lines, n + 1)
            if j > i:
                return lines[i:j]
    raise DocError(f"{where}: no table under a heading with {title!r}")


def refresh_figures(files: list[Path]) -> int:
    """Run every figure command once, rewrite the tables; the number of tables changed."""
    tables = [t for f in files for t in figure_tables(f)]
    done: set[str] = set()
    changed = 0
    for t in tables:
        if t.command not in done:
            print(f"gen_docs: running {t.command}", flush=True)
            subprocess.run(["bash", "-c", t.command], cwd=ROOT, check=True)
            done.add(t.command)
    for t in sorted(tables, key=lambda t: -t.line):
        lines = t.path.read_text(encoding="utf-8").split("\n")
        where = f"{rel(t.path)}:{t.line}"
        new = source_table(
            (ROOT / t.source).read_text(encoding="utf-8"), t.title, where
        )
        i, j = table_after(lines, t.line)
        if j == i:
            raise DocError(f"{where}: no table after the figures marker")
        if lines[i:j] != new:
            lines[i:j] = new
            t.path.write_text("\n".join(lines), encoding="utf-8")
            changed += 1
    return changed


# ---------------------------------------------------------------------------------------------
# The simulator's result tables (docs/simulator.md): `--sim-tables FILE` runs host_sim and writes
# them as markdown, for a `<!-- figures: -->` marker to take.

SIM_CRAWL = ["--gait", "crawl"]
SIM_OTHER_GAITS = [
    ("walk", ["sync", "async"]),
    ("trot", ["sync"]),
    ("slow_trot", ["sync"]),
    ("rs_walk_lateral_43", ["sync", "async"]),
    ("rs_walk_diagonal_43", ["sync", "async"]),
    ("rs_walk_diagonal_432_lateral_pairs", ["sync", "async"]),
    ("rs_walk_diagonal_432_diagonal_pairs", ["sync", "async"]),
    ("rs_walk_lateral_432_diagonal_pairs", ["sync", "async"]),
    ("rs_walk_lateral_432_lateral_pairs", ["sync", "async"]),
]


def sim_summary(*args: str) -> dict[str, Any]:
    host_sim = ROOT / "host_sim" / "host_sim"
    proc = subprocess.run(
        [str(host_sim), "--no-progress", "--json", *args],
        capture_output=True,
        text=True,
        check=False,
        timeout=TIMEOUT_S,
    )
    if proc.returncode != 0:
        raise DocError(
            f"host_sim {' '.join(args)} exited {proc.returncode}: {proc.stderr}"
        )
    data: dict[str, Any] = json.loads(proc.stdout)
    return data


def signed(x: float, digits: int) -> str:
    """+1.5 / −1.5 with a real minus sign, as the docs write them."""
    return f"{x:+.{digits}f}".replace("-", "\u2212")


def sim_outcome(d: dict[str, Any]) -> str:
    """One run in words: what the tables of docs/simulator.md say about it."""
    faults = [f for f in d.get("faults", []) if f.get("walking")]
    margin = d["min_stability_margin_m"] * 1000
    g = f"G = commanded in {d['matching_cycles']} of {d['steady_cycles']} cycles"
    if not faults and not d["fell"] and d["observed_matches_commanded"]:
        return (
            f"walks: {d['distance_m']:.2f} m, cycle {d['observed_cycle_s']:.2f} s, "
            f"margin {signed(margin, 1)} mm, {g}"
        )
    parts = []
    if faults:
        f = faults[0]
        parts.append(
            f"{f['name']} (leg {f['leg']}) at {f['t_s']:.2f} s, controller safe"
        )
    parts.append(f"falls at {d['fell_t_s']:.2f} s" if d["fell"] else "stands")
    if margin > -999:
        parts.append(f"margin {signed(margin, 0)} mm")
    parts.append(f"{d['distance_m']:.2f} m".replace("-", "\u2212"))
    if d["steady_cycles"]:
        parts.append(g)
    return ", ".join(parts)


def sim_tables() -> str:
    out = ["### crawl by controller", ""]
    out += [
        (
            "| controller | distance | complete cycles, walked / predicted | min margin "
            "| observed G = Fig. 1 | faults |"
        ),
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for c in ("sync", "async", "async_robust"):
        d = sim_summary(*SIM_CRAWL, "--controller", c)
        faults = d["faults_total"]
        out.append(
            f"| {c} | {d['distance_m']:.2f} m ({d['mean_speed_mps']:.3f} m/s) "
            f"| {d['cycles']} cycles of {d['observed_cycle_s']:.2f} s, "
            f"{d['cycles_distance_m']:.2f} / {d['predicted_distance_m']:.2f} m "
            f"({d['distance_ratio'] * 100:.0f} %) "
            f"| {signed(d['min_stability_margin_m'] * 1000, 1)} mm "
            f"| {'yes' if d['observed_matches_commanded'] else 'no'}, "
            f"{d['matching_cycles']} of {d['steady_cycles']} "
            f"| {faults if faults else 'none'} |"
        )
    out += ["", "### hip speed", ""]
    out += ["| `--hip-speed-scale` | sync | async |", "| --- | --- | --- |"]
    for scale in ("0.7", "1.3", "1:0.7,3:1.3"):
        cells = [
            sim_outcome(
                sim_summary(*SIM_CRAWL, "--controller", c, "--hip-speed-scale", scale)
            )
            for c in ("sync", "async")
        ]
        out.append(f"| `{scale}` | {cells[0]} | {cells[1]} |")
    out += ["", "### other gaits", ""]
    out += ["| gait | controller | result |", "| --- | --- | --- |"]
    # the quadruped as if it stood on any row (min_support_legs 0): what the gaits it refuses
    # would do, the reason it refuses them
    quad = json.loads(
        (ROOT / "machines" / "quadruped.json").read_text(encoding="utf-8")
    )
    quad["min_support_legs"] = 0
    anyrow = ROOT / "build" / "docs" / "quadruped-any-support.json"
    anyrow.parent.mkdir(parents=True, exist_ok=True)
    anyrow.write_text(json.dumps(quad, indent=1), encoding="utf-8")
    for gait, controllers in SIM_OTHER_GAITS:
        for c in controllers:
            d = sim_summary(
                "--machine",
                str(anyrow),
                "--gait",
                gait,
                "--controller",
                c,
                "--duration",
                "30",
            )
            out.append(f"| `{gait}` | {c} | {sim_outcome(d)} |")
    return "\n".join(out) + "\n"


# ---------------------------------------------------------------------------------------------


def check_block(runner: Runner, block: Block) -> tuple[list[Result], list[str]]:
    """Run one block; the list of problems (empty: the doc is right)."""
    results = run_block(runner, block)
    problems = []
    text_lines = [
        x for c in block.commands if not is_json(c.expected) for x in c.expected
    ]
    if text_lines:
        for name in block.noisy:
            if not any(label_of(x) == name for x in text_lines):
                problems.append(
                    f"{block.where}: noisy={name!r} labels no line of the doc's output "
                    "(the program's labels changed? update the directive)"
                )
    for r in results:
        c = r.command
        if block.kind == "run":
            if r.status != 0:
                tail = "\n".join(r.output[-15:])
                problems.append(
                    f"{rel(block.path)}:{c.line}: `{c.cmd}` exited {r.status}:\n{tail}"
                )
        elif not command_matches(c, r, block.noisy):
            problems.append(diff(block, c, r))
    return results, problems


def skipped_here(block: Block) -> str:
    if block.kind == "skip":
        return block.reason
    if block.when == "no-socketcan" and has_socketcan():
        return "this kernel has SocketCAN; the example shows the failure without it"
    return ""


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "files", nargs="*", type=Path, help="doc files (default README.md docs/*.md)"
    )
    ap.add_argument(
        "--check", action="store_true", help="only compare, exit 1 on a mismatch"
    )
    ap.add_argument(
        "--list", action="store_true", help="list the blocks and what is done"
    )
    ap.add_argument(
        "--figures",
        action="store_true",
        help="also rerun the figure commands (benchmarks) and rewrite their tables",
    )
    ap.add_argument(
        "--sim-tables",
        type=Path,
        metavar="FILE",
        help="run host_sim and write docs/simulator.md's result tables to FILE (markdown)",
    )
    args = ap.parse_args(argv)
    if args.sim_tables:
        args.sim_tables.parent.mkdir(parents=True, exist_ok=True)
        args.sim_tables.write_text(sim_tables(), encoding="utf-8")
        return 0
    files = [f.resolve() for f in args.files] or doc_files()
    try:
        blocks = {f: parse(f) for f in files}
    except DocError as e:
        print(f"gen_docs: {e}", file=sys.stderr)
        return 2
    if args.list:
        for f, bs in blocks.items():
            for b in bs:
                what = b.kind if b.kind != "skip" else f"skip ({b.reason})"
                cmds = "; ".join(c.cmd for c in b.commands)
                print(f"{b.where}: {what}: {cmds}")
        return 0
    runner = Runner()
    failed = 0
    try:
        for f, bs in blocks.items():
            updates = []
            for b in bs:
                reason = skipped_here(b)
                if reason:
                    continue
                try:
                    results, problems = check_block(runner, b)
                except (AssertionError, subprocess.TimeoutExpired) as e:
                    print(f"{b.where}: {e}", file=sys.stderr)
                    failed += 1
                    continue
                if not args.check:
                    cwd = runner.workdir(b)
                    for src, dest in b.figures:
                        if (cwd / src).is_file():
                            shutil.copyfile(cwd / src, ROOT / dest)
                if problems:
                    failed += 1
                    if args.check or b.kind == "run":
                        print("\n".join(problems) + "\n", file=sys.stderr)
                    if b.kind == "example":
                        updates.append((b, results))
            if updates and not args.check:
                try:
                    if rewrite(f, updates):
                        print(
                            f"gen_docs: rewrote {len(updates)} example(s) in {rel(f)}"
                        )
                except DocError as e:
                    print(f"gen_docs: {rel(f)}: {e}", file=sys.stderr)
                    return 1
        if args.figures and not args.check:
            try:
                n = refresh_figures(files)
            except (DocError, subprocess.CalledProcessError) as e:
                print(f"gen_docs: {e}", file=sys.stderr)
                return 1
            print(f"gen_docs: {n} figure table(s) rewritten")
    finally:
        runner.close()
    if args.check:
        print(
            f"gen_docs: {failed} block(s) differ from the docs"
            if failed
            else "gen_docs: docs match"
        )
        return 1 if failed else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())

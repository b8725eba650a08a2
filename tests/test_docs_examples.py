"""Every code block of README.md and docs/*.md runs, so a broken example fails the suite.

Each fenced block names its language, and the language says what is done with it:

- ``sh``: run by bash with ``set -e -o pipefail`` (every command must succeed), with
  ``.venv/bin/`` meaning the folder of this interpreter (bare ``tetherdyn`` is found there
  too), in a fresh folder per markdown file that links the repository's top-level entries
  (``docs/examples/decay.csv`` resolves; ``results/``, ``K.nc`` are written there). The
  blocks of one file run in order in the same folder, so a block may use what an earlier
  one wrote. ``make TARGET`` lines are dry runs (``make -n``) in the repository: they check
  the target and its recipe, not the suite or the study they start.
- ``python``: run as a script by this interpreter in that folder (``MPLBACKEND=Agg``).
- ``toml``: parsed; a block with scenario tables is loaded as a scenario (schema checks).
- ``text``: output, diagrams and command synopses, not run; a synopsis line
  (``tetherdyn COMMAND`` with options or ``[...]``) must name an existing command and only
  its options.

A block that takes minutes is marked ``<!-- example: slow -->`` on the line before its fence:
it runs (after the file's other blocks) in the slow suite, ``make test-slow``; the fast
suite runs the file's other blocks.
"""
from __future__ import annotations

import os
import re
import subprocess
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
DOC_FILES = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
LANGUAGES = ("sh", "python", "toml", "text")
MARKER = re.compile(r"^<!--\s*example:\s*(\S+)\s*-->$")
FENCE = re.compile(r"^```(.*)$")
SCENARIO_TABLES = {"environment", "tether", "balloon", "base", "top", "simulation", "control"}
TIMEOUT = {False: 900, True: 4 * 3600}  # s per block: fast, slow


@dataclass(frozen=True)
class Block:
    """One fenced code block of a markdown file."""

    path: Path
    line: int  # 1-based line of the opening fence
    language: str
    text: str
    marker: str | None  # the word of a preceding <!-- example: WORD --> line

    @property
    def slow(self) -> bool:
        return self.marker == "slow"

    def where(self) -> str:
        return f"{self.path.relative_to(REPO)}:{self.line}"


def blocks_of(path: Path) -> list[Block]:
    """The fenced blocks of ``path`` in order."""
    lines = path.read_text(encoding="utf-8").splitlines()
    out, i = [], 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        start, language = i, m.group(1).strip()
        i += 1
        while i < len(lines) and lines[i].rstrip() != "```":
            i += 1
        previous = next((l.strip() for l in reversed(lines[:start]) if l.strip()), "")  # noqa: E741
        marker = MARKER.match(previous)
        out.append(Block(path, start + 1, language, "\n".join(lines[start + 1:i]) + "\n",
                         marker.group(1) if marker else None))
        i += 1
    return out


def _id(path: Path) -> str:
    return str(path.relative_to(REPO))


ALL_BLOCKS = [b for p in DOC_FILES for b in blocks_of(p)]
WITH_SLOW = [p for p in DOC_FILES if any(b.slow for b in blocks_of(p))]


# --------------------------------------------------------------------------- running blocks
def _workdir(tmp: Path) -> Path:
    """A folder where repository paths resolve but writes stay out of the repository."""
    for entry in REPO.iterdir():
        if not entry.name.startswith(".") and entry.name != "results":
            (tmp / entry.name).symlink_to(entry)
    return tmp


def _environment() -> dict:
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONUNBUFFERED="1")
    env["PATH"] = f"{BIN}{os.pathsep}{env.get('PATH', '')}"
    return env


def shell_script(text: str) -> str:
    """The bash script of an ``sh`` block (see the module docstring)."""
    text = text.replace(".venv/bin/", f"{BIN}/")
    text = re.sub(r"^make\b", f"make --dry-run -C '{REPO}'", text, flags=re.MULTILINE)
    return "set -e -o pipefail\n" + text


def _check(block: Block, proc: subprocess.CompletedProcess) -> None:
    assert proc.returncode == 0, (
        f"{block.where()}: the {block.language} block failed (exit {proc.returncode})\n"
        f"{block.text}\n--- stdout (end)\n{proc.stdout[-2000:]}\n--- stderr (end)\n{proc.stderr[-4000:]}")


def _run(block: Block, cwd: Path) -> None:
    timeout = TIMEOUT[block.slow]
    if block.language == "sh":
        proc = subprocess.run(["bash", "-c", shell_script(block.text)], cwd=cwd, env=_environment(),
                              capture_output=True, text=True, timeout=timeout)
        _check(block, proc)
    elif block.language == "python":
        script = cwd / f"example_{block.path.stem}_{block.line}.py"
        script.write_text(block.text, encoding="utf-8")
        proc = subprocess.run([sys.executable, str(script)], cwd=cwd, env=_environment(),
                              capture_output=True, text=True, timeout=timeout)
        _check(block, proc)
    elif block.language == "toml":
        _check_toml(block, cwd)
    elif block.language == "text":
        _check_synopses(block)


def _check_toml(block: Block, cwd: Path) -> None:
    from tetherdyn.scenarios.loader import load_scenario

    data = tomllib.loads(block.text)
    if SCENARIO_TABLES & set(data):
        path = cwd / f"example_{block.path.stem}_{block.line}.toml"
        path.write_text(block.text, encoding="utf-8")
        load_scenario(str(path))


def _subcommands() -> dict:
    import argparse

    from tetherdyn.cli import build_parser

    (action,) = [a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction)]
    return action.choices


SYNOPSIS = re.compile(r"^tetherdyn [a-z][a-z-]* .*(\[|--)")  # tetherdyn COMMAND ... [--option]


def _check_synopses(block: Block) -> None:
    lines = [l for l in block.text.splitlines() if SYNOPSIS.match(l)]  # noqa: E741
    if not lines:
        return
    commands = _subcommands()
    for line in lines:
        name = line.split()[1]
        assert name in commands, f"{block.where()}: `{line}`: no command {name!r}"
        known = commands[name]._option_string_actions
        unknown = [o for o in re.findall(r"(?<![\w-])--[a-z][a-z0-9-]*", line.split("#")[0])
                   if o not in known]
        assert not unknown, f"{block.where()}: `{line}`: {name} has no option {unknown}"


def _run_file(path: Path, tmp_path: Path, with_slow: bool) -> None:
    cwd = _workdir(tmp_path)
    for block in blocks_of(path):
        if with_slow or not block.slow:
            _run(block, cwd)


# --------------------------------------------------------------------------- the tests
@pytest.mark.parametrize("path", DOC_FILES, ids=_id)
def test_examples_run(path, tmp_path):
    _run_file(path, tmp_path, with_slow=False)


@pytest.mark.slow
@pytest.mark.parametrize("path", WITH_SLOW, ids=_id)
def test_examples_run_with_the_slow_ones(path, tmp_path):
    _run_file(path, tmp_path, with_slow=True)


def test_every_block_says_what_it_is():
    bad = [f"{b.where()}: ```{b.language}" for b in ALL_BLOCKS if b.language not in LANGUAGES]
    assert not bad, f"code blocks need one of {LANGUAGES} as language:\n" + "\n".join(bad)
    markers = [f"{b.where()}: {b.marker}" for b in ALL_BLOCKS if b.marker not in (None, "slow")]
    assert not markers, "unknown <!-- example: ... --> markers:\n" + "\n".join(markers)


CITED = re.compile(r"(?<![\w./-])((?:src|docs|tests|benchmarks)/[\w./*-]*\w)")
MODULE_FILE = re.compile(r"(?<![\w./-])(tetherdyn/[\w/]+\.py)")  # cited from src/
OUTSIDE = re.compile(r"(?<![\w.])(/work/|/tmp/|/home/|/Users/)")  # a user's ~/.cache may be named


@pytest.mark.parametrize("path", DOC_FILES, ids=_id)
def test_cited_files_are_in_the_repository(path):
    text = path.read_text(encoding="utf-8")
    cited = {*CITED.findall(text), *(f"src/{m}" for m in MODULE_FILE.findall(text))}
    missing = sorted(c for c in cited if not list(REPO.glob(c)))
    assert not missing, f"{_id(path)} cites files not in the repository: {missing}"
    outside = sorted({text[m.start():m.start() + 40].split()[0] for m in OUTSIDE.finditer(text)})
    assert not outside, f"{_id(path)} cites paths outside the repository: {outside}"


def test_the_extractor_finds_blocks_and_markers(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("text\n\n<!-- example: slow -->\n```sh\necho a\n```\n\n```python\nx = 1\n```\n"
                    "```\nuntagged\n```\n", encoding="utf-8")
    found = [(b.line, b.language, b.text, b.slow) for b in blocks_of(page)]
    assert found == [(4, "sh", "echo a\n", True), (8, "python", "x = 1\n", False),
                     (11, "", "untagged\n", False)]
    script = shell_script(".venv/bin/tetherdyn run x\nmake test\n")
    assert f"{BIN}/tetherdyn run x" in script and f"make --dry-run -C '{REPO}' test" in script
    synopsis = Block(REPO / "page.md", 1, "text", "tetherdyn run SCENARIO [--duration S] [--colour C]\n", None)  # noqa: E501
    with pytest.raises(AssertionError, match="no option.*--colour"):
        _check_synopses(synopsis)


# The project's design notes and fact sheets that live outside the repository, by name.
OUTSIDE_NOTES = re.compile(r"DESIGN\.md|vhatb-facts|code-anchors|reviews/(?:architecture|newcomer)\.md")


def test_nothing_cites_notes_outside_the_repository():
    """Sources, built-in scenarios, tests and docs cite docs/ pages or published sources, not
    the design notes or fact sheets a reader of the repository cannot open."""
    files = [p for pattern in ("src/**/*.py", "src/**/*.toml", "tests/**/*.py", "benchmarks/*.py",
                               "docs/**/*.md", "*.md")
             for p in REPO.glob(pattern) if p.resolve() != Path(__file__).resolve()]
    bad = sorted(f"{p.relative_to(REPO)}:{n}" for p in files
                 for n, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1)
                 if OUTSIDE_NOTES.search(line))
    assert not bad, "cites notes outside the repository:\n" + "\n".join(bad)

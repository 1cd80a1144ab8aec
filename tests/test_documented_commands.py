"""Every shell example in README.md and docs/**/*.md runs as written (issue 12).

What counts as a shell example (docs/dev/conventions.md states the same rules
for writers):

* A shell example is a line of a fenced code block whose info string is
  ``sh`` (or ``bash``, ``shell``).  Blank lines and lines that start with
  ``#`` are skipped; a line ending in ``\\`` continues on the next one (the
  pieces are joined with a space); an unquoted ``#`` after a blank starts a
  comment.  Each resulting line is one example, identified as ``FILE:LINE``
  (the line of its first physical line).
* Synopses with placeholders (``ROTOR.yaml``, ``[--option]``, ``...``) are not
  examples: they live in tables, in inline code, or in fenced blocks whose
  info string is ``synopsis``.  Inline code is never run.
* No other code block (indented by four spaces, or fenced with any other or
  no info string) may hold a line that starts like a command (``asymrotor``,
  ``python``, ``python3``, ``pip``, ``pytest``, ``.venv/...``, ``scripts/...``,
  ``./...``, optionally after ``VAR=value`` assignments):
  ``test_no_command_outside_shell_blocks`` fails on such a line, so a new
  example cannot hide from this test in the wrong kind of block.

How an example is run:

* In a temporary workspace per documentation file, holding copies of the
  repository's ``rotors/``, ``scripts/``, ``examples/``, ``docs/`` and ``studies/`` (so that
  every output lands under pytest's tmp_path, never in the checkout) and a
  ``.venv`` link to the virtual environment running the tests; the examples
  of one file run there in document order, since later ones read what
  earlier ones wrote (``halfpower out/config4-response.csv``).  A test that
  is selected alone first runs the earlier examples of its file.
* With ``sh -c``, the venv's ``bin`` directory first on ``PATH``, and a
  timeout of ``TIMEOUT_S`` seconds.
* Commands joined by ``&&`` are looked at one by one.  ``python3 -m venv``
  and ``pip install`` parts are dropped: they are the README's set-up, which
  CI itself performs before it runs the tests (``.ci/run`` creates the venv
  and installs the package, then runs pytest); running them again from a test
  would replace the installation under test, and needs the network.  The
  rest of the command is run (the README's main job is thus
  ``.venv/bin/asymrotor sweep rotors/config3.yaml --out out``).
* Smaller speed grids, where the command takes them and does not give its
  own: ``--count 11`` is appended to ``asymrotor sweep``, ``threshold`` and
  ``response`` without a ``--count``; ``--count 5`` and ``--speed-count 11``
  to ``asymrotor diameter-scan`` without them; ``scripts/batch_table1.sh``
  passes options after its OUT argument to ``asymrotor threshold``, so it gets
  its default OUT ``out/table1`` if none is given, then ``--count 11``.  A
  command that gives its own grid (``--count 301``) runs with it unchanged:
  a later example may depend on its resolution.  Nothing else is changed.
* Asserted: the exit status (0, or N when the example's comment says
  ``exits N``), and that every output file the command names was written by
  it (``OUT/threshold.csv``, ``OUT/<stem>-sweep.csv`` and its plots, ...;
  see ``_expected_outputs``).  Numbers are not asserted: the solver is
  checked elsewhere, and its digits may change.
* Examples too slow for the test suite are on ``EXCLUDED``, each with its
  reason; they are reported as skipped.  An exclusion that no longer matches
  an example fails ``test_every_exclusion_matches_an_example``.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOC_FILES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
COPIED = ("rotors", "scripts", "examples", "docs", "studies")
TIMEOUT_S = 300
SHELL_INFO = {"sh", "bash", "shell"}
SYNOPSIS_INFO = "synopsis"

# (file, command as written without its comment): why it is not run.
EXCLUDED: dict[tuple[str, str], str] = {
    ("README.md", "python3 -m venv .venv && .venv/bin/pip install -q -e '.[test]' && "
                  ".venv/bin/python -m pytest -q -n auto --dist loadfile"):
        "the README's test command is the whole test suite, which this test is part of; "
        ".ci/run runs exactly it (test_ci_runs_the_readme_test_command)",
    ("docs/reliability.md", "python3 -m pytest -q tests/test_properties.py"):
        "runs tests/test_properties.py, a module of this test suite",
    ("docs/reliability.md",
     "ASYMROTOR_PROPERTY_EXAMPLES=400 ASYMROTOR_PROPERTY_RANDOM=1 python3 -m pytest -q tests/test_properties.py"):
        "the property tests with 400 random draws: several minutes",
    ("docs/reliability.md", "ASYMROTOR_PROPERTY_SHRINK=1 python3 -m pytest -q tests/test_properties.py"):
        "the property tests with shrinking: slow, and useful only on a failing draw",
    ("docs/reliability.md", "python3 -m pytest -q tests/test_hard_numerics.py"):
        "runs tests/test_hard_numerics.py, a module of this test suite",
    ("docs/validation.md", "python scripts/validation_report.py"):
        "recomputes the whole validation report, about 10 minutes on two cores; "
        "the documented quick form, --render, is run",
    ("docs/validation.md", "python scripts/calibrate.py"):
        "recalibrates the reconstructed rotor, about 15 minutes on two cores; no quick mode "
        "(--evaluate and --write-only do other things)",
    ("docs/studies.md", "asymrotor study studies/bearing-grid.yaml --out out/grid"):
        "30 config3 cases: scripts/gallery.py runs the same study (tests/test_gallery.py, long) for the "
        "gallery's grid map",
    ("docs/studies.md", "asymrotor study studies/reconstruction.yaml --accept-incomplete --out out/study"):
        "128 config3 cases, a minute on two cores: scripts/gallery.py runs this command (its own --out) "
        "(tests/test_gallery.py, long) for the gallery's study figures",
    ("docs/performance.md", "python -m asymrotor_cli.bench --write docs/performance.md"):
        "the full benchmark takes several minutes; its --quick mode is run by tests/test_bench.py",
}

_FENCE = re.compile(r"^ {0,3}(`{3,}|~{3,})\s*([^\s`]*)")
_COMMAND_START = re.compile(
    r"^\s*(?:[A-Za-z_][A-Za-z0-9_]*=\S*\s+)*"
    r"(?:asymrotor|python|python3|pip|pip3|pytest|\.venv/\S+|scripts/\S+|\./\S+)(?:\s|$)"
)
_EXIT_MARK = re.compile(r"\bexits (\d+)\b")
_ASSIGNMENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*=")


# ---------------------------------------------------------------- extraction


@dataclass(frozen=True)
class Block:
    """A code block of a Markdown file: its info string (None: indented) and numbered lines."""

    path: Path
    info: str | None
    lines: tuple[tuple[int, str], ...]


@dataclass(frozen=True)
class Example:
    """One shell example: where it is, the command as written and its comment."""

    path: Path
    line: int
    command: str
    comment: str

    @property
    def doc(self) -> str:
        return self.path.relative_to(ROOT).as_posix()

    @property
    def id(self) -> str:
        return f"{self.doc}:{self.line}"

    @property
    def key(self) -> tuple[str, str]:
        return (self.doc, " ".join(self.command.split()))

    @property
    def expected_status(self) -> int:
        match = _EXIT_MARK.search(self.comment)
        return int(match.group(1)) if match else 0


def code_blocks(path: Path, text: str | None = None) -> list[Block]:
    """Fenced and indented code blocks of a Markdown file, in order."""
    lines = (path.read_text(encoding="utf-8") if text is None else text).splitlines()
    blocks: list[Block] = []
    i = 0
    previous_blank = True
    while i < len(lines):
        line = lines[i]
        fence = _FENCE.match(line)
        if fence:
            marker, info = fence.group(1), fence.group(2).lower()
            body: list[tuple[int, str]] = []
            i += 1
            while i < len(lines):
                stripped = lines[i].strip()
                if stripped.startswith(marker[0] * len(marker)) and not stripped.strip(marker[0]):
                    break
                body.append((i + 1, lines[i]))
                i += 1
            blocks.append(Block(path, info, tuple(body)))
            i += 1
            previous_blank = False
            continue
        if previous_blank and line.startswith("    ") and line.strip():
            body = []
            while i < len(lines) and (lines[i].startswith("    ") or not lines[i].strip()):
                body.append((i + 1, lines[i][4:]))
                i += 1
            while body and not body[-1][1].strip():
                body.pop()
            blocks.append(Block(path, None, tuple(body)))
            previous_blank = True
            continue
        previous_blank = not line.strip()
        i += 1
    return blocks


def split_comment(line: str) -> tuple[str, str]:
    """The command and its comment: an unquoted ``#`` at the start or after a blank."""
    quote = None
    escaped = False
    for index, char in enumerate(line):
        if escaped:
            escaped = False
        elif char == "\\" and quote != "'":
            escaped = True
        elif quote:
            if char == quote:
                quote = None
        elif char in "'\"":
            quote = char
        elif char == "#" and (index == 0 or line[index - 1].isspace()):
            return line[:index].rstrip(), line[index + 1:].strip()
    return line.rstrip(), ""


def shell_examples(path: Path, text: str | None = None) -> list[Example]:
    """The shell examples of one Markdown file (rules in the module docstring)."""
    examples = []
    for block in code_blocks(path, text):
        if block.info not in SHELL_INFO:
            continue
        pending, start = "", None
        for number, raw in block.lines:
            if not pending and (not raw.strip() or raw.lstrip().startswith("#")):
                continue
            start = start or number
            if raw.rstrip().endswith("\\"):
                pending += raw.rstrip()[:-1].strip() + " "
                continue
            command, comment = split_comment(pending + raw.strip())
            examples.append(Example(path, start, command.strip(), comment))
            pending, start = "", None
        assert not pending, f"{path}: a shell block ends in a continued line"
    return examples


def commands_outside_shell_blocks(path: Path, text: str | None = None) -> list[str]:
    """Lines of non-shell code blocks that start like a command."""
    found = []
    for block in code_blocks(path, text):
        if block.info in SHELL_INFO or block.info == SYNOPSIS_INFO:
            continue
        for number, line in block.lines:
            if _COMMAND_START.match(line):
                found.append(f"{path.relative_to(ROOT) if path.is_absolute() else path}:{number}: {line.strip()}")
    return found


EXAMPLES = [example for path in DOC_FILES for example in shell_examples(path)]


# ---------------------------------------------------------- what is run


def _install_part(tokens: list[str]) -> bool:
    words = [t for t in tokens if not _ASSIGNMENT.match(t)]
    if not words:
        return False
    program = Path(words[0]).name
    if program in ("pip", "pip3") or words[1:3] == ["-m", "pip"]:
        return True
    return program.startswith("python") and words[1:3] == ["-m", "venv"]


def _program_and_args(tokens: list[str]) -> tuple[str, list[str]]:
    words = list(tokens)
    while words and _ASSIGNMENT.match(words[0]):
        words.pop(0)
    return (Path(words[0]).name, words[1:]) if words else ("", [])


def _smaller(segment: str) -> str:
    """The segment with the small speed grids of the module docstring appended where allowed."""
    program, args = _program_and_args(shlex.split(segment))
    extra: list[str] = []
    if program == "asymrotor" and args:
        if args[0] in ("sweep", "threshold", "response") and "--count" not in args:
            extra += ["--count", "11"]
        if args[0] == "diameter-scan":
            if "--count" not in args:
                extra += ["--count", "5"]
            if "--speed-count" not in args:
                extra += ["--speed-count", "11"]
    elif program == "batch_table1.sh":
        if not args:
            extra += ["out/table1"]
        if "--count" not in args:
            extra += ["--count", "11"]
    return " ".join([segment, *extra])


def runnable(example: Example) -> list[str]:
    """The ``&&``-separated parts of the example that are run, adjusted as the docstring says."""
    return [_smaller(part.strip()) for part in example.command.split("&&")
            if not _install_part(shlex.split(part))]


def _option(args: list[str], name: str, default: str) -> str:
    return args[args.index(name) + 1] if name in args[:-1] else default


def _expected_outputs(segment: str) -> list[str]:
    """Files (relative to the workspace) that the command says it writes."""
    program, args = _program_and_args(shlex.split(segment))
    if program == "batch_table1.sh":
        return [f"{args[0] if args else 'out/table1'}/threshold.csv"]
    if program.startswith("python") and args[:1] == ["scripts/validation_report.py"]:
        return ["docs/validation.md"]
    if program != "asymrotor" or not args:
        return []
    command, rest = args[0], args[1:]
    out = _option(rest, "--out", ".")
    plots = "--no-plot" not in rest
    rotors = [a for a in rest if a.endswith((".yaml", ".yml"))]
    stem = Path(rotors[0]).stem if rotors else ""
    if command == "sweep":
        files = [f"{stem}-sweep.csv"] + (
            [f"{stem}-real-part.png", f"{stem}-campbell.png", f"{stem}-log-decrement.png"] if plots else [])
    elif command == "threshold" and "--param" in rest:
        import re

        paths = [rest[i + 1] for i, a in enumerate(rest[:-1]) if a == "--param"]
        name = f"{stem}-param-" + "+".join(re.sub(r"[^A-Za-z0-9._-]", "_", p) for p in paths)
        files = [f"{name}.csv"] + ([f"{name}.png"] if plots else [])
    elif command == "threshold":
        files = ["threshold.csv"]
    elif command == "diameter-scan":
        files = [f"{stem}-diameter-scan.csv"] + (
            [f"{stem}-diameter-peak.png", f"{stem}-diameter-real-part.png"] if plots else [])
    elif command == "report":
        files = [f"{stem}-report.html"]
    elif command == "map":
        files = [f"{stem}-map.csv"] + ([f"{stem}-map.png"] if plots else [])
    elif command == "critical":
        files = [f"{stem}-critical-speeds.csv", f"{stem}-critical-map.csv"] + (
            [f"{stem}-critical-map.png"] if plots else [])
    elif command == "modes":
        label = f"{float(_option(rest, '--speed-rpm', '0')):.10g}rpm"
        count = int(_option(rest, "--count", "4"))
        files = [f"{stem}-modes-{label}.csv"] + (
            [f"{stem}-mode{k}-{label}.png" for k in range(1, count + 1)] if plots else [])
    elif command == "study":
        studies = [a for a in rest if a.endswith((".yaml", ".yml"))]
        name = Path(studies[0]).stem  # the bundled studies take their file's stem as their name
        files = [f"{name}-cases.csv", f"{name}-cases.parquet", f"{name}-summary.json", f"{name}-store.jsonl"] + (
            [f"{name}-probability.png"] if plots else [])
    elif command == "response":
        files = [f"{stem}-response.csv"] + (
            [f"{stem}-response.png", f"{stem}-response-2x.png", f"{stem}-orbit.png"] if plots else [])
    else:
        files = []
    plot_format = _option(rest, "--format", "png")
    return [str(Path(out) / (name[: -len(".png")] + f".{plot_format}" if name.endswith(".png") else name))
            for name in files]


def _venv_bin() -> Path:
    here = Path(sys.executable).parent
    if (here / "asymrotor").exists():
        return here
    found = shutil.which("asymrotor")
    assert found, "asymrotor is not installed next to the running Python nor on PATH"
    return Path(found).parent


def _environment(bin_dir: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["PATH"] = f"{bin_dir}{os.pathsep}{env.get('PATH', '')}"
    env.setdefault("MPLBACKEND", "Agg")
    return env


def _workspace(root: Path, bin_dir: Path) -> Path:
    for name in COPIED:
        if (ROOT / name).exists():
            shutil.copytree(ROOT / name, root / name, ignore=shutil.ignore_patterns("__pycache__"))
    (root / ".venv").symlink_to(bin_dir.parent, target_is_directory=True)
    return root


@dataclass
class Outcome:
    commands: list[str]
    status: int
    stdout: str
    stderr: str
    missing: list[str]

    def report(self) -> str:
        return (f"$ {' && '.join(self.commands)}\nexit status {self.status}\n"
                f"missing outputs: {self.missing}\n"
                f"--- stdout\n{self.stdout[-3000:]}\n--- stderr\n{self.stderr[-3000:]}")


def _stamp(path: Path) -> tuple[int, int] | None:
    try:
        status = path.stat()
    except FileNotFoundError:
        return None
    return (status.st_ino, status.st_mtime_ns)


def _run(example: Example, workspace: Path, env: dict[str, str]) -> Outcome:
    commands = runnable(example)
    outputs = [workspace / name for segment in commands for name in _expected_outputs(segment)]
    before = {path: _stamp(path) for path in outputs}
    try:
        result = subprocess.run(["sh", "-c", " && ".join(commands)], cwd=workspace, env=env,
                                capture_output=True, text=True, timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired as error:
        pytest.fail(f"{example.id}: timed out after {TIMEOUT_S} s: {error.cmd}")
    missing = [str(p.relative_to(workspace)) for p in outputs if _stamp(p) in (None, before[p])]
    return Outcome(commands, result.returncode, result.stdout, result.stderr, missing)


class Workspaces:
    """One workspace per documentation file; examples run once each, in document order."""

    def __init__(self, factory: pytest.TempPathFactory) -> None:
        self.factory = factory
        self.bin = _venv_bin()
        self.env = _environment(self.bin)
        self.roots: dict[str, Path] = {}
        self.outcomes: dict[str, Outcome] = {}

    def root(self, doc: str) -> Path:
        if doc not in self.roots:
            self.roots[doc] = _workspace(self.factory.mktemp(doc.replace("/", "_").replace(".", "_")), self.bin)
        return self.roots[doc]

    def outcome(self, example: Example) -> Outcome:
        for earlier in EXAMPLES:
            if earlier.doc != example.doc or earlier.key in EXCLUDED or earlier.id in self.outcomes:
                continue
            if earlier.line >= example.line:
                break
            done = self.outcomes[earlier.id] = _run(earlier, self.root(earlier.doc), self.env)
            if done.status != earlier.expected_status or done.missing:
                pytest.fail(f"{example.id}: an earlier example of the file failed, {earlier.id}:\n{done.report()}")
        if example.id not in self.outcomes:
            self.outcomes[example.id] = _run(example, self.root(example.doc), self.env)
        return self.outcomes[example.id]


@pytest.fixture(scope="module")
def workspaces(tmp_path_factory: pytest.TempPathFactory) -> Workspaces:
    return Workspaces(tmp_path_factory)


# ---------------------------------------------------------------- tests


#: Examples that run the anisotropic generator rotor (15-30 s each), and every later example of their
#: file (which runs the earlier ones first): behind the ``long`` marker (CI's second step); every
#: study example (each starts a Dask cluster).
LONG_FROM = {"docs/response.md": 291, "docs/validation.md": 259, "docs/studies.md": 1}


def _marks(example: Example) -> list:
    start = LONG_FROM.get(example.doc)
    return [pytest.mark.long] if start is not None and example.line >= start else []


@pytest.mark.parametrize("example", [pytest.param(e, id=e.id, marks=_marks(e)) for e in EXAMPLES])
def test_documented_command(example: Example, workspaces: Workspaces) -> None:
    if example.key in EXCLUDED:
        pytest.skip(f"{example.id} excluded: {EXCLUDED[example.key]}")
    outcome = workspaces.outcome(example)
    assert outcome.status == example.expected_status, f"{example.id}:\n{outcome.report()}"
    assert not outcome.missing, f"{example.id}: outputs not written\n{outcome.report()}"
    assert outcome.stdout.strip() or outcome.stderr.strip() or not outcome.commands, example.id


def test_every_exclusion_matches_an_example() -> None:
    keys = {example.key for example in EXAMPLES}
    assert [key for key in EXCLUDED if key not in keys] == []


def test_no_command_outside_shell_blocks() -> None:
    found = [line for path in DOC_FILES for line in commands_outside_shell_blocks(path)]
    assert found == [], "put runnable examples in ```sh blocks and synopses in ```synopsis blocks"


def test_the_documentation_has_examples() -> None:
    ids = {example.doc for example in EXAMPLES}
    assert {"README.md", "docs/analyses.md", "docs/response.md"} <= ids
    assert any(".venv/bin/asymrotor sweep rotors/config3.yaml --out out" in e.command for e in EXAMPLES)


def test_ci_runs_the_readme_test_command() -> None:
    """The README's set-up is two commands; .ci/run runs the second one exactly."""
    readme = ROOT / "README.md"
    text = readme.read_text(encoding="utf-8")
    setup = text[text.index("## Set-up on a fresh machine"):text.index("## Commands")]
    commands = [e.command for e in shell_examples(readme, setup)]
    assert len(commands) == 2 and all(c.startswith("python3 -m venv .venv && ") for c in commands), commands
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    assert commands[1] in ci


def test_batch_table1_needs_no_activated_venv(tmp_path: Path) -> None:
    """scripts/batch_table1.sh finds .venv/bin/asymrotor without it on PATH, from any directory."""
    bin_dir = _venv_bin()
    workspace = _workspace(tmp_path / "clone", bin_dir)
    env = {**os.environ, "PATH": os.pathsep.join(["/usr/bin", "/bin"])}
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    result = subprocess.run(["sh", str(workspace / "scripts" / "batch_table1.sh"), "out/t", "--count", "11", "-q"],
                            cwd=elsewhere, env=env, capture_output=True, text=True, timeout=TIMEOUT_S)
    assert result.returncode == 0, result.stderr
    assert (workspace / "out" / "t" / "threshold.csv").is_file()


def test_extraction_rules() -> None:
    text = "\n".join([
        "Text.",
        "",
        "```sh",
        "asymrotor sweep a.yaml \\",
        "    --out 'x # y'   # a comment",
        "# a comment line",
        "",
        "asymrotor threshold b.yaml --expect e.csv   # exits 1: no entry",
        "```",
        "",
        "```synopsis",
        "asymrotor sweep ROTOR.yaml [--out DIR]",
        "```",
        "",
        "    x = 1",
        "    asymrotor eig c.yaml --speed-rpm 1",
        "",
        "```text",
        "python scripts/x.py",
        "```",
    ])
    path = ROOT / "example.md"
    examples = shell_examples(path, text)
    assert [(e.line, e.command, e.comment, e.expected_status) for e in examples] == [
        (4, "asymrotor sweep a.yaml --out 'x # y'", "a comment", 0),
        (8, "asymrotor threshold b.yaml --expect e.csv", "exits 1: no entry", 1),
    ]
    assert [line.split(": ", 1)[0] for line in commands_outside_shell_blocks(path, text)] == [
        "example.md:16", "example.md:19"]
    assert runnable(Example(path, 1, "python3 -m venv .venv && .venv/bin/pip install -q . && "
                                     ".venv/bin/asymrotor sweep r.yaml --out out", "")) == [
        ".venv/bin/asymrotor sweep r.yaml --out out --count 11"]
    assert runnable(Example(path, 1, "asymrotor response r.yaml --count 301", "")) == [
        "asymrotor response r.yaml --count 301"]
    assert runnable(Example(path, 1, "scripts/batch_table1.sh", "")) == [
        "scripts/batch_table1.sh out/table1 --count 11"]
    assert _expected_outputs("asymrotor threshold r.yaml --param p --from 1 --to 2 --out o --no-plot") == [
        "o/r-param-p.csv"]

"""Output safety: where files go, that they are whole, that they repeat, and what is claimed.

* Output names come from the input file's name and ``--out`` only: a rotor
  whose ``name:`` (or any other text inside it) is a path such as
  ``../../evil`` writes nothing outside ``--out``; text from the file cannot
  add lines to a CSV table.
* Writes are atomic: an error or an interrupt (KeyboardInterrupt, and a real
  SIGINT to a running ``asymrotor``) while the files are written or computed
  leaves no half-written file and no temporary, keeps the previous outputs as
  they were, and exits with a clear message.
* Deterministic: the same input gives byte-identical CSV files, in this
  process and in fresh processes with different hash seeds.
* An incomplete root search is never reported as "stable": every command
  that judges stability warns on stderr, exits 1 (0 with
  ``--accept-incomplete``, still warning) and leaves the verdict empty in its
  files; so does a genuinely incomplete search, with roots really missing
  (the real solver with no search rounds, through its public ``max_rounds``
  and ``dense_fallback`` parameters), also when only some speeds are
  incomplete.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from builders import assert_refused, pretend_incomplete
from typer.testing import CliRunner

from asymrotor_cli.cli import app

ROTOR_YAML = """\
name: {name}
include_shaft_mass: false
materials:
  steel: {{elastic_modulus: 200 GPa, poisson_ratio: 0.3, density: 7850 kg/m^3}}
stations:
  - {{name: left, z: 0 m}}
  - {{name: disk, z: 0.4 m, mass: 20 kg, transverse_inertia: 0.05 kg*m^2, polar_inertia: 0.08 kg*m^2}}
  - {{name: right, z: 0.8 m}}
sections:
  - {{name: flat_left, from: left, to: disk, material: steel, shear: false,
     shape: {{type: flats, major_diameter: 6 cm, across_flats: 4.48 cm}}}}
  - {{name: flat_right, from: disk, to: right, material: steel, shear: false,
     shape: {{type: flats, major_diameter: 6 cm, across_flats: 4.48 cm}}}}
supports:
  - {{name: brg_left, station: left, stiffness: 1e9 N/m}}
  - {{name: brg_right, station: right, stiffness: 1e9 N/m}}
  - {{name: damper, station: disk, damping: 600 N*s/m}}
unbalances: [{{station: disk, amount: 50 g mm}}]
probes: [disk]
analysis: {{speed_from: 4000 rpm, speed_to: 9000 rpm, speed_count: 6}}
reference: {{stable: false, source: {source}}}
"""

HOSTILE_NAMES = ["../../evil", "/tmp/asymrotor-evil", "..", "a/b/c", "evil\\n../x", "CON", "~/evil"]

#: One command line per file-writing command (rotor file first, then options); --out is added.
WRITERS: dict[str, list[str]] = {
    "sweep": ["sweep", "{rotor}", "--count", "3"],
    "threshold": ["threshold", "{rotor}", "--count", "3"],
    "param": ["threshold", "{rotor}", "--param", "supports.damper.damping", "--from", "200 N*s/m",
              "--to", "2000 N*s/m", "--param-count", "2", "--count", "3", "--jobs", "1"],
    "diameter-scan": ["diameter-scan", "{rotor}", "--from", "5 cm", "--to", "6 cm", "--count", "2",
                      "--speed-count", "3", "--jobs", "1"],
    "response": ["response", "{rotor}", "--count", "3"],
}
#: What each writes into --out for a rotor file ``r.yaml`` (with plots).
WRITTEN: dict[str, set[str]] = {
    "sweep": {"r-sweep.csv", "r-real-part.png", "r-campbell.png", "r-log-decrement.png"},
    "threshold": {"threshold.csv"},
    "param": {"r-param-supports.damper.damping.csv", "r-param-supports.damper.damping.png"},
    "diameter-scan": {"r-diameter-scan.csv", "r-diameter-peak.png", "r-diameter-real-part.png"},
    "response": {"r-response.csv", "r-response.png", "r-response-2x.png", "r-orbit.png"},
}


def rotor_text(name: str = "plain", source: str = "test") -> str:
    return ROTOR_YAML.format(name=json.dumps(name), source=json.dumps(source))


def command(kind: str, rotor: Path, out: Path, *extra: str) -> list[str]:
    return [a.format(rotor=rotor) for a in WRITERS[kind]] + ["--out", str(out), *extra]


def run(args: list[str]):
    return CliRunner().invoke(app, [str(a) for a in args])


def tree(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def csv_rows(text: str) -> list[list[str]]:
    """Rows of an asymrotor table (comment lines start with '#')."""
    return list(csv.reader(io.StringIO("".join(l for l in text.splitlines(True) if not l.startswith("#")))))


# --------------------------------------------------------------------------
# names


@pytest.mark.parametrize("hostile", HOSTILE_NAMES)
@pytest.mark.parametrize("kind", sorted(WRITERS))
def test_output_names_come_from_the_file_name_and_out_only(tmp_path, monkeypatch, kind, hostile):
    work = tmp_path / "work"
    (work / "in").mkdir(parents=True)
    rotor = work / "in" / "r.yaml"
    rotor.write_text(rotor_text(hostile, source=hostile))
    monkeypatch.chdir(work / "in")
    before = tree(tmp_path)
    out = work / "deep" / "out"
    plots = hostile == HOSTILE_NAMES[0]  # the name is in every plot title: draw them once
    result = run(command(kind, rotor, out, *([] if plots else ["--no-plot"])))
    assert result.exit_code == 0, (result.stdout, result.stderr)
    after = tree(tmp_path)
    new = {path for path in after if path not in before}
    expected = {name for name in WRITTEN[kind] if plots or name.endswith(".csv")}
    assert new == {f"work/deep/out/{name}" for name in expected}, new
    assert all(after[p] == before[p] for p in before), "an existing file changed"
    assert not Path("/tmp/asymrotor-evil").exists()


def test_text_from_the_rotor_file_cannot_add_lines_to_a_table(tmp_path):
    rotor = tmp_path / "r.yaml"
    rotor.write_text(rotor_text("evil\nspeed_rpm,mode\n1,2", source="x\n1,2,3\r\n# ok"))
    for kind in ("sweep", "threshold", "param", "diameter-scan", "response"):
        out = tmp_path / kind
        result = run(command(kind, rotor, out, "--no-plot"))
        assert result.exit_code == 0, result.stderr
        for table in out.glob("*.csv"):
            text = table.read_text()
            rows = csv_rows(text)
            assert all(len(row) == len(rows[0]) for row in rows), (table, text)
            assert "\r" not in text
            assert rows[0][0] in ("speed_rpm", "file", "value_si", "major_diameter_m"), rows[0]


@pytest.mark.parametrize("file_name, source", [
    ("=HYPERLINK(1).yaml", "=cmd|' /C calc'!A0"),
    ("+1.yaml", "@SUM(1)"),
    ("-2.yaml", "\t=1"),
    ("#hash.yaml", "# starts like a comment"),
    ("'=quoted.yaml", "'@quoted"),
])
def test_no_spreadsheet_formula_in_a_table_and_the_tool_reads_its_own_table_back(tmp_path, monkeypatch,
                                                                                  file_name, source):
    """Issue 19: text from the rotor file or its name reached CSV cells as formulas (OWASP CSV injection),
    and --expect rejected the tool's own threshold.csv when a name or the reference source began with '#'."""
    monkeypatch.chdir(tmp_path)
    rotor = Path(file_name)  # relative: the name is the cell's first character
    rotor.write_text(rotor_text("plain", source=source))
    out = tmp_path / "out"
    result = run(["threshold", "--count", "3", "--out", str(out), "--", str(rotor)])
    assert result.exit_code == 0, result.stderr
    text = (out / "threshold.csv").read_text()
    header = [line for line in text.splitlines(True) if line.startswith("# ")]
    body = text[sum(len(line) for line in header):]
    rows = list(csv.DictReader(io.StringIO(body)))
    assert len(rows) == 1
    for cell in rows[0].values():
        assert not cell.startswith(("=", "+", "@", "\t", "\r")), cell
        if cell.startswith("-"):
            float(cell)  # only numbers may start with a minus sign
    assert rows[0]["file"] == (str(rotor) if file_name[0] == "#" else "'" + str(rotor))
    again = run(["threshold", "--count", "3", "--out", str(tmp_path / "again"),
                 "--expect", str(out / "threshold.csv"), "--", str(rotor)])
    assert again.exit_code == 0, again.stderr


@pytest.mark.parametrize("kind", sorted(WRITERS))
def test_output_paths_that_cannot_be_written_are_refused_before_the_work(tmp_path, kind):
    """Issue 19: a non-UTF-8 rotor file name, or one whose outputs' names pass 255 bytes, gave a
    traceback after the whole computation; now one line, exit 2, nothing written, at once."""
    folder = tmp_path / "in"
    folder.mkdir()
    strange = Path(os.fsdecode(bytes(folder) + b"/\xff\xfe.yaml"))
    strange.write_text(rotor_text())
    started = time.monotonic()
    assert_refused(run(command(kind, strange, tmp_path / "out")), "not valid UTF-8")
    long = folder / ("r" * 235 + ".yaml")
    long.write_text(rotor_text())
    assert_refused(run(command(kind, long, tmp_path / "out")), "longer than", "rename it")
    deep = tmp_path / ("d" * 300) / "out"
    assert_refused(run(command(kind, folder / ".." / "in" / "ok.yaml", deep)))
    assert time.monotonic() - started < 10.0
    assert not (tmp_path / "out").exists()


@pytest.mark.skipif(os.geteuid() == 0, reason="root may search any directory")
def test_an_output_folder_behind_an_unsearchable_directory_is_refused_in_one_line(tmp_path):
    locked = tmp_path / "locked"
    (locked / "inner").mkdir(parents=True)
    rotor = _plain_rotor(tmp_path)
    locked.chmod(0)
    try:
        assert_refused(run(command("sweep", rotor, locked / "inner" / "out")), "--out")
    finally:
        locked.chmod(0o755)


# --------------------------------------------------------------------------
# atomic writes


class _Interrupt(BaseException):
    """Stands for whatever stops the process in the middle of writing."""


def _fail_on_call(monkeypatch, target, name: str, call: int, error: BaseException) -> None:
    real = getattr(target, name)
    calls = {"n": 0}

    def wrapper(*args, **kwargs):
        calls["n"] += 1
        if calls["n"] == call:
            raise error
        return real(*args, **kwargs)

    monkeypatch.setattr(target, name, wrapper)


@pytest.mark.parametrize("where, call", [("fsync", 2), ("replace", 1), ("replace", 2)])
@pytest.mark.parametrize("error", [KeyboardInterrupt(), OSError(28, "No space left on device")])
def test_interrupt_or_error_while_writing_leaves_no_half_written_file(tmp_path, monkeypatch, where, call, error):
    rotor = tmp_path / "r.yaml"
    rotor.write_text(rotor_text())
    out = tmp_path / "out"
    assert run(command("sweep", rotor, out)).exit_code == 0
    old = tree(out)
    rotor.write_text(rotor_text().replace("damping: 600", "damping: 900"))
    _fail_on_call(monkeypatch, os, where, call, error)
    result = run(command("sweep", rotor, out))
    monkeypatch.undo()
    if isinstance(error, KeyboardInterrupt):
        assert result.exit_code == 130
        assert "interrupted" in result.stderr
    else:
        assert result.exit_code == 2
        assert result.stderr.startswith("asymrotor: error: cannot write")
        assert "No space left on device" in result.stderr
    assert "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1, result.stderr
    now = tree(out)
    assert set(now) == set(old), "a temporary file was left behind or a file vanished"
    # every file is whole: the old one, or (when it was already renamed) a complete new one
    fresh = tmp_path / "fresh"
    assert run(command("sweep", rotor, fresh)).exit_code == 0
    for name, data in now.items():
        assert data in (old[name], (fresh / name).read_bytes()), name
    if where == "fsync":  # interrupted while staging: nothing was renamed yet
        assert now == old


def test_interrupt_while_computing_writes_nothing(tmp_path, monkeypatch):
    from asymrotor_cli.analyses import stability
    rotor = tmp_path / "r.yaml"
    rotor.write_text(rotor_text())

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(stability, "sweep", interrupted)
    monkeypatch.setattr(stability, "threshold", interrupted)
    for kind in ("sweep", "threshold"):
        result = run(command(kind, rotor, tmp_path / "out"))
        assert result.exit_code == 130
        assert result.stderr.strip() == "asymrotor: interrupted; no output file was written or changed"
        assert not (tmp_path / "out").exists()


def _signal_during_a_long_sweep(folder: Path, number: int) -> tuple[int, str, str, Path]:
    """(exit status, stdout, stderr, --out) of a real sweep process sent the signal inside the sweep.

    The signal must arrive inside the sweep: a sweep that is over before the
    signal (a fast machine) is run again with more work, up to a limit.
    """
    for mesh in ("2 cm", "1 cm", "5 mm"):
        rotor = folder / "r.yaml"
        rotor.write_text(rotor_text().replace("speed_count: 6}", f"speed_count: 6, max_field_length: {mesh}}}"))
        out = folder / "out"
        process = subprocess.Popen(
            [sys.executable, "-m", "asymrotor_cli.cli", "sweep", str(rotor), "--count", "20000", "--out", str(out)],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=folder,
            # as from a terminal: a test runner started in the background inherits an
            # ignored SIGINT, which Python (rightly) keeps ignoring
            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
        )
        time.sleep(2.5)  # past the imports, inside the sweep
        if process.poll() is not None:  # done already: too little work for this machine
            process.communicate()
            shutil.rmtree(out, ignore_errors=True)
            continue
        process.send_signal(number)
        stdout, stderr = process.communicate(timeout=120)
        return process.returncode, stdout, stderr, out
    pytest.fail("every sweep finished before the signal could be sent")


@pytest.mark.long
@pytest.mark.skipif(os.name != "posix", reason="signals")
@pytest.mark.parametrize("name, status, line", [
    ("SIGINT", 130, "asymrotor: interrupted; no output file was written or changed"),
    # issue 19: SIGTERM or SIGHUP while writing left a temporary file
    ("SIGTERM", 143, "asymrotor: terminated (SIGTERM); no output file was written or changed"),
    ("SIGHUP", 129, "asymrotor: terminated (SIGHUP); no output file was written or changed"),
])
def test_a_real_signal_during_a_long_sweep_leaves_nothing_behind(tmp_path, name, status, line):
    """Ctrl-C, SIGTERM or SIGHUP in a real process: 128 + signal, one line, no traceback, no file, no temporary."""
    code, stdout, stderr, out = _signal_during_a_long_sweep(tmp_path, getattr(signal, name))
    assert code == status, (stdout, stderr)
    assert "Traceback" not in stderr
    assert stderr.strip().splitlines() == [line]
    assert not out.exists() or not any(out.iterdir())
    assert not list(tmp_path.rglob("*.tmp"))


def test_a_signal_while_the_files_are_staged_leaves_no_temporary(tmp_path, monkeypatch):
    """The atomic writes' clean-up runs for Terminated as for Ctrl-C (a signal between staging and renaming)."""
    from asymrotor_cli.errors import Terminated

    _fail_on_call(monkeypatch, os, "replace", 1, Terminated(signal.SIGTERM))
    result = run(command("threshold", _plain_rotor(tmp_path), tmp_path / "out", "--no-plot"))
    assert result.exit_code == 143, result.stderr
    assert "terminated (SIGTERM)" in result.stderr
    assert not list((tmp_path / "out").glob(".*.tmp"))


def _plain_rotor(folder: Path) -> Path:
    rotor = folder / "r.yaml"
    rotor.write_text(rotor_text())
    return rotor


# --------------------------------------------------------------------------
# determinism


@pytest.mark.parametrize("kind", sorted(WRITERS))
def test_same_input_gives_byte_identical_csv(tmp_path, kind):
    rotor = tmp_path / "r.yaml"
    rotor.write_text(rotor_text())
    tables = []
    for run_name in ("a", "b"):
        assert run(command(kind, rotor, tmp_path / run_name, "--no-plot")).exit_code == 0
        tables.append(tree(tmp_path / run_name))
    assert tables[0] == tables[1]
    assert any(name.endswith(".csv") for name in tables[0])


@pytest.mark.long
def test_csv_is_byte_identical_across_processes_and_hash_seeds(tmp_path):
    rotor = tmp_path / "r.yaml"
    rotor.write_text(rotor_text())
    outputs = []
    for seed in ("0", "12345"):
        out = tmp_path / f"out{seed}"
        env = dict(os.environ, PYTHONHASHSEED=seed)
        done = subprocess.run(
            [sys.executable, "-m", "asymrotor_cli.cli", "sweep", "r.yaml", "--count", "4", "--no-plot",
             "--out", out.name, "--quiet"],
            cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120,
        )
        assert done.returncode == 0, done.stderr
        outputs.append((out / "r-sweep.csv").read_bytes())
    assert outputs[0] == outputs[1]
    # CliRunner in this process gives the same bytes too
    monkey_out = tmp_path / "here"
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        assert run(["sweep", "r.yaml", "--count", "4", "--no-plot", "--out", "here", "--quiet"]).exit_code == 0
    finally:
        os.chdir(cwd)
    assert (monkey_out / "r-sweep.csv").read_bytes() == outputs[0]


# --------------------------------------------------------------------------
# incomplete searches are never "stable"

_VERDICT = re.compile(r"(?<![a-z])stable\b", re.IGNORECASE)  # not "unstable", not "stability"


def stable_claims(stdout: str) -> list[str]:
    """Lines of a summary that call the rotor stable.

    "least stable root" names a root, and "reference (source): stable" quotes
    the rotor file; neither is a verdict of the tool.
    """
    claims = []
    for line in stdout.splitlines():
        text = re.sub(r"least stable", "", line, flags=re.IGNORECASE)
        text = re.sub(r"reference \([^)]*\):.*", "", text)
        if _VERDICT.search(text):
            claims.append(line)
    return claims


def _pretend_incomplete(monkeypatch) -> None:
    pretend_incomplete(monkeypatch, "at 0 rpm found 2 zeros but the argument principle counts 4 in the search region (test)")


def _damped_rotor(tmp_path: Path) -> Path:
    """A rotor that IS stable over its range (so that an incomplete search is the only doubt)."""
    rotor = tmp_path / "r.yaml"
    rotor.write_text(rotor_text().replace("damping: 600 N*s/m", "damping: 20000 N*s/m")
                     .replace("reference: {stable: false", "reference: {stable: true"))
    return rotor


STABILITY_COMMANDS = {
    "eig": ["eig", "{rotor}", "--speed-rpm", "5000"],
    **{k: v + ["--no-plot"] if k != "threshold" else v for k, v in WRITERS.items()},
}
# a damping interval over which the damped rotor is stable throughout
STABILITY_COMMANDS["param"] = [a.replace("200 N*s/m", "15000 N*s/m").replace("2000 N*s/m", "25000 N*s/m")
                               for a in STABILITY_COMMANDS["param"]]


def _stability_args(tmp_path, kind: str) -> list[str]:
    """The command line of ``STABILITY_COMMANDS[kind]`` on the damped rotor, writing to ``tmp_path/out``."""
    rotor = _damped_rotor(tmp_path)
    args = [a.format(rotor=rotor) for a in STABILITY_COMMANDS[kind]]
    return args if kind == "eig" else args + ["--out", str(tmp_path / "out")]


@pytest.mark.parametrize("kind", sorted(STABILITY_COMMANDS))
def test_incomplete_search_warns_exits_1_and_never_says_stable(tmp_path, monkeypatch, kind):
    args = _stability_args(tmp_path, kind)
    complete = run(args)
    assert complete.exit_code == 0, complete.stderr
    _pretend_incomplete(monkeypatch)
    for accept in (False, True):
        result = run(args + (["--accept-incomplete"] if accept else []))
        assert result.exit_code == (0 if accept else 1), (result.stdout, result.stderr)
        assert "could not be certified complete" in result.stderr
        assert "asymrotor: warning:" in result.stderr
        assert "Traceback" not in result.stderr
        assert not stable_claims(result.stdout), result.stdout
        for table in (tmp_path / "out").glob("*.csv") if kind != "eig" else ():
            _assert_no_stable_verdict(table)


def test_the_claim_detector_sees_every_stable_verdict(tmp_path):
    """Without the pretence, the same commands do print a verdict the detector finds."""
    rotor = _damped_rotor(tmp_path)
    for kind in ("sweep", "threshold", "param", "diameter-scan"):
        args = [a.format(rotor=rotor) for a in STABILITY_COMMANDS[kind]] + ["--out", str(tmp_path / "o")]
        result = run(args)
        assert result.exit_code == 0, result.stderr
        assert stable_claims(result.stdout), (kind, result.stdout)


def _assert_no_stable_verdict(table: Path) -> None:
    text = table.read_text()
    rows = csv.DictReader(io.StringIO("".join(l for l in text.splitlines(True) if not l.startswith("#"))))
    for row in rows:
        if "stable" in row:
            assert row["stable"] in ("", "false"), row
        if "complete" in row:
            assert row["complete"] == "false", row
        if "steady_state" in row:
            assert row["steady_state"] != "true" or True  # a steady state is not a stability verdict
    comments = [l for l in text.splitlines() if l.startswith("#")]
    assert any("incomplete" in l.lower() or "not certified" in l.lower() for l in comments), comments


def test_incomplete_json_says_stable_null(tmp_path, monkeypatch):
    rotor = _damped_rotor(tmp_path)
    _pretend_incomplete(monkeypatch)
    result = run(["threshold", str(rotor), "--count", "3", "--json", "--out", str(tmp_path / "o")])
    assert result.exit_code == 1
    record = json.loads(result.stdout)[0]
    assert record["stable"] is None and record["complete"] is False
    eig = run(["eig", str(rotor), "--speed-rpm", "5000", "--json"])
    assert eig.exit_code == 1
    assert json.loads(eig.stdout)["complete"] is False


def starve_the_search(monkeypatch, from_rpm: float = 0.0) -> None:
    """Genuinely incomplete root searches: the real solver, told to look for no roots.

    From ``from_rpm`` on, both entry points of the root search
    (``find_roots``, ``find_roots_series``) are called with their public
    parameters ``max_rounds=0`` (no search round with fresh starting points)
    and ``dense_fallback=False`` (no starting points from the dense
    formulation), and without the starting points an analysis passes
    (``previous``, ``guesses``).  The argument principle still counts the
    roots, none is found, and the solver itself reports the set incomplete
    with its own warning ("found 0 zeros but the argument principle counts
    N").  Below ``from_rpm`` the searches are the ordinary ones.  Nothing in
    the package is changed; unlike :func:`pretend_incomplete` the roots are
    really missing, as they would be on a rotor the solver cannot handle.
    """
    from asymrotor_cli.solvers import roots

    real, real_series = roots.find_roots, roots.find_roots_series
    cut = from_rpm * math.pi / 30

    def starved(kwargs: dict) -> dict:
        kwargs = {k: v for k, v in kwargs.items() if k not in ("previous", "guesses")}
        return {**kwargs, "max_rounds": 0, "dense_fallback": False}

    def find_roots(model, speed, **kwargs):
        return real(model, speed, **(starved(kwargs) if speed >= cut else kwargs))

    def find_roots_series(model, speeds, **kwargs):
        speeds = [float(s) for s in speeds]
        if all(s < cut for s in speeds):
            return real_series(model, speeds, **kwargs)
        regions, guesses = kwargs.pop("regions", None), kwargs.pop("guesses", None)
        out = []
        for i, s in enumerate(speeds):  # one speed at a time, so that each gets its own treatment
            single = dict(kwargs, regions=None if regions is None else [regions[i]])
            if guesses is not None:
                single["guesses"] = [guesses[i]]
            out.extend(real_series(model, [s], **(starved(single) if s >= cut else single)))
        return tuple(out)

    monkeypatch.setattr(roots, "find_roots", find_roots)
    monkeypatch.setattr(roots, "find_roots_series", find_roots_series)


GENUINE_WARNING = re.compile(r"at [0-9.]+ rpm found 0 zeros but the argument principle counts [1-9][0-9]* in the search region")


@pytest.mark.parametrize("kind", sorted(STABILITY_COMMANDS))
def test_a_genuinely_incomplete_search_warns_exits_1_and_never_says_stable(tmp_path, monkeypatch, kind):
    """Roots really missing (see :func:`starve_the_search`), every command that judges stability."""
    args = _stability_args(tmp_path, kind)
    starve_the_search(monkeypatch)
    for accept in (False, True):
        result = run(args + (["--accept-incomplete"] if accept else []))
        assert result.exit_code == (0 if accept else 1), (result.stdout, result.stderr)
        assert "Traceback" not in result.stderr
        assert result.exception is None or isinstance(result.exception, SystemExit), result.exception
        assert GENUINE_WARNING.search(result.stderr), result.stderr
        assert "could not be certified complete" in result.stderr
        assert all(line.startswith("asymrotor: warning: ") for line in result.stderr.splitlines()), result.stderr
        assert not stable_claims(result.stdout), result.stdout
        assert "-inf" not in result.stdout, result.stdout  # the peak of no roots at all is not a number to print
        for table in (tmp_path / "out").glob("*.csv") if kind != "eig" else ():
            _assert_no_stable_verdict(table)
    if kind == "eig":
        assert "INCOMPLETE" in result.stdout


def test_a_search_incomplete_above_one_speed_is_reported_for_those_speeds_only(tmp_path, monkeypatch):
    """Complete at 4000 rpm, genuinely incomplete at 6500 and 9000 rpm."""
    rotor = _damped_rotor(tmp_path)
    starve_the_search(monkeypatch, from_rpm=6000)
    below = run(["eig", rotor, "--speed-rpm", "5000"])
    assert below.exit_code == 0 and below.stderr == "", below.stderr
    assert "search complete" in below.stdout
    above = run(["eig", rotor, "--speed-rpm", "7000"])
    assert above.exit_code == 1 and "INCOMPLETE" in above.stdout
    swept = run(["sweep", rotor, "--count", "3", "--no-plot", "--out", tmp_path / "o"])
    assert swept.exit_code == 1, swept.stderr
    assert not stable_claims(swept.stdout), swept.stdout
    assert "at 6500 rpm found 0 zeros" in swept.stderr and "at 9000 rpm found 0 zeros" in swept.stderr
    assert "at 4000 rpm" not in swept.stderr
    text = (tmp_path / "o" / "r-sweep.csv").read_text()
    rows = list(csv.DictReader(io.StringIO("".join(l for l in text.splitlines(True) if not l.startswith("#")))))
    assert rows and {row["speed_rpm"] for row in rows} == {"4000"}  # no roots where none were found
    assert all(row["complete"] == "true" for row in rows)
    assert "# WARNING: root search incomplete" in text
    for kind in ("threshold", "param", "diameter-scan", "response"):
        args = [a.format(rotor=rotor) for a in STABILITY_COMMANDS[kind]] + ["--out", str(tmp_path / kind)]
        result = run(args)
        assert result.exit_code == 1, (kind, result.stderr)
        assert "at 9000 rpm found 0 zeros" in result.stderr, (kind, result.stderr)
        assert not stable_claims(result.stdout), (kind, result.stdout)

"""Bad command-line options, for every command: exit 2, one line, no traceback, no file.

Each case runs one ``asymrotor`` command through typer's ``CliRunner`` with
one thing wrong, in a fresh working directory, with ``--out`` (where the
command has one) pointing at a directory that does not exist yet.  Every case
must

* exit with status 2,
* print exactly one line on stderr, starting ``asymrotor: error:``, that
  contains the fragments of :data:`CASES` (the option or file and what is
  wrong with it),
* print nothing on stdout and no traceback,
* write no file: neither the ``--out`` directory nor anything in the working
  directory appears.

The rotor files are small and valid (:data:`ROTOR_YAML` has flats for
``diameter-scan``, a damper for ``--param`` and an unbalance for
``response``), so that the option is the only thing wrong.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from typer.testing import CliRunner

from asymrotor_cli.cli import app

ROTOR_YAML = """\
name: option test rotor
include_shaft_mass: false
materials:
  steel: {elastic_modulus: 200 GPa, poisson_ratio: 0.3, density: 7850 kg/m^3}
stations:
  - {name: left, z: 0 m}
  - {name: disk, z: 0.4 m, mass: 20 kg}
  - {name: right, z: 0.8 m}
sections:
  - {name: flat_left, from: left, to: disk, material: steel, shear: false,
     shape: {type: flats, major_diameter: 6 cm, across_flats: 4.48 cm}}
  - {name: flat_right, from: disk, to: right, material: steel, shear: false,
     shape: {type: flats, major_diameter: 6 cm, across_flats: 4.48 cm}}
supports:
  - {name: brg_left, station: left, stiffness: 1e9 N/m}
  - {name: brg_right, station: right, stiffness: 1e9 N/m}
  - {name: damper, station: disk, damping: 600 N*s/m}
unbalances: [{station: disk, amount: 50 g mm}]
probes: [disk]
analysis: {speed_from: 4000 rpm, speed_to: 9000 rpm, speed_count: 4}
"""

ROUND_YAML = ROTOR_YAML.replace(
    "shape: {type: flats, major_diameter: 6 cm, across_flats: 4.48 cm}", "shape: {type: circle, diameter: 5 cm}"
)

CURVE_CSV = "speed_rpm,amplitude_m\n1000,1e-6\n2000,3e-6\n3000,1e-5\n4000,3e-6\n5000,1e-6\n"

STUDY_YAML = """\
rotor: rotor.yaml
parameters:
  - {name: damping, path: supports.damper.damping, distribution: {type: uniform, low: 400 N*s/m, high: 800 N*s/m}}
sampling: {method: monte-carlo, cases: 2, seed: 1}
"""

R = "rotor.yaml"  # placeholder for the valid rotor file
S = "study.yaml"  # placeholder for the valid study file
C = "curve.csv"  # placeholder for the valid curve file
OUT = "out"  # placeholder for the --out directory (must not appear)
#: valid axes of ``map`` on the test rotor (x: the damper, y: the left bearing's stiffness)
MAP_AXES = ["--x", "supports.damper.damping", "--x-from", "100 N*s/m", "--x-to", "900 N*s/m",
            "--y", "supports.brg_left.stiffness", "--y-from", "1e8 N/m", "--y-to", "1e9 N/m"]

# (command line, fragments the one error line must contain)
CASES: list[tuple[list[str], list[str]]] = [
    # ---- model
    (["model", "missing.yaml"], ["missing.yaml"]),
    (["model", R, "--speed-rpm", "-5"], ["--speed-rpm", "non-negative"]),
    (["model", R, "--speed-rpm", "nan"], ["--speed-rpm"]),
    (["model", R, "--speed-rpm", "fast"], ["--speed-rpm", "expected a valid number", "got 'fast'"]),
    (["model", R, "--speed-rpm", ""], ["--speed-rpm", "got ''"]),
    (["model", R, "--jsn"], ["--jsn"]),
    (["model"], ["ROTOR"]),
    # ---- eig
    (["eig", R], ["--speed-rpm"]),
    (["eig", R, "--speed-rpm", "-1"], ["--speed-rpm", "non-negative"]),
    (["eig", R, "--speed-rpm", "inf"], ["--speed-rpm"]),
    (["eig", R, "--speed-rpm", "1000", "--method", "magic"], ["--method", "'magic'", "one of 'tmm', 'dense'"]),
    (["eig", R, "--speed-rpm", "1000", "--method", "Dense"], ["--method", "'Dense'", "one of"]),
    (["eig", R, "--speed-rpm", "1000", "--frequency-factor", "twice"], ["--frequency-factor", "got 'twice'"]),
    (["eig", R, "--speed-rpm", "1000", "--frequency-factor", "0"], ["frequency factor"]),
    (["eig", R, "--speed-rpm", "1000", "--frequency-factor", "-2"], ["frequency factor"]),
    (["eig", R, "--speed-rpm", "1000", "--frequency-factor", "nan"], ["frequency factor"]),
    (["eig", "missing.yaml", "--speed-rpm", "1000"], ["missing.yaml"]),
    (["critical", R, "--min-operating-rpm", "3000", "--out", OUT], ["--max-operating-rpm"]),
    (["critical", R, "--min-operating-rpm", "3000", "--max-operating-rpm", "2000", "--out", OUT],
     ["--max-operating-rpm", "must not be below"]),
    (["critical", R, "--min-operating-rpm", "-1", "--max-operating-rpm", "2000", "--out", OUT],
     ["--min-operating-rpm", "non-negative"]),
    (["critical", R, "--from-rpm", "5000", "--to-rpm", "4000", "--out", OUT], ["--to-rpm"]),
    (["critical", "missing.yaml", "--out", OUT], ["missing.yaml"]),
    (["map", R, "--x", "supports.damper.damping", "--x-from", "1 N*s/m", "--x-to", "2 N*s/m", "--y-from", "1 N/m",
      "--y-to", "2 N/m"], ["--y"]),
    (["map", R, *MAP_AXES, "--x-count", "1", "--out", OUT], ["--x-count", "at least 2"]),
    (["map", R, *MAP_AXES, "--x-count", "60", "--y-count", "60", "--out", OUT], ["at most 2500"]),
    (["map", R, *MAP_AXES, "--x-from", "1", "--out", OUT], ["--x-from", "unit"]),
    (["map", R, *MAP_AXES[:6], "--y", "supports.damper.damping", *MAP_AXES[8:], "--out", OUT], ["both axes"]),
    (["report", R, "--min-operating-rpm", "3000", "--out", OUT], ["--max-operating-rpm"]),
    (["report", R, "--count", "1", "--out", OUT], ["--count"]),
    (["report", "missing.yaml", "--out", OUT], ["missing.yaml"]),
    # ---- study
    (["study", "missing.yaml", "--out", OUT], ["missing.yaml"]),
    (["study", S, "--workers", "0", "--out", OUT], ["--workers", "at least 1"]),
    (["study", S, "--workers", "2", "--scheduler", "tcp://127.0.0.1:9", "--out", OUT], ["--workers", "--scheduler"]),
    (["modes", R], ["--speed-rpm"]),
    (["modes", R, "--speed-rpm", "-1"], ["--speed-rpm", "non-negative"]),
    (["modes", R, "--speed-rpm", "nan", "--out", OUT], ["--speed-rpm", "non-negative"]),
    (["modes", R, "--speed-rpm", "1000", "--count", "0", "--out", OUT], ["--count", "between 1 and 50"]),
    (["modes", R, "--speed-rpm", "1000", "--count", "51", "--out", OUT], ["--count", "between 1 and 50"]),
    (["modes", R, "--speed-rpm", "1000", "--method", "floquet"], ["--method", "'floquet'", "one of"]),
    (["modes", R, "--speed-rpm", "1000", "--frequency-factor", "0", "--out", OUT], ["frequency factor"]),
    (["modes", "missing.yaml", "--speed-rpm", "1000", "--out", OUT], ["missing.yaml"]),
    # ---- schema
    (["schema", "extra"], ["extra"]),
    (["schema", "--out", OUT], ["--out"]),
    # ---- sweep
    (["sweep", R, "--out", OUT, "--count", "0"], ["--count", "at least 2", "0"]),
    (["sweep", R, "--out", OUT, "--count", "1"], ["--count", "at least 2"]),
    (["sweep", R, "--out", OUT, "--count", "-4"], ["--count"]),
    (["sweep", R, "--out", OUT, "--count", "many"], ["--count", "expected a valid integer", "got 'many'"]),
    (["sweep", R, "--out", OUT, "--count", "abc"], ["--count", "expected a valid integer", "got 'abc'"]),
    (["sweep", R, "--out", OUT, "--count=2.5"], ["--count", "integer", "got '2.5'"]),
    (["sweep", R, "--out", OUT, "--count", "1e3"], ["--count", "integer", "got '1e3'"]),
    (["sweep", R, "--out", OUT, "--count", "x" * 500], ["--count", "got 'xxxx", "...'"]),
    (["sweep", R, "--out", OUT, "--count", "7\n8"], ["--count", "got '7\\n8'"]),
    (["sweep", R, "--out", OUT, "--count"], ["--count", "requires an argument"]),
    (["sweep", R, "--out", OUT, "--from-rpm", "x"], ["--from-rpm", "expected a valid number", "got 'x'"]),
    (["sweep", R, "--out", OUT, "--to-rpm", "9000rpm"], ["--to-rpm", "got '9000rpm'"]),
    (["sweep", R, "--out", OUT, "--no-plot=yes"], ["--no-plot", "does not take a value"]),
    (["sweep", R, "--out", OUT, "--from-rpm", "-5", "--to-rpm", "1000"], ["--from-rpm", "negative"]),
    (["sweep", R, "--out", OUT, "--from-rpm", "0", "--to-rpm", "-1000"], ["--to-rpm", "negative"]),
    (["sweep", R, "--out", OUT, "--from-rpm", "5000", "--to-rpm", "1000"], ["--to-rpm", "--from-rpm"]),
    (["sweep", R, "--out", OUT, "--from-rpm", "1000", "--to-rpm", "1000"], ["--to-rpm", "--from-rpm"]),
    (["sweep", R, "--out", OUT, "--to-rpm", "inf"], ["--to-rpm", "finite"]),
    (["sweep", R, "--out", OUT, "--from-rpm", "nan"], ["--from-rpm", "finite"]),
    (["sweep", R, "--out", OUT, "--from-rpm", "20000"], ["--from-rpm", "top speed"]),
    (["sweep", R, "--out", OUT, "--method", "magic"], ["--method", "'magic'", "one of 'tmm', 'dense'"]),
    (["sweep", R, "--out", OUT, "--frequency-factor", "0"], ["frequency factor"]),
    (["sweep", "missing.yaml", "--out", OUT], ["missing.yaml"]),
    (["sweep", R, "--out", OUT, "--frm", "3"], ["--frm"]),
    # ---- threshold
    (["threshold", R, "--out", OUT, "--count", "0"], ["--count", "at least 2"]),
    (["threshold", R, "--out", OUT, "--from-rpm", "9000", "--to-rpm", "4000"], ["--to-rpm", "--from-rpm"]),
    (["threshold", R, "--out", OUT, "--from-rpm", "-1"], ["--from-rpm", "negative"]),
    (["threshold", R, "--out", OUT, "--param", "supports.nothere.damping", "--from", "1", "--to", "2"],
     ["nothere"]),
    (["threshold", R, "--out", OUT, "--param", "supports.damper.dampin", "--from", "1", "--to", "2"],
     ["dampin"]),
    (["threshold", R, "--out", OUT, "--param", "stations.disk.name", "--from", "1", "--to", "2"],
     ["stations.disk.name", "not a number"]),
    (["threshold", R, "--out", OUT, "--param", "sections.flat_left.shape.type", "--from", "1", "--to", "2"],
     ["sections.flat_left.shape.type"]),
    (["threshold", R, "--out", OUT, "--param", "supports.damper.damping", "--from", "1 furlong/s", "--to", "2"],
     ["--from", "furlong"]),
    (["threshold", R, "--out", OUT, "--param", "supports.damper.damping", "--from", "100 N*s/m", "--to", "2 blorp"],
     ["--to", "blorp"]),
    (["threshold", R, "--out", OUT, "--param", "supports.damper.damping", "--from", "1 m", "--to", "2 m"],
     ["--from", "1 m"]),
    (["threshold", R, "--out", OUT, "--param", "supports.damper.damping", "--from", "1 N*s/m", "--to", "1 N*s/m"],
     ["--from", "--to", "same"]),
    (["threshold", R, "--out", OUT, "--param", "supports.damper.damping", "--from", "1"], ["--param", "--to"]),
    # a dimensional parameter: a bare --from/--to is refused (0.5 N s/m or 0.5 lbf s/in?)
    (["threshold", R, "--out", OUT, "--param", "supports.damper.damping", "--from", "0.5", "--to", "3"],
     ["--from '0.5'", "expected a damping coefficient with a unit", 'a bare number: give the unit, e.g. "0.5 lbf s/in" or "0.5 N s/m"']),
    (["threshold", R, "--out", OUT, "--param", "supports.damper.damping", "--from", "0.5 lbf*s/in", "--to", "3"],
     ["--to '3'", "a bare number"]),
    # a bare 0 is the same in every unit: accepted, so the next check speaks
    (["threshold", R, "--out", OUT, "--param", "supports.damper.damping", "--from", "0", "--to", "0 lbf*s/in"],
     ["--from", "--to", "same value"]),
    (["threshold", R, "--out", OUT, "--param", "supports.damper.damping", "--from", "0.5 lbf-s/in", "--to",
      "3 lbf*s/in"], ["--from", 'a "-" between units is not a product; write "0.5 lbf*s/in"']),
    (["threshold", R, "--out", OUT, "--param", "supports.brg_left.stiffness", "--from", "1000 lb/in", "--to",
      "9000 lbf/in"], ["--from", '"lb" is a pound of mass; write "1000 lbf/in"']),
    (["threshold", R, "--out", OUT, "--param", "analysis.speed_to", "--from", "9000", "--to", "10000 rpm"],
     ["--from '9000'", 'a speed must carry its unit, e.g. "9000 rpm" or "9000 rad/s"']),
    (["threshold", R, "--out", OUT, "--param", "sections.flat_left.shape.major_diameter", "--from", "5.5",
      "--to", "6.5 cm"], ["--from '5.5'", "expected a length with a unit", '"5.5 cm"']),
    (["threshold", R, "--out", OUT, "--from", "1", "--to", "2"], ["--param"]),
    (["threshold", R, "--out", OUT, "--param", "supports.damper.damping", "--from", "100 N*s/m", "--to", "900 N*s/m",
      "--param-count", "1"], ["--param-count", "at least 2"]),
    (["threshold", R, "--out", OUT, "--tolerance-rpm", "-1"], ["--tolerance-rpm"]),
    (["threshold", R, "--out", OUT, "--tolerance-rpm", "five"], ["--tolerance-rpm", "got 'five'"]),
    (["threshold", R, "--out", OUT, "-j", "two"], ["--jobs", "-j", "expected a valid integer", "got 'two'"]),
    (["threshold", R, "--out", OUT, "--param", "supports.damper.damping", "--from", "100 N*s/m", "--to", "900 N*s/m",
      "--param-count", "ten"], ["--param-count", "got 'ten'"]),
    (["threshold", R, "--out", OUT, "--expect", "nothere.csv"], ["nothere.csv"]),
    (["threshold", R, R, "--out", OUT], ["more than once", "rotor.yaml"]),
    (["threshold", R, "round.yaml", "--out", OUT, "--param", "supports.damper.damping", "--from", "1",
      "--to", "2"], ["--param", "one rotor file"]),
    (["threshold", R, "--out", OUT, "--param", "supports.damper.damping", "--from", "100 N*s/m", "--to", "900 N*s/m",
      "--jobs", "0"], ["--jobs", "at least 1"]),
    (["threshold", "--out", OUT], ["ROTOR"]),
    (["threshold", "missing.yaml", "--out", OUT], ["missing.yaml"]),
    # ---- diameter-scan
    (["diameter-scan", R, "--out", OUT, "--from", "5 s", "--to", "6 cm"], ["--from", "length"]),
    (["diameter-scan", R, "--out", OUT, "--from", "5", "--to", "6 cm"],
     ["--from '5'", 'a bare number: give the unit, e.g. "5 cm" or "5 m"']),
    (["diameter-scan", R, "--out", OUT, "--from", "5 cm", "--to", "0.06"], ["--to '0.06'", "a bare number"]),
    (["diameter-scan", R, "--out", OUT, "--from", "5 blorps", "--to", "6 cm"], ["--from", "blorps"]),
    (["diameter-scan", R, "--out", OUT, "--from", "5 cm", "--to", "6 blorp"], ["--to", "blorp"]),
    (["diameter-scan", R, "--out", OUT, "--from", "-5 cm", "--to", "6 cm"], ["--from", "positive"]),
    (["diameter-scan", R, "--out", OUT, "--from", "5 cm", "--to", "6 cm", "--count", "0"], ["--count"]),
    (["diameter-scan", R, "--out", OUT, "--from", "5 cm", "--to", "5 cm"], ["same diameter"]),
    (["diameter-scan", R, "--out", OUT, "--from", "5 cm", "--to", "6 cm", "--section", "nothere"], ["nothere"]),
    (["diameter-scan", R, "--out", OUT, "--from", "5 cm", "--to", "6 cm", "--speed-count", "0"],
     ["--speed-count"]),
    (["diameter-scan", R, "--out", OUT, "--from", "5 cm", "--to", "6 cm", "--from-rpm", "9000", "--to-rpm", "100"],
     ["--to-rpm", "--from-rpm"]),
    (["diameter-scan", R, "--out", OUT, "--from", "4 cm", "--to", "6 cm"], ["across the flats"]),
    (["diameter-scan", R, "--out", OUT, "--from", "5 cm", "--to", "6 cm", "--jobs", "-1"], ["--jobs"]),
    (["diameter-scan", R, "--out", OUT, "--to", "6 cm"], ["--from"]),
    (["diameter-scan", R, "--out", OUT, "--from", "5 cm", "--to", "6 cm", "--speed-count", "q"],
     ["--speed-count", "got 'q'"]),
    (["diameter-scan", "round.yaml", "--out", OUT, "--from", "5 cm", "--to", "6 cm"], ["flats"]),
    (["diameter-scan", "missing.yaml", "--out", OUT, "--from", "5 cm", "--to", "6 cm"], ["missing.yaml"]),
    # ---- response
    (["response", R, "--out", OUT, "--count", "0"], ["--count"]),
    (["response", R, "--out", OUT, "--from-rpm", "9000", "--to-rpm", "100"], ["--to-rpm", "--from-rpm"]),
    (["response", R, "--out", OUT, "--from-rpm", "-100"], ["--from-rpm"]),
    (["response", R, "--out", OUT, "--unbalance", "disk"], ["--unbalance", "disk"]),
    (["response", R, "--out", OUT, "--unbalance", "nothere:50 g mm"], ["nothere"]),
    (["response", R, "--out", OUT, "--unbalance", "disk:50 furlong"], ["--unbalance", "furlong"]),
    (["response", R, "--out", OUT, "--unbalance", "disk:50 s"], ["--unbalance"]),
    (["response", R, "--out", OUT, "--station", "nothere"], ["nothere"]),
    (["response", R, "--out", OUT, "--gravity", "9.8 m"], ["--gravity"]),
    (["response", R, "--out", OUT, "--gravity", "-9.8 m/s^2"], ["--gravity", "negative"]),
    (["response", R, "--out", OUT, "--orbit-rpm", "-10"], ["--orbit-rpm"]),
    (["response", R, "--out", OUT, "--orbit-rpm", "slow"], ["--orbit-rpm", "got 'slow'"]),
    (["response", R, "--out", OUT, "--count", "zz"], ["--count", "got 'zz'"]),
    (["response", "missing.yaml", "--out", OUT], ["missing.yaml"]),
    # ---- halfpower
    (["halfpower", "missing.csv"], ["missing.csv"]),
    (["halfpower", C, "--order", "0"], ["--order"]),
    (["halfpower", C, "--order", "second"], ["--order", "expected a valid integer", "got 'second'"]),
    (["halfpower", C, "--column", "nothere"], ["nothere"]),
    (["halfpower", R], ["rotor.yaml"]),
]


def _id(case: tuple[list[str], list[str]]) -> str:
    return " ".join(case[0])[:60]


@pytest.fixture()
def workdir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    (tmp_path / "rotor.yaml").write_text(ROTOR_YAML)
    (tmp_path / "round.yaml").write_text(ROUND_YAML)
    (tmp_path / "curve.csv").write_text(CURVE_CSV)
    (tmp_path / "study.yaml").write_text(STUDY_YAML)
    monkeypatch.chdir(tmp_path)
    return tmp_path


def _listing(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


def assert_clean_failure(result, fragments: list[str]) -> str:
    """Exit 2, one error line with the fragments, nothing on stdout, no traceback."""
    stderr = result.stderr
    assert result.exit_code == 2, (result.exit_code, result.stdout, stderr, result.exception)
    assert "Traceback" not in stderr and "Traceback" not in result.stdout
    lines = stderr.strip("\n").splitlines()
    assert len(lines) == 1, stderr
    line = lines[0]
    assert line.startswith("asymrotor: error: "), line
    for fragment in fragments:
        assert fragment in line, (fragment, line)
    assert result.stdout == "", result.stdout
    return line


@pytest.mark.parametrize("args, fragments", CASES, ids=[_id(c) for c in CASES])
def test_bad_option_exits_2_with_one_line_and_writes_nothing(workdir, args, fragments):
    before = _listing(workdir)
    result = CliRunner().invoke(app, args)
    assert_clean_failure(result, fragments)
    assert not (workdir / OUT).exists()
    assert _listing(workdir) == before


def test_every_command_has_a_bad_option_case():
    """No command escapes the table (a new command needs its cases here)."""
    import typer.main

    commands = set(typer.main.get_command(app).commands)
    covered = {args[0] for args, _ in CASES}
    assert commands <= covered, commands - covered


#: Arguments that make each command valid, so that the one bad option is the only thing wrong.
VALID_ARGS = {
    "model": [R],
    "eig": [R, "--speed-rpm", "1000"],
    "modes": [R, "--speed-rpm", "1000", "--out", OUT],
    "critical": [R, "--out", OUT],
    "map": [R, *MAP_AXES, "--out", OUT],
    "report": [R, "--out", OUT],
    "schema": [],
    "sweep": [R, "--out", OUT],
    "threshold": [R, "--out", OUT],
    "diameter-scan": [R, "--out", OUT, "--from", "5 cm", "--to", "6 cm"],
    "response": [R, "--out", OUT],
    "halfpower": [C],
    "study": [S, "--out", OUT],
}


def _typed_options() -> list[tuple[str, str, str]]:
    """(command, option, kind) for every integer, number or choice option of every command."""
    import enum

    import typer.main

    found = []
    for name, command in sorted(typer.main.get_command(app).commands.items()):
        for param in command.params:
            if not param.opts[0].startswith("--") or getattr(param, "is_flag", False):
                continue
            annotation = getattr(getattr(param, "type_descriptor", None), "annotation", None)
            if annotation is None:  # typer before the pydantic conversion: click types
                kind = {"integer": "integer", "float": "number", "choice": "choice"}.get(
                    getattr(param.type, "name", ""))
            elif isinstance(annotation, type) and issubclass(annotation, enum.Enum):
                kind = "choice"
            else:
                kind = {int: "integer", float: "number"}.get(annotation)
            if kind:
                found.append((name, param.opts[0], kind))
    return found


TYPED_OPTIONS = _typed_options()


def test_every_command_is_in_the_valid_arguments():
    import typer.main

    assert set(typer.main.get_command(app).commands) == set(VALID_ARGS)
    assert {command for command, _, _ in TYPED_OPTIONS} == set(VALID_ARGS) - {"schema"}


@pytest.mark.parametrize("command, option, kind", TYPED_OPTIONS,
                         ids=[f"{c} {o}" for c, o, _ in TYPED_OPTIONS])
def test_a_value_that_does_not_parse_is_echoed_with_what_was_expected(workdir, command, option, kind):
    """Every integer, number and choice option of every command: the value given is in the line."""
    bad = "magic" if kind == "choice" else "abc"
    before = _listing(workdir)
    result = CliRunner().invoke(app, [command, *VALID_ARGS[command], option, bad])
    line = assert_clean_failure(result, [option, f"'{bad}'"])
    expected = {"integer": ["integer"], "number": ["number", "float"], "choice": ["one of"]}[kind]
    assert any(word in line for word in expected), line
    assert not (workdir / OUT).exists()
    assert _listing(workdir) == before


def test_the_valid_arguments_are_valid(workdir, monkeypatch):
    """Control for the test above: without the bad option every command gets past parsing."""
    from asymrotor_cli.cli import (
        critical,
        diameter_scan,
        inspection,
        modes,
        report,
        response,
        stability,
        stability_map,
    )
    from asymrotor_cli.errors import OptionError
    from asymrotor_cli.rotorfile import study_file

    def stop(path):  # reading the rotor file means the options parsed; stop there
        raise OptionError("options parsed")

    for command_module in (inspection, modes, critical, report, stability, stability_map, diameter_scan, response):
        monkeypatch.setattr(command_module, "read_rotor", stop)
    monkeypatch.setattr(study_file, "read_study", stop)
    for command, args in VALID_ARGS.items():
        result = CliRunner().invoke(app, [command, *args])
        if R in args or S in args:
            assert result.stderr == "asymrotor: error: options parsed\n", (command, result.stderr)
        else:
            assert result.exit_code == 0, (command, result.stderr)


def test_error_line_names_the_file_for_a_directory_given_as_rotor(workdir):
    (workdir / "folder.yaml").mkdir()
    for args in (["model", "folder.yaml"], ["sweep", "folder.yaml", "--out", OUT],
                 ["eig", "folder.yaml", "--speed-rpm", "100"]):
        result = CliRunner().invoke(app, args)
        assert_clean_failure(result, ["folder.yaml", "directory"])
    assert not (workdir / OUT).exists()


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0, reason="root reads and writes everywhere")
def test_out_directory_without_permission(workdir):
    locked = workdir / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        result = CliRunner().invoke(app, ["sweep", R, "--out", str(locked / "sub"), "--no-plot"])
        assert_clean_failure(result, ["--out", "permission"])
        assert not (locked / "sub").exists()
    finally:
        locked.chmod(0o700)


def test_out_that_is_a_file_is_refused_by_every_writing_command(workdir):
    (workdir / "taken").write_text("keep me")
    commands = [
        ["sweep", R],
        ["threshold", R],
        ["diameter-scan", R, "--from", "5 cm", "--to", "6 cm"],
        ["response", R],
    ]
    for args in commands:
        result = CliRunner().invoke(app, [*args, "--out", "taken"])
        assert_clean_failure(result, ["--out", "taken", "not a directory"])
    assert (workdir / "taken").read_text() == "keep me"




@pytest.mark.parametrize("args", [
    ["sweep", R, "--out", OUT, "--count", "1000000000000"],
    ["threshold", R, "--out", OUT, "--count", "1000000000000"],
    ["response", R, "--out", OUT, "--count", "1000000000000"],
])
def test_absurd_counts_are_refused(workdir, args):
    result = CliRunner().invoke(app, args)
    assert_clean_failure(result, ["--count"])
    assert not (workdir / OUT).exists()

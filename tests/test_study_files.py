"""Study files: what they resolve to, and one clear line for each kind of mistake.

A study file's quantities take the unit of the rotor field they address, so
its checks run against the base rotor: a path the rotor does not have, or a
value of another kind, is reported at the study file's line with its field
path, as rotor files' problems are (exit 2 from the CLI, nothing written).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from test_bad_options import ROTOR_YAML
from typer.testing import CliRunner

from asymrotor_cli.cli import app
from asymrotor_cli.errors import RotorFileError
from asymrotor_cli.rotorfile.study_file import read_study
from asymrotor_cli.rotorfile.study_spec import study_file_schema

ROTOR = ROTOR_YAML  # the options test rotor: two flats, two bearings and a damper at the disk

GOOD = """\
rotor: rotor.yaml
name: tolerances
fixed:
  analysis.max_field_length: 10 cm
parameters:
  - name: major
    paths: [sections.flat_left.shape.major_diameter, sections.flat_right.shape.major_diameter]
    distribution: {type: tolerance, band: "6 cm +- 0.5 mm"}
  - name: damping
    path: supports.damper.damping
    distribution: {type: normal, mean: 3.426 lbf*s/in, std: 50 N*s/m}
  - name: mass
    path: stations.disk.mass
    distribution: {type: truncated-normal, mean: 20 kg, std: 1 kg, low: 18 kg, high: 21 kg}
  - name: stiffness
    path: supports.brg_left.stiffness
    distribution: {type: lognormal, median: 1e9 N/m, sigma: 0.2}
sampling: {method: latin-hypercube, cases: 8, seed: 5}
analysis:
  running_speeds: [6000 rpm, 7000 rpm]
"""


def _write(tmp_path: Path, study: str) -> Path:
    (tmp_path / "rotor.yaml").write_text(ROTOR)
    path = tmp_path / "study.yaml"
    path.write_text(study)
    return path


def test_a_study_resolves_to_si_against_its_base_rotor(tmp_path):
    definition = read_study(_write(tmp_path, GOOD))
    assert definition.name == "tolerances"
    major, damping, mass, stiffness = definition.parameters
    assert major.paths == ("sections.flat_left.shape.major_diameter", "sections.flat_right.shape.major_diameter")
    assert major.kind == "length" and major.nominal == pytest.approx(0.06, rel=1e-15)
    # a tolerance band is uniform over nominal +- tolerance
    assert major.distribution.type == "uniform"
    assert major.distribution["low"] == pytest.approx(0.0595, rel=1e-14)
    assert major.distribution["high"] == pytest.approx(0.0605, rel=1e-14)
    # 1 lbf s/in = 4.4482216152605 N / 0.0254 m (exact definitions)
    assert damping.distribution["mean"] == pytest.approx(3.426 * 4.4482216152605 / 0.0254, rel=1e-12)
    assert damping.distribution["std"] == 50.0
    assert dict(mass.distribution.values) == {"mean": 20.0, "std": 1.0, "low": 18.0, "high": 21.0}
    assert dict(stiffness.distribution.values) == {"median": 1e9, "sigma": 0.2}
    assert definition.analysis.running_speeds == pytest.approx((6000 * math.pi / 30, 7000 * math.pi / 30), rel=1e-15)
    # the fixed setting is written into the base rotor's data
    assert definition.rotor.data["analysis"]["max_field_length"] == "10 cm"
    assert definition.method == "latin-hypercube" and definition.cases == 8 and definition.seed == 5


def test_a_normal_tolerance_puts_the_band_at_three_standard_deviations(tmp_path):
    text = GOOD.replace('band: "6 cm +- 0.5 mm"}', 'band: "6 cm +- 0.6 mm", shape: normal}')
    major = read_study(_write(tmp_path, text)).parameters[0]
    assert major.distribution.type == "normal"
    assert major.distribution["mean"] == pytest.approx(0.06, rel=1e-15)
    assert major.distribution["std"] == pytest.approx(0.0002, rel=1e-12)


def test_a_grid_gives_its_values_in_si(tmp_path):
    text = """\
rotor: rotor.yaml
parameters:
  - {name: damping, path: supports.damper.damping, grid: {from: 1 lbf*s/in, to: 4 lbf*s/in, count: 4}}
  - {name: stiffness, path: supports.brg_left.stiffness, grid: {from: 1e8 N/m, to: 1e10 N/m, count: 3, spacing: log}}
  - {name: mass, path: stations.disk.mass, values: [18 kg, 44.09245 lb]}
sampling: {method: grid}
"""
    damping, stiffness, mass = read_study(_write(tmp_path, text)).parameters
    unit = 4.4482216152605 / 0.0254
    assert damping.grid_values == pytest.approx(tuple(k * unit for k in (1, 2, 3, 4)), rel=1e-12)
    assert stiffness.grid_values == pytest.approx((1e8, 1e9, 1e10), rel=1e-12)
    assert mass.grid_values == pytest.approx((18.0, 44.09245 * 0.45359237), rel=1e-12)


# (study text, line, field path, fragment of the message)
BAD: list[tuple[str, int | None, str | None, str]] = [
    (GOOD.replace("sampling: {method: latin-hypercube", "sampling: {methd: latin-hypercube"), 18, "sampling.methd",
     'unknown key "methd" (did you mean "method"?)'),
    (GOOD.replace("path: supports.damper.damping", "path: supports.dampr.damping"), 10, "parameters[1].path",
     'has no item "dampr"'),
    (GOOD.replace("mean: 3.426 lbf*s/in", "mean: 3.426 kg"), 11, "parameters[1].distribution.mean",
     "expected a damping coefficient"),
    (GOOD.replace("std: 1 kg, low", "low"), 14, "parameters[2].distribution.std",
     'missing required key "std": a truncated-normal distribution needs mean, std, low, high'),
    (GOOD.replace('band: "6 cm +- 0.5 mm"', 'band: "6 cm"'), 8, "parameters[0].distribution.band",
     'expected "nominal +- tolerance"'),
    (GOOD.replace("cases: 8, seed: 5}", "cases: 8, seed: 5}").replace("latin-hypercube", "sobol").replace(
        "cases: 8", "cases: 12"), 18, "sampling.cases", "needs a power of 2"),
    (GOOD.replace("name: mass", "name: damping"), 12, "parameters[2].name", 'parameter name "damping" is used twice'),
    (GOOD.replace("sections.flat_right.shape.major_diameter]", "stations.disk.mass]"), 7, "parameters[0].paths",
     "paths moved together must hold the same kind of quantity"),
    (GOOD.replace("latin-hypercube, cases: 8,", "grid,"), 8, "parameters[0].distribution",
     "grid sampling takes a grid or values for every parameter"),
    (GOOD.replace("rotor: rotor.yaml", "rotor: nowhere.yaml"), 1, "rotor", "cannot read the base rotor file"),
    (GOOD.replace("analysis.max_field_length: 10 cm", "analysis.max_field_length: 10 kg"), 4,
     "fixed[\"analysis.max_field_length\"]", "expected a length"),
    (GOOD.replace("running_speeds: [6000 rpm, 7000 rpm]", "running_speeds: [6000]"), 20,
     "analysis.running_speeds[0]", "rpm"),
    (GOOD.replace("distribution: {type: lognormal, median: 1e9 N/m, sigma: 0.2}",
                  "distribution: {type: lognormal, median: 1e9 N/m, sigma: 0.2, low: 1 N/m}"), 17,
     "parameters[3].distribution.low", 'a lognormal distribution takes no "low"'),
]


@pytest.mark.parametrize("text, line, path, fragment", BAD, ids=[b[3][:40] for b in BAD])
def test_a_bad_study_file_gives_its_line_field_path_and_what_was_expected(tmp_path, text, line, path, fragment):
    study = _write(tmp_path, text)
    with pytest.raises(RotorFileError) as caught:
        read_study(study)
    error = caught.value
    assert (error.line, error.field_path) == (line, path), str(error)
    assert fragment in error.message, error.message
    assert error.file == str(study)


def test_the_cli_reports_a_bad_study_in_one_line_and_writes_nothing(tmp_path, monkeypatch):
    _write(tmp_path, BAD[1][0])
    monkeypatch.chdir(tmp_path)
    before = sorted(p.name for p in tmp_path.iterdir())
    result = CliRunner().invoke(app, ["study", "study.yaml", "--out", "out"])
    assert result.exit_code == 2
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("asymrotor: error: study.yaml:10: parameters[1].path:"), lines
    assert "Traceback" not in result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_the_study_schema_is_printed_and_names_every_section():
    result = CliRunner().invoke(app, ["schema", "--study"])
    assert result.exit_code == 0, result.stderr
    schema = json.loads(result.stdout)
    assert schema == json.loads(json.dumps(study_file_schema()))
    assert {"rotor", "parameters", "sampling", "analysis", "fixed"} <= set(schema["properties"])
    assert schema["title"] == "asymrotor study file"

"""Options that work the same across commands (issue 16's "consistent options").

* Help text names values the shell way (NUMBER, INTEGER, TEXT, PATH), never
  by Python type (``<float>``, ``<list[Path]>``), for every command.
* ``sweep`` takes several rotor files like ``threshold`` (all read before any
  work; two files with one stem refused), and ``--json`` prints every root.
* ``eig`` says that conjugate roots are left out of its listing.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
import typer.main
from typer.testing import CliRunner

from asymrotor_cli.cli import app

ROOT = Path(__file__).resolve().parents[1]
BONES = ROOT / "rotors" / "bones_hannam.yaml"
COMMANDS = sorted(typer.main.get_command(app).commands)


@pytest.mark.parametrize("command", COMMANDS)
def test_help_names_values_without_python_types(command):
    done = CliRunner().invoke(app, [command, "--help"])
    assert done.exit_code == 0
    assert not re.search(r"<(?:float|int|str|path|Path|list\[[^]]*\])>", done.stdout), done.stdout
    assert "list[" not in done.stdout


def test_help_value_names_keep_the_help_column():
    from asymrotor_cli.cli.app import plain_value_names

    text = "  --count <int>      Number.\n  --to-rpm <float>   Top.\n  ROTOR <list[Path]>  Files."
    assert plain_value_names(text) == "  --count INTEGER    Number.\n  --to-rpm NUMBER    Top.\n  ROTOR PATH...       Files."


def test_sweep_takes_several_rotor_files_and_prints_json(tmp_path):
    """Two files: both sets of outputs, one JSON record each whose roots are the CSV's rows; the verdicts are
    each file's own (Bones and Hannam stable, config3 unstable from about 8816 rpm)."""
    config3 = ROOT / "rotors" / "config3.yaml"
    done = CliRunner().invoke(app, ["sweep", str(BONES), str(config3), "--count", "11", "--json", "--no-plot",
                                    "--out", str(tmp_path)])
    assert done.exit_code == 0, done.stderr
    records = json.loads(done.stdout)
    assert [Path(r["file"]).name for r in records] == ["bones_hannam.yaml", "config3.yaml"]
    assert records[0]["stable"] is True and records[1]["stable"] is False
    assert 8700 < records[1]["unstable_ranges_rpm"][0][0] < 8900
    for record, stem in zip(records, ("bones_hannam", "config3")):
        lines = (tmp_path / f"{stem}-sweep.csv").read_text().splitlines()
        rows = [line for line in lines if not line.startswith("#")][1:]
        assert len(rows) == len(record["roots"])
        first = rows[0].split(",")
        assert float(first[2]) == pytest.approx(record["roots"][0]["real_per_s"], rel=1e-11)


def test_sweep_refuses_files_that_would_overwrite_each_other(tmp_path):
    other = tmp_path / "elsewhere"
    other.mkdir()
    (other / "bones_hannam.yaml").write_text(BONES.read_text())
    done = CliRunner().invoke(app, ["sweep", str(BONES), str(other / "bones_hannam.yaml"), "--out",
                                    str(tmp_path / "out")])
    assert done.exit_code == 2 and "same outputs" in done.stderr
    assert not (tmp_path / "out").exists()


def test_a_bad_second_file_stops_the_sweep_before_any_output(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [unclosed\n")
    done = CliRunner().invoke(app, ["sweep", str(BONES), str(bad), "--out", str(tmp_path / "out")])
    assert done.exit_code == 2 and "bad.yaml" in done.stderr
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def test_eig_says_conjugates_are_left_out():
    done = CliRunner().invoke(app, ["eig", str(BONES), "--speed-rpm", "9000"])
    assert done.exit_code == 0
    assert "each conjugate pair is listed once" in done.stdout


def test_response_prints_json(tmp_path):
    """``response --json``: per station the 1x and 2x amplitudes of the API's result, null where unstable."""
    import math

    import numpy as np

    from asymrotor_cli.analyses.response import forced_response
    from asymrotor_cli.analyses.speed_grids import default_speed_grid
    from asymrotor_cli.cli.response import parse_unbalance
    from asymrotor_cli.rotorfile.loading import load_rotor

    rotor = ROOT / "rotors" / "config4.yaml"
    done = CliRunner().invoke(app, ["response", str(rotor), "--unbalance", "center:50 g mm", "--count", "5",
                                    "--station", "center", "--json", "--no-plot", "--out", str(tmp_path)])
    assert done.exit_code == 0, done.stderr
    record = json.loads(done.stdout)
    model = load_rotor(rotor)
    result = forced_response(model, default_speed_grid(model, count=5),
                             unbalances=(parse_unbalance("center:50 g mm", model),),
                             stations=(["center" == s.name for s in model.stations].index(True),))
    (station,) = record["stations"]
    assert station["name"] == "center"
    for written, expected in zip(station["synchronous_amplitude_m"], result.synchronous_amplitude[:, 0]):
        if written is None:
            assert not math.isfinite(expected) or np.isnan(expected)
        else:
            assert written == pytest.approx(expected, rel=1e-12)
    assert len(record["speeds_rpm"]) == 5 and len(record["steady_state"]) == 5

"""Command-line tests through typer's CliRunner: exit codes, files, columns, JSON shapes.

The rotor files are written here so that the numbers they must give are known:

* ``bones.yaml``: the single-mass rotor of the paper's Appendix A (K1* = 9983
  lbf/in, K2* = 13060 lbf/in, omega_1 = 877.9 rad/s, rigid bearings, light
  shaft).  Undamped it is unstable exactly between sqrt(K1*/M) and
  sqrt(K2*/M); its threshold damping is 1.633 lbf s/in (paper: 1.63).
* ``flats.yaml``: a disk between two flattened half-shafts, for
  ``diameter-scan``.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import pytest
from builders import pretend_incomplete
from typer.testing import CliRunner

from asymrotor_cli import __version__
from asymrotor_cli.cli import app

RPM = 30.0 / math.pi
LBF_PER_IN = 4.4482216152605 / 0.0254
E_PSI = 2.0e11 / 6894.757293168
K1_LBF_IN, K2_LBF_IN = 9.983e3, 13.06e3
MASS_LBF_S2_IN = K1_LBF_IN / 877.9**2
W1 = math.sqrt(K1_LBF_IN / MASS_LBF_S2_IN)  # rad/s, 877.9
W2 = math.sqrt(K2_LBF_IN / MASS_LBF_S2_IN)


def bones_yaml(damping: str = "0 lbf*s/in", reference: str = "") -> str:
    moments = [k * 20.0**3 / (48.0 * E_PSI) for k in (K1_LBF_IN, K2_LBF_IN)]
    shape = (f"{{type: explicit, area: 1 in^2, second_moment_xi: {moments[0]!r} in^4, "
             f"second_moment_eta: {moments[1]!r} in^4}}")
    return f"""\
name: Bones and Hannam
include_shaft_mass: false
materials:
  steel: {{elastic_modulus: 200 GPa, poisson_ratio: 0.3, density: 7850 kg/m^3}}
stations:
  - {{name: left, z: 0 in}}
  - {{name: mass, z: 10 in, mass: {MASS_LBF_S2_IN!r} lbf*s^2/in}}
  - {{name: right, z: 20 in}}
sections:
  - {{name: left_half, from: left, to: mass, material: steel, shear: false, shape: {shape}}}
  - {{name: right_half, from: mass, to: right, material: steel, shear: false, shape: {shape}}}
supports:
  - {{name: brg_left, station: left, stiffness: 1e12 lbf/in}}
  - {{name: brg_right, station: right, stiffness: 1e12 lbf/in}}
  - {{name: damper, station: mass, damping: {damping}}}
analysis: {{speed_from: 8000 rpm, speed_to: 10000 rpm, speed_count: 21}}
{reference}"""


FLATS_YAML = """\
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
  - {name: brg_left, station: left, stiffness: 1e13 N/m}
  - {name: brg_right, station: right, stiffness: 1e13 N/m}
  - {name: damper, station: disk, damping: 600 N*s/m}
analysis: {speed_from: 4000 rpm, speed_to: 9000 rpm, speed_count: 16}
"""


@pytest.fixture()
def runner() -> CliRunner:
    return CliRunner()


@pytest.fixture()
def rotors(tmp_path: Path) -> Path:
    folder = tmp_path / "rotors"
    folder.mkdir()
    (folder / "bones.yaml").write_text(bones_yaml(
        reference="reference: {predicted_threshold_speed: 8383 rpm, observed_threshold_speed: 8300 rpm, "
                  "stable: false, source: test}\n"))
    (folder / "bones_damped.yaml").write_text(bones_yaml("2 lbf*s/in"))
    (folder / "flats.yaml").write_text(FLATS_YAML)
    return folder


def run(runner: CliRunner, *args: str):
    return runner.invoke(app, [str(a) for a in args])


def read_table(path: Path) -> tuple[list[str], list[dict[str, str]]]:
    lines = path.read_text().splitlines()
    header = [line for line in lines if line.startswith("#")]
    return header, list(csv.DictReader(line for line in lines if not line.startswith("#")))


def assert_one_line_error(result, *fragments: str) -> None:
    assert result.exit_code == 2, (result.exit_code, result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("asymrotor: error:")
    assert "Traceback" not in result.stderr
    for fragment in fragments:
        assert fragment in lines[0]


# --------------------------------------------------------------------------
# basics
# --------------------------------------------------------------------------


def test_help_and_version(runner):
    result = run(runner, "--help")
    assert result.exit_code == 0
    for command in ("model", "eig", "schema", "sweep", "threshold", "diameter-scan"):
        assert command in result.stdout
    version = run(runner, "--version")
    assert version.exit_code == 0 and version.stdout.strip() == f"asymrotor {__version__}"


def test_help_does_not_import_the_numerics():
    import subprocess
    import sys

    code = (
        "import sys\n"
        "from asymrotor_cli.cli import app\n"
        "try:\n    app(['--help'])\nexcept SystemExit:\n    pass\n"
        "heavy = [m for m in ('numpy', 'scipy', 'matplotlib', 'pint', 'yaml') if m in sys.modules]\n"
        "print(','.join(heavy), file=sys.stderr)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stderr.strip() == ""


def test_schema_prints_json_schema(runner):
    result = run(runner, "schema")
    assert result.exit_code == 0
    schema = json.loads(result.stdout)
    assert schema["$schema"].startswith("https://json-schema.org/")
    assert "stations" in schema["properties"]


def test_model_json_shape(runner, rotors):
    result = run(runner, "model", rotors / "bones.yaml", "--json")
    assert result.exit_code == 0, result.stderr
    record = json.loads(result.stdout)
    station_keys = {"name", "z_m", "mass_kg", "Jt_kg_m2", "Jp_kg_m2", "kxx_N_per_m", "kxy_N_per_m",
                    "cxx_N_s_per_m", "cxy_N_s_per_m", "kaa_N_m_per_rad", "kab_N_m_per_rad",
                    "caa_N_m_s_per_rad", "cab_N_m_s_per_rad"}
    field_keys = {"length_m", "E_Pa", "G_Pa", "area_m2", "I_xi_m4", "I_eta_m4", "kappa", "angle_rad"}
    assert len(record["stations"]) == 3 and len(record["fields"]) == 2
    assert all(station_keys <= set(s) for s in record["stations"])
    assert all(field_keys <= set(f) for f in record["fields"])
    mass = record["stations"][1]
    assert mass["mass_kg"] == pytest.approx(MASS_LBF_S2_IN * LBF_PER_IN, rel=1e-12)
    assert record["stations"][0]["kxx_N_per_m"] == pytest.approx(1e12 * LBF_PER_IN)
    assert record["fields"][0]["length_m"] == pytest.approx(0.254)
    assert record["fields"][0]["kappa"] is None  # shear off


def test_model_text(runner, rotors):
    result = run(runner, "model", rotors / "bones.yaml")
    assert result.exit_code == 0
    assert "stations:" in result.stdout and "fields" in result.stdout


def test_eig_json_shape_and_values(runner, rotors):
    speed_rpm = 0.5 * (W1 + W2) * RPM
    result = run(runner, "eig", rotors / "bones.yaml", "--speed-rpm", speed_rpm, "--json")
    assert result.exit_code == 0, result.stderr
    record = json.loads(result.stdout)
    assert record["speed_rpm"] == pytest.approx(speed_rpm)
    assert record["complete"] is True
    keys = {"real_per_s", "imag_rotating_rad_per_s", "whirl_frequency_hz", "whirl", "log_decrement", "damping_ratio"}
    assert record["roots"] and all(keys <= set(r) for r in record["roots"])
    # inside the band the undamped rotor has a real root with positive real part
    assert max(r["real_per_s"] for r in record["roots"]) > 1.0
    dense = run(runner, "eig", rotors / "bones.yaml", "--speed-rpm", speed_rpm, "--json", "--method", "dense")
    assert dense.exit_code == 0
    assert max(r["real_per_s"] for r in json.loads(dense.stdout)["roots"]) == pytest.approx(
        max(r["real_per_s"] for r in record["roots"]), rel=1e-8)


# --------------------------------------------------------------------------
# sweep
# --------------------------------------------------------------------------


def test_sweep_writes_table_and_plots(runner, rotors, tmp_path):
    out = tmp_path / "out"
    result = run(runner, "sweep", rotors / "bones.yaml", "--out", out)
    assert result.exit_code == 0, result.stderr
    assert sorted(p.name for p in out.iterdir()) == ["bones-campbell.png", "bones-log-decrement.png", "bones-real-part.png", "bones-sweep.csv"]
    for png in ("bones-campbell.png", "bones-real-part.png"):
        data = (out / png).read_bytes()
        assert data.startswith(b"\x89PNG\r\n\x1a\n") and len(data) > 10_000
    header, rows = read_table(out / "bones-sweep.csv")
    required = ["speed_rpm", "mode", "real_per_s", "imag_rotating_rad_per_s", "whirl_frequency_hz", "whirl",
                "log_decrement", "damping_ratio"]
    assert list(rows[0])[: len(required)] == required
    assert header[0] == f"# asymrotor {__version__} sweep"
    assert any(line.startswith("# rotor: bones.yaml sha256: ") for line in header)
    assert "# speeds: 8000 to 10000 rpm, 21 speeds, evenly spaced" in header
    speeds = sorted({float(r["speed_rpm"]) for r in rows})
    assert len(speeds) == 21 and speeds[0] == 8000 and speeds[-1] == 10000
    assert {r["whirl"] for r in rows} <= {"forward", "backward"}
    # one row per speed and mode
    pairs = [(r["speed_rpm"], r["mode"]) for r in rows]
    assert len(pairs) == len(set(pairs))
    unstable = [float(r["speed_rpm"]) for r in rows if float(r["real_per_s"]) > 1e-3]
    assert min(unstable) > W1 * RPM and max(unstable) < W2 * RPM
    assert "unstable from" in result.stdout and "UNSTABLE" in result.stdout


def test_sweep_speed_options_and_no_plot(runner, rotors, tmp_path):
    result = run(runner, "sweep", rotors / "bones_damped.yaml", "--from-rpm", 1000, "--to-rpm", 5000,
                 "--count", 5, "--no-plot", "--out", tmp_path, "--quiet")
    assert result.exit_code == 0, result.stderr
    assert result.stdout == ""
    assert [p.name for p in tmp_path.iterdir() if p.is_file()] == ["bones_damped-sweep.csv"]
    _, rows = read_table(tmp_path / "bones_damped-sweep.csv")
    assert sorted({float(r["speed_rpm"]) for r in rows}) == [1000, 2000, 3000, 4000, 5000]


def test_sweep_is_byte_identical_across_runs(runner, rotors, tmp_path):
    for name in ("a", "b"):
        assert run(runner, "sweep", rotors / "bones.yaml", "--out", tmp_path / name).exit_code == 0
    for file in ("bones-sweep.csv", "bones-real-part.png", "bones-campbell.png"):
        assert (tmp_path / "a" / file).read_bytes() == (tmp_path / "b" / file).read_bytes()


@pytest.mark.parametrize(
    "args, fragments",
    [
        (["--count", "0"], ["--count must be at least 2"]),
        (["--from-rpm", "5000", "--to-rpm", "1000"], ["--to-rpm (1000) must be above --from-rpm (5000)"]),
        (["--from-rpm", "-5", "--to-rpm", "1000"], ["--from-rpm must not be negative"]),
        (["--from-rpm", "20000"], ["--from-rpm (20000) must be below the rotor file's top speed"]),
        (["--method", "magic"], ["--method"]),
        (["--frm", "3"], ["No such option: --frm"]),
        (["--count", "many"], ["--count"]),
    ],
)
def test_sweep_bad_options_exit_2_with_one_line_and_no_files(runner, rotors, tmp_path, args, fragments):
    out = tmp_path / "out"
    result = run(runner, "sweep", rotors / "bones.yaml", "--out", out, *args)
    assert_one_line_error(result, *fragments)
    assert not out.exists()


def test_bad_rotor_file_exit_2_and_no_files(runner, tmp_path):
    broken = tmp_path / "broken.yaml"
    broken.write_text(bones_yaml().replace("mass: ", "mass: -", 1))
    out = tmp_path / "out"
    result = run(runner, "sweep", broken, "--out", out)
    assert_one_line_error(result, "broken.yaml")
    assert not out.exists()
    missing = run(runner, "threshold", tmp_path / "nothere.yaml", "--out", out)
    assert_one_line_error(missing, "nothere.yaml")
    assert not out.exists()


def test_out_that_is_a_file_is_refused(runner, rotors, tmp_path):
    target = tmp_path / "file"
    target.write_text("")
    result = run(runner, "sweep", rotors / "bones.yaml", "--out", target)
    assert_one_line_error(result, "not a directory")


def test_error_while_plotting_leaves_no_file(runner, rotors, tmp_path, monkeypatch):
    from asymrotor_cli.errors import AsymrotorError
    from asymrotor_cli.outputs import plots

    def broken(*args, **kwargs):
        raise AsymrotorError("plotting failed on purpose")

    monkeypatch.setattr(plots, "real_part_png", broken)
    result = run(runner, "sweep", rotors / "bones.yaml", "--out", tmp_path / "out")
    assert_one_line_error(result, "plotting failed on purpose")
    assert not (tmp_path / "out").exists()


def test_interrupt_leaves_no_file(runner, rotors, tmp_path, monkeypatch):
    from asymrotor_cli.outputs import plots

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(plots, "real_part_png", interrupted)
    result = run(runner, "sweep", rotors / "bones.yaml", "--out", tmp_path / "out")
    assert result.exit_code == 130
    assert "interrupted" in result.stderr
    assert not (tmp_path / "out").exists()


def _pretend_incomplete(monkeypatch) -> None:
    pretend_incomplete(monkeypatch, "found 2 zeros but the argument principle counts 3")


def test_incomplete_root_search_warns_and_exits_1_unless_accepted(runner, rotors, tmp_path, monkeypatch):
    _pretend_incomplete(monkeypatch)
    result = run(runner, "threshold", rotors / "bones_damped.yaml", "--out", tmp_path, "--count", 5)
    assert result.exit_code == 1
    assert "could not be certified complete" in result.stderr
    assert "stability UNKNOWN" in result.stdout
    assert "stable from" not in result.stdout
    _, rows = read_table(tmp_path / "threshold.csv")
    assert rows[0]["stable"] == "" and rows[0]["complete"] == "false"
    accepted = run(runner, "threshold", rotors / "bones_damped.yaml", "--out", tmp_path, "--count", 5,
                   "--accept-incomplete", "--json")
    assert accepted.exit_code == 0
    assert json.loads(accepted.stdout)[0]["stable"] is None
    swept = run(runner, "sweep", rotors / "bones_damped.yaml", "--out", tmp_path, "--count", 3, "--no-plot")
    assert swept.exit_code == 1 and "stability UNKNOWN" in swept.stdout


def test_certified_instability_is_an_answer_when_a_search_elsewhere_is_not(runner, rotors, tmp_path, monkeypatch):
    """Issue 19: an unstable root found is certain; the threshold too when every search below it is certified.

    bones.yaml is unstable between its two critical speeds W1 and W2 (closed
    form); the searches at two grid speeds above W2 pretend to be
    uncertified: UNSTABLE with the threshold at W1, exit 0, and the
    uncertified speeds named.  An uncertified search below W1 leaves the
    threshold open (a lower one may be missed): exit 1.
    """
    def at_grid_speeds(*rpm: float):
        return lambda speed: any(abs(speed * RPM - r) < 1e-9 * r for r in rpm)

    # bones.yaml's grid: 8000 to 10000 rpm in steps of 100 rpm
    pretend_incomplete(monkeypatch, "found 2 zeros but the argument principle counts 3",
                       where=at_grid_speeds(9800.0, 9900.0))
    result = run(runner, "threshold", rotors / "bones.yaml", "--out", tmp_path, "--json")
    assert result.exit_code == 0, result.stderr
    (record,) = json.loads(result.stdout)
    assert record["stable"] is False and record["complete"] is False
    assert record["threshold_speed_rpm"] == pytest.approx(W1 * RPM, abs=1.0)
    assert "UNSTABLE and the threshold" in result.stderr and "argument principle counts 3" in result.stderr
    swept = run(runner, "sweep", rotors / "bones.yaml", "--out", tmp_path, "--no-plot")
    assert swept.exit_code == 0 and "UNSTABLE" in swept.stdout

    monkeypatch.undo()
    pretend_incomplete(monkeypatch, "found 2 zeros but the argument principle counts 3",
                       where=at_grid_speeds(8100.0))
    below = run(runner, "threshold", rotors / "bones.yaml", "--out", tmp_path)
    assert below.exit_code == 1
    assert "UNSTABLE, threshold" in below.stdout and "not certified" in below.stdout
    assert "UNSTABLE is certain, but the threshold" in below.stderr


# --------------------------------------------------------------------------
# threshold
# --------------------------------------------------------------------------


def test_threshold_table_json_and_closed_form(runner, rotors, tmp_path):
    result = run(runner, "threshold", rotors / "bones.yaml", rotors / "bones_damped.yaml", "--json", "--out", tmp_path)
    assert result.exit_code == 0, result.stderr
    records = json.loads(result.stdout)
    assert [Path(r["file"]).name for r in records] == ["bones.yaml", "bones_damped.yaml"]
    for record in records:
        for key in ("file", "stable", "threshold_speed_rpm", "unstable_ranges_rpm", "peak_real_per_s", "peak_speed_rpm"):
            assert key in record
    undamped, damped = records
    assert undamped["stable"] is False
    assert undamped["threshold_speed_rpm"] == pytest.approx(W1 * RPM, abs=1.0)
    [[start, end]] = undamped["unstable_ranges_rpm"]
    assert start == pytest.approx(W1 * RPM, abs=1.0) and end == pytest.approx(W2 * RPM, abs=1.0)
    assert damped["stable"] is True and damped["threshold_speed_rpm"] is None
    assert damped["peak_real_per_s"] < 0
    _, rows = read_table(tmp_path / "threshold.csv")
    assert [Path(r["file"]).name for r in rows] == ["bones.yaml", "bones_damped.yaml"]
    assert float(rows[0]["threshold_speed_rpm"]) == pytest.approx(W1 * RPM, abs=1.0)
    assert float(rows[0]["reference_predicted_threshold_rpm"]) == pytest.approx(8383.0)
    assert float(rows[0]["reference_observed_threshold_rpm"]) == pytest.approx(8300.0)
    assert rows[1]["reference_predicted_threshold_rpm"] == ""


def test_threshold_summary_text(runner, rotors, tmp_path):
    result = run(runner, "threshold", rotors / "bones.yaml", "--out", tmp_path)
    assert result.exit_code == 0
    assert "UNSTABLE, threshold" in result.stdout
    assert "reference (test): predicted 8383 rpm, observed 8300 rpm" in result.stdout


def test_threshold_expect_passes_then_fails_when_moved(runner, rotors, tmp_path):
    first = run(runner, "threshold", rotors / "bones.yaml", "--out", tmp_path / "base")
    assert first.exit_code == 0
    stored = tmp_path / "base" / "threshold.csv"
    same = run(runner, "threshold", rotors / "bones.yaml", "--out", tmp_path / "again", "--expect", stored)
    assert same.exit_code == 0, same.stderr
    assert "check bones.yaml" in same.stdout
    header, rows = read_table(stored)
    moved = float(rows[0]["threshold_speed_rpm"]) + 10.0
    shifted = tmp_path / "shifted.json"
    shifted.write_text(json.dumps([{"file": rows[0]["file"], "threshold_speed_rpm": moved}]))
    failed = run(runner, "threshold", rotors / "bones.yaml", "--out", tmp_path / "x", "--expect", shifted,
                 "--tolerance-rpm", 1)
    assert failed.exit_code == 1
    assert "FAILED" in failed.stderr and "moved -10" in failed.stderr
    loose = run(runner, "threshold", rotors / "bones.yaml", "--out", tmp_path / "y", "--expect", shifted,
                "--tolerance-rpm", 20)
    assert loose.exit_code == 0


def test_threshold_expect_missing_entry_fails(runner, rotors, tmp_path):
    other = tmp_path / "other.json"
    other.write_text(json.dumps([{"file": "unrelated.yaml", "threshold_speed_rpm": 1000.0}]))
    result = run(runner, "threshold", rotors / "bones.yaml", "--out", tmp_path, "--expect", other)
    assert result.exit_code == 1
    assert "no entry for" in result.stderr


def test_threshold_is_byte_identical_across_runs(runner, rotors, tmp_path):
    for name in ("a", "b"):
        assert run(runner, "threshold", rotors / "bones.yaml", rotors / "flats.yaml", "--out", tmp_path / name).exit_code == 0
    assert (tmp_path / "a" / "threshold.csv").read_bytes() == (tmp_path / "b" / "threshold.csv").read_bytes()


def test_threshold_damping_of_appendix_a(runner, rotors, tmp_path):
    result = run(runner, "threshold", rotors / "bones.yaml", "--param", "supports.damper.damping",
                 "--from", "1 lbf*s/in", "--to", "2.2 lbf*s/in", "--param-count", 5, "--json", "--out", tmp_path)
    assert result.exit_code == 0, result.stderr
    record = json.loads(result.stdout)
    assert {"param", "threshold_value", "unit", "threshold_value_si"} <= set(record)
    assert record["param"] == "supports.damper.damping"
    assert record["unit"] == "lbf*s/in"
    assert record["threshold_value"] == pytest.approx(1.633, rel=5e-3)  # paper: 1.63
    assert record["threshold_value_si"] == pytest.approx(record["threshold_value"] * LBF_PER_IN, rel=1e-9)
    stem = "bones-param-supports.damper.damping"
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"{stem}.csv", f"{stem}.png", "rotors"]
    _, rows = read_table(tmp_path / f"{stem}.csv")
    assert len(rows) == 5 and float(rows[0]["value"]) == pytest.approx(1.0)
    assert float(rows[0]["peak_real_per_s"]) > 0 > float(rows[-1]["peak_real_per_s"])


@pytest.mark.parametrize(
    "args, fragments",
    [
        (["--param", "supports.nothere.damping", "--from", "1", "--to", "2"], ["nothere"]),
        (["--param", "stations.mass.name", "--from", "1", "--to", "2"], ["not a number"]),
        (["--param", "supports.damper.damping", "--from", "1 furlong", "--to", "2"], ["--from"]),
        (["--param", "supports.damper.damping", "--from", "1 m", "--to", "2 m"], ["--from"]),
        (["--param", "supports.damper.damping", "--from", "1"], ["--param needs both --from and --to"]),
        # a dimensional parameter needs units: --from 1 could be N s/m or lbf s/in (175 times more)
        (["--param", "supports.damper.damping", "--from", "1", "--to", "2"],
         ["--from '1'", 'a bare number: give the unit, e.g. "1 lbf s/in" or "1 N s/m"']),
        (["--param", "supports.damper.damping", "--from", "1 lbf*s/in", "--to", "2"], ["--to '2'", "a bare number"]),
        (["--param", "supports.damper.damping", "--from", "1 lbf-s/in", "--to", "2 lbf*s/in"],
         ['--from', 'write "1 lbf*s/in"']),
        (["--from", "1", "--to", "2"], ["need --param"]),
        (["--tolerance-rpm", "-1"], ["--tolerance-rpm"]),
    ],
)
def test_threshold_bad_options(runner, rotors, tmp_path, args, fragments):
    result = run(runner, "threshold", rotors / "bones.yaml", "--out", tmp_path / "out", *args)
    assert_one_line_error(result, *fragments)
    assert not (tmp_path / "out").exists()


# --------------------------------------------------------------------------
# diameter-scan
# --------------------------------------------------------------------------


def test_diameter_scan_files_and_stabilising_diameter(runner, rotors, tmp_path):
    result = run(runner, "diameter-scan", rotors / "flats.yaml", "--from", "4.6 cm", "--to", "5.4 cm",
                 "--count", 5, "--out", tmp_path / "out")
    assert result.exit_code == 0, result.stderr
    out = tmp_path / "out"
    assert sorted(p.name for p in out.iterdir()) == [
        "flats-diameter-peak.png", "flats-diameter-real-part.png", "flats-diameter-scan.csv"]
    for png in ("flats-diameter-peak.png", "flats-diameter-real-part.png"):
        assert (out / png).read_bytes().startswith(b"\x89PNG") and (out / png).stat().st_size > 10_000
    header, rows = read_table(out / "flats-diameter-scan.csv")
    assert list(rows[0])[:5] == ["major_diameter_m", "peak_real_per_s", "peak_speed_rpm",
                                 "unstable_from_rpm", "unstable_to_rpm"]
    assert [float(r["major_diameter_m"]) for r in rows] == pytest.approx([0.046, 0.048, 0.050, 0.052, 0.054])
    assert rows[0]["unstable_from_rpm"] == "" and float(rows[-1]["unstable_from_rpm"]) > 0
    # closed form for this rotor (see test_analyses): 4.928 cm
    assert "stabilising diameter (peak real part = 0): 4.928" in result.stdout
    assert any(line.startswith("# stabilising diameter") and "0.04928" in line for line in header)


def test_diameter_scan_json_and_section_choice(runner, rotors, tmp_path):
    result = run(runner, "diameter-scan", rotors / "flats.yaml", "--from", "5 cm", "--to", "52 mm",
                 "--count", 2, "--section", "flat_left", "--json", "--no-plot", "--out", tmp_path)
    assert result.exit_code == 0, result.stderr
    record = json.loads(result.stdout)
    assert record["sections"] == ["flat_left"]
    assert [p["major_diameter_m"] for p in record["points"]] == pytest.approx([0.05, 0.052])


@pytest.mark.parametrize(
    "args, fragments",
    [
        (["--from", "5 s", "--to", "6 cm"], ["--from", "length"]),
        (["--from", "4 cm", "--to", "6 cm"], ["below the distance across the flats"]),
        (["--from", "5 cm", "--to", "6 cm", "--section", "nothere"], ["nothere", "flat_left"]),
        (["--from", "5 cm", "--to", "5 cm"], ["same diameter"]),
        (["--from", "-5 cm", "--to", "6 cm"], ["positive"]),
        (["--from", "5 cm", "--to", "6 cm", "--count", "0"], ["--count"]),
        (["--to", "6 cm"], ["--from"]),
        (["--from", "5 cm", "--to", "6 cm", "--jobs", "0"], ["--jobs must be at least 1"]),
    ],
)
def test_diameter_scan_bad_options(runner, rotors, tmp_path, args, fragments):
    result = run(runner, "diameter-scan", rotors / "flats.yaml", "--out", tmp_path / "out", *args)
    assert_one_line_error(result, *fragments)
    assert not (tmp_path / "out").exists()


def test_diameter_scan_needs_flats(runner, rotors, tmp_path):
    result = run(runner, "diameter-scan", rotors / "bones.yaml", "--from", "5 cm", "--to", "6 cm", "--out", tmp_path / "o")
    assert_one_line_error(result, "no section with flats")


# --------------------------------------------------------------------------
# the bundled rotors
# --------------------------------------------------------------------------

BUNDLED = Path(__file__).resolve().parents[1] / "rotors"


def test_bundled_appendix_a_threshold_damping(runner, tmp_path):
    """README command: the paper's Fig. 10 value, 1.63 lbf s/in (closed form 1.633, within 0.5 %)."""
    result = run(runner, "threshold", BUNDLED / "bones_hannam.yaml", "--param", "supports.dashpot.damping",
                 "--from", "0.5 lbf*s/in", "--to", "3 lbf*s/in", "--json", "--out", tmp_path)
    assert result.exit_code == 0, result.stderr
    record = json.loads(result.stdout)
    assert record["unit"] == "lbf*s/in"
    assert record["threshold_value"] == pytest.approx(1.633, rel=5e-3)
    assert (tmp_path / "bones_hannam-param-supports.dashpot.damping.png").stat().st_size > 10_000


def test_bundled_bones_hannam_undamped_band(runner, tmp_path):
    """With the dashpot at zero the band is exactly sqrt(K1*/M) to sqrt(K2*/M): 8383 to 9589 rpm."""
    text = (BUNDLED / "bones_hannam.yaml").read_text()
    undamped = tmp_path / "undamped.yaml"
    undamped.write_text(text.replace('damping: "2.0 lbf*s/in"', 'damping: "0 lbf*s/in"'))
    assert undamped.read_text() != text
    result = run(runner, "threshold", undamped, "--json", "--out", tmp_path)
    assert result.exit_code == 0, result.stderr
    [record] = json.loads(result.stdout)
    [[start, end]] = record["unstable_ranges_rpm"]
    assert start == pytest.approx(877.9 * RPM, abs=1.0)
    assert end == pytest.approx(math.sqrt(13.06e3 / 0.0129530) * RPM, abs=1.0)


def test_bundled_config3_sweep_and_threshold(runner, tmp_path):
    sweep = run(runner, "sweep", BUNDLED / "config3.yaml", "--count", 21, "--out", tmp_path)
    assert sweep.exit_code == 0, sweep.stderr
    _, rows = read_table(tmp_path / "config3-sweep.csv")
    assert len({r["speed_rpm"] for r in rows}) == 21
    assert all(r["complete"] == "true" for r in rows)
    threshold = run(runner, "threshold", BUNDLED / "config3.yaml", "--count", 41, "--out", tmp_path, "--json")
    assert threshold.exit_code == 0, threshold.stderr
    [record] = json.loads(threshold.stdout)
    assert record["stable"] is False
    assert record["reference"]["predicted_threshold_rpm"] == pytest.approx(8800.0)
    _, rows = read_table(tmp_path / "threshold.csv")
    assert float(rows[0]["threshold_speed_rpm"]) == pytest.approx(record["threshold_speed_rpm"], rel=1e-11)


def test_default_speed_range_without_analysis_section(runner, tmp_path):
    """No speed range in the file: 0 to 1.5 x the second natural frequency at standstill, 101 speeds."""
    rotor = tmp_path / "plain.yaml"
    rotor.write_text(bones_yaml().split("analysis:")[0])
    result = run(runner, "sweep", rotor, "--no-plot", "--out", tmp_path)
    assert result.exit_code == 0, result.stderr
    header, rows = read_table(tmp_path / "plain-sweep.csv")
    top = max(float(r["speed_rpm"]) for r in rows)
    assert top == pytest.approx(1.5 * W2 * RPM, rel=1e-6)
    assert len({r["speed_rpm"] for r in rows}) == 101
    eig = run(runner, "eig", rotor, "--speed-rpm", 0, "--json")
    assert eig.exit_code == 0, eig.stderr
    frequencies = sorted(r["imag_rotating_rad_per_s"] for r in json.loads(eig.stdout)["roots"])
    assert frequencies == pytest.approx([W1, W2], rel=1e-6)


def test_threshold_refuses_the_same_file_twice(runner, rotors, tmp_path):
    result = run(runner, "threshold", rotors / "bones.yaml", rotors / ".." / "rotors" / "bones.yaml",
                 "--out", tmp_path / "out")
    assert_one_line_error(result, "given more than once")
    assert not (tmp_path / "out").exists()

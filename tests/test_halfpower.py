"""Half-power damping (the paper's eq. 26, corrected: docs/theory.md, "The paper") and ``asymrotor halfpower``.

Checks and tolerances
---------------------
* The paper's own numbers (Smalley, Tessarzik and Badgley, Fig. 8 curve C):
  delta = 0.013, zeta = 0.002, lambda = -1.65 1/s, so f_n = 1.65 / 0.013 =
  126.9 Hz.  A curve whose half-power points lie exactly at f_n (1 -/+ zeta)
  must give these to round-off; the paper's rounded values to their last
  digit.
* The single-degree-of-freedom unbalance curve
  ``|r| = a Omega^2 / |k - m Omega^2 + i c Omega|``: the half-power estimate
  of zeta is exact to O(zeta^2) (measured: 4e-4 relative at zeta = 0.01 on a
  fine grid); checked to 2e-3 against the damping ratio of the root found by
  the dense eigen-solver for the same model.
* The bundled test rotor (``rotors/config3.yaml`` with round shafts, 4.48 cm
  in the flat sections, so that it is stable through its first critical
  speed): the half-power damping of the computed 1x response at the centre
  matches the damping ratio of the synchronous root at the critical speed to
  3 % (measured 1.6 %; the root's frequency changes with speed and the other
  modes add a background, which the single-mode estimate ignores).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from asymrotor_cli.analyses import response, root_evaluation
from asymrotor_cli.analyses.halfpower import CurveError, HalfPowerResult, half_power
from asymrotor_cli.cli import app
from asymrotor_cli.model.rotor import (
    RotorModel,
    Station,
    Support,
    SupportCoefficients,
    Unbalance,
)
from asymrotor_cli.rotorfile.assembly import model_from_data
from asymrotor_cli.rotorfile.document import read_rotor_document
from asymrotor_cli.rotorfile.parameters import set_parameter

ROTORS = Path(__file__).resolve().parent.parent / "rotors"
PAPER_DELTA, PAPER_ZETA, PAPER_LAMBDA = 0.013, 0.002, -1.65
PAPER_FN = -PAPER_LAMBDA / PAPER_DELTA  # 126.9 Hz


def unbalance_curve(fn: float, zeta: float, frequencies: np.ndarray) -> np.ndarray:
    wn, w = 2 * math.pi * fn, 2 * math.pi * frequencies
    return w**2 / np.abs(wn**2 - w**2 + 2j * zeta * wn * w)


# --------------------------------------------------------------------------
# the formulas on the paper's numbers
# --------------------------------------------------------------------------


def test_result_formulas_on_the_papers_numbers():
    zeta = PAPER_DELTA / (2 * math.pi)
    result = HalfPowerResult(PAPER_FN, 1.0, (PAPER_FN * (1 - zeta), PAPER_FN * (1 + zeta)))
    assert result.damping_ratio == pytest.approx(zeta, rel=1e-12)
    assert result.log_decrement == pytest.approx(PAPER_DELTA, rel=1e-12)
    assert result.real_part_per_s == pytest.approx(PAPER_LAMBDA, rel=1e-12)
    # the paper's rounded values
    assert round(result.damping_ratio, 3) == PAPER_ZETA
    assert round(result.real_part_per_s, 2) == PAPER_LAMBDA
    assert round(result.resonance_hz) == 127


def test_piecewise_linear_curve_gives_its_half_power_points_exactly():
    zeta = PAPER_DELTA / (2 * math.pi)
    lower, upper = PAPER_FN * (1 - zeta), PAPER_FN * (1 + zeta)
    f = np.array([120.0, lower - 0.5, lower, PAPER_FN, upper, upper + 0.5, 134.0])
    a = np.array([0.1, 0.3, 1 / math.sqrt(2), 1.0, 1 / math.sqrt(2), 0.3, 0.1])
    result = half_power(f, a)
    assert result.half_power_hz == pytest.approx((lower, upper), rel=1e-13)
    assert result.resonance_hz == PAPER_FN
    assert result.log_decrement == pytest.approx(PAPER_DELTA, rel=1e-12)
    assert result.real_part_per_s == pytest.approx(PAPER_LAMBDA, rel=1e-12)


@pytest.mark.parametrize("zeta", [PAPER_DELTA / (2 * math.pi), 0.01, 0.05])
def test_lightly_damped_unbalance_curve(zeta):
    f = np.linspace(PAPER_FN * (1 - 20 * zeta), PAPER_FN * (1 + 20 * zeta), 2001)
    result = half_power(f, unbalance_curve(PAPER_FN, zeta, f))
    assert result.damping_ratio == pytest.approx(zeta, rel=5 * zeta + 1e-3)
    assert result.resonance_hz == pytest.approx(PAPER_FN, rel=2 * zeta**2 + 1e-5)
    assert result.real_part_per_s == pytest.approx(-zeta * 2 * math.pi * PAPER_FN, rel=5 * zeta + 1e-3)


def test_coast_down_gives_the_same_result():
    f = np.linspace(120.0, 134.0, 701)
    a = unbalance_curve(PAPER_FN, 0.004, f)
    assert half_power(f[::-1], a[::-1]) == half_power(f, a)


# --------------------------------------------------------------------------
# computed curves with known damping
# --------------------------------------------------------------------------


def single_plane_oscillator(mass: float, stiffness: float, zeta: float) -> RotorModel:
    damping = 2 * zeta * math.sqrt(stiffness * mass)
    coefficients = SupportCoefficients(stiffness=stiffness, damping=damping)
    return RotorModel((Station("disk", 0.0, mass, 0.0, 0.0),), (),
                      (Support("spring", 0, (), (coefficients,)),))


def test_single_plane_oscillator_against_its_eigenvalue():
    model = single_plane_oscillator(10.0, 1e6, 0.01)
    (root,) = root_evaluation.eig_roots(model, 300.0, method="dense").roots[:1]
    critical = math.sqrt(1e6 / 10.0)
    speeds = np.linspace(0.8, 1.2, 801) * critical
    amplitude = [abs(response.response_at(model, s, [Unbalance(0, 1e-5)], 0.0).synchronous[0]) for s in speeds]
    result = half_power(speeds / (2 * math.pi), amplitude)
    # the fixed-frame root does not depend on speed for an isotropic point mass
    assert root.damping_ratio == pytest.approx(0.01, rel=1e-9)
    assert result.damping_ratio == pytest.approx(root.damping_ratio, rel=2e-3)
    assert result.resonance_hz == pytest.approx(root.whirl_frequency_hz, rel=1e-3)
    assert result.real_part_per_s == pytest.approx(root.real_per_s, rel=2e-3)


def round_test_rotor() -> RotorModel:
    data = read_rotor_document(ROTORS / "config3.yaml").data
    for section in ("flat_left", "flat_right"):
        data = set_parameter(data, f"sections.{section}.shape.major_diameter", "4.48 cm")
    return model_from_data(data, "round.yaml")


@pytest.mark.long
def test_bundled_rotor_near_its_critical_against_the_root():
    from scipy.optimize import brentq

    model = round_test_rotor()
    center = [s.name for s in model.stations].index("center")

    def first_forward(speed: float):
        roots = root_evaluation.eig_roots(model, speed, method="dense").roots
        return min((r for r in roots if r.whirl == "forward"), key=lambda r: r.whirl_frequency_hz)

    critical = brentq(lambda s: first_forward(s).whirl_frequency - s, 500.0, 1000.0, xtol=1e-6)
    root = first_forward(critical)
    assert root.value.imag == pytest.approx(0.0, abs=1e-6)  # synchronous: real in the rotor frame
    assert 0.001 < root.damping_ratio < 0.03  # lightly damped, so half-power applies
    speeds = np.linspace(0.95, 1.05, 201) * critical
    amplitude = [abs(response.response_at(model, s, [Unbalance(center, 5e-5)], 0.0).synchronous[center])
                 for s in speeds]
    result = half_power(speeds / (2 * math.pi), amplitude)
    assert result.resonance_hz == pytest.approx(critical / (2 * math.pi), rel=1e-3)
    assert result.damping_ratio == pytest.approx(root.damping_ratio, rel=0.03)
    assert result.real_part_per_s == pytest.approx(root.real_per_s, rel=0.03)


# --------------------------------------------------------------------------
# errors
# --------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("f", "a", "message"),
    [
        ([1.0, 2.0], [1.0, 2.0], "at least 3 points"),
        ([1.0, 2.0, 3.0, 4.0], [1.0, np.nan, np.nan, 2.0], "at least 3 points"),
        ([1.0, 2.0, 3.0], [1.0, 2.0, 3.0], "at its last point"),
        ([1.0, 2.0, 3.0], [3.0, 2.0, 1.0], "at its first point"),
        ([1.0, 2.0, 3.0], [0.0, 0.0, 0.0], "every amplitude is zero"),
        ([1.0, 2.0, 3.0, 4.0], [0.9, 1.0, 0.5, 0.2], "below the peak (2 Hz) lies outside the curve"),
        ([1.0, 2.0, 3.0, 4.0], [0.1, 1.0, 0.9, 0.8], "above the peak (2 Hz) lies outside the curve"),
        ([1.0, 2.0, 3.0, 4.0, 5.0], [0.1, 1.0, 0.9, np.nan, 0.1], "no value at 4 Hz"),
        ([1.0, 3.0, 2.0, 4.0], [0.1, 1.0, 0.5, 0.1], "strictly increasing or strictly decreasing"),
        ([1.0, 2.0, 2.0, 4.0], [0.1, 1.0, 0.5, 0.1], "strictly increasing or strictly decreasing"),
        ([1.0, 2.0, 3.0], [0.1, -1.0, 0.1], "must not be negative"),
        ([1.0, 2.0, 3.0], [0.1, np.inf, 0.1], "infinite"),
        ([1.0, np.nan, 3.0], [0.1, 1.0, 0.1], "finite frequency"),
    ],
)
def test_curves_without_a_half_power_bandwidth_are_refused(f, a, message):
    with pytest.raises(CurveError, match=message.replace("(", r"\(").replace(")", r"\)").replace("[", r"\[")):
        half_power(f, a)


# --------------------------------------------------------------------------
# command line
# --------------------------------------------------------------------------


@pytest.fixture()
def runner() -> CliRunner:
    return CliRunner()


def write_curve(path: Path, header: str, rows, comment: str = "") -> Path:
    lines = ([comment] if comment else []) + [header] + [",".join(str(v) for v in row) for row in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


def paper_curve(tmp_path: Path, column: str = "speed_rpm", scale: float = 60.0) -> Path:
    f = np.linspace(120.0, 134.0, 1401)
    a = unbalance_curve(PAPER_FN, PAPER_DELTA / (2 * math.pi), f)
    rows = [(float(x * scale), 0.0, float(y * 1e-5)) for x, y in zip(f, a)]
    return write_curve(tmp_path / "curve.csv", f"{column},phase_zero,amplitude_m", rows, "# measured run-up")


def test_halfpower_json_on_the_papers_curve(runner, tmp_path):
    curve = paper_curve(tmp_path)
    result = runner.invoke(app, ["halfpower", str(curve), "--column", "amplitude_m", "--json"])
    assert result.exit_code == 0, result.stderr
    record = json.loads(result.stdout)
    assert list(record) == ["resonance_hz", "damping_ratio", "log_decrement", "real_part_per_s", "half_power_hz"]
    assert record["log_decrement"] == pytest.approx(PAPER_DELTA, rel=0.01)
    assert round(record["damping_ratio"], 3) == PAPER_ZETA
    assert record["real_part_per_s"] == pytest.approx(PAPER_LAMBDA, rel=0.01)
    assert record["resonance_hz"] == pytest.approx(PAPER_FN, rel=1e-4)
    lower, upper = record["half_power_hz"]
    assert lower < record["resonance_hz"] < upper


def test_halfpower_text_with_frequency_column_and_default_column(runner, tmp_path):
    f = np.linspace(120.0, 134.0, 1401)
    a = unbalance_curve(PAPER_FN, 0.002, f)
    curve = write_curve(tmp_path / "hz.csv", "frequency_hz,amplitude_um", zip(f, a))
    result = runner.invoke(app, ["halfpower", str(curve)])
    assert result.exit_code == 0, result.stderr
    assert "amplitude_um against frequency_hz, 1401 points" in result.stdout
    assert "damping ratio 0.002" in result.stdout and "log decrement 0.01257" in result.stdout


def test_halfpower_order_two_for_a_2x_curve(runner, tmp_path):
    f = np.linspace(120.0, 134.0, 1401)
    a = unbalance_curve(PAPER_FN, 0.002, f)
    rpm = f * 60.0 / 2.0  # a 2x response: the response frequency is twice the speed
    curve = write_curve(tmp_path / "2x.csv", "speed_rpm,amplitude_m", zip(rpm, a))
    once = json.loads(runner.invoke(app, ["halfpower", str(curve), "--json"]).stdout)
    twice = json.loads(runner.invoke(app, ["halfpower", str(curve), "--json", "--order", "2"]).stdout)
    assert twice["resonance_hz"] == pytest.approx(PAPER_FN, rel=1e-4)
    assert twice["damping_ratio"] == pytest.approx(once["damping_ratio"], rel=1e-12)
    assert twice["real_part_per_s"] == pytest.approx(2 * once["real_part_per_s"], rel=1e-12)


def test_halfpower_reads_the_response_table_of_the_single_plane_oscillator(runner, tmp_path):
    rotor = tmp_path / "sdof.yaml"
    rotor.write_text(
        "stations: [{name: disk, z: 0 m, mass: 10 kg}]\n"
        "supports: [{name: spring, station: disk, stiffness: 1e6 N/m, damping: 63.2455532 N*s/m}]\n"
        "unbalances: [{station: disk, amount: 10 g mm}]\n"
    )
    out = tmp_path / "out"
    made = runner.invoke(app, ["response", str(rotor), "--out", str(out), "--from-rpm", "2700", "--to-rpm",
                               "3300", "--count", "241", "--method", "dense", "--no-plot", "--quiet"])
    assert made.exit_code == 0, made.stderr
    result = runner.invoke(app, ["halfpower", str(out / "sdof-response.csv"), "--json"])
    assert result.exit_code == 0, result.stderr
    record = json.loads(result.stdout)
    assert record["damping_ratio"] == pytest.approx(0.01, rel=0.01)
    assert record["resonance_hz"] == pytest.approx(math.sqrt(1e5) / (2 * math.pi), rel=1e-3)


@pytest.mark.parametrize(
    ("content", "args", "fragment"),
    [
        ("speed_rpm,a\n1,1\n2,2\n", [], "at least 3 points"),
        ("rpm,a\n1,1\n2,2\n3,1\n", [], "no speed_rpm or frequency_hz column"),
        ("speed_rpm\n1\n2\n3\n", [], "no amplitude column"),
        ("speed_rpm,a\n1,1\n2,2\n3,1\n", ["--column", "b"], "no column 'b'"),
        ("speed_rpm,a\n1,1\n2,2\n3,1\n", ["--column", "speed_rpm"], "is the speed column"),
        ("speed_rpm,a\n1,1\n2,x\n3,1\n", [], "curve.csv:3: column a: 'x' is not a number"),
        ("speed_rpm,a\n1,1\n,2\n3,1\n", [], "curve.csv:3: no value in column speed_rpm"),
        ("speed_rpm,a\n1,1\n2,2\n3,3\n", [], "no resonance peak inside the curve"),
        ("speed_rpm,a\n60,0.9\n120,1\n180,0.1\n", [], "half-power point below the peak (2 Hz) lies outside"),
        ("# only a comment\n", [], "no header line"),
        ("speed_rpm,a\n1,1\n2,2\n3,1\n", ["--order", "0"], "--order must be a positive integer"),
    ],
)
def test_halfpower_errors_exit_2_with_one_line(runner, tmp_path, content, args, fragment):
    curve = tmp_path / "curve.csv"
    curve.write_text(content)
    result = runner.invoke(app, ["halfpower", str(curve), *args])
    assert result.exit_code == 2, (result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("asymrotor: error:")
    assert fragment in lines[0], lines[0]
    assert result.stdout == ""


def test_halfpower_unreadable_files(runner, tmp_path):
    missing = runner.invoke(app, ["halfpower", str(tmp_path / "none.csv")])
    assert missing.exit_code == 2 and "cannot read the file" in missing.stderr
    binary = tmp_path / "binary.csv"
    binary.write_bytes(b"\xff\xfe\x00speed")
    assert "not a UTF-8 text file" in runner.invoke(app, ["halfpower", str(binary)]).stderr
    assert "is a directory" in runner.invoke(app, ["halfpower", str(tmp_path)]).stderr

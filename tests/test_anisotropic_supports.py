"""Anisotropic supports in the model: the fixed-frame 2x2 form and its split.

References: the split is the identity ``K q = k+ q + k- conj(q)`` for
``q = x + i y`` (any real 2x2 matrix), so the fixed-frame matrices must come
back from the stored parts to rounding; an isotropic support must mean exactly
what it meant before (k_xx = k_yy = stiffness, k_xy = -k_yx = cross_stiffness,
issue 14).  The time-invariant rotating-frame solvers must refuse a model
with an anisotropic support rather than silently drop its anisotropic part.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from builders import jeffcott
from periodic_references import JEFFCOTT_FILE

from asymrotor_cli.errors import ModelError
from asymrotor_cli.model.rotor import RotorModel, Support, SupportCoefficients
from asymrotor_cli.outputs.json_records import model_record
from asymrotor_cli.solvers.dense_assembly import station_matrices, system_matrices
from asymrotor_cli.solvers.dense_eigenproblem import dense_roots
from asymrotor_cli.solvers.transfer import transfer_system


@pytest.mark.parametrize("seed", range(20))
def test_the_fixed_frame_matrices_come_back_from_their_parts(seed: int) -> None:
    rng = np.random.default_rng(seed)
    stiffness, damping = rng.normal(size=(2, 2)) * 1e7, rng.normal(size=(2, 2)) * 1e3
    coefficients = SupportCoefficients.from_matrices(stiffness, damping)
    np.testing.assert_allclose(coefficients.stiffness_matrix, stiffness, rtol=0, atol=1e-15 * 1e7 * 4)
    np.testing.assert_allclose(coefficients.damping_matrix, damping, rtol=0, atol=1e-15 * 1e3 * 4)


def test_an_isotropic_support_means_what_it_meant() -> None:
    coefficients = SupportCoefficients(stiffness=3e7, cross_stiffness=-4e6, damping=2e3, cross_damping=50.0)
    assert coefficients.stiffness_matrix.tolist() == [[3e7, -4e6], [4e6, 3e7]]
    assert coefficients.damping_matrix.tolist() == [[2e3, 50.0], [-50.0, 2e3]]
    assert coefficients.anisotropy_array().tolist() == [0.0, 0.0, 0.0, 0.0]


def test_anisotropic_parts_need_an_anisotropic_support() -> None:
    anisotropic = SupportCoefficients.from_matrices([[2e7, 0.0], [0.0, 1e7]], np.zeros((2, 2)))
    with pytest.raises(ModelError, match="not marked anisotropic"):
        Support("brg", 0, (), (anisotropic,))


def test_speed_tables_interpolate_the_anisotropic_parts_too() -> None:
    low = SupportCoefficients.from_matrices([[2e7, 1e6], [-3e6, 1e7]], [[1e3, 0.0], [0.0, 3e3]])
    high = SupportCoefficients.from_matrices([[4e7, 3e6], [-1e6, 2e7]], [[3e3, 2e2], [2e2, 5e3]])
    support = Support("brg", 0, (100.0, 300.0), (low, high), anisotropic=True)
    middle = support.coefficients_at(200.0)
    np.testing.assert_allclose(middle.stiffness_matrix, [[3e7, 2e6], [-2e6, 1.5e7]], rtol=1e-14)
    np.testing.assert_allclose(middle.damping_matrix, [[2e3, 1e2], [1e2, 4e3]], rtol=1e-14)


def _anisotropic_jeffcott() -> RotorModel:
    model, _, _ = jeffcott()
    bearing = SupportCoefficients.from_matrices([[2e12, 0.0], [0.0, 1e12]], np.zeros((2, 2)))
    supports = (Support("b1", 0, (), (bearing,), anisotropic=True), *model.supports[1:])
    return RotorModel(model.stations, model.fields, supports)


def test_the_time_invariant_solvers_refuse_anisotropic_supports() -> None:
    model = _anisotropic_jeffcott()
    assert model.has_anisotropic_supports()
    with pytest.raises(ModelError, match="support 'b1' is anisotropic.*transfer-matrix chain"):
        transfer_system(model, 100.0)
    with pytest.raises(ModelError, match="support 'b1' is anisotropic.*dense rotating-frame"):
        system_matrices(model, 100.0)
    with pytest.raises(ModelError, match="support 'b1' is anisotropic.*dense rotating-frame"):
        dense_roots(model, 100.0)
    # the isotropic part, (k_xx + k_yy)/2 at the massless station, stays available to the periodic solvers
    _, _, stiffness = station_matrices(model, 100.0)
    assert stiffness[0, 0] == stiffness[1, 1] == 1.5e12


def test_model_json_gives_the_fixed_frame_matrices_of_every_station() -> None:
    model = _anisotropic_jeffcott()
    left, disk, right = model_record(model, 100.0)["stations"]
    assert (left["kxx_N_per_m"], left["kxy_N_per_m"], left["kyx_N_per_m"], left["kyy_N_per_m"]) == (
        2e12, 0.0, 0.0, 1e12)
    assert right["kxx_N_per_m"] == right["kyy_N_per_m"] == 1e12
    assert right["kxy_N_per_m"] == right["kyx_N_per_m"] == 0.0
    assert disk["kxx_N_per_m"] == 0.0 and math.isfinite(disk["cyy_N_s_per_m"])
    record = model_record(model, 100.0)
    assert record["transfer_chain"] == "none" and "anisotropic" in record["transfer_chain_reason"]


# --------------------------------------------------------------------------
# the rotor file's anisotropic form
# --------------------------------------------------------------------------

ROTOR = JEFFCOTT_FILE.replace("{shape}", '{{type: circle, diameter: "20 mm"}}').replace(
    "{analysis}", '{{speed_from: "1000 rpm", speed_to: "8000 rpm"}}')
ANISOTROPIC = """\
  - {name: b1, station: left, stiffness_xx: "2e7 N/m", stiffness_xy: "3e6 N/m", stiffness_yx: "-1e6 N/m",
     stiffness_yy: "1e7 N/m", damping_xx: "300 N*s/m", damping_yy: "500 N*s/m", damping_yx: "40 N*s/m"}
  - name: b2
    station: right
    table:
      - {speed: "0 rpm", stiffness_xx: "2e7 N/m", stiffness_yy: "1e7 N/m"}
      - {speed: "9000 rpm", stiffness_xx: "3e7 N/m", stiffness_yy: "1e7 N/m", stiffness_yx: "5e6 N/m"}
"""


def _rotor(tmp_path, supports: str):
    path = tmp_path / "rotor.yaml"
    path.write_text(ROTOR.format(supports=supports))
    return path


def test_the_matrix_form_gives_the_matrices_it_names(tmp_path) -> None:
    from asymrotor_cli.rotorfile.loading import load_rotor

    model = load_rotor(_rotor(tmp_path, ANISOTROPIC))
    b1, b2 = model.supports
    assert b1.anisotropic and b2.anisotropic
    np.testing.assert_allclose(b1.coefficients_at(0.0).stiffness_matrix, [[2e7, 3e6], [-1e6, 1e7]], rtol=1e-15)
    np.testing.assert_allclose(b1.coefficients_at(0.0).damping_matrix, [[300, 0], [40, 500]], rtol=1e-15,
                               atol=1e-13)
    halfway = 4500 * math.pi / 30
    np.testing.assert_allclose(b2.coefficients_at(halfway).stiffness_matrix, [[2.5e7, 0], [2.5e6, 1e7]],
                               rtol=1e-14, atol=1e-8)


def test_an_isotropic_file_stays_isotropic(tmp_path) -> None:
    from asymrotor_cli.rotorfile.loading import load_rotor

    model = load_rotor(_rotor(tmp_path, '  - {station: left, stiffness: "2e7 N/m", cross_stiffness: "1e6 N/m"}\n'))
    [support] = model.supports
    assert not support.anisotropic and not model.has_anisotropic_supports()
    assert support.coefficients_at(0.0).stiffness_matrix.tolist() == [[2e7, 1e6], [-1e6, 2e7]]


@pytest.mark.parametrize(
    ("supports", "line", "where", "expected"),
    [
        ('  - {station: left, stiffness: "2e7 N/m", stiffness_yy: "1e7 N/m"}\n', 11, "supports[0].stiffness",
         "either in the isotropic form"),
        ('  - station: left\n    table:\n      - {speed: "0 rpm", stiffness_xx: "2e7 N/m"}\n'
         '      - {speed: "9000 rpm", stiffness: "3e7 N/m"}\n', 14, "supports[0].table[1]",
         "expected the fixed-frame matrices, as in the table's first row"),
        ('  - {station: left, stiffness_xx: "2e7 N/m", table: [{speed: "0 rpm"}, {speed: "1 rpm"}]}\n', 11,
         "supports[0].stiffness_xx", "either directly or in 'table'"),
    ],
)
def test_mixed_forms_are_one_clear_error(tmp_path, supports: str, line: int, where: str, expected: str) -> None:
    from asymrotor_cli.errors import RotorFileError
    from asymrotor_cli.rotorfile.loading import load_rotor

    with pytest.raises(RotorFileError) as caught:
        load_rotor(_rotor(tmp_path, supports))
    message = str(caught.value)
    assert f"rotor.yaml:{line}: {where}:" in message and expected in message, message
    assert "\n" not in message


def test_a_matrix_coefficient_is_a_parameter(tmp_path) -> None:
    from asymrotor_cli.rotorfile.document import read_rotor_document
    from asymrotor_cli.rotorfile.parameters import get_parameter, set_parameter

    data = read_rotor_document(_rotor(tmp_path, ANISOTROPIC)).data
    assert get_parameter(data, "supports.b1.stiffness_xy") == 3e6
    changed = set_parameter(data, "supports.b1.damping_xy", "2 lbf*s/in")
    assert get_parameter(changed, "supports.b1.damping_xy") == pytest.approx(2 * 4.4482216152605 / 0.0254, rel=1e-12)


def test_the_dense_method_refuses_an_anisotropic_rotor_in_one_line_and_writes_nothing(tmp_path) -> None:
    # the dense rotating-frame eigenproblem is time-invariant: anisotropic supports
    # need Hill's method (the default transfer chain) or the Floquet reference
    import subprocess
    import sys

    rotor = _rotor(tmp_path, ANISOTROPIC)
    done = subprocess.run([sys.executable, "-m", "asymrotor_cli.cli", "sweep", str(rotor), "--count", "3",
                           "--method", "dense", "--out", str(tmp_path / "out")],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "support 'b1' is anisotropic" in done.stderr, done.stderr
    assert not (tmp_path / "out").exists()


# --------------------------------------------------------------------------
# a plain journal bearing as a support
# --------------------------------------------------------------------------

BEARING = ('{name: b1, station: left, journal_bearing: {load: "51.5 N", diameter: "30 mm", length: "12 mm", '
           'clearance: "40 um", viscosity: "0.02 Pa*s"}}')


def test_a_journal_bearing_support_gives_the_short_bearing_coefficients_at_every_speed(tmp_path) -> None:
    """Reference: model.journal_bearing.journal_bearing_state (itself checked in tests/test_journal_bearing.py)."""
    from asymrotor_cli.model.journal_bearing import journal_bearing_state
    from asymrotor_cli.rotorfile.loading import load_rotor

    model = load_rotor(_rotor(tmp_path, f"  - {BEARING}\n"))
    [support] = model.supports
    assert support.anisotropic and model.has_speed_dependent_supports()
    for rpm in (1000.0, 3000.0, 8000.0):
        speed = rpm * math.pi / 30
        state = journal_bearing_state(51.5, 0.030, 0.012, 40e-6, 0.02, speed)
        coefficients = support.coefficients_at(speed)
        np.testing.assert_allclose(coefficients.stiffness_matrix, state.stiffness, rtol=1e-14, atol=1e-14 * 1e7)
        np.testing.assert_allclose(coefficients.damping_matrix, state.damping, rtol=1e-14, atol=1e-14 * 1e4)
    record = model_record(model, 3000 * math.pi / 30)
    assert record["supports"] == [{"name": "b1", "station": 0, "speed_dependent": True, "anisotropic": True}]


@pytest.mark.parametrize(
    ("text", "analysis", "line", "where", "expected"),
    [
        (BEARING.replace("journal_bearing:", 'stiffness: "1e7 N/m", journal_bearing:'), None, 11,
         "supports[0].stiffness", "either 'journal_bearing' or coefficients"),
        (BEARING.replace('clearance: "40 um"', 'clearance: "16 mm"'), None, 11,
         "supports[0].journal_bearing.clearance", "smaller than the journal radius"),
        (BEARING.replace('viscosity: "0.02 Pa*s"', 'viscosity: "0.02 Pa"'), None, 11,
         "supports[0].journal_bearing.viscosity", "viscosity"),
        (BEARING, 'analysis: {speed_from: "0 rpm", speed_to: "8000 rpm"}', 13, "analysis.speed_from",
         "carries no load at standstill"),
    ],
)
def test_a_bad_journal_bearing_is_one_clear_error(tmp_path, text, analysis, line, where, expected) -> None:
    from asymrotor_cli.errors import RotorFileError
    from asymrotor_cli.rotorfile.loading import load_rotor

    path = _rotor(tmp_path, f"  - {text}\n")
    if analysis:
        path.write_text(path.read_text().replace('analysis: {speed_from: "1000 rpm", speed_to: "8000 rpm"}', analysis))
    with pytest.raises(RotorFileError) as caught:
        load_rotor(path)
    message = str(caught.value)
    assert f"rotor.yaml:{line}: {where}:" in message and expected in message, message


# --------------------------------------------------------------------------
# eig --method floquet
# --------------------------------------------------------------------------


def _eig_json(*arguments: str) -> dict:
    import json
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-m", "asymrotor_cli.cli", "eig", *arguments, "--json"],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


@pytest.mark.long
def test_eig_floquet_on_isotropic_supports_has_the_dense_growth_rate() -> None:
    """Reference: the dense rotating-frame eigenvalues (time-invariant: the Floquet exponents are they)."""
    floquet = _eig_json("rotors/bones_hannam.yaml", "--speed-rpm", "9000", "--method", "floquet")
    dense = _eig_json("rotors/bones_hannam.yaml", "--speed-rpm", "9000", "--method", "dense")
    largest = max(root["real_per_s"] for root in dense["roots"])
    assert floquet["method"] == "floquet" and floquet["unstable_count"] == 0
    assert floquet["max_real_per_s"] == pytest.approx(largest, rel=1e-8)
    reals = [e["real_per_s"] for e in floquet["exponents"]]
    assert reals == sorted(reals, reverse=True) and reals[0] == pytest.approx(largest, rel=1e-8)


def test_eig_floquet_runs_on_anisotropic_supports(tmp_path) -> None:
    record = _eig_json(str(_rotor(tmp_path, ANISOTROPIC)), "--speed-rpm", "3000", "--method", "floquet")
    moduli = [e["multiplier_modulus"] for e in record["exponents"]]
    # the documented criterion: real part above 1e-8 |s| (the floor is far below it here);
    # neutral exponents (|mu| within 1e-9 of 1: undamped modes) are not unstable
    unstable = [e for e in record["exponents"]
                if e["real_per_s"] > 1e-8 * math.hypot(e["real_per_s"], e["imag_rot_rad_per_s"])]
    assert record["unstable_count"] == len(unstable) >= 1
    assert all(m > 1.0 + 1e-9 for m in moduli[:len(unstable)])
    period = math.pi / (3000 * math.pi / 30)
    assert record["period_s"] == pytest.approx(period, rel=1e-15)
    assert record["max_real_per_s"] == pytest.approx(math.log(max(moduli)) / period, rel=1e-9)


def test_eig_floquet_refuses_standstill(tmp_path) -> None:
    # eig's Floquet report is of multipliers over pi/Omega: none at standstill (sweep and threshold hand
    # 0 rpm to the dense formulation instead)
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-m", "asymrotor_cli.cli", "eig", "rotors/bones_hannam.yaml",
                           "--speed-rpm", "0", "--method", "floquet"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and "above 0" in done.stderr, done.stderr


def test_model_text_shows_the_full_matrices_of_an_anisotropic_rotor(tmp_path) -> None:
    import subprocess
    import sys

    rotor = _rotor(tmp_path, ANISOTROPIC)
    done = subprocess.run([sys.executable, "-m", "asymrotor_cli.cli", "model", str(rotor)],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    header, left = done.stdout.splitlines()[2:4]
    assert header.split()[6:] == ["kxx_N/m", "kxy_N/m", "kyx_N/m", "kyy_N/m",
                                  "cxx_Ns/m", "cxy_Ns/m", "cyx_Ns/m", "cyy_Ns/m"]
    assert [float(v) for v in left.split()[6:]] == [2e7, 3e6, -1e6, 1e7, 300.0, 0.0, 40.0, 500.0]


@pytest.mark.long
def test_eig_reports_the_exponents_of_hills_method(tmp_path) -> None:
    """Reference: find_periodic_roots on the loaded model (tests/test_hill.py checks it against Floquet)."""
    import json
    import subprocess
    import sys

    from asymrotor_cli.rotorfile.loading import load_rotor
    from asymrotor_cli.solvers.periodic_roots import exponent_count, find_periodic_roots

    rotor = _rotor(tmp_path, ANISOTROPIC)
    speed = 6000 * math.pi / 30
    expected = find_periodic_roots(load_rotor(rotor), speed)
    command = [sys.executable, "-m", "asymrotor_cli.cli", "eig", str(rotor), "--speed-rpm", "6000"]
    done = subprocess.run([*command, "--json"], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    record = json.loads(done.stdout)
    # a round shaft: time-invariant in the fixed frame, exact with one harmonic either side
    assert record["method"] == "hill" and record["harmonics"] == expected.harmonics == 1
    assert record["exponent_count"] == exponent_count(expected.values, speed)
    values = np.array([complex(r["real_per_s"], r["imag_rotating_rad_per_s"]) for r in record["roots"]])
    np.testing.assert_allclose(values, expected.values, rtol=1e-12, atol=1e-9)
    for root in record["roots"]:
        assert root["multiplier_modulus"] == pytest.approx(math.exp(root["real_per_s"] * math.pi / speed), rel=1e-12)
        assert 0.0 < root["principal_harmonic_share"] <= 1.0
    text = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert text.returncode == 0, text.stderr
    assert f"(method hill, N = {expected.harmonics}: harmonics" in text.stdout
    assert "principal frequency" in text.stdout


@pytest.mark.long
def test_the_response_table_of_a_periodic_system_has_forward_and_backward_columns(tmp_path) -> None:
    """Reference: the Python API on the same file (tests/test_harmonic_balance.py checks the API itself)."""
    import csv
    import subprocess
    import sys

    from asymrotor_cli.analyses.response import forced_response
    from asymrotor_cli.rotorfile.loading import load_rotor

    # flats and a dashpot at the disk: stable up to the band at about 2066 to 2319 rpm
    rotor = _rotor(tmp_path, ANISOTROPIC + '  - {name: dashpot, station: disk, damping: "40 N*s/m"}\n')
    text = rotor.read_text().replace('{type: circle, diameter: "20 mm"}',
                                     '{type: flats, major_diameter: "20 mm", across_flats: "17 mm"}')
    rotor.write_text(text + 'unbalances:\n  - {station: disk, amount: "10 g mm", angle: "30 deg"}\n')
    done = subprocess.run([sys.executable, "-m", "asymrotor_cli.cli", "response", str(rotor), "--from-rpm", "1000",
                           "--to-rpm", "2000", "--count", "3", "--out", str(tmp_path), "--no-plot"],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "harmonic balance of the periodic system: N = " in done.stdout
    assert "3x peak" in done.stdout and "4x peak" in done.stdout
    lines = (tmp_path / "rotor-response.csv").read_text().splitlines()
    rows = list(csv.DictReader(line for line in lines if not line.startswith("#")))
    model = load_rotor(rotor)
    speeds = np.array([1000.0, 1500.0, 2000.0]) * math.pi / 30
    expected = forced_response(model, speeds, stations=[1])
    assert [row["steady_state"] for row in rows] == ["true"] * 3
    for k, row in enumerate(rows):
        for order in (1, 2, 3, 4):
            forward, backward = expected.component(order)[k, 0], expected.component(-order)[k, 0]
            assert float(row[f"disk_{order}x_forward_m"]) == pytest.approx(abs(forward), rel=1e-10)
            assert float(row[f"disk_{order}x_backward_m"]) == pytest.approx(abs(backward), rel=1e-10)
            assert float(row[f"disk_{order}x_major_m"]) == pytest.approx(abs(forward) + abs(backward), rel=1e-10)
            assert float(row[f"disk_{order}x_forward_phase_deg"]) == pytest.approx(
                math.degrees(np.angle(forward)), abs=1e-8)
        assert float(row["disk_1x_backward_m"]) > 1e-3 * float(row["disk_1x_forward_m"])
        assert int(row["harmonics"]) == expected.harmonics[k] >= 2


@pytest.mark.long
def test_the_sweep_table_of_a_periodic_system_has_its_columns(tmp_path) -> None:
    """Reference: the sweep's own root sets (multiplier modulus exp(Re S pi/Omega), N per speed)."""
    import csv
    import subprocess
    import sys

    rotor = _rotor(tmp_path, ANISOTROPIC)
    done = subprocess.run([sys.executable, "-m", "asymrotor_cli.cli", "sweep", str(rotor), "--count", "3",
                           "--out", str(tmp_path / "out")], capture_output=True, text=True, timeout=300)
    assert done.returncode in (0, 1), done.stderr
    [table] = (tmp_path / "out").glob("*-sweep.csv")
    lines = table.read_text().splitlines()
    assert any(line.startswith("# periodic system (anisotropic supports), Hill's method") for line in lines)
    rows = list(csv.DictReader(line for line in lines if not line.startswith("#")))
    assert rows
    for row in rows:
        speed = float(row["speed_rpm"]) * math.pi / 30
        assert float(row["multiplier_modulus"]) == pytest.approx(math.exp(float(row["real_per_s"]) * math.pi / speed),
                                                                 rel=1e-9)
        assert row["harmonics"] == "1"  # a round shaft: exact with one harmonic either side
        assert 0.0 < float(row["principal_harmonic_share"]) <= 1.0



@pytest.mark.long
def test_a_sweep_from_standstill_solves_zero_rpm_exactly(tmp_path) -> None:
    """Reference: ``eig --method dense`` at 0 rpm (the equations are time-invariant there, anisotropic or not)."""
    import csv
    import json
    import subprocess
    import sys

    rotor = _rotor(tmp_path, ANISOTROPIC)
    done = subprocess.run([sys.executable, "-m", "asymrotor_cli.cli", "sweep", str(rotor), "--from-rpm", "0",
                           "--to-rpm", "3000", "--count", "4", "--out", str(tmp_path / "out"), "--no-plot"],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode in (0, 1), done.stderr
    lines = (tmp_path / "out" / "rotor-sweep.csv").read_text().splitlines()
    rows = [r for r in csv.DictReader(line for line in lines if not line.startswith("#")) if r["speed_rpm"] == "0"]
    dense = json.loads(subprocess.run([sys.executable, "-m", "asymrotor_cli.cli", "eig", str(rotor), "--speed-rpm",
                                       "0", "--method", "dense", "--json"], capture_output=True, text=True,
                                      timeout=120, check=True).stdout)
    assert rows and len(rows) == len(dense["roots"])
    for row, root in zip(rows, dense["roots"]):
        assert float(row["real_per_s"]) == pytest.approx(root["real_per_s"], rel=1e-9)
        assert row["complete"] == "true" and row["multiplier_modulus"] == "" and row["harmonics"] == ""

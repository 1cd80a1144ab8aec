"""A study run end to end on a real embedded Dask cluster (long), its store, its case keys, each analysis per case.

The slower cluster checks (workers killed, a study killed and resumed, an
external scheduler, Monte Carlo against a closed form) are in
tests/test_study_cluster.py, marked long.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
from test_study_files import ROTOR
from typer.testing import CliRunner

from asymrotor_cli.analyses.study_cases import CaseAnalysis, base_fingerprint, case_key
from asymrotor_cli.cli import app
from asymrotor_cli.errors import OptionError
from asymrotor_cli.studies.case_store import CaseStore

STUDY = """\
rotor: rotor.yaml
name: small
parameters:
  - {name: damping, path: supports.damper.damping, distribution: {type: uniform, low: 300 N*s/m, high: 900 N*s/m}}
sampling: {method: latin-hypercube, cases: 3, seed: 2}
analysis:
  running_speeds: [6000 rpm]
"""


def test_case_keys_change_with_everything_that_changes_the_result():
    analysis = CaseAnalysis("threshold", (1.0, 2.0))
    base = {"stations": [{"name": "a", "z": 0}]}
    fingerprint = base_fingerprint(base, analysis, "1")
    key = case_key(fingerprint, [["stations.a.mass"]], [2.0])
    assert key == case_key(base_fingerprint({"stations": [{"z": 0, "name": "a"}]}, analysis, "1"),
                           [["stations.a.mass"]], [2.0])  # key order in the data does not matter
    others = {
        case_key(fingerprint, [["stations.a.mass"]], [2.0000000000000004]),
        case_key(fingerprint, [["stations.b.mass"]], [2.0]),
        case_key(base_fingerprint({"stations": [{"name": "a", "z": 1}]}, analysis, "1"), [["stations.a.mass"]], [2.0]),
        case_key(base_fingerprint(base, CaseAnalysis("threshold", (1.0, 3.0)), "1"), [["stations.a.mass"]], [2.0]),
        case_key(base_fingerprint(base, analysis, "2"), [["stations.a.mass"]], [2.0]),
    }
    assert key not in others and len(others) == 5


def test_the_store_cuts_a_torn_line_and_takes_back_only_this_studys_cases(tmp_path):
    path = tmp_path / "s-store.jsonl"
    lines = [json.dumps({"key": "a", "case": 7, "status": "ok"}), json.dumps({"key": "x", "case": 1}),
             json.dumps({"key": "b", "case": 3, "status": "failed"})]
    path.write_text("\n".join(lines) + '\n{"key": "c", "ca')  # killed in the middle of a line
    with CaseStore(path) as store:
        found = store.load({"a": 0, "b": 1, "c": 2})
        assert sorted(found) == ["a", "b"] and found["a"]["case"] == 0 and found["b"]["case"] == 1
        assert path.read_text() == "\n".join(lines) + "\n"
        store.append([{"key": "c", "case": 2, "status": "ok"}])
    assert json.loads(path.read_text().splitlines()[-1]) == {"case": 2, "key": "c", "status": "ok"}


def test_two_runs_cannot_share_a_store(tmp_path):
    path = tmp_path / "s-store.jsonl"
    path.write_text("")
    with CaseStore(path):
        with pytest.raises(OptionError, match="in use by another run"):
            with CaseStore(path):
                pass


def test_a_new_store_is_made_only_with_its_first_records(tmp_path):
    path = tmp_path / "out" / "s-store.jsonl"
    with CaseStore(path) as store:
        assert store.load({"a": 0}) == {}
    assert not path.parent.exists()


def _threshold_rpm(rotor_text: str, damping: float) -> float | None:
    """The threshold of one case computed directly, not through the study machinery."""
    import yaml

    from asymrotor_cli.analyses.speed_grids import default_speed_grid
    from asymrotor_cli.analyses.stability import threshold
    from asymrotor_cli.rotorfile.assembly import model_from_data

    data = yaml.safe_load(rotor_text)
    base = model_from_data(data, "rotor.yaml")
    data["supports"][2]["damping"] = damping
    found = threshold(model_from_data(data, "rotor.yaml"), default_speed_grid(base))
    return found.threshold_speed_rpm


@pytest.mark.long  # starts a Dask cluster (about 10 s); the default run keeps to three minutes
def test_a_study_runs_on_a_local_cluster_and_a_rerun_takes_every_case_from_its_store(tmp_path, monkeypatch):
    (tmp_path / "rotor.yaml").write_text(ROTOR)
    (tmp_path / "study.yaml").write_text(STUDY)
    monkeypatch.chdir(tmp_path)
    result = CliRunner().invoke(app, ["study", "study.yaml", "--out", "out", "--workers", "1"])
    assert result.exit_code == 0, result.stderr
    assert "3 latin-hypercube cases of rotor.yaml" in result.stdout
    out = Path("out")
    assert sorted(p.name for p in out.iterdir()) == sorted(
        ["small-cases.csv", "small-cases.parquet", "small-ranges.csv", "small-summary.json", "small-store.jsonl",
         "small-threshold.png", "small-probability.png", "small-sensitivity.png"])
    cases = pd.read_csv(out / "small-cases.csv")  # a plain CSV: no options needed
    assert list(cases["case"]) == [0, 1, 2] and (cases["status"] == "ok").all()
    for damping, speed in zip(cases["damping_N_s_per_m"], cases["threshold_speed_rpm"]):
        assert 300 <= damping <= 900
        assert speed == pytest.approx(_threshold_rpm(ROTOR, damping), rel=1e-12)
    table = pq.read_table(out / "small-cases.parquet").to_pandas()
    pd.testing.assert_frame_equal(table[cases.columns.drop("reason")], cases.drop(columns="reason"),
                                  check_dtype=False)
    summary = json.loads((out / "small-summary.json").read_text())
    expected = np.percentile(cases["threshold_speed_rpm"], [5, 10, 50, 90, 95], method="inverted_cdf")
    assert [p["rpm"] for p in summary["threshold_percentiles_rpm"]] == pytest.approx(list(expected), rel=1e-15)
    at = summary["running_speeds"][0]
    assert at["speed_rpm"] == pytest.approx(6000, rel=1e-12)
    assert at["unstable_cases"] == int(cases["unstable_at_6000_rpm"].sum()) and at["decided_cases"] == 3
    first = (out / "small-cases.csv").read_bytes()
    again = CliRunner().invoke(app, ["study", "study.yaml", "--out", "out", "--workers", "1"])
    assert again.exit_code == 0, again.stderr
    assert "3 taken from the store" in again.stdout and "engine:" not in again.stdout
    assert (out / "small-cases.csv").read_bytes() == first
    assert len((out / "small-store.jsonl").read_text().splitlines()) == 3
    assert math.isfinite(summary["engine"]["wall_seconds"])


def _base():
    import yaml

    return yaml.safe_load(ROTOR)


def test_a_parameter_threshold_case_is_the_parameter_threshold_of_its_rotor():
    from asymrotor_cli.analyses.scans import parameter_threshold
    from asymrotor_cli.analyses.speed_grids import default_speed_grid
    from asymrotor_cli.analyses.study_cases import case_data, evaluate_case
    from asymrotor_cli.rotorfile.assembly import model_from_data

    base = _base()
    grid = tuple(default_speed_grid(model_from_data(base, "rotor.yaml")))
    analysis = CaseAnalysis("parameter-threshold", grid, scan_paths=("supports.damper.damping",),
                            scan_from=100.0, scan_to=8000.0, scan_count=7)
    paths, values = [["stations.disk.mass"]], [22.0]
    record = evaluate_case(base, "rotor.yaml", paths, analysis, values)
    direct = parameter_threshold(case_data(base, paths, values), "rotor.yaml", "supports.damper.damping",
                                 100.0, 8000.0, grid, count=7)
    assert record["status"] == "ok", record["reason"]
    assert record["result"]["crossings"] == list(direct.crossings) and direct.crossings


def test_a_peak_real_case_is_the_largest_real_part_of_its_roots():
    from asymrotor_cli.analyses.root_evaluation import eig_roots
    from asymrotor_cli.analyses.study_cases import case_data, evaluate_case
    from asymrotor_cli.rotorfile.assembly import model_from_data

    base = _base()
    speeds = (5500 * math.pi / 30, 8500 * math.pi / 30)
    analysis = CaseAnalysis("peak-real", running_speeds=speeds)
    paths, values = [["supports.damper.damping"]], [450.0]
    record = evaluate_case(base, "rotor.yaml", paths, analysis, values)
    model = model_from_data(case_data(base, paths, values), "rotor.yaml")
    direct = [eig_roots(model, s) for s in speeds]
    assert record["status"] == "ok", record["reason"]
    assert record["result"]["max_real_per_s"] == [r.max_real for r in direct]
    assert record["result"]["unstable_at_running_speeds"] == [bool(r.margin > 0) for r in direct]


def test_values_the_rotor_file_cannot_take_make_a_failed_case_with_its_reason():
    from asymrotor_cli.analyses.study_cases import evaluate_case

    record = evaluate_case(_base(), "rotor.yaml", [["stations.disk.mass"]], CaseAnalysis("threshold", (400.0, 900.0)),
                           [-1.0])
    assert record["status"] == "failed" and record["result"] is None
    assert "stations[1].mass" in record["reason"] and "expected a mass >= 0" in record["reason"]

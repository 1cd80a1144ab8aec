"""The fast location paths (followed roots) against the certified-at-every-step paths.

Range ends, peaks and scan crossings are located by following the deciding
root with uncertified Newton steps (``roots.polish_roots``) between certified
speeds, and only the speeds finally reported are certified
(``root_tracking.FOLLOW_ROOTS = True``, the default).  The reference is the same
analysis with ``FOLLOW_ROOTS = False``: brentq and the bounded maximisation
with a certified ``find_roots`` search at every step, as before the fast path
existed.

Tolerances, from what the analyses promise:

* range ends: 0.01 rpm (``SPEED_XTOL``, what brentq locates them to);
* peak real part: 1e-8 relative or 1e-9 1/s (the maximum of a smooth curve,
  found to 0.01 rpm in speed by both paths);
* peak speed: 0.02 rpm (each path within 0.01 rpm of the maximum);
* stabilising diameter / parameter crossing: ``PARAMETER_RTOL`` times the
  largest value of the scan (what brentq over the parameter locates to).

Also checked: every speed reported (grid, range ends, peak) is a speed of a
certified, complete root set; the fast path is actually taken on the cases
compared (else the comparison proves nothing); failures and disagreements
of the followed root fall back to the certified path; incomplete searches
still warn.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from builders import pretend_incomplete
from test_analyses import LBF_S_PER_IN, bones_hannam_data, flats_data

from asymrotor_cli.analyses import (
    root_tracking,
    scan_crossings,
    scan_points,
    scans,
    speed_grids,
    stability,
    sweep_results,
    zero_crossings,
)
from asymrotor_cli.analyses.speed_grids import RPM_PER_RAD_S, SPEED_XTOL
from asymrotor_cli.rotorfile.assembly import model_from_data
from asymrotor_cli.rotorfile.document import read_rotor_document
from asymrotor_cli.rotorfile.parameters import set_parameter
from asymrotor_cli.solvers import roots

ROTORS = Path(__file__).resolve().parent.parent / "rotors"
END_TOLERANCE_RPM = SPEED_XTOL * RPM_PER_RAD_S  # 0.01 rpm
PEAK_SPEED_TOLERANCE_RPM = 2 * END_TOLERANCE_RPM


def _config3_model(diameter: float):
    document = read_rotor_document(ROTORS / "config3.yaml")
    data = document.data
    for index in scans.flats_sections(data).values():
        data = set_parameter(data, f"sections[{index}].shape.major_diameter", diameter)
    return model_from_data(data, document.path)


def _certified_reference(monkeypatch, run):
    """``run()`` with the certified path; the fast path is switched back on afterwards."""
    monkeypatch.setattr(root_tracking, "FOLLOW_ROOTS", False)
    reference = run()
    monkeypatch.setattr(root_tracking, "FOLLOW_ROOTS", True)
    return reference


def _both_paths(monkeypatch, run):
    """``run()`` with the certified path (reference) and with the fast path."""
    reference = _certified_reference(monkeypatch, run)
    return reference, run()


def _certified_speeds(monkeypatch) -> set[float]:
    """Speeds of every complete root set the certified search returns from now on."""
    seen: set[float] = set()
    real_series = roots.find_roots_series

    def spy(*args, **kwargs):
        found = real_series(*args, **kwargs)
        seen.update(float(f.speed) for f in found if f.complete)
        return found

    monkeypatch.setattr(roots, "find_roots_series", spy)
    monkeypatch.setattr(roots, "find_roots", lambda model, speed, **k: spy(model, [speed], regions=[k["region"]],
                                                                           method=k.get("method", "tmm"),
                                                                           previous=k.get("previous"))[0])
    return seen


def _no_certified_stepping(monkeypatch) -> dict[str, int]:
    """Count the calls of the certified-at-every-step locators (the fallbacks)."""
    calls = {"crossing": 0, "peak": 0}
    crossing, peak = zero_crossings.locate_crossing, zero_crossings.refined_peak

    def count_crossing(*a):
        calls["crossing"] += 1
        return crossing(*a)

    def count_peak(*a):
        calls["peak"] += 1
        return peak(*a)

    monkeypatch.setattr(zero_crossings, "locate_crossing", count_crossing)
    monkeypatch.setattr(zero_crossings, "refined_peak", count_peak)
    return calls


def assert_same_threshold(fast: sweep_results.ThresholdResult, reference: sweep_results.ThresholdResult) -> None:
    assert fast.stable == reference.stable and fast.complete == reference.complete
    assert len(fast.unstable_ranges) == len(reference.unstable_ranges)
    for new, old in zip(fast.unstable_ranges, reference.unstable_ranges):
        assert new.start_rpm == pytest.approx(old.start_rpm, abs=END_TOLERANCE_RPM)
        assert new.end_rpm == pytest.approx(old.end_rpm, abs=END_TOLERANCE_RPM)
        assert (new.start_located, new.end_located) == (old.start_located, old.end_located)
    assert fast.peak_real == pytest.approx(reference.peak_real, rel=1e-8, abs=1e-9)
    assert fast.peak_speed_rpm == pytest.approx(reference.peak_speed_rpm, abs=PEAK_SPEED_TOLERANCE_RPM)


# --------------------------------------------------------------------------
# threshold: range ends and peak
# --------------------------------------------------------------------------


@pytest.mark.parametrize("diameter", [0.0486077, 0.0578846], ids=["just unstable", "well unstable"])
def test_config3_threshold_fast_path_matches_the_certified_path(monkeypatch, diameter):
    model = _config3_model(diameter)
    grid = speed_grids.scan_speed_grid(model)
    reference, fast = _both_paths(monkeypatch, lambda: stability.threshold(model, grid))
    assert reference.stable is False and reference.complete
    assert_same_threshold(fast, reference)
    # cheaper: fewer certified searches
    assert fast.evaluations < reference.evaluations


def test_fast_path_is_taken_and_reports_only_certified_speeds(monkeypatch):
    model = _config3_model(0.0491231)
    grid = speed_grids.scan_speed_grid(model)
    calls = _no_certified_stepping(monkeypatch)
    certified = _certified_speeds(monkeypatch)
    result = stability.threshold(model, grid)
    assert calls == {"crossing": 0, "peak": 0}, "the followed root was not used (fell back)"
    [band] = result.unstable_ranges
    reported = [*grid, band.start, band.end, result.peak_speed]
    assert {float(s) for s in reported} <= certified
    assert set(result.sample_speeds) <= certified
    assert result.peak_root_set.complete and result.peak_root_set.speed == result.peak_speed
    assert result.peak_root == result.peak_root_set.least_stable
    # the ends are first/last unstable speeds, within 0.01 rpm of a certified stable one
    stable_neighbours = [s for s, m in zip(result.sample_speeds, result.sample_max_real)
                         if m <= stability.default_real_tolerance(grid[-1])]
    for end in (band.start, band.end):
        assert min(abs(s - end) for s in stable_neighbours) <= SPEED_XTOL


def test_jeffcott_band_between_grid_speeds_fast_matches_certified(monkeypatch):
    # the flats Jeffcott rotor at 5 cm: an unstable band narrower than the grid spacing
    data = set_parameter(flats_data(600.0), "sections[0].shape.major_diameter", 0.05)
    data = set_parameter(data, "sections[1].shape.major_diameter", 0.05)
    model = model_from_data(data, "flats.yaml")
    grid = speed_grids.speed_grid(4000 / RPM_PER_RAD_S, 9000 / RPM_PER_RAD_S, 9)
    reference, fast = _both_paths(monkeypatch, lambda: stability.threshold(model, grid))
    assert reference.stable is False
    assert_same_threshold(fast, reference)


def test_a_root_that_cannot_be_followed_falls_back_to_the_certified_path(monkeypatch):
    model = _config3_model(0.0491231)
    grid = speed_grids.scan_speed_grid(model)
    reference = _certified_reference(monkeypatch, lambda: stability.threshold(model, grid))

    def never_converges(model, speed, starts, region=None, harmonics=None):
        starts = np.asarray(starts, dtype=complex)
        return starts, np.zeros(starts.size, dtype=bool)

    monkeypatch.setattr(roots, "polish_roots", never_converges)
    calls = _no_certified_stepping(monkeypatch)
    fast = stability.threshold(model, grid)
    assert calls["crossing"] == 2 and calls["peak"] == 1
    assert_same_threshold(fast, reference)


def test_a_followed_root_the_certified_search_contradicts_is_not_reported(monkeypatch):
    """Polished values off by 1e-3 1/s: the certified sets disagree, the certified path decides."""
    model = _config3_model(0.0491231)
    grid = speed_grids.scan_speed_grid(model)
    reference = _certified_reference(monkeypatch, lambda: stability.threshold(model, grid))
    real_polish = roots.polish_roots

    def biased(*args, **kwargs):
        found, converged = real_polish(*args, **kwargs)
        return found + 1e-3, converged

    monkeypatch.setattr(roots, "polish_roots", biased)
    calls = _no_certified_stepping(monkeypatch)
    fast = stability.threshold(model, grid)
    assert calls["peak"] == 1  # the peak refinement did not trust the biased root
    assert_same_threshold(fast, reference)


def test_incomplete_searches_still_warn_on_the_fast_path(monkeypatch):
    pretend_incomplete(monkeypatch, "test: pretend a root is missing")
    model = _config3_model(0.0491231)
    result = stability.threshold(model, speed_grids.scan_speed_grid(model))
    assert not result.complete
    assert any("pretend" in w for w in result.warnings)
    assert result.stable is False  # the instability found is still certain


# --------------------------------------------------------------------------
# scans: stabilising diameter and parameter threshold
# --------------------------------------------------------------------------


def test_config3_stabilising_diameter_fast_matches_certified(monkeypatch):
    """Between 4.809 and 4.861 cm (two points of the 40-point scan of issue 5); docs/validation.md: 4.826 cm."""
    document = read_rotor_document(ROTORS / "config3.yaml")
    diameters = np.array([0.0480923076923, 0.0486076923077])
    reference, fast = _both_paths(
        monkeypatch, lambda: scans.diameter_scan(document.data, document.path, None, diameters)
    )
    tolerance = scan_crossings.PARAMETER_RTOL * diameters.max()
    assert reference.stabilising_diameter == pytest.approx(0.04826, abs=5e-6)
    assert fast.stabilising_diameter == pytest.approx(reference.stabilising_diameter, abs=tolerance)
    assert fast.complete and not fast.warnings
    for new, old in zip(fast.points, reference.points):
        assert_same_threshold(new.threshold, old.threshold)


def test_stabilising_diameter_follows_the_peak_without_full_analyses(monkeypatch):
    document = read_rotor_document(ROTORS / "config3.yaml")
    diameters = np.array([0.0480923076923, 0.0486076923077])
    analysed = []
    real_analyse = scan_points.ScanOptions.analyse

    def count(self, model, locate, start_roots=None):
        analysed.append(locate)
        return real_analyse(self, model, locate, start_roots)

    monkeypatch.setattr(scan_points.ScanOptions, "analyse", count)
    result = scans.diameter_scan(document.data, document.path, None, diameters)
    assert result.stabilising_diameter is not None
    # the two curve points, then one full analysis certifying the stable side of the crossing
    assert analysed == [True, True, False]


def test_flats_closed_form_stabilising_diameter_both_paths(monkeypatch):
    diameters = np.linspace(0.046, 0.056, 6)
    reference, fast = _both_paths(
        monkeypatch, lambda: scans.diameter_scan(flats_data(600.0), "flats.yaml", None, diameters)
    )
    tolerance = scan_crossings.PARAMETER_RTOL * diameters.max()
    assert fast.stabilising_diameter == pytest.approx(reference.stabilising_diameter, abs=tolerance)
    assert list(fast.peak_reals) == pytest.approx(list(reference.peak_reals), rel=1e-8, abs=1e-9)


def test_parameter_threshold_both_paths(monkeypatch):
    run = lambda: scans.parameter_threshold(  # noqa: E731
        bones_hannam_data(), "bones.yaml", "supports.damper.damping", 1.0 * LBF_S_PER_IN, 2.0 * LBF_S_PER_IN,
        count=6,
    )
    reference, fast = _both_paths(monkeypatch, run)
    assert len(fast.crossings) == len(reference.crossings) == 1
    tolerance = scan_crossings.PARAMETER_RTOL * 2.0 * LBF_S_PER_IN
    assert fast.threshold_value == pytest.approx(reference.threshold_value, abs=tolerance)
    assert fast.complete


def test_incomplete_scan_searches_still_warn(monkeypatch):
    pretend_incomplete(monkeypatch, "test: pretend a root is missing")
    result = scans.diameter_scan(flats_data(600.0), "flats.yaml", None, [0.046, 0.056])
    assert not result.complete
    assert any("pretend" in w for w in result.warnings)
    assert result.stabilising_diameter == pytest.approx(0.0500, abs=0.003)  # located all the same
    assert math.isfinite(result.crossings[0])

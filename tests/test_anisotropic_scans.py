"""Parameter thresholds on anisotropic supports: ``threshold --param`` and ``diameter-scan`` run on Hill's method.

Reference: the Floquet analysis of the dense model (``solvers.floquet``, itself checked against a fixed-frame
DOP853 monodromy in tests/test_floquet.py), independent of the transfer chain.  The rotor is a Jeffcott rotor
with flats on stiff bearings and an anisotropic damped spring at the disk; its band near 2334 rpm closes as the
flats get shallower.  At the located value the Floquet growth rate, maximised over speed, must change sign
between 1e-4 relative below and above it.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from periodic_references import JEFFCOTT_FILE
from scipy.optimize import minimize_scalar

from asymrotor_cli.rotorfile.loading import load_rotor
from asymrotor_cli.solvers.floquet import floquet_exponents

ROTOR = (
    JEFFCOTT_FILE.replace("{shape}", '{{type: flats, major_diameter: "{major} mm", across_flats: "{across} mm"}}')
    .replace("{supports}", """\
  - {{name: b1, station: left, stiffness: "1e9 N/m", damping: "200 N*s/m"}}
  - {{name: b2, station: right, stiffness: "1e9 N/m", damping: "200 N*s/m"}}
  - {{name: spring, station: disk, stiffness_xx: "2e5 N/m", stiffness_yy: "2e4 N/m", damping_xx: "40 N*s/m",
     damping_yy: "40 N*s/m"}}""")
    .replace("{analysis}", '{{speed_from: "2250 rpm", speed_to: "2450 rpm", speed_count: 9}}')
)
RPM = math.pi / 30.0


def _floquet_peak(tmp_path, major: float, across: float) -> float:
    """Largest Floquet growth rate over the file's speed range [1/s]: a grid, then a bounded maximisation.

    Neutral exponents (modes that never move a damper) are left out, as the stability tolerance leaves them out
    of the verdict.
    """
    path = tmp_path / f"reference-{major:.9f}-{across:.9f}.yaml"
    path.write_text(ROTOR.format(major=major, across=across))
    model = load_rotor(path)

    def growth(rpm: float) -> float:
        # modes that never move a damper are neutral (real part at rounding, about 1e-13): left out
        exponents = floquet_exponents(model, rpm * RPM).exponents
        exponents = exponents[np.isfinite(exponents)]
        moving = np.abs(exponents.real) > 1e-9 * np.maximum(np.abs(exponents), rpm * RPM)
        return float(exponents[moving].real.max())

    grid = np.linspace(2250.0, 2450.0, 41)
    best = int(np.argmax([growth(r) for r in grid]))
    low, high = grid[max(best - 1, 0)], grid[min(best + 1, grid.size - 1)]
    found = minimize_scalar(lambda r: -growth(r), bounds=(low, high), method="bounded",
                            options={"xatol": 1e-4})
    return -float(found.fun)


def _run(tmp_path, *arguments: str) -> dict:
    rotor = tmp_path / "rotor.yaml"
    rotor.write_text(ROTOR.format(major=20.0, across=18.0))
    done = subprocess.run([sys.executable, "-m", "asymrotor_cli.cli", *arguments[:1], str(rotor), *arguments[1:],
                           "--out", str(tmp_path / "out"), "--json"], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


@pytest.mark.long
def test_threshold_param_on_anisotropic_supports_is_where_the_floquet_growth_changes_sign(tmp_path) -> None:
    record = _run(tmp_path, "threshold", "--param", "sections.shaft.shape.across_flats", "--from", "18 mm",
                  "--to", "18.6 mm", "--param-count", "3")
    assert record["complete"] and len(record["crossings_si"]) == 1
    across = record["threshold_value_si"] * 1e3  # mm
    assert 18.0 < across < 18.6
    deeper, shallower = (_floquet_peak(tmp_path, 20.0, across * (1 + side * 1e-4)) for side in (-1, 1))
    assert shallower < 0 < deeper, (across, deeper, shallower)


@pytest.mark.long
def test_diameter_scan_on_anisotropic_supports_is_where_the_floquet_growth_changes_sign(tmp_path) -> None:
    record = _run(tmp_path, "diameter-scan", "--from", "19 mm", "--to", "20 mm", "--count", "3", "--jobs", "1")
    assert record["complete"]
    major = record["stabilising_diameter_m"] * 1e3
    assert 19.0 < major < 20.0
    below, above = (_floquet_peak(tmp_path, major * (1 + side * 1e-4), 18.0) for side in (-1, 1))
    assert below < 0 < above, (major, below, above)

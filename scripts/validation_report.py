#!/usr/bin/env python3
"""Regenerate docs/validation.md and its figures in docs/figures/.

Usage::

    python scripts/validation_report.py              # compute everything (about 10 min on 2 cores)
    python scripts/validation_report.py --only fig6  # recompute some parts, keep the rest
    python scripts/validation_report.py --render     # re-render from docs/figures/validation-data.json

Everything the report states is computed here, with the modules of
asymrotor (``rotorfile``, ``solvers.roots.find_roots``, ``analyses``) and, for the
cross-formulation check, the dense reference solver, on the bundled rotor files
``rotors/*.yaml``.  The numbers are stored in ``docs/figures/validation-data.json``
so the text and figures can be re-rendered without recomputing.  Figures are
drawn with matplotlib's Agg canvas (no pyplot, no display) and carry no
timestamps.
"""

from __future__ import annotations

import argparse
import io
import json
import math
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import calibrate as CAL  # noqa: E402
import reconstruction as R  # noqa: E402

from asymrotor_cli.analyses import root_evaluation, scans, speed_grids, stability
from asymrotor_cli.rotorfile.assembly import model_from_data
from asymrotor_cli.rotorfile.document import read_rotor_document
from asymrotor_cli.rotorfile.loading import load_rotor
from asymrotor_cli.rotorfile.parameters import get_parameter, set_parameter  # noqa: E402
from asymrotor_cli.solvers.root_sets import SearchRegion, default_region
from asymrotor_cli.solvers.roots import find_roots  # noqa: E402

ROOT = R.ROOT
ROTORS = ROOT / "rotors"
DOCS = ROOT / "docs"
FIGURES = DOCS / "figures"
DATA_FILE = FIGURES / "validation-data.json"
REPORT = DOCS / "validation.md"
RPM = R.RPM_PER_RAD_S
LBF_S_PER_IN = 4.4482216152605 / 0.0254  # N s/m

#: Major diameters of the Fig. 6 scan and the Fig. 5 family [m].
FIG6_DIAMETERS = [0.0450, 0.0475, 0.0500, 0.0525, 0.0550, 0.0575, 0.0600, 0.0625, 0.0651]
FIG6_GRID_RPM = (5500.0, 12500.0, 29)
FIG5_DIAMETERS = [0.0500, 0.0550, 0.0600, 0.0651]
FIG5_GRID_RPM = (6000.0, 14000.0, 81)
MESHES = [0.08, 0.04, 0.02, 0.01, 0.005]


def _rel(path: Path) -> str:
    return str(path.relative_to(ROOT))


def _document(path: Path) -> Any:
    return read_rotor_document(path)


def _grid(spec: tuple[float, float, int]) -> np.ndarray:
    return np.linspace(spec[0], spec[1], spec[2]) / RPM


def _threshold_summary(result: Any) -> dict[str, Any]:
    root = result.peak_root
    return {
        "threshold_rpm": result.threshold_speed_rpm,
        "unstable_ranges_rpm": [[r.start_rpm, r.end_rpm] for r in result.unstable_ranges],
        "peak_real": result.peak_real,
        "peak_speed_rpm": result.peak_speed_rpm,
        "peak_whirl_hz": None if root is None else root.whirl_frequency / (2 * math.pi),
        "peak_damping_ratio": None if root is None else root.damping_ratio,
        "stable": result.stable,
        "complete": result.complete,
        "curve_rpm": [float(s) for s in result.sweep.speeds_rpm],
        "curve_max_real": [float(v) for v in result.sweep.max_real],
        "evaluations": result.evaluations,
    }


# --------------------------------------------------------------------------
# Tasks (each runs in a worker process and returns plain data)
# --------------------------------------------------------------------------


def task_table1(number: int) -> dict[str, Any]:
    """Threshold of one bundled configuration on the file's own speed grid."""
    path = ROTORS / f"config{number}.yaml"
    model = load_rotor(path)
    result = stability.threshold(model, speed_grids.default_speed_grid(model))
    out = _threshold_summary(result)
    near = sorted(root_evaluation.eig_roots(model, result.peak_speed).roots, key=lambda r: -r.value.real)[:3]
    out["roots_at_peak"] = [[r.value.real, r.value.imag, r.whirl_frequency / (2 * math.pi)] for r in near]
    out["stations"] = model.station_count
    out["total_mass"] = float(sum(s.mass for s in model.stations))
    return out


def task_fig6(number: int) -> dict[str, Any]:
    """Peak real part against major diameter for the mass distribution of a configuration file."""
    doc = _document(ROTORS / f"config{number}.yaml")
    scan = scans.diameter_scan(doc.data, doc.path, None, FIG6_DIAMETERS, _grid(FIG6_GRID_RPM))
    return {
        "diameters_cm": [d * 100 for d in scan.diameters],
        "peak_reals": [float(v) for v in scan.peak_reals],
        "peak_speeds_rpm": [p.peak_speed * RPM for p in scan.points],
        "ranges_rpm": [[[r.start_rpm, r.end_rpm] for r in p.threshold.unstable_ranges] for p in scan.points],
        "crossings_cm": [c * 100 for c in scan.crossings],
        "warnings": list(scan.warnings),
    }


def task_fig5(number: int, diameter: float) -> dict[str, Any]:
    """Largest real part against speed at one major diameter (Fig. 5)."""
    doc = _document(ROTORS / f"config{number}.yaml")
    data = doc.data
    for name, index in scans.flats_sections(data).items():
        data = set_parameter(data, f"sections[{index}].shape.major_diameter", diameter)
    model = model_from_data(data, doc.path)
    out = _threshold_summary(stability.threshold(model, _grid(FIG5_GRID_RPM)))
    out["diameter_cm"] = diameter * 100
    return out


def task_fig10() -> dict[str, Any]:
    """Appendix A: threshold damping of the Bones-Hannam rotor, and the closed form."""
    doc = _document(ROTORS / "bones_hannam.yaml")
    data = doc.data
    result = scans.parameter_threshold(
        data, doc.path, "supports.dashpot.damping", 0.5 * LBF_S_PER_IN, 3.0 * LBF_S_PER_IN, count=21)
    closed = bones_hannam_closed_form(data)
    return {
        "values_lbf_s_in": [v / LBF_S_PER_IN for v in result.values],
        "peak_reals": list(result.peak_reals),
        "crossings_lbf_s_in": [c / LBF_S_PER_IN for c in result.crossings],
        "complete": result.complete,
        **closed,
    }


def bones_hannam_closed_form(data: dict[str, Any]) -> dict[str, float]:
    """B* = 2 M omega_0 sqrt((1 - sqrt(1 - d^2)) / 2) from the file's numbers and from the paper's."""
    get = lambda p: get_parameter(data, p)  # noqa: E731
    mass = get("stations.disk.mass")
    k_bearing = get("supports.bearing_left.stiffness")
    e = get("materials.shaft_steel.elastic_modulus")
    span = get("stations.bearing_right.z") - get("stations.bearing_left.z")
    i1, i2 = get("sections.shaft.shape.second_moment_xi"), get("sections.shaft.shape.second_moment_eta")
    k1, k2 = (1.0 / (1.0 / (2 * k_bearing) + span**3 / (48 * e * i)) for i in (i1, i2))
    w1, w2 = math.sqrt(k1 / mass), math.sqrt(k2 / mass)
    w0 = math.sqrt((w1**2 + w2**2) / 2)
    d = (w2**2 - w1**2) / (w2**2 + w1**2)

    def b_star(m: float, omega0: float, dd: float) -> float:
        return 2 * m * omega0 * math.sqrt((1 - math.sqrt(1 - dd * dd)) / 2) / LBF_S_PER_IN

    return {
        "k1_lbf_in": k1 / (4.4482216152605 / 0.0254), "k2_lbf_in": k2 / (4.4482216152605 / 0.0254),
        "omega1": w1, "omega2": w2, "omega0": w0, "d": d,
        "closed_form_file": b_star(mass, w0, d),
        "closed_form_paper_rounded": b_star(mass, 943.0, 0.1334),
    }


def task_dense(stem: str) -> dict[str, Any]:
    """Transfer-matrix roots against the dense formulation at several speeds."""
    from asymrotor_cli.solvers.dense_eigenproblem import dense_roots

    path = ROTORS / f"{stem}.yaml"
    model = load_rotor(path)
    lo, hi = model.speed_range
    speeds = [lo, 0.5 * (lo + hi), hi]
    ref = model.reference.predicted_threshold_speed
    if ref is not None:
        speeds.append(ref + 300.0 / RPM)  # inside the unstable range of configurations 1-3
    if stem == "bones_hannam":
        speeds.append(9000.0 / RPM)
    rows = []
    for speed in sorted(set(speeds)):
        region = default_region(model, speed)
        tmm = find_roots(model, speed, region=region)
        dense = dense_roots(model, speed, max_imag=region.max_imag, min_real=region.min_real)
        dense = np.array([d for d in dense if region.contains(complex(d))])
        gaps = [float(np.min(np.abs(tmm.values - v)) / max(abs(v), 1.0)) for v in dense] if len(tmm.values) else []
        rows.append({
            "speed_rpm": speed * RPM, "tmm_count": len(tmm.values), "dense_count": int(len(dense)),
            "complete": tmm.complete, "worst_relative_gap": max(gaps) if gaps else math.nan,
            "max_real": tmm.max_real,
        })
    return {"stem": stem, "stations": model.station_count, "rows": rows}


def task_jeffcott() -> dict[str, Any]:
    """Undamped Bones-Hannam rotor: unstable exactly between sqrt(K1*/M) and sqrt(K2*/M)."""
    doc = _document(ROTORS / "bones_hannam.yaml")
    data = set_parameter(doc.data, "supports.dashpot.damping", 0.0)
    closed = bones_hannam_closed_form(data)
    model = model_from_data(data, doc.path)
    result = stability.threshold(model, np.linspace(8000.0, 10000.0, 21) / RPM)
    (start, end), = [(r.start, r.end) for r in result.unstable_ranges]
    return {
        "omega1": closed["omega1"], "omega2": closed["omega2"], "start": start, "end": end,
        "start_error": (start - closed["omega1"]) / closed["omega1"],
        "end_error": (end - closed["omega2"]) / closed["omega2"],
    }


def task_pinned() -> dict[str, Any]:
    """Pinned-pinned uniform steel shaft, refined mesh, against the closed forms."""
    length, diameter, e, rho = 1.0, 0.04, 2.0e11, 7850.0
    area, inertia = math.pi * diameter**2 / 4, math.pi * diameter**4 / 64
    rows = []
    for n in (10, 20, 40, 80):
        data = {
            "materials": {"steel": {"elastic_modulus": e, "poisson_ratio": 0.3, "density": rho}},
            "stations": [{"name": "a", "z": 0.0}, {"name": "b", "z": length}],
            "sections": [{"name": "shaft", "from": "a", "to": "b", "material": "steel", "shear": False,
                          "shape": {"type": "circle", "diameter": diameter}}],
            "supports": [{"name": "pa", "station": "a", "stiffness": 1e14},
                         {"name": "pb", "station": "b", "stiffness": 1e14}],
            "analysis": {"max_field_length": length / n},
        }
        model = model_from_data(data, "pinned.yaml")
        euler = [(k * math.pi / length) ** 2 * math.sqrt(e * inertia / (rho * area)) for k in (1, 2)]
        roots = find_roots(model, 0.0, region=SearchRegion(1.3 * euler[1], -10.0, 10.0))
        freqs = np.sort(roots.values.imag)
        rayleigh = [w / math.sqrt(1 + (inertia / area) * (k * math.pi / length) ** 2) for k, w in zip((1, 2), euler)]
        rows.append({
            "fields": n, "complete": roots.complete, "count": int(len(freqs)),
            "omega": [float(freqs[0]), float(freqs[2])],
            "euler": euler, "rayleigh": rayleigh,
            "error_rayleigh": [abs(freqs[0] - rayleigh[0]) / rayleigh[0], abs(freqs[2] - rayleigh[1]) / rayleigh[1]],
            "error_euler": [abs(freqs[0] - euler[0]) / euler[0], abs(freqs[2] - euler[1]) / euler[1]],
        })
    return {"rows": rows}


def task_mesh(mesh: float) -> dict[str, Any]:
    """Thresholds of configurations 1 and 3 and the configuration-4 peak on one mesh."""
    values = R.load_values()
    out: dict[str, Any] = {"mesh_cm": mesh * 100}
    for number in (1, 3):
        model = CAL._model(values, number, mesh)
        out["stations"] = model.station_count
        out[f"T{number}"] = CAL.threshold_result(model, CAL.THRESHOLD_GRID_RPM, None).threshold_speed_rpm
    result = CAL.threshold_result(CAL._model(values, 4, mesh), CAL.PEAK_GRID_RPM, None)
    out["lambda4"], out["f4"] = result.peak_real, result.peak_speed_rpm / 60
    return out


def task_sensitivity(name: str, factor: float) -> dict[str, Any]:
    """Every target quantity with one reconstructed unknown scaled by ``factor``."""
    values = R.load_values()
    if name != "base":
        values[name] *= factor
    achieved = CAL.evaluate(values, CAL.CALIBRATION_MESH, CAL.CALIBRATION_FREQUENCY_FACTOR, None)
    return {"name": name, "factor": factor, "achieved": achieved}


def task_viscosity(number: int, factor: float) -> dict[str, Any]:
    """A configuration with both bearing coefficients scaled (oil viscosity x factor, concentric film)."""
    doc = _document(ROTORS / f"config{number}.yaml")
    data = doc.data
    for side in ("bearing_left", "bearing_right"):
        for key in ("stiffness", "damping"):
            path = f"supports.{side}.{key}"
            data = set_parameter(data, path, get_parameter(data, path) * factor)
    model = model_from_data(data, doc.path)
    out = _threshold_summary(stability.threshold(model, speed_grids.default_speed_grid(model, count=25)))
    out.update({"config": number, "factor": factor})
    return out


def task_response(angle_deg: float) -> dict[str, Any]:
    """Configuration 4: 1x unbalance response at the shaft centre and its half-power damping (Fig. 8, eq. 26)."""
    from asymrotor_cli.analyses.halfpower import half_power
    from asymrotor_cli.analyses.response import forced_response
    from asymrotor_cli.model.rotor import Unbalance

    model = load_rotor(ROTORS / "config4.yaml")
    names = [s.name for s in model.stations]
    centre = names.index("center")
    speeds = np.linspace(7500.0, 8100.0, 121) / RPM
    unbalance = Unbalance(centre, 50e-6, math.radians(angle_deg))  # 50 g mm
    result = forced_response(model, speeds, unbalances=[unbalance], gravity=0.0, stations=[centre])
    amplitude = np.abs(result.synchronous[:, 0])
    hp = half_power(speeds * RPM / 60.0, amplitude)
    return {
        "angle_deg": angle_deg, "resonance_hz": hp.resonance_hz, "half_power_hz": list(hp.half_power_hz),
        "damping_ratio": hp.damping_ratio, "log_decrement": hp.log_decrement, "real_part": hp.real_part_per_s,
        "curve_rpm": [float(v) for v in speeds * RPM], "amplitude_um": [float(a * 1e6) for a in amplitude],
    }


def task_modal(number: int) -> dict[str, Any]:
    """First forward bending mode of a mass distribution with round flats (D = 4.48 cm): damping and shape."""
    from asymrotor_cli.solvers.dense_eigenproblem import dense_eigen

    doc = _document(ROTORS / f"config{number}.yaml")
    data = doc.data
    for index in scans.flats_sections(data).values():
        across = get_parameter(data, f"sections[{index}].shape.across_flats")
        data = set_parameter(data, f"sections[{index}].shape.major_diameter", across)
    model = model_from_data(data, doc.path)
    speed = 7500.0 / RPM
    values, vectors = dense_eigen(model, speed)
    # forward first bending: the least damped root whose rotating-frame frequency is below half the speed
    candidates = [k for k, v in enumerate(values) if 0.0 < v.imag < 0.5 * speed]
    k = max(candidates, key=lambda j: values[j].real)
    s = complex(values[k])
    shape = vectors[:, k].reshape(-1, 4)
    # the two circular whirl components of the rotating-frame mode (docs/dev/conventions.md); take the dominant
    forward = (shape[:, 0] + 1j * shape[:, 1]) / 2
    backward = np.conj(shape[:, 0] - 1j * shape[:, 1]) / 2
    if np.linalg.norm(forward) >= np.linalg.norm(backward):
        translation, whirl = forward, s.imag + speed
    else:
        translation, whirl = backward, speed - s.imag
    names = [st.name for st in model.stations]
    centre = translation[names.index("center")]
    amplitude = {n: float(abs(translation[names.index(n)] / centre))
                 for n in ("end_mass_left", "bearing_left", "bearing_right", "end_mass_right")}
    return {"config": number, "speed_rpm": speed * RPM, "real_part": s.real, "whirl_hz": whirl / (2 * math.pi),
            "damping_ratio": -s.real / math.hypot(s.real, whirl), "amplitude_over_centre": amplitude}


def task_variant(name: str) -> dict[str, Any]:
    """The calibrated rotor with one modelling alternative, for the discussion of competing targets."""
    values = R.load_values()
    if name == "uniform_shaft":
        values["body_diameter"] = R.PAPER["original_diameter"]
    achieved = {}
    for number in (1, 2, 3):
        model = CAL._model(values, number, CAL.CALIBRATION_MESH)
        achieved[f"T{number}"] = CAL.threshold_result(model, np.linspace(5000.0, 11000.0, 13), None).threshold_speed_rpm
    result = CAL.threshold_result(CAL._model(values, 4, CAL.CALIBRATION_MESH), np.linspace(4000.0, 10000.0, 13), None)
    achieved["lambda4"], achieved["f4"] = result.peak_real, result.peak_speed_rpm / 60
    return {"name": name, "achieved": achieved}


def task_generator() -> dict[str, Any]:
    """rotors/generator_journal.yaml: threshold by Hill's method, checked by Floquet either side; round-body twin."""
    from asymrotor_cli.solvers.floquet import floquet_exponents
    from asymrotor_cli.solvers.periodic_roots import exponent_count, find_periodic_roots

    path = ROTORS / "generator_journal.yaml"
    model = load_rotor(path)
    started = time.time()
    result = stability.threshold(model, speed_grids.default_speed_grid(model))
    threshold_seconds = time.time() - started
    edge = result.threshold_speed_rpm / RPM
    checks = []
    for factor in (1.0 - 1e-4, 1.0 + 1e-4):
        speed = edge * factor
        started = time.time()
        floquet = floquet_exponents(model, speed)
        floquet_seconds = time.time() - started
        hill = find_periodic_roots(model, speed)
        checks.append({
            "speed_rpm": speed * RPM, "floquet_unstable": floquet.unstable_count, "floquet_max_real": floquet.max_real,
            "floquet_seconds": floquet_seconds, "hill_unstable": exponent_count(np.array([r.value for r in hill.unstable]), speed),
            "hill_max_real": hill.max_real, "harmonics": hill.harmonics,
        })
    running = find_periodic_roots(model, 3000.0 / RPM)
    least = running.least_stable
    doc = _document(path)
    data = doc.data
    for axis in ("second_moment_xi", "second_moment_eta"):
        data = set_parameter(data, f"sections.body.shape.{axis}", "1.67e-4 m^4")
    round_model = model_from_data(data, doc.path)
    round_result = stability.threshold(round_model, speed_grids.default_speed_grid(round_model))
    return {
        "threshold_rpm": result.threshold_speed_rpm,
        "ranges_rpm": [[r.start_rpm, r.end_rpm] for r in result.unstable_ranges],
        "complete": result.complete,
        "threshold_seconds": threshold_seconds,
        "checks": checks,
        "running": {"harmonics": running.harmonics, "real_per_s": least.real_per_s,
                    "whirl_hz": least.whirl_frequency_hz, "whirl": least.whirl, "log_decrement": least.log_decrement},
        "round_threshold_rpm": round_result.threshold_speed_rpm,
    }


def task_study(workers: int) -> dict[str, Any]:
    """The bundled reconstruction study (its own Dask cluster, so not a pool task): its summary."""
    from asymrotor_cli import __version__
    from asymrotor_cli.outputs.study_tables import summary_record
    from asymrotor_cli.rotorfile.study_file import read_study
    from asymrotor_cli.studies.runner import run_study

    path = ROOT / "studies" / "reconstruction.yaml"
    result = run_study(read_study(path), None, workers=min(workers, os.cpu_count() or 1))
    return summary_record(result, "asymrotor study studies/reconstruction.yaml", __version__)


def _run(spec: tuple[str, tuple[Any, ...]]) -> tuple[str, tuple[Any, ...], Any, float]:
    name, args = spec
    started = time.time()
    return name, args, globals()[f"task_{name}"](*args), time.time() - started


def compute(workers: int, only: set[str] | None = None) -> dict[str, Any]:
    specs: list[tuple[str, tuple[Any, ...]]] = []
    specs += [("sensitivity", ("base", 1.0))]
    for u in R.UNKNOWNS:
        specs += [("sensitivity", (u.name, 1.1)), ("sensitivity", (u.name, 0.9))]
    specs += [("fig6", (1,)), ("fig6", (2,))]
    specs += [("table1", (n,)) for n in R.CONFIGS]
    specs += [("fig5", (n, d)) for n in (1, 2) for d in FIG5_DIAMETERS]
    specs += [("mesh", (m,)) for m in MESHES]
    # the dense method is time-invariant: rotors on anisotropic supports are checked against Floquet instead
    specs += [("dense", (p.stem,)) for p in sorted(ROTORS.glob("*.yaml")) if not load_rotor(p).has_anisotropic_supports()]
    specs += [("fig10", ()), ("jeffcott", ()), ("pinned", ())]
    specs += [("viscosity", (3, 7.0)), ("viscosity", (1, 7.0)), ("variant", ("uniform_shaft",))]
    specs += [("response", (a,)) for a in (0.0, 45.0, 90.0)]
    specs += [("modal", (1,)), ("modal", (2,))]
    specs += [("generator", ())]
    if only:
        specs = [spec for spec in specs if spec[0] in only]
    data: dict[str, Any] = {k: [] for k in ("sensitivity", "fig6", "table1", "fig5", "mesh", "dense", "viscosity", "variant", "response", "modal")}
    started = time.time()
    with ProcessPoolExecutor(max_workers=workers) as pool:
        for done, (name, args, result, seconds) in enumerate(pool.map(_run, specs), start=1):
            print(f"[{done:3d}/{len(specs)} {time.time() - started:6.0f} s] {name}{args} ({seconds:.0f} s)", flush=True)
            if name in data:
                data[name].append({"args": list(args), "result": result, "seconds": seconds})
            else:
                data[name] = {"result": result, "seconds": seconds}
    if only:
        data = {k: v for k, v in data.items() if k in only}
    if not only or "study" in only:
        print("study: studies/reconstruction.yaml on a local Dask cluster", flush=True)
        data["study"] = task_study(workers)
    data["calibration"] = json.loads(R.CALIBRATION_FILE.read_text())
    data["values"] = R.load_values()
    return data


# --------------------------------------------------------------------------
# Figures
# --------------------------------------------------------------------------


def _figure(width: float = 7.0, height: float = 4.5) -> tuple[Any, Any]:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(width, height), dpi=110, layout="constrained")
    FigureCanvasAgg(figure)
    return figure, figure.add_subplot()


def _save(figure: Any, name: str) -> str:
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", metadata={"Software": None})
    (FIGURES / name).write_bytes(buffer.getvalue())
    return f"figures/{name}"


def figure_table1(data: dict[str, Any]) -> str:
    figure, axes = _figure()
    for entry in data["table1"]:
        number = entry["args"][0]
        r = entry["result"]
        axes.plot(r["curve_rpm"], r["curve_max_real"], lw=1.4, label=f"configuration {number}")
        paper = R.CONFIGS[number].predicted_threshold_rpm
        if paper:
            axes.axvline(paper, color=axes.lines[-1].get_color(), ls=":", lw=1.0)
    axes.axhline(0.0, color="black", lw=0.8)
    axes.set_ylim(-30, None)
    axes.set_xlabel("running speed [rpm]")
    axes.set_ylabel("largest real part λ [1/s]")
    axes.set_title("Table 1 configurations (dotted: paper's predicted thresholds)")
    axes.legend(fontsize="small")
    axes.grid(True, alpha=0.3)
    return _save(figure, "table1-real-part.png")


def figure_fig5(data: dict[str, Any], number: int) -> str:
    figure, axes = _figure()
    entries = sorted((e for e in data["fig5"] if e["args"][0] == number), key=lambda e: e["args"][1])
    from matplotlib import colormaps

    ramp = colormaps["viridis"]
    for k, entry in enumerate(entries):
        r = entry["result"]
        axes.plot(r["curve_rpm"], np.maximum(r["curve_max_real"], -1e9), color=ramp(0.85 * k / max(len(entries) - 1, 1)),
                  lw=1.5, label=f"D = {r['diameter_cm']:.2f} cm")
    axes.axhline(0.0, color="black", lw=0.8)
    axes.set_ylim(-5, None)
    axes.set_xlabel("running speed [rpm]")
    axes.set_ylabel("largest real part λ [1/s]")
    ends = "both end masses 4.94 kg" if number == 1 else "end masses 4.94 and 1.13 kg"
    axes.set_title(f"Fig. 5 reproduction: real part vs speed, {ends}")
    axes.legend(fontsize="small")
    axes.grid(True, alpha=0.3)
    return _save(figure, f"fig5-config{number}-masses.png")


def figure_fig6(data: dict[str, Any]) -> str:
    figure, axes = _figure()
    paper = {1: R.PAPER["crossing_both_heavy"] * 100, 2: R.PAPER["crossing_one_light"] * 100}
    for entry in sorted(data["fig6"], key=lambda e: e["args"][0]):
        number = entry["args"][0]
        r = entry["result"]
        label = "both end masses 4.94 kg" if number == 1 else "one end mass 1.13 kg"
        line, = axes.plot(r["diameters_cm"], r["peak_reals"], "o-", ms=4, label=f"asymrotor, {label}")
        for c in r["crossings_cm"]:
            axes.plot([c], [0.0], "D", color=line.get_color(), ms=7)
        axes.axvline(paper[number], color=line.get_color(), ls="--", lw=1.0,
                     label=f"paper's stabilising D = {paper[number]:.2f} cm")
    axes.axhline(0.0, color="black", lw=0.8)
    axes.set_xlabel("major diameter D [cm] (4.48 cm across the flats)")
    axes.set_ylabel("peak real part of the synchronous root [1/s]")
    axes.set_title("Fig. 6 reproduction")
    axes.legend(fontsize="small")
    axes.grid(True, alpha=0.3)
    return _save(figure, "fig6-peak-real-vs-diameter.png")


def figure_response(data: dict[str, Any]) -> str:
    figure, axes = _figure()
    for entry in sorted(data["response"], key=lambda e: e["args"][0]):
        r = entry["result"]
        axes.plot(r["curve_rpm"], r["amplitude_um"], lw=1.4,
                  label=f"unbalance at {r['angle_deg']:.0f}° from the soft axis: δ = {r['log_decrement']:.4f}")
    axes.set_xlabel("running speed [rpm]")
    axes.set_ylabel("1x amplitude at the shaft centre [µm]")
    axes.set_title("Configuration 4: response to 50 g mm at the central mass (cf. the paper's Fig. 8)")
    axes.legend(fontsize="small")
    axes.grid(True, alpha=0.3)
    return _save(figure, "config4-unbalance-response.png")


def figure_fig10(data: dict[str, Any]) -> str:
    r = data["fig10"]["result"]
    figure, axes = _figure()
    axes.plot(r["values_lbf_s_in"], r["peak_reals"], "o-", ms=4, label="asymrotor: peak real part")
    axes.axvline(r["closed_form_file"], color="tab:red", ls="--", lw=1.0,
                 label=f"closed form B* = {r['closed_form_file']:.4f} lbf s/in")
    for c in r["crossings_lbf_s_in"]:
        axes.plot([c], [0.0], "D", color="tab:blue", ms=7, label=f"asymrotor B* = {c:.4f} lbf s/in")
    axes.axhline(0.0, color="black", lw=0.8)
    axes.set_xlabel("dashpot damping B [lbf s/in]")
    axes.set_ylabel("peak real part over speed [1/s]")
    axes.set_title("Fig. 10 reproduction: Bones and Hannam threshold damping")
    axes.legend(fontsize="small")
    axes.grid(True, alpha=0.3)
    return _save(figure, "fig10-bones-hannam.png")


# --------------------------------------------------------------------------
# Text
# --------------------------------------------------------------------------


def _f(value: Any, fmt: str = ".0f") -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "—"
    return format(value, fmt)


def _table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "| " + " | ".join("---" for _ in header) + " |"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def _ranges(ranges: list[list[float]]) -> str:
    return ", ".join(f"{a:.0f}-{b:.0f} rpm" for a, b in ranges) or "none"


def trend_rows(data: dict[str, Any], number: int) -> tuple[list[list[str]], dict[str, bool]]:
    entries = sorted((e["result"] for e in data["fig5"] if e["args"][0] == number), key=lambda r: r["diameter_cm"])
    rows, widths, peaks, centres = [], [], [], []
    for r in entries:
        ranges = r["unstable_ranges_rpm"]
        width = sum(b - a for a, b in ranges)
        centre = 0.5 * (ranges[0][0] + ranges[-1][1]) if ranges else math.nan
        widths.append(width)
        peaks.append(r["peak_real"])
        centres.append(centre)
        rows.append([f"{r['diameter_cm']:.2f}", _ranges(ranges), f"{width:.0f}", f"{r['peak_real']:.2f}",
                     f"{r['peak_speed_rpm']:.0f}", _f(centre)])
    checks = {
        "width grows with D": bool(np.all(np.diff(widths) > 0)),
        "peak real part grows with D": bool(np.all(np.diff(peaks) > 0)),
        "range moves to higher speed with D": bool(np.all(np.diff(centres) > 0)),
    }
    return rows, checks


def render(data: dict[str, Any]) -> str:
    FIGURES.mkdir(parents=True, exist_ok=True)
    cal = data["calibration"]
    values = data["values"]
    final = cal["final"]
    achieved, res = final["achieved"], final["residuals"]
    table1 = {e["args"][0]: e["result"] for e in data["table1"]}
    fig6 = {e["args"][0]: e["result"] for e in data["fig6"]}
    out: list[str] = []
    w = out.append
    w("# Validation: the paper's test rotor, Table 1, Fig. 5, Fig. 6 and Fig. 10\n")
    w("<!-- GENERATED by scripts/validation_report.py; do not edit by hand. -->\n")
    w("This page compares asymrotor with A. J. Smalley, J. M. Tessarzik and R. H. Badgley, \"The "
      "Stability of an Asymmetric Rotor in Damped Supports\" (Machinery Dynamics Center, Mechanical "
      "Technology Incorporated, Latham, N.Y.; what the paper does, and the corrections to its printed "
      "equations that matter here, are in [theory.md](theory.md#the-paper)). Everything this page takes "
      "from the paper is restated where it is used: the test rotor (section 5), Table 1 (section 1), "
      "the measured damping of configuration 4 (section 1), the trends of Fig. 5 (section 3), the "
      "stabilising diameters of Fig. 6 (section 2) and the Appendix A check (section 8). Where the paper "
      "contradicts itself the page follows the reading that its own numbers support: 4.48 cm across the "
      "flats (Table 1 and Fig. 6; the text once says 4.32 cm), the half-power relation of eq. 26 with the "
      "factor pi the print drops, and Bones and Hannam's threshold (eq. A-1) in the form given in "
      "section 8.\n")
    w("Regenerate this page (the first command recomputes everything, about 10 minutes on two cores; "
      "the second only redraws the page and its figures from the stored results in "
      "`docs/figures/validation-data.json`), and the calibration behind the rotor files:\n")
    w("```sh\n"
      "python scripts/validation_report.py            # about 10 minutes on two cores\n"
      "python scripts/validation_report.py --render   # a few seconds\n"
      "python scripts/calibrate.py                    # about 15 minutes; rewrites rotors/config*.yaml\n"
      "```\n")
    w("**What was reconstructed.** The paper describes its test rotor only in outline. The bundled "
      "files `rotors/config1.yaml` ... `rotors/config4.yaml` are a *reconstruction*: the central mass, "
      "every inertia, the shaft diameters outside the flats, where the flats sit, the end-disk geometry "
      "and the bearing stiffness and damping are not in the paper. They were chosen from physical "
      f"reasoning (section 5) and {len(R.CALIBRATED)} of them — "
      + "; ".join(R.UNKNOWN_BY_NAME[n].label for n in R.CALIBRATED)
      + " — were then calibrated, inside their plausible "
      "ranges, against the paper's own results. Agreement with Table 1 and Fig. 6 is therefore partly "
      "built in; what the comparison does test is that one physical rotor, changing only its major "
      "diameter and one end mass as the paper did, reproduces all of the paper's numbers and trends "
      "together. The solver itself is checked independently against closed forms and a second "
      "formulation (section 8).\n")

    # ---- 1. Table 1
    w("## 1. Table 1: thresholds of instability\n")
    rows = []
    for number, config in R.CONFIGS.items():
        r = table1[number]
        ends = " / ".join(f"{m:g}" for m in (config.end_mass_left, config.end_mass_right))
        if config.stable:
            verdict = "stable" if r["stable"] else "UNSTABLE"
            rows.append([str(number), f"{config.major_diameter * 100:.2f}", ends, "stable (lightly damped)",
                         "—", "—", verdict, "—",
                         f"{r['peak_real']:.2f} at {r['peak_speed_rpm']:.0f}"])
        else:
            t = r["threshold_rpm"]
            rows.append([str(number), f"{config.major_diameter * 100:.2f}", ends, "unstable",
                         f"{config.predicted_threshold_rpm:.0f}", f"{config.observed_threshold_rpm:.0f}",
                         _f(t), _f(None if t is None else t - config.predicted_threshold_rpm, "+.0f"),
                         f"{r['peak_real']:.2f} at {r['peak_speed_rpm']:.0f}"])
    w(_table(["config", "major D (cm)", "end masses (kg)", "paper: condition", "paper predicted (rpm)",
              "paper observed (rpm)", "asymrotor threshold (rpm)", "asymrotor − predicted (rpm)",
              "asymrotor peak λ (1/s) at rpm"], rows))
    w("")
    w(f"Computed with `asymrotor threshold rotors/config*.yaml` (the files' own {R.ANALYSIS['speed_count']}-speed "
      f"grid, {R.ANALYSIS['speed_from_rpm']:.0f}-{R.ANALYSIS['speed_to_rpm']:.0f} rpm, thresholds located to "
      "0.01 rpm); `scripts/batch_table1.sh` runs exactly that. Unstable ranges: "
      + "; ".join(f"configuration {n}: {_ranges(table1[n]['unstable_ranges_rpm'])}" for n in R.CONFIGS)
      + ". Every root search was certified complete: "
      + ("yes" if all(table1[n]["complete"] for n in R.CONFIGS) else "NO") + ".\n")
    w(f"![Table 1 configurations]({figure_table1(data)})\n")
    r4 = table1[4]
    w("**Configuration 4** (paper: stable, lightly damped; measured log decrement 0.013, damping ratio "
      "0.002, real part −1.65 1/s, so a first critical near 1.65/0.013 = 127 Hz): asymrotor finds it "
      f"stable over {R.ANALYSIS['speed_from_rpm']:.0f}-{R.ANALYSIS['speed_to_rpm']:.0f} rpm, least stable root λ = {r4['peak_real']:.2f} 1/s at "
      f"{r4['peak_speed_rpm']:.0f} rpm ({r4['peak_speed_rpm'] / 60:.1f} Hz, synchronous), damping ratio "
      f"{r4['peak_damping_ratio']:.4f}.\n")

    if data.get("response"):
        resp = sorted((e["result"] for e in data["response"]), key=lambda r: r["angle_deg"])
        w("The paper's numbers for configuration 4 are *measured*, from the half-power points of the "
          "unbalance response after balancing (Fig. 8, curve C, and its eq. 26). The same reading of "
          "asymrotor's computed response (`asymrotor response`, 50 g mm at the central mass, at the "
          "shaft centre, read by `asymrotor_cli.analyses.halfpower`; the residual unbalance's angle relative to "
          "the flats is unknown, so three angles):\n")
        w(f"![Configuration 4 unbalance response]({figure_response(data)})\n")
        w(_table(["unbalance angle from the soft axis", "resonance (Hz)", "half-power points (Hz)",
                  "log decrement δ", "damping ratio", "λ = −δ f_n (1/s)"],
                 [[f"{r['angle_deg']:.0f}°", f"{r['resonance_hz']:.2f}",
                   f"{r['half_power_hz'][0]:.2f} – {r['half_power_hz'][1]:.2f}", f"{r['log_decrement']:.4f}",
                   f"{r['damping_ratio']:.5f}", f"{r['real_part']:.2f}"] for r in resp]
                 + [["paper, measured", "≈127", "—", "0.013", "0.002", "−1.65"]]))
        w("")
        roots = r4.get("roots_at_peak", [])
        real_roots = [x for x in roots if abs(x[1]) < 1e-6]
        pair = " and ".join(f"{x[0]:.2f}" for x in real_roots[:2])
        w("Read the way the paper read its test, the reconstruction's configuration 4 looks about "
          f"{resp[0]['log_decrement'] / 0.013:.1f} times as damped as the test rotor, while its least stable "
          f"eigenvalue ({r4['peak_real']:.2f} 1/s) is less damped than the −1.65 1/s the paper infers. The two "
          "readings are not the same quantity for an asymmetric rotor this close to its stability boundary: "
          "near the critical speed the first bending pair splits into two real (synchronous) roots"
          + (f", here {pair} 1/s at {r4['peak_speed_rpm']:.0f} rpm," if pair else "")
          + " and the width of the response peak is set by both, not by the least stable one alone "
          "(the paper's λ = −δ f_n is the single-degree-of-freedom reading). The calibration uses the "
          "eigenvalue, as issue 4 states the target. A reconstruction matching δ = 0.013 by the half-power "
          "reading would sit closer to neutral stability at D = 4.80 cm — its Fig. 6 crossing closer still to "
          "the paper's 4.80 cm (the paper itself predicted configuration 4 to be *marginally* stable) — and "
          "its eigenvalue nearer zero.\n")

    # ---- 2. Fig. 6
    w("## 2. Fig. 6: stabilising major diameter\n")
    w(f"![Fig. 6 reproduction]({figure_fig6(data)})\n")
    rows = []
    for number, key, label in ((1, "crossing_both_heavy", "both 4.94 kg"), (2, "crossing_one_light", "4.94 and 1.13 kg")):
        crossings = fig6[number]["crossings_cm"]
        c = crossings[-1] if crossings else math.nan
        rows.append([label, f"{R.PAPER[key] * 100:.2f}", _f(c, ".3f"), _f(c - R.PAPER[key] * 100, "+.3f"), "0.05"])
    w(_table(["end masses", "paper (cm)", "asymrotor (cm)", "difference (cm)", "tolerance (cm)"], rows))
    w("")
    w("Computed with `scans.diameter_scan` (the `asymrotor diameter-scan` command) on "
      "`rotors/config1.yaml` (both end masses 4.94 kg) and `rotors/config2.yaml` (one 1.13 kg), across "
      f"the flats kept at 4.48 cm, speed grid {FIG6_GRID_RPM[0]:.0f}-{FIG6_GRID_RPM[1]:.0f} rpm in "
      f"{FIG6_GRID_RPM[2]} speeds, peak refined by bounded "
      "maximisation and the crossing located by brentq. As the paper says, the lighter end mass raises "
      "the bearings' amplitude in the first bending mode and so the damping they add: the light-mass "
      "rotor turns stable at the larger diameter.\n")
    if data.get("modal"):
        modal = {e["args"][0]: e["result"] for e in data["modal"]}
        rows = []
        for number, label in ((1, "both 4.94 kg"), (2, "4.94 and 1.13 kg")):
            m = modal[number]
            a = m["amplitude_over_centre"]
            rows.append([label, f"{m['whirl_hz']:.1f}", f"{m['damping_ratio']:.5f}", f"{a['end_mass_left']:.3f}",
                         f"{a['bearing_left']:.4f}", f"{a['bearing_right']:.4f}", f"{a['end_mass_right']:.3f}"])
        w("The mechanism, in numbers: the first forward bending mode of the same rotors with round flats "
          f"(D = 4.48 cm, no asymmetry) at {modal[1]['speed_rpm']:.0f} rpm (dense formulation), amplitudes "
          "relative to the centre:\n")
        w(_table(["end masses", "whirl (Hz)", "damping ratio", "left end mass", "left bearing", "right bearing",
                  "right end mass"], rows))
        w("")
        w(f"The damping ratio with one light end mass is {modal[2]['damping_ratio'] / modal[1]['damping_ratio']:.1f} "
          "times that with two heavy ones. For the rotor to be neutrally stable the damping ratio must be "
          "about half the asymmetry (Appendix A's d/2), and the section asymmetry of the flats at D = 4.80 cm is "
          "about three times that at 4.62 cm, which is why the paper's two crossings need this ratio of about three.\n")

    # ---- 3. Fig. 5
    w("## 3. Fig. 5: the unstable range against major diameter\n")
    for number in (1, 2):
        w(f"![Fig. 5 reproduction]({figure_fig5(data, number)})\n")
        rows, checks = trend_rows(data, number)
        label = "both end masses 4.94 kg" if number == 1 else "end masses 4.94 and 1.13 kg"
        w(f"*{label}*\n")
        w(_table(["D (cm)", "unstable range", "width (rpm)", "peak λ (1/s)", "at (rpm)", "centre (rpm)"], rows))
        w("")
        w("Paper's trends as D falls from 6.51 to 5 cm: " + "; ".join(
            f"{k}: **{'holds' if v else 'FAILS'}**" for k, v in checks.items()) + ".\n")

    # ---- 4. calibration residuals
    w("## 4. Residuals against every target\n")
    rows = []
    for name, spec in cal["targets"].items():
        rows.append([name, f"{spec['paper']:.4g} {spec['unit']}", f"{achieved[name]:.5g}",
                     f"{achieved[name] - spec['paper']:+.4g}", f"{spec['tolerance']:g}", f"{res[name]:+.2f}"])
    w(_table(["target", "paper", "asymrotor", "miss", "tolerance", "miss / tolerance"], rows))
    w("")
    w(TARGET_NOTES)
    fit = cal.get("fit", {})
    if fit:
        w(f"Calibration: {fit.get('method', '')}; {fit.get('evaluations', '?')} evaluations on a "
          f"{fit.get('mesh_m', 0) * 100:g} cm mesh (final values above re-evaluated on the rotor files' "
          f"converged mesh); final cost {fit.get('cost', math.nan):.3f}; unknowns at a bound of their "
          f"plausible range: {', '.join(fit.get('at_bounds', [])) or 'none'}.\n")
    w(PULL_NOTES)
    for entry in data.get("variant", []):
        if entry["args"][0] == "uniform_shaft":
            a = entry["result"]["achieved"]
            w(f"For comparison, the calibrated rotor with a body of 6.51 cm (the flats' original diameter) instead "
              f"of {values['body_diameter'] * 100:.2f} cm, nothing else changed ({CAL.CALIBRATION_MESH * 100:g} cm mesh): "
              f"T1 = {_f(a['T1'])}, T2 = {_f(a['T2'])}, T3 = {_f(a['T3'])} rpm, so T2 − T3 = {_f(a['T2'] - a['T3'])} rpm "
              f"(paper 700), and configuration 4's first critical at {a['f4']:.1f} Hz, "
              f"{a['f4'] * 60 / a['T2']:.3f} of T2 (paper {R.PAPER['config4_critical_hz'] * 60 / 9500:.3f}): "
              "too little of the flexibility in the flats, and the whole rotor far too soft.\n")

    # ---- 5. reconstruction
    w("## 5. The reconstruction\n")
    w("From the paper: length 105 cm; bearings 22 cm from either end; central mass at mid-length; "
      "end masses 4.94 kg (one 1.13 kg in configurations 2-4); two 13 cm flattened sections of 6.51 cm "
      "original diameter, 4.48 cm across the flats, between the bearings and the central mass; major "
      "diameter per configuration; four-pad tilting-pad bearings loaded between pads; 5 cS oil.\n")
    rows = []
    for u in R.UNKNOWNS:
        v = values[u.name]
        rows.append([u.label, f"{u.display(u.low)} – {u.display(u.high)}", u.display(v),
                     "calibrated" if u.calibrated else "reconstructed", u.reason])
    w(_table(["unknown", "plausible range", "value", "how", "why"], rows))
    w("")
    c1 = R.CONFIGS[1]
    g1, g2 = R.derived_geometry(values, c1), R.derived_geometry(values, R.CONFIGS[2])
    w("Derived from these (disk geometry giving the stated masses, steel): central disk "
      f"{g1.central_outer_diameter * 100:.1f} cm outside × {values['central_width'] * 100:.2f} cm wide on the "
      f"{values['body_diameter'] * 100:.2f} cm body, Jt = {g1.central_inertias[0]:.4f} kg m², "
      f"Jp = {g1.central_inertias[1]:.4f} kg m²; end disks {values['end_disk_diameter'] * 100:.2f} cm outside "
      f"on the {values['journal_diameter'] * 100:.2f} cm overhang: 4.94 kg is {g1.end_widths[0] * 100:.2f} cm thick "
      f"(Jt = {g1.end_inertias[0][0]:.5f}, Jp = {g1.end_inertias[0][1]:.5f} kg m²), 1.13 kg is "
      f"{g2.end_widths[1] * 100:.2f} cm thick (Jt = {g2.end_inertias[1][0]:.6f}, Jp = {g2.end_inertias[1][1]:.6f} "
      f"kg m²); flats from {g1.flat_start * 100:.2f} to {g1.flat_end * 100:.2f} cm (and mirrored), in a free "
      f"length of {g1.free_length * 100:.2f} cm between the journal land and the disk. Total rotor mass "
      f"{table1[1]['total_mass']:.1f} kg (configuration 1), shaft included.\n")
    w("Modelling choices: " + " ".join(R.ASSUMPTIONS) + "\n")
    w("**Bearing coefficients.** Order-of-magnitude film coefficients of the test bearings "
      "(6.51 cm × 3.8 cm journal, 5 cS silicone oil, μ = 4.6 mPa s, 300 N per bearing, 8500 rpm; "
      "short-bearing theory near the concentric position, `reconstruction.bearing_estimates`):\n")
    rows = []
    for clearance in (40e-6, 50e-6, 60e-6, 75e-6):
        b = R.bearing_estimates(clearance)
        rows.append([f"{b['clearance_um']:.0f}", f"{b['sommerfeld']:.2f}", f"{b['stiffness_scale']:.3g}",
                     f"{b['damping_scale']:.3g}"])
    w(_table(["radial clearance (µm)", "Sommerfeld number", "μωRL³/C³ (N/m)", "πμRL³/(2C³) (N s/m)"], rows))
    w("")
    w("A lightly loaded tilting-pad bearing has no cross-coupling, a film stiffness of the order of the "
      "first scale and somewhat less damping than a full film; the ranges in the table of unknowns "
      "bracket these. The coefficients are kept constant with speed: the film stiffness of a lightly "
      "loaded bearing grows roughly in proportion to speed, but the targets that pin the bearings (the "
      "Fig. 6 crossings and configuration 4) all lie between 7000 and 8000 rpm, and the thresholds of "
      "configurations 1-3 hardly depend on the bearings (section 6).\n")
    vis = {e["args"][0]: e["result"] for e in data["viscosity"]}
    w("**Oil viscosity.** The paper raised the oil from 5 to about 35 cS without stabilising configuration 3. "
      "Scaling both film coefficients by 7 (their concentric-film dependence on viscosity): configuration 3 "
      f"is then {'stable' if vis[3]['stable'] else 'still unstable, threshold ' + _f(vis[3]['threshold_rpm']) + ' rpm'}"
      f", configuration 1 {'stable' if vis[1]['stable'] else 'still unstable, threshold ' + _f(vis[1]['threshold_rpm']) + ' rpm'}"
      " (5 cS: " + _f(table1[3]["threshold_rpm"]) + " and " + _f(table1[1]["threshold_rpm"]) + " rpm): "
      "the bearings sit close to the nodes of the first bending mode, and a thicker oil film, stiffer as well "
      "as more viscous, makes them move even less, so more bearing damping does not help, as the paper found.\n")

    # ---- 6. sensitivity
    w("## 6. Sensitivity to the reconstructed unknowns\n")
    sens = {(e["args"][0], e["args"][1]): e["result"]["achieved"] for e in data["sensitivity"]}
    base = sens[("base", 1.0)]
    keys = ["T1", "T2", "T3", "X_heavy", "X_light", "lambda4", "f4"]
    units = {"T1": "rpm", "T2": "rpm", "T3": "rpm", "X_heavy": "cm", "X_light": "cm", "lambda4": "1/s", "f4": "Hz"}
    fmt = {"T1": "+.0f", "T2": "+.0f", "T3": "+.0f", "X_heavy": "+.3f", "X_light": "+.3f", "lambda4": "+.2f", "f4": "+.1f"}
    rows = []
    for u in R.UNKNOWNS:
        up, down = sens.get((u.name, 1.1)), sens.get((u.name, 0.9))
        if up is None or down is None:
            continue
        cells = [f"{_f(up[k] - base[k], fmt[k])} / {_f(down[k] - base[k], fmt[k])}" for k in keys]
        rows.append([u.label + (" (calibrated)" if u.calibrated else "")] + cells)
    w("Change of each result when one unknown is raised / lowered by 10 % of its value, all others at "
      f"their reconstructed or calibrated values ({CAL.CALIBRATION_MESH * 100:g} cm mesh, the calibration's "
      "search region; base: " + ", ".join(f"{k} = {base[k]:.5g} {units[k]}" for k in keys) + "):\n")
    w(_table(["unknown +10 % / −10 %"] + [f"{k} ({units[k]})" for k in keys], rows))
    w("")
    ranking = []
    for k in keys:
        spans = []
        for u in R.UNKNOWNS:
            if u.name in ("elastic_modulus", "density", "poisson_ratio"):
                continue
            up, down = sens.get((u.name, 1.1)), sens.get((u.name, 0.9))
            if up is not None and down is not None:
                spans.append((max(abs(up[k] - base[k]), abs(down[k] - base[k])), u.label))
        spans.sort(reverse=True)
        ranking.append(f"{k}: " + ", ".join(label for _, label in spans[:3]))
    w("Largest effects of a 10 % change among the geometry and bearing unknowns (the steel's properties "
      "are known far better than 10 %): " + "; ".join(ranking) + ".\n")
    w(SENSITIVITY_NOTES)
    if "study" in data:
        _render_study(w, data["study"], table1[3]["threshold_rpm"])

    # ---- 7. mesh
    w("## 7. Mesh convergence\n")
    rows = []
    mesh = sorted((e["result"] for e in data["mesh"]), key=lambda r: -r["mesh_cm"])
    finest = mesh[-1]
    for r in mesh:
        rows.append([f"{r['mesh_cm']:g}", str(r["stations"]), f"{r['T1']:.2f}", f"{r['T1'] - finest['T1']:+.2f}",
                     f"{r['T3']:.2f}", f"{r['T3'] - finest['T3']:+.2f}", f"{r['lambda4']:.4f}", f"{r['f4']:.3f}"])
    w("`analysis.max_field_length` splits every field into equal sub-fields no longer than the given length, "
      "and the shaft's own mass is lumped onto them. Thresholds of configurations 1 and 3 and the least "
      "stable root of configuration 4 (the values the paper's targets are about):\n")
    w(_table(["max field length (cm)", "stations (config 1)", "T1 (rpm)", "T1 − finest", "T3 (rpm)", "T3 − finest",
              "λ4 (1/s)", "f4 (Hz)"], rows))
    w("")
    w(f"The rotor files use {R.ANALYSIS['max_field_length'] * 100:g} cm: halving it again changes the thresholds "
      "by less than the 1 rpm to which `threshold` reports them, and configuration 4's real part by about 1 %. "
      "The error falls by a factor of three to five for each halving (second order), as expected for lumped "
      "masses on exact beam fields.\n")

    # ---- 8. solver checks
    w("## 8. Closed-form and cross-formulation checks of the solver\n")
    f10 = data["fig10"]["result"]
    b = f10["crossings_lbf_s_in"][0] if f10["crossings_lbf_s_in"] else math.nan
    w("### Fig. 10: Appendix A threshold damping (Bones and Hannam)\n")
    w(f"![Fig. 10 reproduction]({figure_fig10(data)})\n")
    w(_table(["quantity", "paper", "closed form (file's K1*, K2*, M)", "asymrotor"], [
        ["K1*, K2* (lbf/in)", "9.983e3, 13.06e3", f"{f10['k1_lbf_in']:.5g}, {f10['k2_lbf_in']:.5g}", "—"],
        ["ω1, ω2 (rad/s)", "877.9, 1004", f"{f10['omega1']:.2f}, {f10['omega2']:.2f}", "—"],
        ["ω0 (rad/s), d", "943, 0.1334", f"{f10['omega0']:.2f}, {f10['d']:.5f}", "—"],
        ["threshold damping B* (lbf s/in)", "1.63", f"{f10['closed_form_file']:.5f}", f"{b:.5f}"],
        ["B* from the paper's rounded ω0 = 943, d = 0.1334", "—", f"{f10['closed_form_paper_rounded']:.4f}", "—"],
    ]))
    w("")
    w("The closed form is Bones and Hannam's threshold damping as Appendix A quotes it (eq. A-1, garbled in "
      "print): B* = 2 M ω0 sqrt((1 − sqrt(1 − d²)) / 2) with ω1 = sqrt(K1*/M), ω2 = sqrt(K2*/M), "
      "ω0² = (ω1² + ω2²)/2 and d = (ω2² − ω1²)/(ω2² + ω1²); K1* and K2* combine the two bearings with "
      "the shaft's bending stiffness about its two principal axes, K* = 1/(1/(2K) + L³/(48 E I)). "
      "The paper gives only K1*, K2* and the values derived from them in the table above, not K, L, E and I; "
      "`rotors/bones_hannam.yaml` builds a light shaft with exactly these K1* and K2*.\n")
    w(f"asymrotor's B* differs from the closed form by {(b - f10['closed_form_file']) / f10['closed_form_file']:+.2e} "
      "(relative). Command: `asymrotor threshold rotors/bones_hannam.yaml --param supports.dashpot.damping "
      "--from \"0.5 lbf*s/in\" --to \"3 lbf*s/in\"`.\n")
    j = data["jeffcott"]["result"]
    w("### Jeffcott band\n")
    w("The Appendix A rotor without its dashpot must be unstable exactly between sqrt(K1*/M) and sqrt(K2*/M): "
      f"asymrotor's located range {j['start']:.4f} to {j['end']:.4f} rad/s against {j['omega1']:.4f} to "
      f"{j['omega2']:.4f} rad/s, relative errors {j['start_error']:+.1e} and {j['end_error']:+.1e} "
      "(the undamped roots are located where the real part exceeds each root's own stability tolerance, "
      "max(1e-8 |S|, 1e-10 x the search region's size); see docs/analyses.md).\n")
    w("### Transfer matrix against the dense global-matrix formulation\n")
    rows, worst = [], 0.0
    for entry in sorted(data["dense"], key=lambda e: e["args"][0]):
        r = entry["result"]
        for row in r["rows"]:
            worst = max(worst, row["worst_relative_gap"])
            rows.append([r["stem"], str(r["stations"]), f"{row['speed_rpm']:.0f}", f"{row['tmm_count']}",
                         f"{row['dense_count']}", "yes" if row["complete"] else "NO", f"{row['max_real']:.4g}",
                         f"{row['worst_relative_gap']:.1e}"])
    w("Every bundled rotor at several speeds (configurations 1-3 also inside their unstable range), all roots in "
      "the default search region (fixed-frame whirl below twice the top speed):\n")
    w(_table(["rotor", "stations", "speed (rpm)", "roots (tmm)", "roots (dense)", "certified", "largest λ (1/s)",
              "worst relative gap"], rows))
    w("")
    w(f"Worst relative gap over all: **{worst:.1e}** (the core issue asks for 1e-8).\n")
    w("### Pinned-pinned uniform shaft\n")
    rows = []
    for r in data["pinned"]["result"]["rows"]:
        rows.append([str(r["fields"]), f"{r['omega'][0]:.4f}", f"{r['error_rayleigh'][0]:.2e}", f"{r['error_euler'][0]:.2e}",
                     f"{r['omega'][1]:.4f}", f"{r['error_rayleigh'][1]:.2e}", f"{r['error_euler'][1]:.2e}"])
    w("A 1 m steel shaft of 4 cm diameter on two very stiff supports, shear off, built as a rotor file with "
      "`include_shaft_mass` and refined with `max_field_length`. The lumping carries the rotary inertia of "
      "the shaft, so the model converges to the Rayleigh beam, ω_n = (nπ/L)² sqrt(EI/ρA) / sqrt(1 + (I/A)(nπ/L)²); "
      "the Euler-Bernoulli closed form (nπ/L)² sqrt(EI/ρA) differs from it by that rotary inertia "
      "(5e-4 and 2e-3 here):\n")
    w(_table(["fields", "ω1 (rad/s)", "error vs Rayleigh", "error vs Euler-Bernoulli", "ω2 (rad/s)",
              "error vs Rayleigh", "error vs Euler-Bernoulli"], rows))
    w("")

    # ---- 9. what is left
    w("## 9. Limits of this comparison\n")
    w(LIMITS)
    _render_generator(w, data.get("generator"))
    return "\n".join(out) + "\n"


def _render_study(w: Any, study: dict[str, Any], calibrated_rpm: float) -> None:
    """Section 6, continued: the plausible-range uncertainty of configuration 3's threshold (a study)."""
    names = ", ".join(p["name"].replace("_", " ") for p in study["parameters"])
    w("### The uncertainty band of the reconstructed threshold\n")
    w("The sensitivities above move one unknown at a time by 10 %.  `studies/reconstruction.yaml` moves "
      f"them all at once over their plausible ranges (section 5): {names}, uniform (log-uniform for the "
      f"bearing coefficients), {study['cases']} Latin hypercube cases (seed {study['sampling']['seed']}) of "
      "configuration 3 on a 3 cm mesh (within 10 rpm of the converged thresholds, section 7), each its threshold over "
      f"{study['analysis']['speed_grid_rpm'][0]:.0f}-{study['analysis']['speed_grid_rpm'][-1]:.0f} rpm "
      "(`asymrotor study studies/reconstruction.yaml`, docs/studies.md).  The unknowns that set station "
      "positions or disk inertias (the central disk's width, where the flats sit, the end disks' diameter, "
      "the bearing land) are held at their values: each changes several derived numbers of the rotor file "
      "at once.  The central mass is varied without its inertias, the density without the disks' masses.\n")
    top = study["analysis"]["speed_grid_rpm"][-1]
    stable_share = study["stable_in_range_cases"] / max(1, study["ok"])
    rows = [[f"P{p['percentile']:g}", f"no instability up to {top:.0f} rpm" if p["rpm"] is None else f"{p['rpm']:.0f}"]
            for p in study["threshold_percentiles_rpm"]]
    w(_table(["percentile", "threshold of configuration 3 (rpm)"], rows))
    w("")
    reasons = "; ".join(f"{r['reason']}" + (f" ({r['cases']} cases)" if r["cases"] > 1 else "")
                        for r in study["failure_reasons"])
    them = "it" if study["failed"] == 1 else "them"
    w(f"{study['ok']} of {study['cases']} cases gave a certified answer ({study['failed']} failed, so no verdict is "
      f"claimed for {them}{': ' + reasons if reasons else ''}); "
      f"{study['stable_in_range_cases']} ({100 * stable_share:.0f} %) were stable over the whole range, their threshold "
      "counted above it.  Probability of instability (fraction of the cases with an answer unstable there, Wilson "
      "95 % interval):\n")
    rows = [[f"{r['speed_rpm']:.0f}", f"{r['probability']:.3f}", f"{r['ci_low']:.3f}-{r['ci_high']:.3f}"]
            for r in study["running_speeds"]]
    w(_table(["running speed (rpm)", "probability", "95 % interval"], rows))
    w("")
    noise = 1.0 / math.sqrt(max(1, study["ok"] - 1))
    w(f"Rank correlations (Spearman's rho over the {study['ok']} cases; its standard error for independent "
      f"inputs is about 1/sqrt(n - 1) = {noise:.2f}, so a |rho| below about {2 * noise:.1f} is within sampling noise):\n")
    outputs = {"threshold_speed_rpm": "the threshold speed", "peak_real_per_s": "the peak real part"}
    for entry in study["sensitivities"]:
        if entry["method"] != "spearman":
            continue
        ranked = sorted((r for r in entry["spearman"] if r["rho"] is not None), key=lambda r: -abs(r["rho"]))
        w(f"- with {outputs.get(entry['output'], entry['output'])}: "
          + ", ".join(f"{r['parameter'].replace('_', ' ')} {r['rho']:+.2f}" for r in ranked) + ".\n")
    p5, p50, p95 = (next((p["rpm"] for p in study["threshold_percentiles_rpm"] if p["percentile"] == q), None)
                    for q in (5.0, 50.0, 95.0))
    upper = (f"to {p95:.0f} rpm (P95)" if p95 is not None else
             f"upward, with {100 * stable_share:.0f} % of the cases stable up to {top:.0f} rpm")
    threshold = next((e for e in study["sensitivities"] if e["output"] == "threshold_speed_rpm"), None)
    leader = ""
    if threshold is not None:
        first = max((r for r in threshold["spearman"] if r["rho"] is not None), key=lambda r: abs(r["rho"]))
        leader = (f"; of the unknowns, the {first['parameter'].replace('_', ' ')} moves it most "
                  f"(rank correlation {first['rho']:+.2f})")
    w(f"What the paper states thus pins configuration 3's threshold only from {p5:.0f} rpm (P5) {upper}, "
      f"median {p50:.0f} rpm, against the calibrated rotor's {calibrated_rpm:.0f} rpm and the paper's 8800 rpm "
      f"predicted: the calibration against the paper's results (section 4) is what narrows it{leader}.  "
      "Sobol indices of the same unknowns come from the full-size study, `studies/reconstruction-full.yaml` "
      "(Saltelli's scheme, 2304 cases on the 1 cm mesh; not run for this page).\n")


def _render_generator(w: Any, entry: dict[str, Any] | None) -> None:
    """Section 10: the bundled rotor on anisotropic journal bearings."""
    if entry is None:
        return
    g = entry["result"]
    w("## 10. Anisotropic journal bearings: rotors/generator_journal.yaml\n")
    w("A two-pole generator-like rotor (illustrative proportions, not a particular machine): 3.0 m "
      "bearing span, a slotted body 0.25 m across and 2.2 m long whose principal second moments differ by "
      "6 per cent, about 1080 kg, on two plain cylindrical journal bearings (0.12 m by 0.06 m, 90 µm radial "
      "clearance, 0.018 Pa s oil, 5300 N each) whose eight coefficients follow from the short-bearing "
      "(Ocvirk) theory at every speed. The bearings are strongly anisotropic and cross-coupled, so with the "
      "asymmetric body the equations are periodic in both frames; asymrotor solves them by Hill's method "
      "in the transfer chain (theory.md, section 10).\n")
    w("```sh\nasymrotor threshold rotors/generator_journal.yaml\n```\n")
    ranges = ", ".join(f"{a:.1f} to {b:.0f} rpm" for a, b in g["ranges_rpm"])
    r = g["running"]
    w(f"Threshold {g['threshold_rpm']:.2f} rpm (unstable {ranges}; search "
      f"{'certified complete' if g['complete'] else 'INCOMPLETE'}; {g['threshold_seconds']:.0f} s). "
      "That is oil whip: the least stable mode is the first forward mode, whose whirl frequency stays near "
      "its critical speed of about 2190 rpm while the plain bearings' cross-coupling grows with speed, and "
      "the onset lies near twice that critical, as the classical rule has it. At the 3000 rpm running speed "
      f"of a 50 Hz machine the least stable exponent has a growth rate of {r['real_per_s']:.4g} 1/s "
      f"(principal whirl {r['whirl_hz']:.4g} Hz {r['whirl']}, log decrement {r['log_decrement']:.3g} at that "
      f"frequency; N = {r['harmonics']}). The same rotor with a round body (both second moments "
      f"1.67e-4 m^4) goes unstable at {g['round_threshold_rpm']:.2f} rpm: here the 6 per cent asymmetry "
      "barely moves the whip threshold, and the film damping keeps the asymmetric-shaft band near the first "
      "critical speed closed.\n")
    w("The independent check: the Floquet exponents of the dense model (monodromy over pi/Omega) 1e-4 "
      "either side of the threshold agree with Hill's verdict:\n")
    rows = [[f"{c['speed_rpm']:.3f}", str(c["hill_unstable"]), f"{c['hill_max_real']:.4g}", str(c["harmonics"]),
             str(c["floquet_unstable"]), f"{c['floquet_max_real']:.4g}", f"{c['floquet_seconds']:.0f}"]
            for c in g["checks"]]
    w(_table(["speed (rpm)", "Hill: unstable exponents", "Hill: largest real part (1/s)", "N",
              "Floquet: unstable exponents", "Floquet: largest real part (1/s)", "Floquet time (s)"], rows))
    w("")


TARGET_NOTES = (
    "T1-T3 are the paper's *predicted* thresholds (the observed ones are 50-200 rpm lower). X_heavy and "
    "X_light are the Fig. 6 stabilising diameters. lambda4 and f4 are the least stable root of configuration 4 "
    "and the speed where it peaks (its first critical, synchronous); the paper's -1.65 1/s is a measured value "
    "read from a response curve and 127 Hz follows from it and the two-digit log decrement 0.013 (122-132 Hz), "
    "so their tolerances are wide. The residuals here are on the rotor files' converged mesh.\n"
)

PULL_NOTES = (
    "**Which targets pull against each other.** Three groups of targets pin different parts of the rotor. "
    "(1) The thresholds T1-T3 are essentially the soft-axis first critical speeds of configurations 1-3 "
    "(with damping ratios far below half the asymmetry the instability starts within a few rpm of it), so "
    "they fix the shaft stiffness and the central mass, and are almost independent of the bearings. "
    "(2) How far the threshold falls from configuration 2 to 3 (-700 rpm) and the 127 Hz critical of "
    "configuration 4 fix how much of the rotor's bending flexibility lies in the flats: it must be large, "
    "which pushes the body diameter outside the flats to the top of its range (see the comparison with "
    "a 6.51 cm body below). (3) The two Fig. 6 crossings and the small real part of "
    "configuration 4 fix the bearings' damping in the first bending mode, for both mass distributions; the "
    "ratio of the two (the heavy-end-mass rotor needs about a third of the damping of the light one) fixes "
    "how close the bearings are to the nodes of the mode, which depends on the central mass against the "
    "end masses and on the end masses' geometry (a compact, long end mass has a shorter lever on its "
    "overhang: the calibration takes the end masses' outside diameter near the bottom of its range). "
    "The central mass is thus wanted by two groups; the remaining misses are the compromise "
    "between them. Within one group, configuration 4's real part and its crossing diameter pull slightly "
    "against each other: λ4 = -1.65 1/s needs the crossing a few hundredths of a centimetre above 4.80 cm, "
    "since the peak real part grows by roughly 30 1/s per cm of major diameter there.\n"
)

SENSITIVITY_NOTES = (
    "The thresholds move with everything that sets the first critical speed (stiffness of the shaft, masses, "
    "where the flats sit) and hardly with the bearings; the crossings and configuration 4 move with the "
    "bearing stiffness (a stiffer bearing moves less in the first bending mode and adds less damping) and "
    "with everything that moves the nodes of that mode relative to the bearings (the end-mass geometry, the "
    "central mass, the journal and body diameters). The bearing damping itself matters little: the "
    "calibrated value lies near the optimum, where more damping helps only a little. Young's modulus "
    "and the density of steel are known to about ±3 % and ±0.5 %, so their rows overstate their "
    "uncertainty tenfold; the geometry rows are genuinely unknown.\n"
)

LIMITS = (
    "- The reconstruction is calibrated to the paper's *predicted* values, i.e. to the authors' own model of "
    "the rotor; the paper's observed thresholds are 50-200 rpm lower.\n"
    "- The bearing coefficients are one constant pair for all speeds and all four configurations; the real "
    "bearings' coefficients vary with speed and with the bearing load, which changes with the end mass.\n"
    "- Reference 9 of the paper (rotor and bearing details) was not available; if it becomes available, the "
    "unknowns in section 5 should be replaced by its values and the calibration rerun.\n"
    "- Configuration 4's measured damping is compared through the computed unbalance response (section 1), "
    "but the residual unbalance of the balanced test rotor, and so the exact response curve, is unknown.\n"
    "- The gravity-excited 2x response near half the first critical (the paper's Fig. 9) is not compared here "
    "(`asymrotor response` computes it; the paper gives no numbers to compare with).\n"
)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--render", action="store_true", help="re-render from docs/figures/validation-data.json")
    parser.add_argument("--workers", type=int, default=min(6, os.cpu_count() or 1))
    parser.add_argument("--only", default="", help="recompute only these task kinds (comma-separated) "
                        "and merge them into the stored data, e.g. --only response,modal")
    args = parser.parse_args(argv)
    FIGURES.mkdir(parents=True, exist_ok=True)
    if args.render:
        data = json.loads(DATA_FILE.read_text())
    elif args.only:
        data = json.loads(DATA_FILE.read_text())
        data.update(compute(args.workers, set(args.only.split(","))))
        DATA_FILE.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")
    else:
        data = compute(args.workers)
        DATA_FILE.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")
        print(f"wrote {_rel(DATA_FILE)}")
    REPORT.write_text(render(data))
    print(f"wrote {_rel(REPORT)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""JSON records of the results, for the commands' ``--json`` output.

Each record is a plain dict ready for :func:`to_json`: speeds in rpm, SI
elsewhere, and non-finite numbers as null, since strict JSON has no infinity
or NaN; :func:`to_json` gives deterministic text and refuses NaN and infinity.
"""

from __future__ import annotations

import json
import math
from dataclasses import replace
from typing import Any

import numpy as np

from asymrotor_cli.model.rotor import (
    ANISOTROPY_NAMES,
    COEFFICIENT_NAMES,
    SupportCoefficients,
)
from asymrotor_cli.outputs.formatting import RPM_PER_RAD_S, reference_values

__all__ = [
    "root_record",
    "periodic_root_record",
    "eig_record",
    "floquet_record",
    "threshold_record",
    "sweep_record",
    "response_record",
    "parameter_record",
    "diameter_scan_record",
    "model_record",
    "mode_shapes_record",
    "critical_speeds_record",
    "stability_map_record",
    "to_json",
]


def _finite(value: float | None) -> float | None:
    """JSON has no infinity or NaN: they become null."""
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def root_record(root: Any) -> dict[str, Any]:
    """One root as a JSON-ready dict (non-finite numbers become null)."""
    return {
        "real_per_s": _finite(root.real_per_s),
        "imag_rotating_rad_per_s": _finite(root.imag_rotating_rad_per_s),
        "whirl_frequency_hz": _finite(root.whirl_frequency_hz),
        "whirl": root.whirl,
        "forward_fraction": _finite(root.forward_fraction),
        "log_decrement": _finite(root.log_decrement),
        "damping_ratio": _finite(root.damping_ratio),
    }


def periodic_root_record(root: Any) -> dict[str, Any]:
    """One characteristic exponent of a periodic system (Hill's method) as a JSON-ready dict.

    Besides :func:`root_record`'s fields (whose whirl frequency, log
    decrement and damping ratio refer to the principal frequency): the
    multiplier modulus over the period ``pi / Omega`` and the principal
    harmonic (order n, turning at ``S + 2 i n Omega``) with its energy share.
    """
    record = root_record(root)
    record.update(
        multiplier_modulus=_finite(math.exp(root.real_per_s * math.pi / root.speed)) if root.speed > 0 else None,
        principal_harmonic=int(root.harmonic_order),
        principal_harmonic_share=_finite(root.harmonic_share),
    )
    return record


def eig_record(root_set: Any) -> dict[str, Any]:
    """The roots at one speed, for ``eig --json``.

    A set found by Hill's method (``method == "hill"``) also gives the N of
    its harmonics, the number of exponents its roots stand for, the number
    of unstable ones and the largest growth rate, and each root as
    :func:`periodic_root_record`.
    """
    region = root_set.region
    if root_set.method == "hill":
        from asymrotor_cli.solvers.periodic_roots import exponent_count

        record = eig_record(replace(root_set, method="tmm"))
        unstable = [r.value for r in root_set.unstable]
        record.update(
            method="hill",
            harmonics=root_set.harmonics,
            exponent_count=exponent_count(np.array([r.value for r in root_set.roots]), root_set.speed),
            unstable_count=exponent_count(np.array(unstable, dtype=complex), root_set.speed),
            max_real_per_s=_finite(root_set.max_real),
            roots=[periodic_root_record(r) for r in root_set.roots],
        )
        return record
    return {
        "speed_rpm": root_set.speed * RPM_PER_RAD_S,
        "method": root_set.method,
        "complete": root_set.complete,
        "zero_count": root_set.zero_count,
        "region": None if region is None else {
            "max_imag_rad_per_s": _finite(region.max_imag),
            "min_real_per_s": _finite(region.min_real),
            "max_real_per_s": _finite(region.max_real),
        },
        "warnings": list(root_set.warnings),
        "roots": [root_record(r) for r in root_set.roots],
    }


def floquet_record(result: Any) -> dict[str, Any]:
    """The Floquet exponents at one speed, for ``eig --method floquet --json``.

    Exponents are listed from the least stable down; their imaginary parts
    (rotating-frame frequencies) are defined modulo ``2 Omega``.
    """
    order = np.argsort(-result.exponents.real, kind="stable")
    return {
        "speed_rpm": result.speed * RPM_PER_RAD_S,
        "method": "floquet",
        "period_s": result.period,
        "steps": result.steps,
        "monodromy_error": result.monodromy_error,
        "max_real_per_s": _finite(result.max_real),
        "unstable_count": result.unstable_count,
        "exponents": [
            {
                "real_per_s": _finite(float(result.exponents[i].real)),
                "imag_rot_rad_per_s": float(result.exponents[i].imag),
                "multiplier_modulus": float(abs(result.multipliers[i])),
            }
            for i in order
        ],
    }


def sweep_record(file: str, result: Any) -> dict[str, Any]:
    """One file's sweep, for ``sweep --json``: the verdict, the ranges and every root by speed and mode."""
    return {
        "file": file,
        "method": result.method,
        "stable": result.stable,
        "verdict_certified": result.verdict_certified,
        "complete": result.complete,
        "unstable_ranges_rpm": [[_finite(r.start_rpm), _finite(r.end_rpm)] for r in result.unstable_ranges],
        "speeds_rpm": [float(s) * RPM_PER_RAD_S for s in result.speeds],
        "roots": [{"speed_rpm": float(speed) * RPM_PER_RAD_S, "mode": int(mode), **root_record(root)}
                  for speed, mode, root in result.mode_rows()],
        "warnings": list(result.warnings),
    }


def response_record(file: str, result: Any) -> dict[str, Any]:
    """One file's forced response, for ``response --json``: per station the amplitudes [m] and phases [deg]
    of the 1x and 2x whirl and the sag, speed by speed (null where no steady state exists)."""
    def column(values: Any) -> list[float | None]:
        return [_finite(v) for v in np.asarray(values, dtype=float)]

    stations = []
    for j, name in enumerate(result.station_names):
        stations.append({
            "name": name,
            "synchronous_amplitude_m": column(result.synchronous_amplitude[:, j]),
            "synchronous_phase_deg": column(result.synchronous_phase_deg[:, j]),
            "twice_amplitude_m": column(result.twice_amplitude[:, j]),
            "twice_phase_deg": column(result.twice_phase_deg[:, j]),
            "sag_m": column(np.abs(result.sag[:, j])),
        })
    return {
        "file": file,
        "speeds_rpm": [float(s) * RPM_PER_RAD_S for s in result.speeds],
        "steady_state": list(result.steady),
        "unstable_ranges_rpm": [[_finite(r.start_rpm), _finite(r.end_rpm)] for r in result.unstable_ranges],
        "gravity_m_per_s2": result.gravity,
        "complete": result.complete,
        "stations": stations,
        "warnings": list(result.warnings),
    }


def threshold_record(file: str, result: Any, reference: Any = None) -> dict[str, Any]:
    """One file's threshold result, for ``threshold --json``."""
    predicted, observed, stable, ref_source = reference_values(reference)
    return {
        "file": file,
        "stable": result.stable,
        "threshold_speed_rpm": _finite(result.threshold_speed_rpm),
        "threshold_located": result.threshold_located,
        "unstable_ranges_rpm": [[_finite(r.start_rpm), _finite(r.end_rpm)] for r in result.unstable_ranges],
        "peak_real_per_s": _finite(result.peak_real),
        "peak_speed_rpm": _finite(result.peak_speed_rpm),
        "complete": result.complete,
        "warnings": list(result.warnings),
        "reference": {
            "predicted_threshold_rpm": _finite(predicted),
            "observed_threshold_rpm": _finite(observed),
            "stable": stable,
            "source": ref_source,
        },
    }


def parameter_record(result: Any, unit: str, scale: float) -> dict[str, Any]:
    """The parameter threshold, for ``threshold --param --json``.

    ``threshold_value`` is in ``unit`` (the unit of ``--from``), and
    ``threshold_value_si`` in SI.
    """
    value = result.threshold_value
    return {
        "param": result.path,
        "threshold_value": None if value is None else _finite(value / scale),
        "unit": unit,
        "threshold_value_si": _finite(value),
        "crossings_si": [_finite(v) for v in result.crossings],
        "complete": result.complete,
        "warnings": list(result.warnings),
        "curve": [
            {"value": _finite(v / scale), "value_si": _finite(v), "peak_real_per_s": _finite(p),
             "peak_speed_rpm": _finite(s * RPM_PER_RAD_S)}
            for v, p, s in zip(result.values, result.peak_reals, result.peak_speeds)
        ],
    }


def diameter_scan_record(result: Any) -> dict[str, Any]:
    """The diameter scan, for ``diameter-scan --json``: diameters in m, speeds in rpm."""
    stabilising = result.stabilising_diameter
    return {
        "sections": list(result.sections),
        "stabilising_diameter_m": _finite(stabilising),
        "crossings_m": [_finite(d) for d in result.crossings],
        "complete": result.complete,
        "warnings": list(result.warnings),
        "points": [
            {
                "major_diameter_m": _finite(p.major_diameter),
                "stable": p.threshold.stable,
                "peak_real_per_s": _finite(p.peak_real),
                "peak_speed_rpm": _finite(p.peak_speed * RPM_PER_RAD_S),
                "unstable_ranges_rpm": [[_finite(r.start_rpm), _finite(r.end_rpm)]
                                        for r in p.threshold.unstable_ranges],
            }
            for p in result.points
        ],
    }


def model_record(model: Any, speed: float) -> dict[str, Any]:
    """The resolved lumped model at a speed, for ``model --json`` (issue 2's shape).

    Support coefficients are summed per station, the translational ones as
    the fixed-frame 2x2 matrices (``F_x = -(k_xx x + k_xy y)``,
    ``F_y = -(k_yx x + k_yy y)``, damping likewise with velocities; for an
    isotropic support ``k_yy = k_xx`` and ``k_yx = -k_xy``); ``kappa`` is null
    where shear deformation is switched off (infinite shear coefficient).
    """
    coefficients = model.support_coefficients(speed)
    anisotropy = model.support_anisotropy(speed)
    stations = []
    for station, c, a in zip(model.stations, coefficients, anisotropy):
        summed = SupportCoefficients(**dict(zip((*COEFFICIENT_NAMES, *ANISOTROPY_NAMES), map(float, (*c, *a)))))
        stiffness, damping = summed.stiffness_matrix, summed.damping_matrix
        stations.append({
            "name": station.name,
            "z_m": station.axial_position,
            "mass_kg": station.mass,
            "Jt_kg_m2": station.transverse_inertia,
            "Jp_kg_m2": station.polar_inertia,
            "kxx_N_per_m": float(stiffness[0, 0]),
            "kxy_N_per_m": float(stiffness[0, 1]),
            "kyx_N_per_m": float(stiffness[1, 0]),
            "kyy_N_per_m": float(stiffness[1, 1]),
            "cxx_N_s_per_m": float(damping[0, 0]),
            "cxy_N_s_per_m": float(damping[0, 1]),
            "cyx_N_s_per_m": float(damping[1, 0]),
            "cyy_N_s_per_m": float(damping[1, 1]),
            "kaa_N_m_per_rad": float(c[4]),
            "kab_N_m_per_rad": float(c[5]),
            "caa_N_m_s_per_rad": float(c[6]),
            "cab_N_m_s_per_rad": float(c[7]),
        })
    fields = [
        {
            "length_m": f.length,
            "E_Pa": f.elastic_modulus,
            "G_Pa": f.shear_modulus,
            "area_m2": f.area,
            "I_xi_m4": f.second_moment_xi,
            "I_eta_m4": f.second_moment_eta,
            "kappa": _finite(f.shear_coefficient),
            "angle_rad": f.principal_angle,
            "section": f.name,
        }
        for f in model.fields
    ]
    from asymrotor_cli.solvers.transfer import planned_chain

    chain, reason = planned_chain()
    if model.has_anisotropic_supports():
        chain, reason = "none", ("a support is anisotropic: the equations are periodic in the rotating frame, "
                                 "and the time-invariant transfer chain does not apply")
    return {
        "name": model.name,
        "speed_rpm": speed * RPM_PER_RAD_S,
        "transfer_chain": chain,
        "transfer_chain_reason": reason,
        "stations": stations,
        "fields": fields,
        "supports": [
            {"name": s.name, "station": s.station_index, "speed_dependent": len(s.speeds) > 1 or s.coefficient_model is not None,
             "anisotropic": s.anisotropic}
            for s in model.supports
        ],
    }


def mode_shapes_record(result: Any) -> dict[str, Any]:
    """The least stable modes at one speed with their shapes, for ``modes --json``.

    Each mode: its root (:func:`root_record`) and, per station, the
    normalised amplitudes and phases [deg] in the rotor-fixed xi and eta
    planes, the slopes' amplitudes [rad per metre of the largest
    translation] and the forward share.
    """
    record = eig_record(result.root_set)
    del record["roots"]
    record["root_count"] = len(result.root_set.roots)
    modes = []
    for mode in result.modes:
        stations = []
        for station, amplitude, phase, slope, share in zip(result.model.stations, mode.amplitudes,
                                                           mode.phases_deg, mode.slopes, mode.forward_shares):
            stations.append({
                "name": station.name,
                "z_m": float(station.axial_position),
                "xi_amplitude": float(amplitude[0]),
                "xi_phase_deg": float(phase[0]),
                "eta_amplitude": float(amplitude[1]),
                "eta_phase_deg": float(phase[1]),
                "xi_slope_amplitude_per_m": float(abs(slope[0])),
                "eta_slope_amplitude_per_m": float(abs(slope[1])),
                "forward_share": _finite(share),
            })
        modes.append({**root_record(mode.root), "stations": stations})
    record["modes"] = modes
    return record


def critical_speeds_record(table: Any) -> dict[str, Any]:
    """The critical-speed table, for ``critical --json`` (speeds in rpm, margins in per cent)."""
    operating = table.operating_range
    rows = []
    for row in table.rows:
        half = row.half_power_speeds
        rows.append({
            "order": row.undamped.order,
            "undamped_rpm": row.undamped.speed_rpm,
            "multiplicity": row.undamped.multiplicity,
            "excitation_station": row.excitation_station,
            "damped_rpm": None if row.peak_speed is None else row.peak_speed * RPM_PER_RAD_S,
            "amplification_factor": _finite(row.amplification_factor),
            "half_power_rpm": None if half is None else [half[0] * RPM_PER_RAD_S, half[1] * RPM_PER_RAD_S],
            "peak_amplitude_m": _finite(row.peak_amplitude),
            "required_margin_percent": _finite(row.required_margin),
            "actual_margin_percent": _finite(row.actual_margin),
            "meets_api_617": row.meets_margin,
            "note": row.note,
        })
    return {
        "speed_range_rpm": [table.speed_range[0] * RPM_PER_RAD_S, table.speed_range[1] * RPM_PER_RAD_S],
        "operating_range_rpm": None if operating is None else [operating[0] * RPM_PER_RAD_S,
                                                               operating[1] * RPM_PER_RAD_S],
        "orders": list(table.orders),
        "critical_speeds": rows,
    }


def stability_map_record(result: Any) -> dict[str, Any]:
    """The stability map, for ``map --json``: axes in SI, grids as nested lists (rows: y), boundary points."""
    def grid(values: Any) -> list[list[float | None]]:
        return [[_finite(v) for v in row] for row in np.asarray(values, dtype=float)]

    return {
        "x_paths": list(result.x_paths),
        "y_paths": list(result.y_paths),
        "x_values_si": [float(v) for v in result.x_values],
        "y_values_si": [float(v) for v in result.y_values],
        "peak_real_per_s": grid(result.peak_reals),
        "peak_speed_rpm": grid(np.asarray(result.peak_speeds, dtype=float) * RPM_PER_RAD_S),
        "least_log_decrement": grid(result.least_log_decrements),
        "stable": [list(row) for row in result.stable],
        "boundary_si": [list(point) for point in result.row_crossings()],
        "complete": result.complete,
        "warnings": list(result.warnings),
    }


def to_json(data: Any) -> str:
    """Deterministic JSON text (strict: NaN and infinity are refused)."""
    return json.dumps(data, indent=2, allow_nan=False) + "\n"

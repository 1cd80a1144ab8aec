"""The analyses' CSV tables: sweep, threshold, diameter scan and parameter threshold.

Tables are deterministic: no timestamps, floats formatted with
:data:`~asymrotor_cli.outputs.formatting.FLOAT_FORMAT`, ``\\n`` line ends, rows
in a fixed order.  The same input gives byte-identical files.  A short header
of ``#`` lines (:func:`~asymrotor_cli.outputs.formatting.header_lines`) records the
tool version, the rotor file (its name, never its directory) and SHA-256, the
method and the speed grid.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable, Sequence
from typing import Any

from asymrotor_cli.outputs.formatting import (
    RPM_PER_RAD_S,
    RotorSource,
    format_float,
    header_lines,
    in_rpm,
    reference_values,
    table_cell,
    tolerance_text,
    warning_lines,
)

__all__ = [
    "SWEEP_COLUMNS",
    "THRESHOLD_COLUMNS",
    "DIAMETER_SCAN_COLUMNS",
    "PARAMETER_COLUMNS",
    "sweep_csv",
    "threshold_csv",
    "diameter_scan_csv",
    "parameter_csv",
    "MODE_SHAPE_COLUMNS",
    "mode_shapes_csv",
    "CRITICAL_SPEED_COLUMNS",
    "critical_speeds_csv",
    "critical_map_csv",
    "STABILITY_MAP_COLUMNS",
    "stability_map_csv",
]

SWEEP_COLUMNS = (
    "speed_rpm",
    "mode",
    "real_per_s",
    "imag_rotating_rad_per_s",
    "whirl_frequency_hz",
    "whirl",
    "log_decrement",
    "damping_ratio",
    "forward_fraction",
    "complete",
)
#: Columns a sweep of a periodic system (Hill's method) adds after :data:`SWEEP_COLUMNS`.
PERIODIC_COLUMNS = ("multiplier_modulus", "principal_harmonic", "principal_harmonic_share", "harmonics")
PERIODIC_NOTE = (
    "periodic system (anisotropic supports), Hill's method: whirl_frequency_hz, whirl, log_decrement and "
    "damping_ratio refer to the principal frequency (the dominant whirl component of the principal harmonic, "
    "which turns at S + 2 i n Omega); multiplier_modulus = exp(real pi / Omega); harmonics = N"
)
THRESHOLD_COLUMNS = (
    "file",
    "stable",
    "threshold_speed_rpm",
    "threshold_located",
    "reference_predicted_threshold_rpm",
    "reference_observed_threshold_rpm",
    "reference_stable",
    "unstable_ranges_rpm",
    "peak_real_per_s",
    "peak_speed_rpm",
    "peak_whirl_frequency_hz",
    "peak_log_decrement",
    "complete",
    "method",
    "from_rpm",
    "to_rpm",
    "count",
    "sha256",
    "reference_source",
)
DIAMETER_SCAN_COLUMNS = (
    "major_diameter_m",
    "peak_real_per_s",
    "peak_speed_rpm",
    "unstable_from_rpm",
    "unstable_to_rpm",
    "unstable_ranges_rpm",
    "complete",
)
PARAMETER_COLUMNS = ("value_si", "value", "peak_real_per_s", "peak_speed_rpm")
CRITICAL_SPEED_COLUMNS = (
    "order",
    "undamped_rpm",
    "multiplicity",
    "excitation_station",
    "damped_rpm",
    "amplification_factor",
    "half_power_low_rpm",
    "half_power_high_rpm",
    "peak_amplitude_m",
    "required_margin_percent",
    "actual_margin_percent",
    "meets_api_617",
    "note",
)
STABILITY_MAP_COLUMNS = (
    "x_value",
    "y_value",
    "x_value_si",
    "y_value_si",
    "peak_real_per_s",
    "peak_speed_rpm",
    "least_log_decrement",
    "stable",
)
MODE_SHAPE_COLUMNS = (
    "mode",
    "whirl_frequency_hz",
    "whirl",
    "log_decrement",
    "real_per_s",
    "imag_rotating_rad_per_s",
    "station",
    "z_m",
    "xi_amplitude",
    "xi_phase_deg",
    "eta_amplitude",
    "eta_phase_deg",
    "forward_share",
)


def _ranges_text(ranges: Iterable[Any]) -> str:
    """Unstable ranges as ``from..to`` [rpm], ``;``-separated."""
    return ";".join(f"{format_float(r.start_rpm)}..{format_float(r.end_rpm)}" for r in ranges)


def _table(header: Sequence[str], columns: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    buffer = io.StringIO()
    for line in header:
        buffer.write(f"# {_one_line(line)}\n")
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow([table_cell(v) for v in row])
    return buffer.getvalue()


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


# --------------------------------------------------------------------------
# tables
# --------------------------------------------------------------------------


def sweep_csv(result: Any, source: RotorSource) -> str:
    """The sweep table, one row per speed and root, rows of a speed by mode.

    Parameters
    ----------
    result : SweepResult
        The sweep.
    source : RotorSource
        The rotor file.
    """
    periodic = any(rs.method == "hill" for rs in result.root_sets)
    header = header_lines(
        "sweep",
        source,
        result.method,
        result.speeds,
        [
            f"search region: whirl frequency below {format_float(result.frequency_factor)} x top speed",
            f"unstable when real part > {tolerance_text(result.real_tolerance)}",
            "unstable ranges [rpm] (ends interpolated): " + (_ranges_text(result.unstable_ranges) or "none"),
            *([PERIODIC_NOTE] if periodic else []),
            "log_decrement = -2 pi real / |whirl frequency|; damping_ratio = -real / |S_fixed|",
            *warning_lines(result.warnings, result.complete),
        ],
    )
    complete = {s: rs.complete for s, rs in zip(result.speeds, result.root_sets)}
    rows = [
        [
            speed * RPM_PER_RAD_S,
            mode,
            root.real_per_s,
            root.imag_rotating_rad_per_s,
            root.whirl_frequency_hz,
            root.whirl,
            root.log_decrement,
            root.damping_ratio,
            root.forward_fraction,
            complete[speed],
        ]
        for speed, mode, root in result.mode_rows()
    ]
    if not periodic:
        return _table(header, SWEEP_COLUMNS, rows)
    # a periodic system (anisotropic supports): what Hill's method adds, per root
    harmonics = {s: rs.harmonics for s, rs in zip(result.speeds, result.root_sets)}
    for row, (speed, _, root) in zip(rows, result.mode_rows()):
        # at standstill nothing is periodic (the dense formulation's exact roots): no multiplier, no N
        modulus = math.exp(root.real_per_s * math.pi / speed) if speed > 0 else None
        row += [modulus, root.harmonic_order if speed > 0 else None, root.harmonic_share if speed > 0 else None,
                harmonics[speed]]
    return _table(header, (*SWEEP_COLUMNS, *PERIODIC_COLUMNS), rows)


def _threshold_row(source: RotorSource, result: Any, reference: Any) -> list[Any]:
    predicted, observed, stable, ref_source = reference_values(reference)
    root = result.peak_root
    speeds = result.sweep.speeds
    return [
        source.name,
        result.stable,
        result.threshold_speed_rpm,
        result.threshold_located if result.unstable_ranges else None,
        predicted,
        observed,
        stable,
        _ranges_text(result.unstable_ranges),
        result.peak_real,
        result.peak_speed_rpm,
        None if root is None else root.whirl_frequency_hz,
        None if root is None else root.log_decrement,
        result.complete,
        result.sweep.method,
        speeds[0] * RPM_PER_RAD_S,
        speeds[-1] * RPM_PER_RAD_S,
        len(speeds),
        source.sha256,
        ref_source,
    ]


def threshold_csv(entries: Sequence[tuple[RotorSource, Any, Any]]) -> str:
    """The threshold table, one row per rotor file.

    Parameters
    ----------
    entries : sequence of (RotorSource, ThresholdResult, Reference or None)
        One per rotor file, in the order given on the command line.
    """
    extra = [f"rotor: {s.file_name} sha256: {s.sha256}" for s, _, _ in entries]
    extra.append("stable: true, false, or empty when no instability was found but the search was incomplete")
    for source, result, _ in entries:
        extra.extend(f"{source.file_name}: warning: {w}" for w in result.warnings)
    header = header_lines("threshold", None, None, None, extra)
    rows = (_threshold_row(s, r, ref) for s, r, ref in entries)
    return _table(header, THRESHOLD_COLUMNS, rows)


def diameter_scan_csv(result: Any, source: RotorSource, method: str) -> str:
    """The diameter-scan table, one row per major diameter, in scan order.

    Parameters
    ----------
    result : DiameterScanResult
        The scan.
    source : RotorSource
        The rotor file.
    method : str
        Root-search method.
    """
    speeds = result.points[0].threshold.sweep.speeds if result.points else None
    crossings = ", ".join(format_float(d) for d in result.crossings) or "none in the scanned range"
    header = header_lines(
        "diameter-scan",
        source,
        method,
        speeds,
        [
            f"sections: {', '.join(result.sections)} (major diameter varied, across-flats kept)",
            f"stabilising diameter (peak real part = 0) [m]: {crossings}",
            f"unstable when real part > {tolerance_text(result.real_tolerance)}",
            *warning_lines(result.warnings, result.complete),
        ],
    )
    rows = (
        (
            p.major_diameter,
            p.peak_real,
            p.peak_speed * RPM_PER_RAD_S,
            in_rpm(p.unstable_from),
            in_rpm(p.unstable_to),
            _ranges_text(p.threshold.unstable_ranges),
            p.threshold.complete,
        )
        for p in result.points
    )
    return _table(header, DIAMETER_SCAN_COLUMNS, rows)


def parameter_csv(result: Any, source: RotorSource, method: str, unit: str, scale: float,
                  speeds: Sequence[float]) -> str:
    """The parameter-threshold curve (Fig. 10), one row per parameter value.

    Parameters
    ----------
    result : ParameterThresholdResult
        The curve.
    source : RotorSource
        The rotor file.
    method : str
        Root-search method.
    unit : str
        Unit the user gave the parameter in ("" for SI).
    scale : float
        SI value of one ``unit``.
    speeds : sequence of float
        The speed grid [rad/s].
    """
    threshold = result.threshold_value
    header = header_lines(
        "threshold --param",
        source,
        method,
        speeds,
        [
            f"param: {result.path} unit: {unit or 'SI'}",
            "threshold value (peak real part = 0): "
            + ("none in the interval" if threshold is None else
               f"{format_float(threshold / scale)} {unit or 'SI'} = {format_float(threshold)} SI"),
            *warning_lines(result.warnings, result.complete),
        ],
    )
    rows = (
        (v, v / scale, peak, speed * RPM_PER_RAD_S)
        for v, peak, speed in zip(result.values, result.peak_reals, result.peak_speeds)
    )
    return _table(header, PARAMETER_COLUMNS, rows)


def mode_shapes_csv(result: Any, source: RotorSource) -> str:
    """The mode-shape table: one row per mode and station, least stable mode first.

    Parameters
    ----------
    result : ModeShapeResult
        The modes at one speed.
    source : RotorSource
        The rotor file.
    """
    root_set = result.root_set
    header = header_lines(
        "modes",
        source,
        result.method,
        [result.speed],
        [
            f"modes: the {len(result.modes)} least stable of {len(root_set.roots)} roots (smallest log decrement "
            f"first; neutral roots count as 0, then lowest frequency); search region |Im S| <= "
            f"{format_float(root_set.region.max_imag)} rad/s",
            "xi, eta: rotor-fixed axes turning with the shaft (a section's principal axis 1 lies at its "
            "principal angle from xi); motion xi(t) = amplitude cos(omega' t + phase) exp(real t), likewise eta",
            "normalised: the largest amplitude is 1 with phase 0; forward_share: share of the station's "
            "fixed-frame motion whirling forward",
            *(f"mode {k}: a root of multiplicity {m.multiplicity}: any combination of its shapes is one too; "
              "this is one of them" for k, m in enumerate(result.modes, start=1) if m.multiplicity > 1),
            *warning_lines(result.warnings, result.complete),
        ],
    )
    rows = []
    stations = result.model.stations
    for number, mode in enumerate(result.modes, start=1):
        root = mode.root
        for station, amplitude, phase, share in zip(stations, mode.amplitudes, mode.phases_deg,
                                                    mode.forward_shares):
            rows.append([number, root.whirl_frequency_hz, root.whirl, root.log_decrement, root.real_per_s,
                         root.imag_rotating_rad_per_s, station.name, station.axial_position, float(amplitude[0]),
                         float(phase[0]), float(amplitude[1]), float(phase[1]), float(share)])
    return _table(header, MODE_SHAPE_COLUMNS, rows)


def critical_speeds_csv(table: Any, source: RotorSource) -> str:
    """The critical-speed table: one row per undamped critical speed in the range, by speed.

    Parameters
    ----------
    table : CriticalSpeedTable
        The critical speeds.
    source : RotorSource
        The rotor file.
    """
    from asymrotor_cli.analyses.critical_speeds import TEST_UNBALANCE

    operating = table.operating_range
    header = header_lines(
        "critical",
        source,
        None,
        None,
        [
            f"speed range: {format_float(table.speed_range[0] * RPM_PER_RAD_S)} to "
            f"{format_float(table.speed_range[1] * RPM_PER_RAD_S)} rpm",
            "operating range: " + ("not given (no separation margins)" if operating is None else
                                   f"{format_float(operating[0] * RPM_PER_RAD_S)} to "
                                   f"{format_float(operating[1] * RPM_PER_RAD_S)} rpm"),
            "undamped: supports reduced to their direct stiffness (no damping, no cross-coupling); order 1: "
            "forward whirl at the running speed, order 2: at twice it (gravity on an asymmetric shaft)",
            f"damped: peak of the 1x response to {format_float(TEST_UNBALANCE)} kg m of unbalance at the "
            "excitation station (where the undamped mode moves most), or of the 2x response to the rotor's "
            "weight, read there; amplification_factor = damped / (half_power_high - half_power_low) (API 684)",
            "required_margin_percent (API 617): none for AF < 2.5; below the operating range "
            "min(16, 17 (1 - 1/(AF - 1.5))), above it min(26, 10 + 17 (1 - 1/(AF - 1.5)))",
        ],
    )
    rows = (
        (
            row.undamped.order,
            row.undamped.speed_rpm,
            row.undamped.multiplicity,
            row.excitation_station,
            in_rpm(row.peak_speed),
            row.amplification_factor,
            None if row.half_power_speeds is None else row.half_power_speeds[0] * RPM_PER_RAD_S,
            None if row.half_power_speeds is None else row.half_power_speeds[1] * RPM_PER_RAD_S,
            row.peak_amplitude,
            row.required_margin,
            row.actual_margin,
            row.meets_margin,
            row.note,
        )
        for row in table.rows
    )
    return _table(header, CRITICAL_SPEED_COLUMNS, rows)


def critical_map_csv(result: Any, source: RotorSource) -> str:
    """The undamped critical-speed map: one row per support stiffness, the critical speeds by speed.

    Parameters
    ----------
    result : CriticalSpeedMap
        The map.
    source : RotorSource
        The rotor file.
    """
    header = header_lines(
        "critical --map",
        source,
        None,
        None,
        [
            "every support's direct stiffness set to support_stiffness_N_per_m (angular stiffness kept; no "
            "damping, no cross-coupling); undamped 1x critical speeds up to "
            f"{format_float(result.top_speed * RPM_PER_RAD_S)} rpm, by speed",
            "supports' own stiffness [N/m]: " + ", ".join(f"{name} {format_float(k)}" for name, k in result.bundled),
        ],
    )
    columns = ("support_stiffness_N_per_m", *(f"critical_{k + 1}_rpm" for k in range(result.speeds.shape[1])))
    rows = (
        (float(k), *(None if not math.isfinite(v) else float(v) * RPM_PER_RAD_S for v in row))
        for k, row in zip(result.stiffnesses, result.speeds)
    )
    return _table(header, columns, rows)


def stability_map_csv(result: Any, source: RotorSource, method: str, speeds: Sequence[float],
                      x_unit: tuple[str, float], y_unit: tuple[str, float]) -> str:
    """The stability map, one row per grid point (x fastest).

    Parameters
    ----------
    result : StabilityMapResult
        The map.
    source : RotorSource
        The rotor file.
    method : str
        Root-search method.
    speeds : sequence of float
        The speed grid [rad/s].
    x_unit, y_unit : tuple of (str, float)
        Each axis' unit and the SI value of one of it.
    """
    crossings = "; ".join(f"({format_float(x / x_unit[1])}, {format_float(y / y_unit[1])})"
                          for x, y in result.row_crossings())
    header = header_lines(
        "map",
        source,
        method,
        speeds,
        [
            f"x: {', '.join(result.x_paths)} (moved together) unit: {x_unit[0]}",
            f"y: {', '.join(result.y_paths)} (moved together) unit: {y_unit[0]}",
            "stability boundary along each row (peak real part = 0, linear between points): "
            + (crossings or "none on the grid"),
            "stable: true, false, or empty when undecided (a root search incomplete)",
            *warning_lines(result.warnings, result.complete),
        ],
    )
    rows = []
    for i, y in enumerate(result.y_values):
        for j, x in enumerate(result.x_values):
            rows.append([float(x) / x_unit[1], float(y) / y_unit[1], float(x), float(y),
                         float(result.peak_reals[i, j]), float(result.peak_speeds[i, j]) * RPM_PER_RAD_S,
                         float(result.least_log_decrements[i, j]), result.stable[i, j]])
    return _table(header, STABILITY_MAP_COLUMNS, rows)

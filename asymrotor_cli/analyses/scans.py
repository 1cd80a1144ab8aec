"""Parameter and diameter scans: where a rotor-file parameter makes the rotor stable.

Each point of a scan rebuilds the rotor from its file data with one numeric
parameter changed (:func:`asymrotor_cli.rotorfile.parameters.set_parameter` and
:func:`~asymrotor_cli.rotorfile.assembly.model_from_data`) and runs
:func:`asymrotor_cli.analyses.stability.threshold` over the speed range.  The value
where the peak real part crosses zero is located with
:func:`scipy.optimize.brentq` over the parameter, between the curve points
where its sign changes.

Curve points are independent, so they can be computed by several worker
processes (``workers``).  They are taken in fixed chunks of
:data:`~asymrotor_cli.analyses.scan_points.SCAN_CHUNK` consecutive values, each chunk in order with every model
starting its root search from the previous model's roots; the chunking does
not depend on the number of workers, so neither do the results.

Pure numerics: no printing, no plotting, no files.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from asymrotor_cli.analyses.scan_crossings import (
    ParameterCrossings,
    incomplete_notes,
    result_margins,
)
from asymrotor_cli.analyses.scan_points import ModelBuilder, ScanOptions, analyse_values
from asymrotor_cli.analyses.scan_results import (
    DiameterPoint,
    DiameterScanResult,
    ParameterThresholdResult,
)
from asymrotor_cli.analyses.speed_grids import ProgressCallback, scan_speed_grid
from asymrotor_cli.errors import OptionError
from asymrotor_cli.model.rotor import RotorModel
from asymrotor_cli.solvers.blas_threads import one_blas_thread

__all__ = [
    "parameter_threshold",
    "diameter_scan",
    "flats_sections",
    "scan_options",
    "check_interval",
]


def scan_options(model: RotorModel, speeds: Any, method: str, frequency_factor: float | None,
                 real_tolerance: float | None) -> ScanOptions:
    """What every analysis of a scan shares: the speed grid (the scan grid of ``model`` if None) and the search."""
    from asymrotor_cli.analyses.speed_grids import validated_speeds

    if method not in ("tmm", "dense", "floquet"):
        raise OptionError(f"method must be 'tmm', 'dense' or 'floquet', got {method!r}")
    grid = scan_speed_grid(model) if speeds is None else validated_speeds(speeds, minimum=2)
    tolerance = None if real_tolerance is None else float(real_tolerance)
    return ScanOptions(tuple(float(s) for s in grid), method, frequency_factor, tolerance)


# --------------------------------------------------------------------------
# public scans
# --------------------------------------------------------------------------


@one_blas_thread
def parameter_threshold(
    raw_data: Mapping[str, Any],
    source: str,
    path: str | Sequence[str],
    value_from: float,
    value_to: float,
    speeds: Sequence[float] | np.ndarray | None = None,
    *,
    count: int = 21,
    method: str = "tmm",
    frequency_factor: float | None = None,
    real_tolerance: float | None = None,
    workers: int = 1,
    progress: ProgressCallback | None = None,
) -> ParameterThresholdResult:
    """Value of a rotor-file parameter at which the peak real part reaches zero.

    Parameters
    ----------
    raw_data : mapping
        The rotor file's data as read (``RotorDocument.data``).
    source : str
        Name of the rotor file, for error messages.
    path : str or sequence of str
        Parameter path, e.g. ``supports.dashpot.damping`` (see
        :func:`asymrotor_cli.rotorfile.parameters.parse_parameter_path`), or
        several paths that take the same value together (both bearings'
        damping).
    value_from, value_to : float
        Ends of the parameter interval, in the SI unit of the parameter.
    speeds : sequence of float or None
        Speed grid [rad/s]; None takes :func:`asymrotor_cli.analyses.speed_grids.scan_speed_grid`
        of the unmodified rotor.
    count : int
        Number of parameter values on the curve (at least 2).
    method, frequency_factor, real_tolerance
        As for :func:`asymrotor_cli.analyses.stability.sweep`.
    workers : int
        Worker processes for the curve (1: this process only).
    progress : callable or None
        ``progress(done, total)`` over the curve values.

    Returns
    -------
    ParameterThresholdResult
        The curve of peak real part against the parameter (the paper's
        Fig. 10) and every crossing of zero, located by brentq over the
        parameter to a relative :data:`~asymrotor_cli.analyses.scan_crossings.PARAMETER_RTOL`.
    """
    from asymrotor_cli.rotorfile.assembly import model_from_data
    from asymrotor_cli.rotorfile.parameters import get_parameter

    check_interval("parameter", value_from, value_to, count)
    paths = (path,) if isinstance(path, str) else tuple(dict.fromkeys(path))
    if not paths:
        raise OptionError("a parameter threshold needs at least one parameter path")
    for each in paths:
        get_parameter(raw_data, each)  # a bad path fails here, before any work
    label = " + ".join(paths)
    builder = ModelBuilder(raw_data, source, paths)
    for end in (value_from, value_to):
        builder(end)  # so does a value the rotor file cannot take
    options = scan_options(model_from_data(dict(raw_data), source), speeds, method,
                                frequency_factor, real_tolerance)
    values = np.linspace(float(value_from), float(value_to), int(count))
    results = analyse_values(builder, options, values, False, workers, progress)
    crossings = ParameterCrossings(builder, options, values, results)
    margins = result_margins(results, options.real_tolerance)
    found = crossings.between_sign_changes(values, margins)
    notes = incomplete_notes(lambda v: f"{label} = {v:.6g}", values, results) + crossings.warnings
    return ParameterThresholdResult(
        path=label,
        values=tuple(float(v) for v in values),
        peak_reals=tuple(r.peak_real for r in results),
        peak_speeds=tuple(r.peak_speed for r in results),
        crossings=found,
        real_tolerance=options.real_tolerance,
        complete=all(r.complete for r in results) and not crossings.warnings,
        warnings=tuple(dict.fromkeys(notes)),
        margins=tuple(margins),
        paths=paths,
    )


def check_interval(what: str, start: float, stop: float, count: int) -> None:
    """Refuse a scan interval that is not finite, is empty, or has fewer than 2 values."""
    if not (math.isfinite(start) and math.isfinite(stop)):
        raise OptionError(f"{what} interval must be finite, got {start!r} to {stop!r}")
    if start == stop:
        raise OptionError(f"{what} interval is empty: from and to are both {start!r}")
    if int(count) != count or count < 2:
        raise OptionError(f"number of {what} values must be an integer of at least 2, got {count!r}")


def flats_sections(raw_data: Mapping[str, Any]) -> dict[str, int]:
    """Sections of rotor-file data whose shape is a circle with flats.

    Parameters
    ----------
    raw_data : mapping
        The rotor file's data as read.

    Returns
    -------
    dict
        Section label (its ``name``, else ``FROM_to_TO``) -> index in
        ``sections``, in file order.
    """
    found: dict[str, int] = {}
    sections = raw_data.get("sections") if isinstance(raw_data, Mapping) else None
    for index, section in enumerate(sections if isinstance(sections, list) else []):
        shape = section.get("shape") if isinstance(section, Mapping) else None
        if isinstance(shape, Mapping) and shape.get("type") == "flats":
            label = section.get("name") or f"{section.get('from')}_to_{section.get('to')}"
            found[str(label)] = index
    return found


@one_blas_thread
def diameter_scan(
    raw_data: Mapping[str, Any],
    source: str,
    sections: Sequence[str] | None,
    diameters: Sequence[float] | np.ndarray,
    speeds: Sequence[float] | np.ndarray | None = None,
    *,
    method: str = "tmm",
    frequency_factor: float | None = None,
    real_tolerance: float | None = None,
    workers: int = 1,
    progress: ProgressCallback | None = None,
) -> DiameterScanResult:
    """Peak real part and unstable range against the major diameter of the flats.

    Parameters
    ----------
    raw_data : mapping
        The rotor file's data as read.
    source : str
        Name of the rotor file, for error messages.
    sections : sequence of str or None
        Names of the flattened sections to vary; None varies all of them.
    diameters : sequence of float
        Major diameters to analyse [m]; the distance across the flats is kept.
    speeds : sequence of float or None
        Speed grid [rad/s]; None takes :func:`asymrotor_cli.analyses.speed_grids.scan_speed_grid`
        of the unmodified rotor.
    method, frequency_factor, real_tolerance
        As for :func:`asymrotor_cli.analyses.stability.sweep`.
    workers : int
        Worker processes for the diameters (1: this process only).
    progress : callable or None
        ``progress(done, total)`` over the diameters.

    Returns
    -------
    DiameterScanResult
        One :class:`~asymrotor_cli.analyses.sweep_results.ThresholdResult` per diameter
        (unstable ranges located) and the stabilising diameter(s) where the
        peak real part crosses zero, located by brentq over the diameter to
        a relative :data:`~asymrotor_cli.analyses.scan_crossings.PARAMETER_RTOL`.
    """
    from asymrotor_cli.rotorfile.assembly import model_from_data
    from asymrotor_cli.rotorfile.parameters import get_parameter

    chosen = _chosen_sections(raw_data, source, sections)
    scan_values = np.asarray(diameters, dtype=float).ravel()
    if scan_values.size < 1 or not np.all(np.isfinite(scan_values)) or np.any(scan_values <= 0):
        raise OptionError("major diameters must be positive finite lengths, at least one")
    for name, index in chosen.items():
        across = get_parameter(raw_data, f"sections[{index}].shape.across_flats")
        if scan_values.min() < across:
            raise OptionError(
                f"major diameter {scan_values.min():.6g} m is below the distance across the flats "
                f"of section {name} ({across:.6g} m); start the scan at or above it"
            )
    paths = tuple(f"sections[{index}].shape.major_diameter" for index in chosen.values())
    builder = ModelBuilder(raw_data, source, paths)
    options = scan_options(model_from_data(dict(raw_data), source), speeds, method,
                                frequency_factor, real_tolerance)
    results = analyse_values(builder, options, scan_values, True, workers, progress)
    order = np.argsort(scan_values, kind="stable")
    crossings = ParameterCrossings(builder, options, scan_values, results)
    margins = result_margins(results, options.real_tolerance)
    found = crossings.between_sign_changes(scan_values[order], [margins[i] for i in order])
    notes = incomplete_notes(lambda d: f"D = {d:.6g} m", scan_values, results) + crossings.warnings
    return DiameterScanResult(
        sections=tuple(chosen),
        points=tuple(DiameterPoint(float(d), r) for d, r in zip(scan_values, results)),
        crossings=found,
        real_tolerance=options.real_tolerance,
        warnings=tuple(dict.fromkeys(notes)),
    )


def _chosen_sections(
    raw_data: Mapping[str, Any], source: str, sections: Sequence[str] | None
) -> dict[str, int]:
    available = flats_sections(raw_data)
    if not available:
        raise OptionError(f"{source}: the rotor has no section with flats (shape type 'flats') to vary")
    if not sections:
        return available
    unknown = [name for name in sections if name not in available]
    if unknown:
        raise OptionError(
            f"{source}: no section with flats named {', '.join(map(repr, unknown))}; "
            f"sections with flats: {', '.join(available)}"
        )
    return {name: available[name] for name in dict.fromkeys(sections)}

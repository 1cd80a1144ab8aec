"""Upper bounds on everything that sets the work of an analysis, checked before the work starts.

Each bound is far above what a real rotor or study needs and low enough that
the work it allows finishes in minutes and fits in memory on a laptop; a
value above one is refused with one line naming it (exit status 2 at the
command line), whether it came from the rotor file or from an option.
"""

from __future__ import annotations

import math

__all__ = [
    "MAX_STATIONS",
    "MAX_SPEED_COUNT",
    "MAX_SCAN_VALUES",
    "MAX_REGION_ZEROS",
    "MAX_SCALE_RATIO",
    "scale_problem",
]

#: Most stations a rotor may have, given or after ``analysis.max_field_length`` refinement.
MAX_STATIONS = 5000
#: Most speeds in one grid (``--count``, ``speed_count`` in the rotor file): a finer grid adds
#: nothing, thresholds are located by root finding between grid speeds.
MAX_SPEED_COUNT = 20000
#: Most values of a parameter or diameter scan (``--param-count``, ``diameter-scan --count``).
MAX_SCAN_VALUES = 1000
#: Most zeros of the boundary determinant a search region may hold at one speed (each one is
#: searched, followed and certified): a region reaching the top of a finely meshed rotor's spectrum.
MAX_REGION_ZEROS = 4000
#: Largest ratio between the stiffnesses (or the masses) of one rotor: the reciprocal of double
#: precision's rounding, beyond which the softer part is rounding next to the stiffer one and the
#: problem is ill-posed in floating point (real rotors stay below 1e12).
MAX_SCALE_RATIO = 1e16


def scale_problem(
    stiffnesses: "list[tuple[float, tuple, str]]", masses: "list[tuple[float, tuple, str]]"
) -> "tuple[tuple, str] | None":
    """The first pair of stiffnesses (or masses) further apart than :data:`MAX_SCALE_RATIO`.

    Parameters
    ----------
    stiffnesses, masses : list of (value, field path, label)
        Every non-zero stiffness [N/m] (bending stiffness of each field in each
        principal plane as ``E I / l^3``, support stiffnesses) or mass [kg] of
        the model, each with the rotor-file path it comes from and a label.

    Returns
    -------
    tuple or None
        (field path of the offending value, message), or None when all is well.
    """
    for values, kind in ((stiffnesses, "stiffness"), (masses, "mass")):
        present = [v for v in values if v[0] > 0]
        if len(present) < 2:
            continue
        low = min(present, key=lambda v: v[0])
        high = max(present, key=lambda v: v[0])
        if high[0] > MAX_SCALE_RATIO * low[0]:
            # name the outlier: the end farther (in decades) from the median value
            middle = math.log10(sorted(v[0] for v in present)[len(present) // 2])
            odd = high if math.log10(high[0]) - middle > middle - math.log10(low[0]) else low
            return odd[1], (
                f"{low[2]} {low[0]:.3g} is {low[0] / high[0]:.1e} times the {kind} of {high[2]} "
                f"({high[0]:.3g}): more than {MAX_SCALE_RATIO:.0e} apart, the smaller is rounding next to "
                f"the larger in double precision and the problem is ill-posed; bring them within "
                f"{MAX_SCALE_RATIO:.0e} (0 for a support that is not there)"
            )
    return None

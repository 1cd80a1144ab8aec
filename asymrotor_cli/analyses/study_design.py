"""The cases of a study: its sampling design mapped through each parameter's distribution.

Every design is a deterministic function of the study (its seed included),
computed before any case runs, so the cases and their results do not depend
on how many workers run them or in which order they finish.  Monte Carlo
gives case ``i`` its own random stream, ``SeedSequence(seed,
spawn_key=(i,))``, so the first cases of a larger study are those of a
smaller one; Latin hypercube (scipy.stats.qmc) and Sobol/Saltelli (SALib)
designs are whole-sample constructions seeded by the study seed.  Points of
the unit hypercube become parameter values by each distribution's inverse
CDF (scipy.stats), which keeps Saltelli's scheme valid for any marginal.
"""

from __future__ import annotations

import inspect
import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from asymrotor_cli.errors import OptionError

__all__ = [
    "UNIT_MARGIN",
    "StudyDesign",
    "inverse_cdf",
    "unit_samples",
    "study_design",
]

#: Unit-cube points are kept this far inside (0, 1), so that an unbounded
#: distribution's inverse CDF stays finite (about 7.3 standard deviations).
UNIT_MARGIN: float = 1e-13


@dataclass(frozen=True)
class StudyDesign:
    """The parameter values of every case.

    Parameters
    ----------
    names : tuple of str
        Parameter names, in the study file's order.
    values : ndarray, shape (n_cases, n_parameters)
        SI values of each case.
    unit_points : ndarray or None
        The unit-hypercube points the values came from (None for a grid).
    method : str
        Sampling method.
    base_count : int or None
        Sobol's base sample count N (the design has N (D + 2) rows, in
        SALib's order), else None.
    """

    names: tuple[str, ...]
    values: np.ndarray
    unit_points: np.ndarray | None
    method: str
    base_count: int | None = None

    @property
    def count(self) -> int:
        """Number of cases."""
        return int(self.values.shape[0])


def inverse_cdf(distribution: Any, u: np.ndarray) -> np.ndarray:
    """Values with cumulative probabilities ``u`` under a study distribution.

    Parameters
    ----------
    distribution : SampledDistribution
        ``uniform`` (low, high), ``log-uniform`` (low, high), ``normal`` (mean, std), ``truncated-normal``
        (mean, std, low, high) or ``lognormal`` (median, sigma), SI.
    u : ndarray
        Probabilities in (0, 1).

    Returns
    -------
    ndarray
        Same shape as ``u``, in the SI unit of the parameter.
    """
    from scipy import stats

    u = np.clip(np.asarray(u, dtype=float), UNIT_MARGIN, 1.0 - UNIT_MARGIN)
    kind = distribution.type
    if kind == "uniform":
        low, high = distribution["low"], distribution["high"]
        return low + u * (high - low)
    if kind == "log-uniform":
        low, high = distribution["low"], distribution["high"]
        return low * (high / low) ** u
    if kind == "normal":
        return stats.norm.ppf(u, loc=distribution["mean"], scale=distribution["std"])
    if kind == "truncated-normal":
        mean, std = distribution["mean"], distribution["std"]
        a, b = (distribution["low"] - mean) / std, (distribution["high"] - mean) / std
        return stats.truncnorm.ppf(u, a, b, loc=mean, scale=std)
    if kind == "lognormal":
        return distribution["median"] * np.exp(distribution["sigma"] * stats.norm.ppf(u))
    raise OptionError(f"unknown distribution {kind!r}")


def unit_samples(method: str, dimension: int, cases: int, seed: int) -> np.ndarray:
    """Points of the unit hypercube for a sampled design.

    Parameters
    ----------
    method : {"monte-carlo", "latin-hypercube", "sobol"}
    dimension : int
        Number of parameters D.
    cases : int
        Number of cases (Monte Carlo, Latin hypercube) or Sobol's base count N.
    seed : int
        The study seed.

    Returns
    -------
    ndarray, shape (n, D)
        n = cases, or N (D + 2) for Sobol (SALib's Saltelli order, first-order
        and total indices only).
    """
    if method == "monte-carlo":
        rows = [np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed, spawn_key=(i,)))).random(dimension)
                for i in range(cases)]
        return np.array(rows, dtype=float).reshape(cases, dimension)
    if method == "latin-hypercube":
        from scipy.stats import qmc

        generator = np.random.default_rng(seed)
        if "rng" in inspect.signature(qmc.LatinHypercube).parameters:
            design = qmc.LatinHypercube(dimension, rng=generator)
        else:  # pragma: no cover - scipy before 1.15
            design = qmc.LatinHypercube(dimension, seed=generator)
        return design.random(cases)
    if method == "sobol":
        from SALib.sample import sobol

        problem = unit_problem(dimension)
        return sobol.sample(problem, cases, calc_second_order=False, scramble=True, seed=seed)
    raise OptionError(f"unknown sampling method {method!r}")


def unit_problem(dimension: int, names: Sequence[str] | None = None) -> dict[str, Any]:
    """SALib's problem definition of the unit hypercube (the design is mapped afterwards)."""
    labels = list(names) if names is not None else [f"x{k}" for k in range(dimension)]
    return {"num_vars": dimension, "names": labels, "bounds": [[0.0, 1.0]] * dimension}


def study_design(parameters: Sequence[Any], method: str, cases: int | None, seed: int) -> StudyDesign:
    """The SI parameter values of every case of a study.

    Parameters
    ----------
    parameters : sequence of ResolvedParameter
        With a distribution each (sampled designs) or grid values each (grid).
    method : {"monte-carlo", "latin-hypercube", "sobol", "grid"}
    cases : int or None
        As in the study file; None for a grid.
    seed : int

    Returns
    -------
    StudyDesign
        A grid varies the first parameter slowest.
    """
    names = tuple(p.name for p in parameters)
    if method == "grid":
        axes = [p.grid_values for p in parameters]
        values = np.array(list(itertools.product(*axes)), dtype=float).reshape(-1, len(parameters))
        return StudyDesign(names, values, None, method)
    if cases is None:
        raise OptionError(f"{method} sampling needs a number of cases")
    unit = unit_samples(method, len(parameters), int(cases), int(seed))
    values = np.column_stack([inverse_cdf(p.distribution, unit[:, k]) for k, p in enumerate(parameters)])
    return StudyDesign(names, values, unit, method, int(cases) if method == "sobol" else None)

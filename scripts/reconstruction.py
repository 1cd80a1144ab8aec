"""Reconstruction of the test rotor of Smalley, Tessarzik and Badgley (Fig. 4, Table 1).

The paper gives the rotor only in outline (docs/validation.md, section 5): about
105 cm long, bearings 22 cm from either end, a central mass, an end mass at
each end (4.94 kg, or one of them 1.13 kg), and between each bearing and the
central mass a 13 cm section of 6.51 cm original diameter with two flats
4.48 cm apart.  Everything else is reconstructed here from physical
reasoning; the few unknowns that the paper's results pin down are calibrated
by ``scripts/calibrate.py`` within the plausible ranges stated below.

This module is the single description of the reconstruction: the paper's
data (:data:`PAPER`, :data:`CONFIGS`), the unknowns with their plausible
ranges and reasons (:data:`UNKNOWNS`), the geometry derived from them
(:func:`derived_geometry`), the rotor-file data of each configuration
(:func:`rotor_data`) and the commented YAML text of ``rotors/configN.yaml``
(:func:`rotor_yaml`).  SI units throughout; lengths in m.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
CALIBRATION_FILE = ROOT / "docs" / "figures" / "calibration.json"
RPM_PER_RAD_S = 30.0 / math.pi

# --------------------------------------------------------------------------
# What the paper gives
# --------------------------------------------------------------------------

#: Data of the paper (Fig. 4 text, Table 1, Fig. 6, test results), SI.
PAPER: dict[str, float] = {
    "rotor_length": 1.05,            # "approximately 105 cm long"
    "bearing_from_end": 0.22,        # "22 cm from either end"
    "flat_length": 0.13,             # "two 13-cm long sections"
    "original_diameter": 0.0651,     # "of 6.51-cm original diameter"
    "across_flats": 0.0448,          # Table 1 and Fig. 6 (the text's 4.32 cm is superseded)
    "end_mass_heavy": 4.94,          # kg, "medium-sized steel mass"
    "end_mass_light": 1.13,          # kg, "one very light rotor end mass"
    "crossing_both_heavy": 0.0462,   # Fig. 6: stabilising D, both end masses 4.94 kg
    "crossing_one_light": 0.0480,    # Fig. 6: stabilising D, one end mass 1.13 kg
    "config4_real_part": -1.65,      # 1/s, measured (Fig. 8, curve C)
    "config4_log_decrement": 0.013,  # measured
    "config4_damping_ratio": 0.002,  # measured
}
#: First critical of configuration 4 implied by lambda = -delta f_n [Hz]:
#: 1.65 / 0.013 = 126.9 Hz; delta is given to two digits (0.0125 to 0.0135),
#: so f_n lies between about 122 and 132 Hz.
PAPER["config4_critical_hz"] = -PAPER["config4_real_part"] / PAPER["config4_log_decrement"]


@dataclass(frozen=True)
class Configuration:
    """One row of the paper's Table 1."""

    number: int
    major_diameter: float        # m
    end_mass_left: float         # kg
    end_mass_right: float        # kg
    predicted_threshold_rpm: float | None
    observed_threshold_rpm: float | None
    stable: bool

    @property
    def name(self) -> str:
        return f"config{self.number}"


#: Table 1.  Which end carries the light mass is not stated; it is the right
#: one here (the reconstructed rotor is symmetric, so the choice is immaterial).
CONFIGS: dict[int, Configuration] = {
    1: Configuration(1, 0.0651, 4.94, 4.94, 9200.0, 9000.0, False),
    2: Configuration(2, 0.0651, 4.94, 1.13, 9500.0, 9300.0, False),
    3: Configuration(3, 0.0572, 4.94, 1.13, 8800.0, 8750.0, False),
    4: Configuration(4, 0.0480, 4.94, 1.13, None, None, True),
}

# --------------------------------------------------------------------------
# What the paper leaves out
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class Unknown:
    """A reconstructed quantity with its plausible range.

    ``value`` is the reconstructed value used when the quantity is not
    calibrated, and the starting point of the calibration when it is.
    ``scale`` is ``"log"`` for quantities whose plausible range spans a
    factor (bearing coefficients), ``"linear"`` otherwise.
    """

    name: str
    label: str
    unit: str            # display unit
    factor: float        # SI value of one display unit
    value: float         # SI
    low: float           # SI
    high: float          # SI
    calibrated: bool
    scale: str
    reason: str

    def display(self, value: float | None = None) -> str:
        v = self.value if value is None else value
        return f"{v / self.factor:.4g} {self.unit}".strip()


#: The reconstructed unknowns.  The reasons are quoted in the validation report.
UNKNOWNS: tuple[Unknown, ...] = (
    Unknown(
        "elastic_modulus", "Young's modulus of the steel", "GPa", 1e9, 206.8e9, 200e9, 212e9, False, "linear",
        "carbon or low-alloy steel, 200-212 GPa; 206.8 GPa is the 30e6 psi a 1970s US analysis would use",
    ),
    Unknown(
        "poisson_ratio", "Poisson's ratio of the steel", "", 1.0, 0.29, 0.27, 0.30, False, "linear",
        "steel; enters only the shear flexibility, which is small for this shaft",
    ),
    Unknown(
        "density", "density of the steel", "kg/m^3", 1.0, 7833.0, 7800.0, 7870.0, False, "linear",
        "steel (0.283 lb/in^3); sets the shaft's own mass and the disk dimensions",
    ),
    Unknown(
        "central_mass", "central mass", "kg", 1.0, 17.0, 10.0, 30.0, True, "linear",
        "a steel disk of 15-28 cm outside diameter and 5-12 cm width on the 6.5-9 cm shaft "
        "weighs 10-30 kg; a central mass much lighter than twice the 4.94 kg end masses "
        "could not dominate the first bending mode as the paper's Fig. 4 layout suggests",
    ),
    Unknown(
        "central_width", "axial width of the central disk", "cm", 0.01, 0.0762, 0.05, 0.12, False, "linear",
        "a 3 in (7.6 cm) wide disk, typical of test-rig disks; sets the disk's outside "
        "diameter (from its mass) and its transverse inertia",
    ),
    Unknown(
        "body_diameter", "shaft diameter between the bearings, outside the flats", "cm", 0.01,
        0.0885, 0.0651, 0.0889, True, "linear",
        "at least the 6.51 cm 'original diameter' of the flattened sections (the flats were "
        "machined into sections of that diameter), at most about 8.9 cm (3.5 in): a thicker "
        "body would make the rotor much heavier than its 6.5 cm journals and light-oil "
        "tilting-pad bearings suggest",
    ),
    Unknown(
        "journal_diameter", "journal and overhang diameter", "cm", 0.01, 0.0651, 0.060, 0.0700, False, "linear",
        "the paper's original diameter, 6.51 cm (2 9/16 in), a ~6 cm journal; the overhangs "
        "carry the end masses and are taken at the journal diameter",
    ),
    Unknown(
        "bearing_length", "axial length of each bearing (journal land)", "cm", 0.01, 0.038, 0.025, 0.050, False, "linear",
        "L/D about 0.6 for a four-pad tilting-pad bearing on a 6.5 cm journal; "
        "the step from journal to body diameter is at the bearing's inboard edge",
    ),
    Unknown(
        "flat_position", "position of each flat in its bay (0: at the bearing, 1: at the central disk)",
        "", 1.0, 0.5, 0.05, 0.95, False, "linear",
        "not given; anywhere in the free length between the journal and the central disk, "
        "leaving some run-out for the machining at either end",
    ),
    Unknown(
        "end_disk_diameter", "outside diameter of the end-mass disks", "cm", 0.01, 0.1150, 0.11, 0.20, True, "linear",
        "steel disks on the 6.51 cm overhang, flush with the shaft ends; from 11 cm outside "
        "(a 4.94 kg disk 9.5 cm thick, nearly a sleeve) to 20 cm (2.2 cm thick); the same outside "
        "diameter for the 4.94 kg and the 1.13 kg disk",
    ),
    Unknown(
        "bearing_stiffness", "bearing stiffness (each bearing, isotropic)", "N/m", 1.0, 4.2e7, 1.0e7, 1.5e8, True, "log",
        "four-pad tilting-pad bearing loaded between pads, 6.51 cm x 3.8 cm, radial "
        "clearance 40-75 um, 5 cS silicone oil (4.6 mPa s), about 300 N per bearing at "
        "7000-9500 rpm: Sommerfeld number 1-5, lightly loaded; film stiffness of order "
        "mu omega R L^3 / C^3 = 1e7 to 1.5e8 N/m (see bearing_estimates)",
    ),
    Unknown(
        "bearing_damping", "bearing damping (each bearing, isotropic)", "N s/m", 1.0, 2.9e4, 5.0e3, 1.5e5, True, "log",
        "same bearing: short-bearing film damping pi mu R L^3 / (2 C^3) = 2.6e4 to 1.6e5 N s/m "
        "for a full film, a tilting-pad bearing somewhat less; 5e3 to 1.5e5 N s/m",
    ),
)
UNKNOWN_BY_NAME: dict[str, Unknown] = {u.name: u for u in UNKNOWNS}
CALIBRATED: tuple[str, ...] = tuple(u.name for u in UNKNOWNS if u.calibrated)

#: Modelling choices that are not numbers (quoted in the report).
ASSUMPTIONS: tuple[str, ...] = (
    "The rotor is symmetric about its mid-length apart from the end masses; the central mass is at 52.5 cm.",
    "The end masses are steel disks flush with the shaft ends (their centroid half a disk thickness inboard).",
    "The central mass is one steel disk whose bore is the body diameter; it does not stiffen the shaft under it.",
    "Bearings: isotropic (loaded between pads), no cross-coupling (tilting pads), no moment coefficients, "
    "coefficients constant over the speed range; pedestals rigid.",
    "The flats of both sections lie in the same plane (the paper's common principal axes).",
    "Shaft: Timoshenko fields with the shaft's own mass lumped (include_shaft_mass), steps and fillets ignored.",
)


def default_values() -> dict[str, float]:
    """Reconstructed values before calibration."""
    return {u.name: u.value for u in UNKNOWNS}


def load_values(path: Path = CALIBRATION_FILE) -> dict[str, float]:
    """The calibrated values (from ``docs/figures/calibration.json``), else the defaults."""
    values = default_values()
    if path.exists():
        values.update(json.loads(path.read_text())["values"])
    return values


# --------------------------------------------------------------------------
# Geometry
# --------------------------------------------------------------------------


def annulus_inertias(mass: float, outer: float, inner: float, width: float) -> tuple[float, float]:
    """Transverse and polar moments of inertia [kg m^2] of a solid annular disk about its centroid."""
    radii = (outer**2 + inner**2) / 4.0
    return mass * (3.0 * radii + width**2) / 12.0, mass * radii / 2.0


def disk_outer_diameter(mass: float, inner: float, width: float, density: float) -> float:
    """Outside diameter [m] of an annular disk of given mass, bore and width."""
    return math.sqrt(4.0 * mass / (density * math.pi * width) + inner**2)


def disk_width(mass: float, outer: float, inner: float, density: float) -> float:
    """Width [m] of an annular disk of given mass, outside diameter and bore."""
    return mass / (density * math.pi / 4.0 * (outer**2 - inner**2))


@dataclass(frozen=True)
class Geometry:
    """Axial layout and disks derived from the reconstructed values (SI)."""

    journal_inner: float           # z of the step journal -> body (left side)
    flat_start: float              # z where the left flat starts
    flat_end: float
    free_length: float             # body length available for the flat in one bay
    central_outer_diameter: float
    central_inertias: tuple[float, float]
    end_widths: tuple[float, float]
    end_inertias: tuple[tuple[float, float], tuple[float, float]]


def derived_geometry(values: dict[str, float], config: Configuration) -> Geometry:
    """Station positions and disk dimensions for one configuration."""
    length, bearing = PAPER["rotor_length"], PAPER["bearing_from_end"]
    centre = length / 2.0
    journal_inner = bearing + values["bearing_length"] / 2.0
    disk_face = centre - values["central_width"] / 2.0
    free = disk_face - journal_inner - PAPER["flat_length"]
    if free <= 0:
        raise ValueError("no room for the flats between the journal and the central disk")
    flat_start = journal_inner + values["flat_position"] * free
    rho = values["density"]
    outer = disk_outer_diameter(values["central_mass"], values["body_diameter"], values["central_width"], rho)
    central = annulus_inertias(values["central_mass"], outer, values["body_diameter"], values["central_width"])
    widths, inertias = [], []
    for mass in (config.end_mass_left, config.end_mass_right):
        width = disk_width(mass, values["end_disk_diameter"], values["journal_diameter"], rho)
        widths.append(width)
        inertias.append(annulus_inertias(mass, values["end_disk_diameter"], values["journal_diameter"], width))
    return Geometry(
        journal_inner=journal_inner,
        flat_start=flat_start,
        flat_end=flat_start + PAPER["flat_length"],
        free_length=free,
        central_outer_diameter=outer,
        central_inertias=central,
        end_widths=(widths[0], widths[1]),
        end_inertias=(inertias[0], inertias[1]),
    )


#: Analysis defaults written into the rotor files.
ANALYSIS = {"speed_from_rpm": 6000.0, "speed_to_rpm": 14000.0, "speed_count": 41, "max_field_length": 0.01}


def rotor_data(
    values: dict[str, float],
    config: Configuration,
    *,
    major_diameter: float | None = None,
    max_field_length: float | None = None,
) -> dict[str, Any]:
    """Rotor-file data (plain SI numbers; speeds as rpm strings) of one configuration.

    ``major_diameter`` overrides the configuration's (for diameter scans);
    ``max_field_length`` overrides the mesh of :data:`ANALYSIS`.
    """
    g = derived_geometry(values, config)
    length = PAPER["rotor_length"]
    centre = length / 2.0
    bearing = PAPER["bearing_from_end"]
    diameter = config.major_diameter if major_diameter is None else major_diameter
    (jt_l, jp_l), (jt_r, jp_r) = g.end_inertias
    jt_c, jp_c = g.central_inertias
    stations = [
        {"name": "shaft_end_left", "z": 0.0},
        {"name": "end_mass_left", "z": g.end_widths[0] / 2.0, "mass": config.end_mass_left,
         "transverse_inertia": jt_l, "polar_inertia": jp_l},
        {"name": "bearing_left", "z": bearing},
        {"name": "journal_left", "z": g.journal_inner},
        {"name": "flat_left_start", "z": g.flat_start},
        {"name": "flat_left_end", "z": g.flat_end},
        {"name": "center", "z": centre, "mass": values["central_mass"],
         "transverse_inertia": jt_c, "polar_inertia": jp_c},
        {"name": "flat_right_start", "z": length - g.flat_end},
        {"name": "flat_right_end", "z": length - g.flat_start},
        {"name": "journal_right", "z": length - g.journal_inner},
        {"name": "bearing_right", "z": length - bearing},
        {"name": "end_mass_right", "z": length - g.end_widths[1] / 2.0, "mass": config.end_mass_right,
         "transverse_inertia": jt_r, "polar_inertia": jp_r},
        {"name": "shaft_end_right", "z": length},
    ]

    def circle(d: float) -> dict[str, Any]:
        return {"type": "circle", "diameter": d}

    flats = {"type": "flats", "major_diameter": diameter, "across_flats": PAPER["across_flats"]}

    def section(name: str, start: str, stop: str, shape: dict[str, Any]) -> dict[str, Any]:
        return {"name": name, "from": start, "to": stop, "material": "steel", "shape": dict(shape)}

    sections = [
        section("overhang_left", "shaft_end_left", "journal_left", circle(values["journal_diameter"])),
        section("body_left_outer", "journal_left", "flat_left_start", circle(values["body_diameter"])),
        section("flat_left", "flat_left_start", "flat_left_end", flats),
        section("body_center", "flat_left_end", "flat_right_start", circle(values["body_diameter"])),
        section("flat_right", "flat_right_start", "flat_right_end", flats),
        section("body_right_outer", "flat_right_end", "journal_right", circle(values["body_diameter"])),
        section("overhang_right", "journal_right", "shaft_end_right", circle(values["journal_diameter"])),
    ]
    supports = [
        {"name": name, "station": name, "stiffness": values["bearing_stiffness"],
         "damping": values["bearing_damping"]}
        for name in ("bearing_left", "bearing_right")
    ]
    reference: dict[str, Any] = {"stable": config.stable, "source": reference_source(config)}
    if config.predicted_threshold_rpm is not None:
        reference["predicted_threshold_speed"] = f"{config.predicted_threshold_rpm!r} rpm"
        reference["observed_threshold_speed"] = f"{config.observed_threshold_rpm!r} rpm"
    return {
        "name": config.name,
        "description": description(config),
        "include_shaft_mass": True,
        "materials": {"steel": {"elastic_modulus": values["elastic_modulus"],
                                "poisson_ratio": values["poisson_ratio"], "density": values["density"]}},
        "stations": stations,
        "sections": sections,
        "supports": supports,
        "probes": ["end_mass_left", "bearing_left", "center", "bearing_right", "end_mass_right"],
        "analysis": {
            "speed_from": f"{ANALYSIS['speed_from_rpm']!r} rpm",  # speeds must carry a unit
            "speed_to": f"{ANALYSIS['speed_to_rpm']!r} rpm",
            "speed_count": int(ANALYSIS["speed_count"]),
            "max_field_length": ANALYSIS["max_field_length"] if max_field_length is None else max_field_length,
        },
        "reference": reference,
    }


def description(config: Configuration) -> str:
    ends = " and ".join(f"{m:g} kg" for m in (config.end_mass_left, config.end_mass_right))
    return (f"Smalley et al. test rotor, configuration {config.number} of Table 1: major diameter "
            f"{config.major_diameter * 100:.2f} cm, across flats 4.48 cm, end masses {ends} (reconstructed)")


def reference_source(config: Configuration) -> str:
    if config.stable:
        return (f"Smalley et al., Table 1, configuration {config.number}: predicted and observed stable, "
                "lightly damped (log decrement 0.013, real part -1.65 1/s)")
    return f"Smalley et al., Table 1, configuration {config.number}"


# --------------------------------------------------------------------------
# Bearing estimates (the arithmetic behind the plausible ranges)
# --------------------------------------------------------------------------


def bearing_estimates(clearance: float, speed_rpm: float = 8500.0, load: float = 300.0) -> dict[str, float]:
    """Order-of-magnitude film coefficients of the test bearings (short-bearing theory).

    Journal 6.51 cm x 3.8 cm, 5 cS silicone oil (density 913 kg/m^3, so
    mu = 4.6 mPa s), radial clearance ``clearance`` [m], load [N] per bearing.
    Returns the Sommerfeld number and the concentric short-bearing scales
    ``mu omega R L^3 / C^3`` [N/m] and ``pi mu R L^3 / (2 C^3)`` [N s/m].
    """
    mu = 913.0 * 5e-6
    radius, length = 0.0651 / 2.0, 0.038
    omega = speed_rpm / RPM_PER_RAD_S
    sommerfeld = mu * (omega / (2 * math.pi)) * length * 2 * radius / load * (radius / clearance) ** 2
    return {
        "clearance_um": clearance * 1e6,
        "sommerfeld": sommerfeld,
        "stiffness_scale": mu * omega * radius * length**3 / clearance**3,
        "damping_scale": math.pi * mu * radius * length**3 / (2 * clearance**3),
    }


# --------------------------------------------------------------------------
# Rotor-file text
# --------------------------------------------------------------------------


def _cm(x: float) -> str:
    return f'"{x * 100:.4f} cm"'


def _kg(x: float) -> str:
    return f'"{x:.5g} kg"'


def _kgm2(x: float) -> str:
    return f'"{x:.5g} kg m^2"'


def _tag(name: str) -> str:
    return "calibrated" if UNKNOWN_BY_NAME[name].calibrated else "reconstructed"


def rotor_yaml(values: dict[str, float], config: Configuration, summary: dict[str, Any] | None = None) -> str:
    """The commented text of ``rotors/configN.yaml``.

    ``summary`` may carry what asymrotor gives for this configuration
    (``threshold_rpm``, ``peak_real``) to quote in the header.
    """
    g = derived_geometry(values, config)
    length = PAPER["rotor_length"]
    centre = length / 2.0
    (jt_l, jp_l), (jt_r, jp_r) = g.end_inertias
    jt_c, jp_c = g.central_inertias
    u = UNKNOWN_BY_NAME
    ref = ""
    if config.predicted_threshold_rpm is not None:
        ref = (f'  predicted_threshold_speed: "{config.predicted_threshold_rpm:.0f} rpm"   # paper, Table 1\n'
               f'  observed_threshold_speed: "{config.observed_threshold_rpm:.0f} rpm"    # paper, Table 1\n')
    ends = " and ".join(f"{m:g} kg" for m in (config.end_mass_left, config.end_mass_right))
    lines = [
        "# Smalley, Tessarzik and Badgley, \"The Stability of an Asymmetric Rotor in Damped",
        f"# Supports\": the test rotor of Fig. 4 in configuration {config.number} of Table 1",
        f"# (major diameter {config.major_diameter * 100:.2f} cm, 4.48 cm across the flats, end masses {ends}).",
        "#",
        "# GENERATED by scripts/calibrate.py from scripts/reconstruction.py and",
        "# docs/figures/calibration.json; edit those, not this file.  The reconstruction,",
        "# its plausible ranges and the residuals against the paper are in docs/validation.md.",
        "#",
        "# Tags: [paper] from the paper; [reconstructed] chosen from physical reasoning, not",
        "# calibrated; [calibrated] fitted by scripts/calibrate.py within its plausible range;",
        "# [derived] computed from the others (disk geometry).",
    ]
    if summary:
        lines.append("#")
        if summary.get("threshold_rpm") is not None:
            lines.append(f"# asymrotor: threshold {summary['threshold_rpm']:.0f} rpm"
                         + (f" (paper predicted {config.predicted_threshold_rpm:.0f}, observed "
                            f"{config.observed_threshold_rpm:.0f})" if config.predicted_threshold_rpm else ""))
        else:
            lines.append(f"# asymrotor: stable; least stable real part {summary['peak_real']:.3g} 1/s at "
                         f"{summary['peak_speed_rpm']:.0f} rpm (paper measured -1.65 1/s near 127 Hz)")
    lines += [
        f"name: {config.name}",
        f'description: "{description(config)}"',
        "include_shaft_mass: true          # the shaft's own mass and rotary inertia are lumped",
        "",
        "materials:",
        f"  # steel [reconstructed]: E {u['elastic_modulus'].display(values['elastic_modulus'])}, "
        f"nu {values['poisson_ratio']:g}, rho {values['density']:g} kg/m^3",
        f'  steel: {{elastic_modulus: "{values["elastic_modulus"] / 1e9:.4g} GPa", '
        f'poisson_ratio: {values["poisson_ratio"]:g}, density: "{values["density"]:g} kg/m^3"}}',
        "",
        "stations:",
        "  # rotor 105 cm long [paper]; z from the left end",
        "  - {name: shaft_end_left, z: \"0 cm\"}",
        f"  # end mass {config.end_mass_left:g} kg [paper]: steel annulus {values['end_disk_diameter'] * 100:.2f} cm "
        f"outside [{_tag('end_disk_diameter')}], {g.end_widths[0] * 100:.2f} cm long [derived], flush with the shaft end",
        f"  - {{name: end_mass_left, z: {_cm(g.end_widths[0] / 2)}, mass: {_kg(config.end_mass_left)}, "
        f"transverse_inertia: {_kgm2(jt_l)}, polar_inertia: {_kgm2(jp_l)}}}",
        "  - {name: bearing_left, z: \"22 cm\"}                # 22 cm from the end [paper]",
        f"  - {{name: journal_left, z: {_cm(g.journal_inner)}}}   # inboard edge of the bearing land [reconstructed]",
        f"  # flats 13 cm long [paper] at position {values['flat_position']:.3f} of the free length "
        f"{g.free_length * 100:.2f} cm of the bay [{_tag('flat_position')}]",
        f"  - {{name: flat_left_start, z: {_cm(g.flat_start)}}}",
        f"  - {{name: flat_left_end, z: {_cm(g.flat_end)}}}",
        f"  # central mass {values['central_mass']:.4g} kg [{_tag('central_mass')}]: steel disk "
        f"{g.central_outer_diameter * 100:.2f} cm outside [derived], {values['central_width'] * 100:.2f} cm wide "
        f"[reconstructed], bore = body diameter",
        f"  - {{name: center, z: {_cm(centre)}, mass: {_kg(values['central_mass'])}, "
        f"transverse_inertia: {_kgm2(jt_c)}, polar_inertia: {_kgm2(jp_c)}}}",
        f"  - {{name: flat_right_start, z: {_cm(length - g.flat_end)}}}",
        f"  - {{name: flat_right_end, z: {_cm(length - g.flat_start)}}}",
        f"  - {{name: journal_right, z: {_cm(length - g.journal_inner)}}}",
        "  - {name: bearing_right, z: \"83 cm\"}               # 22 cm from the end [paper]",
        f"  # end mass {config.end_mass_right:g} kg [paper]: steel annulus {values['end_disk_diameter'] * 100:.2f} cm "
        f"outside [{_tag('end_disk_diameter')}], {g.end_widths[1] * 100:.2f} cm long [derived], flush with the shaft end",
        f"  - {{name: end_mass_right, z: {_cm(length - g.end_widths[1] / 2)}, mass: {_kg(config.end_mass_right)}, "
        f"transverse_inertia: {_kgm2(jt_r)}, polar_inertia: {_kgm2(jp_r)}}}",
        "  - {name: shaft_end_right, z: \"105 cm\"}",
        "",
        "sections:",
        f"  # journals and overhangs {values['journal_diameter'] * 100:.2f} cm [reconstructed]",
        f"  - {{name: overhang_left, from: shaft_end_left, to: journal_left, material: steel, "
        f"shape: {{type: circle, diameter: {_cm(values['journal_diameter'])}}}}}",
        f"  # body between the bearings {values['body_diameter'] * 100:.3f} cm [{_tag('body_diameter')}]",
        f"  - {{name: body_left_outer, from: journal_left, to: flat_left_start, material: steel, "
        f"shape: {{type: circle, diameter: {_cm(values['body_diameter'])}}}}}",
        "  # flats: major diameter per Table 1, 4.48 cm across [paper]; both in the same plane",
        "  - {name: flat_left, from: flat_left_start, to: flat_left_end, material: steel,",
        f"     shape: {{type: flats, major_diameter: {_cm(config.major_diameter)}, across_flats: \"4.48 cm\"}}}}",
        f"  - {{name: body_center, from: flat_left_end, to: flat_right_start, material: steel, "
        f"shape: {{type: circle, diameter: {_cm(values['body_diameter'])}}}}}",
        "  - {name: flat_right, from: flat_right_start, to: flat_right_end, material: steel,",
        f"     shape: {{type: flats, major_diameter: {_cm(config.major_diameter)}, across_flats: \"4.48 cm\"}}}}",
        f"  - {{name: body_right_outer, from: flat_right_end, to: journal_right, material: steel, "
        f"shape: {{type: circle, diameter: {_cm(values['body_diameter'])}}}}}",
        f"  - {{name: overhang_right, from: journal_right, to: shaft_end_right, material: steel, "
        f"shape: {{type: circle, diameter: {_cm(values['journal_diameter'])}}}}}",
        "",
        "supports:",
        "  # four-pad tilting-pad bearings loaded between pads: isotropic [paper], no cross-coupling,",
        "  # no moment coefficients, constant over the speed range [reconstructed];",
        f"  # stiffness [{_tag('bearing_stiffness')}], damping [{_tag('bearing_damping')}] for 5 cS oil",
        f'  - {{name: bearing_left, station: bearing_left, stiffness: "{values["bearing_stiffness"]:.5g} N/m", '
        f'damping: "{values["bearing_damping"]:.5g} N s/m"}}',
        f'  - {{name: bearing_right, station: bearing_right, stiffness: "{values["bearing_stiffness"]:.5g} N/m", '
        f'damping: "{values["bearing_damping"]:.5g} N s/m"}}',
        "",
        "probes: [end_mass_left, bearing_left, center, bearing_right, end_mass_right]",
        "",
        "analysis:",
        f'  speed_from: "{ANALYSIS["speed_from_rpm"]:.0f} rpm"',
        f'  speed_to: "{ANALYSIS["speed_to_rpm"]:.0f} rpm"',
        f"  speed_count: {int(ANALYSIS['speed_count'])}",
        f'  max_field_length: "{ANALYSIS["max_field_length"] * 100:g} cm"   # converged mesh (docs/validation.md)',
        "",
        "reference:",
        ref + f"  stable: {'true' if config.stable else 'false'}"
        + ("                           # paper: predicted and observed stable, lightly damped" if config.stable else ""),
        f'  source: "{reference_source(config)}"',
        "",
    ]
    return "\n".join(lines)

"""Regenerate docs/gallery.md and its figures (docs/gallery/*.png) from the commands that make them.

Every figure the tool draws, made by the command a user would type on a
bundled rotor, copied into docs/gallery/ and listed in docs/gallery.md with
that command and what the figure shows::

    python scripts/gallery.py              # rewrite docs/gallery.md and docs/gallery/
    python scripts/gallery.py --out DIR    # write the figures into DIR only (the test's check)

Commands run through the ``asymrotor`` entry point beside the running Python,
with OPENBLAS_NUM_THREADS=1, in a temporary folder; about a minute on two
cores.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
GALLERY = ROOT / "docs" / "gallery"
PAGE = ROOT / "docs" / "gallery.md"

#: (section, command after ``asymrotor`` (``{out}``: the output folder), [(figure file, caption)])
FIGURES: list[tuple[str, list[str], list[tuple[str, str]]]] = [
    ("Campbell diagram, log decrement and real parts (`sweep`)",
     ["sweep", "rotors/config3.yaml", "--out", "{out}"],
     [("config3-campbell.png",
       "Whirl frequency of every mode below the stated limit against speed, coloured by log decrement on a "
       "fixed scale (0 and the API 617 0.1 visible); unstable roots on top, edged in black; the unstable "
       "range shaded; 1x and 2x lines; critical speeds as diamonds, forward ones labelled."),
      ("config3-log-decrement.png", "Log decrement of each mode against speed, with the 0 and 0.1 lines."),
      ("config3-real-part.png",
       "Real part of every mode's root (own colour, line style and marker), the largest in black, the peak "
       "marked; linear near zero and logarithmic beyond, so no mode is clipped (the paper's Fig. 5).")]),
    ("Mode shapes (`modes`)",
     ["modes", "rotors/config3.yaml", "--speed-rpm", "9000", "--count", "2", "--out", "{out}"],
     [("config3-mode1-9000rpm.png",
       "The unstable mode inside the band: a real root, the whirl locked to the shaft at 150 Hz; the shape "
       "in both rotor-fixed planes (line: at the reference's peak; shaded: the amplitude envelope) over the "
       "rotor's outline, disks and bearings."),
      ("config3-mode2-9000rpm.png", "The next least stable mode at the same speed.")]),
    ("Critical speeds (`critical`)",
     ["critical", "rotors/bones_hannam.yaml", "--min-operating-rpm", "3000", "--max-operating-rpm", "6000",
      "--out", "{out}"],
     [("bones_hannam-critical-map.png",
       "Undamped critical speeds against the supports' direct stiffness (log axis); the bundled bearings' "
       "stiffness marked, the operating range shaded.")]),
    ("Stability map (`map`)",
     ["map", "rotors/bones_hannam.yaml", "--x", "supports.dashpot.damping", "--x-from", "0.5 lbf*s/in",
      "--x-to", "3 lbf*s/in", "--x-count", "6", "--y", "sections.shaft.shape.second_moment_eta",
      "--y-from", "0.08 in^4", "--y-to", "0.12 in^4", "--y-count", "5", "--out", "{out}"],
     [("bones_hannam-map.png",
       "Peak real part over the speed range against dashpot damping and the stiffer plane's second moment; "
       "the stability boundary (the closed-form threshold damping to 5e-5) and the API 617 contour.")]),
    ("Threshold of a parameter (`threshold --param`)",
     ["threshold", "rotors/bones_hannam.yaml", "--param", "supports.dashpot.damping", "--from", "0.5 lbf*s/in",
      "--to", "3 lbf*s/in", "--out", "{out}"],
     [("bones_hannam-param-supports.dashpot.damping.png", "Peak real part against the dashpot's damping and the threshold value "
                                 "(the paper's Fig. 10).")]),
    ("Diameter scan (`diameter-scan`)",
     ["diameter-scan", "rotors/config1.yaml", "--from", "4.5 cm", "--to", "6.51 cm", "--count", "5",
      "--out", "{out}"],
     [("config1-diameter-peak.png", "Peak real part against the flats' major diameter and the stabilising "
                                    "diameter (the paper's Fig. 6)."),
      ("config1-diameter-real-part.png", "Largest real part against speed, one curve per diameter (Fig. 5).")]),
    ("Studies: tolerances and sensitivity (`study`)",
     ["study", "studies/reconstruction.yaml", "--accept-incomplete", "--out", "{out}"],
     [("reconstruction-threshold.png",
       "Histogram and empirical CDF of configuration 3's threshold over 128 Latin hypercube cases of the "
       "reconstruction's plausible ranges, the running speeds marked; cases stable over the whole speed range "
       "counted above it."),
      ("reconstruction-probability.png",
       "Fraction of cases unstable at each speed with its 95 % Wilson band; the running speeds' estimates "
       "with their intervals."),
      ("reconstruction-sensitivity.png",
       "Spearman rank correlation of the threshold and of the peak real part with each unknown, largest "
       "first (a tornado chart).")]),
    ("Studies: a design grid (`study`)",
     ["study", "studies/bearing-grid.yaml", "--accept-incomplete", "--out", "{out}"],
     [("bearing-grid-map.png",
       "Threshold speed over a 6 x 5 grid of both bearings' damping and the central mass; designs stable "
       "over the speed range and failed cases marked.")]),
    ("Forced response (`response`)",
     ["response", "rotors/config4.yaml", "--unbalance", "center:50 g mm:0 deg", "--from-rpm", "3000",
      "--to-rpm", "9000", "--count", "301", "--station", "center", "--station", "end_mass_left",
      "--station", "bearing_left", "--out", "{out}"],
     [("config4-response.png", "Synchronous (1x) response to 50 g mm at the centre against speed, one curve "
                               "(colour, line style, marker) per station: the first critical speed near 7800 rpm."),
      ("config4-response-2x.png", "Twice-per-revolution (2x) gravity response of the asymmetric shaft, peaking at "
                                  "half the critical speed."),
      ("config4-orbit.png", "Fixed-frame orbits over one revolution at the 2x peak: sag + 1x + 2x.")]),
]


def _asymrotor() -> str:
    beside = Path(sys.executable).parent / "asymrotor"
    return str(beside) if beside.exists() else "asymrotor"


def make_figures(target: Path) -> list[str]:
    """Run every command; copy its figures into ``target``; the figure names, in page order."""
    target.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    names = []
    with tempfile.TemporaryDirectory() as scratch:
        for _, arguments, figures in FIGURES:
            out = Path(scratch) / arguments[0]
            command = [_asymrotor(), *[a.replace("{out}", str(out)) for a in arguments], "--quiet"]
            done = subprocess.run(command, cwd=ROOT, env=env, capture_output=True, text=True)
            if done.returncode != 0:
                raise SystemExit(f"{' '.join(command)} failed ({done.returncode}):\n{done.stderr}")
            for name, _ in figures:
                shutil.copyfile(out / name, target / name)
                names.append(name)
    return names


def page_text() -> str:
    """docs/gallery.md."""
    lines = [
        "# Gallery",
        "",
        "Every figure the tool draws, made on the bundled rotors by the command beside it (run from the",
        "repository's root; each writes PNG by default, SVG or PDF with `--format svg` or `--format pdf`).",
        "This page and docs/gallery/ are regenerated by `python scripts/gallery.py`; the tests check that",
        "every figure named here is one the script makes, and the data behind each plot",
        "(tests/test_campbell.py, test_mode_shapes.py, test_critical_speeds.py, test_stability_map.py,",
        "test_plot_formats.py, test_response.py).",
        "",
    ]
    for section, arguments, figures in FIGURES:
        shown = " ".join(a if not set(a) & set(" *^") else f'"{a}"' for a in arguments).replace("{out}", "out")
        lines += [f"## {section}", "", f"`asymrotor {shown}`", ""]
        for name, caption in figures:
            lines += [f"![{name}](gallery/{name})", "", caption, ""]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, help="write the figures here only (no page)")
    args = parser.parse_args()
    if args.out is not None:
        make_figures(args.out)
        return
    if GALLERY.exists():
        shutil.rmtree(GALLERY)
    make_figures(GALLERY)
    PAGE.write_text(page_text(), encoding="utf-8")
    print(f"wrote {PAGE.relative_to(ROOT)} and {len(list(GALLERY.iterdir()))} figures in docs/gallery/")


if __name__ == "__main__":
    main()

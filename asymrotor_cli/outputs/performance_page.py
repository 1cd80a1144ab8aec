"""The performance page (docs/performance.md) written from the figures ``asymrotor_cli.bench`` measures."""

from __future__ import annotations

import math

__all__ = ["performance_page", "study_section", "with_study_section", "chain_line"]

#: The heading that starts section 8 (the study benchmark, measured by ``asymrotor_cli.bench_studies``).
STUDY_HEADING = "## 8. Studies"


def performance_page(figures: dict) -> str:
    """The performance page (Markdown) from the measured figures.

    Kept whole: it is the page's template, section by section.
    """
    lines = [
        "# Performance",
        "",
        "Regenerate with (several minutes; `--quick` for a short smoke run, which",
        "`tests/test_bench.py` runs):",
        "",
        "```sh",
        "python -m asymrotor_cli.bench --write docs/performance.md",
        "```",
        "",
        "All figures of one table were measured side by side in one run; the ratios",
        "are what counts on a noisy machine.  Times are CPU times of the benchmark",
        "process with single-threaded BLAS for both methods (robust to other load",
        "on a shared machine), every transfer-matrix time the best of three runs;",
        "start-up times are wall times of whole processes.",
        "",
        f"Machine: {figures['machine']}",
        "",
        f"{chain_line(figures['chain'], 'timed')} (figure 6 times the numpy chain on purpose, in its own process).",
        f"OpenBLAS core type (the kernel family it picked for this CPU; `OPENBLAS_CORETYPE` forces one): "
        f"{figures['openblas_core']}.",
        "",
        f"## 1. Sweep of `rotors/config3.yaml` ({figures['sweeps'][0]['speeds']} speeds, every root below twice the top speed)",
        "",
        "The bundled file is meshed at 1 cm (109 stations, converged to 0.8 rpm: "
        "`docs/validation.md`); the same rotor meshed at 3 cm is at the scale the",
        "issue's target names (about 30 or more stations).",
        "",
        "| mesh | stations | tmm [s] | dense [s] | dense / tmm | roots | speeds not certified | worst relative gap |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for row in figures["sweeps"]:
        lines.append(
            f"| {row['mesh']} | {row['stations']} | {row['tmm_s']:.3f} | {row['dense_s']:.3f} | "
            f"**{row['ratio']:.1f}** | {row['roots']} | {row['incomplete']} | {row['worst_relative_gap']:.2e} |"
        )
    lines += [
        "",
        "## 2. One eigen-solve against the number of stations (generated rotor, lowest roots)",
        "",
        "| stations | roots | tmm [s] | dense [s] | dense / tmm | worst relative gap |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for r in figures["scaling"]:
        dense = f"{r['dense_s']:.3f}" if "dense_s" in r else "not run (> limit)"
        ratio = f"{r['ratio']:.1f}" if "ratio" in r else "-"
        gap = f"{r['worst_relative_gap']:.1e}" if "worst_relative_gap" in r else "-"
        lines.append(f"| {r['stations']} | {r['roots']} | {r['tmm_s']:.3f} | {dense} | {ratio} | {gap} |")
    tmm_exp, dense_exp = figures["tmm_exponent"], figures["dense_exponent"]
    lines += [
        "",
        f"Fitted exponent of cost against stations (100 and up): tmm "
        f"{'-' if tmm_exp is None else f'{tmm_exp:.2f}'}, dense "
        f"{'-' if dense_exp is None else f'{dense_exp:.2f}'}.",
        "",
        "## 3. Start-up (whole processes, median)",
        "",
        "| command | time [s] |",
        "| --- | --- |",
    ]
    lines += [f"| `{k}` | {v:.3f} |" for k, v in figures["startup"].items()]
    m = figures["memory"]
    lines += [
        "",
        "## 4. Peak traced memory of one eigen-solve",
        "",
        "| method | stations | peak [MiB] |",
        "| --- | --- | --- |",
        f"| tmm | {m['tmm']['stations']} | {m['tmm']['peak_mib']:.1f} |",
        f"| dense | {m['dense']['stations']} | {m['dense']['peak_mib']:.1f} |",
        "",
    ]
    scan = figures["scan"]
    lines += [
        f"## 5. `asymrotor diameter-scan rotors/config3.yaml --from '4.5 cm' --to '6.51 cm' "
        f"--count {scan['count']} --no-plot -q` (whole process)",
        "",
        "| workers | wall [s] | CPU [s] |",
        "| --- | --- | --- |",
        f"| default (`-j` = CPUs, at most 4) | {scan['default jobs']['wall_s']:.2f} | {scan['default jobs']['cpu_s']:.2f} |",
        f"| `-j 1` | {scan['one job']['wall_s']:.2f} | {scan['one job']['cpu_s']:.2f} |",
        "",
        "## 6. The compiled chain",
        "",
        "The inner loop of the chain is compiled with numba (`asymrotor_cli/solvers/transfer_kernel.py`)",
        "because the numpy loop cannot reach the 0.5 s target of figure 1: its sweeps, by the",
        "numpy chain (`ASYMROTOR_KERNEL=numpy`, its own process, best of three), beside the",
        "compiled chain's times from figure 1:",
        "",
        "| mesh | stations | compiled [s] | numpy chain [s] | numpy / compiled |",
        "| --- | --- | --- | --- | --- |",
    ]
    for row, numpy_row in zip(figures["sweeps"], figures["numpy_chain"]):
        lines.append(
            f"| {row['mesh']} | {row['stations']} | {row['tmm_s']:.3f} | {numpy_row['tmm_s']:.3f} | "
            f"{numpy_row['tmm_s'] / row['tmm_s']:.1f} |"
        )
    first = figures["first_call"]
    lines += [
        "",
        "First evaluation and mode shape of a fresh process (config3; wall time, after the imports):",
        "",
        "| numba cache | first call [s] |",
        "| --- | --- |",
        f"| empty (the first run after installation compiles) | {first['compiling']['first_call_s']:.2f} |",
        f"| filled (every later process) | {first['from the cache']['first_call_s']:.2f} |",
        "",
    ]
    if "anisotropic" in figures:
        lines += anisotropic_section(figures["anisotropic"])
    if "studies" in figures:
        lines += study_section(figures["studies"])
    return "\n".join(lines)


def study_section(rows: dict) -> list[str]:
    """Section 8: threshold cases of config3 through the Dask engine (issue 17's benchmark)."""
    one, two = rows["workers_1"], rows["workers_2"]

    def overhead(row: dict) -> str:
        return "-" if row["overhead"] is None else f"{100 * row['overhead']:.1f} %"

    return [
        f"{STUDY_HEADING}: {rows['cases']} threshold cases of `rotors/config3.yaml` (mesh 3 cm)",
        "",
        "Regenerate with `python -m asymrotor_cli.bench_studies --write docs/figures/study-benchmark.json`",
        "(about ten minutes on two cores; it rewrites this section).  Monte Carlo cases over the central",
        "mass and both bearings' damping, each a threshold search over the rotor file's 41 speeds; measured",
        f"side by side in one run: {rows['serial_cases']} of the cases (every n-th) one by one in the benchmark process",
        "without Dask, then the whole study on an embedded cluster of one worker and of two.  Wall times",
        "from the first task sent to the last result (the cluster's start, "
        f"{one['with_cluster_start_s'] - one['wall_s']:.1f} s and {two['with_cluster_start_s'] - two['wall_s']:.1f} s, "
        "is not in them); overhead: the share of the workers' wall time not spent in cases.",
        "",
        f"Machine: {rows['machine']}",
        "",
        "| run | cases/s | wall [s] | tasks x cases | overhead |",
        "| --- | --- | --- | --- | --- |",
        f"| serial, no Dask ({rows['serial_cases']} cases) | {rows['serial_cases_per_s']:.2f} | - | - | - |",
        f"| 1 worker | {one['cases_per_s']:.2f} | {one['wall_s']:.1f} | {one['tasks']} x {one['batch_size']} | {overhead(one)} |",
        f"| 2 workers | {two['cases_per_s']:.2f} | {two['wall_s']:.1f} | {two['tasks']} x {two['batch_size']} | {overhead(two)} |",
        "",
        f"Two workers / one: **{rows['two_over_one']:.2f}x**; one worker / the serial loop: "
        f"**{rows['one_worker_over_serial']:.3f}**, measured one after the other on different cases of the same mix, so",
        "the machine's drift enters it (cases timed alternately in this process and in a worker agreed to",
        "+-10 %); the engine's own share of the workers' time is the last column.",
        "",
        f"Cluster size for 10^6 cases an hour (278 cases/s) at the two-worker rate per worker "
        f"({two['cases_per_s'] / 2:.2f} cases/s): about **{rows['workers_for_target']:.0f} workers** (cores), for "
        f"example {math.ceil(rows['workers_for_target'] / 32)} nodes of 32 cores; the scheduler handles far more than the "
        f"{278 / 16:.0f} tasks a second that 16-case batches would ask of it (Dask's scheduler manages some",
        "thousands a second), and each result is a few hundred bytes.",
        "",
    ]


def with_study_section(page: str, rows: dict) -> str:
    """The performance page with section 8 replaced by (or given) the figures ``rows``."""
    head = page.split(STUDY_HEADING, 1)[0].rstrip("\n")
    return head + "\n\n" + "\n".join(study_section(rows)).rstrip("\n") + "\n"


def anisotropic_section(row: dict) -> list[str]:
    """Section 7: the sweep of config3 on anisotropic bearings by Hill's method (issue 14's figures)."""
    return [
        f"## 7. Anisotropic bearings: Hill's method ({row['speeds']} speeds of `rotors/config3.yaml`, "
        f"mesh {row['mesh']})",
        "",
        "config3 with each bearing made anisotropic (k_xx = 1.3 k, k_yy = 0.7 k, the file's damping), swept by",
        "Hill's method in the transfer chain; beside it the isotropic sweep of the same rotor and the Floquet",
        "reference (timed at one speed and scaled to the speed count: its cost is the same at every speed).",
        "Issue 14's targets: Hill at most 10x the isotropic sweep, at least 50x faster than Floquet.",
        "",
        "| stations | N used | speeds not certified | isotropic [s] | Hill [s] | Hill / isotropic | "
        "Floquet, scaled [s] | Floquet / Hill |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
        f"| {row['stations']} | {', '.join(str(n) for n in row['harmonics'])} | {row['incomplete']} | "
        f"{row['isotropic_s']:.3f} | {row['hill_s']:.2f} | **{row['hill_over_isotropic']:.1f}** | "
        + ("not timed | - |" if row["floquet_s_scaled"] is None else
           f"{row['floquet_s_scaled']:.0f} | **{row['floquet_over_hill']:.1f}** |"),
        "",
    ]


def chain_line(used: tuple[str, str], verb: str = "") -> str:
    name, reason = used
    return f"Transfer chain{' ' + verb if verb else ''}: {name}" + (f" ({reason})" if reason else "")

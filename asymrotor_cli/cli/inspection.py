"""The model, eig and schema commands: what the solver sees, and the roots at one speed."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any, Optional

import typer

from asymrotor_cli.cli.common import (
    RPM_PER_RAD_S,
    read_rotor,
    report_incomplete,
    user_errors,
)
from asymrotor_cli.cli.options import (
    AcceptOpt,
    EigMethod,
    EigMethodOpt,
    FactorOpt,
    JsonOpt,
    RotorArg,
)
from asymrotor_cli.errors import OptionError

__all__ = [
    "model",
    "eig",
    "schema",
    "register",
]


def model(
    rotor: RotorArg,
    speed_rpm: Annotated[
        Optional[float],
        typer.Option("--speed-rpm", help="Speed for speed-dependent supports [rpm]. Default: start of the rotor's speed range, else 0.", show_default=False),
    ] = None,
    json_: Annotated[bool, typer.Option("--json", help="Print the model as JSON.")] = False,
) -> None:
    """Print the resolved lumped model the solver uses (SI, after units and lumping)."""
    with user_errors():
        _, rotor_model = read_rotor(rotor)
        speed = _model_speed(rotor_model, speed_rpm)
        from asymrotor_cli.outputs.json_records import model_record, to_json

        record = model_record(rotor_model, speed)
        typer.echo(to_json(record) if json_ else _model_text(record), nl=not json_)


def _model_speed(rotor_model: Any, speed_rpm: float | None) -> float:
    if speed_rpm is None:
        return rotor_model.speed_range[0] if rotor_model.speed_range else 0.0
    if not math.isfinite(speed_rpm) or speed_rpm < 0:
        raise OptionError(f"--speed-rpm must be a non-negative number, got {speed_rpm!r}")
    return speed_rpm / RPM_PER_RAD_S


def _model_text(record: dict[str, Any]) -> str:
    lines = [f"{record['name']} at {record['speed_rpm']:.6g} rpm (SI units)", "stations:"]
    anisotropic = any(support["anisotropic"] for support in record["supports"])
    columns = ["kxx", "kxy", "kyx", "kyy"] if anisotropic else ["kxx", "kxy"]
    dampings = ["cxx", "cxy", "cyx", "cyy"] if anisotropic else ["cxx", "cxy"]
    lines.append(f"  {'#':>3} {'name':<14} {'z_m':>10} {'mass_kg':>11} {'Jt_kg_m2':>11} {'Jp_kg_m2':>11}"
                 + "".join(f" {name + '_N/m':>11}" for name in columns)
                 + "".join(f" {name + '_Ns/m':>11}" for name in dampings))
    for i, s in enumerate(record["stations"]):
        lines.append(
            f"  {i:>3} {s['name']:<14.14} {s['z_m']:>10.5g} {s['mass_kg']:>11.5g} {s['Jt_kg_m2']:>11.5g}"
            f" {s['Jp_kg_m2']:>11.5g}"
            + "".join(f" {s[name + '_N_per_m']:>11.5g}" for name in columns)
            + "".join(f" {s[name + '_N_s_per_m']:>11.5g}" for name in dampings)
        )
    lines.append("fields (field i joins stations i and i+1):")
    lines.append(f"  {'#':>3} {'section':<14} {'length_m':>10} {'E_Pa':>11} {'G_Pa':>11} {'area_m2':>11}"
                 f" {'I_xi_m4':>11} {'I_eta_m4':>11} {'kappa':>8} {'angle_rad':>9}")
    for i, f in enumerate(record["fields"]):
        kappa = "off" if f["kappa"] is None else f"{f['kappa']:.4g}"
        lines.append(
            f"  {i:>3} {f['section']:<14.14} {f['length_m']:>10.5g} {f['E_Pa']:>11.5g} {f['G_Pa']:>11.5g}"
            f" {f['area_m2']:>11.5g} {f['I_xi_m4']:>11.5g} {f['I_eta_m4']:>11.5g} {kappa:>8}"
            f" {f['angle_rad']:>9.4g}"
        )
    return "\n".join(lines)


def eig(
    rotor: RotorArg,
    speed_rpm: Annotated[float, typer.Option("--speed-rpm", help="Running speed [rpm].", show_default=False)],
    method: EigMethodOpt = EigMethod.tmm,
    frequency_factor: FactorOpt = None,
    json_: JsonOpt = False,
    accept_incomplete: AcceptOpt = False,
) -> None:
    """The rotating-frame roots at one speed, with whirl, log decrement and damping ratio.

    Log decrement = -2 pi lambda / |omega_f| and damping ratio =
    -lambda / sqrt(lambda^2 + omega_f^2), with lambda the real part and
    omega_f the fixed-frame frequency of the dominant whirl component.
    With --method floquet: the characteristic exponents of the periodic
    system (anisotropic supports), their multipliers' moduli and the growth
    rate of the least stable motion.
    """
    with user_errors():
        if not math.isfinite(speed_rpm) or speed_rpm < 0:
            raise OptionError(f"--speed-rpm must be a non-negative number, got {speed_rpm!r}")
        _, rotor_model = read_rotor(rotor)
        if method is EigMethod.floquet:
            _floquet(rotor, rotor_model, speed_rpm, json_)
            return
        from asymrotor_cli.analyses.root_evaluation import eig_roots

        root_set = eig_roots(rotor_model, speed_rpm / RPM_PER_RAD_S, method=method.value,
                             frequency_factor=frequency_factor)
        from asymrotor_cli.outputs.json_records import eig_record, to_json

        if json_:
            typer.echo(to_json(eig_record(root_set)), nl=False)
        else:
            typer.echo(_eig_text(rotor, root_set))
        status = report_incomplete(root_set.complete, root_set.warnings, accept_incomplete)
    if status:
        raise typer.Exit(status)


def _floquet(rotor: Path, rotor_model: Any, speed_rpm: float, json_: bool) -> None:
    """``eig --method floquet``: the Floquet exponents at one speed, as text or JSON."""
    if not speed_rpm > 0:
        raise OptionError("--method floquet needs a running speed above 0 (the period is pi/Omega)")
    from asymrotor_cli.outputs.json_records import floquet_record, to_json
    from asymrotor_cli.solvers.floquet import floquet_exponents

    record = floquet_record(floquet_exponents(rotor_model, speed_rpm / RPM_PER_RAD_S))
    if json_:
        typer.echo(to_json(record), nl=False)
        return
    verdict = "UNSTABLE" if record["unstable_count"] else "stable"
    lines = [
        f"{rotor.name} at {record['speed_rpm']:.6g} rpm: {len(record['exponents'])} Floquet exponents "
        f"(method floquet, period {record['period_s']:.6g} s, {record['steps']} steps, "
        f"monodromy error {record['monodromy_error']:.2g})",
        f"  {verdict}: {record['unstable_count']} multipliers outside the unit circle; "
        f"largest growth rate {record['max_real_per_s']:.6g} 1/s",
        f"  {'real_per_s':>13} {'imag_rot_rad_s':>15} {'|multiplier|':>13}  (imaginary parts modulo 2 Omega)",
    ]
    for e in record["exponents"]:
        lines.append(f"  {e['real_per_s']:>13.6g} {e['imag_rot_rad_per_s']:>15.6g} {e['multiplier_modulus']:>13.10g}")
    typer.echo("\n".join(lines))


def _hill_text(rotor: Path, root_set: Any) -> str:
    """``eig`` on anisotropic supports: exponents by Hill's method, with multipliers and principal harmonics."""
    from asymrotor_cli.outputs.json_records import eig_record

    record = eig_record(root_set)
    state = "complete" if root_set.complete else "INCOMPLETE"
    verdict = "UNSTABLE" if record["unstable_count"] else "stable"
    growth = record["max_real_per_s"]
    lines = [
        f"{rotor.name} at {record['speed_rpm']:.6g} rpm: {len(root_set.roots)} roots standing for "
        f"{record['exponent_count']} characteristic exponents (method hill, N = {root_set.harmonics}: harmonics "
        f"-{root_set.harmonics}..{root_set.harmonics} of 2 Omega; search {state}, "
        f"|Im S| <= {root_set.region.max_imag:.6g} rad/s)",
        f"  {verdict}: {record['unstable_count']} unstable exponent(s); largest growth rate "
        f"{growth if growth is not None else float('nan'):.6g} 1/s",
        "  whirl_hz, log_dec and zeta refer to the principal frequency: the dominant whirl component of the "
        "principal harmonic n (which turns at S + 2 i n Omega); |mu| is the multiplier modulus over pi/Omega",
        f"  {'real_per_s':>13} {'imag_rot_rad_s':>15} {'|mu|':>11} {'n':>3} {'share':>6} {'whirl_hz':>11}"
        f" {'whirl':>9} {'log_dec':>10} {'zeta':>10}",
    ]
    for r, e in zip(root_set.roots, record["roots"]):
        lines.append(
            f"  {r.real_per_s:>13.6g} {r.imag_rotating_rad_per_s:>15.8g} {e['multiplier_modulus']:>11.7g}"
            f" {r.harmonic_order:>3d} {r.harmonic_share:>6.3f} {r.whirl_frequency_hz:>11.6g}"
            f" {r.whirl:>9} {r.log_decrement:>10.4g} {r.damping_ratio:>10.4g}"
        )
    return "\n".join(lines)


def _eig_text(rotor: Path, root_set: Any) -> str:
    if root_set.method == "hill":
        return _hill_text(rotor, root_set)
    state = "complete" if root_set.complete else "INCOMPLETE"
    lines = [
        f"{rotor.name} at {root_set.speed * RPM_PER_RAD_S:.6g} rpm: {len(root_set.roots)} roots "
        f"(method {root_set.method}, search {state}, |Im S| <= {root_set.region.max_imag:.6g} rad/s)",
        "  each conjugate pair is listed once, with Im S >= 0: its mirror S* is a root too and is left out",
        f"  {'real_per_s':>13} {'imag_rot_rad_s':>15} {'whirl_hz':>11} {'whirl':>9} {'log_dec':>10} {'zeta':>10}",
    ]
    for r in root_set.roots:
        lines.append(
            f"  {r.real_per_s:>13.6g} {r.imag_rotating_rad_per_s:>15.8g} {r.whirl_frequency_hz:>11.6g}"
            f" {r.whirl:>9} {r.log_decrement:>10.4g} {r.damping_ratio:>10.4g}"
        )
    return "\n".join(lines)


def schema(
    study: Annotated[bool, typer.Option("--study", help="The study file format instead (asymrotor study).")] = False,
) -> None:
    """Print the JSON Schema of the rotor file format (or, with --study, of the study file format)."""
    with user_errors():
        from asymrotor_cli.outputs.json_records import to_json

        if study:
            from asymrotor_cli.rotorfile.study_spec import study_file_schema

            typer.echo(to_json(study_file_schema()), nl=False)
            return
        from asymrotor_cli.rotorfile.spec import rotor_file_schema

        typer.echo(to_json(rotor_file_schema()), nl=False)


def register(app: typer.Typer) -> None:
    """Add the ``model``, ``eig`` and ``schema`` commands to the ``asymrotor`` app."""
    app.command()(model)
    app.command()(eig)
    app.command()(schema)

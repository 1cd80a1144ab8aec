"""Loading a rotor file: read, validate, assemble."""

from __future__ import annotations

import os

from asymrotor_cli.model.rotor import RotorModel
from asymrotor_cli.rotorfile.assembly import build_model
from asymrotor_cli.rotorfile.document import RotorDocument, read_rotor_document
from asymrotor_cli.rotorfile.spec import RotorFileSpec
from asymrotor_cli.rotorfile.validation import validate_data

__all__ = [
    "load_rotor",
    "validate_document",
]


# --------------------------------------------------------------------------
# Public entry points
# --------------------------------------------------------------------------


def load_rotor(path: str | os.PathLike[str]) -> RotorModel:
    """Read, validate and lump a rotor file: the model the solvers use.

    Parameters
    ----------
    path : str or path-like
        The rotor file (YAML).

    Returns
    -------
    RotorModel
        All SI: lengths [m], masses [kg], speeds [rad/s].

    Raises
    ------
    RotorFileError
        For any problem with the file.
    """
    document = read_rotor_document(path)
    return build_model(validate_document(document), document.path, document.lines)


def validate_document(doc: RotorDocument) -> RotorFileSpec:
    """Validate a read rotor file and convert every quantity to SI.

    Parameters
    ----------
    doc : RotorDocument

    Returns
    -------
    RotorFileSpec

    Raises
    ------
    RotorFileError
        For the first problem found (earliest line), with its line and path.
    """
    return validate_data(doc.data, doc.path, doc.lines)

"""Validation of plain rotor-file data, and one-line messages for its problems."""

from __future__ import annotations

import difflib
import math
import types
import typing
from collections.abc import Mapping
from typing import Annotated, Any, Union

from pydantic import (
    BaseModel,
    ValidationError,
)

from asymrotor_cli.errors import RotorFileError
from asymrotor_cli.rotorfile import units
from asymrotor_cli.rotorfile.field_paths import (
    FieldPath,
    LineMap,
    format_path,
    one_line,
)
from asymrotor_cli.rotorfile.quantities import PathError
from asymrotor_cli.rotorfile.spec import SHAPE_TYPES, RotorFileSpec

__all__ = [
    "validate_data",
    "model_keys",
    "unwrap_annotation",
    "shape_members",
    "field_by_alias",
]


# --------------------------------------------------------------------------
# Validation and error translation
# --------------------------------------------------------------------------




def validate_data(raw: Any, source: str, lines: LineMap | None = None,
                  spec: type[BaseModel] = RotorFileSpec) -> Any:
    """Validate plain rotor-file data (as from YAML) and convert it to SI.

    Parameters
    ----------
    raw : dict
        Plain data of a rotor file.
    source : str
        Label of the data in messages (a file path).
    lines : LineMap, optional
        Line numbers of the field paths, if known.
    spec : pydantic model class
        The file format: :class:`RotorFileSpec` (default), or another file
        format built from the same field types (a study file).

    Returns
    -------
    RotorFileSpec
        Or an instance of ``spec``.

    Raises
    ------
    RotorFileError
    """
    lines = lines or LineMap()
    if not isinstance(raw, dict):
        raise RotorFileError(
            source,
            f"expected a mapping of keys at the top level, got {units.describe_value(raw)}",
            lines.line(()),
        )
    try:
        return spec.model_validate(raw)
    except ValidationError as error:
        details = error.errors(include_url=False)
        line, path, message = min(
            (_locate_problem(detail, raw, lines, spec) for detail in details), key=_problem_order
        )
        raise RotorFileError(source, message, line, format_path(path) or None) from None


def _locate_problem(
    detail: Mapping[str, Any], raw: Any, lines: LineMap, spec: type[BaseModel]
) -> tuple[int | None, FieldPath, str]:
    """(line, path, message) of one pydantic error."""
    path, message, key = _translate(detail, raw, spec)
    if detail["type"] == "missing":
        # The parent mapping's line; none for a key missing at the top level.
        line = lines.line(path[:-1]) if len(path) > 1 else None
    else:
        line = lines.line(path, key=key)
    return line, path, message


def _problem_order(problem: tuple[int | None, FieldPath, str]) -> tuple[bool, float]:
    """Report located problems first, earliest line first; missing keys last.

    A misspelt key (``station:``) also makes a required key missing; the
    unknown key, with its "did you mean", is the useful report.
    """
    line, _, message = problem
    return message.startswith("missing required key"), math.inf if line is None else line


def _translate(detail: Mapping[str, Any], raw: Any, spec: type[BaseModel]) -> tuple[FieldPath, str, bool]:
    """(raw path, message, whether the key's line is meant) of one pydantic error."""
    path, owner = _resolve_loc(tuple(detail["loc"]), spec)
    kind = detail["type"]
    found = units.describe_value(detail.get("input"))
    error = (detail.get("ctx") or {}).get("error")
    shapes = ", ".join(SHAPE_TYPES)
    if isinstance(error, PathError):
        return (*path, *error.path), str(error), False
    if kind == "value_error" and error is not None:
        return path, str(error), False
    if kind == "extra_forbidden":
        return path, _unknown_key(path[-1], owner), True
    if kind == "missing":
        return path, f'missing required key "{path[-1]}"', False
    if kind == "too_long":
        context = detail.get("ctx") or {}
        return path, (f"at most {context.get('max_length')} entries are allowed (the work of an analysis "
                      f"grows with them), got {context.get('actual_length')}"), False
    if kind == "union_tag_invalid":
        tag = units.describe_value(_get(raw, (*path, "type")))
        return (*path, "type"), f"unknown shape type {tag}; expected one of: {shapes}", False
    if kind == "union_tag_not_found":
        return (*path, "type"), f'missing required key "type" (one of: {shapes})', False
    if kind in ("model_type", "model_attributes_type", "dict_type"):
        return path, f"expected a mapping, got {found}", False
    if kind in ("list_type", "tuple_type"):
        return path, f"expected a list, got {found}", False
    if kind == "too_short":  # only ``stations`` has a minimum length
        return path, "expected at least one station, got an empty list", False
    return path, one_line(detail.get("msg", "invalid value")), False


def _get(raw: Any, path: FieldPath) -> Any:
    for part in path:
        try:
            raw = raw[part]
        except (KeyError, IndexError, TypeError):
            return None
    return raw


def _unknown_key(key: Any, owner: Any) -> str:
    allowed = model_keys(owner)
    message = f'unknown key "{one_line(str(key))[:40]}"'
    close = difflib.get_close_matches(str(key), allowed, n=1)
    if close:
        message += f' (did you mean "{close[0]}"?)'
    if allowed:
        message += f"; expected one of: {', '.join(allowed)}"
    return message


def model_keys(owner: Any) -> list[str]:
    if isinstance(owner, type) and issubclass(owner, BaseModel):
        return [info.alias or name for name, info in owner.model_fields.items()]
    return []


def unwrap_annotation(annotation: Any) -> Any:
    """Strip Annotated and Optional from a type annotation."""
    while True:
        origin = typing.get_origin(annotation)
        if origin is Annotated:
            annotation = typing.get_args(annotation)[0]
            continue
        if origin in (Union, types.UnionType):
            args = [arg for arg in typing.get_args(annotation) if arg is not type(None)]
            if len(args) == 1:
                annotation = args[0]
                continue
        return annotation


def shape_members(annotation: Any) -> dict[str, type[BaseModel]]:
    """Tag -> model of a discriminated union of models, else empty."""
    if typing.get_origin(annotation) not in (Union, types.UnionType):
        return {}
    members: dict[str, type[BaseModel]] = {}
    for arg in typing.get_args(annotation):
        if isinstance(arg, type) and issubclass(arg, BaseModel) and "type" in arg.model_fields:
            members[typing.get_args(arg.model_fields["type"].annotation)[0]] = arg
    return members


def field_by_alias(model: type[BaseModel], key: Any) -> Any:
    for name, info in model.model_fields.items():
        if (info.alias or name) == key:
            return info
    return None


def _child_type(current: Any, part: Any) -> Any:
    """Type found under ``part`` of a value of type ``current`` (None if unknown)."""
    if isinstance(current, type) and issubclass(current, BaseModel):
        info = field_by_alias(current, part)
        return None if info is None else unwrap_annotation(info.annotation)
    origin = typing.get_origin(current)
    args = typing.get_args(current)
    if origin in (tuple, list) and args:
        return unwrap_annotation(args[0])
    if origin is dict and len(args) == 2:
        return unwrap_annotation(args[1])
    return None


def _resolve_loc(loc: tuple[Any, ...], spec: type[BaseModel]) -> tuple[FieldPath, Any]:
    """Raw field path of a pydantic location, and the type owning its last part.

    Discriminator tags and dict-key markers that pydantic inserts are dropped.
    """
    path: list[Any] = []
    current: Any = spec
    owner: Any = spec
    for part in loc:
        members = shape_members(current)
        if members and part in members:
            current = members[part]
            continue
        if part == "[key]":
            continue
        owner = current
        path.append(part)
        current = _child_type(current, part)
    return tuple(path), owner



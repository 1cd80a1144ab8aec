"""Safe reading of YAML files into plain data with the line of every field path.

Used for rotor files (:mod:`asymrotor_cli.rotorfile.document`), but knows nothing of
their format.  The defences, in order:

* only regular files, at most :data:`MAX_FILE_BYTES`, refused before parsing
  (and never more than that read, whatever the file claims to be);
* UTF-8 text only;
* the YAML is *composed* by PyYAML's safe loader (a node graph, nothing
  constructed), then turned into plain data here: dicts with text keys,
  lists, str, int, float, bool and None.  Every explicit tag other than the
  standard scalar ones (``!!python/object/apply:...``, ``!!binary``,
  ``!custom``) is refused, so no tag can run code or build objects;
* duplicate keys at any level are refused (PyYAML silently keeps the last);
* aliases are expanded into independent copies, and every node visited counts
  against :data:`MAX_NODES`, so an alias bomb stops after a fraction of a
  second; recursive aliases and nesting deeper than :data:`MAX_DEPTH` are
  refused;
* ``<<`` merge keys work as in YAML 1.1 (explicit keys win);
* integers are read as in YAML 1.2: ``010`` is ten and ``1:30`` is text, not
  the base-60 number 90.

Every problem is a :class:`~asymrotor_cli.errors.RotorFileError` with the
line (1-based) and the field path where known.
"""

from __future__ import annotations

import re
import stat
import types
import typing
from pathlib import Path
from typing import Any

import yaml
from yaml.composer import Composer
from yaml.parser import Parser
from yaml.reader import Reader
from yaml.resolver import Resolver
from yaml.scanner import Scanner

from asymrotor_cli.errors import RotorFileError
from asymrotor_cli.rotorfile.field_paths import (
    FieldPath,
    LineMap,
    format_path,
    one_line,
)
from asymrotor_cli.rotorfile.units import describe_value

__all__ = [
    "MAX_FILE_BYTES",
    "MAX_NODES",
    "MAX_DEPTH",
    "read_limited_bytes",
    "decode_text",
    "parse_yaml",
]

#: Largest file read, in bytes; larger files are refused unread.
MAX_FILE_BYTES = 1 << 20
#: Most YAML nodes a file may hold after alias expansion (alias bombs).
MAX_NODES = 200_000
#: Deepest nesting of mappings and lists (a rotor file needs about six).
MAX_DEPTH = 32

def parse_yaml(text: str, source: str) -> tuple[Any, LineMap]:
    """Safely parse YAML text into plain data and the lines of its field paths.

    Parameters
    ----------
    text : str
        YAML text (a single document).
    source : str
        Label of the text in messages (normally the file path).

    Returns
    -------
    data : Any
        Plain data; None for an empty document (only blanks and comments).
    lines : LineMap

    Raises
    ------
    RotorFileError
        For invalid YAML, tags, duplicate or non-text keys, recursive aliases,
        too deep nesting or more than :data:`MAX_NODES` nodes.
    """
    node = _compose(text, source)
    if node is None:
        return None, LineMap()
    builder = _PlainBuilder(source)
    data = builder.build(node, (), 0)
    lines = LineMap(types.MappingProxyType(builder.lines), types.MappingProxyType(builder.key_lines))
    return data, lines


def read_limited_bytes(path: Path, label: str) -> bytes:
    """The bytes of a regular file of at most :data:`MAX_FILE_BYTES`.

    Parameters
    ----------
    path : Path
        The file.
    label : str
        How to name the file in messages.

    Returns
    -------
    bytes

    Raises
    ------
    RotorFileError
        If the file is missing, a directory, not a regular file (a device or
        a pipe, which could block or never end), too large, or unreadable.
    """
    try:
        info = path.stat()
    except FileNotFoundError:
        raise RotorFileError(label, "no such file") from None
    except NotADirectoryError:
        raise RotorFileError(label, "no such file (a part of the path is not a directory)") from None
    except OSError as error:
        raise RotorFileError(label, f"cannot be read ({error.strerror or error})") from None
    if stat.S_ISDIR(info.st_mode):
        raise RotorFileError(label, "is a directory; expected a rotor file (YAML)")
    if not stat.S_ISREG(info.st_mode):
        raise RotorFileError(label, "is not a regular file; expected a rotor file (YAML)")
    if info.st_size > MAX_FILE_BYTES:
        raise RotorFileError(label, _too_large(info.st_size))
    try:
        with path.open("rb") as stream:
            raw = stream.read(MAX_FILE_BYTES + 1)
    except PermissionError:
        raise RotorFileError(label, "cannot be read (permission denied)") from None
    except OSError as error:
        raise RotorFileError(label, f"cannot be read ({error.strerror or error})") from None
    if len(raw) > MAX_FILE_BYTES:
        raise RotorFileError(label, _too_large(None))
    return raw


def _too_large(size: int | None) -> str:
    """Message for a file over the limit; ``size`` None when only a read found it out."""
    found = f"is {size} bytes" if size is not None else f"is over {MAX_FILE_BYTES} bytes"
    return f"{found}; rotor files are limited to {MAX_FILE_BYTES} bytes ({MAX_FILE_BYTES // 2**20} MiB)"


def decode_text(raw: bytes, label: str) -> str:
    """Decode UTF-8 (with or without a byte-order mark).

    Parameters
    ----------
    raw : bytes
    label : str
        How to name the file in messages.

    Returns
    -------
    str

    Raises
    ------
    RotorFileError
        With the line of the first byte that is not UTF-8.
    """
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        line = raw.count(b"\n", 0, error.start) + 1
        raise RotorFileError(
            label, f"is not UTF-8 text (byte 0x{raw[error.start]:02x} cannot be decoded)", line
        ) from None


class _TooManyNodes(Exception):
    """Raised while composing once a document has more than MAX_NODES nodes."""

    def __init__(self, line: int) -> None:
        super().__init__(line)
        self.line = line


class _CountingComposer(Composer):
    """PyYAML's composer, stopping early when a document has too many nodes."""

    def compose_node(self, parent: Any, index: Any) -> Any:
        self._node_count = getattr(self, "_node_count", 0) + 1
        if self._node_count > MAX_NODES:
            raise _TooManyNodes(self.peek_event().start_mark.line + 1)
        return super().compose_node(parent, index)


if getattr(yaml, "__with_libyaml__", False):
    from yaml._yaml import CParser as _EventSource

    class _Loader(_EventSource, _CountingComposer, Resolver):
        """libyaml's parser (iterative, fast) for events, PyYAML's composer for nodes.

        libyaml's own composer recurses in C and crashes on deeply nested
        input; the Python composer raises RecursionError instead.
        """

        def __init__(self, stream: str) -> None:
            _EventSource.__init__(self, stream)
            _CountingComposer.__init__(self)
            Resolver.__init__(self)

        get_single_node = _CountingComposer.get_single_node
        compose_document = _CountingComposer.compose_document
        compose_node = _CountingComposer.compose_node

else:  # pragma: no cover - PyYAML without libyaml

    class _Loader(Reader, Scanner, Parser, _CountingComposer, Resolver):
        """The pure-Python safe composition pipeline."""

        def __init__(self, stream: str) -> None:
            Reader.__init__(self, stream)
            Scanner.__init__(self)
            Parser.__init__(self)
            _CountingComposer.__init__(self)
            Resolver.__init__(self)


def _compose(text: str, source: str) -> yaml.Node | None:
    """Compose the YAML node graph safely (nothing is constructed)."""
    loader = None
    try:
        loader = _Loader(text)
        return loader.get_single_node()
    except yaml.MarkedYAMLError as error:
        if "maximum nesting depth" in str(error):
            # PyYAML >= 6.0.4 has a nesting limit of its own: same answer as ours
            raise RotorFileError(
                source, f"nested too deeply (more than {MAX_DEPTH} levels of lists and mappings)"
            ) from None
        mark = error.problem_mark or error.context_mark
        line = None if mark is None else mark.line + 1
        raise RotorFileError(source, f"invalid YAML: {_yaml_problem(error)}", line) from None
    except yaml.reader.ReaderError as error:
        line = text.count("\n", 0, error.position) + 1
        raise RotorFileError(
            source,
            f"invalid YAML: the character #x{error.character:04x} is not allowed in a YAML file",
            line,
        ) from None
    except yaml.YAMLError as error:
        raise RotorFileError(source, f"invalid YAML: {one_line(str(error))}") from None
    except _TooManyNodes as error:
        raise RotorFileError(source, _too_many_nodes(), error.line) from None
    except RecursionError:
        raise RotorFileError(
            source, f"nested too deeply (more than {MAX_DEPTH} levels of lists and mappings)"
        ) from None
    finally:
        if loader is not None:
            loader.dispose()


def _too_many_nodes() -> str:
    return (
        f"the file holds more than {MAX_NODES} YAML values after expanding aliases "
        "(an alias bomb?); a rotor file needs far fewer"
    )


def _yaml_problem(error: yaml.MarkedYAMLError) -> str:
    parts = [part for part in (error.context, error.problem) if part]
    return one_line(", ".join(parts) or "cannot be parsed")




def _node_line(node: yaml.Node) -> int:
    return node.start_mark.line + 1


_TAG = "tag:yaml.org,2002:"
_SCALAR_TAGS = frozenset(
    _TAG + name for name in ("str", "int", "float", "bool", "null", "timestamp", "value")
)
_DECIMAL_RE = re.compile(r"^[-+]?[0-9][0-9_]*$")


class _PlainBuilder:
    """Turns a composed YAML node graph into plain data, recording lines.

    Aliases are expanded into independent copies; every node visited counts
    against :data:`MAX_NODES`, so an alias bomb stops early.
    """

    def __init__(self, source: str) -> None:
        self.source = source
        self.nodes = 0
        self.lines: dict[FieldPath, int] = {}
        self.key_lines: dict[FieldPath, int] = {}
        self._active: set[int] = set()
        self._merging: set[int] = set()

    def build(self, node: yaml.Node, path: FieldPath, depth: int) -> Any:
        """Plain value of ``node`` found at ``path``."""
        self._charge(node, path, depth)
        self.lines.setdefault(path, _node_line(node))
        if id(node) in self._active:
            self._fail(node, path, "a recursive alias (an anchor used inside itself)")
        self._active.add(id(node))
        try:
            if isinstance(node, yaml.ScalarNode):
                return self._scalar(node, path)
            if isinstance(node, yaml.SequenceNode):
                self._expect_tag(node, path, _TAG + "seq")
                return [self.build(item, (*path, i), depth + 1) for i, item in enumerate(node.value)]
            self._expect_tag(node, path, _TAG + "map")
            return self._mapping(node, path, depth)
        finally:
            self._active.discard(id(node))

    def _charge(self, node: yaml.Node, path: FieldPath, depth: int) -> None:
        self.nodes += 1
        if self.nodes > MAX_NODES:
            self._fail(node, path, _too_many_nodes())
        if depth > MAX_DEPTH:
            self._fail(
                node, path[:3], f"nested too deeply (more than {MAX_DEPTH} levels of lists and mappings)"
            )

    def _fail(self, node: yaml.Node, path: FieldPath, message: str) -> typing.NoReturn:
        raise RotorFileError(self.source, message, _node_line(node), format_path(path) or None)

    def _expect_tag(self, node: yaml.Node, path: FieldPath, tag: str) -> None:
        if node.tag != tag:
            self._fail(node, path, _tag_message(node.tag))

    def _scalar(self, node: yaml.ScalarNode, path: FieldPath) -> Any:
        tag = node.tag
        if tag not in _SCALAR_TAGS:
            self._fail(node, path, _tag_message(tag))
        text = node.value
        if tag in (_TAG + "str", _TAG + "timestamp", _TAG + "value"):
            return text
        if tag in (_TAG + "int", _TAG + "float") and ":" in text:
            return text  # YAML 1.1 base 60 ("1:30" = 90); YAML 1.2 reads text
        try:
            if tag == _TAG + "int" and _DECIMAL_RE.match(text):
                return int(text.replace("_", ""))  # YAML 1.2: "010" is ten, not eight
            return yaml.SafeLoader.yaml_constructors[tag](_SCALAR_CONSTRUCTOR, node)
        except (ValueError, KeyError, TypeError, yaml.YAMLError):
            pass  # e.g. "!!int abc", "!!bool maybe", or more digits than Python converts
        kind = {"int": "a whole number", "float": "a number", "bool": "true or false"}
        self._fail(node, path, f"cannot read {describe_value(text)} as {kind[tag[len(_TAG):]]}")

    def _mapping(self, node: yaml.MappingNode, path: FieldPath, depth: int) -> dict[str, Any]:
        result: dict[str, Any] = {}
        for key, (key_node, value_node) in self._entries(node, path, depth).items():
            self.key_lines.setdefault((*path, key), _node_line(key_node))
            result[key] = self.build(value_node, (*path, key), depth + 1)
        return result

    def _entries(self, node: yaml.MappingNode, path: FieldPath, depth: int) -> dict[str, tuple[yaml.Node, yaml.Node]]:
        """Entries of a mapping: explicit keys first, then ``<<`` merges that do not clash.

        Every entry a merge brings counts against :data:`MAX_NODES` (whether or
        not an explicit key wins over it), and each level of merges inside
        merges against :data:`MAX_DEPTH`, so merge keys cannot get past the
        alias-bomb guard; a mapping merged into itself is refused.
        """
        explicit: dict[str, tuple[yaml.Node, yaml.Node]] = {}
        merges: list[yaml.Node] = []
        for key_node, value_node in node.value:
            if key_node.tag == _TAG + "merge":
                merges.append(value_node)
                continue
            key = self._key(key_node, path)
            if key in explicit:
                first = _node_line(explicit[key][0])
                self._fail(
                    key_node,
                    (*path, key),
                    f'duplicate key "{key}" (first on line {first}); YAML would silently keep '
                    "only the last one: remove one of them",
                )
            explicit[key] = (key_node, value_node)
        for merge in merges:
            for source in self._merge_sources(merge, path):
                self._charge(source, path, depth + 1)
                if id(source) in self._merging:
                    self._fail(source, path, "a recursive merge key (a mapping merged into itself with <<)")
                self._merging.add(id(source))
                try:
                    merged = self._entries(source, path, depth + 1)
                finally:
                    self._merging.discard(id(source))
                for key, entry in merged.items():
                    self._charge(entry[0], path, depth + 1)
                    explicit.setdefault(key, entry)
        return explicit

    def _merge_sources(self, node: yaml.Node, path: FieldPath) -> list[yaml.MappingNode]:
        sources = node.value if isinstance(node, yaml.SequenceNode) else [node]
        for source in sources:
            if not isinstance(source, yaml.MappingNode):
                self._fail(source, path, "a merge key (<<) needs a mapping or a list of mappings")
        return list(sources)

    def _key(self, key_node: yaml.Node, path: FieldPath) -> str:
        if not isinstance(key_node, yaml.ScalarNode):
            self._fail(key_node, path, "a key must be a plain name, not a list or a mapping")
        key = self._scalar(key_node, path)
        if not isinstance(key, str):
            self._fail(
                key_node,
                path,
                f"a key must be text, got {describe_value(key)} (quote it)",
            )
        return key


_SCALAR_CONSTRUCTOR = yaml.SafeLoader("")


def _tag_message(tag: str) -> str:
    shown = tag.replace(_TAG, "!!")
    return (
        f'the YAML tag "{one_line(shown)[:60]}" is not allowed; a rotor file holds plain '
        "values only (numbers, text, true/false, lists and mappings)"
    )

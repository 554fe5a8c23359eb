"""Flat YAML configuration files read with YAML 1.2 (core schema) rules and their line numbers.

What a person writes is what is read: ``010`` is ten, ``1:30`` and ``1_000`` are text, ``1e7`` and
``1e-9`` are numbers (YAML 1.1 readers such as PyYAML read ``1:30`` as 90 and ``010`` as 8, and
``1e7`` as text). ruamel.yaml parses the file; plain scalars are resolved here by the YAML 1.2 core
schema regular expressions, so no reader version changes the answer. Quoted scalars are text.

Refused, each naming the file and line: aliases (``*name``; a few hundred bytes of nested aliases
expand to gigabytes), keys that are not plain text (a list or a mapping as a key), values that are
not single scalars (the files are flat), duplicate keys, explicit tags other than the core ones.
Values shown in messages are cut to a readable length.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from seated_occupant._checks import describe
from seated_occupant.errors import ConfigFileError
from seated_occupant.io._text import read_text_file

__all__ = ["FlatMapping", "read_flat_mapping", "resolve_plain_scalar"]

_CORE = "tag:yaml.org,2002:"
_NULL = re.compile(r"null|Null|NULL|~|")
_BOOL = {"true": True, "True": True, "TRUE": True, "false": False, "False": False, "FALSE": False}
_INT10 = re.compile(r"[-+]?[0-9]+")
_INT8 = re.compile(r"0o[0-7]+")
_INT16 = re.compile(r"0x[0-9a-fA-F]+")
_FLOAT = re.compile(r"[-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?")
_INF = re.compile(r"[-+]?\.(inf|Inf|INF)")
_NAN = re.compile(r"\.(nan|NaN|NAN)")
_MAX_DIGITS = 4300  # Python's own limit for int(str); longer is not a number anyone meant


def resolve_plain_scalar(text: str) -> Any:  # Any: parsed YAML values of any type
    """The value of an unquoted YAML 1.2 scalar under the core schema (null, bool, int, float or str)."""
    if _NULL.fullmatch(text):
        return None
    if text in _BOOL:
        return _BOOL[text]
    if len(text) <= _MAX_DIGITS:
        if _INT10.fullmatch(text):
            return int(text, 10)
        if _INT8.fullmatch(text):
            return int(text[2:], 8)
        if _INT16.fullmatch(text):
            return int(text[2:], 16)
        if _FLOAT.fullmatch(text):
            return float(text)
    if _INF.fullmatch(text):
        return float("-inf") if text.startswith("-") else float("inf")
    if _NAN.fullmatch(text):
        return float("nan")
    return text


@dataclass(frozen=True)
class FlatMapping:
    """The values of a flat YAML mapping, the line (1-based) of each key and of the mapping itself."""

    values: dict[str, Any]
    lines: dict[str, int]
    first_line: int
    last_line: int


def read_flat_mapping(path: str | Path, *, what: str) -> FlatMapping:
    """Read the flat mapping in ``path``; ConfigFileError names ``what``, the file and the line."""
    from ruamel.yaml import YAML  # local: keeps `--help` of the commands fast
    from ruamel.yaml.error import YAMLError
    from ruamel.yaml.events import AliasEvent
    from ruamel.yaml.nodes import MappingNode, ScalarNode

    file = Path(path)
    where = f"{what} {str(file)!r}"
    text = read_text_file(file, where=where, error=ConfigFileError)
    if "\x00" in text:
        raise ConfigFileError(f"{where}: not a UTF-8 text file (a NUL character)")
    yaml = YAML(typ="safe", pure=True)
    try:
        for event in yaml.parse(text):  # before composing: an alias is refused before anything expands
            if isinstance(event, AliasEvent):
                raise ConfigFileError(
                    f"{where} line {event.start_mark.line + 1}: alias *{describe(event.anchor)[1:-1]}, expected a "
                    "plain value (aliases are not read in these files; write the value out)")
        root = yaml.compose(text)
    except YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f" line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ConfigFileError(f"{where}{at}: not valid YAML ({describe(problem, limit=120)[1:-1]})") from None
    if not isinstance(root, MappingNode):
        kind = "an empty file" if root is None else _kind(root)
        raise ConfigFileError(f"{where}: {kind}, expected a mapping of parameter names to values")
    values: dict[str, Any] = {}
    lines: dict[str, int] = {}
    for key_node, value_node in root.value:
        line = key_node.start_mark.line + 1
        if not isinstance(key_node, ScalarNode):
            raise ConfigFileError(f"{where} line {line}: {_kind(key_node)} as a key, expected a parameter name")
        key = key_node.value
        if key in values:
            raise ConfigFileError(f"{where} line {line}: key {describe(key)} is given twice")
        if not isinstance(value_node, ScalarNode):
            raise ConfigFileError(
                f"{where} line {value_node.start_mark.line + 1}: key {describe(key)}: {_kind(value_node)}, "
                "expected a single value")
        values[key] = _scalar(value_node, where)
        lines[key] = line
    return FlatMapping(values, lines, root.start_mark.line + 1, root.end_mark.line + 1)


def _scalar(node: Any, where: str) -> Any:  # Any: parsed YAML values of any type
    tag = str(node.tag)
    if node.style is None and tag in (_CORE + "int", _CORE + "float", _CORE + "bool", _CORE + "null",
                                      _CORE + "str"):
        value = resolve_plain_scalar(node.value)
        # ruamel tags a plain scalar that looks like a number str only when the file says !!str.
        return node.value if tag == _CORE + "str" and not isinstance(value, str) else value
    if tag == _CORE + "str":
        return node.value
    raise ConfigFileError(f"{where} line {node.start_mark.line + 1}: tag {describe(tag)}, expected a plain value")


def _kind(node: Any) -> str:  # Any: parsed YAML values of any type
    from ruamel.yaml.nodes import MappingNode, SequenceNode

    if isinstance(node, SequenceNode):
        return "a list"
    if isinstance(node, MappingNode):
        return "a mapping"
    return f"the value {describe(node.value)}"

"""Message definitions read from the installed ``.msg`` files (ament index).

The ROS wheels install ``share/<pkg>/msg/<Type>.msg``; this module finds them through
``ament_index_python``, parses them into :class:`MsgDef` records (fields only; constants are
kept in the text but carry no data) and resolves the closure of nested types.  It is used to
generate the ``ros2msg`` schema text of bags (:mod:`bags.schema`) and the CDR layout of
:mod:`msgs_py.cdr`.  No rclpy import.
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass
from pathlib import Path

from msgs_py import ros_env  # noqa: F401  (sets AMENT_PREFIX_PATH before ament_index)
from msgs_py.errors import MsgDefError

#: Primitive type name -> size in bytes in CDR (``string``/``wstring`` are variable: 0).
PRIMITIVE_SIZES: dict[str, int] = {
    "bool": 1, "byte": 1, "char": 1, "int8": 1, "uint8": 1,
    "int16": 2, "uint16": 2,
    "int32": 4, "uint32": 4, "float32": 4,
    "int64": 8, "uint64": 8, "float64": 8,
    "string": 0, "wstring": 0,
}

#: Primitive type name -> ``struct`` format character of its CDR representation.
PRIMITIVE_FORMATS: dict[str, str] = {
    "bool": "?", "byte": "B", "char": "B", "int8": "b", "uint8": "B",
    "int16": "h", "uint16": "H",
    "int32": "i", "uint32": "I", "float32": "f",
    "int64": "q", "uint64": "Q", "float64": "d",
}

#: One-line key of every parse: ``type name`` or ``type NAME=value`` after comments are cut.
_ARRAY_RE = re.compile(r"^(?P<base>[^\[\]]+)(\[(?P<bound><=)?(?P<size>\d*)\])?$")


@dataclass(frozen=True)
class FieldType:
    """Type of one field.

    Attributes
    ----------
    base : str
        Primitive name (``float64``, ``string``...) or full type name ``pkg/msg/Type``.
    array : str
        ``""`` (scalar), ``"fixed"`` (``T[N]``) or ``"sequence"`` (``T[]``, ``T[<=N]``).
    size : int
        N of a fixed array, the bound of a bounded sequence, else 0.
    """

    base: str
    array: str = ""
    size: int = 0

    @property
    def is_primitive(self) -> bool:
        """True for primitives and strings (no nested definition)."""
        return self.base in PRIMITIVE_SIZES


@dataclass(frozen=True)
class Field:
    """One data field of a message: ``name``, :class:`FieldType` and the default value's
    text as written in the ``.msg`` file (``float64 w 1`` -> ``"1"``; ``""``: none)."""

    name: str
    type: FieldType
    default: str = ""


@dataclass(frozen=True)
class MsgDef:
    """A parsed ``.msg`` file: full type name, data fields, and the file text verbatim."""

    name: str
    fields: tuple[Field, ...]
    text: str

    @property
    def dependencies(self) -> tuple[str, ...]:
        """Nested type names used directly by the fields, in field order, unique."""
        seen: dict[str, None] = {}
        for f in self.fields:
            if not f.type.is_primitive:
                seen.setdefault(f.type.base, None)
        return tuple(seen)


def split_type_name(type_name: str) -> tuple[str, str]:
    """Split ``pkg/msg/Type`` (or ``pkg/Type``) into ``(pkg, Type)``."""
    parts = type_name.split("/")
    if len(parts) == 3 and parts[1] == "msg":
        return parts[0], parts[2]
    if len(parts) == 2:
        return parts[0], parts[1]
    raise MsgDefError(f"not a message type name: {type_name!r} (want pkg/msg/Type)")


def normalize_type_name(type_name: str) -> str:
    """Return ``pkg/msg/Type`` for ``pkg/msg/Type`` or ``pkg/Type``."""
    pkg, name = split_type_name(type_name)
    return f"{pkg}/msg/{name}"


def _parse_type(token: str, package: str, where: str) -> FieldType:
    m = _ARRAY_RE.match(token)
    if m is None:
        raise MsgDefError(f"{where}: cannot parse type {token!r}")
    base = m.group("base")
    if base.startswith(("string<=", "wstring<=")):
        base = base.split("<=")[0]
    if base not in PRIMITIVE_SIZES:
        base = normalize_type_name(base if "/" in base else f"{package}/{base}")
    if m.group(2) is None:
        return FieldType(base)
    size = int(m.group("size")) if m.group("size") else 0
    if m.group("bound") or not m.group("size"):
        return FieldType(base, "sequence", size)
    return FieldType(base, "fixed", size)


def parse_msg(type_name: str, text: str) -> MsgDef:
    """Parse the text of a ``.msg`` file of type ``type_name`` into a :class:`MsgDef`."""
    full = normalize_type_name(type_name)
    package = full.split("/")[0]
    fields: list[Field] = []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        where = f"{full} line {lineno}"
        parts = line.split(None, 1)
        if len(parts) < 2:
            raise MsgDefError(f"{where}: expected 'type name', got {raw.strip()!r}")
        type_token, rest = parts
        name = re.split(r"[\s=]", rest, maxsplit=1)[0]
        if "=" in rest and rest.split("=", 1)[0].strip() == name:
            continue  # constant: no data on the wire
        fields.append(Field(name, _parse_type(type_token, package, where), rest[len(name):].strip()))
    return MsgDef(full, tuple(fields), text)


def msg_file(type_name: str) -> Path:
    """Path of the installed ``.msg`` file of ``type_name`` (found through the ament index)."""
    from ament_index_python.packages import (PackageNotFoundError,
                                             get_package_share_directory)
    pkg, name = split_type_name(type_name)
    try:
        share = Path(get_package_share_directory(pkg))
    except (PackageNotFoundError, ValueError, LookupError) as exc:
        raise MsgDefError(f"message package {pkg!r} of {type_name!r} is not installed "
                          f"(ament index: {exc})") from None
    path = share / "msg" / f"{name}.msg"
    if not path.is_file():
        raise MsgDefError(f"no definition for {type_name!r}: {path} does not exist")
    return path


@functools.lru_cache(maxsize=None)
def load_msgdef(type_name: str) -> MsgDef:
    """Load and parse the installed definition of ``type_name`` (cached)."""
    full = normalize_type_name(type_name)
    return parse_msg(full, msg_file(full).read_text(encoding="utf-8"))


def dependency_closure(type_name: str) -> tuple[str, ...]:
    """All nested types of ``type_name`` (not itself), depth-first in first-use order."""
    root = normalize_type_name(type_name)
    order: dict[str, None] = {}

    def visit(name: str) -> None:
        for dep in load_msgdef(name).dependencies:
            if dep != root and dep not in order:
                order[dep] = None
                visit(dep)

    visit(root)
    return tuple(order)


@functools.lru_cache(maxsize=None)
def type_hash(type_name: str) -> str:
    """RIHS01 type hash of ``type_name`` from the installed ``.json`` type description.

    Returns ``""`` when the wheel ships no description (older distros).
    """
    import json
    full = normalize_type_name(type_name)
    path = msg_file(full).with_suffix(".json")
    if not path.is_file():
        return ""
    for entry in json.loads(path.read_text(encoding="utf-8")).get("type_hashes", []):
        if entry.get("type_name") == full:
            return str(entry.get("hash_string", ""))
    return ""

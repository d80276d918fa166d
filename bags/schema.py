"""``ros2msg`` schema text, built as rosbag2's recorder builds it from the installed ``.msg`` files.

This is a port of rosbag2's ``LocalMessageDefinitionSource::get_full_text`` (rosbag2_cpp,
``message_definitions/local_message_definition_source.cpp``, jazzy), so a bag of ours carries
the same schema text a ``ros2 bag record`` of the same types would:

* the top-level ``.msg`` file verbatim (no delimiter);
* then every dependency, depth-first, each once: ``"\\n"``, a line of 80 ``=``, a line
  ``MSG: <name>``, and that file verbatim (so a blank line precedes each delimiter);
* ``<name>`` is the dependency **as the field spells it** — ``std_msgs/Header`` for
  ``std_msgs/Header header``, and ``<package of the file>/<Type>`` for a bare ``Type`` (e.g.
  ``geometry_msgs/Point`` from ``Point position`` in ``geometry_msgs/Pose``).  rosbag2 never
  inserts ``/msg/``, and Foxglove's parser (``@foxglove/rosmsg``) matches a field's type to a
  ``MSG:`` block by exact name, so a ``MSG: std_msgs/msg/Header`` block is not found for a
  ``std_msgs/Header`` field (``tests/test_foxglove_decode.py``);
* a file's dependencies are found as rosbag2 finds them (the first token of every line that
  is not a primitive, a comment or a bounded string) and visited in sorted order (rosbag2
  keeps them in a ``std::set<std::string>``).

The one difference: rosbag2 treats ``wstring`` as a type name (and then falls back to IDL);
here it is a primitive, as in ``.msg``.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Callable

from bags.errors import BagTopicError
from msgs_py.errors import MsgDefError
from msgs_py.msgdef import MsgDef, msg_file, normalize_type_name, parse_msg, split_type_name

SEPARATOR = "=" * 80
SCHEMA_ENCODING = "ros2msg"
MESSAGE_ENCODING = "cdr"

#: rosbag2's MSG_FIELD_TYPE_REGEX: the first token of a line ("foo_msgs/Bar" in "foo_msgs/Bar[] bar").
_FIELD_TYPE_RE = re.compile(r"(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+")
#: rosbag2's PRIMITIVE_TYPES, plus ``wstring``.
_PRIMITIVES = frozenset({"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16",
                         "uint16", "int32", "uint32", "int64", "uint64", "string", "wstring"})


def msg_dependencies(text: str, package: str) -> list[str]:
    """Nested type names used by a ``.msg`` text, spelled as rosbag2 spells them, sorted.

    A name with a ``/`` is kept as written; a bare ``Type`` becomes ``package/Type``.
    """
    deps: set[str] = set()
    for m in _FIELD_TYPE_RE.finditer(text):
        name = m.group(1)
        if name in _PRIMITIVES:
            continue
        deps.add(name if "/" in name else f"{package}/{name}")
    return sorted(deps)


def full_text(type_name: str, read_msg: Callable[[str], str]) -> str:
    """Complete ``ros2msg`` definition of ``type_name``, as rosbag2 writes it.

    ``read_msg(name)`` returns the ``.msg`` file text of a type named ``pkg/Type`` or
    ``pkg/msg/Type`` (raises :class:`MsgDefError` when there is none).
    """
    seen: set[str] = set()

    def append(name: str, depth: int) -> str:
        if depth <= 0:
            raise MsgDefError(f"definition of {type_name!r} nests deeper than 50 types")
        text = read_msg(name)
        out = [text]
        for dep in msg_dependencies(text, split_type_name(name)[0]):
            if dep not in seen:
                seen.add(dep)
                out.append(f"\n{SEPARATOR}\nMSG: {dep}\n")
                out.append(append(dep, depth - 1))
        return "".join(out)

    return append(type_name, 50)


def installed_msg_text(type_name: str) -> str:
    """The installed ``.msg`` file of ``type_name``, byte for byte (as rosbag2 reads it)."""
    with open(msg_file(type_name), encoding="utf-8", newline="") as f:
        return f.read()


@functools.lru_cache(maxsize=None)
def ros2msg_schema(type_name: str) -> str:
    """Complete ``ros2msg`` definition of ``type_name`` (with all nested types)."""
    try:
        return full_text(type_name, installed_msg_text)
    except (MsgDefError, OSError) as exc:
        raise BagTopicError(f"cannot build schema of {type_name!r}: {exc}") from None


def parse_ros2msg_schema(type_name: str, text: str) -> dict[str, MsgDef]:
    """Split a ``ros2msg`` schema into its definitions, keyed by full type name (``pkg/msg/Type``).

    ``MSG:`` names may be spelled ``pkg/Type`` (as rosbag2 writes them) or ``pkg/msg/Type``.
    Raises :class:`BagTopicError` if a referenced nested type is not in the text.
    """
    defs: dict[str, MsgDef] = {}
    name, lines = normalize_type_name(type_name), []
    chunks: list[tuple[str, list[str]]] = []
    it = iter(text.splitlines())
    for line in it:
        if line == SEPARATOR:
            chunks.append((name, lines))
            header = next(it, "")
            if not header.startswith("MSG: "):
                raise BagTopicError(f"schema of {type_name}: expected 'MSG: <type>' after the "
                                    f"separator, got {header!r}")
            try:
                name = normalize_type_name(header[5:].strip())
            except MsgDefError as exc:
                raise BagTopicError(f"schema of {type_name}: {exc}") from None
            lines = []
        else:
            lines.append(line)
    chunks.append((name, lines))
    for name, lines in chunks:
        try:
            defs[name] = parse_msg(name, "\n".join(lines))
        except MsgDefError as exc:
            raise BagTopicError(f"schema of {type_name}: {exc}") from None
    for d in defs.values():
        missing = [dep for dep in d.dependencies if dep not in defs]
        if missing:
            raise BagTopicError(f"schema of {type_name} is incomplete: {d.name} uses "
                                f"{', '.join(missing)} which it does not define")
    return defs

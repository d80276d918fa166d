"""``ros2msg`` schema text, generated from the installed ``.msg`` files.

Format (rosbag2 ``docs/message_definition_encoding.md``): the top-level definition first,
then every dependency, each preceded by a line of 80 ``=`` and a line
``MSG: pkg/msg/Type``.  Dependencies are listed depth-first in first-use order, each once;
``builtin_interfaces/msg/Time`` and friends are included like any other type.
"""

from __future__ import annotations

import functools

from bags.errors import BagTopicError
from msgs_py.errors import MsgDefError
from msgs_py.msgdef import (MsgDef, dependency_closure, load_msgdef, normalize_type_name,
                            parse_msg)

SEPARATOR = "=" * 80
SCHEMA_ENCODING = "ros2msg"
MESSAGE_ENCODING = "cdr"


@functools.lru_cache(maxsize=None)
def ros2msg_schema(type_name: str) -> str:
    """Complete ``ros2msg`` definition of ``type_name`` (with all nested types)."""
    try:
        root = normalize_type_name(type_name)
        parts = [load_msgdef(root).text.rstrip("\n")]
        for dep in dependency_closure(root):
            parts.append(f"{SEPARATOR}\nMSG: {dep}\n{load_msgdef(dep).text.rstrip(chr(10))}")
    except MsgDefError as exc:
        raise BagTopicError(f"cannot build schema of {type_name!r}: {exc}") from None
    return "\n".join(parts) + "\n"


def parse_ros2msg_schema(type_name: str, text: str) -> dict[str, MsgDef]:
    """Split a ``ros2msg`` schema into its definitions, keyed by full type name.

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
            name, lines = normalize_type_name(header[5:].strip()), []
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

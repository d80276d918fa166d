"""Domain errors of :mod:`bags` (all subclass :class:`BagError`)."""

from __future__ import annotations


class BagError(Exception):
    """Base class of every error raised by :mod:`bags`; its text is one line for the user."""


class BagFormatError(BagError):
    """A file is not a readable MCAP bag (bad magic, truncated or corrupt record)."""


class BagTopicError(BagError):
    """A topic is unknown, has no schema, or its type cannot be resolved."""


class BagWriteError(BagError):
    """Writing failed (closed writer, unknown channel, time out of range)."""

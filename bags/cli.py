"""Shared command-line plumbing: every bag tool exits 1 with a one-line error on bad input."""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from typing import Optional

from bags.errors import BagError
from msgs_py.errors import MsgsError


def run(prog: str, body: Callable[[Optional[Sequence[str]]], int],
        argv: Optional[Sequence[str]] = None) -> int:
    """Run ``body(argv)``; turn domain errors and Ctrl-C into a one-line message."""
    try:
        return body(argv)
    except (BagError, MsgsError) as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into `head` and closed: not an error
        import os
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0

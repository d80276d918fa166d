"""A bag writer child with injected faults, for the back-pressure and full-disk tests: the real
:func:`bags.recording_process.serve` with :class:`bags.writer.BagWriter` slowed down (a sleep per
message: a recorder on a loaded machine or a slow disk) or its file filling up (``OSError(ENOSPC)``
on every file write after N messages, as a full disk does).

``python -m helpers.writer_faults PATH WINDOW_S CHUNK_S SPEC`` (what
:class:`~bags.recording_process.SessionProcess` runs with ``module=``/``extra_args=``), or, in any
process, :func:`apply` with the spec; ``SPEC`` is ``key=value`` pairs joined by commas:
``delay_s`` (wall s slept per message written), ``fail_after`` (messages written before the
disk is full), ``read_bytes`` (the writer's bytes read per source per round,
:data:`bags.recording_process.MAX_READ_BYTES`: small, so back-pressure reaches the sender soon),
``backlog_bytes`` (real time: what the writer holds read but unwritten,
:data:`bags.recording_process.MAX_BACKLOG_BYTES`).
"""
from __future__ import annotations

import builtins
import errno
import io
import os
import sys
import time


def parse(spec: str) -> dict[str, float]:
    out = {}
    for item in filter(None, spec.split(",")):
        key, _, value = item.partition("=")
        if key not in ("delay_s", "fail_after", "read_bytes", "backlog_bytes"):
            raise SystemExit(f"writer_faults: unknown fault {key!r} in {spec!r}")
        out[key] = float(value)
    return out


def apply(spec: str) -> None:
    """Patch this process's bag writer with the faults of ``spec``."""
    import bags.recording_process as rp
    import bags.writer as bw

    faults = parse(spec)
    full = [False]

    class _FillingDisk(io.FileIO):
        def write(self, b):
            if full[0]:
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
            return super().write(b)

    def _open(path, mode="r", *args, **kwargs):
        if mode == "wb":
            return io.BufferedWriter(_FillingDisk(path, "wb"))
        return builtins.open(path, mode, *args, **kwargs)

    if "fail_after" in faults:
        bw.open = _open                       # the module's open(): BagWriter's file
    if "read_bytes" in faults:
        rp.MAX_READ_BYTES = int(faults["read_bytes"])
    if "backlog_bytes" in faults:
        rp.MAX_BACKLOG_BYTES = int(faults["backlog_bytes"])
    write, delay, fail_after = bw.BagWriter.write, faults.get("delay_s", 0.0), faults.get("fail_after")
    written = [0]

    def slow_write(self, *args, **kwargs):
        if delay:
            time.sleep(delay)
        if fail_after is not None and written[0] >= fail_after:
            full[0] = True
        written[0] += 1
        return write(self, *args, **kwargs)

    bw.BagWriter.write = slow_write


def main(argv=None) -> int:
    from bags.recording_process import serve
    argv = list(argv if argv is not None else sys.argv[1:])
    apply(argv[3] if len(argv) > 3 else "")
    return serve(argv[:3])


if __name__ == "__main__":
    import signal
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    sys.exit(main())

"""The bag writer's child process of ``loading_run`` (:class:`bags.recording_process.SessionProcess`
with ``module=`` this): the recorder's session, plus the run's summary series
(:class:`~.summary.SummaryTap`) taken from the very canonical bytes the bag gets — decoding
them here, on the writer's core, instead of in the run's thread.  At the end it writes the
tap's series to the file named by its fourth argument (:meth:`~.summary.SummaryTap.save`: an
``.npz`` of plain arrays, no pickle), which the launcher reads for the summary.

    python -m loading_runs.recording_child PATH WINDOW_S CHUNK_S TAP_FILE
"""
from __future__ import annotations

import os
import signal
import sys
from pathlib import Path

from bags.recording_process import serve

from .summary import SummaryTap


def main(argv=None) -> int:
    argv = list(argv if argv is not None else sys.argv[1:])
    tap_file = Path(argv[3])
    tap = SummaryTap()
    code = serve(argv[:3], tap.put)     # the tap keeps its own topics' bytes and ignores the rest
    tmp = tap_file.with_name(tap_file.name + ".tmp.npz")
    try:
        tap.save(tmp)
        os.replace(tmp, tap_file)
    except OSError as exc:              # the disk that filled up under the bag, likely
        print(f"bag_record: cannot write the summary's series {tap_file}: {exc.strerror or exc}",
              file=sys.stderr, flush=True)
        return 1
    return code


if __name__ == "__main__":
    signal.signal(signal.SIGINT, signal.SIG_IGN)    # the parent's Ctrl-C: finish the bag at EOF instead
    sys.exit(main())

"""Test-only: on PYTHONPATH, the launcher's bag writer child (``loading_runs.recording_child``)
gets the faults of ``$REVOLT_TEST_WRITER_FAULTS`` (:mod:`helpers.writer_faults`); every other
process is untouched.  ``tests/`` must be on PYTHONPATH too."""
import os
import sys

if "loading_runs.recording_child" in getattr(sys, "orig_argv", ()) and os.environ.get("REVOLT_TEST_WRITER_FAULTS"):
    from helpers.writer_faults import apply
    apply(os.environ["REVOLT_TEST_WRITER_FAULTS"])

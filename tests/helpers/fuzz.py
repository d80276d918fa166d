"""The fuzz tests' example database and seed.  The examples hypothesis found are kept in the
repository (``tests/data/hypothesis``) so that every run, on any machine, first replays what failed
before; the generation after them is seeded, so that one commit gives one result in the suite and
on CI (a new malformation is found by a developer changing :data:`FUZZ_SEED`, not by chance on
someone else's run)."""
from __future__ import annotations

from pathlib import Path

from hypothesis import seed
from hypothesis.database import DirectoryBasedExampleDatabase

FUZZ_DATABASE = DirectoryBasedExampleDatabase(str(Path(__file__).resolve().parents[1] / "data" / "hypothesis"))

#: the fuzz tests' generation seed (any integer; the database is replayed before it either way)
FUZZ_SEED = 20261225
#: the decorator that seeds one fuzz test
fuzz_seed = seed(FUZZ_SEED)

"""The fuzz tests' example database: the examples hypothesis found, kept in the repository
(``tests/data/hypothesis``) so that every run, on any machine, first replays what failed before."""
from __future__ import annotations

from pathlib import Path

from hypothesis.database import DirectoryBasedExampleDatabase

FUZZ_DATABASE = DirectoryBasedExampleDatabase(str(Path(__file__).resolve().parents[1] / "data" / "hypothesis"))

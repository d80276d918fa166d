"""Is a bag complete?  Per topic published once per control tick: expected and recorded
counts, duplicated ticks and the gaps in the header stamps; and whether the file was closed.

A bag is the record of an experiment: a figure drawn from a bag with missing ticks (a recorder
that fell behind on a loaded machine) or with a tick recorded twice (a start-up repeat of the
t = 0 state) is not the run.  :func:`check_bag` reads only the messages' header stamps (one
pass, no decoding; :meth:`bags.reader.BagReader.header_stamps`).

The run's ticks are those of the simulator: t_k = t_0 + k P for the control period P.

* **Span** (first to last tick): from the header stamps of the tick topics themselves, the
  earliest and the latest over all of them, and the simulator's ``finished`` diagnostic
  (``sim_time``: its last tick) when the bag has it.  A tick is in the run when any of the
  ~15 per-tick topics of any node carries it, so a message dropped on one topic cannot move
  the span; ``/clock`` alone would not do (``clock_every`` > 1 thins it, and it is dropped
  like any other topic), and the bag's MCAP statistics count what was written, not what was
  published.
* **Period**: given by the caller (``loading_run``: the model's ``simulation.control_period``);
  otherwise the most common step between consecutive distinct stamps of the tick topics
  (a gap only lengthens a few steps).  ``/clock`` may be thinned (``clock_every``): its
  stride is its own most common step, in whole ticks (so a recorder that lost every other
  ``/clock`` and nothing else would pass as ``clock_every`` 2; the other topics would not).

Topics (the topic table's classes):

* :data:`~msgs_py.topics.TICK_TOPICS`, a message at every tick of the run: expected = the ticks of the span,
  every missing stamp is a gap, every stamp recorded more than once a duplicate;
* :data:`~msgs_py.topics.PHASE_TOPICS`, a message at every tick while their controller runs (the crane's and
  the winch's debug topics): duplicates are checked; their gaps are not (a job's wire control
  runs once per move, with legitimate gaps between);
* everything else (events, latched topics, markers at a lower rate, diagnostics, a foreign
  topic): "not checked", with its count.

A tick topic with no message at all is one this run does not publish (a bag registers every
topic of the table) and is listed with the unchecked ones.

**Losses.**  A real-time recording writes what its path could not take, per topic, into a
``recording_losses`` metadata record (:mod:`bags.recording`); any loss there is a problem (the
bag is not the run even where no tick topic shows a gap: a marker or an event can be the one
lost).  A lockstep bag has no record: its recorder made the graph wait instead.
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional, Union

from bags.errors import BagFormatError
from bags.reader import BagReader
from bags.recording import parse_losses, stamp_offset
from msgs_py import topics as T

#: The per-tick topics and the per-tick-while-active ones: the topic table's classes.
TICK_TOPICS, PHASE_TOPICS = T.TICK_TOPICS, T.PHASE_TOPICS
#: Gap ranges and duplicate stamps printed per topic (the total is always printed).
SHOWN = 3
#: A stamp more than this fraction of a period away from the tick grid is "off the grid".
GRID_TOLERANCE = 0.1


def _s(ns: int) -> str:
    return f"{ns / 1e9:.2f} s"


@dataclass(frozen=True)
class Gap:
    """Missing ticks: the stamps ``first_ns`` .. ``last_ns`` (ns, both missing), ``ticks`` of them."""

    first_ns: int
    last_ns: int
    ticks: int

    def __str__(self) -> str:
        if self.ticks == 1:
            return _s(self.first_ns)
        return f"{_s(self.first_ns)}-{_s(self.last_ns)} ({self.ticks} ticks)"


@dataclass(frozen=True)
class TopicCompleteness:
    """One topic's check.  ``kind``: ``"tick"``, ``"phase"`` or ``"not checked"``;
    ``expected`` (tick topics only) the ticks of the run's span at its ``stride``;
    ``duplicates`` (stamp ns, times recorded) of every stamp recorded more than once."""

    topic: str
    kind: str
    count: int
    expected: Optional[int] = None
    stride: int = 1
    duplicates: tuple[tuple[int, int], ...] = ()
    gaps: tuple[Gap, ...] = ()
    off_grid: tuple[int, ...] = ()

    @property
    def missing(self) -> int:
        """Ticks missing (the sum of the gaps)."""
        return sum(g.ticks for g in self.gaps)

    @property
    def extra(self) -> int:
        """Messages beyond one per stamp."""
        return sum(n - 1 for _, n in self.duplicates)

    def problems(self) -> list[str]:
        """One line per problem, naming the topic and the stamps."""
        out = []
        if self.gaps:
            shown = ", ".join(str(g) for g in self.gaps[:SHOWN])
            more = f", ... ({len(self.gaps)} gaps)" if len(self.gaps) > SHOWN else ""
            out.append(f"{self.topic}: {self.missing} of {self.expected} ticks missing: {shown}{more}")
        if self.duplicates:
            shown = ", ".join(f"{_s(t)} x{n}" for t, n in self.duplicates[:SHOWN])
            more = f", ... ({len(self.duplicates)} stamps)" if len(self.duplicates) > SHOWN else ""
            out.append(f"{self.topic}: {self.extra} duplicate tick{'s' if self.extra != 1 else ''} "
                       f"(same header stamp recorded again): {shown}{more}")
        if self.off_grid:
            shown = ", ".join(f"{t / 1e9:.6f} s" for t in self.off_grid[:SHOWN])
            out.append(f"{self.topic}: {len(self.off_grid)} stamp{'s' if len(self.off_grid) != 1 else ''} "
                       f"off the tick grid: {shown}")
        return out


@dataclass(frozen=True)
class Completeness:
    """The check of one bag (:func:`check_bag`)."""

    path: Path
    closed: bool                     # the file ends with its summary and footer
    error: Optional[str]             # why reading stopped early (the reader's words), or None
    period_ns: Optional[int]         # the control period used (None: fewer than two ticks)
    period_source: str               # "given" or "inferred from the stamps"
    first_ns: Optional[int]          # the run's first and last tick (None: no tick topic)
    last_ns: Optional[int]
    end_source: str                  # where the last tick comes from
    topics: tuple[TopicCompleteness, ...] = field(default_factory=tuple)
    #: the recording's own account of what it could not take (its ``recording_losses`` record,
    #: :mod:`bags.recording`): the run's pacing (None: no record, a lockstep bag) and (topic, lost)
    loss_mode: Optional[str] = None
    lost: tuple[tuple[str, int], ...] = ()

    @property
    def ticks(self) -> int:
        """Ticks of the run's span (0 without a tick topic)."""
        if self.first_ns is None or self.last_ns is None:
            return 0
        if not self.period_ns:
            return 1
        return round((self.last_ns - self.first_ns) / self.period_ns) + 1

    def of(self, kind: str) -> list[TopicCompleteness]:
        return [t for t in self.topics if t.kind == kind]

    def problems(self) -> list[str]:
        """Every problem, one line each (empty: the bag is complete)."""
        out = []
        if self.first_ns is None:
            out.append("no per-tick topic has a message: the bag holds no tick of a run")
        if not self.closed:
            out.append(f"bag not closed cleanly: {self.error or 'no footer'} (the recorder did not finish it; "
                       f"bag_info --recover OUT.mcap keeps its complete chunks)")
        for t in self.topics:
            out += t.problems()
        total = sum(n for _, n in self.lost)
        if total:
            out.append(f"the recording lost {total} message{'s' if total != 1 else ''} it could not take in real time "
                       f"(its recording_losses metadata): " + ", ".join(f"{t} {n}" for t, n in self.lost))
        return out

    def losses_line(self) -> Optional[str]:
        """``bag_info``'s line of the recording's losses (None: the bag has no such record)."""
        if self.loss_mode is None:
            return None
        if not self.lost:
            return f"Recording losses:  none ({self.loss_mode} recording)"
        total = sum(n for _, n in self.lost)
        return (f"Recording losses:  {total} message{'s' if total != 1 else ''} not recorded ({self.loss_mode}): "
                + ", ".join(f"{t} {n}" for t, n in self.lost))

    @property
    def complete(self) -> bool:
        return not self.problems()

    def verdict(self) -> str:
        """One line when complete (``bag complete: N ticks on M tick topics, no gap``), else
        the number of problems."""
        n_tick = len(self.of("tick"))
        if self.complete:
            return f"bag complete: {self.ticks} ticks on {n_tick} tick topics, no gap"
        problems = self.problems()
        return f"bag INCOMPLETE: {len(problems)} problem{'s' if len(problems) != 1 else ''}"

    def report_lines(self) -> list[str]:
        """The run summary's lines: the verdict alone when complete, else the verdict and one
        line per problem."""
        return [self.verdict()] + ([] if self.complete else [f"  {p}" for p in self.problems()])

    def lines(self) -> list[str]:
        """The ``bag_info`` section: span, period, every checked topic, the unchecked ones."""
        if self.first_ns is None:
            head = "no per-tick topic in the bag"
        else:
            period = f"{self.period_ns / 1e6:g} ms ({self.period_source})" if self.period_ns else "-"
            head = (f"{self.ticks} ticks, {_s(self.first_ns)} to {_s(self.last_ns)} "
                    f"(last tick: {self.end_source}), control period {period}")
        lines = [f"Completeness:      {head}",
                 f"                   closed cleanly: {'yes' if self.closed else 'NO'}"]
        losses = self.losses_line()
        if losses is not None:
            lines.append(losses)
        checked = self.of("tick") + self.of("phase")
        w = max([len(t.topic) for t in checked] + [5])
        for t in checked:
            if t.kind == "tick":
                every = f", every {t.stride} ticks" if t.stride != 1 else ""
                lines.append(f"  {t.topic:<{w}}  expected {t.expected:>7}  recorded {t.count:>7}  "
                             f"missing {t.missing:>5}  duplicates {t.extra:>4}{every}")
            else:
                lines.append(f"  {t.topic:<{w}}  expected       -  recorded {t.count:>7}  "
                             f"missing     -  duplicates {t.extra:>4}  (while its controller runs: gaps not checked)")
        unchecked = self.of("not checked")
        if unchecked:
            lines.append("  not checked (not per tick): " + ", ".join(f"{t.topic} {t.count}" for t in unchecked))
        for p in self.problems():
            lines.append(f"  PROBLEM {p}")
        lines.append(f"  {self.verdict()}")
        return lines


def _finished_sim_time(diagnostics: list[bytes]) -> Optional[int]:
    """The simulator's last tick (ns) from its ``finished`` diagnostic, if recorded."""
    from msgs_py.codecs import decode_diagnostic_array
    from msgs_py.errors import MsgsError
    from msgs_py.timing import seconds_to_ns
    simulator = T.CLOCK_TOPIC.owner        # the node that publishes /clock: the simulator
    for data in reversed(diagnostics):
        try:
            _, statuses = decode_diagnostic_array(data)
        except (MsgsError, ValueError, IndexError):
            continue
        for status in statuses:
            _, name, message, _, values = status
            if name == simulator and message == "finished":
                try:
                    return seconds_to_ns(float(dict(values)["sim_time"]))
                except (KeyError, ValueError):
                    return None
    return None


def infer_period(stamps: dict[str, list[int]]) -> Optional[int]:
    """The most common step (ns) between consecutive distinct stamps of the tick topics but
    ``/clock``; None with fewer than two ticks."""
    steps: Counter = Counter()
    for topic, values in stamps.items():
        if topic in TICK_TOPICS and topic != T.CLOCK_TOPIC.name:
            u = sorted(set(values))
            steps.update(b - a for a, b in zip(u, u[1:]))
    return steps.most_common(1)[0][0] if steps else None


def _ranges(missing: list[int], first_ns: int, period_ns: int) -> tuple[Gap, ...]:
    """Consecutive missing tick indices as gaps."""
    gaps, start = [], None
    for i, k in enumerate(missing):
        if start is None:
            start = k
        if i + 1 == len(missing) or missing[i + 1] != k + 1:
            gaps.append(Gap(first_ns + start * period_ns, first_ns + k * period_ns, k - start + 1))
            start = None
    return tuple(gaps)


def _check_tick_topic(topic: str, values: list[int], first_ns: int, n_ticks: int,
                      period_ns: Optional[int]) -> TopicCompleteness:
    counts = Counter(values)
    dups = tuple(sorted((t, n) for t, n in counts.items() if n > 1))
    if not period_ns:       # a single tick: nothing can be missing
        return TopicCompleteness(topic, "tick", len(values), 1, 1, dups)
    tol = GRID_TOLERANCE * period_ns
    seen, off = set(), []
    for t in counts:
        k = round((t - first_ns) / period_ns)
        if abs(t - (first_ns + k * period_ns)) > tol:
            off.append(t)
        else:
            seen.add(k)
    stride = 1
    if topic == T.CLOCK_TOPIC.name and len(seen) > 1:      # clock_every: its own step in ticks
        ks = sorted(seen)
        stride = max(1, Counter(b - a for a, b in zip(ks, ks[1:])).most_common(1)[0][0])
    # missing indices on the stride grid (tick 0 is a /clock tick: the simulator's clock_every counts from it)
    grid = range(0, n_ticks, stride)
    missing = [k for k in grid if k not in seen]
    # gaps of a thinned /clock are in its own ticks: consecutive grid points merge
    gaps = _ranges([k // stride for k in missing], first_ns, period_ns * stride)
    return TopicCompleteness(topic, "tick", len(values), len(grid), stride, dups, gaps, tuple(sorted(off)))


def check_bag(path: Union[str, Path, BagReader], period_s: Optional[float] = None) -> Completeness:
    """The completeness of the bag at ``path`` (or of a :class:`BagReader`, whose summary the
    one pass also caches; see the module docstring); ``period_s``: the
    control period (s), inferred from the stamps when None.  A file that is not an MCAP bag
    raises :class:`~bags.errors.BagFormatError` (one line); a damaged one is read up to the
    damage and reported as not closed cleanly."""
    if period_s is not None and not period_s > 0:
        raise BagFormatError(f"control period must be positive, got {period_s!r} s")
    reader = path if isinstance(path, BagReader) else BagReader(path)
    scan = reader.header_stamps(stamp_offset, keep=(T.DIAGNOSTICS.name,))
    summary, stamps = scan.summary, scan.stamps
    tick = {t: v for t, v in stamps.items() if t in TICK_TOPICS and v}
    period_ns = round(period_s * 1e9) if period_s is not None else infer_period(tick)
    period_source = "given" if period_s is not None else "inferred from the stamps"
    first_ns = min((min(v) for v in tick.values()), default=None)
    last_ns = max((max(v) for v in tick.values()), default=None)
    end_source = "the latest stamp"
    finished = _finished_sim_time(scan.data.get(T.DIAGNOSTICS.name, []))
    if finished is not None and last_ns is not None:
        end_source = "the simulator's 'finished'"
        last_ns = max(last_ns, finished)
    n_ticks = 0 if first_ns is None else (
        1 if not period_ns else round((last_ns - first_ns) / period_ns) + 1)   # type: ignore[operator]
    checks = []
    for t in summary.topics:
        values = stamps.get(t.name, [])
        if t.name in tick:
            checks.append(_check_tick_topic(t.name, values, first_ns, n_ticks, period_ns))  # type: ignore[arg-type]
        elif t.name in PHASE_TOPICS and values:
            counts = Counter(values)
            checks.append(TopicCompleteness(t.name, "phase", t.count, duplicates=tuple(
                sorted((s, n) for s, n in counts.items() if n > 1))))
        else:
            checks.append(TopicCompleteness(t.name, "not checked", t.count))
    losses = parse_losses(summary.metadata)
    loss_mode, lost = (None, {}) if losses is None else losses
    return Completeness(summary.path, summary.complete, summary.error, period_ns,
                        period_source, first_ns, last_ns, end_source, tuple(checks),
                        loss_mode=loss_mode, lost=tuple(sorted((t, n) for t, n in lost.items() if n)))


def run_report(path: Union[str, Path], period_s: Optional[float] = None) -> tuple[bool, list[str]]:
    """(complete, lines) for the end of a run (``loading_run``'s summary): the one verdict line
    when the bag is complete, else it and one line per problem; a bag that cannot be read at
    all (no file, not MCAP) is incomplete, with the reason as its line."""
    from bags.errors import BagError
    try:
        c = check_bag(path, period_s)
    except BagError as exc:
        return False, [f"bag INCOMPLETE: {exc}"]
    return c.complete, c.report_lines()

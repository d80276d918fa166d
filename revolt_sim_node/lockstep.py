"""Tick bookkeeping of the simulator node (pure, no rclpy): lockstep and real-time pacing.

Lockstep (DESIGN §6): at tick k the simulator publishes the state stamped t_k and
integrates to t_{k+1} only when every required command stamped t_k has arrived; the
commands are held over the tick (zero-order hold).  Real-time: tick 0 is waited for as in
lockstep (every input answers it, or the start timeout passes); from then on tick k is due
at wall time t0 + k·Δt (:class:`Pacer`); a command that has not arrived by then is counted
late and the last one is held.  The tick a late start leaves STANDBY at
(:attr:`Lockstep.start_tick`) is waited for as tick 0 is, in both modes (real time holds its
schedule meanwhile: :meth:`Pacer.pause`).

Watchdog (both modes): a tick stepped without an input's command counts as missed for it.
While an input is missing the simulator stops waiting for it (so the graph keeps ticking
when a controller is dead or hung) and holds its last command; after ``watchdog_ticks``
consecutive misses the input is *lost* and :meth:`Lockstep.advance` returns None for it:
the node holds that actuator itself (zero rates, zero payout).  Any later command of the
input (current or stale stamp) revives it, and the simulator waits for it again from the
next tick.  In lockstep the first miss is declared by the node's wall-clock timeout
(``command_timeout``); with no input live at all, every tick waits for that timeout.
Lost/resumed transitions are queued in :attr:`Lockstep.events` for the node to report.

Stamps are integer nanoseconds (exact for any number of 20 ms ticks).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from msgs_py.timing import seconds_to_ns

#: Wall time (s) tick 0 waits for an input that has not answered any tick yet (the
#: simulator parameter ``start_timeout``; ``loading_run --start-timeout``, which also waits
#: this long for an external node's topics): a controller's first tick may compile numba
#: code or load caches for seconds on a fresh machine, and an input the simulator stopped
#: waiting for would be lost ``watchdog_ticks`` ticks later (HOLD at t = 0.2 s).  A
#: controller that never answers is declared missing after this one wait and lost the
#: usual ``watchdog_ticks`` ticks later; 10 s stays well below the launcher's 30 s "graph
#: stalled" limit.  In real-time mode the clock starts only after this wait.
START_TIMEOUT = 10.0


@dataclass
class CommandSlot:
    """Latest command received on one input, with the stamp it answered."""
    name: str
    value: object = None
    stamp_ns: int = -1
    late: int = 0          # real-time mode: ticks stepped without this tick's command
    stale: int = 0         # commands that arrived for an already stepped tick
    missed: int = 0        # consecutive ticks stepped without this input's command
    lost: bool = False     # missed >= watchdog_ticks: the actuator is held by the simulator


@dataclass
class Lockstep:
    """Decides when the simulator may step.

    Parameters
    ----------
    period_ns : control period in nanoseconds.
    inputs : names of the commands required every tick (e.g. ``("crane", "winch")``).
    watchdog_ticks : consecutive missed ticks after which an input is lost (>= 1).
    start_tick : the tick the FSM leaves STANDBY at (:func:`standby_end_tick` of the scenario's
        ``start_time``; 0: at once): it waits as long as tick 0 (:meth:`wait_allowance`).
    """
    period_ns: int
    inputs: tuple[str, ...]
    watchdog_ticks: int = 10
    start_tick: int = 0
    tick: int = 0
    slots: dict = field(default_factory=dict)
    events: list = field(default_factory=list)   # (input, "lost" | "resumed", tick)

    def __post_init__(self):
        if self.period_ns <= 0:
            raise ValueError(f"control period must be positive, got {self.period_ns} ns")
        if int(self.watchdog_ticks) < 1:
            raise ValueError(f"watchdog_ticks must be >= 1, got {self.watchdog_ticks}")
        self.watchdog_ticks = int(self.watchdog_ticks)
        self.slots = {n: CommandSlot(n) for n in self.inputs}

    @property
    def stamp_ns(self) -> int:
        """Stamp of the state published for the current tick."""
        return self.tick * self.period_ns

    def receive(self, name: str, stamp_ns: int, value) -> bool:
        """Store a command; return True if it answers the current tick.

        A command for a past tick is counted stale and ignored (the plant has moved on);
        one for a future tick cannot happen in lockstep and is rejected as an error.
        """
        slot = self.slots.get(name)
        if slot is None:
            raise KeyError(f"unknown command input '{name}' (expected one of {', '.join(self.inputs)})")
        if stamp_ns > self.stamp_ns:
            raise ValueError(f"command '{name}' stamped {stamp_ns} ns is ahead of the simulator ({self.stamp_ns} ns)")
        self._revive(slot)
        if stamp_ns < self.stamp_ns:
            slot.stale += 1
            return False
        slot.value = value
        slot.stamp_ns = stamp_ns
        return True

    def _revive(self, slot: CommandSlot) -> None:
        if slot.lost:
            self.events.append((slot.name, "resumed", self.tick))
        slot.missed = 0
        slot.lost = False

    def live(self) -> list[str]:
        """Inputs the simulator waits for (not missing)."""
        return [s.name for s in self.slots.values() if s.missed == 0]

    def ready(self) -> bool:
        """Every live input has its command for the current tick (and at least one is live)."""
        live = [s for s in self.slots.values() if s.missed == 0]
        return bool(live) and all(s.stamp_ns == self.stamp_ns for s in live)

    def missing(self) -> list[str]:
        return [s.name for s in self.slots.values() if s.stamp_ns != self.stamp_ns]

    def lost(self) -> list[str]:
        return [s.name for s in self.slots.values() if s.lost]

    def advance(self, *, count_late: bool = False) -> dict:
        """Close the current tick: return the commands to hold and move to the next tick.

        With ``count_late`` (real-time mode, or the lockstep timeout) the tick closes even if
        live inputs are missing; otherwise only when :meth:`ready`.  A missing input holds
        its previous value, or None once it is lost (see the module docstring).
        """
        if not count_late and not self.ready():
            raise RuntimeError(f"lockstep advance before commands arrived: missing {', '.join(self.missing())}")
        for s in self.slots.values():
            if s.stamp_ns != self.stamp_ns:
                s.late += 1
                s.missed += 1
                if s.missed >= self.watchdog_ticks and not s.lost:
                    s.lost = True
                    self.events.append((s.name, "lost", self.tick))
        values = {n: (None if s.lost else s.value) for n, s in self.slots.items()}
        self.tick += 1
        return values

    def silent(self, absent=()) -> list[str]:
        """Live inputs that have not answered any tick yet (``absent``: those nobody publishes,
        which are not waited for)."""
        return [s.name for s in self.slots.values() if s.stamp_ns < 0 and s.missed == 0 and s.name not in absent]

    def wait_allowance(self, command_timeout: float, start_timeout: float, absent=()) -> float:
        """Wall s the current lockstep tick waits for its commands before it counts as missed:
        ``start_timeout`` while a live input has not answered any tick yet (a controller's first
        tick compiles numba code for seconds on a fresh machine), and at :attr:`start_tick`, the
        tick the FSM leaves STANDBY at: there the controllers' first active tick plans and
        compiles what a start at t = 0 does in tick 0 (measured > 2 s on a loaded 2-core
        machine: with ``command_timeout`` alone the crane was lost there and the FSM held);
        else ``command_timeout``."""
        if self.silent(absent) or (self.start_tick > 0 and self.tick == self.start_tick):
            return max(command_timeout, start_timeout)
        return command_timeout

    def late_counts(self) -> dict:
        return {n: s.late for n, s in self.slots.items()}


def standby_end_tick(start_time: float, period_ns: int) -> int:
    """The first tick the FSM is out of STANDBY at, for a scenario ``start_time`` (s): the
    first k with k·period >= start_time − 1 ns (fsm_node.tick: the target is not taken while
    t < start_time − 1e-9 s), in integer nanoseconds."""
    if not (math.isfinite(start_time) and start_time >= 0.0):
        raise ValueError(f"start_time must be a finite number of seconds >= 0, got {start_time!r}")
    return max(0, -(-(seconds_to_ns(start_time) - 1) // period_ns))


class Pacer:
    """Wall-clock schedule of a real-time run, and its pace and jitter (times in s, any
    monotonic clock).

    :meth:`start` at the wall time the first real-time tick is stepped (tick 0, once
    every input answered it); the next step is due one period later, and so on.
    :meth:`due` tells a timer callback whether to step now and records the step's
    lateness (how long after its due time it runs).  A step more than one period late
    (the simulator itself was held up: a stalled process, a loaded machine) does not
    catch up by stepping the missed ticks back to back (the controllers could not have
    answered states that never went out); the schedule *slips* by the whole periods
    missed instead, so the run stays one tick per period and the pace drops below 1.
    :meth:`pause` and :meth:`resume` hold the schedule while one tick is waited for as in
    lockstep (the tick a late start leaves STANDBY at, :meth:`Lockstep.wait_allowance`): the
    wait counts neither in the pace nor as lateness, and the schedule goes on from the resume.
    """

    def __init__(self, period: float):
        if not (math.isfinite(period) and period > 0.0):
            raise ValueError(f"period must be a positive number of seconds, got {period!r}")
        self.period = float(period)
        self.started = math.nan      # wall time of the first step
        self.next_due = math.nan     # wall time the next step is due
        self.steps = 0               # steps since start (the first included)
        self.slipped = 0             # periods skipped by slips
        self.lateness: list[float] = []   # s, per step after the first (>= 0; before any slip)
        self.last = math.nan         # wall time of the last step
        self.paused = 0.0            # s of wall time held by pause() ... resume()
        self._paused_at = math.nan

    def pause(self, now: float) -> None:
        """Hold the schedule from ``now``: the state just published is answered as in lockstep."""
        self._paused_at = float(now)

    def resume(self, now: float) -> None:
        """The waited-for tick is stepped at ``now``: count the step, not its wait beyond the
        period it was due in, and go on one period later."""
        if not math.isfinite(self._paused_at):
            raise RuntimeError("Pacer.resume without pause")
        self.paused += max(0.0, float(now) - (self._paused_at + self.period))
        self._paused_at = math.nan
        self.next_due = float(now) + self.period
        self.steps += 1
        self.last = float(now)

    def start(self, now: float) -> None:
        self.started = self.last = float(now)
        self.next_due = self.started + self.period
        self.steps = 1

    def due(self, now: float) -> bool:
        """Whether the next step is due at ``now``; if so, count it (lateness, slips).
        A timer that fires early (by more than a quarter period: a duplicate) is ignored."""
        if now < self.next_due - 0.25 * self.period:
            return False
        late = max(0.0, now - self.next_due)
        self.lateness.append(late)
        if late >= self.period:
            missed = int(late // self.period)
            self.slipped += missed
            self.next_due += missed * self.period
        self.next_due += self.period
        self.steps += 1
        self.last = float(now)
        return True

    def stats(self) -> dict:
        """Pace (sim time per wall time over the steps so far: the ticks stepped in
        real time over the wall time from the first step to the last), tick lateness
        (median, 99th percentile, max, in s) and the periods slipped; a :meth:`pause`'s wait is
        not wall time of the pace."""
        lat = sorted(self.lateness)
        wall = self.last - self.started - self.paused
        return {"pace": (self.steps - 1) * self.period / wall if wall > 0.0 else math.nan,
                "lateness_median": _quantile(lat, 0.5), "lateness_p99": _quantile(lat, 0.99),
                "lateness_max": lat[-1] if lat else math.nan, "slipped": self.slipped,
                "steps": self.steps}


def _quantile(sorted_values: list, q: float) -> float:
    """Linear-interpolated quantile of sorted values (numpy's default method), nan if none."""
    if not sorted_values:
        return math.nan
    x = q * (len(sorted_values) - 1)
    i = int(math.floor(x))
    j = min(i + 1, len(sorted_values) - 1)
    return sorted_values[i] + (x - i) * (sorted_values[j] - sorted_values[i])

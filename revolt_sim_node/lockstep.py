"""Tick bookkeeping of the simulator node (pure, no rclpy): lockstep and real-time pacing.

Lockstep (DESIGN §6): at tick k the simulator publishes the state stamped t_k and
integrates to t_{k+1} only when every required command stamped t_k has arrived; the
commands are held over the tick (zero-order hold).  Real-time: tick k is due at wall time
t0 + k·Δt; a command that has not arrived by then is counted late and the last one is held.

Stamps are integer nanoseconds (exact for any number of 20 ms ticks).
"""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class CommandSlot:
    """Latest command received on one input, with the stamp it answered."""
    name: str
    value: object = None
    stamp_ns: int = -1
    late: int = 0          # real-time mode: ticks stepped without this tick's command
    stale: int = 0         # commands that arrived for an already stepped tick


@dataclass
class Lockstep:
    """Decides when the simulator may step.

    Parameters
    ----------
    period_ns : control period in nanoseconds.
    inputs : names of the commands required every tick (e.g. ``("crane", "winch")``).
    """
    period_ns: int
    inputs: tuple[str, ...]
    tick: int = 0
    slots: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.period_ns <= 0:
            raise ValueError(f"control period must be positive, got {self.period_ns} ns")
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
        if stamp_ns < self.stamp_ns:
            slot.stale += 1
            return False
        if stamp_ns > self.stamp_ns:
            raise ValueError(f"command '{name}' stamped {stamp_ns} ns is ahead of the simulator ({self.stamp_ns} ns)")
        slot.value = value
        slot.stamp_ns = stamp_ns
        return True

    def ready(self) -> bool:
        """All required commands for the current tick are in."""
        return all(s.stamp_ns == self.stamp_ns for s in self.slots.values())

    def missing(self) -> list[str]:
        return [s.name for s in self.slots.values() if s.stamp_ns != self.stamp_ns]

    def advance(self, *, count_late: bool = False) -> dict:
        """Close the current tick: return the commands to hold and move to the next tick.

        With ``count_late`` (real-time mode) missing commands are counted and the previous
        value is held; in lockstep ``advance`` must only be called when :meth:`ready`.
        """
        if not count_late and not self.ready():
            raise RuntimeError(f"lockstep advance before commands arrived: missing {', '.join(self.missing())}")
        for s in self.slots.values():
            if s.stamp_ns != self.stamp_ns:
                s.late += 1
        values = {n: s.value for n, s in self.slots.items()}
        self.tick += 1
        return values

    def late_counts(self) -> dict:
        return {n: s.late for n, s in self.slots.items()}

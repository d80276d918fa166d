"""Group messages of several topics by stamp (lockstep: act once every input of tick t_k is in).

Pure bookkeeping, no rclpy: ``put(name, stamp_ns, value)`` returns the complete set
``{name: value}`` the first time every required input for that stamp has arrived, else
None.  Older incomplete stamps are dropped when a newer set completes (a late message of a
past tick must not be acted on).
"""
from __future__ import annotations


class StampSync:
    def __init__(self, required, *, keep: int = 8):
        self.required = tuple(required)
        self.keep = int(keep)
        self._pending: dict[int, dict] = {}
        self.completed_ns = -1
        self.dropped = 0

    def put(self, name: str, stamp_ns: int, value):
        if name not in self.required:
            raise KeyError(f"unknown input '{name}' (required: {', '.join(self.required)})")
        if stamp_ns <= self.completed_ns:
            self.dropped += 1
            return None
        slot = self._pending.setdefault(stamp_ns, {})
        slot[name] = value
        if len(slot) == len(self.required):
            del self._pending[stamp_ns]
            for old in [s for s in self._pending if s < stamp_ns]:
                del self._pending[old]
                self.dropped += 1
            self.completed_ns = stamp_ns
            return slot
        if len(self._pending) > self.keep:
            del self._pending[min(self._pending)]
            self.dropped += 1
        return None

"""Load handling in the plant: what the hanging load lands on, the twistlocks, pick-up and
set-down (DESIGN §10).

Each tick, before the plant integrates it, :meth:`LoadHandling.update`

1. finds the surface under the hanging load (the spreader, or the spreader with a locked
   container below it): the highest of the tops of the resting containers whose footprint
   holds the load's centre, the ship's deck (the hull's Lpp × B, body z = 0) and the quay deck
   (world y ≥ the quay edge) that is not above the load's bottom by more than ``REACH`` — and
   gives it to the kernel's contact (:meth:`.simulation.Simulation.set_contact_surface`, in the
   ship's body frame for a deck or a container on deck, so it moves with the hull, which
   carries the reaction); nothing under it (over the water): no contact;
2. senses what the twistlocks' interlock needs (the container under the spreader, the gap,
   the offset along and across its axes, the yaw error, the wire tension, whether a locked
   box stands on something) and steps the interlock (:mod:`.twistlocks`) with the tick's
   request (``lock`` / ``unlock`` / None, from the supervisor);
3. on LOCKED hangs the container on the hook (:meth:`~.containers.ContainerYard.attach`,
   :meth:`~.simulation.Simulation.attach_payload`, and in a run with the rotator
   :meth:`~.simulation.Simulation.attach_yaw_payload`: its box's yaw inertia joins the
   spreader's); on UNLOCKED after UNLOCKING leaves it on the surface it stands on
   (:meth:`~.containers.ContainerYard.set_down`, in the ship's frame on the deck or a deck stack,
   in the world on the quay, at the yaw it hung at) and takes it off the hook (and its inertia
   off the yaw plant).

**The spreader's yaw.**  In a run with the rotator (``sim.yaw_plant``, model/spreader_yaw.py) the
spreader turns about the wire: the twistlocks sense its actual world yaw against the corner
castings' (the ±1° rule), a locked box hangs at the yaw it was locked at relative to the
spreader (the measured misalignment, ≤ 1°) and turns with it, and it is set down at the yaw it
hangs at.  Without the rotator the plant has no spreader yaw: its heading is the world's x
axis (0 rad), and a locked box hangs squared to it (yaw 0 in the world), as before.

The kernel's contact box is the surface's box at its heading in its frame.  A container's top
has corner guides (the empty spreader's flippers catch its corners; a locked box landing on it is
caught by its castings' cones and guides, model.yaml ``guides``, docs/guides.md), and so has a
slot of the ship's deck (:class:`~.containers.DeckSlot`: its cones and landing guides catch a
locked box lowered within their reach, the capture plus the guide's top); the rest of the open
deck and the quay deck have none.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .containers import HOOK, SHIP, WORLD, ContainerError, ContainerYard, DeckSlot, wrap_angle as _wrap
from .rotations import rot_zyx
from .twistlocks import LOCKED, LOCKING, UNLOCKED, UNLOCKING, TwistlockState, Twistlocks, Update, sense

#: m: a surface counts as under the load while its top is at most this far above the load's
#: bottom (a landing compresses the contact by mm; a box the load is beside, not above, is higher)
REACH = 0.3
DECK, QUAY, CONTAINER = "deck", "quay", "container"


@dataclass(frozen=True)
class Surface:
    """A surface under the hanging load."""
    kind: str                  # deck | quay | container
    container: str | None      # the container whose top it is (kind container)
    frame: str                 # ship | world: the frame the kernel's contact box is in
    top: np.ndarray            # m, the top face's centre in ``frame``
    top_world: np.ndarray      # m, the same point in the world
    yaw: float                 # rad, the box's heading in the world (0 for deck and quay)
    size: tuple                # m, (length, width) of the contact box along its own axes
    heading: float = 0.0       # rad, the box's heading in ``frame`` (about its z)
    guides: bool = False       # its corners carry guides (a container's top, a deck slot)


class LoadHandling:
    """The containers of a run (``yard``) handled by ``sim``'s spreader; see the module docstring."""

    def __init__(self, sim, yard: ContainerYard, deck_slots: tuple[DeckSlot, ...] = ()):
        """``deck_slots``: the ship's deck slots (:func:`~.containers.deck_slots`), whose guides
        catch a locked box landing on the deck."""
        self.sim = sim
        self.yard = yard
        self.deck_slots = tuple(deck_slots)
        self.params = sim.params
        self.interlock = Twistlocks(self.params.twistlocks)
        self.state = TwistlockState()
        self.surface: Surface | None = None
        self.last = Update(self.state, "unlocked")
        self.events: list[tuple[float, str]] = []     # (t, what happened): lifts and set-downs

    # -- geometry ------------------------------------------------------------------------
    @property
    def hooked(self) -> str | None:
        """The container on the hook (LOCKED or UNLOCKING), or None."""
        return next((k.id for k in self.yard if k.support.kind == HOOK), None)

    def hooked_yaw(self) -> float:
        """rad, world: the heading of the box on the hook, the spreader's yaw plus the yaw it was
        locked at relative to it (unwrapped); ContainerError without one."""
        cid = self.hooked
        if cid is None:
            raise ContainerError("no container on the hook")
        return self.sim.spreader_yaw + self.yard.get(cid).support.pose[3]

    def load_bottom(self) -> np.ndarray:
        """The hanging load's bottom-face centre (world, m): the spreader's, lowered by a locked box."""
        sp = self.params.spreader
        drop = 0.5 * sp.height + (self.yard.size[2] if self.hooked else 0.0)
        return self.sim.spreader_position - np.array([0.0, 0.0, drop])

    def surface_under(self) -> Surface | None:
        """The highest surface under the load (module docstring, 1.), or None."""
        sim, yard = self.sim, self.yard
        eta = sim.ship_pose
        R = rot_zyx(eta[3], eta[4], eta[5])
        bottom = self.load_bottom()
        L, W, _ = yard.size
        best = None

        def consider(s: Surface):
            nonlocal best
            if s.top_world[2] <= bottom[2] + REACH and (best is None or s.top_world[2] > best.top_world[2]):
                best = s

        body = R.T @ (bottom - eta[0:3])
        ship = self.params.ship
        if abs(body[0]) <= 0.5 * ship.length and abs(body[1]) <= 0.5 * ship.beam:
            slot = self._slot_under(body)
            if slot is None:
                top = np.array([body[0], body[1], 0.0])
                consider(Surface(DECK, None, SHIP, top, eta[0:3] + R @ top, 0.0, (L, W)))
            else:
                top = np.array([slot.x, slot.y, 0.0])
                # the slot's guides catch a locked box; over an empty slot the empty spreader has no box to guide it
                consider(Surface(DECK, None, SHIP, top, eta[0:3] + R @ top, _wrap(float(eta[5]) + slot.yaw), (L, W),
                                 slot.yaw, self.hooked is not None))
        c = self.params.containers
        if bottom[1] >= c.quay_edge_y:
            top = np.array([bottom[0], bottom[1], c.quay_deck_height])
            consider(Surface(QUAY, None, WORLD, top, top.copy(), 0.0, (L, W)))
        hooked = self.hooked
        for k in yard:
            if k.id == hooked:
                continue
            top_w, yaw = yard.top_centre(k.id, eta, sim.spreader_position, sim.spreader_yaw)
            ca, sa = math.cos(yaw), math.sin(yaw)
            dx, dy = bottom[0] - top_w[0], bottom[1] - top_w[1]
            if abs(ca * dx + sa * dy) > 0.5 * L or abs(-sa * dx + ca * dy) > 0.5 * W:
                continue
            frame = yard.root_frame(k.id)
            if frame == SHIP:
                top = R.T @ (top_w - eta[0:3])
                heading = yaw - eta[5]
            else:
                top = np.asarray(top_w, float).copy()
                heading = yaw
            consider(Surface(CONTAINER, k.id, frame, top, np.asarray(top_w, float), yaw, (L, W), heading, True))
        return best

    def _slot_under(self, body) -> DeckSlot | None:
        """The deck slot whose guides reach the load's bottom centre at ``body`` (m, the body
        frame): within the guides' capture plus their top's width of the slot's centre, along and
        across it (a corner beyond the capture lands on a guide's top, docs/guides.md; further off
        the box misses the slot and stands on the open deck beside it), the nearest."""
        g = self.params.guides
        reach = g.slot_capture + g.slot_tip_width
        best, best_d = None, math.inf
        for slot in self.deck_slots:
            dx, dy = float(body[0]) - slot.x, float(body[1]) - slot.y
            c, s = math.cos(slot.yaw), math.sin(slot.yaw)
            u, v = c * dx + s * dy, -s * dx + c * dy
            if abs(u) <= reach and abs(v) <= reach and math.hypot(u, v) < best_d:
                best, best_d = slot, math.hypot(u, v)
        return best

    # -- the tick ------------------------------------------------------------------------
    def update(self, t: float, request: str | None) -> Update:
        """Steps 1-3 of the module docstring for the tick starting at ``t`` (s)."""
        sim, yard = self.sim, self.yard
        eta = sim.ship_pose
        surface = self.surface = self.surface_under()
        bottom = self.load_bottom()
        tol = self.params.containers.support_tolerance
        p = self.params.twistlocks
        spreader_yaw = sim.spreader_yaw         # rad, world (0 without the rotator)
        if self.state.phase in (LOCKED, UNLOCKING):
            cid = self.state.container
            top_w, yaw = (surface.top_world, surface.yaw) if surface is not None else (bottom, 0.0)
            # resting on it: within the tolerance above it, or pressed into it (the contact's
            # compression under spreader + container is ~1.3 cm), not sunk through it
            gap = math.inf if surface is None else bottom[2] - surface.top_world[2]
            supported = -REACH <= gap <= tol
            sensed = sense(p, cid, bottom, spreader_yaw, top_w, yaw, sim.wire_tension, supported)
        elif surface is not None and surface.kind == CONTAINER:
            sensed = sense(p, surface.container, bottom, spreader_yaw, surface.top_world, surface.yaw, sim.wire_tension,
                           True)
        else:
            sensed = sense(p, None, bottom, spreader_yaw, bottom, 0.0, sim.wire_tension, False)
        before = self.state
        upd = self.interlock.update(before, t, request, sensed)
        self.state, self.last = upd.state, upd
        if before.phase == LOCKING and upd.state.phase == LOCKED:
            cid = before.container
            # the box's yaw relative to the spreader's as it locks (the rotator's run: the measured
            # misalignment; without it the box hangs squared to the spreader's fixed heading)
            offset = 0.0
            if sim.yaw_plant is not None:
                offset = _wrap(yard.top_centre(cid, eta, sim.spreader_position)[1] - spreader_yaw)
            yard.attach(cid, offset)
            mass = yard.get(cid).mass
            sim.attach_payload(mass, yard.size[2], yaw=offset)
            sim.attach_yaw_payload(mass)
            self.events.append((t, f"locked and lifting {cid} ({mass:.0f} kg)"))
        elif before.phase == UNLOCKING and upd.state.phase == UNLOCKED:
            cid = before.container
            yaw = self.hooked_yaw()              # rad, world: the box is set down at the yaw it hangs at
            if surface.frame == SHIP:
                R = rot_zyx(eta[3], eta[4], eta[5])
                b = R.T @ (bottom - eta[0:3])
                pose = (float(b[0]), float(b[1]), float(surface.top[2]), _wrap(yaw - float(eta[5])))
            else:
                pose = (float(bottom[0]), float(bottom[1]), float(surface.top_world[2]), _wrap(yaw))
            yard.set_down(cid, surface.frame, pose)
            sim.detach_payload()
            sim.detach_yaw_payload()
            self.events.append((t, f"set {cid} down on the {surface.kind}"
                                   + (f" ({surface.container})" if surface.container else "")))
        # the contact: the surface under what now hangs (found again after a lift-off or a set-down)
        if upd.state.phase != before.phase and (upd.state.phase == LOCKED or upd.state.phase == UNLOCKED):
            surface = self.surface = self.surface_under()
        if surface is None:
            sim.set_contact_surface(None)
        else:
            sim.set_contact_surface(surface.top, surface.frame, size=surface.size, yaw=surface.heading,
                                    guides=surface.guides)
        return upd

    @property
    def phase(self) -> str:
        return self.state.phase


__all__ = ["LoadHandling", "Surface", "REACH", "DECK", "QUAY", "CONTAINER", "LOCKED", "LOCKING", "UNLOCKED",
           "UNLOCKING"]

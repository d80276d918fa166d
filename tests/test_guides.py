"""The corner guides (model.yaml ``guides``, kernel ``_guides``, docs/guides.md): an empty
spreader lowered a few centimetres and degrees off a box is turned and pushed onto it by its
flippers and then locks; one lowered beyond the flippers' capture rests on their tips and is not
locked; a locked box lowered off a guided slot ends within the twistlocks' ±2 cm / ±1°.  The
alignment comes from the guides' contact forces (the load moves smoothly, no jump), and without
the guides the same landing stays off."""
from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from revolt_model import ShipCraneModel, Simulation, load_params
from revolt_model import kernel as K
from revolt_model.containers import ContainerYard
from revolt_model.handling import LoadHandling
from revolt_model.rotations import rot_zyx

pytestmark = pytest.mark.slow      # each landing is a 55-60 s plant run (~2-5 s)

OVER_DECK = (math.pi, 1.2, -2.2)     # rad: the tip over the after deck, 10.3 m behind midship
P = load_params()


@functools.cache
def _tip() -> np.ndarray:
    """The tip over the deck in the body frame, the ship fixed at its design pose (computed at the
    first landing, not at import: the kinematics' numba compile would cost every collection)."""
    return ShipCraneModel(P).crane_tip(OVER_DECK)


TOL = P.twistlocks


def _winch(sim, state):
    """Lower at 0.2 m/s until the load rests (the surface carries half its weight), then pay out
    at 0.1 m/s until the wire is 0.1 m longer than the tip-to-spreader span (slack: the wire's
    static stretch under a 6.5 t load is ~1 m), then hold."""
    weight = float(sim._P[K.P_MS]) * P.environment.gravity
    if state["rest"] is None:
        if sim.contact_force > 0.5 * weight:
            state["rest"] = sim.time
        return 0.2
    if state["slack"] is None:
        if sim.wire_length > float(sim._obs[K.O_WIRELEN]) + 0.1:
            state["slack"] = sim.time
            return 0.0
        return 0.1
    return 0.0


def _spreader_landing(offset, yaw_deg, seconds=60.0):
    """An empty spreader (the rotator's run: it has a yaw; no torque commanded) lowered 5 m onto a
    20 ft box on deck whose centre is ``offset`` (m, body x, y) from under the tip and whose heading
    is ``yaw_deg`` off the spreader's; asks to lock 5 s after the wire went slack.  Returns the
    handling, the simulation, the largest tick-to-tick move of the spreader (m) and the largest
    guide yaw moment seen (N m)."""
    sim = Simulation(P, joints=OVER_DECK, wire_length=5.0, fixed_ship=True, rotator=True)
    yard = ContainerYard.from_poses(P, [("C1", 5000.0, "ship", (float(_tip()[0]) + offset[0], float(_tip()[1]) + offset[1],
                                                                 0.0, math.radians(yaw_deg)))])
    h = LoadHandling(sim, yard)
    state = {"slack": None, "rest": None}
    jump, moment, seen = 0.0, 0.0, None
    while sim.time < seconds:
        pay = _winch(sim, state)
        # rest 5 s after the wire went slack, then what the sensors see, then ask to lock
        slack_at = state["slack"]
        settled = slack_at is not None and sim.time - slack_at > 5.0
        if settled and seen is None:
            seen = _offset_and_yaw(sim, yard)
        h.update(sim.time, "lock" if settled else None)
        before = sim.spreader_position
        sim.step(winch_speed=pay)
        jump = max(jump, float(np.linalg.norm((sim.spreader_position - before)[:2])))
        moment = max(moment, abs(float(sim._obs[K.O_GUIDE_MZ])))
    return h, seen, jump, moment


def _offset_and_yaw(sim, yard, cid="C1"):
    """(along, across) offset (m) of the spreader's centre from the box's top centre, in the box's
    axes, and its yaw error modulo a half turn (rad): what the twistlocks' sensors see."""
    top, yaw = yard.top_centre(cid, sim.ship_pose)
    d = sim.spreader_position[:2] - top[:2]
    c, s = math.cos(yaw), math.sin(yaw)
    return (c * d[0] + s * d[1], -s * d[0] + c * d[1]), math.remainder(sim.spreader_yaw - yaw, math.pi)


@pytest.mark.parametrize("offset, yaw_deg", [((0.04, 0.03), 1.5), ((-0.05, -0.03), -2.0), ((0.03, -0.05), 1.0)])
def test_an_empty_spreader_lowered_a_few_centimetres_off_is_guided_onto_the_box_and_locks(offset, yaw_deg):
    h, ((along, across), e), jump, moment = _spreader_landing(offset, yaw_deg)
    # the flippers leave their 1 cm clearance (guides.flipper_clearance) of play: inside the ±2 cm
    assert abs(along) <= TOL.horizontal_tolerance and abs(across) <= TOL.horizontal_tolerance, (along, across)
    assert abs(e) <= TOL.yaw_tolerance_rad, math.degrees(e)
    assert h.phase == "LOCKED", h.last.reason
    # by contact forces, not a snap: the guides turned it (a moment of tens of kN m) and the
    # spreader never moved more than 1 cm in a 20 ms tick (a 0.5 m/s cap on its guided slide)
    assert moment > 1.0e3
    assert jump < 0.01, jump


def test_a_spreader_beyond_the_flippers_capture_rests_on_their_tips_and_is_not_locked():
    # 0.25 m across the 0.15 m capture (guides.flipper_capture): the flippers on the near side land on the roof
    h, ((along, across), _), _, _ = _spreader_landing((0.25, 0.0), 0.5)
    assert abs(along) > 0.2, along                    # not pulled in
    sim, yard = h.sim, h.yard
    top, _ = yard.top_centre("C1", sim.ship_pose)
    bottom = sim.spreader_position[2] - 0.5 * P.spreader.height
    g = P.guides
    # held up on the tips: the bottom within the tips' compression (≤ 2 cm) of the flippers' length above the roof
    assert bottom - top[2] == pytest.approx(g.flipper_straight + g.flipper_lead_in, abs=0.02)
    assert h.phase == "UNLOCKED"
    assert "not landed" in h.last.reason, h.last.reason


def _box_on_slot(offset, yaw_deg, guides=True, seconds=65.0):
    """A locked 5 t box under the spreader (the rotator's run) lowered onto a slot on deck (the
    kernel's contact box in the ship frame, with or without its guides) whose centre is ``offset``
    (m) from under the tip and whose heading is ``yaw_deg`` off the box's.  Returns the box's
    bottom-centre offset from the slot's centre in the slot's axes (m), its yaw error (rad, modulo
    a half turn) and the simulation."""
    sim = Simulation(P, joints=OVER_DECK, wire_length=5.0, fixed_ship=True, rotator=True)
    c = P.containers
    sim.attach_payload(5000.0, c.height_20ft, yaw=0.0)
    sim.attach_yaw_payload(5000.0)
    slot_yaw = math.radians(yaw_deg)
    centre = np.array([float(_tip()[0]) + offset[0], float(_tip()[1]) + offset[1], 0.0])
    sim.set_contact_surface(centre, "ship", size=(c.length_20ft, c.width_20ft), yaw=slot_yaw, guides=guides)
    state = {"slack": None, "rest": None}
    while sim.time < seconds:
        sim.step(winch_speed=_winch(sim, state))
    eta = sim.ship_pose
    R = rot_zyx(*eta[3:6])
    bottom = R.T @ (sim.spreader_position - np.array([0.0, 0.0, 0.5 * P.spreader.height + c.height_20ft]) - eta[0:3])
    d = bottom[:2] - centre[:2]
    cs, sn = math.cos(slot_yaw), math.sin(slot_yaw)
    return (cs * d[0] + sn * d[1], -sn * d[0] + cs * d[1]), math.remainder(sim.spreader_yaw - eta[5] - slot_yaw,
                                                                           math.pi), sim


@pytest.mark.parametrize("offset, yaw_deg", [((0.05, 0.03), 1.5), ((-0.03, 0.04), -2.0)])
def test_a_locked_box_lowered_off_a_guided_slot_ends_within_the_twistlocks_tolerance(offset, yaw_deg):
    (along, across), e, sim = _box_on_slot(offset, yaw_deg)
    assert sim.wire_tension < TOL.slack_tension       # it rests on the slot, not on the wire
    assert abs(along) <= TOL.horizontal_tolerance and abs(across) <= TOL.horizontal_tolerance, (along, across)
    assert abs(e) <= TOL.yaw_tolerance_rad, math.degrees(e)


def test_without_the_guides_the_same_landing_stays_off():
    """The control case: the open deck (no guides) leaves the box where it touched down, so the
    alignment above is the guides' doing (to within the wire's pendulum pull, mm at 5 m)."""
    (along, across), e, _ = _box_on_slot((0.05, 0.03), 1.5, guides=False)
    # the box hangs under the tip, so it is off the slot by minus the slot's offset
    assert abs(along + 0.05) < 0.01 and abs(across + 0.03) < 0.01, (along, across)
    assert abs(math.degrees(e) + 1.5) < 0.1, math.degrees(e)


def _deck_slot_set_down(deck_slots):
    """Through the load handling (LoadHandling, as a job run's simulator): lock C1 where it stands
    on the deck under the tip, hoist it 1.5 m (clear of the guides' 0.37 m), lower it back and
    unlock.  ``deck_slots``: the ship's slots (DeckSlot); returns C1's pose on deck afterwards (x, y m, yaw
    rad, the body frame) and the handling."""
    sim = Simulation(P, joints=OVER_DECK, wire_length=5.0, fixed_ship=True, rotator=True)
    tip = _tip()
    yard = ContainerYard.from_poses(P, [("C1", 5000.0, "ship", (float(tip[0]), float(tip[1]), 0.0, 0.0))])
    h = LoadHandling(sim, yard, deck_slots)
    phase, since = "lower", None
    while sim.time < 120.0 and phase != "done":
        t, req, pay = sim.time, None, 0.0
        if phase == "lower":
            pay = 0.2
            if sim.wire_tension < 5000.0:
                since = since if since is not None else t
                if t - since > 3.0:
                    phase = "lock"
        elif phase == "lock":
            req = "lock"
            if h.phase == "LOCKED":
                phase, since = "hoist", t
        elif phase == "hoist":
            pay = -0.2
            if t - since > 7.5:
                phase, since = "down", t
        elif phase == "down":
            req, pay = None, 0.1
            if sim.contact_force > 0.5 * float(sim._P[K.P_MS]) * P.environment.gravity and since < t - 20.0:
                phase = "unlock"
        elif phase == "unlock":
            req = "unlock"
            if h.phase == "UNLOCKED":
                phase = "done"
        h.update(t, req)
        sim.step(winch_speed=pay)
    frame, pose = yard.pose_in_frame("C1")
    assert frame == "ship", frame
    return pose, h


def test_a_box_set_down_a_few_centimetres_off_a_deck_slot_is_aligned_by_its_guides():
    """A deck slot's cones and landing guides (the ship's slots, LoadHandling's ``deck_slots``)
    catch a locked box lowered 5 and 3 cm and 1 deg off it: it is set down within the twistlocks'
    ±2 cm / ±1 deg of the slot by the contact forces alone; on the open deck (no slots) the same
    box stays where it touched down (within 1 cm of the tip's plumb line: the wire's pull)."""
    from revolt_model.containers import DeckSlot
    tip = _tip()
    slot = DeckSlot(float(tip[0]) + 0.05, float(tip[1]) + 0.03, math.radians(1.0))
    pose, h = _deck_slot_set_down((slot,))
    assert h.phase == "UNLOCKED" and any("set C1 down on the deck" in e for _, e in h.events), h.events
    assert abs(pose[0] - slot.x) <= TOL.horizontal_tolerance and abs(pose[1] - slot.y) <= TOL.horizontal_tolerance, pose
    assert abs(math.degrees(math.remainder(pose[3] - slot.yaw, math.pi))) <= TOL.yaw_tolerance, pose
    bare, _ = _deck_slot_set_down(())
    assert abs(bare[0] - float(tip[0])) < 0.01 and abs(bare[1] - float(tip[1])) < 0.01, bare


def test_the_deck_slots_are_the_places_boxes_stand_on_and_are_taken_to_on_deck():
    """``deck_slots``: ship-frame places on the deck, once each; a place on a box (2.59 m up) or on
    the quay (the world frame) is no deck slot, nor one used at two headings."""
    from revolt_model.containers import deck_slots, on_deck
    places = [((-10.0, 0.0, 0.0), 0.0, "ship"), ((-10.2, 0.1, 0.0), 0.0, "ship"),   # one slot, twice
              ((3.0, 0.0, 0.0), 0.1, "ship"), ((3.0, 0.0, 2.591), 0.0, "ship"), ((-7.0, 10.5, 5.1), 0.0, "world")]
    slots = deck_slots(places)
    assert [(s.x, s.y, s.yaw) for s in slots] == [(-10.0, 0.0, 0.0), (3.0, 0.0, 0.1)]
    assert on_deck((3.0, 0.0, 0.05), "ship") and not on_deck((3.0, 0.0, 0.0), "world")
    # a place used turned 6 deg and 10 deg has no fittings of one heading: open deck
    turned = [((-10.0, 0.0, 0.0), math.radians(6.0), "ship"), ((-10.0, 0.0, 0.0), math.radians(10.0), "ship"),
              ((-10.0, 0.0, 0.0), math.radians(6.0), "ship")]
    assert deck_slots(turned) == ()


def test_a_corner_past_the_capture_below_the_guides_tops_meets_their_face_not_their_top():
    """An empty spreader's flippers still reaching below the box's roof, its corner pushed 20 cm
    out (past the 15 cm capture): the flipper's face pushes it back (the face law, a force against
    the displacement), and the load is not put on the flippers' tops 0.30 m above it (which threw
    a lifting spreader up at 6.7 m/s).  Within the tops' contact band the corner rests on them."""
    sim = Simulation(P, joints=OVER_DECK, wire_length=5.0, fixed_ship=True, rotator=True)
    c = P.containers
    sim.set_contact_surface(np.zeros(3), "ship", size=(c.length_20ft, c.width_20ft), yaw=0.0, guides=True)
    g = P.guides
    top = g.flipper_straight + g.flipper_lead_in
    fu, _, _, _, _, _, tips = K._guides(0.20, 0.0, 0.0, 0.0, 0.0, 0.05, 0.0, P.spreader.mass, sim._P)
    assert tips == 0.0 and fu < 0.0, (fu, tips)
    _, _, _, _, _, _, tips = K._guides(0.20, 0.0, 0.0, 0.0, 0.0, top - 0.5 * K.TIP_CONTACT_BAND, 0.0,
                                       P.spreader.mass, sim._P)
    assert tips == top

"""Containers in the world (revolt_model.containers): world poses for a ship
pose, "on top of" resolution, footprint occupancy and support of a slot, the hook.

Tolerances: exact compositions are compared to 1e-12 m / 1e-12 (round-off of a few products of
~20 m lengths with unit rotations, ~1e-14); the resolution boundaries are the model.yaml
tolerances ± 1 mm (well clear of round-off, well inside the 1 cm tolerance)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from revolt_model import load_params
from revolt_model.containers import (DECK, HOOK, QUAY, SHIP, STACKED, WORLD, ContainerError, ContainerYard,
                                              convert_pose, footprint_penetration)
from revolt_model.rotations import quaternion_to_matrix, rot_zyx

P = load_params()
L, W, H = P.containers.size_20ft
TOL = P.containers.support_tolerance
QUAY_Z = P.containers.quay_deck_height
ETA = np.array([1.5, -0.7, 7.455, math.radians(3.0), math.radians(-1.0), math.radians(10.0)])   # rolled ship


def rz(a):
    return rot_zyx(0.0, 0.0, a)


def test_a_deck_container_moves_with_the_ship():
    yard = ContainerYard.from_poses(P, [("C1", 5000.0, SHIP, (5.0, -2.0, 0.0, math.radians(30.0)))])
    pos, quat = yard.world_poses(ETA)
    R = rot_zyx(*ETA[3:6])
    np.testing.assert_allclose(pos[0], ETA[0:3] + R @ [5.0, -2.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(quaternion_to_matrix(quat[0]), R @ rz(math.radians(30.0)), atol=1e-12)
    centre, _ = yard.world_poses(ETA, centre=True)
    np.testing.assert_allclose(centre[0], pos[0] + R @ [0.0, 0.0, 0.5 * H], atol=1e-12)
    # a different roll gives a different pose: the ship's attitude is used
    other, _ = yard.world_poses(ETA * np.array([1, 1, 1, 0, 1, 1]))
    assert np.linalg.norm(other[0] - pos[0]) > 1e-3


def test_a_quay_container_stays_put():
    yard = ContainerYard.from_poses(P, [("Q1", 5000.0, WORLD, (0.0, 20.0, QUAY_Z, 0.5))])
    for eta in (ETA, np.zeros(6)):
        pos, quat = yard.world_poses(eta)
        np.testing.assert_array_equal(pos[0], [0.0, 20.0, QUAY_Z])
        np.testing.assert_allclose(quaternion_to_matrix(quat[0]), rz(0.5), atol=1e-15)


@pytest.mark.parametrize("order", [(0, 1), (1, 0)])
def test_a_stacked_container_follows_the_one_below_whatever_the_declaration_order(order):
    entries = [("C1", 5000.0, SHIP, (5.0, 0.0, 0.0, 0.0)), ("C2", 4000.0, SHIP, (5.3, 0.2, H + 0.004, 0.05))]
    yard = ContainerYard.from_poses(P, [entries[i] for i in order])
    assert yard.ids == tuple(entries[i][0] for i in order)
    assert yard.on_top_of("C2") == "C1" and yard.stacked_on("C1") == ("C2",) and yard.on_top_of("C1") is None
    assert yard.get("C2").support.kind == STACKED and yard.root_frame("C2") == SHIP
    frame, pose = yard.pose_in_frame("C2")
    assert frame == SHIP
    np.testing.assert_allclose(pose, (5.3, 0.2, H, 0.05), atol=1e-12)        # z snapped onto the top face
    (p1, q1), (p2, q2) = yard.world_pose("C1", ETA), yard.world_pose("C2", ETA)
    R1 = quaternion_to_matrix(q1)
    np.testing.assert_allclose(p2, p1 + R1 @ [0.3, 0.2, H], atol=1e-12)
    np.testing.assert_allclose(quaternion_to_matrix(q2), R1 @ rz(0.05), atol=1e-12)
    yard.set_down("C1", SHIP, (-10.0, 1.0, 0.0, math.pi / 2))             # the lower box moves: the upper follows
    p1, q1 = yard.world_pose("C1", ETA)
    np.testing.assert_allclose(yard.world_pose("C2", ETA)[0], p1 + quaternion_to_matrix(q1) @ [0.3, 0.2, H],
                               atol=1e-12)


@pytest.mark.parametrize("dz, stacked", [(TOL - 0.001, True), (-(TOL - 0.001), True), (TOL + 0.001, False)])
def test_on_top_of_within_the_support_tolerance_only(dz, stacked):
    yard = ContainerYard.from_poses(P, [("C1", 5000.0, SHIP, (5.0, 0.0, 0.0, 0.0)),
                                        ("C2", 5000.0, SHIP, (5.0, 0.0, H + dz, 0.0))])
    assert (yard.on_top_of("C2") == "C1") is stacked
    assert yard.is_supported("C2", ETA) is stacked          # 1.1 cm above the top: floating


def test_footprints_touching_side_by_side_do_not_overlap_but_crossing_ones_do():
    half = (0.5 * L, 0.5 * W)
    assert footprint_penetration((0, 0, 0), (0, W, 0), half, half) == pytest.approx(0.0, abs=1e-12)
    assert footprint_penetration((0, 0, 0), (L + 0.5, 0, 0), half, half) == pytest.approx(-0.5, abs=1e-12)
    assert footprint_penetration((0, 0, 0), (0, 0.5 * W, 0), half, half) == pytest.approx(0.5 * W, abs=1e-12)
    # a cross over the same centre: along either axis one box's half length plus the other's half width
    assert footprint_penetration((0, 0, 0), (0, 0, math.pi / 2), half, half) == pytest.approx(0.5 * (L + W), abs=1e-12)
    # rotated 45 deg, placed diagonally: the world axes see an overlap, the rotated box's long axis
    # separates them (the separating-axis test must try the other box's axes too)
    r2 = math.sqrt(2.0)
    d = footprint_penetration((0, 0, 0), (5.5, 3.5, math.pi / 4), half, half)
    assert d == pytest.approx(0.5 * (L + W) / r2 + 0.5 * L - 9.0 / r2, abs=1e-12) and d < 0.0
    assert 0.5 * L + 0.5 * (L + W) / r2 > 5.5 and 0.5 * W + 0.5 * (L + W) / r2 > 3.5


def test_occupancy_of_a_slot():
    yard = ContainerYard.from_poses(P, [("C1", 5000.0, SHIP, (5.0, 0.0, 0.0, 0.0)),
                                        ("C2", 5000.0, SHIP, (5.0, W, 0.0, 0.0))])
    assert yard.occupants(SHIP, (5.0, 0.0, 0.0, 0.0), ETA) == ("C1",)
    assert yard.occupants(SHIP, (5.0, 0.5 * W, 0.0, 0.0), ETA) == ("C1", "C2")
    assert yard.occupants(SHIP, (5.0, 0.0, H, 0.0), ETA) == ()                 # on top of C1: free
    assert yard.occupants(SHIP, (5.0, 0.0, 0.0, 0.0), ETA, exclude=("C1",)) == ()
    assert yard.occupants(SHIP, (5.0, -W, 0.0, 0.0), ETA) == ()               # the neighbour slot
    assert yard.occupants(SHIP, (5.0, 0.0, 0.5 * H, math.pi / 2), ETA) == ("C1", "C2")


def test_support_of_a_slot():
    yard = ContainerYard.from_poses(P, [("C1", 5000.0, SHIP, (5.0, 0.0, 0.0, 0.0)),
                                        ("Q1", 5000.0, WORLD, (0.0, 20.0, QUAY_Z, 0.0))])
    eta = np.array([0.0, 0.0, 7.455, 0.0, 0.0, 0.0])
    assert yard.support_of_slot(SHIP, (-10.0, 2.0, 0.0, 0.0), eta) == DECK
    assert yard.support_of_slot(SHIP, (-10.0, 0.5 * P.ship.beam, 0.0, 0.0), eta) is None   # half over the side
    assert yard.support_of_slot(SHIP, (-10.0, 2.0, 1.0, 0.0), eta) is None                  # floating
    assert yard.support_of_slot(SHIP, (5.0, 0.0, H, 0.0), eta) == "C1"
    assert yard.support_of_slot(WORLD, (5.0, 0.0, 7.455 + H, 0.0), eta) == "C1"            # the same, in the world
    assert yard.support_of_slot(WORLD, (10.0, 20.0, QUAY_Z, 0.0), eta) == QUAY
    assert yard.support_of_slot(WORLD, (10.0, P.containers.quay_edge_y, QUAY_Z, 0.0), eta) is None  # over the edge
    assert yard.support_of_slot(WORLD, (0.0, 20.0, QUAY_Z + H, 0.0), eta) == "Q1"
    # the deck slot seen from the world at a rolled pose: converted through eta
    slot = convert_pose((-10.0, 2.0, 0.0, 0.3), SHIP, WORLD, ETA)
    assert yard.support_of_slot(WORLD, slot, ETA) == DECK
    back = convert_pose(slot, WORLD, SHIP, ETA)
    np.testing.assert_allclose(back[0:3], (-10.0, 2.0, 0.0), atol=1e-12)


def test_the_hook():
    yard = ContainerYard.from_poses(P, [("C1", 5000.0, SHIP, (5.0, 0.0, 0.0, 0.0)),
                                        ("C2", 5000.0, SHIP, (5.0, 0.0, H, 0.0)),
                                        ("Q1", 5000.0, WORLD, (0.0, 20.0, QUAY_Z, 0.0))])
    with pytest.raises(ContainerError, match="C2 stands on it"):
        yard.attach("C1", 0.0)
    yard.attach("Q1", 0.2)
    assert yard.get("Q1").support.kind == HOOK
    with pytest.raises(ContainerError, match="needs the spreader"):
        yard.world_poses(ETA)
    with pytest.raises(ContainerError, match="already on the hook"):
        yard.attach("C2", 0.0)
    hs = 0.5 * P.spreader.height
    spreader = np.array([0.0, 20.0, QUAY_Z + H + hs])            # set down on the quay again
    p, q = yard.world_pose("Q1", ETA, spreader)
    np.testing.assert_allclose(p, [0.0, 20.0, QUAY_Z], atol=1e-12)
    np.testing.assert_allclose(quaternion_to_matrix(q), rz(0.2), atol=1e-15)
    top, yaw = yard.top_centre("Q1", ETA, spreader)
    np.testing.assert_allclose(top, spreader - [0.0, 0.0, hs], atol=1e-12)
    assert yaw == pytest.approx(0.2, abs=1e-12)
    assert yard.is_supported("Q1", ETA, spreader)
    assert not yard.is_supported("Q1", ETA, spreader + [0.0, 0.0, 0.5])           # hanging 0.5 m up
    yard.set_down("Q1", WORLD, (0.0, 20.0, QUAY_Z, 0.2))
    assert yard.get("Q1").support.kind == WORLD and yard.is_supported("Q1", ETA)


def test_unknown_and_duplicate_ids_are_refused():
    with pytest.raises(ContainerError, match="duplicate container id 'C1'"):
        ContainerYard.from_poses(P, [("C1", 1.0, SHIP, (0, 0, 0, 0)), ("C1", 1.0, SHIP, (9, 0, 0, 0))])
    yard = ContainerYard.from_poses(P, [("C1", 1.0, SHIP, (0, 0, 0, 0))])
    with pytest.raises(ContainerError, match="no container 'X'"):
        yard.get("X")
    with pytest.raises(ContainerError, match="frame must be one of"):
        yard.set_down("C1", "quay", (0, 0, 0, 0))


def test_a_move_gives_new_world_poses_at_the_same_ship_pose():
    """The yard keeps a tick's world poses (one η, spreader): a lift or a set-down at that same
    pose gives the boxes' new poses, not the kept ones, and the kept ones are copies.  Tolerance
    1e-12 m: each pose is the same few products and sums of metre-sized floats (rounding, ~1e-15 m)."""
    yard = ContainerYard.from_poses(P, [("C1", 5000.0, SHIP, (5.0, -2.0, 0.0, 0.0))])
    spreader = np.array([9.0, 1.0, 20.0])
    before, _ = yard.world_pose("C1", ETA, spreader)
    before[:] = 0.0                                   # the caller's copy: the yard's are untouched
    np.testing.assert_allclose(yard.world_pose("C1", ETA, spreader)[0], ETA[0:3] + rot_zyx(*ETA[3:6]) @ [5.0, -2.0, 0.0],
                               atol=1e-12)
    yard.attach("C1", 0.0)
    hooked, _ = yard.world_pose("C1", ETA, spreader)
    np.testing.assert_allclose(hooked, spreader - [0.0, 0.0, 0.5 * P.spreader.height + H], atol=1e-12)
    yard.set_down("C1", WORLD, (30.0, 4.0, QUAY_Z, 0.0))
    np.testing.assert_allclose(yard.world_pose("C1", ETA, spreader)[0], [30.0, 4.0, QUAY_Z], atol=1e-12)
    top, _ = yard.top_centre("C1", ETA, spreader)
    np.testing.assert_allclose(top, [30.0, 4.0, QUAY_Z + H], atol=1e-12)

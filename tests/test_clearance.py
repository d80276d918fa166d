"""Clearance geometry (control_common.clearance): exact distances against hand computations and
brute force, the obstacles of a yard, the crane's capsules and its load, self-collisions.

Tolerances: a hand-computed distance is compared at 1e-12 m (coordinates of order 1-30 m, double
round-off ~1e-14); a brute-force minimum over a dense sampling is an upper bound of the exact
distance (1e-9 m for round-off) and at most half the sampling spacing above it (distances are
1-Lipschitz in the point).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from control_common.clearance import (Box, BodyBox, CraneGeometry, Load, body_box, box_box_distance,
                                      container_boxes, hull_box, load_clearance_params, obstacles,
                                      point_box_distance, point_segment_distance, pose_clearances,
                                      quay_box, segment_box_distance, segment_segment_distance,
                                      self_distances)
from revolt_model import ShipCraneModel, load_params
from revolt_model.containers import ContainerYard
from revolt_model.rotations import rot_zyx

PARAMS = load_params()
CONFIG = load_clearance_params()
GEOM = CraneGeometry(PARAMS, CONFIG["links"].radii)
LEVEL = np.array([0.0, 0.0, PARAMS.ship.deck_height, 0.0, 0.0, 0.0])
EXACT = 1e-12    # m, round-off of hand-computed geometry (see the module docstring)


def aabb(centre, half, name="b"):
    return Box(name, np.asarray(centre, float), np.eye(3), np.asarray(half, float))


def rot_box(centre, half, roll=0.0, pitch=0.0, yaw=0.0):
    return Box("b", np.asarray(centre, float), np.asarray(rot_zyx(roll, pitch, yaw)), np.asarray(half, float))


# ------------------------------------------------------------------ exact helpers, by hand
def test_point_box_distances_by_hand():
    b = aabb((0, 0, 0), (1, 2, 3))
    assert point_box_distance([4.0, 6.0, 3.0], b) == pytest.approx(5.0, abs=EXACT)     # 3-4-5 off a vertical edge
    assert point_box_distance([0.5, -1.0, 2.0], b) == 0.0                               # inside
    # yawed 90 deg: the box's 2 m half width now lies along world x, so (5, 0, 0) is 3 m off its face
    assert point_box_distance([5.0, 0.0, 0.0], rot_box((0, 0, 0), (1, 2, 3), yaw=math.pi / 2)) == pytest.approx(3.0, abs=EXACT)
    d = point_box_distance(np.array([[4.0, 6.0, 3.0], [0.0, 0.0, 10.0]]), b)            # batched
    np.testing.assert_allclose(d, [5.0, 7.0], atol=EXACT)


def test_segment_segment_distances_by_hand():
    # perpendicular skew lines 2 m apart, closest points in both interiors
    assert segment_segment_distance([-1, 0, 0], [1, 0, 0], [0, -1, 2], [0, 1, 2]) == pytest.approx(2.0, abs=EXACT)
    # parallel, offset along their direction: endpoint (1,0,0) to endpoint (2,1,0)
    assert segment_segment_distance([0, 0, 0], [1, 0, 0], [2, 1, 0], [3, 1, 0]) == pytest.approx(math.sqrt(2), abs=EXACT)
    # a point (zero-length segment) and a segment
    assert segment_segment_distance([0, 0, 0], [0, 0, 0], [1, -1, 1], [1, 1, 1]) == pytest.approx(math.sqrt(2), abs=EXACT)
    # crossing
    assert segment_segment_distance([-1, 0, 0], [1, 0, 0], [0, -1, 0], [0, 1, 0]) == pytest.approx(0.0, abs=EXACT)
    assert point_segment_distance([0.5, 3.0, 4.0], [0, 0, 0], [1, 0, 0]) == pytest.approx(5.0, abs=EXACT)


def test_segment_box_distances_by_hand():
    b = aabb((0, 0, 0), (1, 1, 1))
    # parallel to a vertical edge at (1, 1): the closest pair is in both interiors (edge feature)
    assert segment_box_distance([2, 2, -5], [2, 2, 5], b) == pytest.approx(math.sqrt(2), abs=EXACT)
    # parallel above the top face, 2 m up
    assert segment_box_distance([-5, 0, 3], [5, 0, 3], b) == pytest.approx(2.0, abs=EXACT)
    # skew over the corner: segment x + y = 3 at z = 2, nearest box point the vertex (1, 1, 1),
    # nearest segment point (1.5, 1.5, 2): sqrt(0.25 + 0.25 + 1)
    assert segment_box_distance([0, 3, 2], [3, 0, 2], b) == pytest.approx(math.sqrt(1.5), abs=EXACT)
    # through the box with both ends outside (no endpoint inside): the slab test gives 0
    assert segment_box_distance([-5, 0.2, 0.3], [5, -0.2, 0.1], b) == 0.0


def test_box_box_distances_by_hand():
    unit = (0.5, 0.5, 0.5)
    b = aabb((0, 0, 0), unit)
    assert box_box_distance([3, 0, 0], np.eye(3), unit, b) == pytest.approx(2.0, abs=EXACT)       # face-face
    # vertex-face: B yawed 45 deg at (2, 0, 0) has its vertex at x = 2 - 0.5 sqrt 2, A's face at 0.5
    assert box_box_distance([2, 0, 0], np.asarray(rot_zyx(0, 0, math.pi / 4)), unit, b) == pytest.approx(
        1.5 - 0.5 * math.sqrt(2), abs=EXACT)
    # edge-edge, perpendicular skew: A yawed 45 deg (edge along z at x = 0.5 sqrt 2), B pitched 45 deg
    # at (3, 0, 0) (edge along y at x = 3 - 0.5 sqrt 2): 3 - sqrt 2, closest points in both edges' interiors
    A = rot_box((0, 0, 0), unit, yaw=math.pi / 4)
    assert box_box_distance([3, 0, 0], np.asarray(rot_zyx(0, math.pi / 4, 0)), unit, A) == pytest.approx(
        3.0 - math.sqrt(2), abs=EXACT)
    # a plus sign: two long bars cross with no vertex of either inside the other; only the
    # separating-axis test can tell they overlap
    bar = aabb((0, 0, 0), (3.0, 0.2, 0.2))
    assert box_box_distance([0, 0, 0], np.eye(3), (0.2, 3.0, 0.2), bar) == 0.0
    assert box_box_distance([0, 0, 0.5], np.eye(3), (0.2, 3.0, 0.2), bar) == pytest.approx(0.1, abs=EXACT)


# ------------------------------------------------------------------ exact helpers, brute force
def _random_box(rng):
    return rot_box(rng.uniform(-2, 2, 3), rng.uniform(0.2, 2.0, 3), *rng.uniform(-math.pi, math.pi, 3))


def test_segment_box_distance_matches_brute_force():
    rng = np.random.default_rng(7)
    for _ in range(200):
        b, a, c = _random_box(rng), rng.uniform(-5, 5, 3), rng.uniform(-5, 5, 3)
        n = 4000
        pts = a + np.linspace(0.0, 1.0, n + 1)[:, None] * (c - a)
        brute = float(point_box_distance(pts, b).min())
        exact = float(segment_box_distance(a, c, b))
        assert exact <= brute + 1e-9
        assert brute - exact <= 0.5 * np.linalg.norm(c - a) / n + 1e-9


def test_box_box_distance_matches_brute_force():
    """Brute force: point–box distances of a 41 x 41 grid on each face of A (spacing <= 0.1 m),
    an upper bound at most half a grid diagonal (<= 0.071 m) above the exact distance."""
    rng = np.random.default_rng(11)
    g = np.linspace(-1.0, 1.0, 41)
    grid = np.array(np.meshgrid(g, g, g)).reshape(3, -1).T
    surface = grid[(np.abs(grid) == 1.0).any(axis=1)]
    gaps = []
    for _ in range(100):
        A, B = _random_box(rng), _random_box(rng)
        exact = float(box_box_distance(A.centre, A.R, A.half, B))
        brute = float(point_box_distance(A.centre + (surface * A.half) @ A.R.T, B).min())
        assert exact <= brute + 1e-9
        spacing = 2.0 * A.half.max() / 40
        assert brute - exact <= 0.5 * math.sqrt(2) * spacing + 1e-9
        gaps.append(brute - exact)
    assert max(gaps) > 0.0     # the brute force is coarser: the test compares two different things


# ------------------------------------------------------------------ obstacles
def test_obstacles_of_a_yard_on_a_rolled_ship():
    """Containers as the yard places them: a 3-high deck stack and a quay box; the top box's top
    face centre is the yard's own top_centre, on a ship rolled 5 deg and pitched 1 deg."""
    yard = ContainerYard.from_poses(PARAMS, [(f"D{k}", 5000.0, "ship", (-19.5, 4.5, 2.591 * k, 0.3)) for k in range(3)]
                                    + [("Q1", 5000.0, "world", (0.0, 20.0, PARAMS.containers.quay_deck_height, 0.0))])
    eta = np.array([1.0, -0.5, 7.3, math.radians(5), math.radians(1), 0.02])
    boxes = {b.name: b for b in obstacles(PARAMS, eta, yard)}
    assert set(boxes) == {"hull", "quay", "container D0", "container D1", "container D2", "container Q1"}
    top, _ = yard.top_centre("D2", eta)
    b = boxes["container D2"]
    np.testing.assert_allclose(b.centre + b.R @ np.array([0, 0, b.half[2]]), top, atol=EXACT)
    # level ship: the stack's top 3 x 2.591 m above the deck (world z = deck height)
    level = {x.name: x for x in container_boxes(yard, LEVEL)}
    assert level["container D2"].top == pytest.approx(PARAMS.ship.deck_height + 3 * 2.591, abs=1e-9)
    # a container on the hook is part of the load, not an obstacle
    yard.attach("Q1", 0.0)
    assert "container Q1" not in {x.name for x in container_boxes(yard, LEVEL)}


def test_quay_hull_and_superstructure_boxes():
    c = PARAMS.containers
    q = quay_box(PARAMS)
    # 3.05 m short of the quay edge and 0.901 m above its deck, hand computed
    p = np.array([0.0, c.quay_edge_y - 3.05, c.quay_deck_height + 0.901])
    assert point_box_distance(p, q) == pytest.approx(math.hypot(3.05, 0.901), abs=1e-9)
    h = hull_box(PARAMS, LEVEL)
    assert h.top == pytest.approx(PARAMS.ship.deck_height, abs=EXACT)
    assert point_box_distance([0.0, PARAMS.ship.beam / 2 + 2.0, PARAMS.ship.deck_height], h) == pytest.approx(2.0, abs=EXACT)
    # the superstructure mechanism: a body-frame box goes with the ship (none by default: ReVolt has none)
    house = BodyBox("deckhouse", (10.0, 0.0, 3.0), (2.0, 3.0, 3.0))
    eta = np.array([5.0, 2.0, 7.0, 0.0, 0.0, math.pi / 2])
    hb = body_box(house, eta)
    np.testing.assert_allclose(hb.centre, [5.0, 12.0, 10.0], atol=EXACT)      # body x forward -> world y at psi 90 deg
    assert [b.kind for b in obstacles(PARAMS, LEVEL)] == ["hull", "quay"]


# ------------------------------------------------------------------ the crane and its load
def test_capsule_points_are_the_plants_forward_kinematics():
    model = ShipCraneModel(PARAMS)
    rng = np.random.default_rng(3)
    q = np.column_stack([rng.uniform(-math.pi, math.pi, 50), rng.uniform(0.0, 1.4, 50), rng.uniform(-2.8, 0.0, 50)])
    foot, luff, knuckle, tip = GEOM.body_points(q)
    for i in range(len(q)):
        pts = model.crane_points(q[i])
        np.testing.assert_allclose(luff[i], pts["luff_joint"], atol=EXACT)
        np.testing.assert_allclose(knuckle[i], pts["knuckle"], atol=EXACT)
        np.testing.assert_allclose(tip[i], pts["tip"], atol=EXACT)
    np.testing.assert_allclose(foot, 0.0)


def test_link_radii_are_the_thin_walled_sections_of_table_5():
    """clearance.yaml's radii re-derived from model.yaml's inertias (see the YAML's comment):
    each the derived value rounded up to the next cm, so not below it and within 1 cm."""
    from scipy.optimize import fsolve      # here, not at import: scipy.optimize is ~0.7 s of every collection
    c = PARAMS.crane
    derived = []
    M, (Ix, Iy, Iz) = c.base_mass, c.base_inertia
    derived.append(math.sqrt(Iz / M))
    for M, (Ix, Iy, Iz) in ((c.boom_mass, c.boom_inertia), (c.jib_mass, c.jib_inertia)):
        x2, z2 = (Iy + Iz - Ix) / (2 * M), (Ix + Iy - Iz) / (2 * M)
        f = lambda v: [(v[1] * v[0] ** 2 + v[0] ** 3 / 3) / (v[0] + v[1]) - x2,
                       (v[0] * v[1] ** 2 + v[1] ** 3 / 3) / (v[0] + v[1]) - z2]
        a, cc = fsolve(f, [1.0, 0.5], xtol=1e-12)
        derived.append(math.hypot(a, cc))
    for r, d in zip(CONFIG["links"].radii, derived):
        assert d <= r <= d + 0.01, (r, d)


def test_the_load_hangs_plumb_with_the_wire_stretch():
    """Spreader: ε = m g / EA = 1500 x 9.81 / (200 GPa x π (1 mm)²) = 0.023420; the spreader's centre
    (1 + ε) L below the tip, its box world-aligned even on a rolled ship; with a container the box
    reaches 2.591 m further down."""
    eps = 1500.0 * 9.81 / (2.0e11 * math.pi * 1e-6)
    spreader = Load.spreader(PARAMS)
    assert GEOM.stretch(spreader) == pytest.approx(eps, rel=1e-12)
    q = np.array([[math.pi / 2, 0.7, -1.0]])
    eta = np.array([0.0, 0.0, 7.4, math.radians(8), 0.0, 0.0])
    els = GEOM.elements(q, [5.0], eta, spreader)
    tip = els["jib"][1][0]
    centre, R, half = els["load"]
    np.testing.assert_allclose(centre[0], tip - [0, 0, 5.0 * (1 + eps)], atol=EXACT)
    np.testing.assert_allclose(R, np.eye(3), atol=EXACT)
    np.testing.assert_allclose(2 * half, [6.096, 2.4384, 0.3048], atol=EXACT)
    boxed = Load.with_container(PARAMS)
    c2, _, h2 = GEOM.elements(q, [5.0], eta, boxed)["load"]
    top = tip[2] - 5.0 * (1 + GEOM.stretch(boxed)) + 0.5 * 0.3048
    assert c2[0, 2] + h2[2] == pytest.approx(top, abs=EXACT)
    assert c2[0, 2] - h2[2] == pytest.approx(top - 0.3048 - 2.591, abs=EXACT)


def test_pose_clearances_at_the_thesis_start():
    """At Table 8's start (slew pi, over the stern, 5 m of wire) next to a 3-high deck stack whose
    inner face is at y = 3.281 m: the load's edge at y = 1.219 m, so 2.062 m (hand computed: the
    load spans body z 7.74-8.04 m, overlapping the third box's 5.18-7.77 m, so the gap is horizontal)."""
    yard = ContainerYard.from_poses(PARAMS, [(f"D{k}", 5000.0, "ship", (-19.5, 4.5, 2.591 * k, 0.0)) for k in range(3)])
    obs = obstacles(PARAMS, LEVEL, yard)
    table = pose_clearances([math.pi, 0.663, -0.995], 5.0, LEVEL, obs, GEOM, Load.spreader(PARAMS))
    near = {(c.element, c.obstacle): c.distance for c in table}
    assert near[("load", "container D2")] == pytest.approx((4.5 - 2.438 / 2) - 2.4384 / 2, abs=1e-9)
    # the links and the deck are a workspace restriction (self_distances), not an obstacle pair
    assert not {("base", "hull"), ("boom", "hull"), ("jib", "hull")} & set(near)
    assert ("load", "hull") in near and ("wire", "hull") in near
    # the boom's capsule over the deck: luff joint h = 3.2175 m minus the boom radius
    assert _self([math.pi, 0.663, -0.995])[("boom", "deck")] == pytest.approx(
        PARAMS.crane.h - CONFIG["links"].radii[1], abs=1e-9)
    print(f"\nthesis start: closest {table[0].element}-{table[0].obstacle} {table[0].distance:.3f} m")


# ------------------------------------------------------------------ self-collision
def _self(q, L=5.0, load=None):
    load = Load.spreader(PARAMS) if load is None else load
    return {(c.element, c.obstacle): c.distance
            for c in self_distances(np.asarray(q, float)[None, :], [L], LEVEL, GEOM, load, hull_box(PARAMS, LEVEL))}


def test_self_collision_of_the_folded_jib():
    """At the knuckle limit -2.80 rad the jib's tip is L2 sin(π - 2.80) = 2.090 m from the boom's
    axis (its foot 5.9 m from the knuckle, on the boom), 0.210 m clear of the boom's capsule;
    folded further (-3.0 rad) it is inside."""
    r = CONFIG["links"].radii
    d = _self([0.0, 1.0, -2.80])[("jib end", "boom")]
    assert d == pytest.approx(PARAMS.crane.L2 * math.sin(math.pi - 2.80) - r[1] - r[2], abs=1e-9)
    assert _self([0.0, 1.0, -3.0])[("jib end", "boom")] == 0.0


def test_self_collision_of_the_load_with_the_jib_and_of_the_jib_with_the_deck():
    r_jib = CONFIG["links"].radii[2]
    # a horizontal jib: the spreader's top (1 + ε) L - 0.152 m below the tip against the jib's end cap
    q = [0.0, 0.0, 0.0]
    eps = GEOM.stretch(Load.spreader(PARAMS))
    d = _self(q, L=2.0)[("load", "jib")]
    assert d == pytest.approx(2.0 * (1 + eps) - 0.5 * 0.3048 - r_jib, abs=1e-9)
    assert _self(q, L=0.5)[("load", "jib")] == 0.0         # the wire's minimum: the spreader in the jib
    # the jib pointing down over the deck: its tip (and capsule) below the deck plane
    low = _self([0.0, 0.3, -1.5])
    tip_z = PARAMS.crane.h + PARAMS.crane.L1 * math.sin(0.3) + PARAMS.crane.L2 * math.sin(-1.2)
    assert tip_z - r_jib > 0.0 and low[("jib", "deck")] == pytest.approx(tip_z - r_jib, abs=1e-9)
    assert _self([0.0, 0.1, -1.5])[("jib", "deck")] == 0.0  # tip 1.0 m below the deck

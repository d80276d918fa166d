"""Containers in the world (DESIGN §10): where every 20 ft box of a loading job is
and what it stands on (pure, no rclpy, no controller).

A container's pose is its bottom-face centre and its yaw (DESIGN §10).  Its support is one of

* ``ship``: a pose in the ship body frame ``revolt`` (§2); it moves with the ship's pose
  η = [x, y, z, φ, θ, ψ] (R_world_body = Rz(ψ) Ry(θ) Rx(φ));
* ``world``: a pose in the world frame (on the quay), fixed;
* ``stacked``: on top of another container, a pose relative to that one's bottom-face frame
  (x along its length, z up): it follows the container below;
* ``hook``: under the spreader, its top face against the spreader's bottom, turning with it: its
  world yaw is the spreader's plus the yaw it was locked at relative to the spreader (the
  spreader's world yaw is 0 in a run without the rotator, model/spreader_yaw.py).

:class:`ContainerYard` holds every container (in the scenario's order), gives their world
poses for a ship pose η (position + quaternion (x, y, z, w), each container's yaw composed
with the ship's attitude for ship-borne ones), resolves "on top of" (a box whose bottom is
within ``containers.support_tolerance`` of another's top, footprints overlapping, stands on
it), and answers occupancy and support queries for a slot (a pose in a frame).

The slot queries compare footprints as rectangles in the slot's frame's horizontal plane:
a pose in the other frame is carried over through η with its heading only (the tilt of a
rolling ship is ignored there: at 3° of roll cos 3° = 0.9986, under 1 cm over a box's 6 m).
World poses (:meth:`ContainerYard.world_poses`) are exact compositions, tilt included.
"""
from __future__ import annotations

import math
import struct
from dataclasses import dataclass, replace
from typing import Iterable, Sequence

import numpy as np

from .params import ModelParams
from .rotations import quaternion_from_rpy, quaternion_multiply, quaternion_to_matrix, rot_zyx

SHIP, WORLD, STACKED, HOOK = "ship", "world", "stacked", "hook"
#: The frames a pose may be given in (DESIGN §10).
FRAMES = (SHIP, WORLD)
#: What a slot can rest on besides another container (:meth:`ContainerYard.support_of_slot`).
DECK, QUAY = "deck", "quay"


_TOP = "top"                    # the kept poses' key of a top-face centre (next to the boxes' ids)
_F64 = struct.Struct("<d")      # a float's exact bits (signed zeros apart) for the kept poses' key


#: m: a ship-frame pose whose bottom is this close to the deck (the body frame's z = 0) stands on
#: the open deck, in one of its slots (a box's height, 2.59 m, puts one on another far beyond it)
DECK_HEIGHT_TOLERANCE = 0.10
#: m: two deck places this close (centre to centre) are one slot (a slot's place, not a landing's accuracy)
SLOT_MERGE_DISTANCE = 0.5
#: rad: two uses of one deck place this close in heading are one slot (the twistlocks' ±1°)
SLOT_YAW_TOLERANCE = math.radians(1.0)


@dataclass(frozen=True)
class DeckSlot:
    """A container slot on the ship's open deck: its centre ``x``, ``y`` (m) and heading ``yaw``
    (rad) in the body frame.  Its four corners carry the deck's fittings, a stacking cone in
    each corner casting's place under a flared landing guide (model.yaml ``guides``, ``slot_*``;
    docs/guides.md): a locked box lowered onto it is caught and aligned by them."""
    x: float
    y: float
    yaw: float


def on_deck(position, frame: str) -> bool:
    """A bottom-face pose ``position`` (m) in ``frame`` stands on the ship's open deck, in a slot."""
    return frame == SHIP and abs(float(position[2])) <= DECK_HEIGHT_TOLERANCE


def deck_slots(places: Iterable[tuple]) -> tuple[DeckSlot, ...]:
    """The ship's deck slots: every place of ``places`` — (bottom-face position m, yaw rad,
    frame) of the run's boxes and of its job's destinations — that is :func:`on_deck`, once.
    Boxes are stowed on a ship's deck only where it has fittings, so the places its containers
    stand on and are taken to are its slots (a scenario names no others).  A slot's fittings
    have one heading: a place used at headings more than :data:`SLOT_YAW_TOLERANCE` apart
    (modulo a half turn) has none, and is open deck."""
    slots: list[DeckSlot] = []
    unfitted: list[tuple[float, float]] = []
    for position, yaw, frame in places:
        if not on_deck(position, frame):
            continue
        x, y = float(position[0]), float(position[1])
        if any(math.hypot(x - ux, y - uy) <= SLOT_MERGE_DISTANCE for ux, uy in unfitted):
            continue
        same = [s for s in slots if math.hypot(x - s.x, y - s.y) <= SLOT_MERGE_DISTANCE]
        if not same:
            slots.append(DeckSlot(x, y, float(yaw)))
        elif abs(math.remainder(float(yaw) - same[0].yaw, math.pi)) > SLOT_YAW_TOLERANCE:
            slots.remove(same[0])
            unfitted.append((same[0].x, same[0].y))
    return tuple(slots)


class ContainerError(ValueError):
    """A container operation that the yard's state does not allow (unknown id, a box under another, ...)."""


@dataclass(frozen=True)
class Support:
    """What holds a container: ``kind`` one of ship, world, stacked, hook.

    ``pose`` (x, y, z m, yaw rad): ship / world: the bottom-face centre and yaw in that
    frame; stacked: relative to the bottom-face frame of ``on`` (z = that box's height);
    hook: (0, 0, 0, yaw relative to the spreader's)."""
    kind: str
    pose: tuple = (0.0, 0.0, 0.0, 0.0)
    on: str | None = None


@dataclass(frozen=True)
class Container:
    id: str
    mass: float          # kg, gross
    support: Support


def _yaw_quaternion(yaw: float) -> tuple:
    return quaternion_from_rpy(0.0, 0.0, yaw)


def wrap_angle(a: float) -> float:
    """An angle in (-π, π]."""
    return -math.remainder(-a, 2.0 * math.pi)


_wrap = wrap_angle


def footprint_penetration(a, b, half_a, half_b) -> float:
    """Separating-axis penetration depth (m) of two rectangles in a plane: ``a``, ``b`` =
    (x, y, yaw) of their centres (m, rad), ``half_a``, ``half_b`` = (half length, half width)
    (m).  Positive: they overlap by that much along the axis of least overlap; ≤ 0: apart
    (touching at 0)."""
    depth = math.inf
    axes_a = ((math.cos(a[2]), math.sin(a[2])), (-math.sin(a[2]), math.cos(a[2])))
    axes_b = ((math.cos(b[2]), math.sin(b[2])), (-math.sin(b[2]), math.cos(b[2])))
    dx, dy = b[0] - a[0], b[1] - a[1]
    for n in axes_a + axes_b:
        ra = half_a[0] * abs(axes_a[0][0] * n[0] + axes_a[0][1] * n[1]) \
            + half_a[1] * abs(axes_a[1][0] * n[0] + axes_a[1][1] * n[1])
        rb = half_b[0] * abs(axes_b[0][0] * n[0] + axes_b[0][1] * n[1]) \
            + half_b[1] * abs(axes_b[1][0] * n[0] + axes_b[1][1] * n[1])
        depth = min(depth, ra + rb - abs(dx * n[0] + dy * n[1]))
    return depth


def convert_pose(pose, frame_from: str, frame_to: str, eta) -> tuple:
    """A bottom-face pose (x, y, z m, yaw rad) from one frame (ship | world) to the other at
    ship pose η: the position exactly, the yaw as the heading of the box's x axis in the
    target frame's horizontal plane (tilt dropped, see the module docstring)."""
    if frame_from == frame_to:
        return tuple(float(v) for v in pose)
    eta = np.asarray(eta, float)
    R = rot_zyx(eta[3], eta[4], eta[5])
    x, y, z, yaw = (float(v) for v in pose)
    axis = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    if frame_from == SHIP and frame_to == WORLD:
        p = eta[0:3] + R @ np.array([x, y, z])
        a = R @ axis
    elif frame_from == WORLD and frame_to == SHIP:
        p = R.T @ (np.array([x, y, z]) - eta[0:3])
        a = R.T @ axis
    else:
        raise ContainerError(f"frame must be one of {', '.join(FRAMES)}, got {frame_from!r} -> {frame_to!r}")
    return (float(p[0]), float(p[1]), float(p[2]), math.atan2(a[1], a[0]))


class ContainerYard:
    """Every container of a run, in order; see the module docstring.

    ``params``: the plant's :class:`~.params.ModelParams` (``containers`` for the box size and
    tolerances, ``ship`` for the deck's length and beam, ``spreader.height`` for the hook)."""

    def __init__(self, params: ModelParams, containers: Iterable[Container] = ()):
        self.params = params
        c = params.containers
        self.size = c.size_20ft                                    # m, (length, width, height)
        self.half = (0.5 * c.length_20ft, 0.5 * c.width_20ft)     # m, footprint half extents
        self.tol = c.support_tolerance
        self.overlap_tol = c.overlap_tolerance
        self._items: dict[str, Container] = {}
        self._poses: tuple[bytes, dict] = (b"", {})     # (the pose's inputs, cid -> world pose)
        for k in containers:
            if k.id in self._items:
                raise ContainerError(f"duplicate container id {k.id!r}")
            self._items[k.id] = k

    @classmethod
    def from_poses(cls, params: ModelParams, entries: Iterable[tuple]) -> "ContainerYard":
        """A yard of ``(id, mass kg, frame, (x, y, z m, yaw rad))`` entries, each resolved
        onto the container it stands on (lowest first, so the order of the entries does not
        matter); the yard keeps the entries' order."""
        entries = list(entries)
        yard = cls(params)
        order = sorted(range(len(entries)), key=lambda i: (entries[i][3][2], i))
        placed = {}
        for i in order:
            cid, mass, frame, pose = entries[i]
            if cid in placed or cid in yard._items:
                raise ContainerError(f"duplicate container id {cid!r}")
            yard._items[cid] = Container(str(cid), float(mass), yard._resolve(frame, pose, exclude={cid}))
            placed[cid] = i
        yard._items = {entries[i][0]: yard._items[entries[i][0]] for i in range(len(entries))}
        yard._poses = (b"", {})
        return yard

    # -- state ---------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self._items)

    def __iter__(self):
        return iter(self._items.values())

    @property
    def ids(self) -> tuple:
        return tuple(self._items)

    def get(self, cid: str) -> Container:
        try:
            return self._items[cid]
        except KeyError:
            raise ContainerError(f"no container {cid!r} (known: {', '.join(self._items) or 'none'})") from None

    def copy(self) -> "ContainerYard":
        return ContainerYard(self.params, self._items.values())

    def on_top_of(self, cid: str) -> str | None:
        """The id of the container ``cid`` stands on, or None."""
        s = self.get(cid).support
        return s.on if s.kind == STACKED else None

    def stacked_on(self, cid: str) -> tuple:
        """The ids of the containers standing directly on ``cid``."""
        self.get(cid)
        return tuple(k.id for k in self if k.support.kind == STACKED and k.support.on == cid)

    def root_frame(self, cid: str) -> str:
        """ship, world or hook: what the bottom of ``cid``'s stack is held by."""
        s = self.get(cid).support
        while s.kind == STACKED:
            s = self.get(s.on).support
        return s.kind

    def pose_in_frame(self, cid: str) -> tuple[str, tuple]:
        """(frame, (x, y, z, yaw)) of ``cid``'s bottom face in its stack's root frame (ship or
        world), exactly composed (yaw-only rotations); ContainerError for a box on the hook."""
        s = self.get(cid).support
        if s.kind == HOOK:
            raise ContainerError(f"container {cid!r} is on the hook: its pose comes from the spreader")
        if s.kind in FRAMES:
            return s.kind, tuple(s.pose)
        frame, (x, y, z, yaw) = self.pose_in_frame(s.on)
        dx, dy, dz, dyaw = s.pose
        c, sn = math.cos(yaw), math.sin(yaw)
        return frame, (x + c * dx - sn * dy, y + sn * dx + c * dy, z + dz, yaw + dyaw)

    # -- moves (pick and set down) ---------------------------------------------------------
    def attach(self, cid: str, yaw: float) -> None:
        """``cid`` goes on the hook at yaw ``yaw`` (rad) relative to the spreader's (its world yaw
        is then the spreader's plus ``yaw``, turning with it); refused while another box stands
        on it or something is already on the hook."""
        self.get(cid)
        above = self.stacked_on(cid)
        if above:
            raise ContainerError(f"container {cid!r} cannot be lifted: {', '.join(above)} stands on it")
        hooked = [k.id for k in self if k.support.kind == HOOK]
        if hooked:
            raise ContainerError(f"container {cid!r} cannot be lifted: {hooked[0]!r} is already on the hook")
        self._items[cid] = replace(self._items[cid], support=Support(HOOK, (0.0, 0.0, 0.0, float(yaw))))
        self._poses = (b"", {})

    def set_down(self, cid: str, frame: str, pose) -> None:
        """``cid`` rests at ``pose`` (x, y, z m, yaw rad) in ``frame`` (ship | world),
        stacked on the box it stands on if any."""
        self.get(cid)
        self._items[cid] = replace(self._items[cid], support=self._resolve(frame, pose, exclude={cid}))
        self._poses = (b"", {})

    def _resolve(self, frame: str, pose, exclude=()) -> Support:
        if frame not in FRAMES:
            raise ContainerError(f"frame must be one of {', '.join(FRAMES)}, got {frame!r}")
        pose = tuple(float(v) for v in pose)
        below = self._container_below(frame, pose, None, exclude, same_frame_only=True)
        if below is None:
            return Support(frame, pose)
        _, (x, y, z, yaw) = self.pose_in_frame(below)
        c, s = math.cos(yaw), math.sin(yaw)
        dx, dy = pose[0] - x, pose[1] - y
        # the box rests on the top face: z snapped to the height of the box below
        return Support(STACKED, (c * dx + s * dy, -s * dx + c * dy, self.size[2], _wrap(pose[3] - yaw)), below)

    # -- world poses ---------------------------------------------------------------------
    def world_pose(self, cid: str, eta, spreader=None, spreader_yaw: float = 0.0) -> tuple[np.ndarray, tuple]:
        """(bottom-face centre (3,) m, quaternion (x, y, z, w)) of ``cid`` in the world at ship
        pose η (m, rad); ``spreader``: the spreader CoG (world, m), needed for a box on the hook;
        ``spreader_yaw``: the spreader's world yaw (rad; 0 without the rotator), which a box on
        the hook turns with.

        The poses of one (η, spreader, spreader yaw) are kept until the next (or a move): a
        tick asks for them several times (the poses it publishes, the surface under the load,
        the boxes under a stack); the kept ones are the same numbers, returned as copies."""
        eta = np.asarray(eta, float)
        spreader = None if spreader is None else np.asarray(spreader, float)
        poses = self._kept(eta, spreader, spreader_yaw)
        kept = poses.get(cid)
        if kept is None:
            kept = poses[cid] = self._world_pose(cid, eta, spreader, spreader_yaw)
        return kept[0].copy(), kept[1]

    def _kept(self, eta: np.ndarray, spreader: np.ndarray | None, spreader_yaw: float) -> dict:
        """The poses kept for these inputs (a new, empty dict for new ones)."""
        key = b"".join((eta.tobytes(), b"-" if spreader is None else spreader.tobytes(),
                        _F64.pack(spreader_yaw)))
        known, poses = self._poses
        if key != known:
            poses = {}
            self._poses = (key, poses)
        return poses

    def _world_pose(self, cid: str, eta, spreader, spreader_yaw: float) -> tuple[np.ndarray, tuple]:
        s = self.get(cid).support
        if s.kind == SHIP:
            roll, pitch, yaw = eta[3:6].tolist()     # Python floats: the same numbers, cheaper calls
            R = rot_zyx(roll, pitch, yaw)
            q = quaternion_multiply(quaternion_from_rpy(roll, pitch, yaw), _yaw_quaternion(s.pose[3]))
            return eta[0:3] + R @ np.asarray(s.pose[0:3], float), q
        if s.kind == WORLD:
            return np.asarray(s.pose[0:3], float), _yaw_quaternion(s.pose[3])
        if s.kind == HOOK:
            if spreader is None:
                raise ContainerError(f"container {cid!r} is on the hook: its world pose needs the spreader's position")
            bottom = np.asarray(spreader, float) - np.array(
                [0.0, 0.0, 0.5 * self.params.spreader.height + self.size[2]])
            # (a zero spreader yaw adds nothing, not even to a signed zero: a run without the rotator is as it was)
            return bottom, _yaw_quaternion(float(spreader_yaw) + s.pose[3] if spreader_yaw else s.pose[3])
        p, q = self.world_pose(s.on, eta, spreader, spreader_yaw)
        return p + quaternion_to_matrix(q) @ np.asarray(s.pose[0:3], float), quaternion_multiply(
            q, _yaw_quaternion(s.pose[3]))

    def world_poses(self, eta, spreader=None, *, centre: bool = False,
                    spreader_yaw: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Every container in order: positions (n, 3) m (bottom-face centres, or the box
        centres with ``centre``) and quaternions (n, 4) (x, y, z, w), world (``spreader``,
        ``spreader_yaw``: as :meth:`world_pose`)."""
        n = len(self._items)
        pos, quat = np.zeros((n, 3)), np.zeros((n, 4))
        up = np.array([0.0, 0.0, 0.5 * self.size[2]])
        for i, cid in enumerate(self._items):
            p, q = self.world_pose(cid, eta, spreader, spreader_yaw)
            pos[i] = p + quaternion_to_matrix(q) @ up if centre else p
            quat[i] = q
        return pos, quat

    def top_centre(self, cid: str, eta, spreader=None, spreader_yaw: float = 0.0) -> tuple[np.ndarray, float]:
        """(top-face centre (3,) m, heading of the box's x axis rad), world: where a spreader lands."""
        eta = np.asarray(eta, float)
        spreader = None if spreader is None else np.asarray(spreader, float)
        poses = self._kept(eta, spreader, spreader_yaw)
        kept = poses.get((_TOP, cid))
        if kept is None:
            p, q = self.world_pose(cid, eta, spreader, spreader_yaw)
            R = quaternion_to_matrix(q)
            kept = poses[(_TOP, cid)] = (p + R @ np.array([0.0, 0.0, self.size[2]]), math.atan2(R[1, 0], R[0, 0]))
        return kept[0].copy(), kept[1]

    # -- slot queries ---------------------------------------------------------------------
    def _others_in(self, frame: str, eta, exclude, same_frame_only: bool = False):
        """(id, pose in ``frame``) of every resting container not in ``exclude``."""
        for k in self:
            if k.id in exclude or self.root_frame(k.id) == HOOK:
                continue
            f, pose = self.pose_in_frame(k.id)
            if same_frame_only and f != frame:
                continue
            yield k.id, convert_pose(pose, f, frame, eta)

    def _overlap(self, a, b) -> bool:
        return footprint_penetration((a[0], a[1], a[3]), (b[0], b[1], b[3]), self.half, self.half) > self.overlap_tol

    def _container_below(self, frame, pose, eta, exclude, same_frame_only=False) -> str | None:
        best, best_d = None, math.inf
        for cid, other in self._others_in(frame, eta, exclude, same_frame_only):
            if abs(pose[2] - (other[2] + self.size[2])) <= self.tol and self._overlap(pose, other):
                d = math.hypot(pose[0] - other[0], pose[1] - other[1])
                if d < best_d:
                    best, best_d = cid, d
        return best

    def occupants(self, frame: str, pose, eta, exclude: Sequence[str] = ()) -> tuple:
        """Ids of the resting containers that would intersect a box at ``pose`` (x, y, z m,
        yaw rad) in ``frame`` at ship pose η: footprints and heights both overlapping by more
        than ``containers.overlap_tolerance`` (the box below a slot, touching its bottom, is
        its support, not an occupant)."""
        pose = tuple(float(v) for v in pose)
        h = self.size[2]
        out = []
        for cid, other in self._others_in(frame, eta, set(exclude)):
            vertical = min(pose[2] + h, other[2] + h) - max(pose[2], other[2])
            if vertical > self.overlap_tol and self._overlap(pose, other):
                out.append(cid)
        return tuple(out)

    def support_of_slot(self, frame: str, pose, eta, exclude: Sequence[str] = ()) -> str | None:
        """What a box at ``pose`` in ``frame`` would rest on at ship pose η: ``deck`` (its
        bottom within ``support_tolerance`` of the deck plane, body z = 0, its footprint on
        the hull's Lpp × B), ``quay`` (of the quay deck, world z = ``quay_deck_height``, its
        footprint at y ≥ ``quay_edge_y``), the id of a container it stands on, or None
        (floating)."""
        pose = tuple(float(v) for v in pose)
        below = self._container_below(frame, pose, eta, set(exclude))
        if below is not None:
            return below
        c = self.params.containers
        body = convert_pose(pose, frame, SHIP, eta)
        ship = self.params.ship
        if abs(body[2]) <= self.tol and all(abs(x) <= 0.5 * ship.length + self.tol and abs(y) <= 0.5 * ship.beam
                                            + self.tol for x, y in self.corners(body)):
            return DECK
        world = convert_pose(pose, frame, WORLD, eta)
        if abs(world[2] - c.quay_deck_height) <= self.tol and all(
                y >= c.quay_edge_y - self.tol for _, y in self.corners(world)):
            return QUAY
        return None

    def corners(self, pose) -> list[tuple[float, float]]:
        """The footprint's four corners (x, y) m of a box at ``pose`` in its frame's plane."""
        x, y, _, yaw = pose
        c, s = math.cos(yaw), math.sin(yaw)
        a, b = self.half
        return [(x + c * u - s * v, y + s * u + c * v) for u, v in ((a, b), (-a, b), (-a, -b), (a, -b))]

    def is_supported(self, cid: str, eta, spreader=None, spreader_yaw: float = 0.0) -> bool:
        """Whether ``cid`` (resting or on the hook) has its bottom on a support: deck, quay or
        another container's top (the twistlocks' unlock condition)."""
        s = self.get(cid).support
        if s.kind == STACKED:
            return True
        if s.kind in FRAMES:
            return self.support_of_slot(s.kind, s.pose, eta, exclude=(cid,)) is not None
        p, q = self.world_pose(cid, eta, spreader, spreader_yaw)
        R = quaternion_to_matrix(q)
        pose = (float(p[0]), float(p[1]), float(p[2]), math.atan2(R[1, 0], R[0, 0]))
        return self.support_of_slot(WORLD, pose, eta, exclude=(cid,)) is not None

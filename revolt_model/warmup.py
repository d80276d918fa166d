"""Explicit warm-up of the plant's compiled kernel (numba, ``cache=True``).

A run or a node calls :func:`warm_up` where it starts; constructing a
:class:`.ShipCraneModel` compiles nothing (a :class:`.Simulation` evaluates its initial
state, no more).  On a cold numba cache (a fresh clone, an edited kernel) the first call of
each compiled entry point compiles it, for seconds in all: the first controller tick of a
fresh ``make demo`` took 2.3 s when that happened inside it.  With a warm cache the call
only loads the cached machine code.
"""
from __future__ import annotations

import numpy as np

from . import kernel as K
from .params import ModelParams, load_params
from .rotations import cross, rot_zyx
from .ship_crane import pack_parameters

#: A crane pose for the warm-up calls (any finite pose does: only the types matter).
_Q = (0.0, 0.5, -0.5)


def warm_up(params: ModelParams | None = None, *, simulation: bool = True) -> None:
    """Compile or load every kernel function called from Python (by the model, the
    simulation and the controllers), with the argument types they pass: C-contiguous
    float64 arrays, float scalars, an int sub-step count.  ``params``: the plant parameters
    (``load_params()`` by default; the values do not matter, they only have to be sane).

    ``simulation=False``: only what :class:`.ShipCraneModel` and the controllers call
    (kinematics, inertia, :func:`.kernel.tip_in_world`, ``rot_zyx``, ``cross``), not the simulation's
    observation and integrator (~70 ms more to load; a controller process never calls them).
    The first cache load of a process also pays numba's start-up, ~0.5 s here."""
    p = params if params is not None else load_params()
    P = pack_parameters(p)
    q = np.array(_Q)
    # ShipCraneModel's kinematics and inertia
    G, E = K.crane_frames(q, P)
    K.joint_velocity_jacobians(G, E)
    K.link_inertias_body(E, P)
    # the tip in the world and R_world_body (controllers, Simulation.ship_rotation)
    eta = np.array([0.0, 0.0, p.ship.deck_height, 0.0, 0.0, 0.0])
    tip = K.tip_in_world(eta, q, P)
    rot_zyx(0.0, 0.0, 0.0)
    cross(q, q)                     # the ship-induced tip velocity of the controllers
    if not simulation:
        return
    # the simulation's observation and integration, the spreader hanging under the tip
    x = np.zeros(K.NX)
    x[K.X_ETA:K.X_ETA + 6] = eta
    x[K.X_Q:K.X_Q + 3] = q
    x[K.X_L] = p.wire.initial_length
    x[K.X_RS:K.X_RS + 3] = tip - np.array([0.0, 0.0, p.wire.initial_length])
    u = np.zeros(K.NU)
    K.observe(x, u, P)
    K.advance(x, u, P, float(p.simulation.physics_step), 1)
    # wind and current: the hull's environment load of Simulation.environment_load
    K.environment_wrench(eta, np.zeros(6), u, P)
    K.gust_sum(np.ones(3), np.ones(3), np.ones(3), 0.0)     # WindField.speed's per-tick sum
    # hydrodynamics: cummins entry points (the seakeeping added mass, the wave load)
    K.added_mass_body(eta, P)
    c = np.zeros((1, 6))
    one = np.ones(1)
    K.wave_load_samples(c, c, one, one, one, one, one, 0.0, 0.0, 30.0, 0.0, 0.005, 3, np.zeros(18))

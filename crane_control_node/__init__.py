"""crane_control_node: the crane's controller (DESIGN §8 layer 3, node on top).

Owns the transport (the quintic played in joint space or along its world path), sway
damping, crane-tip station keeping and the tip-velocity -> joint-rate map
(:mod:`.crane_controller`, :mod:`.sway_control`, parameters in :mod:`.config` and
``params/``), the per-tick adapter :class:`.tick.CraneTick` with its inputs and outputs
(:data:`.tick.INPUTS`, :class:`.tick.CraneOutputs`), and the thin node :mod:`.node`.
What it shares with the FSM and the winch (PID, IK, quintic, transport planner) lives in
:mod:`control_common`.
"""

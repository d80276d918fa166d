"""fsm_node: the supervisor (DESIGN §8 layer 3, node on top).

Owns the loading state machine (:mod:`.fsm`), the safety checks that send it to HOLD
(:mod:`.safety`), their parameter files (:mod:`.config`, ``params/``), the per-tick adapter
:class:`.tick.FsmTick` with its inputs and outputs (:data:`.tick.INPUTS`,
:class:`.tick.FsmOutputs`), and the thin node :mod:`.node` (with the RESUME and ABORT
services).  It checks reach with the crane's own planner, :mod:`control_common.transport`.
"""

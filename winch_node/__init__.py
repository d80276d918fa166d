"""winch_node: the winch's controller (DESIGN §8 layer 3, node on top).

Owns wire lowering with heave compensation: the reference filter (:mod:`.reference_filter`),
the winch controller and its parameters (:mod:`.winch_controller`, ``params/``), the
per-tick adapter :class:`.tick.WinchTick` with its inputs and outputs (:data:`.tick.INPUTS`,
:class:`.tick.WinchOutputs`), and the thin node :mod:`.node`.  Its PID is
:mod:`control_common.pid`.
"""

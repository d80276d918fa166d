"""revolt_sim_node: the ReVolt ship–crane–wire–spreader simulator, and the runs built on it.

Owns, by layer (DESIGN §8):

* plant — :mod:`.model` (physics, numba kernel, :class:`~.model.Simulation`), with the
  parameter loader :mod:`.parameters` and :mod:`.validation` it uses; no rclpy;
* the simulator's per-tick logic — :mod:`.sim_tick` (what the simulator publishes each
  tick, as CDR bytes), :mod:`.lockstep` (lockstep and watchdog bookkeeping),
  :mod:`.visualization` (the 3D scene as primitives);
* runs — :mod:`.runs` (scenarios, profiles, the headless closed loop, the launcher, metrics,
  reproduction);
* nodes — :mod:`.node` (``revolt_sim_node``, the only ``/clock`` publisher) and :mod:`.demo`
  (``revolt_physics_demo``).
"""

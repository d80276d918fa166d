# Anti-heeling ballast controller (issue 13; ballast_node/ballast_controller.py; used only in a run
# whose scenario has a `ballast:` block).  The scenario's ballast.list_limit (deg) is the bound;
# these are the controller's margins inside it and its gains.  Every value a project choice.

ballast_control:
  gate_margin: {value: 1.5, unit: deg, source: "project choice: the pump may list the ship to list_limit - 1.5 deg on the far side while it runs ahead of the crane (the pre-heel, the catch-up through the move): room for the wave-frequency roll and the crane's inertial moments above the quasi-static list the gate is computed for"}
  plan_margin: {value: 0.5, unit: deg, source: "project choice: the transport planner paces the move so that the loading computer's quasi-static list stays within list_limit - 0.5 deg (control_common.anti_heel.pace_move); the rest is for what that model leaves out (pitch coupling, the hull's nonlinear buoyancy, the load's swing)"}
  gain: {value: 0.1, unit: 1/s, source: "project choice: command = gain x (target - transfer) kg/s: full flow (129 kg/s) beyond 1.3 t of error, a 10 s approach below it (twice the pump's 5 s lag, so the flow does not overshoot)"}
  guard_margin: {value: 0.5, unit: deg, source: "project choice: when the measured list (low-passed) is beyond list_limit - 0.5 deg the pump stops any flow that would list the ship further (the model-free last line of the law)"}
  list_filter_time_constant: {value: 10.0, unit: s, source: "project choice: first-order low-pass of the measured roll for the guard, 10 s: the list, not the wave-frequency roll (periods 5-12 s) nor the roll's natural period (~15 s at GM 0.27 m)"}

# Anti-heeling ballast controller (issue 13; ballast_node/ballast_controller.py; used only in a run
# whose scenario has a `ballast:` block).  The scenario's ballast.list_limit (deg) is the bound;
# these are the controller's margins inside it and its gains.  Every value a project choice.

ballast_control:
  gate_margin: {value: 1.5, unit: deg, source: "project choice: the pump may list the ship to list_limit - 1.5 deg on the far side while it runs ahead of the crane (the pre-heel, the catch-up through the move): room for the wave-frequency roll and the crane's inertial moments above the quasi-static list the gate is computed for"}
  plan_margin: {value: 0.5, unit: deg, source: "project choice: the transport planner paces the move so that the loading computer's quasi-static list stays within list_limit - 0.5 deg (control_common.anti_heel.pace_move); the rest is for what that model leaves out (pitch coupling, the hull's nonlinear buoyancy, the load's swing)"}
  gain: {value: 0.1, unit: 1/s, source: "project choice: command = gain x (target - transfer) kg/s: full flow (129 kg/s) beyond 1.3 t of error, a 10 s approach below it (twice the pump's 5 s lag, so the flow does not overshoot)"}
  guard_margin: {value: 0.5, unit: deg, source: "project choice: when the measured list (low-passed) is beyond list_limit - 0.5 deg the pump stops any flow that would list the ship further (the model-free last line of the law)"}
  list_filter_time_constant: {value: 10.0, unit: s, source: "project choice: first-order low-pass of the measured roll for the guard, 10 s: the list, not the wave-frequency roll (periods 5-12 s) nor the roll's natural period (~15 s at GM 0.27 m)"}
  # A job's legs (issue 13): the pump follows a transfer schedule planned along the leg's path
  # (control_common.anti_heel.schedule_move) instead of pumping towards the end pose's transfer.
  schedule_flow_fraction: {value: 0.95, unit: "-", source: "project choice: the schedule asks the pump for at most 95 % of its rating (123 kg/s of 129): the rest is the feedback's room to catch up what the lag and the model leave"}
  schedule_pre_time: {value: 10.0, unit: s, source: "project choice: the schedule of a leg after the job's first begins this long before the crane moves, in the hoist before it (the crane still, the load on the hook): the jobs' hoists take 14.7-14.8 s (tests/test_job.py), so 10 s leaves a third of it spare; a hoist that ends sooner starts the transport with the pump behind its schedule, which the feedback and the list guard take up"}
  schedule_gain: {value: 0.2, unit: 1/s, source: "project choice: feedback on the schedule's transfer error, 0.2 1/s (a 5 s approach, the pump's lag): on top of the schedule's own flow, so faster than the go-to-target law's 0.1; 0.1 and 0.3 pace job_load_3's transports 5-8 % slower (python -m revolt_sim_node.runs.anti_heel --scenario job_load_3)"}

"""The names a scenario file's fields take (enumerations, no models): shared by the schema
(:mod:`loading_runs.scenario_schema`, pydantic) and by code that reads an already-validated
scenario without it (a node process of ``loading_run``, :func:`loading_runs.scenario.scenario_from_json`)."""

#: ``fsm_start`` / ``fsm_end`` values (fsm_node's states a run may start or end in).
FSM_START_STATES = ("STANDBY", "CRANE_TRANSPORT", "SWAY_COMPENSATION", "WIRE_CONTROL")
FSM_END_STATES = ("CRANE_TRANSPORT", "SWAY_COMPENSATION", "WIRE_CONTROL")
#: ``initial.joints`` value that starts the crane at the tip setpoint above the target.
AT_TIP_SETPOINT = "at_tip_setpoint"
#: ``heave_compensation`` names (true = all, false = none).
HEAVE_COMPENSATION = ("all", "crane", "winch", "none")
#: ``excitation[].axis`` of a sinusoid: world x, y, z, roll, pitch, yaw.
AXES = ("x", "y", "z", "roll", "pitch", "yaw")
FRAMES = ("ship", "world")
CONTAINER_SIZES = ("20ft",)
BALLAST_PACING = ("auto", "none")
#: ``controller`` keys and their values.
CONTROLLER_KEYS = {"mode": ("thesis", "improved"), "p2p_table": ("table7", "table8"), "transport_path": ("joint", "world")}

# Override file for load_fsm_params(path): keep damping sway while lowering the wire
# (the thesis stops it, §8.5; §8.5.3 suggests keeping it).  Units/sources in fsm.yaml.
fsm:
  sway_in_wire_control: "on"

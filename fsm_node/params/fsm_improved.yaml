# Override file for load_fsm_params(path): damp sway during the transport and keep damping
# it while lowering the wire (the thesis does neither, §8.5; §8.5.3 suggests the second).
# Units/sources in fsm.yaml.
fsm:
  sway_in_wire_control: "on"
  sway_in_transport: "on"

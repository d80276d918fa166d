# Override file for load_winch_params(path): the project's improved winch control (rate
# feed-forward).  Values only; units and sources are in winch.yaml.
feedforward:
  rate: "on"

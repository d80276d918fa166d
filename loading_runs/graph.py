"""The node graph of a run: which nodes, each node's ROS parameters, and constructing them.

``loading_run`` starts these four nodes (one process each, ``python -m MODULE``, or all in
one process); :func:`node_parameters` writes the ``--params-file`` every node reads.
"""
from __future__ import annotations

import importlib
from pathlib import Path

from .scenario import load_scenario, scenario_to_json, sea_state_overrides

#: The simulator's ROS parameter of each sea-state override (``--hs --tp --heading --seed``).
SEA_STATE_PARAMETERS = {"hs": "wave_hs", "tp": "wave_tp", "heading": "wave_heading", "seed": "wave_seed"}


#: The nodes of every run.
NODES = ("revolt_sim_node", "crane_control_node", "winch_node", "fsm_node")
#: Every node a run may have: ``ballast_node`` only in a run whose scenario has ``ballast:`` (:func:`run_nodes`).
ALL_NODES = NODES + ("ballast_node",)
#: The nodes ``loading_run --respawn`` may restart: the controllers whose loss the simulator's
#: watchdog holds and whose restart the FSM's RESUME re-plans for from the measured state (the crane
#: re-plans its transport from the joints, the winch restarts from the measured wire length).  Not
#: the simulator (it is the plant's state) nor fsm_node (it holds the operation's progress: a fresh
#: one would start the job again), nor ballast_node (its restart mid-job is not checked by a test).
RESPAWNABLE = ("crane_control_node", "winch_node")
#: The nodes a run cannot go on without, ``--keep-going`` or not: the simulator (the plant's state)
#: and fsm_node (the operation's progress; the controllers tick on its status, so without it no
#: command input of the simulator is live and the plant creeps one tick per ``command_timeout``).
#: Neither can be restarted into the same run (see :data:`RESPAWNABLE`), so the run ends at the
#: death instead of stalling until the launcher's "graph stalled" limit.
ESSENTIAL = ("revolt_sim_node", "fsm_node")
MODULES = {"revolt_sim_node": "revolt_sim_node.node", "crane_control_node": "crane_control_node.node",
           "winch_node": "winch_node.node", "fsm_node": "fsm_node.node", "ballast_node": "ballast_node.node"}
#: Each node's class, ``module:Class`` (``--in-process`` constructs them in one process).
NODE_CLASSES = {"revolt_sim_node": "revolt_sim_node.node:RevoltSimNode",
                "crane_control_node": "crane_control_node.node:CraneControlNode",
                "winch_node": "winch_node.node:WinchNode", "fsm_node": "fsm_node.node:FsmNode",
                "ballast_node": "ballast_node.node:BallastNode"}


def run_nodes(scenario) -> tuple[str, ...]:
    """The nodes of a run of ``scenario``: :data:`NODES`, and ``ballast_node`` with ballast."""
    return NODES + (("ballast_node",) if scenario.ballast is not None else ())


def node_parameters(args, scenario) -> dict:
    """The ``--params-file`` content: every node's ROS parameters for this run."""
    common = {"scenario": scenario.source}
    sim = dict(common, duration=float(scenario.duration), realtime=bool(args.realtime),
               target=[float(v) for v in scenario.target], wait_for_start=True)
    if getattr(args, "command_timeout", None) is not None:
        sim["command_timeout"] = float(args.command_timeout)
    if getattr(args, "watchdog_ticks", None) is not None:
        sim["watchdog_ticks"] = int(args.watchdog_ticks)
    if getattr(args, "start_timeout", None) is not None:
        sim["start_timeout"] = float(args.start_timeout)
    if getattr(args, "clock_every", None) is not None:
        sim["clock_every"] = int(args.clock_every)
    # the sea-state overrides reach the simulator as the target does (the controllers do not read the sea)
    for key, value in sea_state_overrides(args).items():
        sim[SEA_STATE_PARAMETERS[key]] = int(value) if key == "seed" else float(value)
    ctrl = dict(common, use_sim_time=True)
    mode = dict(mode=args.controller) if getattr(args, "controller", None) else {}
    fsm = dict(ctrl, **mode)
    if getattr(args, "fsm_params", None):
        fsm["fsm_params"] = str(Path(args.fsm_params).resolve())
    # both controllers get both switches: each resolves the same profile (runs.profile)
    switches = dict(sway_compensation=bool(scenario.sway_compensation),
                    heave_compensation=str(scenario.heave_compensation))
    out = {
        "revolt_sim_node": {"ros__parameters": sim},
        "crane_control_node": {"ros__parameters": dict(ctrl, **switches, **mode)},
        "winch_node": {"ros__parameters": dict(ctrl, **switches, **mode)},
        "fsm_node": {"ros__parameters": fsm},
    }
    inputs = ["crane", "winch"]
    if scenario.ballast is not None:       # the pump's command is a lockstep input of the simulator
        inputs.append("ballast")
        out["ballast_node"] = {"ros__parameters": dict(ctrl, **mode)}
    if scenario.job and scenario.containers:     # so are the twistlocks' requests, from fsm_node
        inputs.append("twistlock")
    if len(inputs) > 2:
        sim["lockstep_inputs"] = inputs
    return out


#: The file of each node's validated scenario in a run's folder (:func:`hand_over_scenarios`).
SCENARIO_JSON = "scenario.json"
SIM_SCENARIO_JSON = "scenario-revolt_sim_node.json"


def hand_over_scenarios(params: dict, run_dir: Path) -> dict:
    """Validate once, here, the scenario each node would load and validate itself, write it
    into ``run_dir`` (:func:`~.scenario.scenario_to_json`) and give every node of ``params`` its
    file as the ``scenario_json`` parameter: a node process then reads it without importing the
    schema (pydantic, ~0.3 s of CPU in every process).  The scenarios are exactly the nodes'
    own: the controllers' is the file as named by ``scenario``; the simulator's has the run's
    ``target``, ``duration`` and sea-state overrides as it applies them.  Returns ``params``."""
    sim = params["revolt_sim_node"]["ros__parameters"]
    controllers = load_scenario(sim["scenario"], check_database=False)
    plant = load_scenario(sim["scenario"], target=sim.get("target") or None, duration=sim.get("duration") or None,
                          sea_state={k: sim.get(name) for k, name in SEA_STATE_PARAMETERS.items()},
                          check_database=False)
    run_dir = Path(run_dir)
    (run_dir / SCENARIO_JSON).write_text(scenario_to_json(controllers))
    (run_dir / SIM_SCENARIO_JSON).write_text(scenario_to_json(plant))
    for name, node in params.items():
        node["ros__parameters"]["scenario_json"] = str((run_dir / (SIM_SCENARIO_JSON if name == "revolt_sim_node"
                                                                   else SCENARIO_JSON)).resolve())
    return params


def _overrides(params: dict):
    from rclpy.parameter import Parameter
    return [Parameter(k, value=v) for k, v in params["ros__parameters"].items()]


def node_class(name: str) -> type:
    """The node class of ``name``, imported by its dotted path as a launch file names an
    executable: the runs layer does not import the node layer above it (DESIGN §8)."""
    module, _, cls = NODE_CLASSES[name].partition(":")
    return getattr(importlib.import_module(module), cls)


def make_nodes(params: dict, context=None, names=None) -> list:
    """Construct the run's nodes (every node ``params`` has, or those of ``names``) in this
    process (for ``--in-process`` and tests)."""
    names = [n for n in ALL_NODES if n in params] if names is None else names
    return [node_class(n)(context=context, parameter_overrides=_overrides(params[n])) for n in names]



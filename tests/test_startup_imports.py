"""A run's start-up pays only for what it uses: the launcher and the node processes do not
import the sweep's, the plots' or the hydrodynamic generator's libraries, and a node process
started by ``loading_run`` reads the launcher's validated scenario instead of importing the
schema (pydantic) to validate the file again.  Module lists, not timings: a future import
that brings the cost back fails here whatever the machine's speed."""
from __future__ import annotations

import subprocess
import sys

import pytest

from loading_runs.graph import NODES, SCENARIO_JSON, SIM_SCENARIO_JSON, hand_over_scenarios, node_parameters
from loading_runs.monitor import stop_all
from loading_runs.scenario import (ScenarioError, load_scenario, node_scenario, scenario_from_json, scenario_names,
                                   scenario_to_json)

#: Libraries of the sweep (dask, pandas, pyarrow), the plots (matplotlib) and the hydrodynamic
#: database's generator (capytaine): none is needed to run a scenario.
NOT_FOR_A_RUN = ("matplotlib", "dask", "distributed", "pandas", "pyarrow", "capytaine")
NODE_MODULES = ("revolt_sim_node.node", "crane_control_node.node", "winch_node.node", "fsm_node.node",
                "ballast_node.node")


def _imported(statement: str, names) -> list[str]:
    """Which of ``names`` a fresh interpreter has in ``sys.modules`` after ``statement``."""
    code = f"{statement}\nimport sys\nprint(' '.join(n for n in {tuple(names)!r} if n in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    return out.stdout.split()


@pytest.mark.slow      # a child process importing the launcher (~2-5 s)
def test_the_launcher_imports_no_sweep_plot_or_hydrodynamics_generator_library():
    assert _imported("import loading_runs.launcher", NOT_FOR_A_RUN) == []


@pytest.mark.slow      # a child process importing the four nodes (~3-8 s)
def test_a_node_process_imports_neither_the_schema_nor_any_library_a_run_does_not_use():
    statement = "; ".join(f"import {m}" for m in NODE_MODULES)
    assert _imported(statement, NOT_FOR_A_RUN + ("pydantic", "loading_runs.scenario_schema")) == []


@pytest.mark.slow      # a child process importing the launcher (~2-5 s)
def test_reading_the_launchers_validated_scenario_does_not_import_pydantic(tmp_path):
    path = tmp_path / "scenario.json"
    path.write_text(scenario_to_json(load_scenario("integrated_waves")))
    statement = (f"from loading_runs.scenario import node_scenario\n"
                 f"s = node_scenario('integrated_waves', {str(path)!r})\n"
                 f"assert s.sea_state is not None and s.hydrodynamics == 'cummins'")
    assert _imported(statement, ("pydantic",)) == []


@pytest.mark.parametrize("name", scenario_names())
def test_every_shipped_scenario_comes_back_equal_from_its_validated_json(name):
    s = load_scenario(name)
    back = scenario_from_json(scenario_to_json(s))
    assert back == s
    assert back.controller == s.controller          # not part of Scenario's equality
    assert scenario_to_json(back) == scenario_to_json(s)


def test_a_document_that_is_not_a_validated_scenario_is_refused_naming_its_format():
    with pytest.raises(ScenarioError, match="format"):
        scenario_from_json('{"name": "integrated"}', source="x.json")
    bad = scenario_to_json(load_scenario("integrated")).replace('"ContainerSpec"', '"os.system"')
    if bad != scenario_to_json(load_scenario("integrated")):     # a scenario with containers
        with pytest.raises(ScenarioError, match="unknown block type"):
            scenario_from_json(bad)


class _Args:
    realtime = False
    controller = None
    fsm_params = None
    hs = tp = heading = seed = None


def test_each_node_gets_the_scenario_it_would_have_validated_itself(tmp_path):
    scenario = load_scenario("integrated", target=[28.0, -1.0, 1.2], duration=12.0)
    params = hand_over_scenarios(node_parameters(_Args(), scenario), tmp_path)
    sim = params["revolt_sim_node"]["ros__parameters"]
    assert sim["scenario_json"] == str((tmp_path / SIM_SCENARIO_JSON).resolve())
    assert node_scenario("", sim["scenario_json"]) == load_scenario(
        sim["scenario"], target=sim["target"], duration=sim["duration"])
    for name in NODES[1:]:
        p = params[name]["ros__parameters"]
        assert p["scenario_json"] == str((tmp_path / SCENARIO_JSON).resolve())
        # a controller has the file as named, as when it loaded the scenario by name itself
        assert node_scenario("", p["scenario_json"]) == load_scenario(p["scenario"])


class _Child:
    def __init__(self, name, log):
        self.name, self.log = name, log

    def interrupt(self):
        self.log.append(("interrupt", self.name))

    def stop(self, timeout):
        self.log.append(("stop", self.name))


def test_every_child_is_asked_to_stop_before_the_first_is_waited_for():
    log = []
    stop_all([_Child(n, log) for n in NODES])
    assert log == [("interrupt", n) for n in NODES] + [("stop", n) for n in NODES]

"""The layers of DESIGN §8, as import-linter contracts in pyproject.toml, hold; no import cycles.

``lint-imports`` checks the contracts; these tests also show that a contract can fail (a
scratch copy of the packages with one wrong import), that every module of the project is
placed in a layer (a new module cannot escape the contract), and that no two modules
import each other, directly or through others.
"""
from __future__ import annotations

import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import grimp
import pytest

ROOT = Path(__file__).resolve().parents[1]
CONFIG = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]
PACKAGES = tuple(CONFIG["root_packages"])
LINT_IMPORTS = Path(sys.executable).with_name("lint-imports")


def _lint(cwd: Path) -> subprocess.CompletedProcess:
    env = {"PATH": str(Path(sys.executable).parent), "PYTHONPATH": str(cwd), "HOME": str(cwd)}
    return subprocess.run([str(LINT_IMPORTS), str(cwd / "pyproject.toml"), "--no-cache"],
                          cwd=cwd, env=env, capture_output=True, text=True, timeout=120)


def test_lint_imports_passes_with_the_layer_contracts():
    r = _lint(ROOT)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "broken" not in r.stdout.lower().split("contracts:")[-1] or "0 broken" in r.stdout


@pytest.mark.parametrize("module_file, imported", [
    ("revolt_model/kernel.py", "crane_control_node.tick"),      # plant -> controller
    ("crane_control_node/sway_control.py", "winch_node.tick"),           # controller -> another controller
    ("msgs_py/records.py", "rclpy"),                                     # messages -> rclpy
    ("control_common/pid.py", "nav_msgs.msg"),                           # shared controller logic -> message classes
    ("loading_runs/metrics.py", "fsm_node.node"),                # runs -> node
    ("msgs_py/codecs.py", "msgs_py.ros.messages"),                       # messages -> ROS plumbing
    ("revolt_sim_node/sim_tick.py", "rclpy"),                            # the simulator's tick -> rclpy
    ("fsm_node/fsm.py", "revolt_sim_node.sim_tick"),                     # a controller -> the simulator's tick
])
@pytest.mark.slow      # a lint-imports run on a scratch copy per case (~2-5 s each): checks the checker; the edit loop keeps the real code's check
def test_a_wrong_import_breaks_a_contract(tmp_path, module_file, imported):
    """The contracts can fail: a copy of the packages with one forbidden import added to
    an existing module is refused, naming the import."""
    for pkg in PACKAGES:
        shutil.copytree(ROOT / pkg, tmp_path / pkg, ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"))
    shutil.copy(ROOT / "pyproject.toml", tmp_path / "pyproject.toml")
    with open(tmp_path / module_file, "a") as f:
        f.write(f"\nimport {imported}  # deliberately wrong\n")
    r = _lint(tmp_path)
    assert r.returncode != 0, r.stdout
    assert "BROKEN" in r.stdout.upper() and imported.split(".")[0] in r.stdout, r.stdout


def _contract_modules() -> set[str]:
    names: set[str] = set()
    for c in CONFIG["contracts"]:
        for layer in c.get("layers", []):
            for sep in ("|", ":"):
                layer = layer.replace(sep, " ")
            names.update(layer.split())
    return names


def _project_graph():
    return grimp.build_graph(*PACKAGES, cache_dir=None)


def test_every_module_is_in_a_layer():
    placed = _contract_modules()
    graph = _project_graph()
    loose = sorted(m for m in graph.modules
                   if m.split(".")[0] in PACKAGES and not graph.find_children(m)     # a module, not a package
                   and not any(m == p or m.startswith(p + ".") for p in placed))
    assert not loose, f"modules in no layer of pyproject.toml's [tool.importlinter] contracts: {loose}"


def test_no_import_cycles_between_modules():
    """Tarjan's strongly connected components over the direct imports between modules."""
    graph = _project_graph()
    mods = sorted(m for m in graph.modules if m.split(".")[0] in PACKAGES)
    edges = {m: sorted(i for i in graph.find_modules_directly_imported_by(m) if i in graph.modules
                       and i.split(".")[0] in PACKAGES) for m in mods}
    index, low, stack, on, cycles, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                cycles.append(sorted(comp))

    sys.setrecursionlimit(10_000)
    for m in mods:
        if m not in index:
            visit(m)
    assert not cycles, f"import cycles: {cycles}"


def _layers() -> list[set[str]]:
    """The layers contract's entries, top layer first."""
    contract = next(c for c in CONFIG["contracts"] if c["type"] == "layers")
    out = []
    for layer in contract["layers"]:
        for sep in ("|", ":"):
            layer = layer.replace(sep, " ")
        out.append(set(layer.split()))
    return out


def test_the_pure_contract_lists_every_module_below_the_ros_plumbing():
    """Plant, messages, shared logic and controllers (the layers under ``msgs_py.ros : bags``)
    are exactly the modules the no-rclpy contract checks, so the two cannot drift apart."""
    layers = _layers()
    below = set().union(*layers[[i for i, entries in enumerate(layers) if "bags" in entries][0] + 1:])
    pure = next(c for c in CONFIG["contracts"] if c["name"].startswith("Plant, messages and controllers are pure"))
    assert set(pure["source_modules"]) == below


def _owning_entry(module: str, entries: set[str]) -> str | None:
    return next((e for e in entries if module == e or module.startswith(e + ".")), None)


def test_package_inits_import_only_their_lowest_layer():
    """A package that spans layers (its ``__init__`` is in none) may import, in its
    ``__init__``, only its own modules of the lowest layer it has modules in, or modules of
    the layers below that: importing the package must not load rclpy, a node or another
    controller for a user of its lowest layer."""
    layers = _layers()
    graph = _project_graph()
    checked = 0
    for pkg in sorted(m for m in graph.modules if m.split(".")[0] in PACKAGES and graph.find_children(m)):
        if any(_owning_entry(pkg, entries) for entries in layers):
            continue                       # the package is itself (inside) a layer entry
        levels = [i for i, entries in enumerate(layers)
                  if any(e == pkg or e.startswith(pkg + ".") for e in entries)]
        if not levels:
            continue
        lowest = {e for e in layers[max(levels)] if e.startswith(pkg + ".")}
        below = set().union(*layers[max(levels) + 1:])
        for imported in graph.find_modules_directly_imported_by(pkg):
            if imported.split(".")[0] not in PACKAGES:
                external = imported.split(".")[0]
                assert external not in {"rclpy"}, f"{pkg}/__init__ imports {imported}"
                continue
            assert _owning_entry(imported, lowest) or _owning_entry(imported, below), \
                f"{pkg}/__init__ imports {imported}: not its own lowest-layer module, nor below it"
        checked += 1
    assert checked >= 5      # revolt_sim_node, crane_control_node, winch_node, fsm_node, msgs_py


#: The only places that import by a name held in a string (they would hide an import from
#: the contracts): the launcher's node classes, named as a launch file names executables,
#: and the generated message classes of a type name (ROS plumbing; external packages).
DYNAMIC_IMPORTS_ALLOWED = {"loading_runs/graph.py", "msgs_py/ros/__init__.py"}


@pytest.mark.slow      # parses every module of the project (~5-13 s)
def test_no_dynamic_imports_hide_a_dependency():
    import ast
    found = []
    for pkg in PACKAGES:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            tree = ast.parse(path.read_text(), str(path))
            for node in ast.walk(tree):
                if isinstance(node, ast.Call):
                    f = node.func
                    name = f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", "")
                    if name in ("import_module", "__import__"):
                        found.append(str(path.relative_to(ROOT)))
    assert set(found) <= DYNAMIC_IMPORTS_ALLOWED, sorted(set(found) - DYNAMIC_IMPORTS_ALLOWED)


#: The top-level packages bottom-up (DESIGN §8).  A node package holds two layers (DESIGN §1):
#: its pure tick logic among the controllers and its thin rclpy adapter (``node``) among the
#: nodes, so its ``node`` module counts as a unit of its own; ``bench`` and the entry scripts
#: that are no run stand with the nodes.
PACKAGE_LAYERS = (
    {"revolt_model"},
    {"msgs_py"},
    {"control_common"},
    {"crane_control_node", "winch_node", "fsm_node", "ballast_node", "revolt_sim_node"},
    {"bags"},
    {"loading_runs"},
    {"crane_control_node.node", "winch_node.node", "fsm_node.node", "ballast_node.node",
     "revolt_sim_node.node", "revolt_sim_node.demo", "bench"},
)


def _unit(module: str) -> str:
    top = module.split(".")[0]
    for node in PACKAGE_LAYERS[-1]:
        if module == node or module.startswith(node + "."):
            return node
    return top


def test_the_top_level_packages_import_only_downwards():
    """Every import between top-level packages, function-level ones included, points down
    DESIGN §8's layers (plant → messages → controllers → runs → nodes): the packages' import
    graph is a DAG and the folder tree shows the layers."""
    level = {u: i for i, units in enumerate(PACKAGE_LAYERS) for u in units}
    graph = _project_graph()
    assert {m.split(".")[0] for m in graph.modules if m.split(".")[0] in PACKAGES} <= set(level)
    upward = []
    for m in sorted(graph.modules):
        if m.split(".")[0] not in PACKAGES:
            continue
        for imported in graph.find_modules_directly_imported_by(m):
            if imported.split(".")[0] not in PACKAGES:
                continue
            a, b = _unit(m), _unit(imported)
            if a != b and level[b] >= level[a]:
                upward.append(f"{m} -> {imported}")
    assert not upward, f"imports that do not point down the package layers: {upward}"

"""The thesis' case studies (§8.2–8.5) reproduced, every metric from a bag.

Every run of ``reproduction.yaml`` is recorded once (headless closed loop writing the node
graph's topics, ~2 s per run) and each report row's metric must stay inside its stated
regression band, so a change that breaks the reproduction fails here.  One scenario also
goes through the real node graph (``loading_run --in-process``) to show that its bag gives
the same metrics as the headless bag.
"""
import math

import numpy as np
import pytest

from loading_runs import reproduce as R
from loading_runs.metrics import bag_metrics

RUNS, ROWS = R.load_reproduction()

#: the session's ``reproduction`` (tests/conftest.py) also gives tests/test_engines.py its headless
#: bags: one xdist group, so the worker that makes them runs both files
pytestmark = pytest.mark.xdist_group("reproduction")


@pytest.mark.slow
def test_every_run_completes(reproduction):
    _, metrics, results, code = reproduction
    assert code == 0, {k: r["code"] for k, r in results.items()}
    assert set(metrics) == set(RUNS)


@pytest.mark.slow
@pytest.mark.parametrize("row", ROWS, ids=[r.id for r in ROWS])
def test_metric_inside_its_band(reproduction, row):
    _, metrics, _, _ = reproduction
    v = R.row_value(row, metrics)
    assert R.in_band(v, row.band), f"{row.metric}: {v!r} {row.unit} outside {row.band} ({row.band_why})"


def test_every_thesis_case_study_is_in_the_table():
    """The table's coverage: each case study has at least one row, each scenario at least one run."""
    scenarios = {s.scenario for s in RUNS.values()}
    assert scenarios == {"p2p", "sway_x", "sway_y", "wire_lowering", "integrated"}
    keys = {r.key for r in ROWS}
    for k in ("p2p_joint_error_tf", "p2p_tip_offset_z_tf", "sway_decay_ratio", "z_settling_time",
              "spreader_heave_amplitude", "heave_removed", "wire_error_max", "t_sway_compensation",
              "sway_phase_duration", "touchdown_time", "landing_overshoot", "roll_before_touchdown",
              "draught_before_touchdown"):
        assert k in keys, k
    assert any(r.target is not None for r in ROWS)


@pytest.mark.slow
def test_bands_separate_with_and_without_compensation(reproduction):
    """The bands are not so wide that a run without compensation would pass for one with it."""
    rows = {r.id: r for r in ROWS}
    _, metrics, _, _ = reproduction
    for axis in ("x", "y"):
        assert not R.in_band(metrics[f"sway_{axis}-thesis-nocomp"]["sway_decay_ratio"], rows[f"sway_{axis}_comp_decay"].band)
        assert not R.in_band(metrics[f"sway_{axis}-thesis"]["sway_decay_ratio"], rows[f"sway_{axis}_nocomp_decay"].band)
    assert not R.in_band(metrics["wire_lowering-noheave"]["spreader_heave_amplitude"], rows["spreader_heave_comp"].band)
    # the improved mode's heave compensation taken apart: none, either side alone and both are told apart
    heave = {k: metrics[f"wire_lowering-improved{s}"]["spreader_heave_amplitude"]
             for k, s in (("none", "-noheave"), ("crane", "-crane"), ("winch", "-winch"), ("both", ""))}
    for run, row in (("none", "crane"), ("none", "winch"), ("crane", "both"), ("winch", "both"), ("both", "crane")):
        assert not R.in_band(heave[run], rows[f"spreader_heave_improved_{row}"].band), (run, row)
    assert not R.in_band(metrics["integrated-thesis"]["landing_error_xy"], rows["integrated_landing_error_improved"].band)


@pytest.mark.slow
def test_report_has_every_row_and_the_why(reproduction):
    out, metrics, results, _ = reproduction
    text = R.report(RUNS, ROWS, metrics, results, "headless")
    for r in ROWS:
        assert R._cell(r.metric) in text
    assert "| metric | run | thesis | this project |" in text
    assert "## Targets beyond the thesis" in text
    # the scenario files' documented choices appear
    assert "impulse 5000 N for 0.2 s" in text and "3.15e8 N" in text


@pytest.mark.slow
@pytest.mark.parametrize("run_id", ["sway_y-thesis", "wire_lowering-heave", "wire_lowering-improved-noheave"])
@pytest.mark.lockstep
def test_graph_bag_and_headless_bag_give_the_same_metrics(reproduction, tmp_path, run_id):
    """The real recorded path (node graph + recorder) and the headless bag agree — also for
    a thesis-mode winch run, which checks that every node gets the run's controller mode,
    and for --no-heave-comp in improved mode, which both controller nodes must obey (either
    one ignoring it leaves millimetres of heave instead of 0.5 m).  The headless side is the
    session's :func:`reproduction` bag of the same run (the graph is in-process lockstep, so
    make test runs it in this file, on the worker that made those bags)."""
    _, metrics, _, _ = reproduction
    spec = RUNS[run_id]
    bag = tmp_path / "graph.mcap"
    assert R.run_graph(spec, bag, tmp_path / "graph.log") == 0, (tmp_path / "graph.log").read_text()
    graph = bag_metrics(bag)
    headless = metrics[run_id]
    assert set(graph) == set(headless)
    for k, v in headless.items():
        # lockstep: the graph integrates exactly the same ticks, so agreement is to round-off
        assert graph[k] == pytest.approx(v, rel=1e-9, abs=1e-12, nan_ok=True), k


@pytest.mark.slow
@pytest.mark.parametrize("quiet", [False, True], ids=["a line per run", "--quiet"])
def test_loading_reproduce_writes_bags_figures_and_report(tmp_path, capsys, quiet):
    rc = R.main(["--out", str(tmp_path), "--engine", "headless", "--only", "sway_x-thesis-nocomp"]
                + (["--quiet"] if quiet else []))
    assert rc == 0
    assert (tmp_path / "bags" / "sway_x-thesis-nocomp.mcap").stat().st_size > 0
    assert (tmp_path / "figures" / "sway_x-thesis-nocomp" / "tip_vs_spreader.png").exists()
    text = (tmp_path / "REPORT.md").read_text()
    assert "sway x, no compensation" in text and "sway_y" not in text.split("## Scenarios")[0]
    captured = capsys.readouterr()
    assert ("[1/1] sway_x-thesis-nocomp" in captured.out) != quiet
    assert f"wrote {tmp_path / 'REPORT.md'}" in captured.out
    assert "loading_reproduce" not in captured.err          # no bar: stderr is no terminal here


@pytest.mark.parametrize("argv, fragment", [
    (["--only", "nope"], "unknown run(s) nope"),
    (["--only", ","], "--only needs at least one run id"),
])
def test_loading_reproduce_bad_arguments(tmp_path, capsys, argv, fragment):
    assert R.main(["--out", str(tmp_path / "o"), *argv]) == 2
    assert fragment in capsys.readouterr().err


def test_loading_reproduce_bad_engine_and_out(tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        R.main(["--engine", "fast"])
    assert e.value.code == 2
    f = tmp_path / "file"
    f.write_text("x")
    assert R.main(["--out", str(f)]) == 2
    assert "exists and is not a directory" in capsys.readouterr().err


def test_bad_reproduction_file(tmp_path):
    f = tmp_path / "r.yaml"
    f.write_text("runs: {a: {scenario: p2p, controller: thesis}}\nrows:\n"
                 "  - {id: x, metric: m, run: b, key: k, thesis: t, band: [0, 1], band_why: w}\n")
    with pytest.raises(R.ReproductionError, match="unknown run 'b'"):
        R.load_reproduction(f)
    f.write_text("runs: {a: {scenario: p2p, controller: thesis}}\nrows:\n"
                 "  - {id: x, metric: m, run: a, key: k, thesis: t, band: [1, 0], band_why: w}\n")
    with pytest.raises(R.ReproductionError, match="lo <= hi"):
        R.load_reproduction(f)


def test_in_band_never_settles():
    assert R.in_band(math.nan, (math.inf, math.inf))
    assert not R.in_band(math.nan, (0.0, 1.0))
    assert not R.in_band(3.0, (math.inf, math.inf))
    assert R.in_band(0.5, (0.0, 1.0))
    np.testing.assert_equal(R.row_value(ROWS[0], {}), math.nan)

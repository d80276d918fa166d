"""``loading_sweep``: a grid of headless runs on Dask, one Parquet row per run.

The sweeps run a short calm-water scenario written here (the crane starts at its tip
setpoint above the container, wire control lowers and lands at t ≈ 10.3 s): duration 6 s
ends before the touchdown, 14 s lands, in both controller modes, 2 seeds each.  The
reference table comes from a LocalCluster with 2 workers; every other engine (1 worker, a
killed worker, a scheduler of our own, a rerun, an interrupted run resumed) must give the
same table, every column but the wall time.
"""
from __future__ import annotations

import io
import math
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from loading_runs import sweep
from loading_runs.metrics import UNITS
from loading_runs.sweep import ALIASES, SweepError, SweepSpec, run_sweep

SHORT = """\
name: short_landing
description: test scenario of the sweep tests, wire control from the tip setpoint to the landing
duration: 14.0
initial:
  joints: at_tip_setpoint
  wire_length: 5.0
target: [0.0, 20.0, 7.69]
fsm_start: WIRE_CONTROL
"""
BAD_PARAMS = 'ship:\n  mass: {value: -2.4e6, unit: kg, source: "a deliberately bad value (test_sweep)"}\n'
AXES = (("controller.mode", ("thesis", "improved")), ("duration", (6, 14)))
SEEDS = 2


@pytest.fixture(scope="module")
def scenario_file(tmp_path_factory) -> Path:
    p = tmp_path_factory.mktemp("scenario") / "short_landing.yaml"
    p.write_text(SHORT)
    return p


def _spec(scenario_file, axes=AXES, seeds=SEEDS) -> SweepSpec:
    return SweepSpec(str(scenario_file), axes, seeds, 0)


def _cli_args(scenario_file, out) -> list[str]:
    return ["run", "--scenario", str(scenario_file), "--set", "controller.mode=thesis,improved",
            "--set", "duration=6,14", "--seeds", str(SEEDS), "--out", str(out), "--quiet"]


def _rows(table) -> list[dict]:
    """Every column but the wall and CPU times; nan as text so that equal rows compare equal."""
    out = []
    for r in table.drop_columns(["wall_time", "cpu_time"]).to_pylist():
        out.append({k: ("nan" if isinstance(v, float) and math.isnan(v) else v) for k, v in r.items()})
    return out


@pytest.fixture(scope="module")
def reference(scenario_file, tmp_path_factory):
    """The 2 × 2 × 2-seed sweep on a LocalCluster with 2 workers: (out dir, table)."""
    out = tmp_path_factory.mktemp("sweep") / "ref"
    res = run_sweep(_spec(scenario_file), out, workers=2, progress=False)
    assert res.ran == 8 and not res.interrupted
    return out, res.table


# ------------------------------------------------------------------ the grid, seeds and the table
@pytest.mark.slow
def test_the_reference_table_has_one_row_per_run_with_keys_seeds_metrics_outcome(reference):
    out, table = reference
    rows = table.to_pylist()
    assert [r["case"] for r in rows] == list(range(8))
    assert [(r["controller.mode"], r["duration"], r["seed_index"]) for r in rows] == [
        (m, float(d), s) for m in ("thesis", "improved") for d in (6, 14) for s in range(SEEDS)]
    # seeds from SeedSequence(root).spawn by case index, never from the worker
    want = [int(c.generate_state(1, dtype=np.uint32)[0]) for c in np.random.SeedSequence(0).spawn(8)]
    assert [r["seed"] for r in rows] == want and len(set(want)) == 8
    # every metric of metrics.py is a column (with its unit), nan where a run has none
    for k, unit in UNITS.items():
        assert table.schema.field(k).metadata == {b"unit": unit.encode()}
    for r in rows:
        if r["duration"] == 6:     # the touchdown is at ~10.3 s
            assert r["outcome"] == "no_touchdown" and not r["success"] and math.isnan(r["touchdown_time"])
            assert r["reason"] == "scenario duration reached in WIRE_CONTROL"
        else:
            assert r["outcome"] == "landed" and r["success"] and r["final_state"] == "STANDBY", r
            assert 9.0 < r["touchdown_time"] < 12.0, r["touchdown_time"]
            assert r["landing_error_xy"] < 0.5 and math.isfinite(r["wire_length_final"])
        assert r["wall_time"] > 0.0 and r["cpu_time"] > 0.0
    meta = pq.read_schema(out / sweep.RESULTS).metadata[sweep.METADATA_KEY]
    import json
    meta = json.loads(meta)
    assert meta["project_version"] and meta["packages"]["dask"] and meta["packages"]["pyarrow"]
    assert meta["sweep"]["axes"] == [["controller.mode", ["thesis", "improved"]], ["duration", [6, 14]]]
    assert len(list((out / sweep.PARTS).glob("case-*.parquet"))) == 8


@pytest.mark.slow
def test_one_worker_gives_the_same_table_and_a_rerun_skips_every_case(reference, scenario_file, tmp_path):
    _, ref = reference
    res = run_sweep(_spec(scenario_file), tmp_path / "one", workers=1, progress=False)
    assert _rows(res.table) == _rows(ref)
    t0 = time.monotonic()
    again = run_sweep(_spec(scenario_file), tmp_path / "one", workers=1, progress=False)
    assert (again.ran, again.skipped) == (0, 8)
    assert _rows(again.table) == _rows(ref)
    assert time.monotonic() - t0 < 15.0      # no cluster, no run


@pytest.mark.slow
def test_a_case_that_raises_is_recorded_with_its_message_and_the_others_finish(scenario_file, tmp_path, capsys):
    """Case 1's run raises after its first tick (the sweep's test hook); the other three
    finish, the sweep completes, and the main's exit code says there are errors."""
    res = run_sweep(_spec(scenario_file, axes=(("duration", (6, 14)),)), tmp_path / "err", workers=2,
                    progress=False, inject_errors={1: "injected failure\nits last line: the run broke down"})
    rows = res.table.to_pylist()
    assert [r["outcome"] for r in rows] == ["no_touchdown", "error", "landed", "landed"]
    assert rows[1]["reason"] == "its last line: the run broke down"     # the traceback's last line
    assert not rows[1]["success"] and math.isnan(rows[1]["touchdown_time"]) and rows[1]["wall_time"] > 0
    assert "1 error(s)" in capsys.readouterr().err
    # the error is a finished case: a rerun skips it; --retry-errors runs it again (no hook: it lands)
    assert run_sweep(_spec(scenario_file, axes=(("duration", (6, 14)),)), tmp_path / "err", progress=False).ran == 0
    again = run_sweep(_spec(scenario_file, axes=(("duration", (6, 14)),)), tmp_path / "err", workers=1,
                      progress=False, retry_errors=True)
    assert again.ran == 1 and again.table.column("outcome").to_pylist() == ["no_touchdown", "no_touchdown",
                                                                              "landed", "landed"]


@pytest.mark.slow
def test_a_diverging_run_is_recorded_as_diverged_with_its_message(tmp_path):
    """wire_lowering with a 1e14 N heave force: the integration blows up at once."""
    spec = SweepSpec("wire_lowering", (("excitation.0.amplitude", (3.15e8, 1e14)), ("duration", (2,))), 1, 0)
    rows = run_sweep(spec, tmp_path / "div", workers=1, progress=False, bags=True).table.to_pylist()
    assert [r["outcome"] for r in rows] == ["completed", "diverged"]
    assert rows[1]["reason"] == "state became non-finite at t = 0.040 s"
    assert rows[0]["success"] and not rows[1]["success"]
    # --bags keeps each run's MCAP; the row's metrics are the bag's
    from loading_runs.metrics import bag_metrics
    bags = sorted((tmp_path / "div" / "bags").glob("case-*.mcap"))
    assert [b.stem for b in bags] == [f"case-{i:05d}-{r['case_id']}" for i, r in enumerate(rows)]
    m = bag_metrics(bags[0])
    assert m and all(rows[0][k] == v or (math.isnan(v) and math.isnan(rows[0][k])) for k, v in m.items()), m


@pytest.mark.slow
def test_a_sweep_file_with_whole_list_values_gives_hold_with_its_reason_and_diverged(tmp_path, capsys):
    """Axes over whole YAML values from a --sweep file: a target out of the crane's reach sends
    the FSM to HOLD (the reason in the row); a huge heave force makes the integration diverge."""
    f = tmp_path / "s.yaml"
    f.write_text(f"""scenario: integrated
out: {tmp_path / 'out'}
workers: 2
set:
  duration: [1]
  target: [[0.0, 20.0, 7.69], [0.0, 80.0, 7.69]]
  excitation: [[], [{{kind: sinusoid, body: ship, axis: z, amplitude: 1.0e+14, period: 10.0}}]]
""")
    assert sweep.main(["run", "--sweep", str(f), "--quiet"]) == 0
    rows = pq.read_table(tmp_path / "out" / sweep.RESULTS).to_pylist()
    assert [(r["target"], r["outcome"]) for r in rows] == [
        ("[0.0,20.0,7.69]", "no_touchdown"), ("[0.0,20.0,7.69]", "diverged"),
        ("[0.0,80.0,7.69]", "hold"), ("[0.0,80.0,7.69]", "diverged")]
    assert rows[2]["reason"].startswith("hold: target unreachable: ") and "beyond the crane's reach" in rows[2]["reason"]
    assert rows[2]["final_state"] == "HOLD" and not rows[2]["success"]


def test_a_bad_plant_parameter_file_is_refused_before_any_run(scenario_file, tmp_path, capsys):
    bad = tmp_path / "bad_params.yaml"
    bad.write_text(BAD_PARAMS)
    out = tmp_path / "never"
    rc = sweep.main(["run", "--scenario", "integrated", "--set", f"params=null,{bad}", "--out", str(out), "--quiet"])
    assert rc == 2
    assert f"'ship.mass' must not be negative, got -2400000.0" in capsys.readouterr().err
    assert not out.exists()


# ------------------------------------------------------------------ engines
def _worker_pids(pid: int) -> list[int]:
    import psutil
    out = []
    for p in psutil.Process(pid).children(recursive=True):
        try:
            cmd = " ".join(p.cmdline())
        except psutil.Error:
            continue
        if "spawn_main" in cmd and "resource_tracker" not in cmd:
            out.append(p.pid)
    return out


def _wait_for_parts(out: Path, n: int, proc, timeout: float = 120.0) -> None:
    t0 = time.monotonic()
    while len(list((out / sweep.PARTS).glob("case-*.parquet"))) < n:
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() - t0 < timeout, "no finished case in time"
        time.sleep(0.1)


@pytest.mark.slow
def test_a_killed_worker_has_its_case_rerun_and_the_table_is_the_same(reference, scenario_file, tmp_path):
    _, ref = reference
    out = tmp_path / "killed"
    proc = subprocess.Popen([sys.executable, "-m", "loading_runs.sweep", *_cli_args(scenario_file, out),
                             "--workers", "2"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _wait_for_parts(out, 1, proc)
        workers = _worker_pids(proc.pid)
        assert len(workers) == 2, workers
        os.kill(workers[0], signal.SIGKILL)      # mid-sweep: 7 cases left for 2 workers, both busy
        _, err = proc.communicate(timeout=240)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err
    assert len(list((out / sweep.PARTS).glob("case-*.parquet"))) == 8
    assert _rows(pq.read_table(out / sweep.RESULTS)) == _rows(ref)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.slow
def test_an_external_scheduler_gives_the_same_table(reference, scenario_file, tmp_path):
    _, ref = reference
    dask = str(Path(sys.executable).with_name("dask"))
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)]
    try:
        procs.append(subprocess.Popen([dask, "worker", address, "--nthreads", "1", "--nworkers", "1",
                                       "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                      cwd=tmp_path, start_new_session=True))
        from distributed import Client
        with Client(address, timeout=30) as c:
            c.wait_for_workers(1, timeout=60)
        res = run_sweep(_spec(scenario_file), tmp_path / "ext", scheduler=address, progress=False)
    finally:
        for p in reversed(procs):
            os.killpg(p.pid, signal.SIGTERM)
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
    assert res.ran == 8
    assert _rows(res.table) == _rows(ref)


@pytest.mark.slow
def test_ctrl_c_keeps_the_finished_cases_and_the_same_command_resumes(scenario_file, tmp_path):
    """Ctrl-C after the first finished case keeps the finished ones and exits 130; the same
    command runs the rest (tests/conftest.py gives the suite SIGINT's default handling even when
    it was started from a background job)."""
    out = tmp_path / "interrupted"
    cmd = [sys.executable, "-m", "loading_runs.sweep", "run", "--scenario", str(scenario_file),
           "--set", "controller.mode=thesis,improved", "--set", "duration=6", "--seeds", "2", "--out", str(out),
           "--workers", "1", "--quiet"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _wait_for_parts(out, 1, proc)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    assert "run the same command again to continue" in err
    kept = _rows(pq.read_table(out / sweep.RESULTS))
    assert 1 <= len(kept) < 4
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=240)
    assert r.returncode == 0, r.stderr
    assert f"{4 - len(kept)} of 4 cases to run ({len(kept)} finished)" in r.stderr
    rows = _rows(pq.read_table(out / sweep.RESULTS))
    assert [row["case"] for row in rows] == [0, 1, 2, 3]
    assert all(k in rows for k in kept)     # the finished rows are kept as they were
    assert {row["outcome"] for row in rows} == {"no_touchdown"}


# ------------------------------------------------------------------ the report
@pytest.mark.slow
def test_report_writes_the_heatmap_the_operability_table_and_the_distributions(reference, tmp_path, capsys):
    import shutil
    src, _ = reference
    out = tmp_path / "rep"
    shutil.copytree(src, out)
    assert sweep.main(["report", str(out)]) == 0
    text = (out / "REPORT.md").read_text()
    heat = out / "figures" / "success_duration_controller.mode.png"
    for png in (heat, out / "figures" / "distributions.png"):
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 5000
    assert "![success_duration_controller.mode](figures/success_duration_controller.mode.png)" in text
    # success per cell: the 6 s runs end before the touchdown, the 14 s runs land (2 seeds each)
    assert "| thesis | 0 % (2) | 100 % (2) |" in text and "| improved | 0 % (2) | 100 % (2) |" in text
    # operability table over the first numeric axis, per controller mode
    assert "| controller.mode | largest duration with ≥ 95 % | operable up to duration |" in text
    assert "| thesis | 14 | < 6 | 0 % | 100 % |" in text
    assert "| landed | 4 |" in text and "| no_touchdown | 4 |" in text
    assert "No run has a heave compensation ratio" in text


def _succeeds(hs, tp, heading, seed_index) -> bool:
    """The made-up operability of the sea-state report test: heading 180 always works;
    heading 90, Tp 5: up to Hs 1.0, 3 seeds of 4 at 1.5; Tp 7: 3 of 4 at Hs 0.5, 1.0 and 1.5."""
    if heading == 180:
        return True
    if tp == 5:
        return hs <= 1.0 or (hs == 1.5 and seed_index < 3)
    return (hs == 0.5 and seed_index < 3) or hs in (1.0, 1.5)


@pytest.mark.slow      # a report's figures drawn (~6-17 s)
def test_report_on_sea_state_axes_draws_hs_tp_per_heading_and_the_operability_limit(tmp_path):
    """A results table on the sea-state axes written with the sweep's own schema (the runs
    cannot have a sea state yet; the outcomes are made up, :func:`_succeeds`)."""
    import pyarrow as pa
    spec = SweepSpec("integrated", (("sea_state.hs", (0.5, 1.0, 1.5, 2.0)), ("sea_state.tp", (5, 7)),
                                    ("sea_state.heading", (90, 180))), 4, 0)
    cases = sweep.make_cases(spec, {})
    assert [k for k, _ in cases[0].seed_keys] == ["sea_state.seed"]      # the sea state's seed comes from the case
    kinds = {k: sweep.column_kind(v) for k, v in spec.axes}
    sch = sweep.schema(spec, cases, kinds)
    rows = []
    for c in cases:
        v = dict(c.values)
        ok = _succeeds(v["sea_state.hs"], v["sea_state.tp"], v["sea_state.heading"], c.seed_index)
        row = sweep.base_row(c, kinds) | {k: math.nan for k in UNITS} | {k: math.nan for k in sweep.SUMMARY_COLUMNS}
        row.update(final_state="STANDBY" if ok else "HOLD", outcome="landed" if ok else "hold",
                   reason="" if ok else "hold: sway limit", success=ok, wall_time=1.0, cpu_time=1.0,
                   peak_roll_deg=5.0 * v["sea_state.hs"], heave_attenuation=0.9 - 0.1 * v["sea_state.hs"])
        if ok:
            row.update(touchdown_time=38.0 + v["sea_state.hs"], landing_error_xy=0.01 * v["sea_state.hs"])
        rows.append(row)
    (tmp_path / "w").mkdir()
    sweep._write_atomic(pa.Table.from_pylist(rows, schema=sch), tmp_path / "w" / sweep.RESULTS,
                        {"project_version": "test", "packages": {}, "sweep": spec.to_dict()})
    text = (sweep_report_write(tmp_path / "w")).read_text()
    for h in ("90", "180"):
        png = tmp_path / "w" / "figures" / f"success_hs_tp_heading_{h}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert f"![success_hs_tp_heading_{h}](figures/success_hs_tp_heading_{h}.png)" in text
    assert "| sea_state.hs \\ sea_state.tp | 5 | 7 |" in text
    assert "| 1.5 | 75 % (4) | 100 % (4) |" in text        # heading 90
    assert ("| sea_state.heading | sea_state.tp | largest sea_state.hs with ≥ 95 % | operable up to sea_state.hs "
            "| sea_state.hs = 0.5 | sea_state.hs = 1 | sea_state.hs = 1.5 | sea_state.hs = 2 |") in text
    assert "| 90 | 5 | 1 | 1 | 100 % | 100 % | 75 % | 0 % |" in text
    assert "| 90 | 7 | 1.5 | < 0.5 | 75 % | 100 % | 100 % | 0 % |" in text
    assert "| 180 | 5 | 2 | ≥ 2 | 100 % | 100 % | 100 % | 100 % |" in text
    assert "| hold | 10 |" in text and "| landed | 54 |" in text and "hold (10×): hold: sway limit" in text
    assert (tmp_path / "w" / "figures" / "compensation.png").exists() and "Heave attenuation" in text


def sweep_report_write(out):
    from loading_runs.sweep_report import write_report
    return write_report(out)


def test_report_of_a_directory_without_a_sweep_is_one_clear_error(tmp_path, capsys):
    assert sweep.main(["report", str(tmp_path)]) == 2
    assert "results.parquet not found" in capsys.readouterr().err


# ------------------------------------------------------------------ input
def _args(argv):
    return sweep.build_parser().parse_args(argv)


def test_hs_tp_heading_are_aliases_of_the_sea_state_keys(scenario_file):
    assert ALIASES == {"hs": "sea_state.hs", "tp": "sea_state.tp", "heading": "sea_state.heading"}
    spec, _ = sweep.spec_from_args(_args(["run", "--scenario", "integrated", "--hs", "0.5", "1.0", "--tp", "5", "7",
                                          "--heading", "90", "--seeds", "4", "--out", "x"]))
    assert spec.axes == (("sea_state.hs", (0.5, 1.0)), ("sea_state.tp", (5, 7)), ("sea_state.heading", (90,)))
    assert spec.n_cases == 16
    same, _ = sweep.spec_from_args(_args(["run", "--scenario", "integrated", "--set", "sea_state.hs=0.5,1.0",
                                          "--set", "sea_state.tp=5,7", "--set", "sea_state.heading=90",
                                          "--seeds", "4", "--out", "x"]))
    assert same == spec
    # an alias names itself in the error: a value that is no number, and an Hs for a calm
    # scenario (its sea_state block would have no spectrum)
    with pytest.raises(SweepError, match=r"^--hs=\"abc\": .*hs.*number"):
        sweep.validate(sweep.spec_from_args(_args(["run", "--scenario", "integrated_waves", "--hs", "abc",
                                                   "--out", "x"]))[0])
    with pytest.raises(SweepError, match=r"^--hs=0.5: .*integrated.yaml: sea_state.spectrum: is missing"):
        sweep.validate(sweep.spec_from_args(_args(["run", "--scenario", "integrated", "--hs", "0.5",
                                                   "--out", "x"]))[0])


def test_a_sweep_file_holds_the_same_content_as_the_command_line(tmp_path, scenario_file):
    f = tmp_path / "s.yaml"
    f.write_text(f"scenario: {scenario_file}\nseeds: 2\nout: {tmp_path / 'o'}\n"
                 "set:\n  controller.mode: [thesis, improved]\n  duration: [6, 14]\n")
    from_file, opts = sweep.spec_from_args(_args(["run", "--sweep", str(f)]))
    from_cli, _ = sweep.spec_from_args(_args(_cli_args(scenario_file, tmp_path / "o")))
    assert from_file == from_cli == _spec(scenario_file)
    assert opts["out"] == tmp_path / "o"
    f.write_text("scenario: integrated\nout: o\nbogus: 1\n")
    with pytest.raises(SweepError, match="unknown key.*bogus"):
        sweep.spec_from_args(_args(["run", "--sweep", str(f)]))


def test_set_values_are_yaml_and_commas_inside_brackets_do_not_split():
    assert sweep.parse_set("target=[0,20,7.69],[0, 18, 7.69]") == ("target", [[0, 20, 7.69], [0, 18, 7.69]])
    assert sweep.parse_set("controller.mode=thesis,improved") == ("controller.mode", ["thesis", "improved"])
    assert sweep.parse_set("duration=20,30.5") == ("duration", [20, 30.5])


@pytest.mark.parametrize("argv, message", [
    (["--set", "wind_speed=0,8"], r"--set wind_speed=0: .*unknown key 'wind_speed'"),
    (["--set", "controller.gain=1,2"], r"--set controller.gain=1: .*unknown key 'controller.gain' "
                                       r"\(known in controller: mode, p2p_table, transport_path\)"),
    (["--set", "initial.speed=1"], r"unknown key 'initial.speed'"),
    (["--set", "target.5=1"], r"unknown key 'target.5': target has 3 entries, no '5'"),
    (["--set", "excitation.0.amplitude=1"], r"unknown key 'excitation.0.amplitude': the scenario has no excitation"),
    (["--set", "duration.max=1"], r"unknown key 'duration.max': duration is not a mapping"),
    (["--set", "duration="], r"--set duration=: empty axis"),
    (["--hs"], r"--hs: empty axis"),
    (["--set", "duration=20,,30"], r"--set duration: empty value"),
    (["--set", "duration=20,abc"], r"--set duration=\"abc\": .*: duration: must be a number, got 'abc'"),
    (["--set", "initial.wire_length=five"], r"initial.wire_length: must be a number, got 'five'"),
    (["--set", "controller.mode=thesis,fast"], r"controller.mode: must be one of thesis, improved, got 'fast'"),
    (["--set", "duration=20", "--set", "duration=30"], r"--set duration: the axis is given twice"),
    (["--set", "duration"], r"expected KEY=V1,V2"),
    (["--seeds", "0"], r"--seeds must be an integer >= 1, got 0"),
    (["--scenario", "nowhere"], r"--scenario: unknown scenario 'nowhere'"),
    (["--workers", "0"], r"--workers must be an integer >= 1, got 0"),
    (["--workers", "2", "--scheduler", "tcp://127.0.0.1:8786"], r"--workers sizes the LocalCluster"),
])
def test_bad_input_is_one_clear_error_before_any_run(argv, message, tmp_path, capsys, scenario_file):
    out = tmp_path / "never"
    base = ["run", "--scenario", str(scenario_file), "--out", str(out), "--quiet"]
    rc = sweep.main(base + argv)
    err = capsys.readouterr().err
    assert rc == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("loading_sweep: "), err
    import re
    assert re.search(message, lines[0]), lines[0]
    assert not out.exists()      # nothing was set up, nothing ran


@pytest.mark.slow          # ~2-3 s: make test-fast stays under 90 s
def test_an_unreachable_scheduler_is_one_clear_error_naming_it(tmp_path, capsys, scenario_file):
    address = f"tcp://127.0.0.1:{_free_port()}"      # nobody listens there
    out = tmp_path / "never"
    t0 = time.monotonic()
    rc = sweep.main(["run", "--scenario", str(scenario_file), "--set", "duration=6", "--out", str(out),
                     "--scheduler", address, "--connect-timeout", "2", "--quiet"])
    err = capsys.readouterr().err
    assert rc == 2, err
    assert f"--scheduler: cannot reach the Dask scheduler at {address} within 2 s" in err
    assert time.monotonic() - t0 < 20.0
    assert not list((out / sweep.PARTS).glob("*.parquet"))


@pytest.mark.slow
def test_another_sweep_into_the_same_directory_is_refused(reference, scenario_file, capsys):
    out, _ = reference
    rc = sweep.main(["run", "--scenario", str(scenario_file), "--set", "duration=6", "--out", str(out), "--quiet"])
    assert rc == 2
    assert "holds another sweep (differs in axes, seeds)" in capsys.readouterr().err


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_the_progress_bar_counts_the_cases_and_the_errors_on_a_terminal():
    stream = _Terminal()
    bar = sweep.CaseBar(10, 2, file=stream)          # 2 cases found finished
    for _ in range(4):
        bar.case_done()
    bar.case_done(error=True)
    bar.close()
    last = stream.getvalue().split("\r")[-1]
    assert last.startswith("loading_sweep:  70%") and "7/10" in last, last
    assert last.rstrip().endswith("1 error(s)]"), last
    assert bar.errors == 1


@pytest.mark.parametrize("stream, enabled", [(io.StringIO(), True), (_Terminal(), False)],
                         ids=["not a terminal", "--quiet"])
def test_the_progress_bar_is_silent_off_a_terminal_or_when_asked(stream, enabled):
    bar = sweep.CaseBar(10, 0, enabled=enabled, file=stream)
    for _ in range(10):
        bar.case_done(error=True)
    bar.close()
    assert stream.getvalue() == "" and bar.errors == 10


def test_the_project_version_falls_back_to_the_package_version(monkeypatch):
    from importlib.metadata import version
    assert sweep.project_version()                   # git describe in a checkout
    def no_git(*a, **k):
        raise OSError("no git here")
    monkeypatch.setattr(sweep.subprocess, "run", no_git)
    assert sweep.project_version() == version("revolt-loading")


SEA_SHORT = SHORT.replace("name: short_landing", "name: short_landing_waves") + (
    "sea_state: {spectrum: jonswap, hs: 1.0, tp: 7.0, heading: 90.0, seed: 1}\n")


@pytest.mark.slow
def test_a_sea_state_sweep_gives_the_same_table_on_one_and_two_workers(tmp_path):
    """A grid on the sea state: 2 Hs × 2 Tp × 1 heading × 2 seeds, each case's wave seed
    from the root seed and its index: the same table (every column but the times) on 2 workers
    and on 1, the seeds written into sea_state.seed, other seeds other motions."""
    f = tmp_path / "short_landing_waves.yaml"
    f.write_text(SEA_SHORT)
    spec = SweepSpec(str(f), (("sea_state.hs", (0.5, 1.5)), ("sea_state.tp", (6.0, 9.0)),
                              ("sea_state.heading", (90.0,))), 2, 0)
    two = run_sweep(spec, tmp_path / "two", workers=2, progress=False)
    one = run_sweep(spec, tmp_path / "one", workers=1, progress=False)
    assert two.ran == one.ran == 8
    assert _rows(two.table) == _rows(one.table)
    rows = two.table.to_pylist()
    assert len({r["seed"] for r in rows}) == 8                 # one seed per run, from the root
    peak_roll = [r["peak_roll_deg"] for r in rows]
    assert len(set(peak_roll)) == 8                            # every sea moves the ship otherwise

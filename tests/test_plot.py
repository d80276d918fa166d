"""bag_plot: every thesis figure is written, non-empty, from a bag (no ROS graph)."""

from __future__ import annotations

import numpy as np
import pytest

from bags import plot
from bags.series import load_run
from bags.synthetic import synthetic_run
from msgs_py import topics as tp
from msgs_py.ros import messages
from msgs_py.timing import seconds_to_ns

from helpers.bags import record

mpimg = pytest.importorskip("matplotlib.image")


def test_series_equal_what_was_published(synthetic_bag):
    run = load_run(synthetic_bag)
    tips = [s for s in synthetic_run(1.0) if s.spec is tp.CRANE_TIP]
    tip = run.get(tp.CRANE_TIP.name)
    np.testing.assert_array_equal(tip.v, [messages.point_to_numpy(s.msg).xyz for s in tips])
    # times: integer-ns stamps of k * 20 ms, exact in ns
    assert [seconds_to_ns(t) for t in tip.t] == [k * 20_000_000 for k in range(len(tips))]
    assert [s for _, s in run.fsm] == ["STANDBY", "CRANE_TRANSPORT"]
    assert len(run.p2p_goals) == 1 and run.p2p_goals[0].t_f == 10.0


@pytest.mark.slow
def test_every_figure_written_and_drawn(synthetic_bag, tmp_path, capsys):
    assert plot.main([str(synthetic_bag), "--out", str(tmp_path)]) == 0
    index = (tmp_path / "index.md").read_text()
    for spec in plot.FIGURES:
        png = tmp_path / f"{spec.name}.png"
        assert png.stat().st_size > 10_000, spec.name
        img = mpimg.imread(png)
        assert img[..., :3].std() > 0.05, f"{spec.name} looks blank"
        assert f"({spec.name}.png)" in index
    assert "without data" not in capsys.readouterr().out  # the synthetic run has every topic


@pytest.mark.slow
def test_bag_without_controller_topics_still_gives_every_figure(tmp_path):
    samples = [s for s in synthetic_run(0.2) if s.spec is tp.CLOCK_TOPIC]
    bag = record(tmp_path / "clock_only.mcap", samples=samples)
    written = plot.render(load_run(bag), tmp_path / "figs")
    assert [w.spec.name for w in written] == [f.name for f in plot.FIGURES]
    assert all(w.samples == 0 and w.path.stat().st_size > 5_000 for w in written)


def test_bad_bag_is_one_line_error(tmp_path, capsys):
    assert plot.main([str(tmp_path / "none.mcap")]) == 1
    err = capsys.readouterr().err.strip()
    assert "none.mcap" in err and "\n" not in err

"""Run every benchmark and print one table."""
import platform
import os

from . import graph, physics, startup, sweep


def machine() -> str:
    cpu = "unknown CPU"
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}"


def main():
    print(f"machine: {machine()}")
    ph = physics.main([])
    rows = [("headless physics real-time factor", f"{ph['real_time_factor']:.0f}x"),
            ("headless physics in a 200-component JONSWAP sea (cummins)",
             f"{ph['sea_real_time_factor']:.0f}x (target >= 250x)"),
            ("headless physics in that sea with NORSOK wind and a current",
             f"{ph['environment_real_time_factor']:.0f}x (target >= 200x)")]
    g = graph.main([])
    for mode in ("in-process", "multi-process"):
        r = g[f"{mode}, recorded"]
        rows.append((f"node graph {mode}, recorded: real-time factor", f"{r['rtf']:.1f}x"))
        rows.append((f"node graph {mode}, recorded: time per tick", f"{r['ms_per_tick']:.2f} ms"))
        rows.append((f"node graph {mode}: recorded messages per tick", f"{r['messages_per_tick']:.1f}"))
        rows.append((f"node graph {mode}: recording overhead", f"{g[f'{mode} recording overhead'] * 100:+.0f} %"))
        rows.append((f"node graph {mode}: peak RSS", f"{r['peak_rss_mib']:.0f} MiB"))
        target = graph.TARGETS[mode]
        rows.append((f"node graph {mode}, recorded: whole process / stepping",
                     f"{r['whole']:.2f} s / {r['wall']:.2f} s = {r['ratio']:.2f}x "
                     f"(target <= {target}x {'met' if r['ratio'] <= target else 'NOT met'})"))
        rows.append((f"node graph {mode}, recorded: phases",
                     ", ".join(f"{p} {v:.2f} s" for p, v in r["phases"].items())))
    st = startup.main(["--no-imports"])["medians"]
    for mode in ("in-process", "multi-process"):
        m = st[mode]
        rows.append((f"loading_run {mode}, recorded: start-up / stepping / end of the run",
                     f"{m['start-up']:.2f} s / {m['stepping']:.2f} s / {m['end of run']:.2f} s "
                     f"(whole process {m['whole process']:.2f} s; bench.startup for every phase)"))
    rows.append(("node graph in-process in a JONSWAP sea: time per tick vs calm water",
                 f"{g['sea slowdown'] * 100:+.0f} % (target within 10 %)"))
    rows.append(("load average (1/5/15 min) during the graph runs", " | ".join(g["load"])))
    sw = sweep.main([])
    for w in (1, 2):
        m = sw["results"][w]
        rows.append((f"sweep, {w} worker(s): runs per hour", f"{m['runs_per_hour']:.0f} ({m['runs']} integrated runs, "
                     f"mean {m['mean_run']:.2f} s each, CPU {100 * m['cpu_share']:.0f} % of it; load {m['load']})"))
        rows.append((f"sweep, {w} worker(s): scheduling + result transfer per run",
                     f"{100 * m['overhead']:.1f} % (target <= {100 * sweep.TARGET_OVERHEAD:.0f} % "
                     f"{'met' if m['overhead'] <= sweep.TARGET_OVERHEAD else 'NOT met'})"))
    rows.append(("sweep throughput 2 / 1 workers", f"{sw['ratio']:.2f}x (target >= {sweep.TARGET_RATIO}x "
                                                   f"{'met' if sw['ratio'] >= sweep.TARGET_RATIO else 'NOT met'})"))
    print()
    width = max(len(r[0]) for r in rows)
    for name, value in rows:
        print(f"{name:<{width}}  {value}")


if __name__ == "__main__":
    main()

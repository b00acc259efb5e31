#!/usr/bin/python3
"""Pipeline cost against error: runs `usp pipeline` on one fixed impact
record at several tolerances and prints, for each, the wall time, the
impact model runs and the achieved error of the averaged profile's peak and
compressive depth against the tightest tolerance (the reference).

  bench/coupling/bench_pipeline.py [--usp build/usp] [--prm FILE] [--tolerances 0.2,0.1,0.05,0.02,0.01]
      [--criterion "averaged profile"] [--reference "every profile:0.05"]

--reference CRITERION:TOLERANCE runs the reference with another refinement
criterion (so that a criterion is not judged against itself); without it the
tightest tolerance of --criterion is the reference.

Prints a Markdown table (paste into docs/performance.md) and writes
bench_pipeline.png beside the runs (in --work, default bench-pipeline/)."""
import argparse
import json
import os
import subprocess
import sys


def run(usp, args, out):
    cmd = [usp, "pipeline"] + args + ["-o", out, "--quiet"]
    subprocess.run(cmd, check=True)
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--usp", default="build/usp")
    ap.add_argument("--prm", default="")
    ap.add_argument("--tolerances", default="0.2,0.1,0.05,0.02,0.01")
    ap.add_argument("--work", default="bench-pipeline")
    ap.add_argument("--criterion", default="averaged profile")
    ap.add_argument("--reference", default="")
    a = ap.parse_args()
    tols = sorted((float(t) for t in a.tolerances.split(",")), reverse=True)
    base = [a.prm] if a.prm else []
    os.makedirs(a.work, exist_ok=True)
    # One chamber run: every tolerance averages over the same impacts.
    first = run(a.usp, base + ["--set", "Pipeline/Tolerance=%g" % tols[0],
                               "--set", "Pipeline/Discretisation check=false"],
                os.path.join(a.work, "chamber_run"))
    impacts = os.path.join(a.work, "chamber_run", "chamber", "impacts.h5")
    rows = []

    def at(criterion, t):
        return run(a.usp, base + ["--set", "Pipeline/Impacts file=" + impacts,
                                  "--set", "Pipeline/Tolerance=%g" % t,
                                  "--set", "Pipeline/Refinement criterion=" + criterion,
                                  "--set", "Pipeline/Maximum nodes=200",
                                  "--set", "Pipeline/Discretisation check=false",
                                  "--set", "Pipeline/Make plots=false"],
                   os.path.join(a.work, "%s_tol_%g" % (criterion.replace(" ", "_"), t)))
    for t in tols:
        rows.append((t, at(a.criterion, t)))
    if a.reference:
        crit, t = a.reference.rsplit(":", 1)
        ref = at(crit, float(t))
        ref_name = "%s, tolerance %s (%d runs)" % (crit, t, ref["impact_model_runs"])
    else:
        ref = rows[-1][1]
        ref_name = "%s, tolerance %g" % (a.criterion, tols[-1])
    print("criterion: %s" % a.criterion)
    print("| tolerance | impact runs | wall time (s) | peak error | compressive depth error | "
          "estimated interpolation error | bound |")
    print("|---|---|---|---|---|---|---|")
    pts = []
    for t, s in rows:
        ep = abs(s["averaged_peak_residual_stress_Pa"] / ref["averaged_peak_residual_stress_Pa"] - 1)
        ed = abs(s["averaged_compressive_depth_m"] / ref["averaged_compressive_depth_m"] - 1)
        print("| %g | %d | %.1f | %.2e | %.2e | %.2e | %.2e |" % (
            t, s["impact_model_runs"], s["wall_time_s"], ep, ed, s["interpolation_relative_error"],
            s.get("interpolation_relative_error_bound", float("nan"))))
        pts.append((s["wall_time_s"], max(ep, 1e-6), t))
    print("(reference: %s; mean normal velocity %.4f m/s, %d impacts)"
          % (ref_name, ref["mean_normal_velocity_m_s"], ref["sample_impacts"]))
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(5, 4))
        shown = pts if a.reference else pts[:-1]
        ax.loglog([p[0] for p in shown], [p[1] for p in shown], "o-")
        for x, y, t in shown:
            ax.annotate("tol %g" % t, (x, y), fontsize=8)
        ax.set_xlabel("wall time (s)")
        ax.set_ylabel("error of the averaged peak (relative)")
        fig.tight_layout()
        fig.savefig(os.path.join(a.work, "bench_pipeline.png"), dpi=120)
    except ImportError:
        pass


if __name__ == "__main__":
    sys.exit(main())

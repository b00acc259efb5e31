#!/usr/bin/python3
"""Cost of a calibration: runs `usp calibrate` on a calibration file
(default inputs/calibration/study_5g.prm, the one-parameter fit of V0 to the
study's 5 g figures) a few times and prints, per run, the chamber runs, the
parameter sets, the wall time, the fitted values and the machine's load
(1-minute load average before and after: the machine may be shared).

  bench/calibration/bench_calibration.py [--usp build/usp] [--prm FILE] [--repeat 1] [--threads 0]

Prints a Markdown table (paste into docs/theory_calibration.md)."""
import argparse
import json
import os
import subprocess
import sys


def main():
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--usp", default=os.path.join(root, "build", "usp"))
    ap.add_argument("--prm", default=os.path.join(root, "inputs", "calibration", "study_5g.prm"))
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--threads", type=int, default=0, help="Calibration/Threads (0: one per core)")
    ap.add_argument("--work", default="bench-calibration")
    a = ap.parse_args()
    print("| run | threads | chamber runs | parameter sets | wall time (s) | load before / after | fitted values (std) | objective |")
    print("|---|---|---|---|---|---|---|---|")
    for r in range(a.repeat):
        out = os.path.join(a.work, "run%d" % r)
        load0 = os.getloadavg()[0]
        subprocess.run([a.usp, "calibrate", a.prm, "-o", out, "--quiet",
                        "--set", "Calibration/Threads=%d" % a.threads,
                        "--set", "Calibration/Make plots=false"], check=True)
        load1 = os.getloadavg()[0]
        with open(os.path.join(out, "summary.json")) as f:
            s = json.load(f)
        fit = ", ".join("%s = %.4g (%.2g)" % (k, v, s["calibrated_parameter_std"][k])
                        for k, v in s["calibrated_parameters"].items())
        print("| %d | %s | %d | %d | %.1f | %.1f / %.1f | %s | %.3g |" % (
            r + 1, a.threads or os.cpu_count(), s["chamber_runs"], s["parameter_sets"], s["wall_time_s"],
            load0, load1, fit, s["objective"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())

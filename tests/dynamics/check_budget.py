"""Budgets and the stall guard through `usp chamber`.

Usage: /usr/bin/python3 check_budget.py USP PRM WORKDIR

1. 'Run/Event budget' = 5000 on the small scene (0.5 s): exit 0, the log
   and summary.json say budget_exhausted "event budget", complete false,
   simulated_time_s below End time and equal to impacts.h5's end_time_s;
   impacts.h5 is readable and holds no impact after the simulated time; the
   impact rate is counted over the simulated window (rate * window = count).
2. 'Run/Wall time budget' = 1e-6 s: stops as well (budget_exhausted "wall
   time"), outputs readable.
3. Inelastic collapse ('Restitution/Elastic below' = 0, C0 = 0.01 on every
   surface, 20 shot, 30 s, seed 3: a shot wedged on the sonotrode at 1.9 s): ends within 120 s (no hang) with exit 3, the
   stall message (events per simulated ms, busiest shot) in the log and
   summary.json stalled true.
Exit 1 with the reasons on any failure.
"""
import json
import subprocess
import sys
import shutil

import h5py

usp, prm, work = sys.argv[1:4]
fails = []


def check(ok, what):
    if not ok:
        fails.append(what)


def run(name, sets, timeout=120):
    out = work + "/" + name
    shutil.rmtree(out, ignore_errors=True)
    cmd = [usp, "chamber", prm, "-o", out, "--quiet", "--set", "Output/Make plots=false"]
    for s in sets:
        cmd += ["--set", s]
    try:
        rc = subprocess.run(cmd, timeout=timeout, capture_output=True, text=True).returncode
    except subprocess.TimeoutExpired:
        fails.append(name + ": no end within %d s (hang)" % timeout)
        return None, out
    return rc, out


for name, sets, reason in [("events", ["Run/Event budget=5000"], "event budget"),
                           ("wall", ["Run/Wall time budget=1e-6"], "wall time")]:
    rc, out = run(name, sets)
    if rc is None:
        continue
    check(rc == 0, "%s: exit %s, expected 0" % (name, rc))
    s = json.load(open(out + "/summary.json"))
    check(s.get("budget_exhausted") == reason, "%s: budget_exhausted = %r" % (name, s.get("budget_exhausted")))
    check(s.get("complete") is False, name + ": complete is not false")
    check(s["simulated_time_s"] < s["end_time_s"], name + ": simulated_time_s not below end_time_s")
    check("stopped early" in open(out + "/log.txt").read(), name + ": no 'stopped early' in log.txt")
    with h5py.File(out + "/impacts.h5", "r") as f:
        t = f["impacts/time"][:]
        check(abs(f.attrs["end_time_s"] - s["simulated_time_s"]) <= 1e-12 * max(1, s["simulated_time_s"]),
              name + ": impacts.h5 end_time_s differs from simulated_time_s")
        check(len(t) == s["sample_impacts"], name + ": impacts.h5 rows differ from sample_impacts")
        check(len(t) == 0 or t.max() <= s["simulated_time_s"], name + ": impacts after the simulated time")
    if s["statistics_window_s"] > 0:
        check(abs(s["impact_rate_per_s"] * s["statistics_window_s"] - s["sample_impacts"]) < 1e-6 * max(1, s["sample_impacts"]),
              name + ": the impact rate is not over the simulated window")

collapse = ["Random seed=3", "Restitution/Elastic below=0", "Shot/Number of shot=20", "Run/End time=30", "Run/Warm-up time=0"]
collapse += ["Restitution/C0 %s=0.01" % k for k in ("shot", "wall", "top", "bot")]
rc, out = run("collapse", collapse)
if rc is not None:
    check(rc == 3, "collapse: exit %s, expected 3" % rc)
    log = open(out + "/log.txt").read()
    check("events per simulated ms" in log and "busiest shot" in log, "collapse: no stall figures in log.txt")
    s = json.load(open(out + "/summary.json"))
    check(s.get("stalled") is True, "collapse: summary.json stalled is not true")
    with h5py.File(out + "/impacts.h5", "r") as f:
        check(len(f["impacts/time"]) == s["sample_impacts"], "collapse: impacts.h5 rows differ")

if fails:
    print("FAILED:\n  " + "\n  ".join(fails))
    sys.exit(1)
print("budgets and stall guard: ok")

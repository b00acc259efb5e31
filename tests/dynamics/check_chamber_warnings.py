"""Chattering contacts and the steady-state check through `usp chamber`.

Usage: /usr/bin/python3 check_chamber_warnings.py USP PRM WORKDIR

1. Chattering (issue 21 item 5, the 2,000-shot C0 = 0.01 case made small:
   a 10 mm high chamber, 200 shot, C0 = 0.01 on every surface, 1 s): the
   sample contacts below 'Coverage/Yield onset speed' are counted apart
   (summary.json chattering_contacts, their share above 0.1, impacts.h5
   chattering/*), the log warns, and none of them is among the impacts
   (every impacts/normal_velocity >= the threshold).
2. No steady state (item 7: C0 = 1 and V0 large on every surface, elastic,
   1 s, statistics after 0.1 s): summary.json steady_state false, the growth figure above 0.1, a
   warning in the log.
3. The small study scene (0.5 s) is steady and has no chattering.
Exit 1 with the reasons on any failure.
"""
import json
import shutil
import subprocess
import sys

import h5py

usp, prm, work = sys.argv[1:4]
fails = []


def run(name, sets):
    out = work + "/" + name
    shutil.rmtree(out, ignore_errors=True)
    cmd = [usp, "chamber", prm, "-o", out, "--quiet", "--set", "Output/Make plots=false"]
    for s in sets:
        cmd += ["--set", s]
    r = subprocess.run(cmd, timeout=200, capture_output=True, text=True)
    if r.returncode != 0:
        fails.append("%s: exit %d: %s" % (name, r.returncode, r.stderr.strip()))
        return None, None, out
    return json.load(open(out + "/summary.json")), open(out + "/log.txt").read(), out


surfaces = ("shot", "wall", "top", "bot")
s, log, out = run("chatter", ["Chamber/Height=0.01", "Shot/Number of shot=200", "Run/End time=1"]
                  + ["Restitution/C0 %s=0.01" % k for k in surfaces])
if s:
    print("chatter: %d chattering of %d sample contacts (share %.3f), %d impacts" %
          (s["chattering_contacts"], s["chattering_contacts"] + s["sample_impacts"], s["chattering_share"], s["sample_impacts"]))
    if not s["chattering_share"] > 0.1:
        fails.append("chatter: chattering_share %g not above 0.1" % s["chattering_share"])
    if "chattering shot" not in log:
        fails.append("chatter: no warning in log.txt")
    with h5py.File(out + "/impacts.h5", "r") as f:
        if len(f["chattering/time"]) != s["chattering_contacts"]:
            fails.append("chatter: impacts.h5 chattering rows differ from chattering_contacts")
        v = f["impacts/normal_velocity"][:]
        if len(v) and v.min() < s["yield_onset_speed_m_s"]:
            fails.append("chatter: an impact below the yield onset speed is among the impacts")

s, log, out = run("elastic", ["Run/End time=1"] + ["Restitution/C0 %s=1" % k for k in surfaces]
                  + ["Restitution/V0 %s=1000" % k for k in surfaces] + ["Restitution/Tangential restitution=1"])
if s:
    print("elastic: steady_state %s, growth %.3f +- %.3f" % (s["steady_state"], s["mean_normal_velocity_growth"],
                                                             s["mean_normal_velocity_growth_std"]))
    if s["steady_state"] is not False or not s["mean_normal_velocity_growth"] > 0.1:
        fails.append("elastic: steady_state %s, growth %g" % (s["steady_state"], s["mean_normal_velocity_growth"]))
    if "no steady state" not in log:
        fails.append("elastic: no warning in log.txt")

s, log, out = run("study", [])
if s:
    print("study: steady_state %s, growth %.3f +- %.3f, chattering %d" % (
        s["steady_state"], s["mean_normal_velocity_growth"], s["mean_normal_velocity_growth_std"], s["chattering_contacts"]))
    if s["steady_state"] is not True or s["chattering_share"] > 0.1 or "warning" in log:
        fails.append("study: steady_state %s, chattering_share %g, warnings in log" % (s["steady_state"], s["chattering_share"]))

if fails:
    print("FAILED:\n  " + "\n  ".join(fails))
    sys.exit(1)
print("chattering and steady state: ok")

"""End-to-end check of `usp chamber ... Output/Record all events = true`.

Usage: /usr/bin/python3 check_event_record.py RUN_FOLDER

The event record of impacts.h5 must agree with the run's own counters and
with the impact record: one row per contact, per surface as many rows as
events/counts and summary.json count; times in order; every row approaching
before (> 0) and not approaching after (<= 0) unless the contact was made
elastic below the regularisation speed; the sample rows after the warm-up
are exactly the recorded impacts (time, shot, normal velocity). Exit 1 with
the reason on any mismatch.
"""
import json
import sys

import h5py
import numpy as np

run = sys.argv[1]
summary = json.load(open(run + "/summary.json"))
f = h5py.File(run + "/impacts.h5", "r")
rec = {k: f["events/record/" + k][:] for k in f["events/record"]}
counts = f["events/counts"][:]
fails = []


def check(ok, what):
    if not ok:
        fails.append(what)


n = len(rec["time"])
for k, v in rec.items():
    check(len(v) == n, f"column {k} has {len(v)} rows, time has {n}")
    check(f["events/record/" + k].attrs.get("units") is not None, f"column {k} has no units")
check(n == summary["collisions"], f"{n} rows, summary.json collisions {summary['collisions']}")
for s, name in enumerate(["pair_collisions", "wall_collisions", "sample_collisions", "sonotrode_collisions"]):
    m = int(np.sum(rec["surface"] == s))
    check(m == counts[s], f"surface {s}: {m} rows, events/counts {counts[s]}")
    check(m == summary[name], f"surface {s}: {m} rows, summary.json {name} {summary[name]}")
check(np.all(np.diff(rec["time"]) >= 0), "event times not in order")
check(np.all(rec["normal_velocity_before"] > 0), "a recorded contact was not approaching")
check(np.all(rec["normal_velocity_after"] <= 1e-12), "a recorded contact left approaching")
pair = rec["surface"] == 0
check(np.all(rec["partner"][pair] >= 0) and np.all(rec["partner"][~pair] == -1), "partner ids wrong")
check(np.all(rec["partner"][pair] != rec["shot"][pair]), "a shot collided with itself")

t_imp = f["impacts/time"][:]
top = rec["surface"] == 2
t_top = rec["time"][top]
first = np.searchsorted(t_top, t_imp[0]) if len(t_imp) else 0
sel = slice(first, first + len(t_imp))
check(len(t_top) - first == len(t_imp), f"{len(t_top) - first} sample rows from the first impact on, {len(t_imp)} impacts")
if not fails:
    check(np.array_equal(t_top[sel], t_imp), "sample rows and impacts differ in time")
    check(np.array_equal(rec["shot"][top][sel], f["impacts/shot"][:]), "sample rows and impacts differ in shot id")
    dv = np.max(np.abs(rec["normal_velocity_before"][top][sel] - f["impacts/normal_velocity"][:]))
    check(dv <= 1e-12 * max(1.0, np.max(np.abs(f["impacts/normal_velocity"][:]))),
          f"normal velocity of the sample rows differs from the impacts' by {dv} m/s")
if fails:
    print("FAIL:\n  " + "\n  ".join(fails))
    sys.exit(1)
print(f"event record: {n} contacts, per surface {list(counts[:4])}, {len(t_imp)} sample impacts matched")

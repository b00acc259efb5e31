"""`usp chamber --restart DIR` refuses what it cannot continue exactly.

Usage: /usr/bin/python3 check_restart_provenance.py USP PRM WORKDIR

A run to 1.2 s (checkpoints at 0.5 and 1 s) is restarted with: another seed,
another amplitude, no later End time (the scene's 0.5 s lies before the
checkpoint at 1 s), a missing folder, a checkpoint with 8 flipped bytes.
Each must exit 2 with the differing entry (or the checksum) named, and leave
every file of the folder byte-identical (parameters.prm, parameters.json,
original.prm, log.txt, summary.json, impacts.h5, checkpoint.bin); the missing
folder must not be created. Then the same parameters with End time 2 s
continue (exit 0). Exit 1 with the reasons on any failure.
"""
import hashlib
import os
import shutil
import subprocess
import sys

usp, prm, work = sys.argv[1:4]
fails = []
base = ["--set", "Output/Checkpoint interval=0.5", "--set", "Output/Make plots=false"]


def usp_chamber(args):
    r = subprocess.run([usp, "chamber", prm] + base + args, capture_output=True, text=True, timeout=120)
    return r.returncode, r.stderr + r.stdout


def snapshot(d):
    return {f: hashlib.sha256(open(os.path.join(d, f), "rb").read()).hexdigest() for f in sorted(os.listdir(d))}


run = work + "/provenance"
shutil.rmtree(run, ignore_errors=True)
rc, out = usp_chamber(["--set", "Run/End time=1.2", "-o", run, "--quiet"])
if rc != 0:
    print("FAILED: the first run exited %d: %s" % (rc, out))
    sys.exit(1)
before = snapshot(run)

cases = [("seed", ["--seed", "7", "--set", "Run/End time=2"], "'Random seed' = 7"),
         ("amplitude", ["--set", "Sonotrode/Amplitude=2e-05", "--set", "Run/End time=2"], "'Sonotrode/Amplitude' = 2"),
         ("end time", [], "'Run/End time' = 0.5"),
         ("restitution", ["--set", "Restitution/C0 top=0.5", "--set", "Run/End time=2"], "'Restitution/C0 top' = 0.5")]
for name, args, expect in cases:
    rc, out = usp_chamber(args + ["--restart", run])
    if rc != 2 or expect not in out:
        fails.append("%s: exit %d, message without %r: %s" % (name, rc, expect, out.strip()))
    if snapshot(run) != before:
        fails.append(name + ": the folder was changed by a refused restart")

missing = work + "/provenance_missing"
shutil.rmtree(missing, ignore_errors=True)
rc, out = usp_chamber(["--set", "Run/End time=2", "--restart", missing])
if rc != 2 or "no such folder" not in out or os.path.exists(missing):
    fails.append("missing folder: exit %d, created %s: %s" % (rc, os.path.exists(missing), out.strip()))

corrupt = work + "/provenance_corrupt"
shutil.rmtree(corrupt, ignore_errors=True)
shutil.copytree(run, corrupt)
data = bytearray(open(corrupt + "/checkpoint.bin", "rb").read())
for k in range(len(data) // 2, len(data) // 2 + 8):
    data[k] ^= 0x5A
open(corrupt + "/checkpoint.bin", "wb").write(data)
corrupt_before = snapshot(corrupt)
rc, out = usp_chamber(["--set", "Run/End time=2", "--restart", corrupt])
if rc != 2 or "checksum" not in out:
    fails.append("flipped bytes: exit %d: %s" % (rc, out.strip()))
if snapshot(corrupt) != corrupt_before:
    fails.append("flipped bytes: the folder was changed")

rc, out = usp_chamber(["--set", "Run/End time=2", "--restart", run, "--quiet"])
if rc != 0:
    fails.append("same parameters, End time 2: exit %d: %s" % (rc, out.strip()))

if fails:
    print("FAILED:\n  " + "\n  ".join(fails))
    sys.exit(1)
print("restart provenance: ok")

#!/usr/bin/env bash
# usp impact flags a compressive depth that reaches the end of the computed
# profile (issue 21.4): the regression scene with 'Output/Profile depth' =
# 1e-4 m (its compressive depth is 3.4e-4 m) must say
# compressive_depth_at_profile_end: true, with the default 1e-3 m false.
# Usage: check_capped_depth.sh USP PRM OUT
set -u
usp=$1 prm=$2 out=$3
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$out"; mkdir -p "$out"
"$usp" impact "$prm" --quiet --set "Output/Profile depth=1e-4" -o "$out/shallow" || fail "the shallow run failed"
grep -q '"compressive_depth_at_profile_end": *true' "$out/shallow/summary.json" \
  || fail "a compressive depth at the profile end is not flagged: $(grep compressive "$out/shallow/summary.json")"
"$usp" impact "$prm" --quiet -o "$out/deep" || fail "the default run failed"
grep -q '"compressive_depth_at_profile_end": *false' "$out/deep/summary.json" \
  || fail "a compressive depth inside the profile is flagged: $(grep compressive "$out/deep/summary.json")"
echo "impact: compressive depth at the profile end flagged, inside it not"

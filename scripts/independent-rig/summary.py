#!/usr/bin/env python3
"""Tabulates the diagnoses of the independent generators' campaigns.

Usage: summary.py DIR  (DIR holds NAME.diag.json from `qualityrail diagnose` and NAME.time
from /usr/bin/time, NAME = PROFILE_EFFECT_SEED as both generators name their campaigns). A
case is correct when a clean campaign (`clean`, `clean_drive`) gives `none`, a campaign with
an effect outside the library (`load_oscillation`, `wheel_ovality`, `rail_patch`, or a name
starting `outside_`) no library
effect (`none` or `unexplained`), and an effect campaign names that effect first.
"""
import glob
import json
import os
import sys

CLEAN = ("clean", "clean_drive")
OUTSIDE_LIBRARY = ("load_oscillation", "wheel_ovality", "rail_patch")
# The third generator names its effects outside the library `outside_<name>`.
OUTSIDE_PREFIX = "outside_"


def main(folder):
    rows = []
    for path in sorted(glob.glob(os.path.join(folder, "*.diag.json"))):
        case = os.path.basename(path)[: -len(".diag.json")]
        profile, rest = case.split("_", 1)
        effect, seed = rest.rsplit("_", 1)
        d = json.load(open(path))
        verdict = d["verdict"]
        if effect in CLEAN:
            ok = verdict == "none"
        elif effect in OUTSIDE_LIBRARY or effect.startswith(OUTSIDE_PREFIX):
            ok = verdict in ("none", "unexplained")
        else:
            ok = verdict == effect
        true_shrink = {c["effect"]: c["shrink"] for c in d["candidates"]}.get(effect)
        timing = os.path.join(folder, case + ".time")
        seconds = open(timing).read().split()[-1] if os.path.exists(timing) else "?"
        rows.append((profile, effect, seed, " + ".join(d["effects"]) or verdict, d["shrink"], d["gap_ratio"], true_shrink, ok, seconds))
    print("| profile | effect | seed | verdict | shrink | gap ratio | true candidate's shrink | correct | s |")
    print("|---|---|---:|---|---:|---:|---:|---|---:|")
    for p, e, s, v, sh, gr, ts, ok, sec in rows:
        ts = "–" if ts is None else f"{ts:.2f}"
        print(f"| {p} | {e} | {s} | {v} | {sh:.2f} | {gr:.2f} | {ts} | {'yes' if ok else 'no'} | {sec} |")
    for p in sorted({r[0] for r in rows}):
        mine = [r for r in rows if r[0] == p]
        print(f"\nprofile {p}: {sum(r[7] for r in mine)} of {len(mine)} correct")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")

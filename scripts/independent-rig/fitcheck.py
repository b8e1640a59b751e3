#!/usr/bin/env python3
"""Checks `qualityrail fit` against the truth of the independent generators' clean campaigns.

Usage: fitcheck.py [--fit-args "ARGS"] BIN DIR [DIR ...]
  BIN  the qualityrail binary (e.g. target/release/qualityrail)
  DIR  folders of campaigns from any of the four generators in scripts/independent-rig*/;
       every clean campaign (NAME = PROFILE_clean_SEED or PROFILE_clean_drive_SEED, with the
       generator's truth beside it as NAME.json or NAME.truth.json) is fitted once with
       `fit --refine` (the validation tests held out, as by default) into NAME.fit.toml;
       --fit-args replaces `--refine` by other options of `fit` (e.g. "" for the fit
       without refinement).

For each campaign it evaluates the fitted laws at every scenario's nominal load, speed and
wetness (the parameter file's own formula, data/default.toml's header) and prints the largest
relative deviation of x1, y1, y2 from the generator's truth for that scenario (its braking
side), over the 20 scenarios (the two held-out validation tests included), and where it lies.
Needs Python 3.11 or later (tomllib). Issue #10 asks for every scenario within 1 %.
All data are synthetic.
"""
import glob
import json
import os
import subprocess
import sys
import time
import tomllib

COORDS = ("x1", "y1", "y2")


def truth_points(truth):
    """{scenario: (load_N, speed_mps, wetness, {x1, y1, y2})} from any generator's truth file."""
    out = {}
    for name, sc in truth["scenarios"].items():
        if "braking" in sc:  # generators 2, 3, 4
            pts = sc["braking"]
            load, speed, wet = sc["load_N"], sc["speed_mps"], sc["wetness"]
        else:  # generator 1
            pts = sc
            load, speed, wet = sc["Fz_N"], sc["V_mps"], 1.0 if sc["condition"] == "wet" else 0.0
        out[name] = (load, speed, float(wet), {c: pts[c] for c in COORDS})
    return out


def factor(f, dq):
    """f(q) = 1 + c1·dq + c2·dq² of a law's `load` or `speed` list ([c1] or [c1, c2])."""
    c = list(f) + [0.0, 0.0]
    return 1.0 + dq * (c[0] + c[1] * dq)


def fitted_points(p, load, speed, wet):
    """x1, y1, y2 of parameter file p at load (N), speed (m/s), wetness (1)."""
    ref, val = p["reference"], p["validity"]
    l = min(max(load, val["load_min_N"]), val["load_max_N"])
    v = min(max(abs(speed), val["speed_min_mps"]), val["speed_max_mps"])
    dl = (l - ref["load_N"]) / ref["load_N"]
    dv = (v - ref["speed_mps"]) / ref["speed_mps"]
    scale = p.get("scaling", {})
    scales = {"x1": scale.get("peak_slip", 1.0), "y1": scale.get("peak_friction", 1.0), "y2": scale.get("locked_friction", 1.0)}
    out = {}
    for c in COORDS:
        def law(cond):
            d = p[cond][c]
            return d["at_reference"] * factor(d.get("load", [0.0]), dl) * factor(d.get("speed", [0.0]), dv)
        out[c] = ((1.0 - wet) * law("dry") + wet * law("wet")) * scales[c]
    return out


def truth_file(csv):
    stem = csv[: -len(".csv")]
    for cand in (stem + ".truth.json", stem + ".json"):
        if os.path.exists(cand):
            return cand
    return None


def main(binary, folders, fit_args):
    print("| campaign | worst deviation | where | worst x1 / y1 / y2 | fit s |")
    print("|---|---:|---|---|---:|")
    worst_all = []
    for folder in folders:
        for csv in sorted(glob.glob(os.path.join(folder, "*_clean_*.csv"))):
            name = os.path.basename(csv)[: -len(".csv")]
            tf = truth_file(csv)
            if tf is None:
                print(f"| {name} | no truth file | | | |")
                continue
            out = csv[: -len(".csv")] + ".fit.toml"
            t0 = time.time()
            r = subprocess.run([binary, "fit", "--data", csv, "--out", out] + fit_args, capture_output=True, text=True)
            secs = time.time() - t0
            if r.returncode != 0:
                print(f"| {name} | fit failed: {r.stderr.strip().splitlines()[-1] if r.stderr.strip() else r.returncode} | | | |")
                continue
            with open(out, "rb") as fh:
                params = tomllib.load(fh)
            with open(tf) as fh:
                truth = truth_points(json.load(fh))
            per = {c: (0.0, "") for c in COORDS}
            for scen, (load, speed, wet, pts) in truth.items():
                got = fitted_points(params, load, speed, wet)
                for c in COORDS:
                    dev = abs(got[c] / pts[c] - 1.0)
                    if dev > per[c][0]:
                        per[c] = (dev, scen)
            c_worst = max(COORDS, key=lambda c: per[c][0])
            worst, where = per[c_worst]
            worst_all.append(worst)
            cells = " / ".join(f"{100 * per[c][0]:.2f}" for c in COORDS)
            print(f"| {name} | {100 * worst:.2f} % | {c_worst}, {where} | {cells} % | {secs:.1f} |")
    if worst_all:
        within = sum(w <= 0.01 for w in worst_all)
        print(f"\n{within} of {len(worst_all)} campaigns with every scenario's x1, y1, y2 within 1 %")


if __name__ == "__main__":
    args = sys.argv[1:]
    fit_args = ["--refine"]
    if args[:1] == ["--fit-args"] and len(args) > 1:
        fit_args, args = args[1].split(), args[2:]
    if len(args) < 2:
        sys.exit(__doc__)
    main(args[0], args[1:], fit_args)

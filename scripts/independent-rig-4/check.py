#!/usr/bin/env python
"""Sanity checks of independent-rig-4 SYNTHETIC output.  usage: python check.py DIR"""
import glob
import json
import math
import os
import sys

import numpy as np

HEADER = "run,scenario,time_s,slip,load_N,speed_mps,wetness,force_N"
EFFECTS = ["clean", "clean_drive", "rolling_resistance", "relaxation_lag", "judder",
           "thermal", "sliding_velocity", "asymmetry", "channel_delay",
           "outside_pressure_drift", "outside_brake_ripple"]


def expected_scenarios():
    out = {}
    for cond in ("dry", "wet"):
        for L in (18.5, 25.5, 30.5):
            for v in (4.0, 8.4, 16.3):
                out[f"{cond}_{L:g}kN_{v:g}kmh"] = (cond, L * 1000, v / 3.6)
    out["val_dry_28kN_15kmh"] = ("dry", 28000.0, 15 / 3.6)
    out["val_wet_23kN_5kmh"] = ("wet", 23000.0, 5 / 3.6)
    return out


def mu_curve(s, x1, y1, y2):
    x0 = 1 - math.sqrt((1 - x1) ** 2 + (y2 - y1) * x1 ** 2 / y1)
    a = np.minimum(np.abs(s), 1)
    p = lambda q: y1 * (2 * q / x1 - q ** 2 / x1 ** 2)
    return np.sign(s) * np.where(a <= x0, p(a), p(x0) + (y2 - p(x0)) * (a - x0) / (1 - x0))


def check_file(path, scen_exp):
    problems = []
    base = os.path.basename(path)[:-4]
    prof, rest = base.split("_", 1)
    effect, seed = rest.rsplit("_", 1)
    size_mb = os.path.getsize(path) / 1e6
    if size_mb > 60:
        problems.append(f"file {size_mb:.1f} MB > 60 MB")
    with open(path) as fh:
        header = fh.readline().rstrip("\n")
        if header != HEADER:
            problems.append(f"bad header {header!r}")
        runs, scens, cols = [], [], []
        for line in fh:
            p = line.rstrip("\n").split(",")
            runs.append(p[0]); scens.append(p[1]); cols.append(p[2:])
    if any(len(c) != 6 for c in cols):
        problems.append("wrong column count")
    d = np.array(cols, dtype=float)
    t, s, L, v, w, F = d.T
    runs = np.array(runs); scens = np.array(scens)
    # contiguity
    change = np.flatnonzero(runs[1:] != runs[:-1]) + 1
    starts = np.concatenate([[0], change]); ends = np.concatenate([change, [len(runs)]])
    order = runs[starts]
    if len(set(order)) != len(order):
        problems.append("runs not contiguous")
    if set(scens) != set(scen_exp):
        problems.append(f"scenario set mismatch: {sorted(set(scens) ^ set(scen_exp))[:5]}")
    nominal_dt = 0.002 if prof == "G" else 0.004
    stats = {"rows": len(runs), "runs": len(order)}
    drive_samples = 0
    for a, b in zip(starts, ends):
        rn, sc = runs[a], scens[a]
        if not rn.startswith(sc + "_r"):
            problems.append(f"{rn}: name does not start with scenario {sc}")
        if np.any(scens[a:b] != sc):
            problems.append(f"{rn}: scenario changes within run")
        tt = t[a:b]
        if tt[0] != 0.0:
            problems.append(f"{rn}: time does not start at 0")
        dt = np.diff(tt)
        if np.any(dt <= 0):
            problems.append(f"{rn}: time not increasing")
        if abs(np.median(dt) - nominal_dt) > 2e-4:
            problems.append(f"{rn}: median dt {np.median(dt)}")
        cond, Lnom, Vnom = scen_exp.get(sc, ("?", np.nan, np.nan))
        if np.any(w[a:b] != (1 if cond == "wet" else 0)):
            problems.append(f"{rn}: wetness wrong")
        if abs(np.median(L[a:b]) / Lnom - 1) > 0.05:
            problems.append(f"{rn}: load median {np.median(L[a:b])} vs {Lnom}")
        if abs(np.median(v[a:b]) / Vnom - 1) > 0.04:
            problems.append(f"{rn}: speed median {np.median(v[a:b])} vs {Vnom}")
        first = (tt < 0.6)
        if tt[-1] < 0.6 or abs(np.median(s[a:b][first])) > 0.01 or np.max(np.abs(s[a:b][first])) > 0.03:
            problems.append(f"{rn}: no free rolling in first 0.6 s")
        drive_samples += int(np.sum(s[a:b] > 0.1))
        nb = int(np.sum(s[a:b] < -0.05))
        if nb == 0:
            problems.append(f"{rn}: no braking")
    if np.any(s < -1.05) or np.any(s > 1.6):
        problems.append(f"slip out of range [{s.min()}, {s.max()}]")
    mu = F / L
    if np.any(np.abs(mu) > 1.0):
        problems.append(f"|F|/Fz up to {np.abs(mu).max():.2f}")
    br = s < -0.05
    if np.median(F[br]) >= 0:
        problems.append("braking force not negative (sign convention)")
    if np.corrcoef(s, F)[0, 1] <= 0:
        problems.append("slip and force not positively correlated")
    is_drive = effect in ("clean_drive", "asymmetry")
    if is_drive and drive_samples < 1000:
        problems.append(f"drive campaign with only {drive_samples} samples at s>0.1")
    if not is_drive and drive_samples > 0:
        problems.append(f"{drive_samples} samples at s>0.1 in a braking-only campaign")
    if is_drive and np.median(F[s > 0.1]) <= 0:
        problems.append("driving force not positive")
    stats["drive_samples"] = drive_samples
    # truth json
    tj_path = path[:-4] + ".truth.json"
    rms = None
    if not os.path.exists(tj_path):
        problems.append("truth json missing")
    else:
        tj = json.load(open(tj_path))
        for k in ("synthetic", "generator", "seed", "profile", "effect", "laws", "measurement_profile", "scenarios"):
            if k not in tj:
                problems.append(f"truth json lacks {k}")
        if tj.get("synthetic") is not True or tj.get("generator") != "independent-rig-4":
            problems.append("truth json synthetic/generator fields wrong")
        if tj.get("profile") != prof or str(tj.get("seed")) != seed or tj["effect"].get("name") != effect:
            problems.append("truth json seed/profile/effect mismatch")
        for k in ("form", "formula"):
            if k not in tj["effect"]:
                problems.append(f"effect lacks {k}")
        if set(tj["scenarios"]) != set(scen_exp):
            problems.append("truth scenarios mismatch")
        if set(tj.get("runs", {})) != set(order):
            problems.append("truth runs mismatch")
        for sc, st in tj["scenarios"].items():
            for side in ("braking", "driving"):
                c = st[side]
                x1, y1, y2, x0 = c["x1"], c["y1"], c["y2"], c["x0"]
                if not (0 < x0 < 1 and 0.05 < x1 < 0.4 and 0.1 < y1 < 1 and 0.1 < y2 < 1):
                    problems.append(f"{sc} {side}: implausible truth {c}")
                # tangency at x0
                p0 = y1 * (2 * x0 / x1 - x0 ** 2 / x1 ** 2)
                dp = 2 * y1 / x1 * (1 - x0 / x1)
                if abs((y2 - p0) / (1 - x0) - dp) > 1e-9:
                    problems.append(f"{sc} {side}: line not tangent at x0")
                if side == "braking":
                    if st["condition"] == "dry" and not x0 < x1:
                        problems.append(f"{sc}: dry but x0 >= x1")
                    if st["condition"] == "wet" and not x0 > x1:
                        problems.append(f"{sc}: wet but x0 <= x1")
        # informational: clean-campaign data vs truth curve (binned braking samples)
        if effect in ("clean", "clean_drive"):
            errs = []
            for sc, st in tj["scenarios"].items():
                m = (scens == sc) & (s < -0.2) & (s > -0.98)
                if m.sum() > 50:
                    c = st["braking"]
                    errs.append(np.mean(mu[m] - mu_curve(s[m], c["x1"], c["y1"], c["y2"])))
            rms = float(np.sqrt(np.mean(np.square(errs)))) if errs else None
    return base, problems, stats, size_mb, rms


def main():
    d = sys.argv[1]
    files = sorted(glob.glob(os.path.join(d, "*.csv")))
    scen_exp = expected_scenarios()
    seen = set()
    nbad = 0
    tot_mb = 0
    for f in files:
        base, probs, st, mb, rms = check_file(f, scen_exp)
        seen.add(base)
        tot_mb += mb
        extra = f" clean-curve mu bias rms={rms:.4f}" if rms is not None else ""
        print(f"{'OK ' if not probs else 'BAD'} {base}: {st['runs']} runs, {st['rows']} rows, "
              f"{mb:.1f} MB, drive samples {st['drive_samples']}{extra}")
        for p in probs[:10]:
            print("     -", p)
        nbad += bool(probs)
    seeds = sorted({b.rsplit("_", 1)[1] for b in seen})
    missing = [f"{p}_{e}_{s}" for s in seeds for p in "GH" for e in EFFECTS if f"{p}_{e}_{s}" not in seen]
    print(f"\nSUMMARY: {len(files)} campaign files, {nbad} with problems, {len(missing)} missing "
          f"{missing[:6]}, total {tot_mb:.0f} MB, seeds {seeds}")
    sys.exit(1 if (nbad or missing) else 0)


if __name__ == "__main__":
    main()

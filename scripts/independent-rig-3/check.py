#!/usr/bin/env python3
"""Check every campaign CSV in a directory written by gen.py (SYNTHETIC data).

    python check.py DIR

Checks: header, finite values, positive load/speed, wetness 0/1 matching the scenario, time starting
near 0 and increasing per run, every scenario present with 3 runs, manoeuvres detected in the measured
slip (each reaching |s| >= 0.85), sign convention (braking: negative slip and negative force;
driving: positive), >= 0.8 s free rolling before and after every manoeuvre (measured data and truth
timing), driving manoeuvres present in every scenario of clean_drive / asymmetry, truth file present.
"""
import glob
import json
import os
import sys

import numpy as np

HEADER = "run,scenario,time_s,slip,load_N,speed_mps,wetness,force_N"
SCENARIOS = [f"{c}_{l}kN_{v}kmh" for c in ("dry", "wet") for l in ("18.5", "25.5", "30.5")
             for v in ("4", "8.4", "16.3")] + ["val_dry_28kN_15kmh", "val_wet_23kN_5kmh"]
DRIVE = ("clean_drive", "asymmetry")


def segments(t, s, thr=0.03, merge=0.3):
    base = np.median(s[np.abs(s) < 0.05]) if np.any(np.abs(s) < 0.05) else 0.0
    d = s - base
    on = np.abs(d) > thr
    # 5-sample majority to ignore single noise spikes
    k = np.convolve(on.astype(float), np.ones(5) / 5, mode="same") > 0.5
    idx = np.flatnonzero(np.diff(np.concatenate([[0], k.astype(int), [0]])))
    segs = [[idx[i], idx[i + 1] - 1] for i in range(0, len(idx), 2)]
    out = []
    for a, b in segs:
        if out and t[a] - t[out[-1][1]] < merge and np.sign(d[a]) == np.sign(d[out[-1][1]]):
            out[-1][1] = b
        else:
            out.append([a, b])
    return base, [(a, b) for a, b in out if t[b] - t[a] > 0.3]


def check_campaign(csv):
    name = os.path.basename(csv)[:-4]
    errs = []
    with open(csv) as fh:
        head = fh.readline().strip()
        if head != HEADER:
            errs.append(f"bad header {head!r}")
        runs, scens = [], []
        for line in fh:
            a, b, _ = line.split(",", 2)
            runs.append(a)
            scens.append(b)
    num = np.loadtxt(csv, delimiter=",", skiprows=1, usecols=range(2, 8))
    runs = np.array(runs)
    scens = np.array(scens)
    t, s, L, V, W, F = num.T
    if not np.all(np.isfinite(num)):
        errs.append("non-finite values")
    if np.any(L <= 0) or np.any(V <= 0):
        errs.append("non-positive load or speed")
    if not set(np.unique(W)) <= {0.0, 1.0}:
        errs.append("wetness not 0/1")
    tpath = csv[:-4] + ".truth.json"
    truth = None
    if not os.path.exists(tpath):
        errs.append("truth file missing")
    else:
        truth = json.load(open(tpath))
        if truth.get("campaign") != name:
            errs.append("truth campaign name mismatch")
    eff = name.split("_", 1)[1].rsplit("_", 1)[0]
    nb = nd = 0
    min_free = np.inf
    per_scen = {}
    # split by run (rows are contiguous per run)
    bounds = np.flatnonzero(runs[1:] != runs[:-1]) + 1
    starts = np.concatenate([[0], bounds])
    ends = np.concatenate([bounds, [len(runs)]])
    seen = set()
    for i0, i1 in zip(starts, ends):
        run, sc = runs[i0], scens[i0]
        if run in seen:
            errs.append(f"{run}: rows not contiguous")
        seen.add(run)
        if np.any(scens[i0:i1] != sc):
            errs.append(f"{run}: several scenarios")
        per_scen.setdefault(sc, []).append(run)
        wet_expected = 1.0 if "wet_" in sc else 0.0
        if np.any(W[i0:i1] != wet_expected):
            errs.append(f"{run}: wetness does not match scenario")
        tt, ss, ff = t[i0:i1], s[i0:i1], F[i0:i1]
        if tt[0] > 0.05 or np.any(np.diff(tt) <= 0):
            errs.append(f"{run}: time does not start near 0 / not increasing")
        base, segs = segments(tt, ss)
        if not segs:
            errs.append(f"{run}: no manoeuvre found")
            continue
        free = [tt[segs[0][0]] - tt[0], tt[-1] - tt[segs[-1][1]]] + \
               [tt[segs[k + 1][0]] - tt[segs[k][1]] for k in range(len(segs) - 1)]
        min_free = min(min_free, min(free))
        if min(free) < 0.8:
            errs.append(f"{run}: free rolling {min(free):.2f} s < 0.8 s")
        kinds = []
        for a, b in segs:
            seg_s = ss[a:b + 1] - base
            pk = seg_s[np.argmax(np.abs(seg_s))]
            if abs(pk) < 0.85:
                errs.append(f"{run}: manoeuvre at {tt[a]:.1f} s reaches only |s|={abs(pk):.2f}")
            deep = np.abs(seg_s) > 0.3
            fmed = np.median(ff[a:b + 1][deep]) if np.any(deep) else 0.0
            if pk < 0:
                nb += 1
                kinds.append("brake")
                if not fmed < 0:
                    errs.append(f"{run}: braking with non-negative force (median {fmed:.0f} N)")
            else:
                nd += 1
                kinds.append("drive")
                if not fmed > 0:
                    errs.append(f"{run}: driving with non-positive force (median {fmed:.0f} N)")
        if truth is not None:
            tr = truth["runs"].get(run)
            if tr is None:
                errs.append(f"{run}: not in truth")
            else:
                ms = tr["manoeuvres"]
                if [m["kind"] for m in ms] != kinds:
                    errs.append(f"{run}: detected {kinds} vs truth {[m['kind'] for m in ms]}")
                gaps = [ms[0]["t_start"]] + [ms[k + 1]["t_start"] - ms[k]["t_end"] for k in range(len(ms) - 1)] \
                    + [tr["duration_s"] - ms[-1]["t_end"]]
                if min(gaps) < 0.8:
                    errs.append(f"{run}: truth free rolling {min(gaps):.2f} s < 0.8 s")
                if not 1 <= len(ms) <= 4:
                    errs.append(f"{run}: {len(ms)} manoeuvres")
        if eff in DRIVE:
            per_scen.setdefault("_drive_" + sc, []).append("drive" in kinds)
    for sc in SCENARIOS:
        r = per_scen.get(sc, [])
        if len(r) != 3:
            errs.append(f"scenario {sc}: {len(r)} runs")
        if eff in DRIVE and not any(per_scen.get("_drive_" + sc, [])):
            errs.append(f"scenario {sc}: no driving run")
    extra = [k for k in per_scen if not k.startswith("_drive_") and k not in SCENARIOS]
    if extra:
        errs.append(f"unexpected scenarios {extra}")
    summ = dict(rows=len(t), runs=len(seen), MB=os.path.getsize(csv) / 1e6, brakings=nb, drivings=nd,
                min_free_s=min_free, effect_form=(truth or {}).get("effect", {}).get("form"))
    return name, summ, errs


def main():
    d = sys.argv[1] if len(sys.argv) > 1 else "out"
    files = sorted(glob.glob(os.path.join(d, "*.csv")))
    if not files:
        print("no CSV files in", d)
        sys.exit(1)
    nbad = 0
    print(f"{'campaign':34s} {'rows':>7s} {'runs':>4s} {'MB':>5s} {'brk':>4s} {'drv':>4s} {'minfree':>7s}  form  status")
    for f in files:
        name, sm, errs = check_campaign(f)
        st = "OK" if not errs else f"FAIL ({len(errs)})"
        nbad += bool(errs)
        print(f"{name:34s} {sm['rows']:7d} {sm['runs']:4d} {sm['MB']:5.1f} {sm['brakings']:4d} {sm['drivings']:4d} "
              f"{sm['min_free_s']:7.2f}  {sm['effect_form']}  {st}")
        for e in errs[:10]:
            print("    -", e)
    print(f"\n{len(files)} campaigns checked, {len(files) - nbad} OK, {nbad} failing")
    sys.exit(1 if nbad else 0)


if __name__ == "__main__":
    main()

"""The diagnosis loop closes on the FMU side: `qualityrail diagnose --augmented`
writes a parameter file with the verdict's effect; the FMU packed from it,
co-simulated with fmpy over the held-out runs of the campaign, reproduces the
reported "after" RMSE, and its forces equal those of `qualityrail eval` on the
same runs (so it also reproduces the gap that crates/cli/tests/diagnose.rs
checks for eval). Effects and seeds as in that Rust test."""

import csv
import json
import subprocess
import time

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from conftest import build_fmu

INPUTS = ("slip", "load", "speed", "wetness")
# Campaign CSV column of each FMU input.
CSV_COLUMNS = {"slip": "slip", "load": "load_N", "speed": "speed_mps", "wetness": "wetness"}


def qualityrail(cli, *args):
    out = subprocess.run([str(cli), *map(str, args)], capture_output=True, text=True)
    assert out.returncode == 0, f"qualityrail {' '.join(map(str, args))}: {out.stderr}"
    return out.stdout


def held_out_rows(campaign, holdout):
    """The campaign's header and the rows of the held-out scenarios, as text."""
    with open(campaign, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        col = header.index("scenario")
        rows = [r for r in reader if r[col] in holdout]
    return header, rows


def runs_of(header, rows):
    """Per run (in file order): sample times, FMU inputs (n x 4) and measured force."""
    idx = {name: header.index(name) for name in header}
    runs = {}
    for r in rows:
        runs.setdefault(r[idx["run"]], []).append(r)
    out = {}
    for name, rs in runs.items():
        t = np.array([float(r[idx["time_s"]]) for r in rs])
        u = np.array([[float(r[idx[CSV_COLUMNS[k]]]) for k in INPUTS] for r in rs])
        f = np.array([float(r[idx["force_N"]]) for r in rs])
        assert np.all(np.diff(t) >= 0.0), f"{name}: samples not in time order"
        out[name] = (t, u, f)
    return out


def cosimulate(fmu, vrs, force_vr, t, u):
    """The force at every sample time, integrated as `qualityrail eval` does
    (crates/diagnosis/src/series.rs `predict`): initial state from sample 0;
    the inputs of sample i-1 held over [t_(i-1), t_i]; the force read after
    the inputs of sample i are set."""
    fmu.setupExperiment(startTime=float(t[0]))
    fmu.enterInitializationMode()
    fmu.setReal(vrs, list(u[0]))
    fmu.exitInitializationMode()
    force = np.empty(t.size)
    (force[0],) = fmu.getReal([force_vr])
    for i in range(1, t.size):
        h = t[i] - t[i - 1]
        if h > 0.0:  # duplicate times: no step, as in eval
            fmu.doStep(float(t[i - 1]), float(h))
        fmu.setReal(vrs, list(u[i]))
        (force[i],) = fmu.getReal([force_vr])
    fmu.reset()
    return force


@pytest.mark.parametrize(
    "effect, seed",
    [("rolling_resistance", 11), ("relaxation_lag", 12), ("sliding_velocity", 13)],
)
def test_fmu_from_augmented_file_reproduces_diagnosis(effect, seed, cli, root, tmp_path):
    clock = {"start": time.perf_counter()}
    campaign = tmp_path / "campaign.csv"
    qualityrail(cli, "rig", "--effect", f"{effect}=1", "--seed", seed, "--out", campaign)
    djson, aug = tmp_path / "d.json", tmp_path / "aug.toml"
    qualityrail(cli, "diagnose", "--data", campaign, "--json", djson, "--augmented", aug)
    d = json.loads(djson.read_text())
    assert d["verdict"] == effect, {k: v for k, v in d.items() if k not in ("candidates", "residual_map")}
    clock["diagnosis"] = time.perf_counter()

    fmu_file = build_fmu(root, aug, tmp_path / "aug.fmu")
    clock["pack"] = time.perf_counter()

    holdout = set(d["holdout"])
    header, rows = held_out_rows(campaign, holdout)
    runs = runs_of(header, rows)
    assert {r[header.index("scenario")] for r in rows} == holdout, "every held-out scenario has data"

    md = read_model_description(str(fmu_file))
    by_name = {v.name: v.valueReference for v in md.modelVariables}
    unzipdir = extract(str(fmu_file), unzipdir=str(tmp_path / "unzip"))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier="QualityRail", instanceName="loop")
    fmu.instantiate()
    vrs = [by_name[n] for n in INPUTS]
    try:
        fmu_force = {name: cosimulate(fmu, vrs, by_name["force"], t, u) for name, (t, u, _) in runs.items()}
    finally:
        fmu.freeInstance()
    clock["fmu"] = time.perf_counter()

    # RMSE of the FMU force against the measured force over all held-out samples.
    model = np.concatenate([fmu_force[name] for name in runs])
    measured = np.concatenate([f for (_, _, f) in runs.values()])
    rmse = float(np.sqrt(np.mean((measured - model) ** 2)))
    rmse_rep = d["rmse_after_n"]
    assert abs(rmse - rmse_rep) < 1e-3 * rmse_rep, f"{effect}: FMU RMSE {rmse} vs reported {rmse_rep}"
    # With the effect the FMU fits the held-out data better than the base model.
    assert rmse < d["rmse_before_n"], (rmse, d["rmse_before_n"])

    # `qualityrail eval` on the same held-out runs (force column renamed measured_N).
    held = tmp_path / "held.csv"
    with open(held, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["measured_N" if c == "force_N" else c for c in header])
        w.writerows(rows)
    evaluated = tmp_path / "eval.csv"
    qualityrail(cli, "eval", "--params", aug, "--input", held, "--output", evaluated)
    eval_force = {}
    with open(evaluated, newline="") as f:
        for r in csv.DictReader(f):
            eval_force.setdefault(r["run"], []).append(float(r["force_N"]))
    assert eval_force.keys() == fmu_force.keys()
    worst_abs, worst_rel = 0.0, 0.0
    for name, a in fmu_force.items():
        b = np.array(eval_force[name])
        assert a.shape == b.shape, name
        diff = np.abs(a - b)
        bad = diff > 1e-9 * np.abs(b) + 1e-6
        assert not bad.any(), (
            f"{effect} {name}: FMU and eval differ at sample {int(np.argmax(bad))}: "
            f"{a[bad][0]} vs {b[bad][0]}"
        )
        worst_abs = max(worst_abs, float(diff.max()))
        worst_rel = max(worst_rel, float(np.max(diff / np.maximum(np.abs(b), 1.0))))
    end = time.perf_counter()
    print(
        f"\n{effect}: {len(runs)} held-out runs, {model.size} samples; FMU RMSE {rmse:.6f} N vs "
        f"reported {rmse_rep:.6f} N (rel {abs(rmse - rmse_rep) / rmse_rep:.2e}); FMU vs eval max "
        f"|diff| {worst_abs:.3e} N, max rel {worst_rel:.3e}; times: rig+diagnose "
        f"{clock['diagnosis'] - clock['start']:.1f} s, pack {clock['pack'] - clock['diagnosis']:.1f} s, "
        f"fmpy {clock['fmu'] - clock['pack']:.1f} s, rest {end - clock['fmu']:.1f} s"
    )

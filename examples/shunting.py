"""How many wagons can a road-rail vehicle start and haul? An fmpy co-simulation of a
Müller Bergmann GT starting a train of Tagnpps wagons on gradients of 0-3 %, on a dry and
on a wet rail, with the QualityRail FMU as the tyre of each driven road axle.

    python examples/shunting.py [target/fmu/QualityRail.fmu] [--out out] [--wagons both]
    python examples/shunting.py FMU --params-dir DIR [--scheduler ADDRESS | --workers N | --serial]

With --params-dir (a folder of parameter sets, .ssv or .toml, e.g. from `qualityrail fit
--samples`), the table is run once per set on dask.distributed (a local cluster of
--workers processes, or the cluster at --scheduler) and reported as the 5th / 50th / 95th
percentile of the wagon count over the sets, with OUT/shunting_capacity_bands.csv and
OUT/shunting_capacity_bands.png; sets that fail validation are listed and skipped
(examples/shunting_sweep.py, examples/ssv_params.py).

Prints the capacity table (the largest number of wagons that the vehicle starts from
standstill and accelerates to 5 km/h within 60 s), writes it to OUT/shunting_capacity.csv,
and draws OUT/shunting_capacity.png and OUT/shunting_time_histories.png (speed, slip, tyre
forces, wheel loads and drawbar force of the limiting trains at --plot-gradient): about
160 co-simulations, some 6 s on an idle two-core machine (two worker processes, each with
its own FMU instances). The physics and the co-simulation loop are in
examples/shunting_model.py.

ALL NUMBERS ARE ASSUMED. The tyre parameters packed in the FMU are the bundled synthetic
defaults (data/default.toml), not measurements; the vehicle, wagon, resistance, drivetrain
and controller values below are plausible assumptions, not data of a real vehicle.

Assumptions
-----------
Vehicle (Müller Bergmann GT): 10,946 kg gross (the paper); 70 % of the weight on the two
  driven road axles, 30 % on the rail guide wheels (the paper). Static wheel load
  0.7 * 10,946 kg * g / 4 = 18.8 kN on average, the paper's 18.5 kN test load, split
  45 / 55 front / rear (the paper's main-body mass per road axle, 4447 / 5453 kg). Assumed: the guide
  wheels are hydraulically pre-loaded, so their load stays constant and the road axles
  react the whole pitch moment; road wheelbase 2.0 m; drawbar 1.025 m above the rail head
  (within the UIC coupling height of 0.94-1.065 m); centre of gravity 1.2 m; tyre rolling
  radius 0.49 m (10R22.5); rotational inertia 40 kg m^2 per axle (two wheels and the
  reflected drivetrain); rolling resistance 0.005 of the road-wheel load (tyre on steel)
  and 0.002 of the guide-wheel load. All four road wheels drive; in 1-D the left and right
  tyres of an axle are identical, so each axle is one FMU instance whose tyre force counts
  twice.
Weight transfer: the drawbar pull at its height, the vehicle's inertia and its downhill
  weight component at the centre of gravity pitch it nose-up; the rear axle gains and the
  front axle loses dN = (F_drawbar * 1.025 m + m_v (a + g sin theta) * 1.2 m) / 2.0 m
  (front load floored at 0). The wheelbase is chosen so that at the dry adhesion limit on
  level track the rear wheel carries about 30 kN, the paper's other test load (30.5 kN):
  that transfer is why the tyre was tested at 18.5 and 30.5 kN. The loads use the drawbar
  force and acceleration of the previous communication step (one step of lag).
Drivetrain: a torque limit of 20 kN m per axle at the wheels (41 kN of tractive effort per
  axle); below 5 km/h an engine of 90 kW or more does not limit, so no power limit is
  modelled. On these defaults it is the adhesion, not the torque, that limits.
Traction controller, per axle: PI action on the measured slip error, T = T_I + Kp (s* - s),
  dT_I/dt = Ki (s* - s), Kp = 3 kN m and Ki = 90 kN m/s per unit slip, with torque rates of +20 / -60 kN m/s, clamped to
  [0, torque limit] (the clamp is the anti-windup). The target s* is 90 % of the peak slip
  x1 that the FMU outputs for the current load and speed: the controller stands in for an
  adhesion-slope estimator that keeps the tyre just below its peak, on dry and wet rail.
Start: the brakes are released at t = 0 with the drive torque already holding the downhill
  pull of the combination (a hill-start aid), shared in proportion to the axle loads.
Wagons (Tagnpps, four axles): 23,500 kg empty. Laden: 90,000 kg, i.e. 22.5 t per axle
  (line category D, the usual limit for these wagons; 66.5 t of payload, about a 100 m^3
  hopper of grain at 0.7 t/m^3). A rotating-mass allowance of 1,800 kg per wagon (four
  wheelsets of ~450 kg equivalent mass each) adds to the inertia, not to the weight.
Running resistance of a wagon: the Davis (1926) formula for freight cars,
  R = 1.3 + 29/w + 0.045 V [lbf per short ton], w short tons per axle, V mph, i.e. 2.9 N/kN
  empty and 1.2 N/kN laden at standstill; the air term is below 1 % under 5 km/h and left
  out. Breakaway: an extra 1.5 N/kN at V = 0 (assumed, roller bearings), fading as
  exp(-V / 0.1 m/s). Resistances oppose the motion through tanh(V / 0.01 m/s), the usual
  regularisation of Coulomb friction at V = 0 (a train held below breakaway creeps at
  under 1 cm/s instead of sticking). Gradient resistance m g sin(theta) for every mass,
  uphill in the direction of travel; straight track (no curve resistance).
Train: one rigid body with the vehicle (taut screw couplings, no slack): at walking pace
  the coupler oscillations (~1-2 Hz) carry no energy that matters, and the rigid train is
  the conservative case for the start (slack lets wagons start one at a time). The drawbar
  force is what the rigid train needs: N (m_w + m_rot) a + R_train + N m_w g sin(theta).
Low speed: the FMU runs in its kinematic mode (slip_source = 1, rolling_radius = 0.49 m):
  it gets the wheel speed omega and V and computes the slip itself, with a transient-slip
  (relaxation length 0.15 m) state and low-speed damping that stay well defined through
  V = 0 and omega = 0, so the wagons start from rest on the FMU's own low-speed handling.
  The FMU evaluates its surfaces at 0.5 m/s below 0.5 m/s. The wheel spin is integrated
  linearly implicitly with the FMU's directional derivative dF/d(wheel_speed) as the
  Jacobian; the vehicle moves by explicit Euler with exactly the FMU's forces, so the force
  balance holds step by step.
Criterion: a count passes if the train reaches 5 km/h within 60 s of the brake release
  (a mean acceleration of at least 0.023 m/s^2) without rolling back 0.5 m. The capacity
  is found by bisection between 0 (the vehicle alone) and a count that must fail (the
  smallest resistance and the required mean acceleration against mu = 1 on the whole
  road-axle load). Communication step 5 ms (capacities and times agree with 1 ms).
"""

from __future__ import annotations

import argparse
import csv
import os
import sys
import time
from dataclasses import replace

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import shunting_model as sm  # noqa: E402

GRADIENTS_PERCENT = (0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0)
CONDITIONS = (("dry", 0.0), ("wet", 1.0))
WAGON_KINDS = {"empty": sm.EMPTY, "laden": sm.LADEN}


def build_cases(kinds, gradients, base: sm.Run) -> list[sm.Run]:
    return [replace(base, wagon=WAGON_KINDS[k], wetness=w, gradient=g / 100.0)
            for k in kinds for _, w in CONDITIONS for g in gradients]


def table_markdown(kinds, gradients, caps: dict) -> str:
    head = ["gradient"] + [f"{c} {k} (t to 5 km/h)" for k in kinds for c, _ in CONDITIONS]
    lines = ["| " + " | ".join(head) + " |", "|" + "---:|" * len(head)]
    for g in gradients:
        row = [f"{g:.1f} %"]
        for k in kinds:
            for c, _ in CONDITIONS:
                cap = caps[(k, c, g)]
                row.append(f"{cap.wagons} ({cap.time_s:.0f} s)" if cap.wagons > 0 else "0 (-)")
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)


def write_csv(path, kinds, gradients, caps: dict) -> None:
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["wagons", "rail", "gradient_percent", "wagon_mass_kg", "max_wagons", "time_to_target_s", "train_mass_t"])
        for k in kinds:
            for c, _ in CONDITIONS:
                for g in gradients:
                    cap = caps[(k, c, g)]
                    w.writerow([k, c, g, cap.run.wagon.mass_kg, cap.wagons,
                                f"{cap.time_s:.3f}" if cap.wagons > 0 else "",
                                f"{cap.wagons * cap.run.wagon.mass_kg / 1000:.1f}"])


def plot_capacity(path, kinds, gradients, caps: dict) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.2))
    styles = {("empty", "dry"): "C0-o", ("empty", "wet"): "C0--s", ("laden", "dry"): "C3-o", ("laden", "wet"): "C3--s"}
    for k in kinds:
        for c, _ in CONDITIONS:
            ax.plot(gradients, [caps[(k, c, g)].wagons for g in gradients], styles[(k, c)],
                    label=f"{k} ({WAGON_KINDS[k].mass_kg / 1000:.1f} t), {c} rail")
    ax.set_xlabel("gradient (%)")
    ax.set_ylabel("max. wagons to 5 km/h in 60 s")
    ax.set_title("Müller Bergmann GT hauling Tagnpps wagons (ASSUMED parameters)", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.set_ylim(bottom=0)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_time_histories(path, runs) -> None:
    """runs: list of (title, Result at the capacity, Result of one wagon more)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = 5
    fig, axes = plt.subplots(rows, len(runs), figsize=(6.2 * len(runs), 12), sharex="col", squeeze=False)
    for col, (title, ok, more) in enumerate(runs):
        h, hm = ok.history, more.history
        t = h["t"]
        ax = axes[0][col]
        ax.plot(t, h["v"] * 3.6, "k", label=f"{ok.run.wagons} wagons")
        ax.plot(hm["t"], hm["v"] * 3.6, "0.55", ls="--", label=f"{more.run.wagons} wagons ({more.reason})")
        ax.axhline(ok.run.target_speed_mps * 3.6, color="C2", lw=0.8, ls=":", label="5 km/h")
        ax.set_ylabel("speed (km/h)")
        ax.set_title(title, fontsize=10)
        ax.legend(loc="lower right", fontsize=8)
        ax = axes[1][col]
        ax.plot(t, h["slip_front"], "C0", label="front axle")
        ax.plot(t, h["slip_rear"], "C3", label="rear axle")
        ax.plot(t, h["target_front"], "C0", ls=":", lw=0.9, label="target 0.9·x1 (front)")
        ax.plot(t, h["target_rear"], "C3", ls=":", lw=0.9, label="target 0.9·x1 (rear)")
        ax.set_ylabel("slip (1)")
        ax.set_ylim(0.0, max(0.3, 1.1 * max(h["target_front"].max(), h["target_rear"].max())))
        ax.legend(loc="upper right", fontsize=8)
        ax = axes[2][col]
        total = h["force_front"] + h["force_rear"]
        ax.plot(t, h["force_front"] / 1e3, "C0", label="front axle (2 tyres)")
        ax.plot(t, h["force_rear"] / 1e3, "C3", label="rear axle (2 tyres)")
        ax.plot(t, total / 1e3, "k", label="sum")
        ax.plot(t, (h["resist_vehicle"] + h["resist_train"] + h["gravity"]) / 1e3, "0.5", ls="--",
                label="resistances + gradient")
        ax.set_ylabel("tyre force (kN)")
        ax.legend(loc="center right", fontsize=8)
        ax = axes[3][col]
        ax.plot(t, h["load_front"] / 1e3, "C0", label="front wheel")
        ax.plot(t, h["load_rear"] / 1e3, "C3", label="rear wheel")
        for ref in (18.5, 30.5):
            ax.axhline(ref, color="0.6", lw=0.8, ls=":")
        ax.text(0.4 * t[-1], 30.5, "30.5 kN", ha="center", va="bottom", fontsize=7, color="0.4")
        ax.text(0.4 * t[-1], 18.5, "18.5 kN (the paper's test loads)", ha="center", va="bottom", fontsize=7, color="0.4")
        ax.set_ylabel("wheel load (kN)")
        ax.set_ylim(0.0, 35.0)
        ax.legend(loc="lower right", fontsize=8)
        ax = axes[4][col]
        ax.plot(t, h["drawbar"] / 1e3, "k")
        ax.set_ylabel("drawbar force (kN)")
        ax.set_xlabel("time (s)")
        for r in range(rows):
            axes[r][col].grid(True, alpha=0.3)
    fig.suptitle("Starting the limiting train: QualityRail FMU per road axle (ASSUMED, synthetic parameters)", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def run_bands(args, kinds, gradients, base) -> int:
    """--params-dir: the capacity table per parameter set on Dask, as percentile bands."""
    import shunting_sweep as sw
    start = time.perf_counter()
    sets, rejected = sw.load_sets(args.params_dir, args.fmu, args.cli)
    for r in rejected:
        print(f"skipped {r.path}: {r.reason}")
    if not sets:
        print(f"{args.params_dir}: no usable parameter set")
        return 1
    cases = build_cases(kinds, gradients, base)
    if args.serial:
        counts, sims = sw.serial_sweep(args.fmu, sets, cases)
        where = "serially in this process"
    else:
        from distributed import Client, LocalCluster
        if args.scheduler:
            client, cluster = Client(args.scheduler), None
        else:
            cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None)
            client = Client(cluster)
        try:
            workers = len(client.scheduler_info()["workers"])
            where = f"on Dask ({args.scheduler or 'local cluster'}, {workers} workers)"
            counts, sims = sw.dask_sweep(args.fmu, sets, cases, client)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    seconds = time.perf_counter() - start
    band = sw.bands(counts)
    idx = {}
    for j, case in enumerate(cases):
        cond = "dry" if case.wetness == 0.0 else "wet"
        kind = "empty" if case.wagon == sm.EMPTY else "laden"
        idx[(kind, cond, round(case.gradient * 100.0, 6))] = j
    print(f"\nWagons started and accelerated to 5 km/h over {len(sets)} parameter sets "
          f"({len(rejected)} skipped): 5th / 50th / 95th percentile")
    head = ["gradient"] + [f"{c} {k}" for k in kinds for c, _ in CONDITIONS]
    lines = ["| " + " | ".join(head) + " |", "|" + "---:|" * len(head)]
    for g in gradients:
        row = [f"{g:.1f} %"]
        for k in kinds:
            for c, _ in CONDITIONS:
                p5, p50, p95 = band[:, idx[(k, c, round(g, 6))]]
                row.append(f"{p5} / {p50} / {p95}")
        lines.append("| " + " | ".join(row) + " |")
    print("\n".join(lines))
    print(f"\n{sims} co-simulations {where} in {seconds:.1f} s ({sims / seconds:.1f} per second)")
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "shunting_capacity_bands.csv")
    with open(path + ".tmp", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["wagons", "rail", "gradient_percent", "sets", "p5", "p50", "p95"])
        for k in kinds:
            for c, _ in CONDITIONS:
                for g in gradients:
                    w.writerow([k, c, g, len(sets), *band[:, idx[(k, c, round(g, 6))]]])
    os.replace(path + ".tmp", path)
    if not args.no_plots:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(7, 4.2))
        colours = {"empty": "C0", "laden": "C3"}
        for k in kinds:
            for c, _ in CONDITIONS:
                b = np.array([band[:, idx[(k, c, round(g, 6))]] for g in gradients]).T
                ls = "-" if c == "dry" else "--"
                ax.fill_between(gradients, b[0], b[2], color=colours[k], alpha=0.15 if c == "dry" else 0.3, lw=0)
                ax.plot(gradients, b[1], color=colours[k], ls=ls, marker="o" if c == "dry" else "s",
                        label=f"{k}, {c} rail: median, 5-95 % band")
        ax.set_xlabel("gradient (%)")
        ax.set_ylabel("max. wagons to 5 km/h in 60 s")
        ax.set_title(f"Capacity over {len(sets)} fitted parameter sets (synthetic rig data, ASSUMED vehicle)", fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.set_ylim(bottom=0)
        ax.legend(fontsize=8)
        fig.tight_layout()
        png = os.path.join(args.out, "shunting_capacity_bands.png")
        fig.savefig(png + ".tmp.png", dpi=110)
        plt.close(fig)
        os.replace(png + ".tmp.png", png)
        print(f"plot: {png}")
    print(f"table: {path}")
    return 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("fmu", nargs="?", default="target/fmu/QualityRail.fmu")
    p.add_argument("--out", default="out", help="folder for the PNG plots and the CSV table (default out)")
    p.add_argument("--wagons", choices=("empty", "laden", "both"), default="both")
    p.add_argument("--gradients", default=",".join(f"{g:g}" for g in GRADIENTS_PERCENT), help="percent, comma-separated")
    p.add_argument("--time-limit", type=float, default=60.0, help="s to reach 5 km/h (default 60)")
    p.add_argument("--dt", type=float, default=0.005, help="communication step, s (default 0.005)")
    p.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1))
    p.add_argument("--plot-gradient", type=float, default=1.0, help="percent; the time histories are drawn there")
    p.add_argument("--no-plots", action="store_true")
    p.add_argument("--params-dir", help="folder of parameter sets (.ssv, .toml): percentile bands over them")
    p.add_argument("--scheduler", help="with --params-dir: address of a running Dask scheduler (default: a local cluster)")
    p.add_argument("--serial", action="store_true", help="with --params-dir: no Dask, one process")
    p.add_argument("--cli", help="qualityrail binary for .toml sets (default $CARGO_TARGET_DIR/release/qualityrail)")
    args = p.parse_args(argv)

    start = time.perf_counter()
    kinds = ("empty", "laden") if args.wagons == "both" else (args.wagons,)
    gradients = tuple(float(g) for g in args.gradients.split(","))
    base = sm.Run(time_limit_s=args.time_limit, dt=args.dt)
    md = sm.read_model_description(args.fmu)
    print(f"{md.modelName}  GUID {md.guid}")
    print("ASSUMED, synthetic parameters throughout (tyre: the FMU's packed defaults; vehicle, wagons,")
    print("resistances, drivetrain: see the docstring): a demonstration, not a rating of a real vehicle.")
    print(f"Müller Bergmann GT {base.vehicle.mass_kg:,.0f} kg, {base.vehicle.road_share:.0%} on two driven road axles "
          f"(one FMU instance each); Tagnpps {sm.EMPTY.mass_kg:,.0f} kg empty / {sm.LADEN.mass_kg:,.0f} kg laden.")
    print(f"Criterion: start from standstill and reach {base.target_speed_mps * 3.6:.0f} km/h within "
          f"{args.time_limit:g} s; dt = {args.dt * 1e3:g} ms; {args.workers} worker(s).")

    if args.params_dir:
        return run_bands(args, kinds, gradients, base)
    cases = build_cases(kinds, gradients, base)
    results = sm.capacities(args.fmu, cases, workers=args.workers)
    caps = {}
    for case, cap in zip(cases, results):
        cond = "dry" if case.wetness == 0.0 else "wet"
        kind = "empty" if case.wagon == sm.EMPTY else "laden"
        caps[(kind, cond, round(case.gradient * 100.0, 6))] = cap
    caps = {(k, c, g): caps[(k, c, round(g, 6))] for k in kinds for c, _ in CONDITIONS for g in gradients}
    sims = sum(len(c.tried) for c in results)
    print()
    print("Maximum number of wagons started and accelerated to 5 km/h (time to reach it):")
    print(table_markdown(kinds, gradients, caps))
    print(f"\n{sims} co-simulations in {time.perf_counter() - start:.1f} s")

    os.makedirs(args.out, exist_ok=True)
    write_csv(os.path.join(args.out, "shunting_capacity.csv"), kinds, gradients, caps)
    if not args.no_plots:
        g = args.plot_gradient
        if all((kinds[0], c, g) in caps for c, _ in CONDITIONS):
            runs = []
            with sm.Rig(args.fmu) as rig:
                for c, _ in CONDITIONS:
                    cap = caps[(kinds[0], c, g)]
                    ok = rig.simulate(cap.run, record=True)
                    more = rig.simulate(replace(cap.run, wagons=cap.wagons + 1), record=True)
                    runs.append((f"{c} rail, {g:g} % gradient, {kinds[0]} wagons: {cap.wagons} start, "
                                 f"{cap.wagons + 1} do not", ok, more))
            plot_time_histories(os.path.join(args.out, "shunting_time_histories.png"), runs)
            print(f"plot: {args.out}/shunting_time_histories.png")
        else:
            print(f"(no time histories: {g:g} % is not among the gradients)")
        plot_capacity(os.path.join(args.out, "shunting_capacity.png"), kinds, gradients, caps)
        print(f"plot: {args.out}/shunting_capacity.png")
    print(f"table: {args.out}/shunting_capacity.csv; total {time.perf_counter() - start:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())

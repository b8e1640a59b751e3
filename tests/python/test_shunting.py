"""The shunting example (examples/shunting.py, examples/shunting_model.py) in a short
version: the physics of the co-simulation (force balance, weight transfer, the FMU's
kinematic mode through the standstill start, tyre forces really from the FMU) and the trends of the capacity table
(wet below dry, falling with gradient)."""

import math
import pathlib
import sys

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples"
sys.path.insert(0, str(EXAMPLES))

import shunting  # noqa: E402
import shunting_model as sm  # noqa: E402

G = 9.80665


@pytest.fixture(scope="module")
def rig(fmu_path):
    with sm.Rig(str(fmu_path)) as r:
        yield r


@pytest.fixture(scope="module")
def uphill_start(rig):
    """A dry start with 6 empty wagons up 1 %, recorded: long enough to exercise the
    standstill, the slip controller near the peak and the weight transfer."""
    run = sm.Run(wagons=6, gradient=0.01, wetness=0.0, time_limit_s=40.0)
    res = rig.simulate(run, record=True)
    assert res.success, res.reason
    return res


def davis_N_per_kN(mass_kg, axles, v_mps):
    """Written out again here (not taken from the module): Davis (1926), lbf per short
    ton with w in short tons per axle and V in mph; 1 lbf/short ton = 0.5 N/kN."""
    w = mass_kg / 907.18474 / axles
    lbf_per_ton = 1.3 + 29.0 / w + 0.045 * abs(v_mps) / 0.44704
    return lbf_per_ton * 4.4482216 / (907.18474 * G) * 1e3


def test_force_balance_holds_every_step(uphill_start):
    """Sum of the tyre forces (the FMU's outputs) = resistances + gradient + inertia.

    The resistances are recomputed from the documented formulas and the inertia from
    finite differences of the recorded speed. The master applies each step's FMU forces
    over that step (explicit Euler in V), so the balance must hold to rounding (it does
    to ~4e-9 N). The tolerance, 0.5 N, is 1e-5 of the ~45 kN of traction, far above the
    rounding of sums of this size, and far below every modelled term, the smallest being
    the guide wheels' rolling resistance (0.002 x 30 % x 107 kN = 64 N; the wagons'
    rotating-mass inertia is ~1.6 kN, the vehicle's rolling resistance 440 N): leaving
    out or mis-signing any term fails the test."""
    res = uphill_start
    h, run = res.history, res.run
    veh, w = run.vehicle, run.wagon
    theta = math.atan(run.gradient)
    v = h["v"]
    accel = np.diff(v) / run.dt
    vv = v[:-1]
    tanh = np.tanh(vv / run.v_creep_mps)
    wag_weight = run.wagons * w.mass_kg * G * math.cos(theta)
    specific = np.array([davis_N_per_kN(w.mass_kg, w.axles, x) for x in vv]) \
        + w.breakaway_N_per_kN * np.exp(-np.abs(vv) / w.breakaway_fade_mps)
    r_train = wag_weight * specific * 1e-3 * tanh
    r_vehicle = veh.mass_kg * G * math.cos(theta) * (veh.rr_road * 0.7 + veh.rr_guide * 0.3) * tanh
    gravity = (veh.mass_kg + run.wagons * w.mass_kg) * G * math.sin(theta)
    inertia = (veh.mass_kg + run.wagons * (w.mass_kg + w.rot_mass_kg)) * accel
    tyres = (h["force_front"] + h["force_rear"])[:-1]
    residual = tyres - (r_train + r_vehicle + gravity + inertia)
    assert np.max(np.abs(residual)) < 0.5, np.max(np.abs(residual))
    # The terms are all there and of the expected size.
    assert tyres.max() > 40e3 and r_vehicle.max() > 400.0 and r_train.max() > 3e3
    # The vehicle on its own: traction = drawbar + its resistances + its inertia.
    vehicle_side = h["drawbar"][:-1] + r_vehicle + veh.mass_kg * (G * math.sin(theta) + accel)
    assert np.max(np.abs(tyres - vehicle_side)) < 0.5
    # The recorded resistances are those recomputed here.
    assert np.allclose(h["resist_train"][:-1], r_train, rtol=1e-12, atol=1e-6)


def test_weight_transfer_moves_load_from_front_to_rear(uphill_start):
    res = uphill_start
    h, run = res.history, res.run
    veh = run.vehicle
    theta = math.atan(run.gradient)
    road_wheel = veh.road_share * veh.mass_kg * G * math.cos(theta) / 4.0
    # The road load per wheel is constant; the transfer uses the previous step's values.
    assert np.allclose(h["load_front"] + h["load_rear"], 2.0 * road_wheel, rtol=1e-12)
    moment = h["drawbar"][:-1] * veh.drawbar_height_m \
        + veh.mass_kg * (h["a"][:-1] + G * math.sin(theta)) * veh.cg_height_m
    # Static split 45 / 55 (the paper's 4447 / 5453 kg per road axle), then the transfer.
    front_share = 4447.0 / (4447.0 + 5453.0)
    static = 2.0 * road_wheel * (1.0 - 2.0 * front_share)
    assert np.allclose(h["load_rear"][1:] - h["load_front"][1:], static + moment / veh.wheelbase_m,
                       rtol=1e-9, atol=1e-6)
    # Static 18.8 kN per wheel on average (the paper's 18.5 kN), 16.9 / 20.7 kN front / rear;
    # under the pull at the dry limit the rear wheel passes the paper's 30.5 kN.
    assert road_wheel == pytest.approx(18.8e3, rel=0.01)
    assert 30e3 < h["load_rear"][-1] < 34e3
    assert h["load_front"][-1] < 10e3


def test_standstill_start_is_regular(uphill_start):
    """The FMU's kinematic mode computes the slip from omega and V through the standstill:
    finite from V = 0, and once |V| >= 1 m/s the transient slip it used is ISO 8855's
    (omega R - V)/|V| (to the small lag of a 0.15 m relaxation length)."""
    res = uphill_start
    h, run = res.history, res.run
    R = run.vehicle.wheel_radius_m
    assert h["v"][0] == 0.0 and h["omega_rear"][0] == 0.0
    for axle in ("front", "rear"):
        slip = h[f"slip_{axle}"]
        assert np.all(np.isfinite(slip))
        fast = np.abs(h["v"]) >= 1.0
        assert fast.sum() > 100
        kinematic = (h[f"omega_{axle}"] * R - h["v"]) / np.maximum(np.abs(h["v"]), 1e-9)
        assert np.allclose(slip[fast], kinematic[fast], atol=2e-3), np.max(np.abs(slip - kinematic)[fast])
        # Driving: positive slip; the controller's measured slip, (omega R - V) over
        # max(|V|, 0.3 m/s), held at its target after the start (no hunting).
        late = h["t"] > 3.0
        assert np.all(slip[late] > 0.0)
        measured = (h[f"omega_{axle}"] * R - h["v"]) / np.maximum(np.abs(h["v"]), run.v_sensor_mps)
        assert np.allclose(measured[late], h[f"target_{axle}"][late], atol=0.005)
    assert h["x"].min() > -0.01  # no rollback to speak of at the release


def test_start_has_no_chatter(uphill_start):
    """The drive torque never reverses, so neither may the tyre forces: no step of the start
    from rest shows a sign flip (the low-speed handling is the FMU's own), and no force
    exceeds the friction limit of its load."""
    h = uphill_start.history
    for axle in ("front", "rear"):
        f = h[f"force_{axle}"]
        assert np.all(h[f"torque_{axle}"] >= 0.0)
        assert np.all(f >= 0.0), f.min()
        assert np.all(f[1:] > 0.0)
        # Friction limit of the default dry set: y2 <= 0.7 at any load and speed here.
        assert np.all(f <= 2.0 * 0.7 * h[f"load_{axle}"])
        # Smooth through the release: no step-to-step jumps beyond the torque's own rate.
        # After the release (the hold torque acts at once on a tyre that carries no force
        # yet; its deformation catches up within ~20 ms), no step-to-step jump over 500 N.
        assert np.max(np.abs(np.diff(f[5: int(1.0 / uphill_start.run.dt)]))) < 500.0


def test_tyre_forces_are_the_fmus(uphill_start, fmu_path, tmp_path):
    """A separate instance of the FMU in its slip mode, fed the slip the kinematic mode
    used, gives the recorded force bit for bit."""
    h = uphill_start.history
    md = read_model_description(str(fmu_path))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(fmu_path), unzipdir=str(tmp_path / "u")),
                    modelIdentifier="QualityRail", instanceName="check")
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    for k, n in enumerate((1, 50, 400, len(h["t"]) - 1)):
        fmu.setReal([vr["slip"], vr["load"], vr["speed"], vr["wetness"]],
                    [h["slip_rear"][n], h["load_rear"][n], h["v"][n], 0.0])
        fmu.doStep(k * 0.005, 0.005)
        assert 2.0 * fmu.getReal([vr["force"]])[0] == h["force_rear"][n]
    fmu.terminate()
    fmu.freeInstance()


@pytest.fixture(scope="module")
def short_table(fmu_path):
    """The capacity table in a short version: empty wagons, three gradients, 20 s."""
    base = sm.Run(time_limit_s=20.0)
    cases = shunting.build_cases(("empty",), (0.0, 1.5, 3.0), base)
    caps = sm.capacities(str(fmu_path), cases, workers=2)
    return {(c.wetness, round(c.gradient * 100, 6)): cap for c, cap in zip(cases, caps)}


def test_wet_capacity_is_lower_than_dry(short_table):
    for g in (0.0, 1.5, 3.0):
        dry, wet = short_table[(0.0, g)], short_table[(1.0, g)]
        assert wet.wagons <= dry.wagons
        if wet.wagons == dry.wagons:  # a tie: the wet train of that count is the slower one
            assert wet.time_s > dry.time_s
    assert short_table[(1.0, 0.0)].wagons < short_table[(0.0, 0.0)].wagons


def test_capacity_falls_with_gradient(short_table):
    for wet in (0.0, 1.0):
        counts = [short_table[(wet, g)].wagons for g in (0.0, 1.5, 3.0)]
        assert counts[0] > counts[1] > counts[2] >= 1, counts


def test_capacity_is_bracketed(short_table):
    """The bisection's answer passes and one more wagon fails."""
    for cap in short_table.values():
        assert cap.tried[cap.wagons].success
        assert not cap.tried[cap.wagons + 1].success


def test_example_writes_table_and_plots(fmu_path, tmp_path, capsys):
    rc = shunting.main([str(fmu_path), "--out", str(tmp_path), "--wagons", "laden", "--gradients", "0,1",
                        "--time-limit", "15", "--plot-gradient", "1"])
    assert rc == 0
    out = capsys.readouterr().out
    assert "ASSUMED" in out and "| 1.0 % |" in out
    for name in ("shunting_capacity.csv", "shunting_capacity.png", "shunting_time_histories.png"):
        assert (tmp_path / name).stat().st_size > 0
    rows = (tmp_path / "shunting_capacity.csv").read_text().splitlines()
    assert len(rows) == 1 + 2 * 2

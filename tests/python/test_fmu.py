"""The packed FMU, loaded back with fmpy: schema validation, agreement with
`qualityrail eval`, FMU state handling, and misuse."""

import csv
import math
import pathlib
import re
import shutil
import subprocess

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from conftest import build_fmu

INPUTS = ("slip", "load", "speed", "wetness")
OUTPUTS = ("force", "mu", "slip_stiffness", "x1", "y1", "y2", "x0")
CSV_COLUMNS = {"slip": "slip", "load": "load_N", "speed": "speed_mps", "wetness": "wetness"}


def input_table(n=401, dt=0.005):
    """A braking from free rolling to lock and back, with load, speed and
    wetness varying (synthetic test signal)."""
    t = np.arange(n) * dt
    phase = t / t[-1]
    rows = np.zeros(n, dtype=[("time", np.float64)] + [(name, np.float64) for name in INPUTS])
    rows["time"] = t
    rows["slip"] = -np.sin(np.pi * phase) ** 2 * 1.1  # passes lock and |s| > 1
    rows["load"] = 25500.0 + 6000.0 * np.sin(2 * np.pi * phase)
    rows["speed"] = 2.3333 + 1.5 * np.cos(3 * np.pi * phase)
    rows["wetness"] = np.clip(1.5 * phase - 0.25, 0.0, 1.0)
    return rows


def run_eval(cli, params, rows, tmp_path, with_time):
    """`qualityrail eval` on the same table; returns force_N per row."""
    src = tmp_path / "in.csv"
    dst = tmp_path / "out.csv"
    with open(src, "w", newline="") as f:
        w = csv.writer(f)
        head = (["run", "time_s"] if with_time else []) + [CSV_COLUMNS[n] for n in INPUTS]
        w.writerow(head)
        for r in rows:
            vals = [repr(float(r[n])) for n in INPUTS]
            w.writerow((["1", repr(float(r["time"]))] if with_time else []) + vals)
    subprocess.run([str(cli), "eval", "--params", str(params), "--input", str(src), "--output", str(dst)], check=True)
    with open(dst, newline="") as f:
        return np.array([float(r["force_N"]) for r in csv.DictReader(f)])


def simulate(fmu, rows):
    dt = rows["time"][1] - rows["time"][0]
    return simulate_fmu(
        str(fmu), start_time=0.0, stop_time=float(rows["time"][-1]), step_size=dt, output_interval=dt,
        input=rows, output=list(OUTPUTS),
    )


def assert_close_rel(a, b, rtol=1e-9):
    scale = max(np.max(np.abs(a)), np.max(np.abs(b)), 1.0)
    err = np.max(np.abs(a - b)) / scale
    assert err <= rtol, f"max relative difference {err:.3e} > {rtol:.0e}"


def test_fmpy_validate_reports_no_problem(fmu_path):
    problems = validate_fmu(str(fmu_path))
    assert problems == [], problems


def test_model_description_basics(fmu_path):
    md = read_model_description(str(fmu_path))
    assert md.fmiVersion == "2.0"
    assert md.coSimulation.modelIdentifier == "QualityRail"
    assert re.fullmatch(r"\{[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}\}", md.guid)
    by_name = {v.name: v for v in md.modelVariables}
    for name in INPUTS:
        assert by_name[name].causality == "input"
    for name in OUTPUTS:
        assert by_name[name].causality == "output"
    assert by_name["force"].unit == "N" and by_name["force"].declaredType is None
    params = [v for v in md.modelVariables if v.causality == "parameter"]
    assert len(params) > 20, "every model coefficient is a parameter"


def test_steady_state_simulation_matches_cli_eval(fmu_path, cli, root, tmp_path):
    """Co-simulation samples outputs after fmi2DoStep(t_k-1 -> t_k), before the
    inputs of t_k are applied: with no relaxation the force at t_k is the
    steady force of the inputs at t_k-1 (at t_0, of the inputs at t_0)."""
    rows = input_table()
    result = simulate(fmu_path, rows)
    expected = run_eval(cli, root / "data" / "default.toml", rows, tmp_path, with_time=False)
    assert np.allclose(result["time"], rows["time"], rtol=0, atol=1e-12)
    shifted = np.concatenate([expected[:1], expected[:-1]])
    assert_close_rel(result["force"], shifted)
    # The signal really exercises the curve: braking up to lock.
    assert result["force"].min() < -0.5 * 25500.0


def test_relaxation_simulation_matches_cli_eval(cli, root, tmp_path):
    """With a relaxation length the force is a state: the FMU and `eval` with
    run/time_s integrate the same lag with the inputs held over each step."""
    text = (root / "data" / "default.toml").read_text()
    text, n = re.subn(r"(?m)^(relaxation_length_m\s*=\s*)[-0-9.eE+]+", r"\g<1>0.35", text)
    assert n == 1
    params = tmp_path / "relax.toml"
    params.write_text(text)
    fmu = build_fmu(root, params, tmp_path / "relax.fmu")
    rows = input_table()
    result = simulate(fmu, rows)
    expected = run_eval(cli, params, rows, tmp_path, with_time=True)
    assert_close_rel(result["force"], expected)
    steady = run_eval(cli, params, rows, tmp_path, with_time=False)
    assert np.max(np.abs(expected - steady)) > 100.0, "the lag must be visible in this signal"


def start(fmu_path, tmp_path, name="inst", guid=None):
    md = read_model_description(str(fmu_path))
    unzipdir = extract(str(fmu_path), unzipdir=str(tmp_path / f"unzip-{name}"))
    fmu = FMU2Slave(guid=guid or md.guid, unzipDirectory=unzipdir, modelIdentifier="QualityRail", instanceName=name)
    return md, fmu


def init(fmu, md, inputs=(-0.1, 25500.0, 2.3, 0.0)):
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal(vrs(md, INPUTS), list(inputs))
    fmu.exitInitializationMode()


def vrs(md, names):
    by_name = {v.name: v.valueReference for v in md.modelVariables}
    return [by_name[n] for n in names]


def run_steps(fmu, md, t0, n, dt=0.01):
    out = []
    for k in range(n):
        t = t0 + k * dt
        fmu.setReal(vrs(md, INPUTS), [-min(1.0, 0.05 * k + 0.1), 25000.0 + 100 * k, 2.0, (k % 3) / 2])
        fmu.doStep(t, dt)
        out.append(fmu.getReal(vrs(md, OUTPUTS)))
    return out


def test_fmu_state_and_serialisation_round_trip_bit_for_bit(root, tmp_path):
    text = (root / "data" / "default.toml").read_text()
    text = re.sub(r"(?m)^(relaxation_length_m\s*=\s*)[-0-9.eE+]+", r"\g<1>0.2", text)
    params = tmp_path / "relax.toml"
    params.write_text(text)
    fmu_file = build_fmu(root, params, tmp_path / "state.fmu")
    md, fmu = start(fmu_file, tmp_path)
    init(fmu, md)
    run_steps(fmu, md, 0.0, 5)
    state = fmu.getFMUstate()
    blob = fmu.serializeFMUstate(state)
    first = run_steps(fmu, md, 0.05, 20)
    fmu.setFMUstate(state)
    again = run_steps(fmu, md, 0.05, 20)
    assert first == again  # exact float equality, bit for bit

    restored = fmu.deSerializeFMUstate(blob)
    fmu.setFMUstate(restored)
    third = run_steps(fmu, md, 0.05, 20)
    assert first == third

    # A second instance restored from the bytes continues identically.
    md2, other = start(fmu_file, tmp_path, name="other")
    init(other, md2, inputs=(0.0, 20000.0, 1.0, 1.0))
    other.setFMUstate(other.deSerializeFMUstate(blob))
    assert run_steps(other, md2, 0.05, 20) == first

    # Corrupted or truncated bytes are rejected. After an fmi2Error the FMI 2.0
    # standard allows only a restart from a stored state (or reset/free).
    bad = bytearray(blob)
    bad[len(bad) // 2] ^= 0xFF
    with pytest.raises(FMICallException):
        fmu.deSerializeFMUstate(bytes(bad))
    with pytest.raises(FMICallException):
        fmu.doStep(0.05, 0.01)
    fmu.setFMUstate(state)
    with pytest.raises(FMICallException):
        fmu.deSerializeFMUstate(blob[:-3])
    fmu.setFMUstate(state)
    assert run_steps(fmu, md, 0.05, 20) == first
    fmu.freeFMUstate(state)
    fmu.freeFMUstate(restored)
    for f in (fmu, other):
        f.terminate()
        f.freeInstance()


def test_reset_returns_to_start_values(fmu_path, tmp_path):
    md, fmu = start(fmu_path, tmp_path)
    fmu.instantiate()
    all_vrs = [v.valueReference for v in md.modelVariables if v.causality != "output"]
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fresh = fmu.getReal(all_vrs)
    fmu.setReal(vrs(md, INPUTS), [-0.5, 30000.0, 4.0, 1.0])
    fmu.exitInitializationMode()
    run_steps(fmu, md, 0.0, 3)
    fmu.reset()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    assert fmu.getReal(all_vrs) == fresh
    fmu.exitInitializationMode()
    run_steps(fmu, md, 0.0, 3)
    fmu.terminate()
    fmu.freeInstance()


def test_wrong_guid_is_refused(fmu_path, tmp_path):
    md, fmu = start(fmu_path, tmp_path, guid="{00000000-0000-0000-0000-000000000000}")
    with pytest.raises(Exception, match="Failed to instantiate"):
        fmu.instantiate()


def test_nan_input_and_unknown_value_reference_are_errors(fmu_path, tmp_path):
    """Each misuse gets fmi2Error; the instance is then in the error state (only
    reset, free, get and FMU-state calls are allowed) and is reset for the next."""
    md, fmu = start(fmu_path, tmp_path)
    fixed = next(v for v in md.modelVariables if v.causality == "parameter" and v.variability == "fixed")
    misuses = [lambda bad=bad: fmu.setReal(vrs(md, ["slip"]), [bad]) for bad in (math.nan, math.inf, -math.inf)]
    misuses += [
        lambda: fmu.getReal([99999]),
        lambda: fmu.setReal([99999], [1.0]),
        lambda: fmu.setReal(vrs(md, ["force"]), [1.0]),
        lambda: fmu.setReal(vrs(md, ["wetness"]), [1.5]),
        lambda: fmu.setReal([fixed.valueReference], [0.5]),  # fixed parameter after initialisation
        lambda: fmu.doStep(0.0, 0.0),
        lambda: fmu.doStep(0.0, -0.01),
        lambda: fmu.doStep(1.0, 0.01),  # wrong communication point
    ]
    fmu.instantiate()
    for misuse in misuses:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        fmu.doStep(0.0, 0.01)
        with pytest.raises(FMICallException):
            misuse()
        with pytest.raises(FMICallException):
            fmu.doStep(0.01, 0.01)  # error state: the simulation cannot go on
        fmu.reset()
    fmu.freeInstance()


def test_resources_in_a_path_with_spaces_and_non_ascii(fmu_path, tmp_path):
    odd = tmp_path / "dir with spaces" / "Zürich ß €"
    odd.mkdir(parents=True)
    unzipdir = extract(str(fmu_path), unzipdir=str(odd))
    md = read_model_description(str(fmu_path))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier="QualityRail", instanceName="odd")
    init(fmu, md)
    fmu.doStep(0.0, 0.01)
    (force,) = fmu.getReal(vrs(md, ["force"]))
    assert force < 0.0
    fmu.terminate()
    fmu.freeInstance()
    shutil.rmtree(odd)


def test_directional_derivative_matches_finite_difference(fmu_path, tmp_path):
    md, fmu = start(fmu_path, tmp_path)
    init(fmu, md, inputs=(-0.08, 24000.0, 2.0, 0.3))
    (slip_vr, force_vr) = vrs(md, ["slip", "force"])
    (dfds,) = fmu.getDirectionalDerivative([force_vr], [slip_vr], [1.0])
    (stiff,) = fmu.getReal(vrs(md, ["slip_stiffness"]))
    h = 1e-6
    fmu.setReal([slip_vr], [-0.08 + h])
    (fp,) = fmu.getReal([force_vr])
    fmu.setReal([slip_vr], [-0.08 - h])
    (fm,) = fmu.getReal([force_vr])
    fd = (fp - fm) / (2 * h)
    assert dfds == pytest.approx(fd, rel=1e-5)
    assert stiff == pytest.approx(dfds, rel=1e-12)
    fmu.terminate()
    fmu.freeInstance()


def kinematic_instance(fmu_path, tmp_path, name, radius=0.49, sigma=None):
    md, fmu = start(fmu_path, tmp_path, name=name)
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    names, values = ["slip_source", "rolling_radius"], [1.0, radius]
    if sigma is not None:
        names, values = names + ["slip_relaxation_length"], values + [sigma]
    fmu.setReal(vrs(md, names), values)
    return md, fmu


def test_kinematic_mode_steady_state_equals_slip_mode(fmu_path, tmp_path):
    """At |V| >= 1 m/s and in steady state the kinematic mode's force is the slip mode's at
    s = (omega R - V)/|V|, to 1e-6 of the load."""
    R, load = 0.49, 22000.0
    md, kin = kinematic_instance(fmu_path, tmp_path, "kin", radius=R)
    kin.setReal(vrs(md, ["wheel_speed", "load", "speed", "wetness"]), [1.0 / R, load, 1.0, 0.0])
    kin.exitInitializationMode()
    md, ref = start(fmu_path, tmp_path, name="ref")
    init(ref, md)
    worst, t = 0.0, 0.0
    for v in (1.0, 2.5, -1.5, 8.0):
        for s in (-1.0, -0.3, -0.05, 0.0, 0.08, 0.4):
            omega = (v + s * abs(v)) / R
            kin.setReal(vrs(md, ["wheel_speed", "load", "speed"]), [omega, load, v])
            for _ in range(40):  # 40 x 0.1 s: many relaxation lengths at these speeds
                kin.doStep(t, 0.1)
                t += 0.1
            f_kin, s_used = kin.getReal(vrs(md, ["force", "slip_used"]))
            ref.setReal(vrs(md, INPUTS), [(omega * R - v) / abs(v), load, v, 0.0])
            (f_ref,) = ref.getReal(vrs(md, ["force"]))
            worst = max(worst, abs(f_kin - f_ref) / load)
            assert s_used == pytest.approx(s, abs=1e-9)
    assert worst <= 1e-6, worst
    for f in (kin, ref):
        f.terminate()
        f.freeInstance()


def test_kinematic_mode_standstill_and_bad_values(fmu_path, tmp_path):
    """A locked wheel at rest gives zero force; a wheel spinning at rest the sliding force,
    bounded by the friction limit; NaN omega and a negative radius are fmi2Error."""
    md, fmu = kinematic_instance(fmu_path, tmp_path, "still")
    with pytest.raises(FMICallException):
        fmu.setReal(vrs(md, ["rolling_radius"]), [-0.49])
    fmu.reset()
    fmu.freeInstance()
    md, fmu = kinematic_instance(fmu_path, tmp_path, "still2")
    fmu.setReal(vrs(md, ["wheel_speed", "load", "speed", "wetness"]), [0.0, 20000.0, 0.0, 0.0])
    fmu.exitInitializationMode()
    t = 0.0
    for _ in range(100):
        fmu.doStep(t, 0.01)
        t += 0.01
    force, slip_used, torque = fmu.getReal(vrs(md, ["force", "slip_used", "wheel_torque"]))
    assert force == 0.0 and slip_used == 0.0 and torque == 0.0
    fmu.setReal(vrs(md, ["wheel_speed"]), [4.0])  # spinning at rest
    for _ in range(300):
        fmu.doStep(t, 0.01)
        t += 0.01
    force, y1, y2 = fmu.getReal(vrs(md, ["force", "y1", "y2"]))
    (torque,) = fmu.getReal(vrs(md, ["wheel_torque"]))
    assert 0.5 * max(y1, y2) * 20000.0 < force <= max(y1, y2) * 20000.0
    assert torque == pytest.approx(-force * 0.49, rel=1e-15)
    (dfdw,) = fmu.getDirectionalDerivative(vrs(md, ["force"]), vrs(md, ["wheel_speed"]), [1.0])
    assert math.isfinite(dfdw)
    with pytest.raises(FMICallException):
        fmu.setReal(vrs(md, ["wheel_speed"]), [math.nan])
    fmu.reset()
    fmu.freeInstance()


def test_kinematic_mode_state_round_trip_and_derivatives(fmu_path, tmp_path):
    """The deformation state, omega and the kinematic parameters are in the FMU state
    (bit for bit after a serialised round trip into a slip-mode instance); the directional
    derivatives with respect to wheel_speed and speed match central differences."""
    md, fmu = kinematic_instance(fmu_path, tmp_path, "kstate", radius=0.5, sigma=0.2)
    fmu.setReal(vrs(md, ["wheel_speed", "load", "speed", "wetness"]), [0.0, 20000.0, 0.0, 0.0])
    fmu.exitInitializationMode()
    names = ["wheel_speed", "load", "speed", "wetness"]

    def run(f, t0, n):
        out = []
        for k in range(n):
            v = 0.6 * math.sin(0.5 * (t0 + k * 0.01))
            f.setReal(vrs(md, names), [0.95 * v / 0.5 + 0.05, 20000.0, v, 0.0])
            f.doStep(t0 + k * 0.01, 0.01)
            out.append(f.getReal(vrs(md, ["force", "slip_used", "wheel_torque"])))
        return out

    run(fmu, 0.0, 30)
    blob = fmu.serializeFMUstate(fmu.getFMUstate())
    first = run(fmu, 0.3, 30)
    md2, other = start(fmu_path, tmp_path, name="kother")
    init(other, md2)  # slip mode, default wheel
    other.setFMUstate(other.deSerializeFMUstate(blob))
    assert run(other, 0.3, 30) == first
    assert other.getReal(vrs(md, ["slip_source", "rolling_radius", "slip_relaxation_length"])) == [1.0, 0.5, 0.2]

    # Derivatives at a low speed, where the damping feeds omega and V through.
    fmu.setReal(vrs(md, names), [0.9, 20000.0, 0.4, 0.0])
    for known, x0 in (("wheel_speed", 0.9), ("speed", 0.4)):
        (d,) = fmu.getDirectionalDerivative(vrs(md, ["force"]), vrs(md, [known]), [1.0])
        (dt,) = fmu.getDirectionalDerivative(vrs(md, ["wheel_torque"]), vrs(md, [known]), [1.0])
        h = 1e-6
        fmu.setReal(vrs(md, [known]), [x0 + h])
        (fp,) = fmu.getReal(vrs(md, ["force"]))
        fmu.setReal(vrs(md, [known]), [x0 - h])
        (fm,) = fmu.getReal(vrs(md, ["force"]))
        fmu.setReal(vrs(md, [known]), [x0])
        assert d != 0.0 and d == pytest.approx((fp - fm) / (2 * h), rel=1e-5), known
        assert dt == pytest.approx(-0.5 * d, rel=1e-12)
    (d,) = fmu.getDirectionalDerivative(vrs(md, ["force"]), vrs(md, ["slip"]), [1.0])
    assert d == 0.0  # the slip input is not used in the kinematic mode
    for f in (fmu, other):
        f.terminate()
        f.freeInstance()

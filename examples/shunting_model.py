"""Physics and co-simulation behind examples/shunting.py: a road-rail vehicle
(RRV) starting a train of wagons, with the QualityRail FMU as the tyre of each
driven road axle. Every number below is an ASSUMPTION for demonstration (see
the docstring of examples/shunting.py for the reasoning); the tyre parameters
packed in the FMU are the bundled synthetic defaults, not measurements.

Time stepping (communication step dt, default 5 ms), per step n:

1. Wheel loads from the weight transfer of step n-1 (one step of lag breaks the
   algebraic loop load -> force -> drawbar force -> load).
2. Each axle's FMU instance runs in its kinematic mode (slip_source = 1,
   rolling_radius = R): it gets (wheel speed omega, wheel load, V, wetness),
   does fmi2DoStep(t, dt) and returns the force of one tyre, the slip it used
   and the current peak slip x1. The FMU computes the slip itself, with its
   transient slip (relaxation length) state that stays well defined through
   V = 0 and omega = 0: the wagons start from rest on the FMU's own low-speed
   handling, with no regularisation here. An axle has two identical tyres
   (left and right are the same in a 1-D model), so axle force = 2 * tyre force.
3. dF/d(omega), the FMU's directional derivative of force with respect to
   wheel_speed (its low-speed damping feed-through), for the wheel step.
4. Traction controller per axle: proportional-integral action on the slip error
       T = T_I + Kp * (s_target - s_meas),  dT_I/dt = Ki * (s_target - s_meas),
       s_target = target_fraction * x1
   with torque-rate limits on T_I, both clamped to [0, torque limit] (the clamp
   is the anti-windup), where s_meas = (omega*R - V)/max(|V|, v_sensor) is the slip a traction
   control unit measures from its wheel- and ground-speed sensors (kept finite
   at standstill by the sensor floor v_sensor = 0.3 m/s, as
   qualityrail_model::kinematics does). It only steers the controller: the tyre
   force comes from the FMU's own transient slip. (An integral controller on the
   tyre's relaxed slip would be unstable at walking pace: the relaxation lag
   sigma/|V| grows without bound as V -> 0.) The proportional term damps the
   wheel's speed: with the tyre force lagging through the relaxation length, the
   integral action alone lets the lightly loaded front wheel hunt (its measured
   slip swings by +-1 at 5 ms and diverges at 10 ms); Kp = 3 kN m per unit slip
   holds it within 0.001 of the target at 5 and 10 ms. x1 comes from the FMU: the controller stands in for an
   adhesion-slope estimator that keeps the tyre just below its peak.
5. Wheel spin, linearly implicit in omega (the FMU's low-speed damping is a
   stiff viscous coupling on the wheel):
       J (omega' - omega)/dt = T - R (F + max(dF/domega, 0) (omega' - omega))
   with the FMU's directional derivative as the Jacobian (a negative one is
   taken explicitly so the step never divides by zero).
6. Vehicle + train as one rigid mass, explicit Euler with exactly the FMU's
   forces of step n (so the longitudinal force balance holds per step):
       M_eff * a = F_front + F_rear - R_vehicle(V) - R_train(V) - M g sin(theta)
   and the drawbar force is what the rigid train needs:
       F_drawbar = N (m_w + m_rot) a + R_train(V) + N m_w g sin(theta)
"""

from __future__ import annotations

import math
import shutil
import tempfile
from dataclasses import dataclass, field, replace

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2Real, fmi2True, fmi2ValueReference

G = 9.80665  # m/s^2
KMH = 1.0 / 3.6
# Davis's formula is in lbf per short ton; 1 lbf/short ton = 0.5 N/kN (4.4482 N / 8896.4 N).
LBF_PER_TON_IN_N_PER_KN = 4.4482216 / (907.18474 * G) * 1000.0


@dataclass(frozen=True)
class Vehicle:
    """Müller Bergmann GT road-rail vehicle (gross mass from the paper; the rest assumed)."""

    mass_kg: float = 10_946.0
    road_share: float = 0.70          # of the weight on the two driven road axles
    # Static split of the road-axle share, front : rear = 4447 : 5453 kg (the paper's main
    # body mass per road axle), i.e. 45 / 55.
    front_static_share: float = 4447.0 / (4447.0 + 5453.0)
    # The other 30 % is on the rail guide wheels, hydraulically pre-loaded: their load is
    # constant, so the road axles react the whole pitch moment.
    wheelbase_m: float = 2.0          # road axles (assumed)
    drawbar_height_m: float = 1.025   # above the rail head = UIC coupling height (assumed)
    cg_height_m: float = 1.2          # centre of gravity above the rail head (assumed)
    wheel_radius_m: float = 0.49      # 10R22.5 rolling radius (assumed)
    axle_inertia_kgm2: float = 40.0   # two wheels + reflected drivetrain, per axle (assumed)
    torque_limit_Nm: float = 20_000.0 # drivetrain torque limit per axle at the wheels (assumed)
    rr_road: float = 0.005            # rolling-resistance coefficient, tyre on rail (assumed)
    rr_guide: float = 0.002           # rolling-resistance coefficient, steel guide wheels (assumed)


@dataclass(frozen=True)
class Wagon:
    """Tagnpps four-axle hopper wagon."""

    mass_kg: float = 23_500.0         # empty (tare)
    axles: int = 4
    rot_mass_kg: float = 1_800.0      # rotating-mass allowance: 4 wheelsets, ~450 kg equivalent each
    breakaway_N_per_kN: float = 1.5   # extra starting resistance over Davis at V = 0 (assumed)
    breakaway_fade_mps: float = 0.1   # ... fading as exp(-V / this)


EMPTY = Wagon()
# Laden: 22.5 t per axle (line category D), the usual limit of a Tagnpps on the
# network: 90 t gross, 66.5 t of payload (a 100 m^3 hopper of grain at ~0.7 t/m^3).
LADEN = replace(EMPTY, mass_kg=90_000.0)


@dataclass(frozen=True)
class Controller:
    target_fraction: float = 0.9      # of the current peak slip x1
    ki_Nm_per_s: float = 90_000.0     # integral gain (N*m/s per unit slip error)
    kp_Nm: float = 3_000.0            # proportional gain (N*m per unit slip error), see step 4
    torque_rate_up_Nm_s: float = 20_000.0
    torque_rate_down_Nm_s: float = 60_000.0


@dataclass(frozen=True)
class Run:
    gradient: float = 0.0             # rise over run (0.01 = 1 %), uphill in the direction of travel
    wetness: float = 0.0              # 0 dry .. 1 wet
    wagons: int = 0
    wagon: Wagon = EMPTY
    dt: float = 0.005                 # communication step (s)
    time_limit_s: float = 60.0        # 5 km/h must be reached within this (mean >= 0.023 m/s^2)
    target_speed_mps: float = 5.0 * KMH
    v_creep_mps: float = 0.01         # resistance regularisation: R * tanh(V / v_creep)
    v_sensor_mps: float = 0.3         # floor of the controller's measured slip (not the tyre's)
    rollback_limit_m: float = 0.5     # rolled back this far: not started
    vehicle: Vehicle = field(default_factory=Vehicle)
    controller: Controller = field(default_factory=Controller)


def davis_N_per_kN(wagon: Wagon, v_mps: float) -> float:
    """Davis (1926) running resistance of a freight car, bearing + rolling terms,
    R = 1.3 + 29/w + 0.045 V  [lbf/short ton], w = short tons per axle, V mph;
    the air term (0.0005 A V^2 / (w n)) is below 1 % of this under 5 km/h and left out."""
    w_ton = wagon.mass_kg / 907.18474 / wagon.axles
    v_mph = abs(v_mps) / 0.44704
    return (1.3 + 29.0 / w_ton + 0.045 * v_mph) * LBF_PER_TON_IN_N_PER_KN


def wagon_resistance_N_per_kN(wagon: Wagon, v_mps: float) -> float:
    """Specific running resistance of a wagon including the breakaway term (N/kN), magnitude."""
    return davis_N_per_kN(wagon, v_mps) + wagon.breakaway_N_per_kN * math.exp(-abs(v_mps) / wagon.breakaway_fade_mps)


def train_resistance_N(run: Run, v_mps: float) -> float:
    """Running resistance of the wagons (N), signed against the motion, regularised at V = 0."""
    if run.wagons == 0:
        return 0.0
    weight = run.wagons * run.wagon.mass_kg * G * math.cos(math.atan(run.gradient))
    return weight * wagon_resistance_N_per_kN(run.wagon, v_mps) * 1e-3 * math.tanh(v_mps / run.v_creep_mps)


def vehicle_resistance_N(run: Run, v_mps: float) -> float:
    """Rolling resistance of the RRV (N), signed against the motion, regularised at V = 0."""
    veh = run.vehicle
    weight = veh.mass_kg * G * math.cos(math.atan(run.gradient))
    coeff = veh.rr_road * veh.road_share + veh.rr_guide * (1.0 - veh.road_share)
    return weight * coeff * math.tanh(v_mps / run.v_creep_mps)


def effective_mass_kg(run: Run) -> float:
    return run.vehicle.mass_kg + run.wagons * (run.wagon.mass_kg + run.wagon.rot_mass_kg)


def gravity_N(run: Run) -> float:
    """Gradient resistance of the vehicle and the train (N), positive uphill."""
    return (run.vehicle.mass_kg + run.wagons * run.wagon.mass_kg) * G * math.sin(math.atan(run.gradient))


def axle_loads_N(run: Run, drawbar_N: float, accel: float) -> tuple[float, float]:
    """Front and rear road-axle loads (N). The drawbar pull at its height, the inertia and
    the downhill weight component at the centre of gravity pitch the vehicle nose-up: the
    load moves from the front to the rear axle by
        dN = (F_drawbar h_drawbar + m_v (a + g sin theta) h_cg) / wheelbase."""
    veh = run.vehicle
    theta = math.atan(run.gradient)
    road = veh.road_share * veh.mass_kg * G * math.cos(theta)
    moment = drawbar_N * veh.drawbar_height_m + veh.mass_kg * (accel + G * math.sin(theta)) * veh.cg_height_m
    dn = moment / veh.wheelbase_m
    front = max(road * veh.front_static_share - dn, 0.0)
    return front, road - front


RECORDED = ("t", "x", "v", "a", "omega_front", "omega_rear", "slip_front", "slip_rear",
            "target_front", "target_rear", "force_front", "force_rear", "load_front", "load_rear",
            "torque_front", "torque_rear", "drawbar", "resist_vehicle", "resist_train", "gravity")


@dataclass
class Result:
    run: Run
    success: bool
    reason: str
    time_s: float                     # when the target speed was reached (or the run stopped)
    steps: int
    history: dict[str, np.ndarray] | None = None


class Axle:
    """One FMU instance, the tyre of one driven road axle (fmpy's FMU2Slave, low-level calls)."""

    INPUTS = ("wheel_speed", "load", "speed", "wetness")
    OUTPUTS = ("force", "slip_used", "x1")

    def __init__(self, unzipdir: str, md, name: str):
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate()
        vr = {v.name: v.valueReference for v in md.modelVariables}
        self._vin = (fmi2ValueReference * 4)(*[vr[n] for n in self.INPUTS])
        self._vout = (fmi2ValueReference * 3)(*[vr[n] for n in self.OUTPUTS])
        self.inputs = (fmi2Real * 4)()
        self.outputs = (fmi2Real * 3)()
        self._vr = vr
        self._dunknown = (fmi2ValueReference * 1)(vr["force"])
        self._dknown = (fmi2ValueReference * 1)(vr["wheel_speed"])
        self._seed = (fmi2Real * 1)(1.0)
        self.dforce_domega = (fmi2Real * 1)()
        self._dd = self.fmu.fmi2GetDirectionalDerivative
        self._set, self._step, self._get = self.fmu.fmi2SetReal, self.fmu.fmi2DoStep, self.fmu.fmi2GetReal
        self._c = self.fmu.component
        self.initialised = False  # initialised without error since the last reset
        self.fresh = True  # nothing called since instantiation (no reset needed)
        self._vr = vr
        self.params: dict[str, float] = {}

    def start(self, load: float, speed: float, wetness: float, radius: float, omega: float = 0.0) -> None:
        if not self.fresh:  # also after a refused set, which leaves the instance in error
            self.fmu.reset()
        self.fresh, self.initialised = False, False
        if self.params:  # a parameter set (by FMU variable name), applied after every reset
            names = list(self.params)
            self.fmu.setReal([self._vr[n] for n in names], [self.params[n] for n in names])
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.fmu.setReal([self._vr["slip_source"], self._vr["rolling_radius"]], [1.0, radius])
        self.fmu.setReal(list(self._vin), [omega, load, speed, wetness])
        self.fmu.exitInitializationMode()
        self.initialised = True

    def step(self, t: float, dt: float) -> None:
        """Inputs (omega, load, V, wetness) in self.inputs; after the call self.outputs =
        (force, slip used, x1) of one tyre at t + dt and self.dforce_domega[0] = dF/domega."""
        self._set(self._c, self._vin, 4, self.inputs)
        self._step(self._c, t, dt, fmi2True)
        self._get(self._c, self._vout, 3, self.outputs)
        self._dd(self._c, self._dunknown, 1, self._dknown, 1, self._seed, self.dforce_domega)

    def close(self) -> None:
        if self.initialised:  # fmi2Terminate is not allowed before initialisation
            self.fmu.terminate()
        self.fmu.freeInstance()


class Rig:
    """The packed FMU, extracted once, with one instance per driven road axle."""

    def __init__(self, fmu_path: str):
        self.md = read_model_description(fmu_path)
        self._tmp = tempfile.mkdtemp(prefix="shunting-")
        unzipdir = extract(fmu_path, unzipdir=self._tmp)
        self.front = Axle(unzipdir, self.md, "front_axle")
        self.rear = Axle(unzipdir, self.md, "rear_axle")

    def set_params(self, params: dict[str, float] | None) -> None:
        """Use the parameter set `params` (FMU variable name -> value, e.g. from an .ssv)
        for the following runs instead of the packed one; None or {} = the packed set."""
        self.front.params = dict(params or {})
        self.rear.params = dict(params or {})

    def close(self) -> None:
        self.front.close()
        self.rear.close()
        shutil.rmtree(self._tmp, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def simulate(self, run: Run, record: bool = False) -> Result:
        return simulate(self, run, record)


def simulate(rig: Rig, run: Run, record: bool = False) -> Result:
    """Release the brakes at t = 0 and accelerate until the target speed (success), the
    time limit or a rollback of run.rollback_limit_m (failure). With record=True the
    result carries the time histories (RECORDED, one value per communication step)."""
    veh, ctl = run.vehicle, run.controller
    dt, R, J = run.dt, veh.wheel_radius_m, veh.axle_inertia_kgm2
    n_max = int(round(run.time_limit_s / dt))
    m_eff = effective_mass_kg(run)
    m_train = run.wagons * (run.wagon.mass_kg + run.wagon.rot_mass_kg)
    grav = gravity_N(run)
    grav_train = run.wagons * run.wagon.mass_kg * G * math.sin(math.atan(run.gradient))
    t_max, ki, kp = veh.torque_limit_Nm, ctl.ki_Nm_per_s, ctl.kp_Nm
    up, down = ctl.torque_rate_up_Nm_s * dt, ctl.torque_rate_down_Nm_s * dt
    frac, wet, v_target = ctl.target_fraction, run.wetness, run.target_speed_mps
    v_sensor = run.v_sensor_mps

    # Start: standing, the brakes released at t = 0 with the drive already holding the
    # downhill pull of the whole combination (hill-start aid).
    x = v = a = 0.0
    drawbar = grav_train  # the train hangs on the drawbar
    omega = [0.0, 0.0]
    lf, lr = axle_loads_N(run, drawbar, 0.0)
    hold = max(0.0, grav * R)  # split in proportion to the axle loads
    torque = [min(t_max, hold * lf / (lf + lr)), min(t_max, hold * lr / (lf + lr))]
    rig.front.start(lf / 2.0, 0.0, wet, R)
    rig.rear.start(lr / 2.0, 0.0, wet, R)
    axles = (rig.front, rig.rear)
    h = {k: np.empty(n_max + 1) for k in RECORDED} if record else None

    success, reason = False, "time limit"
    forces, slips, targets, applied = [0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]
    n = 0
    for n in range(n_max + 1):
        t = n * dt
        loads = axle_loads_N(run, drawbar, a)
        omega_now = (omega[0], omega[1])
        v_den = v if v > v_sensor else (-v if -v > v_sensor else v_sensor)
        for i in (0, 1):
            axle = axles[i]
            inp = axle.inputs
            inp[0], inp[1], inp[2], inp[3] = omega[i], loads[i] / 2.0, v, wet
            axle.step(t, dt)
            out = axle.outputs
            f_axle, s, target = 2.0 * out[0], out[1], frac * out[2]
            df_domega = 2.0 * axle.dforce_domega[0]
            s_meas = (omega[i] * R - v) / v_den  # the controller's measurement (see 4.)
            torque_now = torque[i] + kp * (target - s_meas)
            torque_now = t_max if torque_now > t_max else (0.0 if torque_now < 0.0 else torque_now)
            tq = torque[i]
            # Wheel spin over [t, t + dt], linearly implicit with the FMU's dF/domega.
            omega[i] += dt * (torque_now - R * f_axle) / (J + dt * R * (df_domega if df_domega > 0.0 else 0.0))
            # Traction controller: the torque for the next step.
            dtq = dt * ki * (target - s_meas)
            tq += up if dtq > up else (-down if dtq < -down else dtq)
            torque[i] = t_max if tq > t_max else (0.0 if tq < 0.0 else tq)
            forces[i], slips[i], targets[i], applied[i] = f_axle, s, target, torque_now
        r_veh = vehicle_resistance_N(run, v)
        r_train = train_resistance_N(run, v)
        a = (forces[0] + forces[1] - r_veh - r_train - grav) / m_eff
        drawbar = m_train * a + r_train + grav_train
        if record:
            for k, val in (("t", t), ("x", x), ("v", v), ("a", a), ("omega_front", omega_now[0]),
                           ("omega_rear", omega_now[1]), ("slip_front", slips[0]), ("slip_rear", slips[1]),
                           ("target_front", targets[0]), ("target_rear", targets[1]),
                           ("force_front", forces[0]), ("force_rear", forces[1]),
                           ("load_front", loads[0] / 2.0), ("load_rear", loads[1] / 2.0),
                           ("torque_front", applied[0]), ("torque_rear", applied[1]), ("drawbar", drawbar),
                           ("resist_vehicle", r_veh), ("resist_train", r_train), ("gravity", grav)):
                h[k][n] = val
        if v >= v_target:
            success, reason = True, "reached target speed"
            break
        if x < -run.rollback_limit_m:
            reason = "rolled back"
            break
        v += a * dt
        x += v * dt
    if record:
        h = {k: arr[: n + 1] for k, arr in h.items()}
    return Result(run, success, reason, n * dt, n + 1, h)


# ---- capacity search ---------------------------------------------------------------------

def wagon_upper_bound(run: Run, mu_max: float = 1.0) -> int:
    """A count that certainly fails: even a friction coefficient of mu_max on the whole
    road-axle load could not overcome the smallest running resistance (Davis at V = 0),
    the gradient and the inertia of the mean acceleration the time limit demands."""
    veh, w = run.vehicle, run.wagon
    theta = math.atan(run.gradient)
    a_min = run.target_speed_mps / run.time_limit_s
    supply = mu_max * veh.road_share * veh.mass_kg * G * math.cos(theta) - veh.mass_kg * (G * math.sin(theta) + a_min)
    per_wagon = w.mass_kg * G * (davis_N_per_kN(w, 0.0) * 1e-3 * math.cos(theta) + math.sin(theta)) \
        + (w.mass_kg + w.rot_mass_kg) * a_min
    return max(1, math.ceil(supply / per_wagon) + 1)


@dataclass
class Capacity:
    run: Run                          # the case (its wagon count is the capacity)
    wagons: int                       # largest count that reaches the target speed in time
    time_s: float | None              # when that train reaches it
    tried: dict[int, Result]          # every simulated count


def capacity(rig: Rig, case: Run) -> Capacity:
    """Largest wagon count that starts and reaches the target speed within the time
    limit: bisection between a count that succeeds (0, the vehicle alone) and one that
    fails (wagon_upper_bound, doubled until it does fail)."""
    tried: dict[int, Result] = {}

    def ok(n: int) -> bool:
        if n not in tried:
            tried[n] = rig.simulate(replace(case, wagons=n))
        return tried[n].success

    if not ok(0):
        return Capacity(replace(case, wagons=0), 0, None, tried)
    lo, hi = 0, wagon_upper_bound(case)
    while ok(hi):
        lo, hi = hi, 2 * hi
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if ok(mid):
            lo = mid
        else:
            hi = mid
    return Capacity(replace(case, wagons=lo), lo, tried[lo].time_s, tried)


_worker_rig: Rig | None = None


def _worker_init(fmu_path: str) -> None:
    global _worker_rig
    _worker_rig = Rig(fmu_path)


def _worker_capacity(case: Run) -> Capacity:
    return capacity(_worker_rig, case)


def capacities(fmu_path: str, cases: list[Run], workers: int = 2) -> list[Capacity]:
    """capacity() for every case, on `workers` processes, each with its own FMU instances."""
    if workers <= 1:
        with Rig(fmu_path) as rig:
            return [capacity(rig, c) for c in cases]
    import multiprocessing as mp
    ctx = mp.get_context("fork") if "fork" in mp.get_all_start_methods() else mp.get_context()
    with ctx.Pool(workers, initializer=_worker_init, initargs=(fmu_path,)) as pool:
        # Longest cases first (dry, level) so the two workers finish together.
        order = sorted(range(len(cases)), key=lambda i: (cases[i].wetness, cases[i].gradient))
        done = pool.map(_worker_capacity, [cases[i] for i in order], chunksize=1)
    out: list[Capacity] = [None] * len(cases)  # type: ignore[list-item]
    for i, cap in zip(order, done):
        out[i] = cap
    return out

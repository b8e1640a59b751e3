#!/usr/bin/env python3
"""Independent synthetic test-data generator #2 for road-rail tyre braking campaigns.

Written blind (only the task description and data/default.toml were seen) as a check
of the project's fitting and diagnosis tools.  EVERYTHING PRODUCED HERE IS SYNTHETIC.

Usage
-----
    gen.py --out DIR --seeds FIRST LAST [--only NAME ...] [--nshard N --shard K]

writes, for profiles C and D, each seed and each effect, DIR/{P}_{effect}_{seed}.csv
and DIR/{P}_{effect}_{seed}.json (truth).  --only takes effect names (e.g. judder) or
full campaign names (e.g. C_judder_3).  Jobs are dealt round-robin to shards.
Output is deterministic per (profile, effect, seed).

CSV columns: run,scenario,time_s,slip,load_N,speed_mps,wetness,force_N.
ISO 8855 signs: braking = negative slip and negative force; driving = positive.

Truth tyre curve
----------------
mu(s): parabola p(s) = y1 (2s/x1 - s^2/x1^2) from A(0,0) (vertex B(x1,y1)) up to the
tangent point x0 = 1 - sqrt((1-x1)^2 + (y2-y1) x1^2 / y1), then the straight line through
C(1,y2) tangent there, held constant for |s| > 1, odd in s.  x1, y1, y2 =
at_reference * f_load * f_speed, f(q) = 1 + c1 dq + c2 dq^2, dq = (q - q_ref)/q_ref,
q_ref = 25500 N / 2.3333 m/s, q clipped to the validity box of default.toml (load
15-35 kN, |V| 0.5-5 m/s), evaluated with the *instantaneous true* load and vehicle speed.
Laws: data/default.toml values, perturbed per seed (same for all profiles/effects of a
seed): each at_reference x (1 + U(-3 %, 3 %)), each c1 + U(-0.02, 0.02), c2 unchanged.
Model-form deviation (every campaign, also clean): mu += eps * y1 * sin(3 pi s) for
|s| <= 1 (odd, zero at A and at C), eps ~ U(0.002, 0.004)  (<= 0.4 % of the peak).

Rig ("road-rail measuring trailer")
-----------------------------------
* Vehicle: test wheel on a measuring axle of a trailer pushed by a rail tractor with a
  PI speed controller: M dV/dt = F_wheel + Kp (Vset - V) + Ki int(Vset - V),
  M ~ U(35, 45) t, Kp = M / tau_v with tau_v = 0.107 s/(m/s) * Vset (speed drop during
  a braking ~ 3-6 % of V at any test speed), Ki = Kp / 1.5 s.  Vset per run =
  nominal x (1 + N(0, 1 %)) with a slow governor ripple 0.3 % (period 3-6 s).
* Wheel: inertia J ~ U(18, 26) kg m^2, rolling radius R = 0.505 m x (1 + N(0, 0.05 %))
  per run.  J dw/dt = -R F_tyre - T_brake + T_motor, integrated at 2 kHz with a
  linearised implicit (semi-implicit Euler) step; w >= 0 (Coulomb brake: the locked
  wheel stays locked while T_brake > R |F|).  The wheel is driven by the steady-state
  contact force mu(s) Fz (with the in-loop effects thermal / sliding_velocity /
  rail_patch / wheel_ovality); relaxation lag and judder act on the transmitted hub
  force only, rolling resistance is an axle drag not felt by the wheel.
* True load: Fz = set load x (1 + N(0, 1 %)) per run + kappa F_tyre (pitch load
  transfer, kappa ~ U(0.02, 0.05), braking unloads) + track vibration (2-8 Hz band,
  0.4 % RMS).  All of this is seen by the load channel (wheel_ovality is not).
* Brake: disc brake, torque = hydraulic pressure x gain; pressure follows the command
  through a first-order lag tau_h ~ U(40, 80) ms.  Commands per braking (3 or 4 per
  run, >= 1.0 s of free rolling before the first and between brakings, after the
  release ramp): 'ramp_lock' (ramp over 0.8-2 s to 1.25-1.4x lock torque, held locked
  0.4-1 s, ramp release), 'step_lock' (step to 1.4x, held 0.6-1 s, step release),
  'plateaus' (3 pressure plateaus at ~0.35/0.62/0.87 of peak torque, released before
  lock), 'ramp_release' (ramp over 1-2 s to 0.98-1.08x peak torque, held 0.3-0.6 s, then
  released; a stable mid-range slip on dry rail, locks briefly on wet rail).  Every run has at least one held lock and one release before lock.
* Driving runs (asymmetry and clean_drive campaigns; 2 extra runs per scenario): hub
  motor, torque lag 10 ms, same command shapes ('ramp_spin' instead of locks).  Spin
  test controller: when the true slip exceeds s_lim ~ U(0.8, 1.3) the motor switches to
  wheel-speed hold (torque = R F_hub + J/0.02 s x (w_latch - w)) for U(0.3, 0.6) s per
  run, then the torque is cut to zero (10 ms lag) until the command ends and the wheel
  re-adheres.  (The curve is held at its s = 1 value beyond s = 1.)

Recorders (time base: the wheel/vehicle are simulated at 2 kHz, the logger's outputs
are interpolated at its time stamps)
-------------------------------------------------------------------------------------
Slip is NOT recorded directly: s = w_m R_eff / V_m - 1 from a wheel encoder and a
vehicle-speed sensor.  R_eff is roll-out-calibrated against the speed sensor, so the
residual (R_eff/R)(1/(1+e_V)) - 1 ~ N(0, sigma_cal) per campaign (+ per-run radius
wander 0.05 %).  Encoder: quadrature counts N = floor(theta CPR / 2 pi + phase), speed
= count difference over a gate G; the gate is centred on (stamp - d_align), d_align =
low-frequency group delay of the force/load anti-alias filter, so slip, force and load
share the same delay (residual force lag = the transducer amplifier's group delay,
~0.75 ms C / ~1.1 ms D, below the channel_delay range).  Counting quantisation makes
the slip noise heteroscedastic (largest at 4 km/h).  At lock the counts stop and the
recorded slip is exactly -1.
Force: hub transducer (true force -> amplifier 2nd-order low-pass -> DAQ anti-alias
2nd-order Butterworth, both causal bilinear IIR at 2 kHz) -> sampled + white noise
sigma^2 = s0^2 + (k Fz_nominal)^2 + residual tare offset per run (N(0, off)) with a
small linear drift -> rare single-sample spikes -> ADC quantisation.
Load: load cell -> same DAQ anti-alias -> scale error per campaign, slow drift
(< 0.05 Hz random wander), white noise, ADC quantisation.
Time stamps: t_k = k T (1 + clock ppm) + jitter (N(0, sj), clipped to +-0.4 T),
t_0 = 0, strictly increasing; D loses single samples at random (gap of 2 T).

 profile                       C (500 Hz)                 D (100 Hz)
 wheel encoder                 10000 lines x4, G = 10 ms  2500 lines x4, G = 20 ms
 speed sensor                  Doppler radar: white 0.15 % + 3 mm/s, 1st-order 30 Hz,
                               0.01 km/h resolution       fifth wheel, 4000 counts/m,
                                                          G = 20 ms, bounce 0.2 % (<5 Hz)
 speed scale error e_V         N(0, 0.3 %)                N(0, 0.4 %)
 R_eff residual sigma_cal      0.10 %                     0.25 %
 force amplifier LP            300 Hz, zeta 0.7           200 Hz, zeta 0.7
 DAQ anti-alias LP             100 Hz Butterworth         25 Hz Butterworth
 force noise s0 / k            20 N / 0.15 %              40 N / 0.35 %
 force tare residual           N(0, 25 N), drift 1 N/s    N(0, 50 N), drift 2 N/s
 force ADC                     16 bit, +-50 kN            12 bit, +-50 kN
 load noise / drift / scale    0.10 % / 0.3 % / 0.3 %     0.25 % / 0.5 % / 0.6 %
 load ADC                      16 bit, 0-50 kN            12 bit, 0-50 kN
 force spikes (per sample)     1e-5, 5-15 % of Fz         3e-5, 5-15 % of Fz
 time jitter sj / clock        40 us / N(0, 50 ppm)       300 us / N(0, 100 ppm)
 sample drop                   none                       2e-4 per sample

Effects (truth side, drawn per (profile, effect, seed))
------------------------------------------------------
 clean              none (model-form deviation only)
 clean_drive        clean, plus driving runs (the clean control for asymmetry)
 rolling_resistance hub drag F_rr = -r0 (1 + c (V/Vref - 1)) Fz, r0 ~ U(0.45, 0.70) %,
                    c ~ U(0, 0.3) (so 0.4-0.9 % of Fz over 4-16.3 km/h), all phases
 relaxation_lag     dF/dt = (F_ss(s) - F) |V| / sigma, sigma ~ U(0.10, 0.30) m, on the
                    transmitted force (exact per-step discretisation)
 judder             narrow-band noise: F += A Fz g(s) sqrt2 Re(z(t) e^{i phi(t)}),
                    z = complex Gaussian baseband noise (unit RMS, bandwidth 0.7-1.5 Hz),
                    phi' = 2 pi f, f = f0 (V/Vref)^alpha (Fz/Fzref)^beta (1 + N(0, 8 %)
                    per run), f0 ~ U(11, 17) Hz, alpha ~ U(0.2, 0.45), beta ~ U(-0.3, 0.3),
                    clipped to 8-25 Hz; A (RMS) ~ U(1.5, 3) % of Fz; g(s) = smoothstep
                    of (|s| - x1)/0.15 (only past the peak, incl. lock)
 thermal            mu *= 1 + a (1 - exp(-W / W0)), W = int |F| |s| V dt (sliding work
                    since the start of the run), a = +-U(0.08, 0.15), W0 ~ U(30, 60) kJ
 sliding_velocity   mu *= 1 - b (1 - exp(-|s| V / v_c)), b ~ U(0.08, 0.15), v_c ~ U(0.8, 2) m/s
 asymmetry          driving curve: 1-3 of x1, y1, y2 scaled by 1 +- U(0.10, 0.20);
                    braking curve = the laws; adds driving runs
 channel_delay      recorded force = force(t - d), d ~ U(4, 12) ms (before the filters)
 wheel_ovality      (outside the library) out-of-round wheel: true Fz *= 1 + A1 cos(theta
                    + p1) + A2 cos(2 theta + p2), A1 ~ U(2, 4) %, A2 = U(0.3, 0.6) A1,
                    theta the wheel angle (frozen while locked); the load channel does
                    not see it
 rail_patch         (outside the library) contaminated rail: mu *= 1 - d sum_i box_i(x),
                    x = track position (run start at x = U(-1, 1) m), 2 patches of
                    length U(1.5, 4) m starting at U(3, 9) m and U(18, 40) m, tanh edges
                    0.15 m, d ~ U(0.10, 0.20)

Programme: dry/wet x loads 18.5/25.5/30.5 kN x speeds 4/8.4/16.3 km/h = 18 scenarios,
3 braking runs each (+2 driving runs in driving campaigns); run numbers 1..N.
"""
import argparse
import json
import os
import sys
import time
import zlib

import numpy as np

# ----------------------------------------------------------------------------- constants
FZ_REF = 25500.0
V_REF = 2.3333
LOAD_CLIP = (15000.0, 35000.0)
SPEED_CLIP = (0.5, 5.0)
DT = 0.0005            # simulation step (2 kHz)
PRE = 0.2              # pre-roll before t = 0 (s)
R0 = 0.505             # nominal rolling radius (m)

LOADS_KN = [18.5, 25.5, 30.5]
SPEEDS_KMH = [4.0, 8.4, 16.3]
CONDS = ["dry", "wet"]

# data/default.toml (copied): coordinate -> (at_reference, load [c1, c2], speed [c1, c2])
DEFAULT_LAWS = {
    "dry": {"x1": (0.15, (0.10, 0.0), (0.0, 0.0)),
            "y1": (0.60, (-0.06, 0.02), (-0.02, 0.0)),
            "y2": (0.65, (-0.05, 0.0), (-0.03, 0.0))},
    "wet": {"x1": (0.12, (0.05, 0.0), (0.0, 0.0)),
            "y1": (0.40, (-0.06, 0.0), (-0.05, 0.0)),
            "y2": (0.30, (-0.05, 0.0), (-0.15, 0.0))},
}

EFFECTS = ["clean", "clean_drive", "rolling_resistance", "relaxation_lag", "judder",
           "thermal", "sliding_velocity", "asymmetry", "channel_delay",
           "wheel_ovality", "rail_patch"]
DRIVE_EFFECTS = {"asymmetry", "clean_drive"}

PROFILES = {
    "C": dict(fs=500.0, enc_lines=10000, enc_gate=0.010, speed_sensor="doppler_radar",
              radar_rel=0.0015, radar_abs=0.003, radar_fc=30.0, radar_res=0.01 / 3.6,
              fw_counts_per_m=None, fw_gate=None, fw_bounce=None,
              eV_sd=0.003, cal_sd=0.0010,
              amp_fc=300.0, amp_zeta=0.7, aa_fc=100.0,
              f_noise_const=20.0, f_noise_prop=0.0015, f_off_sd=25.0, f_drift_sd=1.0,
              f_adc_bits=16, f_adc_range=50000.0,
              l_noise=0.0010, l_drift=0.003, l_scale_sd=0.003, l_adc_bits=16, l_adc_range=50000.0,
              spike_p=1e-5, jitter_sd=40e-6, clock_ppm_sd=50.0, drop_p=0.0),
    "D": dict(fs=100.0, enc_lines=2500, enc_gate=0.020, speed_sensor="fifth_wheel",
              radar_rel=None, radar_abs=None, radar_fc=None, radar_res=None,
              fw_counts_per_m=4000.0, fw_gate=0.020, fw_bounce=0.002,
              eV_sd=0.004, cal_sd=0.0025,
              amp_fc=200.0, amp_zeta=0.7, aa_fc=25.0,
              f_noise_const=40.0, f_noise_prop=0.0035, f_off_sd=50.0, f_drift_sd=2.0,
              f_adc_bits=12, f_adc_range=50000.0,
              l_noise=0.0025, l_drift=0.005, l_scale_sd=0.006, l_adc_bits=12, l_adc_range=50000.0,
              spike_p=3e-5, jitter_sd=300e-6, clock_ppm_sd=100.0, drop_p=2e-4),
}


def seed_of(*parts):
    return [zlib.crc32(str(p).encode()) for p in parts]


# ----------------------------------------------------------------------------- tyre laws
def draw_laws(seed):
    rng = np.random.default_rng(seed_of("laws", seed))
    laws = {}
    for cond in CONDS:
        laws[cond] = {}
        for k in ("x1", "y1", "y2"):
            ref, (l1, l2), (v1, v2) = DEFAULT_LAWS[cond][k]
            laws[cond][k] = dict(at_reference=ref * (1 + rng.uniform(-0.03, 0.03)),
                                 load=[l1 + rng.uniform(-0.02, 0.02), l2],
                                 speed=[v1 + rng.uniform(-0.02, 0.02), v2])
    return laws


def law_value(law, fz, v):
    dl = (np.clip(fz, *LOAD_CLIP) - FZ_REF) / FZ_REF
    dv = (np.clip(np.abs(v), *SPEED_CLIP) - V_REF) / V_REF
    c = law["load"]; d = law["speed"]
    return law["at_reference"] * (1 + c[0] * dl + c[1] * dl * dl) * (1 + d[0] * dv + d[1] * dv * dv)


def curve(s, x1, y1, y2, eps):
    """mu(s) and dmu/ds, odd in s, plus the model-form deviation."""
    a = np.minimum(np.abs(s), 1.0)
    x0 = 1.0 - np.sqrt((1 - x1) ** 2 + (y2 - y1) * x1 ** 2 / y1)
    k = 2 * y1 / x1
    m = k * (1 - x0 / x1)
    par = y1 * (2 * a / x1 - a * a / x1 ** 2)
    lin = y2 + m * (a - 1)
    on = a <= x0
    mu = np.where(on, par, lin) + eps * y1 * np.sin(3 * np.pi * a)
    dmu = np.where(on, k * (1 - a / x1), m) + eps * y1 * 3 * np.pi * np.cos(3 * np.pi * a)
    dmu = np.where(np.abs(s) >= 1, 0.0, dmu)
    return np.sign(s) * mu, dmu


# ----------------------------------------------------------------------------- helpers
def biquad_lp(fc, zeta, dt):
    wn = 2 * np.pi * fc
    K = wn / np.tan(wn * dt / 2)
    a0 = K * K + 2 * zeta * wn * K + wn * wn
    b = np.array([wn * wn, 2 * wn * wn, wn * wn]) / a0
    a = np.array([1.0, 2 * (wn * wn - K * K) / a0, (K * K - 2 * zeta * wn * K + wn * wn) / a0])
    return b, a, 2 * zeta / wn   # low-frequency group delay


def lfilter2(b, a, X):
    """Causal biquad along axis 0 (time), columns in parallel; starts at rest on X[0]."""
    x0 = X[0].copy()
    Xd = X - x0
    Y = np.empty_like(X)
    z1 = np.zeros(X.shape[1]); z2 = np.zeros(X.shape[1])
    b0, b1, b2 = b; a1, a2 = a[1], a[2]
    for i in range(X.shape[0]):
        x = Xd[i]
        y = b0 * x + z1
        z1 = b1 * x - a1 * y + z2
        z2 = b2 * x - a2 * y
        Y[i] = y
    return Y + x0


def shaped_noise(rng, n, ncol, dt, shape):
    """Unit-RMS Gaussian noise per column with amplitude spectrum shape(f)."""
    nf = int(2 ** np.ceil(np.log2(n + 16)))
    W = np.fft.rfft(rng.standard_normal((nf, ncol)), axis=0)
    f = np.fft.rfftfreq(nf, dt)
    Y = np.fft.irfft(W * shape(f)[:, None], n=nf, axis=0)[:n]
    return Y / Y.std(axis=0, keepdims=True)


def interp_cols(tq, tg, Y):
    """Linear interpolation of each column of Y (on grid tg) at per-column times tq (list)."""
    return [np.interp(tq[j], tg, Y[:, j]) for j in range(Y.shape[1])]


# ----------------------------------------------------------------------------- schedules
def schedule(rng, drive, T_pk, T_lock, nbrk):
    """Piecewise-linear torque command (N m, >= 0) as breakpoints; manoeuvre list."""
    e = 1e-4
    t = rng.uniform(0.8, 1.2)
    bp = [(-PRE, 0.0), (t, 0.0)]
    if drive:
        types = ["ramp_spin", "plateaus"] + list(rng.choice(["ramp_spin", "plateaus", "ramp_release"], nbrk - 2))
    else:
        types = [str(rng.choice(["ramp_lock", "step_lock"])), str(rng.choice(["plateaus", "ramp_release"]))] \
            + list(rng.choice(["ramp_lock", "step_lock", "plateaus", "ramp_release"], nbrk - 2))
    rng.shuffle(types)
    man = []
    for typ in types:
        typ = str(typ)
        t0 = t
        if typ in ("ramp_lock", "ramp_spin"):
            L = rng.uniform(1.25, 1.4) * T_lock
            tr, th, trel = rng.uniform(0.8, 2.0), rng.uniform(0.4, 1.0), rng.uniform(0.2, 0.5)
            pts = [(t + tr, L), (t + tr + th, L), (t + tr + th + trel, 0.0)]
            lev = L / T_lock
        elif typ == "step_lock":
            L = 1.4 * T_lock
            th = rng.uniform(0.6, 1.0)
            pts = [(t + e, L), (t + th, L), (t + th + e, 0.0)]
            lev = 1.4
        elif typ == "plateaus":
            fr = [rng.uniform(0.30, 0.40), rng.uniform(0.55, 0.70), rng.uniform(0.82, 0.92)]
            pts = []; tt = t
            for f in fr:
                tt += 0.12; pts.append((tt, f * T_pk))
                tt += rng.uniform(0.3, 0.5); pts.append((tt, f * T_pk))
            tt += 0.25; pts.append((tt, 0.0))
            lev = fr
        else:  # ramp_release
            L = rng.uniform(0.98, 1.08) * T_pk
            tr, th, trel = rng.uniform(1.0, 2.0), rng.uniform(0.3, 0.6), rng.uniform(0.2, 0.4)
            pts = [(t + tr, L), (t + tr + th, L), (t + tr + th + trel, 0.0)]
            lev = L / T_pk
        bp += pts
        t = pts[-1][0]
        man.append(dict(type=typ, t_start=round(t0, 4), t_end_command=round(t, 4),
                        level=(lev if isinstance(lev, list) else float(lev)),
                        level_ref="peak torque R*Fz*y1" if typ in ("plateaus", "ramp_release") else "lock torque R*Fz*max(y1,y2)"))
        t += rng.uniform(1.0, 1.5)
        bp.append((t, 0.0))
    dur = t
    return np.array(bp), man, dur


# ----------------------------------------------------------------------------- effects
def draw_effect(rng, effect):
    U = rng.uniform
    if effect in ("clean", "clean_drive"):
        return {}
    if effect == "rolling_resistance":
        return dict(r0=U(0.0045, 0.0070), speed_coef=U(0.0, 0.3),
                    form="F_rr = -r0*(1 + speed_coef*(V/Vref - 1))*Fz")
    if effect == "relaxation_lag":
        return dict(sigma_m=U(0.10, 0.30), form="dF/dt = (F_ss - F)*|V|/sigma")
    if effect == "judder":
        return dict(f0_Hz=U(11, 17), alpha=U(0.2, 0.45), beta=U(-0.3, 0.3), run_sd=0.08,
                    rms_rel_Fz=U(0.015, 0.030), bandwidth_Hz=U(0.7, 1.5), gate_width=0.15,
                    form="A*Fz*g(s)*sqrt2*Re(z e^{i phi}), f = f0 (V/Vref)^alpha (Fz/Fzref)^beta (1+N(0,run_sd)), clip 8-25 Hz")
    if effect == "thermal":
        a = U(0.08, 0.15) * (1 if rng.random() < 0.5 else -1)
        return dict(a=a, W0_J=U(30e3, 60e3), sign="cleaning (rises)" if a > 0 else "glazing (falls)",
                    form="mu *= 1 + a*(1 - exp(-W/W0)), W = int |F||s|V dt per run")
    if effect == "sliding_velocity":
        return dict(b=U(0.08, 0.15), v_c_mps=U(0.8, 2.0), form="mu *= 1 - b*(1 - exp(-|s|V/v_c))")
    if effect == "asymmetry":
        k = int(rng.integers(1, 4))
        coords = sorted(rng.choice(["x1", "y1", "y2"], k, replace=False).tolist())
        fac = {c: float(1 + U(0.10, 0.20) * (1 if rng.random() < 0.5 else -1)) for c in coords}
        for c in ("x1", "y1", "y2"):
            fac.setdefault(c, 1.0)
        return dict(drive_factors=fac, form="driving-side x1,y1,y2 = braking laws * factors")
    if effect == "channel_delay":
        return dict(delay_s=U(0.004, 0.012), form="recorded force = F(t - delay)")
    if effect == "wheel_ovality":
        A1 = U(0.02, 0.04)
        return dict(A1=A1, A2=A1 * U(0.3, 0.6), phase1=U(0, 2 * np.pi), phase2=U(0, 2 * np.pi),
                    form="Fz_true *= 1 + A1 cos(theta+p1) + A2 cos(2 theta+p2); load channel blind to it")
    if effect == "rail_patch":
        return dict(drop=U(0.10, 0.20), edge_m=0.15,
                    patches_m=[[s1 := U(3, 9), s1 + U(1.5, 4)], [s2 := U(18, 40), s2 + U(1.5, 4)]],
                    form="mu *= 1 - drop*sum(box(x)), x = track position")
    raise ValueError(effect)


# ----------------------------------------------------------------------------- campaign
def generate(profile, effect, seed, outdir):
    t_start = time.time()
    P = PROFILES[profile]
    rng = np.random.default_rng(seed_of(profile, effect, seed))
    laws = draw_laws(seed)
    eff = draw_effect(rng, effect)
    drive_on = effect in DRIVE_EFFECTS
    dfac = eff.get("drive_factors", {"x1": 1.0, "y1": 1.0, "y2": 1.0})

    rig = dict(M_kg=rng.uniform(35e3, 45e3), J_kgm2=rng.uniform(18, 26), R_m=R0,
               tau_h_s=rng.uniform(0.04, 0.08), tau_motor_s=0.01, kappa=rng.uniform(0.02, 0.05),
               tau_v_per_mps=0.107, Ti_s=1.5, load_vib_rms=0.004, eps_model=rng.uniform(0.002, 0.004))
    eps = rig["eps_model"]
    eV = rng.normal(0, P["eV_sd"])
    cal = rng.normal(0, P["cal_sd"])
    rec = dict(P, e_V=eV, Reff_residual=cal, clock_ppm=rng.normal(0, P["clock_ppm_sd"]),
               load_scale=1 + rng.normal(0, P["l_scale_sd"]))

    # ---- runs
    runs = []
    rid = 0
    for cond in CONDS:
        for L in LOADS_KN:
            for S in SPEEDS_KMH:
                scen = f"{cond}_{L:g}kN_{S:g}kmh"
                for direction, nrun in (("brake", 3), ("drive", 2 if drive_on else 0)):
                    for _ in range(nrun):
                        rid += 1
                        runs.append(dict(run=rid, scenario=scen, cond=cond, wet=int(cond == "wet"),
                                         Fz_nom=L * 1000, V_nom=S / 3.6, direction=direction))
    nr = len(runs)
    for r in runs:
        side = r["direction"]
        f = dfac if side == "drive" else {"x1": 1.0, "y1": 1.0, "y2": 1.0}
        lw = laws[r["cond"]]
        x1n, y1n, y2n = (law_value(lw[k], r["Fz_nom"], r["V_nom"]) * f[k] for k in ("x1", "y1", "y2"))
        r["R"] = R0 * (1 + rng.normal(0, 0.0005))
        r["Fz_set"] = r["Fz_nom"] * (1 + rng.normal(0, 0.01))
        r["V_set"] = r["V_nom"] * (1 + rng.normal(0, 0.01))
        nbrk = 4 if rng.random() < 0.75 else 3
        T_pk = r["R"] * r["Fz_nom"] * y1n
        T_lock = r["R"] * r["Fz_nom"] * max(y1n, y2n)
        r["bp"], r["manoeuvres"], r["duration"] = schedule(rng, side == "drive", T_pk, T_lock, nbrk)
        r["s_lim"] = rng.uniform(0.8, 1.3, len(r["manoeuvres"])) if side == "drive" else None
        r["x_start"] = rng.uniform(-1, 1)
        r["spin_hold_s"] = rng.uniform(0.3, 0.6) if side == "drive" else 0.0
        r["ripple"] = (rng.uniform(3, 6), rng.uniform(0, 2 * np.pi))
        if effect == "judder":
            r["judder_run_factor"] = 1 + rng.normal(0, eff["run_sd"])

    Tmax = max(r["duration"] for r in runs) + 0.05
    tg = np.arange(-PRE, Tmax, DT)
    T = len(tg)

    # per-run constant arrays
    A = lambda key: np.array([r[key] for r in runs], float)
    R = A("R"); Fz_set = A("Fz_set"); Vset0 = A("V_set"); wet = A("wet")
    is_drive = np.array([r["direction"] == "drive" for r in runs])
    coef = {}
    for k in ("x1", "y1", "y2"):
        ref = np.array([laws[r["cond"]][k]["at_reference"] * (dfac[k] if r["direction"] == "drive" else 1.0) for r in runs])
        l1 = np.array([laws[r["cond"]][k]["load"][0] for r in runs]); l2 = np.array([laws[r["cond"]][k]["load"][1] for r in runs])
        v1 = np.array([laws[r["cond"]][k]["speed"][0] for r in runs]); v2 = np.array([laws[r["cond"]][k]["speed"][1] for r in runs])
        coef[k] = (ref, l1, l2, v1, v2)

    def laws_now(fz, v):
        dl = (np.clip(fz, *LOAD_CLIP) - FZ_REF) / FZ_REF
        dv = (np.clip(v, *SPEED_CLIP) - V_REF) / V_REF
        out = []
        for k in ("x1", "y1", "y2"):
            ref, l1, l2, v1, v2 = coef[k]
            out.append(ref * (1 + l1 * dl + l2 * dl * dl) * (1 + v1 * dv + v2 * dv * dv))
        return out

    # command arrays, limiter thresholds, set speed
    CMD = np.empty((T, nr)); SLIM = np.full((T, nr), np.inf)
    for j, r in enumerate(runs):
        CMD[:, j] = np.interp(tg, r["bp"][:, 0], r["bp"][:, 1])
        if r["s_lim"] is not None:
            for m, sl in zip(r["manoeuvres"], r["s_lim"]):
                SLIM[(tg >= m["t_start"]) & (tg < m["t_end_command"] + 1.0), j] = sl
    per = np.array([r["ripple"][0] for r in runs]); ph = np.array([r["ripple"][1] for r in runs])
    VSET = Vset0 * (1 + 0.003 * np.sin(2 * np.pi * tg[:, None] / per + ph))
    FZVIB = Fz_set * rig["load_vib_rms"] * shaped_noise(rng, T, nr, DT,
                                                        lambda f: ((f > 2) & (f < 8)).astype(float))

    M = rig["M_kg"]; J = rig["J_kgm2"]
    Kp = M / (rig["tau_v_per_mps"] * Vset0); Ki = Kp / rig["Ti_s"]
    a_lag = np.where(is_drive, 1 - np.exp(-DT / rig["tau_motor_s"]), 1 - np.exp(-DT / rig["tau_h_s"]))
    kappa = rig["kappa"]

    # ---- state
    V = Vset0.copy(); w = V / R; th = rng.uniform(0, 2 * np.pi, nr); x = A("x_start")
    I = np.zeros(nr); p = np.zeros(nr); F = np.zeros(nr); W = np.zeros(nr)
    latched = np.zeros(nr, bool); w_hold = np.zeros(nr); t_latch = np.zeros(nr)
    hold_dur = np.array([r["spin_hold_s"] for r in runs]); Kw = J / 0.02
    S_ = np.empty((T, nr)); F_ = np.empty((T, nr)); FZ_ = np.empty((T, nr)); FZM_ = np.empty((T, nr))
    V_ = np.empty((T, nr)); TH_ = np.empty((T, nr)); X_ = np.empty((T, nr)); X1_ = np.empty((T, nr))

    ov = effect == "wheel_ovality"; th_on = effect == "thermal"; sv_on = effect == "sliding_velocity"
    patch_on = effect == "rail_patch"
    for i in range(T):
        s = (w * R - V) / V
        fzm = Fz_set + kappa * F + FZVIB[i]
        fz = fzm * (1 + eff["A1"] * np.cos(th + eff["phase1"]) + eff["A2"] * np.cos(2 * th + eff["phase2"])) if ov else fzm
        x1, y1, y2 = laws_now(fz, V)
        mu, dmu = curve(s, x1, y1, y2, eps)
        mult = 1.0
        if th_on:
            mult = 1 + eff["a"] * (1 - np.exp(-W / eff["W0_J"]))
        if sv_on:
            mult = 1 - eff["b"] * (1 - np.exp(-np.abs(s) * V / eff["v_c_mps"]))
        if patch_on:
            box = 0.0
            for a_, b_ in eff["patches_m"]:
                box = box + 0.5 * (np.tanh((x - a_) / eff["edge_m"]) - np.tanh((x - b_) / eff["edge_m"]))
            mult = 1 - eff["drop"] * box
        F = mu * mult * fz
        dF = dmu * mult * fz
        # torques
        new = ~latched & (s > SLIM[i]) & (CMD[i] > 0)
        w_hold = np.where(new, w, w_hold); t_latch = np.where(new, tg[i], t_latch)
        latched = (latched | new) & (CMD[i] > 0)
        holding = latched & (tg[i] - t_latch < hold_dur)
        p = p + a_lag * (CMD[i] * np.where(latched, 0.0, 1.0) - p)
        p = np.where(holding, R * F, p)
        torque = np.where(is_drive, np.where(holding, R * F + Kw * (w_hold - w), p), -p)
        f = (-R * F + torque) / J
        dfdw = -R * dF * (R / V) / J
        w_new = np.maximum(w + DT * f / np.maximum(1 - DT * dfdw, 0.5), 0.0)
        # store
        S_[i] = s; F_[i] = F; FZ_[i] = fz; FZM_[i] = fzm; V_[i] = V; TH_[i] = th; X_[i] = x; X1_[i] = x1
        # vehicle
        th = th + 0.5 * (w + w_new) * DT
        W = W + np.abs(F * s) * V * DT
        err = VSET[i] - V
        V = V + DT * (F + Kp * err + Ki * I) / M
        I = I + DT * err
        x = x + V * DT
        w = w_new

    # ---- transmitted hub force (truth-side effects on the force)
    Fhub = F_.copy()
    if effect == "relaxation_lag":
        al = 1 - np.exp(-DT * np.abs(V_) / eff["sigma_m"])
        y = F_[0].copy()
        for i in range(T):
            y = y + al[i] * (F_[i] - y)
            Fhub[i] = y
    if effect == "rolling_resistance":
        Fhub = Fhub - eff["r0"] * (1 + eff["speed_coef"] * (V_ / V_REF - 1)) * FZ_
    if effect == "judder":
        fj = eff["f0_Hz"] * (V_ / V_REF) ** eff["alpha"] * (FZ_ / FZ_REF) ** eff["beta"] \
            * np.array([r["judder_run_factor"] for r in runs])
        fj = np.clip(fj, 8.0, 25.0)
        phi = 2 * np.pi * np.cumsum(fj, axis=0) * DT
        bw = eff["bandwidth_Hz"]
        z = (shaped_noise(rng, T, nr, DT, lambda f: np.exp(-0.5 * (f / bw) ** 2))
             + 1j * shaped_noise(rng, T, nr, DT, lambda f: np.exp(-0.5 * (f / bw) ** 2))) / np.sqrt(2)
        u = np.clip((np.abs(S_) - X1_) / eff["gate_width"], 0, 1)
        g = u * u * (3 - 2 * u)
        Fhub = Fhub + eff["rms_rel_Fz"] * FZ_ * g * np.sqrt(2) * np.real(z * np.exp(1j * phi))
    if effect == "channel_delay":
        Fd = np.empty_like(Fhub)
        for j in range(nr):
            Fd[:, j] = np.interp(tg - eff["delay_s"], tg, Fhub[:, j])
        Fhub = Fd

    # ---- recorder: analogue chains
    b, a, _ = biquad_lp(P["amp_fc"], P["amp_zeta"], DT)
    Fa = lfilter2(b, a, Fhub)
    b, a, d_align = biquad_lp(P["aa_fc"], 1 / np.sqrt(2), DT)
    FL = lfilter2(b, a, np.concatenate([Fa, FZM_], axis=1))
    Ff, Lf = FL[:, :nr], FL[:, nr:]
    rec["d_align_s"] = d_align

    fs = P["fs"]; Ts = 1 / fs
    cpr = 4 * P["enc_lines"]; G = P["enc_gate"]
    out_rows = []
    free_stats = []
    Lnoise_drift = shaped_noise(rng, T, nr, DT, lambda f: 1.0 / (1 + (f / 0.05) ** 2))
    if P["speed_sensor"] == "doppler_radar":
        Vn = shaped_noise(rng, T, nr, DT, lambda f: 1.0 / np.sqrt(1 + (f / P["radar_fc"]) ** 2))
    else:
        Vn = shaped_noise(rng, T, nr, DT, lambda f: 1.0 / np.sqrt(1 + (f / 5.0) ** 2))
    q_f = 2 * P["f_adc_range"] / 2 ** P["f_adc_bits"]
    q_l = P["l_adc_range"] / 2 ** P["l_adc_bits"]
    n_spikes = 0
    run_truth = []
    for j, r in enumerate(runs):
        n = int(np.floor(r["duration"] * fs))
        k = np.arange(n)
        jit = np.clip(rng.normal(0, P["jitter_sd"], n), -0.4 * Ts, 0.4 * Ts); jit[0] = 0
        t = k * Ts * (1 + rec["clock_ppm"] * 1e-6) + jit
        if P["drop_p"] > 0:
            keep = rng.random(n) >= P["drop_p"]; keep[0] = True
            t = t[keep]
        n = len(t)
        tc = t - d_align
        # encoder
        ph_e = rng.uniform(0, 1)
        cnt = lambda tt: np.floor(np.interp(tt, tg, TH_[:, j]) * cpr / (2 * np.pi) + ph_e)
        w_m = (cnt(tc + G / 2) - cnt(tc - G / 2)) * 2 * np.pi / (cpr * G)
        # vehicle speed
        Vt = np.interp(tc, tg, V_[:, j])
        if P["speed_sensor"] == "doppler_radar":
            sd = np.sqrt((P["radar_rel"] * Vt) ** 2 + P["radar_abs"] ** 2)
            V_m = Vt * (1 + eV) + sd * np.interp(tc, tg, Vn[:, j])
            V_m = np.round(V_m / P["radar_res"]) * P["radar_res"]
        else:
            ph_f = rng.uniform(0, 1)
            cx = lambda tt: np.floor(np.interp(tt, tg, X_[:, j]) * P["fw_counts_per_m"] * (1 + eV) + ph_f)
            V_m = (cx(tc + P["fw_gate"] / 2) - cx(tc - P["fw_gate"] / 2)) / (P["fw_counts_per_m"] * P["fw_gate"])
            V_m = V_m * (1 + P["fw_bounce"] * np.interp(tc, tg, Vn[:, j]))
        R_eff = R0 * (1 + eV) * (1 + cal)   # roll-out calibrated against the speed sensor
        slip = w_m * R_eff / V_m - 1
        # force
        sig_f = np.sqrt(P["f_noise_const"] ** 2 + (P["f_noise_prop"] * r["Fz_nom"]) ** 2)
        off = rng.normal(0, P["f_off_sd"]); drift = rng.normal(0, P["f_drift_sd"])
        force = np.interp(t, tg, Ff[:, j]) + rng.normal(0, sig_f, n) + off + drift * t
        sp = rng.random(n) < P["spike_p"]
        n_sp = int(sp.sum()); n_spikes += n_sp
        force[sp] += rng.choice([-1, 1], n_sp) * rng.uniform(0.05, 0.15, n_sp) * r["Fz_nom"]
        force = np.round(force / q_f) * q_f
        # load
        load = np.interp(t, tg, Lf[:, j]) * rec["load_scale"] \
            + P["l_drift"] * r["Fz_nom"] * np.interp(t, tg, Lnoise_drift[:, j]) \
            + rng.normal(0, P["l_noise"] * r["Fz_nom"], n)
        load = np.round(load / q_l) * q_l
        out_rows.append((r, t, slip, load, V_m, force))
        # stats / truth
        st = np.interp(t, tg, S_[:, j]); cmd = np.interp(t, tg, CMD[:, j])
        free = (np.abs(st) < 2e-3) & (cmd == 0)
        brk = np.abs(st) > 0.01
        free_stats.append((r["scenario"], r["direction"], slip[free].std(), slip[free].mean(),
                           force[free].std(), force[free].mean(), r["Fz_nom"]))
        run_truth.append(dict(run=r["run"], scenario=r["scenario"], direction=r["direction"],
                              n_samples=int(n), duration_s=float(t[-1]),
                              true_set_load_N=r["Fz_set"], true_set_speed_mps=r["V_set"],
                              true_mean_load_in_slip_N=float(np.interp(t, tg, FZ_[:, j])[brk].mean()) if brk.any() else None,
                              true_mean_speed_in_slip_mps=float(Vt[brk].mean()) if brk.any() else None,
                              true_min_speed_mps=float(Vt.min()),
                              rolling_radius_m=r["R"], manoeuvres=r["manoeuvres"],
                              limiter_s_lim=None if r["s_lim"] is None else r["s_lim"].tolist(),
                              spin_hold_s=r["spin_hold_s"],
                              track_start_m=r["x_start"], force_offset_N=off, force_drift_Nps=drift,
                              spikes=n_sp,
                              **({"judder_run_factor": r["judder_run_factor"]} if "judder_run_factor" in r else {})))

    # ---- write CSV
    name = f"{profile}_{effect}_{seed}"
    os.makedirs(outdir, exist_ok=True)
    csv = os.path.join(outdir, name + ".csv")
    with open(csv, "w") as fh:
        fh.write("run,scenario,time_s,slip,load_N,speed_mps,wetness,force_N\n")
        for r, t, slip, load, V_m, force in out_rows:
            M_ = np.column_stack([t, slip, load, V_m, force])
            np.savetxt(fh, M_, fmt=f"{r['run']},{r['scenario']},%.6f,%.6f,%.1f,%.5f,{r['wet']},%.2f")

    # ---- truth JSON
    scen_truth = {}
    for cond in CONDS:
        for L in LOADS_KN:
            for S in SPEEDS_KMH:
                scen = f"{cond}_{L:g}kN_{S:g}kmh"
                lw = laws[cond]
                br = {k: float(law_value(lw[k], L * 1000, S / 3.6)) for k in ("x1", "y1", "y2")}
                d = dict(load_N=L * 1000, speed_mps=S / 3.6, wetness=int(cond == "wet"), braking=br)
                if drive_on:
                    d["driving"] = {k: br[k] * dfac[k] for k in br}
                scen_truth[scen] = d
    y1_ref = {c: law_value(laws[c]["y1"], FZ_REF, V_REF) for c in CONDS}
    size = {}
    if effect == "rolling_resistance":
        size = dict(rel_peak_dry=eff["r0"] / y1_ref["dry"], rel_peak_wet=eff["r0"] / y1_ref["wet"])
    elif effect == "judder":
        size = dict(rms_rel_peak_dry=eff["rms_rel_Fz"] / y1_ref["dry"], rms_rel_peak_wet=eff["rms_rel_Fz"] / y1_ref["wet"])
    elif effect == "thermal":
        size = dict(max_rel=eff["a"])
    elif effect == "sliding_velocity":
        size = {f"rel_at_lock_{S:g}kmh": -eff["b"] * (1 - np.exp(-S / 3.6 / eff["v_c_mps"])) for S in SPEEDS_KMH}
        size.update({f"rel_at_peak_dry_{S:g}kmh": -eff["b"] * (1 - np.exp(-0.15 * S / 3.6 / eff["v_c_mps"])) for S in SPEEDS_KMH})
    elif effect == "asymmetry":
        size = {k: v - 1 for k, v in dfac.items()}
    elif effect == "wheel_ovality":
        size = dict(load_amplitude_rel=eff["A1"] + eff["A2"])
    elif effect == "rail_patch":
        size = dict(rel=-eff["drop"])
    elif effect == "relaxation_lag":
        size = {f"tau_s_{S:g}kmh": eff["sigma_m"] / (S / 3.6) for S in SPEEDS_KMH}
    elif effect == "channel_delay":
        size = dict(delay_samples=eff["delay_s"] * fs)
    truth = dict(name=name, generator="scripts/independent-rig-2/gen.py", synthetic=True,
                 profile=profile, seed=seed, effect=dict(name=effect, params=eff, size=size),
                 has_driving_runs=drive_on,
                 sign_convention="ISO 8855: braking negative slip and force",
                 laws=laws, laws_note="x1,y1,y2 = at_reference*(1+c1*dl+c2*dl^2)*(1+c1*dv+c2*dv^2); driving side * drive_factors (asymmetry)",
                 model_form_deviation=dict(eps=eps, form="mu += eps*y1*sin(3*pi*s), |s|<=1"),
                 rig=rig, recorder={k: (float(v) if isinstance(v, (np.floating, float)) else v) for k, v in rec.items()},
                 scenarios=scen_truth, runs=run_truth, force_spikes_total=n_spikes,
                 residual_force_lag_s=biquad_lp(P["amp_fc"], P["amp_zeta"], DT)[2])
    with open(os.path.join(outdir, name + ".json"), "w") as fh:
        json.dump(truth, fh, indent=1, default=lambda o: o.tolist() if hasattr(o, "tolist") else float(o))
    el = time.time() - t_start
    return name, el, os.path.getsize(csv), free_stats


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--seeds", nargs=2, type=int, required=True, metavar=("FIRST", "LAST"))
    ap.add_argument("--only", nargs="+", default=None, metavar="NAME")
    ap.add_argument("--nshard", type=int, default=1)
    ap.add_argument("--shard", type=int, default=0)
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args(argv)
    jobs = []
    for seed in range(a.seeds[0], a.seeds[1] + 1):
        for prof in PROFILES:
            for eff in EFFECTS:
                name = f"{prof}_{eff}_{seed}"
                if a.only and eff not in a.only and name not in a.only:
                    continue
                jobs.append((prof, eff, seed))
    if a.only:
        bad = [o for o in a.only if o not in EFFECTS and not any(f"{p}_{e}_{s}" == o for p, e, s in jobs)]
        if bad:
            sys.exit(f"unknown --only names: {bad}; effects are {EFFECTS}")
    jobs = jobs[a.shard::a.nshard]
    for prof, eff, seed in jobs:
        name, el, sz, _ = generate(prof, eff, seed, a.out)
        if not a.quiet:
            print(f"{name}: {sz / 1e6:.1f} MB in {el:.1f} s", flush=True)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Independent SYNTHETIC test-data generator for a tyre-on-rail (QUALITYRAIL) diagnosis tool.

Written blind (without reading the tool's code).  Everything produced here is synthetic.
See README.md for every model choice.  numpy only.

    python gen.py --out DIR --seeds A B [--only NAME ...] [--nshard N --shard K]
"""
import argparse
import json
import math
import os
import sys
import time

import numpy as np

# ----------------------------------------------------------------------------- constants
PROFILES = ["E", "F"]
EFFECTS = ["clean", "clean_drive", "rolling_resistance", "relaxation_lag", "judder",
           "thermal", "sliding_velocity", "asymmetry", "channel_delay",
           "outside_outofround", "outside_zerodrift"]
DRIVE_EFFECTS = ("clean_drive", "asymmetry")

FS_FAST = 4000.0          # internal "analogue" simulation rate (Hz)
H_ODE = 1e-3              # wheel-dynamics integration step (s)
R_WHEEL = 0.49            # rolling radius (m)
J_WHEEL = 15.0            # wheel + brake inertia (kg m^2)
F_REF = 25500.0           # reference load (N) of the laws
V_REF = 8.4 / 3.6         # reference speed (m/s) of the laws
V_MAX = 16.3 / 3.6        # highest matrix speed (m/s)
TRACK_M = 80.0            # usable track length (m)
HEADER = "run,scenario,time_s,slip,load_N,speed_mps,wetness,force_N"


def scenarios():
    out = []
    for wet in (0, 1):
        for load_kn in (18.5, 25.5, 30.5):
            for kmh in (4.0, 8.4, 16.3):
                out.append((wet, load_kn, kmh, ""))
    out.append((0, 28.0, 15.0, "val_"))
    out.append((1, 23.0, 5.0, "val_"))
    res = []
    for wet, load_kn, kmh, pre in out:
        name = f"{pre}{'wet' if wet else 'dry'}_{load_kn:g}kN_{kmh:g}kmh"
        res.append(dict(name=name, wet=wet, load_N=load_kn * 1000.0, speed_mps=kmh / 3.6,
                        kmh=kmh))
    return res


SCEN = scenarios()


# ----------------------------------------------------------------------------- tyre curve
def curve_consts(x1, y1, y2):
    """x0 (tangent point), p(x0) and the slope of the tangent line through C(1, y2)."""
    x0 = 1.0 - np.sqrt((1.0 - x1) ** 2 + (y2 - y1) * x1 ** 2 / y1)
    pD = y1 * (2.0 * x0 / x1 - x0 ** 2 / x1 ** 2)
    slope = (y2 - pD) / (1.0 - x0)
    return x0, pD, slope


def mu_curve(s, x1, y1, y2):
    """QUALITYRAIL curve, odd in slip, mu = y2 beyond |s| = 1.  Vectorised."""
    a = np.minimum(np.abs(s), 1.0)
    x0, pD, slope = curve_consts(x1, y1, y2)
    par = y1 * (2.0 * a / x1 - a ** 2 / x1 ** 2)
    lin = pD + slope * (a - x0)
    return np.sign(s) * np.where(a <= x0, par, lin)


def tangency_selfcheck():
    for (x1, y1, y2) in [(0.15, 0.6, 0.65), (0.12, 0.4, 0.3), (0.2, 0.5, 0.5)]:
        x0, pD, slope = curve_consts(x1, y1, y2)
        dpar = y1 * (2.0 / x1 - 2.0 * x0 / x1 ** 2)
        assert abs(dpar - slope) < 1e-9, "tangent slope mismatch"
        assert abs(pD + slope * (1 - x0) - y2) < 1e-12, "line misses C"
        e = 1e-7
        assert abs(mu_curve(np.array([x0 + e]), x1, y1, y2)[0]
                   - mu_curve(np.array([x0 - e]), x1, y1, y2)[0]) < 1e-6


# ----------------------------------------------------------------------------- laws
BASE_LAWS = {
    # coordinate = ref * (Fz/F_REF)^a * g(V),  g = (V/V_REF)^b  ("pow")  or exp(b (V/V_REF - 1)) ("exp")
    "dry": {"x1": [0.150, 0.22, 0.03, "pow"], "y1": [0.600, -0.08, -0.025, "exp"],
            "y2": [0.650, -0.06, -0.035, "exp"]},
    "wet": {"x1": [0.120, 0.12, -0.03, "pow"], "y1": [0.400, -0.07, -0.05, "exp"],
            "y2": [0.300, -0.06, -0.16, "exp"]},
}


def draw_laws(seed):
    """Laws depend on the seed only (shared by both profiles and all effects of a seed)."""
    rng = np.random.default_rng([int(seed), 777])
    laws = {}
    for cond in ("dry", "wet"):
        laws[cond] = {}
        for c in ("x1", "y1", "y2"):
            ref, a, b, vform = BASE_LAWS[cond][c]
            laws[cond][c] = dict(ref=ref * (1 + 0.03 * rng.uniform(-1, 1)),
                                 load_exp=a * (1 + 0.2 * rng.uniform(-1, 1)),
                                 speed_coef=b * (1 + 0.2 * rng.uniform(-1, 1)),
                                 speed_form=vform)
    return laws


def law_value(law, Fz, V):
    qF = np.asarray(Fz) / F_REF
    qV = np.maximum(np.abs(np.asarray(V)), 0.3) / V_REF
    g = qV ** law["speed_coef"] if law["speed_form"] == "pow" else np.exp(law["speed_coef"] * (qV - 1.0))
    return law["ref"] * qF ** law["load_exp"] * g


def coords(laws, wet, Fz, V):
    L = laws["wet" if wet else "dry"]
    return law_value(L["x1"], Fz, V), law_value(L["y1"], Fz, V), law_value(L["y2"], Fz, V)


# ----------------------------------------------------------------------------- signal helpers
def smoothstep(x):
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3 - 2 * x)


def fft_filter(x, H):
    """Apply frequency response H(f) (callable, f in Hz) to x sampled at FS_FAST.
    The signal is padded with a linear ramp back to its first value to avoid wrap-around jumps."""
    n = len(x)
    npad = int(3.0 * FS_FAST)
    N = next_fast(n + npad)
    pad = np.linspace(x[-1], x[0], N - n + 2)[1:-1]
    xx = np.concatenate([x, pad])
    f = np.fft.rfftfreq(N, 1.0 / FS_FAST)
    return np.fft.irfft(np.fft.rfft(xx) * H(f), N)[:n]


def lag1(x, tau):
    if tau <= 0:
        return x.copy()
    return fft_filter(x, lambda f: 1.0 / (1.0 + 2j * np.pi * f * tau))


def band_noise(rng, n, fc, bw):
    """Unit-RMS Gaussian narrow-band noise around fc (Hz) with Gaussian band of std bw (Hz)."""
    N = next_fast(n)
    w = rng.standard_normal(N)
    f = np.fft.rfftfreq(N, 1.0 / FS_FAST)
    X = np.fft.rfft(w) * np.exp(-0.5 * ((f - fc) / bw) ** 2)
    y = np.fft.irfft(X, N)[:n]
    return y / (np.std(y) + 1e-300)


def next_fast(n):
    """Smallest 2^a 3^b 5^c >= n (fast FFT length)."""
    best = 1 << int(n - 1).bit_length()
    p3 = 1
    while p3 < best:
        p35 = p3
        while p35 < best:
            q = p35
            while q < n:
                q *= 2
            best = min(best, q)
            p35 *= 5
        p3 *= 3
    return best


def low_noise(rng, n, fcut):
    """Unit-RMS Gaussian low-pass noise (Gaussian spectrum of std fcut Hz), n samples at FS_FAST.
    Generated on a coarse grid (>= 20 fcut) and linearly interpolated."""
    fs_c = max(20.0 * fcut, 20.0)
    m = int(n / FS_FAST * fs_c) + 8
    N = next_fast(max(m, 64))
    w = rng.standard_normal(N)
    f = np.fft.rfftfreq(N, 1.0 / fs_c)
    y = np.fft.irfft(np.fft.rfft(w) * np.exp(-0.5 * (f / fcut) ** 2), N)
    y = np.interp(np.arange(n) / FS_FAST, np.arange(N) / fs_c, y)
    return y / (np.std(y) + 1e-300)


def fir_lowpass(fc, ntap=321):
    """Windowed-sinc (Blackman) linear-phase FIR at FS_FAST; applied centred = zero phase."""
    m = np.arange(ntap) - (ntap - 1) / 2
    h = np.sinc(2 * fc / FS_FAST * m) * np.blackman(ntap)
    return h / h.sum()


FIR_E = fir_lowpass(160.0)


def zero_phase_fir(x, h=FIR_E):
    k = (len(h) - 1) // 2
    xx = np.concatenate([np.full(k, x[0]), x, np.full(k, x[-1])])
    return np.convolve(xx, h, mode="valid")


def sample_at(tg, x, t):
    return np.interp(t, tg, x)


def block_mean(tg, x, t_end, Ts):
    """Mean of x over [t_end - Ts, t_end] (block-mean ADC), via the running integral."""
    dt = 1.0 / FS_FAST
    I = np.concatenate([[0.0], np.cumsum(x) * dt])
    te = np.concatenate([tg, [tg[-1] + dt]])
    return (np.interp(t_end, te, I) - np.interp(t_end - Ts, te, I)) / Ts


# ----------------------------------------------------------------------------- manoeuvre shapes
SHAPES = ["power", "smoothstep", "exp_ease", "sine_power"]


def draw_shape(rng):
    name = SHAPES[rng.integers(len(SHAPES))]
    if name == "power":
        p = float(rng.uniform(0.6, 2.2))
    elif name == "exp_ease":
        p = float(rng.choice([-1, 1]) * rng.uniform(1.0, 4.0))
    elif name == "sine_power":
        p = float(rng.uniform(0.7, 1.6))
    else:
        p = 0.0
    return name, p


def shape_fn(name, p, u):
    u = np.clip(u, 0.0, 1.0)
    if name == "power":
        return u ** p
    if name == "smoothstep":
        return u * u * (3 - 2 * u)
    if name == "exp_ease":
        return (1 - np.exp(-p * u)) / (1 - np.exp(-p))
    if name == "sine_power":
        return np.sin(0.5 * np.pi * u) ** p
    raise ValueError(name)


def plan_run(rng, V, drive):
    """Sequence of manoeuvres fitting a track of ~80 m at speed V."""
    t_track = TRACK_M * rng.uniform(0.85, 0.95) / V   # usable part of the ~80 m track
    t = float(rng.uniform(0.9, 1.2))          # leading free rolling
    mans = []
    kinds_cycle = None
    if drive:
        first = "brake" if rng.random() < 0.5 else "drive"
        kinds_cycle = [first, "drive" if first == "brake" else "brake"]
    while len(mans) < 4:
        ramp = 1.0 + 3.0 * rng.random() ** 2.5
        hold = float(rng.uniform(0.2, 0.5))
        rel = float(rng.uniform(0.15, 0.35))
        free = float(rng.uniform(0.9, 1.1))
        need_min = 2 if drive else 1
        if t + ramp + hold + rel + free > t_track and len(mans) >= need_min:
            break
        kind = kinds_cycle[len(mans) % 2] if drive else "brake"
        ctrl = "slip" if rng.random() < 0.5 else "torque"
        shp, sp = draw_shape(rng)
        m = dict(kind=kind, ctrl=ctrl, t_start=t, ramp_s=ramp, hold_s=hold, release_s=rel,
                 free_after_s=free, shape=shp, shape_param=sp)
        if ctrl == "slip":
            m["target_slip"] = float(rng.uniform(0.9, 1.0))
        else:
            m["torque_factor"] = float(rng.uniform(1.1, 1.3))
            if kind == "drive":
                m["drive_slip_limit"] = float(rng.uniform(0.92, 1.0))
        mans.append(m)
        t += ramp + hold + rel + free
    return mans, t


def integrate_torque(T, Fz, V, par, s_lo, s_hi):
    """Wheel dynamics J dw/dt = T - R F, with omega R = V (1 + s) and V ~ const:
    ds/dt = R (T - R Fz mu(s)) / (J V).  Linearly-implicit (Rosenbrock-Euler) step, L-stable on
    the stiff low-slip branch.  Uses the steady base curve (effects are applied afterwards)."""
    x1, y1, y2 = par
    x0, pD, slope = [float(v) for v in curve_consts(x1, y1, y2)]
    n = len(T)
    out = np.zeros(n)
    si = 0.0
    h = H_ODE
    R = R_WHEEL
    inv_x1 = 1.0 / x1
    for i in range(1, n):
        k = R / (J_WHEEL * V[i])
        a = si if si >= 0 else -si
        sg = 1.0 if si >= 0 else -1.0
        if a <= x0:
            m = y1 * (2 * a * inv_x1 - a * a * inv_x1 * inv_x1)
            dm = y1 * (2 * inv_x1 - 2 * a * inv_x1 * inv_x1)
        elif a < 1.0:
            m = pD + slope * (a - x0)
            dm = slope
        else:
            m = y2
            dm = 0.0
        RF = R * Fz[i]
        g = k * (T[i] - RF * sg * m)
        gp = -k * RF * dm
        den = 1.0 - h * gp
        if den < 0.5:
            den = 0.5
        si = si + h * g / den
        if si < s_lo:
            si = s_lo
        elif si > s_hi:
            si = s_hi
        out[i] = si
    return out


# ----------------------------------------------------------------------------- effect parameters
def draw_effect(eff, rng):
    e = {"name": eff}
    if eff in ("clean", "clean_drive"):
        e["form"] = "none"
    elif eff == "rolling_resistance":
        form = ["constant", "speed_linear", "speed_quadratic", "load_power"][rng.integers(4)]
        e["form"] = form
        if form == "constant":
            e["c0"] = rng.uniform(0.005, 0.015)
        elif form == "speed_linear":
            e["c0"] = rng.uniform(0.005, 0.009)
            e["c1_per_mps"] = rng.uniform(0.0004, (0.015 - e["c0"]) / V_MAX)
        elif form == "speed_quadratic":
            e["c0"] = rng.uniform(0.005, 0.009)
            e["c2_per_mps2"] = rng.uniform(0.0001, (0.015 - e["c0"]) / V_MAX ** 2)
        else:
            e["c0"] = rng.uniform(0.006, 0.012)
            e["load_exp"] = rng.uniform(-0.3, 0.3)
        e["formula"] = {"constant": "F_rr = c0*Fz",
                        "speed_linear": "F_rr = Fz*(c0 + c1*|V|)",
                        "speed_quadratic": "F_rr = Fz*(c0 + c2*V^2)",
                        "load_power": "F_rr = c0*Fz*(Fz/25500)^load_exp"}[form] + \
            "; force_true -= F_rr (opposes motion, always present)"
    elif eff == "relaxation_lag":
        e["form"] = ["lag1_force", "lag2_force", "lag1_slip"][rng.integers(3)]
        e["sigma_m"] = rng.uniform(0.1, 0.4)
        e["formula"] = {"lag1_force": "dF/dt = (F_ss(s) - F)*|V|/sigma",
                        "lag2_force": "two cascaded first-order lags, each sigma/(2|V|) (same mean delay)",
                        "lag1_slip": "ds_eff/dt = (s - s_eff)*|V|/sigma; F = F_ss(s_eff)"}[e["form"]]
    elif eff == "judder":
        e["form"] = ["gauss_band", "resonant", "fm_tone"][rng.integers(3)]
        e["fc0_Hz"] = rng.uniform(10.0, 20.0)
        e["fc_speed_exp"] = rng.uniform(0.1, 0.4) * rng.choice([-1, 1])
        e["fc_load_exp"] = rng.uniform(-0.3, 0.3)
        e["fc_run_spread"] = 0.06
        e["amp_rms_rel"] = rng.uniform(0.025, 0.05)
        e["onset_frac"] = rng.uniform(0.02, 0.8)
        if e["form"] == "gauss_band":
            e["bw_rel"] = rng.uniform(0.05, 0.12)
        elif e["form"] == "resonant":
            e["Q"] = rng.uniform(4.0, 10.0)
        else:
            e["fm_depth"] = rng.uniform(0.03, 0.08)
            e["am_depth"] = rng.uniform(0.15, 0.35)
        e["formula"] = ("F += amp_rms_rel*F_ss*n(t)*w(|s|); n unit-RMS narrow-band noise at fc_run; "
                        "fc_run = fc0*(V/Vref)^fc_speed_exp*(Fz/Fref)^fc_load_exp*exp(0.06*N(0,1)) "
                        "clipped to 8..25 Hz; w = smoothstep((|s|-s_on)/0.05); "
                        "s_on = x1 + onset_frac*(0.7 - x1)")
    elif eff == "thermal":
        e["form"] = ["sat_exp", "linear_capped", "power"][rng.integers(3)]
        e["size"] = rng.uniform(0.025, 0.06) * rng.choice([-1, 1])
        e["W0_J"] = rng.uniform(8e3, 30e3)
        if e["form"] == "power":
            e["p"] = rng.uniform(0.4, 0.8)
        e["formula"] = {"sat_exp": "mu *= 1 + size*(1 - exp(-W/W0))",
                        "linear_capped": "mu *= 1 + size*min(W/W0, 1)",
                        "power": "mu *= 1 + size*min((W/W0)^p, 1.5)"}[e["form"]] + \
            "; W = integral |F_base|*|s|*|V| dt since the start of the current manoeuvre"
    elif eff == "sliding_velocity":
        e["form"] = ["exponential", "rational", "linear_capped"][rng.integers(3)]
        e["condition"] = "dry" if rng.random() < 0.5 else "wet"
        e["size_at_lock_vmax"] = rng.uniform(0.05, 0.15)
        e["v0_mps"] = rng.uniform(0.8, 3.0) if e["form"] != "linear_capped" else rng.uniform(2.0, 6.0)
        phi = _phi_sv(e, V_MAX)
        e["c"] = e["size_at_lock_vmax"] / phi
        e["formula"] = ("mu *= 1 - c*phi(vs)*w(|s|), vs = |s|*|V|, w = smoothstep((|s|-x1)/x1); "
                        + {"exponential": "phi = 1 - exp(-vs/v0)", "rational": "phi = vs/(vs + v0)",
                           "linear_capped": "phi = min(vs/v0, 1)"}[e["form"]]
                        + "; only on the drawn condition")
    elif eff == "asymmetry":
        e["coordinate"] = ["x1", "y1", "y2"][rng.integers(3)]
        e["form"] = ["constant", "speed_dependent", "load_dependent"][rng.integers(3)]
        sg = rng.choice([-1, 1])
        e["delta_a"] = sg * rng.uniform(0.05, 0.12)
        e["delta_b"] = sg * rng.uniform(0.05, 0.12) if e["form"] != "constant" else e["delta_a"]
        e["formula"] = ("driving coordinate = braking coordinate*(1 + delta); constant: delta = delta_a; "
                        "speed_dependent: delta linear in |V| from delta_a at 4 km/h to delta_b at 16.3 km/h; "
                        "load_dependent: delta linear in Fz from delta_a at 18.5 kN to delta_b at 30.5 kN "
                        "(clipped to the end values)")
    elif eff == "channel_delay":
        e["form"] = ["pure_delay", "delay_plus_lag", "jittered_delay"][rng.integers(3)]
        e["delay_s"] = rng.uniform(0.002, 0.008)
        if e["form"] == "delay_plus_lag":
            e["lag_tau_s"] = e["delay_s"] * rng.uniform(0.15, 0.33)
        if e["form"] == "jittered_delay":
            e["jitter_rms_s"] = 0.0003
        e["formula"] = {"pure_delay": "force_rec(t) = force(t - d)",
                        "delay_plus_lag": "force_rec = lag1(force(t - (d - tau)), tau): low-frequency group delay d",
                        "jittered_delay": "force_rec(t) = force(t - d - j(t)), j slow (0.5 Hz) jitter, 0.3 ms RMS"}[e["form"]] + \
            " (on top of the profile's channel skews and filters)"
    elif eff == "outside_outofround":
        e["form"] = ["sine1", "sine12", "flat_pulse"][rng.integers(3)]
        e["amp"] = rng.uniform(0.02, 0.05)
        if e["form"] == "sine12":
            e["amp2_rel"] = rng.uniform(0.2, 0.5)
            e["phase2"] = rng.uniform(0, 2 * np.pi)
        if e["form"] == "flat_pulse":
            e["kappa"] = rng.uniform(4.0, 12.0)
            e["amp"] = rng.uniform(0.03, 0.06)
        e["formula"] = {"sine1": "Fz_true = Fz*(1 + amp*sin(theta + ph))",
                        "sine12": "Fz_true = Fz*(1 + amp*(sin(theta+ph) + amp2_rel*sin(2(theta+ph)+phase2))/norm), norm = max of the bracket",
                        "flat_pulse": "Fz_true = Fz*(1 - amp*(exp(kappa*(cos(theta+ph)-1)) - m)/(1-m)), m = mean of the pulse"}[e["form"]] + \
            "; theta = integral V(1+s)/R dt (wheel angle, frozen when locked); the load channel does NOT show it"
    elif eff == "outside_zerodrift":
        e["form"] = ["linear_rw", "warmup_exp", "rw_quadratic"][rng.integers(3)]
        e["rate_N_per_s"] = rng.uniform(10.0, 40.0) * rng.choice([-1, 1])
        e["rw_N_per_sqrt_s"] = rng.uniform(4.0, 12.0)
        if e["form"] == "warmup_exp":
            e["tau_s"] = rng.uniform(8.0, 25.0)
        if e["form"] == "rw_quadratic":
            e["rw_N_per_sqrt_s"] = rng.uniform(10.0, 25.0)
        e["formula"] = {"linear_rw": "drift = rate*t + RW(t)",
                        "warmup_exp": "drift = rate*tau*(1 - exp(-t/tau)) + RW(t)",
                        "rw_quadratic": "drift = RW(t) + 0.5*(rate/10 s)*t^2"}[e["form"]] + \
            "; RW = random walk; tared (0) at run start; per-run rate = rate*(1 + 0.3 N(0,1)); added to the force channel only"
    return e


def _phi_sv(e, vs):
    if e["form"] == "exponential":
        return 1 - np.exp(-vs / e["v0_mps"])
    if e["form"] == "rational":
        return vs / (vs + e["v0_mps"])
    return np.minimum(vs / e["v0_mps"], 1.0)


def asym_delta(e, Fz, V):
    if e["form"] == "constant":
        return e["delta_a"]
    if e["form"] == "speed_dependent":
        u = np.clip((abs(V) - 4 / 3.6) / ((16.3 - 4) / 3.6), 0, 1)
    else:
        u = np.clip((Fz - 18500.0) / 12000.0, 0, 1)
    return e["delta_a"] + (e["delta_b"] - e["delta_a"]) * u


def coords_full(laws, eff, wet, Fz, V, driving):
    x1, y1, y2 = coords(laws, wet, Fz, V)
    if eff["name"] == "asymmetry" and driving:
        d = asym_delta(eff, np.mean(Fz) if np.ndim(Fz) else Fz, np.mean(V) if np.ndim(V) else V)
        c = eff["coordinate"]
        if c == "x1":
            x1 = x1 * (1 + d)
        elif c == "y1":
            y1 = y1 * (1 + d)
        else:
            y2 = y2 * (1 + d)
    return x1, y1, y2


# ----------------------------------------------------------------------------- profiles
def draw_profile(P, rng):
    pr = dict(name=P,
              rolling_radius_error=float(rng.uniform(-0.002, 0.002)),
              load_scale_error=float(rng.uniform(-0.005, 0.005)))
    d1 = rng.uniform(-1, 1)
    d2 = rng.uniform(-1, 1)
    sc = 0.004 * rng.uniform(0.5, 1.0) / (abs(d1) + abs(d2))
    pr["model_dev"] = dict(d1=float(d1 * sc), d2=float(d2 * sc),
                           formula="mu += y1*(d1*sin(pi*s) + d2*sin(2*pi*s)) for |s|<=1, |d1|+|d2| <= 0.004")
    if P == "E":
        pr.update(fs_Hz=400.0, adc="zero-phase FIR (Blackman windowed sinc, 321 taps at 4 kHz, fc 160 Hz), point sampling",
                  slip_noise=0.0012, force_noise_N=100.0, force_adc_bits=12, force_full_scale_N=30000.0,
                  skew_s=dict(slip=0.003, speed=0.003, load=0.006, force=0.0),
                  load_hum_rel=0.001, load_hum_Hz=50.0, load_noise_rel=0.0005,
                  fifth_wheel_radius_m=float(rng.uniform(0.2, 0.3)),
                  fifth_wheel_ripple_rel=float(rng.uniform(0.003, 0.006)), speed_noise_rel=0.0005,
                  true_load_wander_rel=0.002, true_speed_wander_rel=0.002)
    else:
        pr.update(fs_Hz=200.0, adc="block mean over each 5 ms period, timestamp = end of the period",
                  force_amp="2nd-order Butterworth 80 Hz (DC group delay 2.81 ms)",
                  slip_noise_ar1_phi=0.85, slip_noise_sd="0.0006 + 0.00025*|V| (V in m/s), stationary SD",
                  force_noise_rel_Fz=0.006,
                  skew_s=dict(slip=0.005, speed=0.0, load=-0.004, force=0.0),
                  radar_Hz=50.0, radar_noise_rel=0.002, drop_fraction=0.002,
                  load_noise_rel=0.003,
                  bounce_Hz=float(rng.uniform(1.3, 1.7)), bounce_rms_rel=float(rng.uniform(0.012, 0.022)),
                  load_transfer_k=float(rng.uniform(0.05, 0.10)), load_transfer_tau_s=0.12,
                  true_speed_wander_rel=0.003)
    return pr


# ----------------------------------------------------------------------------- one run
def simulate_run(sc, laws, eff, pr, rng, drive):
    Fn, Vn, wet = sc["load_N"], sc["speed_mps"], sc["wet"]
    mans, T_end = plan_run(rng, Vn, drive)
    tg = np.arange(-0.25, T_end + 0.25, 1.0 / FS_FAST)
    n = len(tg)
    V = Vn * (1 + pr["true_speed_wander_rel"] * low_noise(rng, n, 0.3))
    if pr["name"] == "E":
        Fz0 = Fn * (1 + pr["true_load_wander_rel"] * low_noise(rng, n, 0.5))
    else:
        Fz0 = Fn * (1 + pr["bounce_rms_rel"] * band_noise(rng, n, pr["bounce_Hz"], 0.12))

    # ---- true slip
    s = np.zeros(n)
    man_id = np.full(n, -1)
    for k, m in enumerate(mans):
        sgn = -1.0 if m["kind"] == "brake" else 1.0
        t0 = m["t_start"]
        t1 = t0 + m["ramp_s"]
        t2 = t1 + m["hold_s"]
        t3 = t2 + m["release_s"]
        m["t_end"] = t3
        man_id[tg >= t0] = k
        if m["ctrl"] == "slip":
            i = (tg >= t0) & (tg <= t3)
            tt = tg[i]
            prof = np.where(tt < t1, shape_fn(m["shape"], m["shape_param"], (tt - t0) / m["ramp_s"]),
                            np.where(tt < t2, 1.0, 1.0 - smoothstep((tt - t2) / m["release_s"])))
            jit = 0.003 * low_noise(rng, len(tt), 4.0) * np.sqrt(prof)
            s[i] = sgn * np.clip(m["target_slip"] * prof + jit * m["target_slip"], 0.0, 1.0)
        else:
            to = np.arange(t0, t3 + 0.08, H_ODE)
            Fzo = np.interp(to, tg, Fz0)
            Vo = np.interp(to, tg, V)
            x1, y1, y2 = coords_full(laws, eff, wet, Fn, Vn, m["kind"] == "drive")
            mu_max = max(y1, y2)
            Tm = m["torque_factor"] * R_WHEEL * Fn * mu_max
            m["torque_max_Nm"] = Tm
            prof = np.where(to < t1, shape_fn(m["shape"], m["shape_param"], (to - t0) / m["ramp_s"]),
                            np.where(to < t2, 1.0, 1.0 - (to - t2) / m["release_s"]))
            prof = np.clip(prof, 0.0, 1.0)
            Tq = sgn * Tm * prof
            lo, hi = (-1.0, 1.0) if m["kind"] == "brake" else (-1.0, m["drive_slip_limit"])
            so = integrate_torque(Tq, Fzo, Vo, (float(x1), float(y1), float(y2)), lo, hi)
            i = (tg >= t0) & (tg <= to[-1])
            s[i] = np.interp(tg[i], to, so)
        m["max_abs_slip_true"] = float(np.max(np.abs(s[(tg >= t0) & (tg <= t3 + 0.05)])))
    driving = s > 0

    # ---- true load
    theta = np.cumsum(V * (1 + s) / R_WHEEL) / FS_FAST
    Fz_seen = Fz0.copy()     # what the load cell responds to
    oor = np.ones(n)
    run_info = {}
    if eff["name"] == "outside_outofround":
        ph = rng.uniform(0, 2 * np.pi)
        th = theta + ph
        if eff["form"] == "sine1":
            oor = 1 + eff["amp"] * np.sin(th)
        elif eff["form"] == "sine12":
            b = np.sin(th) + eff["amp2_rel"] * np.sin(2 * th + eff["phase2"])
            qq = np.linspace(0, 2 * np.pi, 2001)
            nrm = np.max(np.abs(np.sin(qq) + eff["amp2_rel"] * np.sin(2 * qq + eff["phase2"])))
            oor = 1 + eff["amp"] * b / nrm
        else:
            pulse = np.exp(eff["kappa"] * (np.cos(th) - 1))
            qq = np.linspace(0, 2 * np.pi, 4001)[:-1]
            mm = np.mean(np.exp(eff["kappa"] * (np.cos(qq) - 1)))
            oor = 1 - eff["amp"] * (pulse - mm) / (1 - mm)
        run_info["phase"] = float(ph)

    def force_of(Fz_true):
        x1b, y1b, y2b = coords(laws, wet, Fz_true, V)
        x1, y1, y2 = x1b, y1b, y2b
        if eff["name"] == "asymmetry":
            x1d, y1d, y2d = coords_full(laws, eff, wet, Fn, Vn, True)
            x1n, y1n, y2n = coords(laws, wet, Fn, Vn)
            x1 = np.where(driving, x1b * x1d / x1n, x1b)
            y1 = np.where(driving, y1b * y1d / y1n, y1b)
            y2 = np.where(driving, y2b * y2d / y2n, y2b)

        def mu_of(ss):
            mu = mu_curve(ss, x1, y1, y2)
            sc_ = np.clip(ss, -1, 1)
            md = pr["model_dev"]
            return mu + y1 * (md["d1"] * np.sin(np.pi * sc_) + md["d2"] * np.sin(2 * np.pi * sc_))

        if eff["name"] == "relaxation_lag" and eff["form"] == "lag1_slip":
            tau = eff["sigma_m"] / Vn
            s_eff = lag1(s, tau)
            mu = mu_of(s_eff)
        else:
            mu = mu_of(s)
        if eff["name"] == "sliding_velocity" and eff["condition"] == ("wet" if wet else "dry"):
            vs = np.abs(s) * np.abs(V)
            w = smoothstep((np.abs(s) - x1) / x1)
            mu = mu * (1 - eff["c"] * _phi_sv(eff, vs) * w)
        if eff["name"] == "thermal":
            P_sl = np.abs(Fz_true * mu) * np.abs(s) * np.abs(V)
            C = np.cumsum(P_sl) / FS_FAST
            W = np.zeros(n)
            for k, m in enumerate(mans):
                i0 = np.searchsorted(tg, m["t_start"])
                sel = man_id == k
                W[sel] = C[sel] - C[i0]
            q = W / eff["W0_J"]
            if eff["form"] == "sat_exp":
                g = 1 - np.exp(-q)
            elif eff["form"] == "linear_capped":
                g = np.minimum(q, 1.0)
            else:
                g = np.minimum(q ** eff["p"], 1.5)
            mu = mu * (1 + eff["size"] * g)
            run_info["W_end_J"] = [float(W[np.searchsorted(tg, m["t_end"]) - 1]) for m in mans]
        F = Fz_true * mu
        if eff["name"] == "relaxation_lag" and eff["form"] != "lag1_slip":
            tau = eff["sigma_m"] / Vn
            if eff["form"] == "lag1_force":
                F = lag1(F, tau)
            else:
                F = lag1(lag1(F, tau / 2), tau / 2)
        if eff["name"] == "judder":
            x1n = x1
            s_on = x1n + eff["onset_frac"] * (0.7 - x1n)
            w = smoothstep((np.abs(s) - s_on) / 0.05)
            nz = run_info["judder_noise"]
            F = F + eff["amp_rms_rel"] * F * nz * w
        if eff["name"] == "rolling_resistance":
            f = eff["form"]
            if f == "constant":
                c = eff["c0"] * np.ones(n)
            elif f == "speed_linear":
                c = eff["c0"] + eff["c1_per_mps"] * np.abs(V)
            elif f == "speed_quadratic":
                c = eff["c0"] + eff["c2_per_mps2"] * V ** 2
            else:
                c = eff["c0"] * (Fz_true / F_REF) ** eff["load_exp"]
            F = F - c * Fz_true * np.sign(V)
            run_info["rr_rel_mean"] = float(np.mean(c))
        return F

    if eff["name"] == "judder":
        fc = eff["fc0_Hz"] * (Vn / V_REF) ** eff["fc_speed_exp"] * (Fn / F_REF) ** eff["fc_load_exp"] \
            * math.exp(eff["fc_run_spread"] * rng.standard_normal())
        fc = float(np.clip(fc, 8.0, 25.0))
        if eff["form"] == "gauss_band":
            nz = band_noise(rng, n, fc, eff["bw_rel"] * fc)
        elif eff["form"] == "resonant":
            Q = eff["Q"]
            nz = fft_filter(rng.standard_normal(n),
                            lambda f: 1.0 / (1 - (f / fc) ** 2 + 1j * f / (Q * fc)))
            nz /= np.std(nz)
        else:
            finst = fc * (1 + eff["fm_depth"] * low_noise(rng, n, 0.7))
            ph = np.cumsum(2 * np.pi * finst) / FS_FAST + rng.uniform(0, 2 * np.pi)
            am = 1 + eff["am_depth"] * low_noise(rng, n, 1.0)
            nz = am * np.cos(ph)
            nz /= np.std(nz)
        run_info["judder_noise"] = nz
        run_info["judder_fc_Hz"] = fc

    Fz_true = Fz0 * oor
    F = force_of(Fz_true)
    if pr["name"] == "F":
        dFz = -pr["load_transfer_k"] * lag1(F, pr["load_transfer_tau_s"])
        Fz_true = (Fz0 + dFz) * oor
        Fz_seen = Fz0 + dFz
        F = force_of(Fz_true)
    run_info.pop("judder_noise", None)
    return dict(tg=tg, s=s, V=V, Fz_true=Fz_true, Fz_seen=Fz_seen, F=F, mans=mans, T_end=T_end,
                info=run_info)


def measure(sim, sc, eff, pr, rng):
    tg, s, V, F = sim["tg"], sim["s"], sim["V"], sim["F"]
    Fn, Vn = sc["load_N"], sc["speed_mps"]
    fs = pr["fs_Hz"]
    t = np.arange(0.0, sim["T_end"], 1.0 / fs)
    n = len(t)
    eps = pr["rolling_radius_error"]
    s_m = (1 + s) * (1 + eps) - 1          # slip from the (mis-)assumed rolling radius
    load_m = sim["Fz_seen"] * (1 + pr["load_scale_error"])
    Fm = F.copy()
    info = {}
    if eff["name"] == "outside_zerodrift":
        rate = eff["rate_N_per_s"] * (1 + 0.3 * rng.standard_normal())
        tt = tg - tg[0]
        tc = np.arange(0, tt[-1] + 0.2, 0.1)
        rw = np.concatenate([[0], np.cumsum(rng.standard_normal(len(tc) - 1))]) * eff["rw_N_per_sqrt_s"] * math.sqrt(0.1)
        rw = np.interp(tt, tc, rw)
        if eff["form"] == "linear_rw":
            d = rate * tt + rw
        elif eff["form"] == "warmup_exp":
            d = rate * eff["tau_s"] * (1 - np.exp(-tt / eff["tau_s"])) + rw
        else:
            d = rw + 0.5 * (rate / 10.0) * tt ** 2
        d = d - np.interp(0.0, tg, d)      # tared at t = 0
        Fm = Fm + d
        info["drift_rate_N_per_s"] = float(rate)
        info["drift_at_end_N"] = float(d[-1])
    delay = np.zeros(n)
    if eff["name"] == "channel_delay":
        if eff["form"] == "pure_delay":
            delay[:] = eff["delay_s"]
        elif eff["form"] == "delay_plus_lag":
            Fm = lag1(Fm, eff["lag_tau_s"])
            delay[:] = eff["delay_s"] - eff["lag_tau_s"]
        else:
            delay = eff["delay_s"] + eff["jitter_rms_s"] * np.interp(t, tg, low_noise(rng, len(tg), 0.5))
    sk = pr["skew_s"]
    if pr["name"] == "E":
        hum = pr["load_hum_rel"] * Fn * np.sin(2 * np.pi * pr["load_hum_Hz"] * tg + rng.uniform(0, 2 * np.pi))
        th5 = np.cumsum(V / pr["fifth_wheel_radius_m"]) / FS_FAST + rng.uniform(0, 2 * np.pi)
        Vf = V * (1 + pr["fifth_wheel_ripple_rel"] * (np.sin(th5) + 0.3 * np.sin(2 * th5 + 1.0)))
        f_slip = zero_phase_fir(s_m)
        f_load = zero_phase_fir(load_m + hum)
        f_speed = zero_phase_fir(Vf)
        f_force = zero_phase_fir(Fm)
        slip = sample_at(tg, f_slip, t - sk["slip"]) + pr["slip_noise"] * rng.standard_normal(n)
        load = sample_at(tg, f_load, t - sk["load"]) + pr["load_noise_rel"] * Fn * rng.standard_normal(n)
        speed = sample_at(tg, f_speed, t - sk["speed"]) * (1 + pr["speed_noise_rel"] * rng.standard_normal(n))
        force = sample_at(tg, f_force, t - sk["force"] - delay) + pr["force_noise_N"] * rng.standard_normal(n)
        lsb = 2 * pr["force_full_scale_N"] / 2 ** pr["force_adc_bits"]
        force = np.clip(np.round(force / lsb) * lsb, -pr["force_full_scale_N"], pr["force_full_scale_N"] - lsb)
        keep = np.ones(n, bool)
    else:
        Ts = 1.0 / fs
        wc = 2 * np.pi * 80.0
        amp = fft_filter(Fm, lambda f: 1.0 / (1 + math.sqrt(2) * (1j * 2 * np.pi * f / wc)
                                              + (1j * 2 * np.pi * f / wc) ** 2))
        sd = 0.0006 + 0.00025 * Vn
        phi = pr["slip_noise_ar1_phi"]
        e = rng.standard_normal(n) * sd * math.sqrt(1 - phi ** 2)
        ar = np.zeros(n)
        ar[0] = sd * rng.standard_normal()
        for i in range(1, n):
            ar[i] = phi * ar[i - 1] + e[i]
        slip = block_mean(tg, s_m, t - sk["slip"], Ts) + ar
        load = block_mean(tg, load_m, t - sk["load"], Ts) + pr["load_noise_rel"] * Fn * rng.standard_normal(n)
        force = block_mean(tg, amp, t - sk["force"] - delay, Ts) + pr["force_noise_rel_Fz"] * Fn * rng.standard_normal(n)
        t_off = rng.uniform(0, 0.02)
        tr = np.arange(t_off - 0.02, sim["T_end"] + 0.02, 0.02)
        vr = np.interp(tr, tg, V) * (1 + pr["radar_noise_rel"] * rng.standard_normal(len(tr)))
        idx = np.floor((t - tr[0]) / 0.02).astype(int)
        speed = vr[np.clip(idx, 0, len(tr) - 1)]
        keep = rng.random(n) >= pr["drop_fraction"]
        keep[:5] = True
        keep[-5:] = True
    return dict(t=t[keep], slip=slip[keep], load=load[keep], speed=speed[keep], force=force[keep]), info


# ----------------------------------------------------------------------------- campaign
def jsonable(o):
    if isinstance(o, dict):
        return {k: jsonable(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [jsonable(v) for v in o]
    if isinstance(o, (np.floating,)):
        return float(o)
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, np.ndarray):
        return jsonable(o.tolist())
    return o


def campaign(P, eff_name, seed, outdir):
    t0 = time.time()
    pi, ei = PROFILES.index(P), EFFECTS.index(eff_name)
    name = f"{P}_{eff_name}_{seed}"
    laws = draw_laws(seed)
    eff = draw_effect(eff_name, np.random.default_rng([int(seed), pi, ei, 1]))
    pr = draw_profile(P, np.random.default_rng([int(seed), pi, ei, 2]))
    drive = eff_name in DRIVE_EFFECTS
    truth = dict(campaign=name, synthetic=True, generator="gen3 (independent, written blind)",
                 seed=int(seed), profile=P, effect=eff,
                 curve="QUALITYRAIL: p(s)=y1*(2s/x1 - s^2/x1^2) for |s|<=x0, tangent line through (1,y2) "
                       "for x0<|s|<=1, mu=y2 beyond; odd in slip; x0 = 1 - sqrt((1-x1)^2 + (y2-y1)*x1^2/y1)",
                 laws=dict(formula="c = ref*(Fz/25500)^load_exp * g(V); g = (|V|/Vref)^speed_coef (pow) or "
                                   "exp(speed_coef*(|V|/Vref - 1)) (exp); Vref = 8.4 km/h; parameters evaluated "
                                   "at the instantaneous true load and speed",
                           **laws),
                 wheel=dict(R_m=R_WHEEL, J_kgm2=J_WHEEL), measurement_profile=pr,
                 skew_convention="recorded_channel(t) = channel(t - skew)",
                 scenarios={}, runs={})
    path = os.path.join(outdir, name + ".csv")
    with open(path, "w") as fh:
        fh.write(HEADER + "\n")
        for si, sc in enumerate(SCEN):
            x1, y1, y2 = coords(laws, sc["wet"], sc["load_N"], sc["speed_mps"])
            x0 = curve_consts(x1, y1, y2)[0]
            st = dict(load_N=sc["load_N"], speed_mps=sc["speed_mps"], wetness=sc["wet"],
                      braking=dict(x1=x1, y1=y1, y2=y2, x0=x0))
            if eff_name == "asymmetry":
                x1d, y1d, y2d = coords_full(laws, eff, sc["wet"], sc["load_N"], sc["speed_mps"], True)
                st["driving"] = dict(x1=x1d, y1=y1d, y2=y2d, x0=curve_consts(x1d, y1d, y2d)[0],
                                     delta=asym_delta(eff, sc["load_N"], sc["speed_mps"]))
            else:
                st["driving"] = st["braking"]
            if eff_name == "sliding_velocity":
                applies = eff["condition"] == ("wet" if sc["wet"] else "dry")
                st["sliding_velocity_reduction_at_lock"] = float(eff["c"] * _phi_sv(eff, sc["speed_mps"])) if applies else 0.0
            if eff_name == "rolling_resistance":
                f = eff["form"]
                V = sc["speed_mps"]
                c = {"constant": lambda: eff["c0"], "speed_linear": lambda: eff["c0"] + eff["c1_per_mps"] * V,
                     "speed_quadratic": lambda: eff["c0"] + eff["c2_per_mps2"] * V * V,
                     "load_power": lambda: eff["c0"] * (sc["load_N"] / F_REF) ** eff["load_exp"]}[f]()
                st["rolling_resistance_rel_Fz"] = c
                st["rolling_resistance_N"] = c * sc["load_N"]
            truth["scenarios"][sc["name"]] = st
            for r in range(1, 4):
                rng = np.random.default_rng([int(seed), pi, ei, 100 + si, r])
                sim = simulate_run(sc, laws, eff, pr, rng, drive)
                rec, minfo = measure(sim, sc, eff, pr, rng)
                run = f"{sc['name']}_r{r}"
                truth["runs"][run] = dict(scenario=sc["name"], duration_s=sim["T_end"],
                                          manoeuvres=sim["mans"], **sim["info"], **minfo)
                pre = f"{run},{sc['name']},"
                wet = sc["wet"]
                arr = np.column_stack([rec["t"], rec["slip"], rec["load"], rec["speed"], rec["force"]])
                fmt = pre + "%.4f,%.4f,%.0f,%.3f," + str(wet) + ",%.0f\n"
                fh.write("".join([fmt % tuple(row) for row in arr.tolist()]))
    truth["generation_seconds"] = round(time.time() - t0, 2)
    with open(os.path.join(outdir, name + ".truth.json"), "w") as fh:
        json.dump(jsonable(truth), fh, indent=1)
    return name, time.time() - t0, os.path.getsize(path)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("--seeds", nargs=2, type=int, required=True, metavar=("A", "B"))
    ap.add_argument("--only", nargs="*", default=None, help="effect names or full campaign names")
    ap.add_argument("--nshard", type=int, default=1)
    ap.add_argument("--shard", type=int, default=0)
    a = ap.parse_args(argv)
    tangency_selfcheck()
    os.makedirs(a.out, exist_ok=True)
    todo = []
    for seed in range(a.seeds[0], a.seeds[1] + 1):
        for P in PROFILES:
            for e in EFFECTS:
                nm = f"{P}_{e}_{seed}"
                if a.only and e not in a.only and nm not in a.only:
                    continue
                todo.append((P, e, seed))
    todo = todo[a.shard::a.nshard]
    for P, e, seed in todo:
        nm, dt, sz = campaign(P, e, seed, a.out)
        print(f"{nm}: {dt:.1f} s, {sz / 1e6:.1f} MB", flush=True)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Independent test-data generator for rail/tyre longitudinal-force campaigns.

Written on 2026-12-22 by a separate helper session from issue #10's description of an
independent generator, the model equations and the campaign format only, without access
to this repository's code, data or documentation (see README.md beside it). Synthetic:
every value below is an assumption of that session.

RIG (truth simulation, fine step DT = 0.5 ms, 2 kHz)
  Towed wheel at constant forward speed V (R = 0.49 m, J = 15 kg m^2).  Wheel
  slip s = (omega R - V)/V is the state.  ISO 8855 signs: braking s<0, F<0.
    ds/dt = R/(J V) * (T - R F_tread)
  * no relaxation: linearised backward Euler on s (stiff low-slip branch,
    dF/ds ~ 2 y1 Fz / x1) -> unconditionally stable;
  * relaxation campaign: F_tread uses the lagged (transient) slip s_e, which is
    relaxed exactly (exponential) towards the new s; explicit in s, stable.
  s is clamped to [-1, +1]: brake holds a locked wheel (s=-1); drive controller
  limits spin at s=+1.
  Two rig modes, lock-step over all runs of a campaign (vectorised numpy):
  * torque rig (repeats 1,2 and drive1): brake/drive torque ramp
      T = dir * R*y1*Fz * (u)^p, u = t/Tr, Tr in [1.0,3.0] s, p in [1.0,1.7];
    ramp continues until the wheel locks/spins (|s|>=0.995), then holds
    1.25*T for 0.3-0.8 s, then the release is wheel-speed servoed: slip
    returns to 0 along a smoothstep in 0.3-0.7 s, the servo holds s=0 for the
    first 0.6 s of the following free-rolling stretch, then disengages (T=0,
    the wheel rolls freely on its own dynamics);
  * slip rig (repeat 3 and drive2): wheel speed servo prescribes
      s = dir*(exp(k u)-1)/(exp(k)-1), k in [0.3,3], Tr in [1.5,4.0] s,
    hold at |s|=1 0.3-0.8 s, linear return to 0 in 0.1-0.3 s.
  Each run: 3 or 4 events; free rolling (T=0 / s=0) 0.6-1.5 s before the first
  and 0.8-1.6 s after every event.  Driving runs (dir=+1, 2-3 events) are
  added for the asymmetry campaigns and, as a control, for the last clean seed
  of each profile.
  Truth curve: spec base curve (parabola + tangent line, chord fallback),
  coordinates from the spec table evaluated at the TRUE load and |V|, plus a
  model-form deviation  dmu = 0.003*y1*sin(3 pi sqrt(t))*(1-0.4 t) (t=|s|<=1),
  odd in s, zero at s=0 and s=1, <=0.3 % of y1 Fz.

RECORDER
  Profile A: fine signals -> block mean of 16 samples -> 125 Hz;
    slip + N(0,0.003); load = nominal*(1+N(0,0.003)); speed = nominal*(1+N(0,0.002));
    force + N(0, 0.006*Fz_nom).
  Profile B: zero-phase windowed-sinc FIR (Blackman, 161 taps, fc 90 Hz) at
    2 kHz -> every 8th sample -> 250 Hz; rolling-radius error e=+0.0015:
    s_meas=(1+s)(1+e)-1; slip noise std 0.004 low-passed (1st-order, fc 30 Hz,
    rescaled to std); load noise 0.4 %, speed noise 0.3 %; force noise
    N(0,60 N) + N(0,0.007 Fz_nom); channel skew: force channel lags slip by
    2 ms, load channel lags by 6 ms.

EFFECTS (truth side; parameters drawn per seed)
  rolling_resistance: hub-measured drag F_rr = c*Fz*(1+kv*(|V|/2.333-1)),
    c in [0.005,0.010], kv in [0,0.3]; F_hub = F_tread - F_rr (slip measured
    against free rolling, so free rolling is s=0 with F=-F_rr).
  relaxation_lag: transient slip  sigma ds_e/dt = |V| (s - s_e), sigma in
    [0.10,0.25] m; F_tread = F(s_e) + 0.06*(2 y1/x1)*Fz*(s - s_e) (small tread
    damping so the wheel/tread oscillator is not undamped at low speed); it
    also drives the wheel dynamics.
  judder: F += A*Fz*env*z(t); z = Re of a complex AR(1) resonator (centre f_run,
    -3dB bandwidth 1.5-3 Hz), unit variance; f_run = f0*(V/2.333)^g*(1+0.08N),
    clipped [8,25] Hz, f0 in [10,18] Hz, g in [0,0.3]; A (std) in [0.02,0.04];
    env = smoothstep((|s|-x1)/0.3) -> appears past the peak, full toward lock.
  thermal: leaky sliding energy dE/dt = |F| |s| |V| - E/tau, tau in [8,30] s,
    mu *= 1 + A*(1-exp(-E/E0)), A = +-[0.05,0.20], E0 in [15,50] kJ; reset per run.
  sliding_velocity: mu *= 1 - D*w(t)*(1-exp(-|s||V|/vc))/(1-exp(-2.333/vc)),
    w = smoothstep((t-x1)/x1), D in [0.10,0.30] (reduction at lock at 8.4 km/h),
    vc in [0.8,3] m/s, reduction capped at 0.45.
  asymmetry: driving coords = braking coords*(1+d) for a random non-empty
    subset of {x1,y1,y2}, |d| in [0.10,0.20], random sign.
  channel_delay: recorded force channel delayed by d in [3,12] ms (fine-grid
    interpolation before anti-aliasing).
  load_oscillation: true Fz = Fz_nom*(1+A sin(2 pi f t+phi)), A in [0.05,0.15],
    f per run in [1,6] Hz; load channel shows nominal load (+noise).
"""
import argparse
import json
import os
import zlib

import numpy as np

R = 0.49
J = 15.0
DT = 0.0005
FZ_REF = 25500.0
V_REF = 2.3333
EPS_DEV = 0.003
SETTLE = 0.6  # s: speed servo holds free-rolling speed after a torque-rig release
CD_REL = 0.06  # tread damping, fraction of the slip stiffness, relaxation model only

BASE = {
    "dry": {"x1": (0.15, 0.10, 0.0, 0.0), "y1": (0.60, -0.06, 0.02, -0.02), "y2": (0.65, -0.05, 0.0, -0.03)},
    "wet": {"x1": (0.12, 0.05, 0.0, 0.0), "y1": (0.40, -0.06, 0.0, -0.05), "y2": (0.30, -0.05, 0.0, -0.15)},
}
EFFECTS = ["rolling_resistance", "relaxation_lag", "judder", "thermal", "sliding_velocity",
           "asymmetry", "channel_delay", "load_oscillation"]

PROFILES = {
    "A": dict(decim=16, filt="boxcar", slip_noise=0.003, slip_noise_fc=None, load_noise=0.003,
              speed_noise=0.002, force_noise_const=0.0, force_noise_prop=0.006, skew_force=0.0,
              skew_load=0.0, radius_err=0.0),
    "B": dict(decim=8, filt="sinc", fir_fc=90.0, fir_taps=161, slip_noise=0.004, slip_noise_fc=30.0,
              load_noise=0.004, speed_noise=0.003, force_noise_const=60.0, force_noise_prop=0.007,
              skew_force=0.002, skew_load=0.006, radius_err=0.0015),
}


def coords(cond, Fz, V):
    dq = (Fz - FZ_REF) / FZ_REF
    dv = (np.abs(V) - V_REF) / V_REF
    out = {}
    for k, (ref, a1, a2, b1) in BASE[cond].items():
        out[k] = ref * (1 + a1 * dq + a2 * dq * dq) * (1 + b1 * dv)
    return out


def mu_base(t, x1, y1, y2):
    """mu(t) and dmu/dt for t=|s| >= 0 (arrays)."""
    tc = np.minimum(t, 1.0)
    arg = (1 - x1) ** 2 + (y2 - y1) * x1 ** 2 / y1
    x0 = 1 - np.sqrt(np.clip(arg, 0.0, None))
    p = y1 * (2 * tc / x1 - tc ** 2 / x1 ** 2)
    dp = y1 * (2 / x1 - 2 * tc / x1 ** 2)
    px0 = y1 * (2 * x0 / x1 - x0 ** 2 / x1 ** 2)
    m = y1 * (2 / x1 - 2 * x0 / x1 ** 2)
    chord = arg > 1
    tint = 2 * x1 - y2 * x1 ** 2 / y1
    mu_n = np.where(tc < x0, p, px0 + m * (tc - x0))
    d_n = np.where(tc < x0, dp, m)
    mu_c = np.where(tc < tint, p, y2 * tc)
    d_c = np.where(tc < tint, dp, y2)
    mu = np.where(chord, mu_c, mu_n)
    d = np.where(chord, d_c, d_n)
    d = np.where(t > 1, 0.0, d)
    return mu, d


def dev_shape(t):
    tc = np.minimum(t, 1.0)
    return np.sin(3 * np.pi * np.sqrt(tc)) * (1 - 0.4 * tc)


def smoothstep(x):
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3 - 2 * x)


def fmt_num(x):
    return x


def scenarios():
    sc = []
    for cond in ("dry", "wet"):
        for fz in ("18.5", "25.5", "30.5"):
            for v in ("4", "8.4", "16.3"):
                sc.append((f"{cond}_{fz}kN_{v}kmh", cond, float(fz) * 1000, float(v) / 3.6))
    sc.append(("val_dry_28kN_15kmh", "dry", 28000.0, 15 / 3.6))
    sc.append(("val_wet_23kN_5kmh", "wet", 23000.0, 5 / 3.6))
    return sc


def draw_effect(effect, rng):
    p = {}
    if effect == "rolling_resistance":
        p = dict(c_rr=rng.uniform(0.005, 0.010), kv=rng.uniform(0.0, 0.3))
    elif effect == "relaxation_lag":
        p = dict(sigma_m=rng.uniform(0.10, 0.25))
    elif effect == "judder":
        p = dict(f0_hz=rng.uniform(10, 18), speed_exp=rng.uniform(0, 0.3), amp_std_frac_fz=rng.uniform(0.02, 0.04),
                 bandwidth_hz=rng.uniform(1.5, 3.0), onset_width=0.3)
    elif effect == "thermal":
        p = dict(A=float(rng.choice([-1, 1]) * rng.uniform(0.05, 0.20)), E0_J=rng.uniform(15e3, 50e3),
                 tau_cool_s=rng.uniform(8, 30))
    elif effect == "sliding_velocity":
        p = dict(D_at_lock_ref=rng.uniform(0.10, 0.30), vc_mps=rng.uniform(0.8, 3.0))
    elif effect == "asymmetry":
        keys = ["x1", "y1", "y2"]
        n = int(rng.integers(1, 4))
        sub = sorted(rng.choice(keys, size=n, replace=False).tolist())
        p = dict(drive_factor={k: (float(1 + rng.choice([-1, 1]) * rng.uniform(0.10, 0.20)) if k in sub else 1.0)
                               for k in keys})
    elif effect == "channel_delay":
        p = dict(delay_s=rng.uniform(0.003, 0.012))
    elif effect == "load_oscillation":
        p = dict(amp=rng.uniform(0.05, 0.15), f_range_hz=[1.0, 6.0])
    return {k: (float(v) if isinstance(v, (np.floating, float)) else v) for k, v in p.items()}


def build_runs(rng, with_drive):
    runs = []
    for (name, cond, fz, v) in scenarios():
        plan = [("brake1", "torque", -1), ("brake2", "torque", -1), ("brake3", "slip", -1)]
        if with_drive:
            plan += [("drive1", "torque", +1), ("drive2", "slip", +1)]
        for rn, rig, d in plan:
            nev = int(rng.integers(3, 5)) if d < 0 else int(rng.integers(2, 4))
            if rig == "torque":
                Tr = rng.uniform(1.0, 3.0, 4)
                shp = rng.uniform(1.0, 1.7, 4)
            else:
                Tr = rng.uniform(1.5, 4.0, 4)
                shp = rng.uniform(0.3, 3.0, 4)
            fb = np.concatenate([[rng.uniform(0.6, 1.5)], rng.uniform(0.8, 1.6, 4)])
            runs.append(dict(run=f"{name}/{rn}", scenario=name, cond=cond, Fz=fz, V=v, rig=rig, dir=d, nev=nev,
                             Tr=Tr, shp=shp, hold=rng.uniform(0.3, 0.8, 4),
                             rel=rng.uniform(0.3, 0.7, 4) if rig == "torque" else rng.uniform(0.1, 0.3, 4), fb=fb))
    return runs


def simulate(runs, effect, ep, rng):
    n = len(runs)
    Fz0 = np.array([r["Fz"] for r in runs])
    V = np.array([r["V"] for r in runs])
    wet = np.array([r["cond"] == "wet" for r in runs])
    dirn = np.array([r["dir"] for r in runs], float)
    torque = np.array([r["rig"] == "torque" for r in runs])
    nev = np.array([r["nev"] for r in runs])
    Tr = np.array([r["Tr"] for r in runs]); shp = np.array([r["shp"] for r in runs])
    hold = np.array([r["hold"] for r in runs]); rel = np.array([r["rel"] for r in runs])
    FB = np.array([r["fb"] for r in runs])
    idx = np.arange(n)
    tmax = max(r["fb"].sum() + sum(3 * r["Tr"][k] + r["hold"][k] + r["rel"][k] for k in range(r["nev"])) for r in runs)
    nsteps = int(tmax / DT) + 10

    def crd(Fz):
        cd = coords("dry", Fz, V); cw = coords("wet", Fz, V)
        return {k: np.where(wet, cw[k], cd[k]) for k in cd}

    c_nom = crd(Fz0)
    Tpk = R * c_nom["y1"] * Fz0
    asym = effect == "asymmetry"
    if asym:
        fac = ep["drive_factor"]
    # per-run extras
    extra = {}
    if effect == "load_oscillation":
        extra["lo_f"] = rng.uniform(1.0, 6.0, n); extra["lo_phi"] = rng.uniform(0, 2 * np.pi, n)
        for i, r in enumerate(runs):
            r["load_osc_f_hz"] = float(extra["lo_f"][i]); r["load_osc_phase"] = float(extra["lo_phi"][i])
    if effect == "judder":
        f = ep["f0_hz"] * (V / V_REF) ** ep["speed_exp"] * (1 + 0.08 * rng.standard_normal(n))
        f = np.clip(f, 8.0, 25.0)
        beta = np.pi * ep["bandwidth_hz"]
        rot = np.exp((-beta + 2j * np.pi * f) * DT)
        qn = np.sqrt(1 - np.exp(-2 * beta * DT))
        z = np.zeros(n, complex)
        for i, r in enumerate(runs):
            r["judder_f_hz"] = float(f[i])
    if effect == "sliding_velocity":
        D = ep["D_at_lock_ref"]; vc = ep["vc_mps"]; norm = 1 - np.exp(-V_REF / vc)
    if effect == "relaxation_lag":
        arel = np.exp(-np.abs(V) * DT / ep["sigma_m"])
    E = np.zeros(n)
    s = np.zeros(n); se = np.zeros(n)
    phase = np.zeros(n, int); tph = np.zeros(n); ev = np.zeros(n, int)
    Thold = np.zeros(n); Trel0 = np.zeros(n); T = np.zeros(n); srel0 = np.zeros(n)
    tend = np.full(n, np.nan)
    S = np.zeros((nsteps, n)); FH = np.zeros((nsteps, n)); FZT = np.zeros((nsteps, n))
    kw = R / (J * np.abs(V))
    for it in range(nsteps):
        t = it * DT
        # ---- true load
        if effect == "load_oscillation":
            Fz = Fz0 * (1 + ep["amp"] * np.sin(2 * np.pi * extra["lo_f"] * t + extra["lo_phi"]))
            c = crd(Fz)
        else:
            Fz = Fz0; c = c_nom
        # ---- force from current state
        def tread(sv):
            tt = np.abs(sv)
            if asym:
                pos = sv > 0
                x1 = np.where(pos, c["x1"] * fac["x1"], c["x1"]); y1 = np.where(pos, c["y1"] * fac["y1"], c["y1"])
                y2 = np.where(pos, c["y2"] * fac["y2"], c["y2"])
            else:
                x1, y1, y2 = c["x1"], c["y1"], c["y2"]
            mu, dmu = mu_base(tt, x1, y1, y2)
            f = np.ones(n)
            if effect == "sliding_velocity":
                red = D * smoothstep((tt - x1) / x1) * (1 - np.exp(-np.minimum(tt, 1) * np.abs(V) / vc)) / norm
                f = f * (1 - np.minimum(red, 0.45))
            if effect == "thermal":
                f = f * (1 + ep["A"] * (1 - np.exp(-E / ep["E0_J"])))
            mt = mu * f + EPS_DEV * y1 * dev_shape(tt)
            F = np.sign(sv) * Fz * mt
            if effect == "judder":
                F = F + ep["amp_std_frac_fz"] * Fz * smoothstep((tt - x1) / ep["onset_width"]) * np.sqrt(2) * z.real
            return F, Fz * dmu * f
        # ---- phase machine
        m = (phase == 0) & (tph >= FB[idx, ev] - 1e-12)
        start = m & (ev < nev); done = m & (ev >= nev)
        phase[start] = 1; tph[start] = 0.0
        phase[done] = 4; tend[done & np.isnan(tend)] = t
        k = np.minimum(ev, 3)
        trk = Tr[idx, k]
        m = (phase == 1) & ((torque & (np.abs(s) >= 0.995)) | (~torque & (tph >= trk)) | (tph >= 3 * trk))
        phase[m] = 2; tph[m] = 0.0; Thold[m] = 1.25 * T[m]
        m = (phase == 2) & (tph >= hold[idx, k])
        phase[m] = 3; tph[m] = 0.0; Trel0[m] = T[m]; srel0[m] = s[m]
        m = (phase == 3) & (tph >= rel[idx, k])
        phase[m] = 0; tph[m] = 0.0; ev[m] += 1
        k = np.minimum(ev, 3)
        u = tph / Tr[idx, k]
        # torque command
        T = np.where(phase == 1, dirn * Tpk * u ** shp[idx, k], 0.0)
        T = np.where(phase == 2, Thold, T)
        T = np.where(phase == 3, Trel0 * np.clip(1 - tph / rel[idx, k], 0, 1), T)
        # slip command
        kk = shp[idx, k]
        scmd = np.where(phase == 1, dirn * np.expm1(kk * np.minimum(u, 1)) / np.expm1(kk), 0.0)
        scmd = np.where(phase == 2, dirn, scmd)
        scmd = np.where(phase == 3, np.where(torque, srel0 * (1 - smoothstep(tph / rel[idx, k])),
                                             dirn * np.clip(1 - tph / rel[idx, k], 0, 1)), scmd)
        servo = (~torque) | (phase == 3) | ((phase == 0) & (ev > 0) & (tph < SETTLE))
        # ---- wheel step
        if effect == "relaxation_lag":
            F = tread(se)[0] + Fz * CD_REL * (2 * c["y1"] / c["x1"]) * (s - se)
            s_new = s + DT * kw * (T - R * F)
            s_new = np.where(servo, scmd, s_new)
            s_new = np.clip(s_new, -1.0, 1.0)
            se = s_new + (se - s_new) * arel
            s = s_new
            Fnow = tread(se)[0] + Fz * CD_REL * (2 * c["y1"] / c["x1"]) * (s - se)
        else:
            F, dF = tread(s)
            fval = kw * (T - R * F)
            dfds = -kw * R * dF
            s_new = s + DT * fval / np.maximum(1 - DT * dfds, 0.5)
            s_new = np.where(servo, scmd, s_new)
            s = np.clip(s_new, -1.0, 1.0)
            Fnow, _ = tread(s)
        if effect == "thermal":
            E = E + DT * (np.abs(Fnow) * np.minimum(np.abs(s), 1) * np.abs(V) - E / ep["tau_cool_s"])
        if effect == "judder":
            z = z * rot + qn * (rng.standard_normal(n) + 1j * rng.standard_normal(n)) / np.sqrt(2)
        Fh = Fnow
        if effect == "rolling_resistance":
            Fh = Fnow - ep["c_rr"] * Fz * (1 + ep["kv"] * (np.abs(V) / V_REF - 1))
        S[it] = s; FH[it] = Fh; FZT[it] = Fz
        tph += DT
        if np.all(phase == 4):
            break
    tend = np.where(np.isnan(tend), it * DT, tend)
    return S[:it + 1], FH[:it + 1], FZT[:it + 1], tend


def fir_lowpass(fc, fs, ntaps):
    m = np.arange(ntaps) - (ntaps - 1) / 2
    h = np.sinc(2 * fc / fs * m) * np.blackman(ntaps)
    return h / h.sum()


def record(x, prof, h):
    """anti-alias + decimate one fine signal (1-D)."""
    dec = prof["decim"]
    if prof["filt"] == "boxcar":
        nb = len(x) // dec
        return x[:nb * dec].reshape(nb, dec).mean(axis=1)
    pad = len(h) // 2
    xp = np.pad(x, pad, mode="edge")
    y = np.convolve(xp, h, mode="valid")
    return y[::dec]


def shift(x, d):
    if d <= 0:
        return x
    tt = np.arange(len(x)) * DT
    return np.interp(tt - d, tt, x)


def lowpass_noise(n, fs, fc, std, rng):
    w = rng.standard_normal(n)
    a = np.exp(-2 * np.pi * fc / fs)
    y = np.empty(n); acc = 0.0
    b = np.sqrt(1 - a * a)
    acc = w[0]
    for i in range(n):
        acc = a * acc + b * w[i]
        y[i] = acc
    return y * std


def campaign(profile, effect, seed, outdir):
    name = f"{profile}_{effect}_{seed}"
    rng = np.random.default_rng([seed, zlib.crc32(f"{profile}/{effect}".encode())])
    prof = PROFILES[profile]
    ep = draw_effect(effect, rng) if effect != "clean" else {}
    last_clean = {"A": 3, "B": 2}[profile]
    with_drive = effect == "asymmetry" or (effect == "clean" and seed == last_clean)
    runs = build_runs(rng, with_drive)
    S, FH, FZT, tend = simulate(runs, effect, ep, rng)
    fs = 1 / (DT * prof["decim"])
    h = fir_lowpass(prof["fir_fc"], 1 / DT, prof["fir_taps"]) if prof["filt"] == "sinc" else None
    delay = prof["skew_force"] + (ep["delay_s"] if effect == "channel_delay" else 0.0)
    lines = ["run,scenario,time_s,slip,load_N,speed_mps,wetness,force_N"]
    for i, r in enumerate(runs):
        nf = int(round(tend[i] / DT))
        s = S[:nf, i]; f = shift(FH[:nf, i], delay)
        sm = (1 + s) * (1 + prof["radius_err"]) - 1
        sr = record(sm, prof, h); fr = record(f, prof, h)
        m = len(sr)
        if prof["slip_noise_fc"]:
            sr = sr + lowpass_noise(m, fs, prof["slip_noise_fc"], prof["slip_noise"], rng)
        else:
            sr = sr + prof["slip_noise"] * rng.standard_normal(m)
        Fz = r["Fz"]
        load = Fz * (1 + prof["load_noise"] * rng.standard_normal(m))  # nominal (skew irrelevant: constant)
        spd = r["V"] * (1 + prof["speed_noise"] * rng.standard_normal(m))
        fr = fr + prof["force_noise_prop"] * Fz * rng.standard_normal(m) + prof["force_noise_const"] * rng.standard_normal(m)
        tt = np.arange(m) / fs
        w = 1 if r["cond"] == "wet" else 0
        pre = f"{r['run']},{r['scenario']},"
        for j in range(m):
            lines.append(f"{pre}{tt[j]:.4f},{sr[j]:.6f},{load[j]:.1f},{spd[j]:.5f},{w},{fr[j]:.2f}")
        r["n_samples"] = m
    with open(os.path.join(outdir, name + ".csv"), "w") as fh:
        fh.write("\n".join(lines) + "\n")
    truth = dict(campaign=name, profile=profile, recorder=dict(prof, fs_hz=fs, fine_dt_s=DT), effect=effect,
                 effect_params=ep, seed=seed, rig=dict(R_m=R, J_kgm2=J), model_form_deviation=dict(
                     formula="dmu = eps*y1*sin(3*pi*sqrt(t))*(1-0.4t), odd in s", eps=EPS_DEV),
                 has_driving_runs=with_drive, scenarios={}, runs=[])
    for (sn, cond, fz, v) in scenarios():
        c = coords(cond, np.array(fz), np.array(v))
        d = {k: float(c[k]) for k in c}
        d.update(condition=cond, Fz_N=fz, V_mps=v)
        if effect == "asymmetry":
            d["drive"] = {k: float(c[k] * ep["drive_factor"][k]) for k in ("x1", "y1", "y2")}
        truth["scenarios"][sn] = d
    for r in runs:
        truth["runs"].append({k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in r.items()})
    with open(os.path.join(outdir, name + ".json"), "w") as fh:
        json.dump(truth, fh, indent=1)
    return name


def all_campaigns():
    out = [("A", "clean", s) for s in (1, 2, 3)] + [("A", e, s) for e in EFFECTS for s in (1, 2)]
    out += [("B", "clean", s) for s in (1, 2)] + [("B", e, 1) for e in EFFECTS]
    return out


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "out"))
    ap.add_argument("--only", nargs="*", help="campaign names, e.g. A_clean_1")
    ap.add_argument("--shard", type=int, default=0); ap.add_argument("--nshard", type=int, default=1)
    ap.add_argument("--seeds", type=int, nargs=2, metavar=("FIRST", "LAST"),
                    help="instead of the default set: clean and every effect at seeds FIRST..LAST, both profiles")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    todo = all_campaigns()
    if a.seeds:
        seeds = range(a.seeds[0], a.seeds[1] + 1)
        todo = [(p, e, s) for p in ("A", "B") for e in ["clean"] + EFFECTS for s in seeds]
    if a.only:
        todo = [c for c in todo if f"{c[0]}_{c[1]}_{c[2]}" in a.only]
    for i, (p, e, s) in enumerate(todo):
        if i % a.nshard == a.shard:
            print(campaign(p, e, s, a.out), flush=True)

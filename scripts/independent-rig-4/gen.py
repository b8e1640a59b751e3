#!/usr/bin/env python
"""Independent rig #4: SYNTHETIC tyre-on-rail campaign generator (blind check).

All data written by this script is synthetic.  Written blind: the only project file
read was data/default.toml (nominal parameter values).  numpy + standard library only.

usage: python gen.py --out DIR --seeds A B [--only NAME ...] [--nshard N --shard K]
"""
import argparse
import json
import math
import os
import sys
import time
import zlib

import numpy as np

GEN = "independent-rig-4"
FS = 2000.0                 # truth simulation rate (Hz)
HS = 1.0 / FS
R_W = 0.49                  # rolling radius of the test tyre (m)
J_W = 12.0                  # wheel + hub + disc + dynamometer inertia (kg m^2)
R_REF = 0.30                # reference (unbraked) measuring wheel radius (m)
FREF = 25500.0              # reference load of MY laws (N)
VREF = 8.4 / 3.6            # reference speed of MY laws (m/s)
LOADS_KN = [18.5, 25.5, 30.5]
SPEEDS_KMH = [4.0, 8.4, 16.3]
EFFECTS = ["clean", "clean_drive", "rolling_resistance", "relaxation_lag", "judder",
           "thermal", "sliding_velocity", "asymmetry", "channel_delay",
           "outside_pressure_drift", "outside_brake_ripple"]
PROFILES = ["G", "H"]
N_REP = 3
ZERO_TIMEOUT_S = 0.06           # encoder zero-speed timeout


# ----------------------------------------------------------------------------- utils
def rng_for(*keys):
    ent = [zlib.crc32(str(k).encode()) for k in keys]
    return np.random.default_rng(np.random.SeedSequence(ent))


def U(rng, a, b):
    return float(rng.uniform(a, b))


def scenarios():
    out = []
    for cond in ("dry", "wet"):
        for L in LOADS_KN:
            for v in SPEEDS_KMH:
                out.append((f"{cond}_{L:g}kN_{v:g}kmh", cond, L * 1000.0, v / 3.6))
    out.append(("val_dry_28kN_15kmh", "dry", 28000.0, 15.0 / 3.6))
    out.append(("val_wet_23kN_5kmh", "wet", 23000.0, 5.0 / 3.6))
    return out


# ----------------------------------------------------------------------------- laws
# value = ref*(1 + cF1*dF + cF2*dF^2) + cV1*(V - Vref) + cV2*(V - Vref)^2,  dF = Fz/Fref - 1
LAW_BASE = {
    "dry": {"x1": (0.152, 0.11, 0.0, 0.0015, 0.0),
            "y1": (0.602, -0.065, 0.025, -0.0055, 0.0),
            "y2": (0.648, -0.045, 0.0, -0.0090, 0.0)},
    "wet": {"x1": (0.121, 0.055, 0.0, -0.0010, 0.0),
            "y1": (0.398, -0.055, 0.0, -0.0085, 0.0),
            "y2": (0.303, -0.050, 0.0, -0.0190, 0.0012)},
}
LAW_FORMULA = ("value = ref*(1 + cF1*dF + cF2*dF^2) + cV1*(V - Vref) + cV2*(V - Vref)^2, "
               "dF = Fz/Fref - 1, Fref = 25500 N, Vref = 2.3333 m/s (V in m/s); "
               "mu(s) = sign(s)*[p(a) for a<=x0, p(x0)+(y2-p(x0))*(a-x0)/(1-x0) for a>x0], a=min(|s|,1), "
               "p(a)=y1*(2a/x1-a^2/x1^2), x0 = 1 - sqrt((1-x1)^2 + (y2-y1)*x1^2/y1)")


def law_eval(c, Fz, V):
    dF = Fz / FREF - 1.0
    dV = V - VREF
    return c["ref"] * (1 + c["cF1"] * dF + c["cF2"] * dF ** 2) + c["cV1"] * dV + c["cV2"] * dV ** 2


def x0_of(x1, y1, y2):
    return 1.0 - np.sqrt((1 - x1) ** 2 + (y2 - y1) * x1 ** 2 / y1)


def draw_laws(seed):
    rng = rng_for(seed, "laws")
    for _ in range(200):
        laws = {}
        for cond, d in LAW_BASE.items():
            laws[cond] = {}
            for k, (ref, a, b, c, e) in d.items():
                laws[cond][k] = {"ref": ref * U(rng, 0.97, 1.03),
                                 "cF1": a * U(rng, 0.7, 1.3), "cF2": b * U(rng, 0.7, 1.3),
                                 "cV1": c * U(rng, 0.7, 1.3), "cV2": e * U(rng, 0.7, 1.3)}
        ok = True
        for _, cond, Fz, V in scenarios():
            x1, y1, y2 = (law_eval(laws[cond][k], Fz, V) for k in ("x1", "y1", "y2"))
            if not (0.08 < x1 < 0.25):
                ok = False
            if cond == "dry" and not (y2 > y1 + 0.015):
                ok = False
            if cond == "wet" and not (y2 < y1 - 0.03):
                ok = False
        if ok:
            return laws
    raise RuntimeError("law draw failed")


def coords(laws, cond, Fz, V):
    return tuple(law_eval(laws[cond][k], Fz, V) for k in ("x1", "y1", "y2"))


# ----------------------------------------------------------------------------- effects
def draw_effect(rng, name, profile):
    e = {"name": name}
    if name in ("clean", "clean_drive"):
        e.update(form="none", formula="no effect")
    elif name == "rolling_resistance":
        form = ["const_coeff", "speed_linear", "load_power", "const_plus_speed2"][rng.integers(4)]
        e["form"] = form
        if form == "const_coeff":
            e.update(c=U(rng, 0.004, 0.010), formula="F_meas = F_curve(s) - Frr, Frr = c*Fz")
        elif form == "speed_linear":
            e.update(c0=U(rng, 0.003, 0.007), c1_s_per_m=U(rng, 0.0008, 0.002),
                     formula="Frr = Fz*(c0 + c1*V)")
        elif form == "load_power":
            e.update(c=U(rng, 0.004, 0.009), b=U(rng, 0.6, 1.3),
                     formula="Frr = c*Fref*(Fz/Fref)^b")
        else:
            e.update(F0_N=U(rng, 60, 180), c2_s2_per_m2=U(rng, 1e-4, 4e-4),
                     formula="Frr = F0 + c2*Fz*V^2")
        e["formula"] += " ; Frr >= 0 always opposes rolling (vehicle moves forward), independent of slip; included in wheel ODE"
    elif name == "relaxation_lag":
        form = ["force_lag", "slip_lag", "force_lag_load"][rng.integers(3)]
        e["form"] = form
        if form == "force_lag":
            e.update(sigma_m=U(rng, 0.04, 0.18), formula="dF/dt = (F_ss(s) - F)*V/sigma")
        elif form == "slip_lag":
            e.update(sigma_m=U(rng, 0.04, 0.18),
                     formula="ds_t/dt = (s - s_t)*V/sigma, F = F_ss(s_t) (tyre sees lagged slip)")
        else:
            e.update(sigma0_m=U(rng, 0.04, 0.15), p=U(rng, 0.5, 1.2),
                     formula="dF/dt = (F_ss(s) - F)*V/sigma, sigma = sigma0*(Fz/Fref)^p")
    elif name == "judder":
        form = ["speed_linear_step", "load_sqrt_ramp", "speed_load_slidingspeed"][rng.integers(3)]
        e["form"] = form
        e.update(amp_rms_rel=U(rng, 0.02, 0.05), bandwidth_Hz=U(rng, 0.6, 2.0),
                 run_freq_sd_Hz=U(rng, 0.7, 1.8), onset_frac=U(rng, 0.0, 0.5))
        if form == "speed_linear_step":
            e.update(f0_Hz=U(rng, 8.0, 13.0), kv_Hz_s_per_m=U(rng, 1.0, 2.5), ramp_width=0.04)
            e["formula"] = ("F += A*n(t)*g(|s|), n: unit-RMS narrow-band Gaussian noise centred at f_run, "
                            "f_run = f0 + kv*V + N(0,sd) (clip 8..25 Hz), g = smooth step 0->1 over "
                            "[s_on, s_on+w], s_on = x1 + onset_frac*(1-x1), A = amp_rms_rel*y1*Fz")
        elif form == "load_sqrt_ramp":
            e.update(f0_Hz=U(rng, 10.0, 19.0), ramp_width=U(rng, 0.2, 0.5))
            e["formula"] = ("F += A*n(t)*g(|s|), f_run = f0*sqrt(Fz/Fref) + N(0,sd), g = linear ramp "
                            "from s_on over ramp_width, A = amp_rms_rel*y1*Fz")
        else:
            e.update(f0_Hz=U(rng, 9.0, 14.0), kv_Hz_s_per_m=U(rng, 0.8, 2.0), kF_Hz=U(rng, -6.0, 6.0),
                     ramp_width=0.05, vs_ref_mps=U(rng, 1.0, 3.0))
            e["formula"] = ("F += A*n(t)*g(|s|)*(0.4+0.6*min(1,|s|V/vs_ref)), f_run = f0 + kv*V + "
                            "kF*(Fz/Fref-1) + N(0,sd)")
    elif name == "thermal":
        form = ["saturating_norecovery", "linear_recovering", "saturating_recovering"][rng.integers(3)]
        e["form"] = form
        sign = 1 if rng.random() < 0.5 else -1
        e.update(kappa=sign * U(rng, 0.05, 0.15), W0_J=U(rng, 20e3, 80e3),
                 kind="cleaning (friction rises)" if sign > 0 else "glazing (friction falls)")
        if form == "saturating_norecovery":
            e["formula"] = ("mu *= 1 + kappa*(1-exp(-W/W0)), dW/dt = |F|*|s|*V (sliding power), "
                            "W reset to 0 at start of each run, no recovery")
        elif form == "linear_recovering":
            e.update(tau_rec_s=U(rng, 1.5, 6.0))
            e["formula"] = "mu *= 1 + kappa*min(W/W0, 1.5), dW/dt = |F||s|V - W/tau_rec"
        else:
            e.update(tau_rec_s=U(rng, 1.5, 6.0))
            e["formula"] = "mu *= 1 + kappa*(1-exp(-W/W0)), dW/dt = |F||s|V - W/tau_rec"
    elif name == "sliding_velocity":
        form = ["exp_saturating", "linear_capped", "rational", "sqrt"][rng.integers(4)]
        e["form"] = form
        e["applies_to"] = ["dry", "wet", "both"][rng.integers(3)]
        if form == "exp_saturating":
            e.update(a=U(rng, 0.10, 0.25), v0_mps=U(rng, 0.8, 2.5),
                     formula="mu *= 1 - a*(1-exp(-vs/v0)), vs = |s|*V")
        elif form == "linear_capped":
            e.update(b_s_per_m=U(rng, 0.02, 0.05), cap=0.3, formula="mu *= max(1 - b*vs, 1-cap), vs=|s|V")
        elif form == "rational":
            e.update(v1_mps=U(rng, 15.0, 40.0), formula="mu *= 1/(1 + vs/v1), vs=|s|V")
        else:
            e.update(c=U(rng, 0.04, 0.09), formula="mu *= 1 - c*sqrt(vs/(1 m/s)), vs=|s|V")
    elif name == "asymmetry":
        form = ["x1", "y1", "y2"][rng.integers(3)]
        sign = 1 if rng.random() < 0.5 else -1
        rel = {"x1": U(rng, 0.12, 0.30), "y1": U(rng, 0.05, 0.12), "y2": U(rng, 0.06, 0.15)}[form]
        e.update(form=f"drive_{form}_scaled", coordinate=form, rel_change=sign * rel,
                 formula=f"driving (s>0): {form}_drive = {form}_brake*(1+rel_change); braking unchanged")
    elif name == "channel_delay":
        form = ["force_late_fractional", "force_late_whole_samples", "others_early"][rng.integers(3)]
        e["form"] = form
        if form == "force_late_whole_samples":
            ts = 0.002 if profile == "G" else 0.004
            kmax = int(0.015 / ts + 1e-9)
            kmin = int(math.ceil(0.002 / ts - 1e-9))
            k = int(rng.integers(max(kmin, 1), kmax + 1))
            e.update(delay_s=k * ts, formula="force(t) recorded = force(t - k*Ts), whole recorder samples")
        elif form == "force_late_fractional":
            e.update(delay_s=U(rng, 0.002, 0.015), formula="force(t) recorded = force(t - d)")
        else:
            e.update(delay_s=U(rng, 0.002, 0.015),
                     formula="slip, load, speed recorded = value(t + d) (force late by d relative to others)")
    elif name == "outside_pressure_drift":
        form = ["linear", "saturating", "sqrt"][rng.integers(3)]
        e.update(form=form, dx1_total=-U(rng, 0.04, 0.12), dy1_total=-U(rng, 0.02, 0.06),
                 tau_runs=U(rng, 10, 30))
        e["formula"] = ("run k (0..N-1 in campaign/CSV order): x1 *= 1 + dx1_total*f(k), y1 *= 1 + dy1_total*f(k); "
                        "f linear k/(N-1), saturating (1-exp(-k/tau))/(1-exp(-(N-1)/tau)), sqrt sqrt(k/(N-1))")
    elif name == "outside_brake_ripple":
        form = ["sin_relative", "sin_relative_2nd", "sin_additive"][rng.integers(3)]
        e.update(form=form, r=U(rng, 0.04, 0.12), r2_frac=U(rng, 0.2, 0.5))
        e["formula"] = ("braking torque Tb(t) -> Tb*(1 + r*sin(theta+phi)) [sin_relative]; "
                        "+ r*r2_frac*sin(2theta+phi2) [sin_relative_2nd]; Tb + r*Tb_max*sin(theta+phi) "
                        "[sin_additive]; theta = wheel angle (once per revolution), phi per run; tyre clean")
    else:
        raise ValueError(name)
    return e


# ----------------------------------------------------------------------------- programmes
def ramp_shape(rng, u):
    kind = ["linear", "exponential", "two_slope", "sine_onset", "power"][rng.integers(5)]
    if kind == "linear":
        return kind, u, {}
    if kind == "exponential":
        b = U(rng, 1.5, 4.0)
        return kind, (1 - np.exp(-b * u)) / (1 - math.exp(-b)), {"beta": b}
    if kind == "two_slope":
        uk, fk = U(rng, 0.4, 0.7), U(rng, 0.2, 0.45)
        return kind, np.interp(u, [0, uk, 1], [0, fk, 1]), {"knee_u": uk, "knee_f": fk}
    if kind == "sine_onset":
        return kind, 0.5 * (1 - np.cos(np.pi * u)), {}
    p = U(rng, 1.5, 2.5)
    return kind, u ** p, {"p": p}


def build_run(rng, cond, Fz0, V0, laws, effect, drive_campaign):
    """Returns arrays (mode, Tprog, sref) and an event summary."""
    segs_mode, segs_T, segs_s = [], [], []
    events = []
    t = 0.0

    def add(mode, T, s):
        segs_mode.append(np.full(len(T), mode, float) if np.isscalar(mode) else mode)
        segs_T.append(T)
        segs_s.append(s)

    def ctrl_tail():
        # controller keeps s_ref = 0 for 0.4 s, then hands over to zero torque over 0.3 s
        n1, n2 = int(0.4 * FS), int(0.3 * FS)
        add(np.concatenate([np.ones(n1), 1 - np.arange(1, n2 + 1) / n2]), np.zeros(n1 + n2), np.zeros(n1 + n2))
        return (n1 + n2) / FS

    def free(d):
        n = int(round(d * FS))
        add(0, np.zeros(n), np.zeros(n))
        return n / FS

    t += free(U(rng, 0.6, 1.0))
    n_ev = int(rng.integers(2, 5))
    kinds = []
    for i in range(n_ev):
        if effect == "outside_brake_ripple":
            k = "torque" if rng.random() < 0.8 else "slip"
        else:
            k = "torque" if rng.random() < 0.65 else "slip"
        kinds.append(k)
    if drive_campaign:
        drive_idx = set(i for i in range(n_ev) if rng.random() < 0.35)
        if not drive_idx:
            drive_idx = {int(rng.integers(n_ev))}
        if len(drive_idx) == n_ev:          # keep at least one braking per run
            drive_idx.discard(int(rng.integers(n_ev)))
        for i in drive_idx:
            kinds[i] = "drive_slip"
    x1b, y1b, y2b = coords(laws, cond, Fz0, V0)
    for k in kinds:
        ev = {"t_start_s": round(t, 4), "type": k}
        if k == "torque":
            Tr = U(rng, 0.8, 2.2)
            margin = U(rng, 1.35, 1.7)
            Tm = margin * R_W * Fz0 * max(y1b, y2b)
            n = int(round(Tr * FS))
            u = np.arange(1, n + 1) / n
            shape, f, par = ramp_shape(rng, u)
            Th = U(rng, 0.3, 0.7)
            nh = int(round(Th * FS))
            ctrl_rel = (effect == "relaxation_lag") or rng.random() < 0.25
            if ctrl_rel:
                # controlled release: the slip controller brings the slip back from lock
                Trel = U(rng, 0.3, 0.8)
                nrl = int(round(Trel * FS))
                rel_kind = "slip_controlled_ramp"
                T = -Tm * np.concatenate([f, np.ones(nh)])
                add(0, T, np.zeros(len(T)))
                add(1, np.zeros(nrl), -1.0 + np.arange(1, nrl + 1) / nrl)
                T = np.concatenate([T, np.zeros(nrl)])
                t += ctrl_tail()
            else:
                Trel = U(rng, 0.05, 0.25)
                nrl = int(round(Trel * FS))
                urel = np.arange(1, nrl + 1) / nrl
                if rng.random() < 0.5:
                    rel_kind, g = "linear", 1 - urel
                else:
                    rel_kind, g = "exponential", (np.exp(-4 * urel) - math.exp(-4)) / (1 - math.exp(-4))
                T = -Tm * np.concatenate([f, np.ones(nh), g])
                add(0, T, np.zeros(len(T)))
            ev.update(ramp_shape=shape, ramp_params=par, ramp_s=Tr, brake_torque_max_Nm=Tm,
                      hold_s=Th, release_s=Trel, release_shape=rel_kind)
            t += len(T) / FS
        else:
            sgn = 1.0 if k == "drive_slip" else -1.0
            s_end = U(rng, 0.3, 0.9) if sgn > 0 else U(rng, 0.4, 1.0)
            if rng.random() < 0.5:
                prog = "sweep"
                Tsw, Th, Tdn = U(rng, 1.2, 3.0), U(rng, 0.2, 0.4), U(rng, 0.25, 0.5)
                tt = np.arange(int(round((Tsw + Th + Tdn) * FS))) / FS
                s = np.interp(tt, [0, Tsw, Tsw + Th, Tsw + Th + Tdn], [0, s_end, s_end, 0])
                ev.update(program=prog, sweep_s=Tsw, hold_s=Th, down_s=Tdn)
            else:
                prog = "steps"
                nl = int(rng.integers(4, 7))
                Th = U(rng, 0.25, 0.45)
                lev = s_end * np.arange(1, nl + 1) / nl
                tr = 0.03
                kt, kv = [0.0], [0.0]
                tc = 0.0
                for L in lev:
                    kt += [tc + tr, tc + tr + Th]
                    kv += [L, L]
                    tc += tr + Th
                Tdn = U(rng, 0.25, 0.5)
                kt.append(tc + Tdn)
                kv.append(0.0)
                tt = np.arange(int(round(kt[-1] * FS))) / FS
                s = np.interp(tt, kt, kv)
                ev.update(program=prog, levels=nl, step_hold_s=Th, down_s=Tdn)
            ev.update(slip_max=sgn * s_end)
            add(1, np.zeros(len(s)), sgn * s)
            t += len(s) / FS
            t += ctrl_tail()
        events.append(ev)
        t += free(U(rng, 0.6, 1.2))
    return (np.concatenate(segs_mode), np.concatenate(segs_T), np.concatenate(segs_s), events)


# ----------------------------------------------------------------------------- campaign
def make_campaign(seed, profile, effect):
    rng = rng_for(seed, profile, effect)
    laws = draw_laws(seed)
    eff = draw_effect(rng, effect, profile)
    drive_campaign = effect in ("clean_drive", "asymmetry")
    scens = scenarios()
    runs = []
    for (sname, cond, Fz0, V0) in scens:
        for r in range(1, N_REP + 1):
            mode, Tp, sref, events = build_run(rng, cond, Fz0, V0, laws, effect, drive_campaign)
            runs.append(dict(name=f"{sname}_r{r}", scenario=sname, cond=cond, Fz0=Fz0, V0=V0,
                             mode=mode, Tp=Tp, sref=sref, events=events, n=len(mode)))
    nr = len(runs)
    N = max(r["n"] for r in runs)
    tgrid = np.arange(N) / FS

    # ---- truth load & speed and programme arrays, shape (N, nr)
    Fz = np.empty((N, nr)); V = np.empty((N, nr)); Vd = np.empty((N, nr))
    mode = np.zeros((N, nr)); Tp = np.zeros((N, nr)); sref = np.zeros((N, nr))
    for i, r in enumerate(runs):
        n = r["n"]
        Fz0, V0 = r["Fz0"], r["V0"]
        mode[:n, i] = r["mode"]; Tp[:n, i] = r["Tp"]; sref[:n, i] = r["sref"]
        # slow load variation + load transfer with braking activity
        a1, a2 = U(rng, 0.002, 0.006), U(rng, 0.001, 0.004)
        f1, f2 = U(rng, 0.2, 0.8), U(rng, 1.5, 4.0)
        p1, p2 = U(rng, 0, 2 * np.pi), U(rng, 0, 2 * np.pi)
        c_lt = U(rng, 0.01, 0.03) * (1 if rng.random() < 0.5 else -1)
        act = np.zeros(N)
        tm = max(1.0, np.max(np.abs(r["Tp"])))
        act[:n] = np.maximum(np.abs(r["Tp"]) / tm, np.minimum(np.abs(r["sref"]) / 0.3, 1.0))
        al = 1 - math.exp(-HS / 0.08)
        env = _lp1(act, al)
        Fz[:, i] = Fz0 * (1 + a1 * np.sin(2 * np.pi * f1 * tgrid + p1) + a2 * np.sin(2 * np.pi * f2 * tgrid + p2)
                          + c_lt * env)
        av, fv, pv = U(rng, 0.005, 0.015), U(rng, 0.05, 0.2), U(rng, 0, 2 * np.pi)
        V[:, i] = V0 * (1 + av * np.sin(2 * np.pi * fv * tgrid + pv))
        Vd[:, i] = V0 * av * 2 * np.pi * fv * np.cos(2 * np.pi * fv * tgrid + pv)
        r["truth_var"] = {"load_sin_amp": [a1, a2], "load_sin_Hz": [f1, f2], "load_transfer_coeff": c_lt,
                          "speed_sin_amp": av, "speed_sin_Hz": fv}

    # ---- laws along the time grid (brake and drive sets)
    wet = np.array([r["cond"] == "wet" for r in runs])
    X1 = np.empty((N, nr)); Y1 = np.empty((N, nr)); Y2 = np.empty((N, nr))
    for cond in ("dry", "wet"):
        m = wet if cond == "wet" else ~wet
        x1, y1, y2 = coords(laws, cond, Fz[:, m], V[:, m])
        X1[:, m] = x1; Y1[:, m] = y1; Y2[:, m] = y2
    if effect == "outside_pressure_drift":
        k = np.arange(nr)
        if eff["form"] == "linear":
            f = k / (nr - 1)
        elif eff["form"] == "saturating":
            f = (1 - np.exp(-k / eff["tau_runs"])) / (1 - math.exp(-(nr - 1) / eff["tau_runs"]))
        else:
            f = np.sqrt(k / (nr - 1))
        fx = 1 + eff["dx1_total"] * f
        fy = 1 + eff["dy1_total"] * f
        X1 *= fx[None, :]; Y1 *= fy[None, :]
        for i, r in enumerate(runs):
            r["drift_x1_factor"] = float(fx[i]); r["drift_y1_factor"] = float(fy[i])
    brake = _curve_set(X1, Y1, Y2)
    asym = effect == "asymmetry"
    if asym:
        X1d, Y1d, Y2d = X1.copy(), Y1.copy(), Y2.copy()
        {"x1": X1d, "y1": Y1d, "y2": Y2d}[eff["coordinate"]][...] *= 1 + eff["rel_change"]
        drive = _curve_set(X1d, Y1d, Y2d)
    else:
        drive = brake

    # ---- effect arrays
    Frr = None
    if effect == "rolling_resistance":
        f = eff["form"]
        if f == "const_coeff":
            Frr = eff["c"] * Fz
        elif f == "speed_linear":
            Frr = Fz * (eff["c0"] + eff["c1_s_per_m"] * V)
        elif f == "load_power":
            Frr = eff["c"] * FREF * (Fz / FREF) ** eff["b"]
        else:
            Frr = eff["F0_N"] + eff["c2_s2_per_m2"] * Fz * V ** 2
    jud = None
    if effect == "judder":
        jud = np.zeros((N, nr)); s_on = np.zeros(nr)
        freqs = np.fft.rfftfreq(N, HS)
        for i, r in enumerate(runs):
            x1n, y1n, _ = coords(laws, r["cond"], r["Fz0"], r["V0"])
            f = eff["form"]
            if f == "speed_linear_step":
                fr = eff["f0_Hz"] + eff["kv_Hz_s_per_m"] * r["V0"]
            elif f == "load_sqrt_ramp":
                fr = eff["f0_Hz"] * math.sqrt(r["Fz0"] / FREF)
            else:
                fr = eff["f0_Hz"] + eff["kv_Hz_s_per_m"] * r["V0"] + eff["kF_Hz"] * (r["Fz0"] / FREF - 1)
            fr = float(np.clip(fr + rng.normal(0, eff["run_freq_sd_Hz"]), 8.0, 25.0))
            spec = np.exp(-0.5 * ((freqs - fr) / eff["bandwidth_Hz"]) ** 2)
            z = spec * (rng.normal(size=len(freqs)) + 1j * rng.normal(size=len(freqs)))
            nb = np.fft.irfft(z, N)
            nb /= np.sqrt(np.mean(nb ** 2))
            jud[:, i] = eff["amp_rms_rel"] * y1n * r["Fz0"] * nb
            s_on[i] = min(0.95, x1n + eff["onset_frac"] * (1 - x1n) + rng.normal(0, 0.02))
            s_on[i] = max(s_on[i], x1n * 1.02)
            r["judder_freq_Hz"] = fr; r["judder_onset_slip"] = float(s_on[i])
        jw = eff["ramp_width"]
    sv = None
    if effect == "sliding_velocity":
        ap = eff["applies_to"]
        sv = np.array([(ap == "both") or (ap == r["cond"]) for r in runs], float)
    sig = None
    if effect == "relaxation_lag":
        if eff["form"] == "force_lag_load":
            sig = eff["sigma0_m"] * (Fz / FREF) ** eff["p"]
        else:
            sig = np.full((N, nr), eff["sigma_m"])
        alpha = 1 - np.exp(-HS * V / sig)
    dev = None
    if profile == "G":
        dev_amp = U(rng, 0.001, 0.003)
        dev_k = int(rng.integers(1, 4))
        dev = dev_amp
    rip = None
    if effect == "outside_brake_ripple":
        rip_phi = rng.uniform(0, 2 * np.pi, nr); rip_phi2 = rng.uniform(0, 2 * np.pi, nr)
        Tmax = np.array([max(1.0, np.max(np.abs(r["Tp"]))) for r in runs])
        for i, r in enumerate(runs):
            r["ripple_phase_rad"] = float(rip_phi[i])

    # ---- wheel simulation (implicit Euler on slip, vectorised over runs)
    kc = U(rng, 40.0, 80.0)          # slip controller bandwidth (1/s)
    dsref = np.gradient(sref, HS, axis=0)
    s = np.zeros(nr)
    Fprev = np.zeros(nr)
    th = rng.uniform(0, 2 * np.pi, nr)
    W = np.zeros(nr); mth = np.ones(nr)
    Feff = np.zeros(nr); s_t = np.zeros(nr)
    S_out = np.empty((N, nr)); F_out = np.empty((N, nr)); TH = np.empty((N, nr))
    th0 = th.copy()
    Tlim = 2.0 * R_W * np.array([r["Fz0"] for r in runs]) * 0.8

    def force(sv_, j):
        a = np.minimum(np.abs(sv_), 1.0)
        if asym:
            pos = sv_ > 0
            x1 = np.where(pos, drive[0][j], brake[0][j]); y1 = np.where(pos, drive[1][j], brake[1][j])
            x0 = np.where(pos, drive[3][j], brake[3][j]); px0 = np.where(pos, drive[4][j], brake[4][j])
            sl = np.where(pos, drive[5][j], brake[5][j])
        else:
            x1, y1, x0, px0, sl = brake[0][j], brake[1][j], brake[3][j], brake[4][j], brake[5][j]
        ax = a / x1
        inpar = a <= x0
        mu = np.where(inpar, y1 * ax * (2 - ax), px0 + sl * (a - x0))
        dmu = np.where(inpar, 2 * y1 / x1 * (1 - ax), sl)
        dmu = np.where(np.abs(sv_) > 1, 0.0, dmu)
        fz = Fz[j]
        m = mth
        if sv is not None:
            vs = np.abs(sv_) * V[j]
            f = eff["form"]
            if f == "exp_saturating":
                ms = 1 - eff["a"] * (1 - np.exp(-vs / eff["v0_mps"]))
            elif f == "linear_capped":
                ms = np.maximum(1 - eff["b_s_per_m"] * vs, 1 - eff["cap"])
            elif f == "rational":
                ms = 1 / (1 + vs / eff["v1_mps"])
            else:
                ms = 1 - eff["c"] * np.sqrt(vs)
            ms = 1 + sv * (ms - 1)
            m = m * ms
        Fm = fz * mu * m
        F = np.sign(sv_) * Fm
        dF = fz * dmu * m
        if jud is not None:
            g = np.clip((a - s_on) / jw, 0, 1)
            if eff["form"] == "speed_linear_step":
                g = g * g * (3 - 2 * g)
            elif eff["form"] == "speed_load_slidingspeed":
                g = g * (0.4 + 0.6 * np.minimum(1, np.abs(sv_) * V[j] / eff["vs_ref_mps"]))
            F = F + jud[j] * g
        if dev is not None:
            F = F + dev_amp * y1 * fz * np.sign(sv_) * np.sin(dev_k * np.pi * a)
        if Frr is not None:
            F = F - Frr[j]
        return F, dF

    lag = effect == "relaxation_lag"
    Fprev, _ = force(s, 0)
    Feff = Fprev.copy()
    for j in range(N):
        # record the state at t_j = j*HS, then advance to t_{j+1}
        S_out[j] = s; F_out[j] = Fprev; TH[j] = th
        Vj = V[j]
        k = R_W / (J_W * Vj)
        drift = (1 + s) * Vd[j] / Vj
        Tc = R_W * Fprev + (dsref[j] + kc * (sref[j] - s) + drift) / k
        Tc = np.clip(Tc, -Tlim, Tlim)
        T = mode[j] * Tc + (1 - mode[j]) * Tp[j]
        if rip is not None or effect == "outside_brake_ripple":
            f = eff["form"]
            br = T < 0
            if f == "sin_relative":
                Tr_ = T * (1 + eff["r"] * np.sin(th + rip_phi))
            elif f == "sin_relative_2nd":
                Tr_ = T * (1 + eff["r"] * np.sin(th + rip_phi) + eff["r"] * eff["r2_frac"] * np.sin(2 * th + rip_phi2))
            else:
                Tr_ = T - eff["r"] * Tmax * np.sin(th + rip_phi) * np.minimum(1.0, -T / (0.05 * Tmax))
            T = np.where(br, Tr_, T)
        if not lag:
            sn = s.copy()
            for _ in range(3):
                F, dF = force(sn, j)
                g = sn - s - HS * (k * (T - R_W * F) - drift)
                gp = 1 + HS * k * R_W * dF
                gp = np.maximum(gp, 0.3)
                sn = np.clip(sn - g / gp, -1.0, 1.5)
            F, dF = force(sn, j)
        else:
            sn = np.clip(s + HS * (k * (T - R_W * Feff) - drift), -1.0, 1.5)
            if eff["form"] == "slip_lag":
                s_t = s_t + alpha[j] * (sn - s_t)
                F, _ = force(s_t, j)
                Feff = F
            else:
                Fss, _ = force(sn, j)
                Feff = Feff + alpha[j] * (Fss - Feff)
                F = Feff
        s = sn
        if effect == "thermal":
            P = np.abs(F) * np.abs(s) * Vj
            if eff["form"] == "saturating_norecovery":
                W = W + HS * P
                mth = 1 + eff["kappa"] * (1 - np.exp(-W / eff["W0_J"]))
            elif eff["form"] == "linear_recovering":
                W = W + HS * (P - W / eff["tau_rec_s"])
                mth = 1 + eff["kappa"] * np.minimum(W / eff["W0_J"], 1.5)
            else:
                W = W + HS * (P - W / eff["tau_rec_s"])
                mth = 1 + eff["kappa"] * (1 - np.exp(-W / eff["W0_J"]))
        Fprev = F
        th = th + HS * Vj * (1 + s) / R_W

    truth = dict(Fz=Fz, V=V, S=S_out, F=F_out, TH=TH, th0=th0, t=tgrid)
    meas = {}
    if profile == "G":
        mp = {"dev_amp": dev_amp, "dev_k": dev_k}
        rec = record_G(rng, runs, truth, eff, mp)
    else:
        rec = record_H(rng, runs, truth, eff, {})
    # truth JSON
    scen_truth = {}
    for (sname, cond, Fz0, V0) in scens:
        x1, y1, y2 = coords(laws, cond, Fz0, V0)
        b = {"x1": x1, "y1": y1, "y2": y2, "x0": float(x0_of(x1, y1, y2))}
        d = dict(b)
        if asym:
            d[eff["coordinate"]] = d[eff["coordinate"]] * (1 + eff["rel_change"])
            d["x0"] = float(x0_of(d["x1"], d["y1"], d["y2"]))
        scen_truth[sname] = {"condition": cond, "wetness": int(cond == "wet"), "load_N": Fz0,
                             "speed_mps": V0, "speed_kmh": V0 * 3.6, "braking": b, "driving": d}
    run_info = {}
    for r in runs:
        ri = {"scenario": r["scenario"], "duration_s": r["n"] / FS, "events": r["events"],
              "truth_variation": r["truth_var"]}
        for key in ("drift_x1_factor", "drift_y1_factor", "judder_freq_Hz", "judder_onset_slip",
                    "ripple_phase_rad"):
            if key in r:
                ri[key] = r[key]
        ri.update(rec["per_run"].get(r["name"], {}))
        run_info[r["name"]] = ri
    truth_json = {
        "synthetic": True, "generator": GEN, "seed": seed, "profile": profile,
        "campaign": f"{profile}_{effect}_{seed}",
        "note": "ALL DATA SYNTHETIC; generated blind (only data/default.toml read)",
        "effect": eff,
        "laws": {"formula": LAW_FORMULA, "Fref_N": FREF, "Vref_mps": VREF, "coefficients": laws,
                 "driving": "same as braking" if not asym else "see effect (asymmetry)"},
        "simulation": {"fs_Hz": FS, "wheel_radius_m": R_W, "wheel_inertia_kgm2": J_W,
                       "reference_wheel_radius_m": R_REF, "slip_controller_bandwidth_1ps": kc,
                       "wheel_ode": "J*domega/dt = T - R*F, s = omega*R/V - 1, implicit Euler on s, omega>=0",
                       "load_truth": "Fz0*(1 + a1 sin + a2 sin + c_lt*activity envelope)",
                       "speed_truth": "V0*(1 + av*sin(2 pi fv t + p))"},
        "measurement_profile": rec["profile"],
        "scenarios": scen_truth,
        "runs": run_info,
        "run_order": [r["name"] for r in runs],
    }
    return rec["rows"], truth_json


def _lp1(x, al):
    y = np.empty_like(x)
    acc = x[0]
    # scalar loop is slow; use block recursion via lfilter-like approach with numpy
    # y[n] = (1-al) y[n-1] + al x[n]  -> exact via cumulative sums in chunks
    n = len(x)
    b = 1 - al
    chunk = 400
    pw = b ** np.arange(1, chunk + 1)
    for s0 in range(0, n, chunk):
        xs = x[s0:s0 + chunk]
        m = len(xs)
        # y[s0+i] = b^(i+1) acc + al * sum_{k<=i} b^(i-k) x[s0+k]
        p = pw[:m]
        conv = np.convolve(xs, al * b ** np.arange(m))[:m]
        ys = p * acc + conv
        y[s0:s0 + m] = ys
        acc = ys[-1]
    return y


def _curve_set(X1, Y1, Y2):
    X0 = x0_of(X1, Y1, Y2)
    PX0 = Y1 * (2 * X0 / X1 - X0 ** 2 / X1 ** 2)
    SL = (Y2 - PX0) / (1 - X0)
    return (X1, Y1, Y2, X0, PX0, SL)


# ----------------------------------------------------------------------------- recorders
def _delays(eff):
    """(force delay, other-channel advance) in s from the channel_delay effect."""
    if eff["name"] != "channel_delay":
        return 0.0, 0.0
    if eff["form"] == "others_early":
        return 0.0, eff["delay_s"]
    return eff["delay_s"], 0.0


def enc_speed(theta, tg, te, ppr, Tw, clock):
    d = 2 * np.pi / ppr
    th_e = np.interp(te, tg, theta)
    th_s = np.interp(te - Tw, tg, theta)
    n_last = np.floor(th_e / d)
    n_first = np.minimum(np.floor(th_s / d) + 1, n_last - 1)
    t_last = np.interp(n_last * d, theta, tg)
    t_first = np.interp(n_first * d, theta, tg)
    t_last = np.round(t_last / clock) * clock
    t_first = np.round(t_first / clock) * clock
    w = (n_last - n_first) * d / np.maximum(t_last - t_first, clock)
    w = np.minimum(w, d / np.maximum(te - t_last, clock))
    w = np.where(te - t_last > ZERO_TIMEOUT_S, 0.0, w)   # zero-speed timeout
    return w


def record_G(rng, runs, truth, eff, mp):
    fs = 500.0; ppr = 2000; Tw = 1 / fs; clock = 1e-6
    slip_late = 0.002
    e_rr = U(rng, -0.002, 0.002)
    slip_wn = 3e-4
    fn, zeta = U(rng, 65.0, 75.0), U(rng, 0.17, 0.23)
    gps_noise = 0.01
    dF, adv = _delays(eff)
    # dynamometer resonance, bilinear with prewarp at fn (vectorised over runs)
    wn = 2 * np.pi * fn
    K = wn / math.tan(wn * HS / 2)
    a0 = K * K + 2 * zeta * wn * K + wn * wn
    a1 = (-2 * K * K + 2 * wn * wn) / a0
    a2 = (K * K - 2 * zeta * wn * K + wn * wn) / a0
    b0 = wn * wn / a0
    Ft = truth["F"]
    N = Ft.shape[0]
    Fr = np.empty_like(Ft)
    y1 = Ft[0].copy(); y2 = Ft[0].copy(); x1 = Ft[0].copy(); x2 = Ft[0].copy()
    for j in range(N):
        x = Ft[j]
        y = b0 * (x + 2 * x1 + x2) - a1 * y1 - a2 * y2
        Fr[j] = y
        x2, x1 = x1, x
        y2, y1 = y1, y
    tg = truth["t"]
    rows = []
    per_run = {}
    for i, r in enumerate(runs):
        n = r["n"]
        T_end = (n - 1) / FS
        tk = np.arange(0, T_end - 0.02, 1 / fs)
        # wheel angles with a free-rolling extension before t=0
        ext = np.arange(-200, 0) / FS
        s0 = truth["S"][0, i]
        v0 = truth["V"][0, i]
        thb = np.concatenate([truth["th0"][i] + ext * v0 * (1 + s0) / R_W, truth["TH"][:n, i]])
        thb = thb + 1e-9 * np.arange(len(thb))
        thr = 20.0 + np.concatenate([ext * v0 / R_REF, [0.0],
                                     np.cumsum(truth["V"][:n - 1, i]) * HS / R_REF])
        thr = thr + 1e-9 * np.arange(len(thr))
        tge = np.concatenate([ext, tg[:n]])
        te = tk - slip_late + adv
        wb = enc_speed(thb, tge, te, ppr, Tw, clock)
        wr = enc_speed(thr, tge, te, ppr, Tw, clock)
        slip = wb * R_W / (wr * R_REF) * (1 + e_rr) - 1 + rng.normal(0, slip_wn, len(tk))
        Fz0 = r["Fz0"]
        force = np.interp(tk - dF, tg[:n], Fr[:n, i]) + rng.normal(0, 60 + 0.003 * Fz0, len(tk))
        load = np.interp(tk + adv, tg[:n], truth["Fz"][:n, i]) * (1 + rng.normal(0, 0.003, len(tk)))
        tgps = np.arange(0, T_end + 0.1, 0.1)
        vg = np.interp(tgps, tg[:n], truth["V"][:n, i]) + rng.normal(0, gps_noise, len(tgps))
        speed = np.interp(tk + adv, tgps, vg)
        rows.append((r["name"], r["scenario"], tk, slip, load, speed, int(r["cond"] == "wet"), force))
    prof = {"name": "G", "description": "slip-controlled test trailer, 500 Hz",
            "sample_rate_Hz": fs,
            "slip": {"method": "two incremental encoders (braked wheel and unbraked reference wheel), "
                     "edges counted per 2 ms sample window with 1 us edge time-stamps (M/T method; "
                     "falls back to the last edge period when <2 edges; speed bounded by "
                     "edge_angle/(time since last edge); zero after 60 ms without an edge)",
                     "pulses_per_rev": ppr, "timestamp_clock_s": clock, "window_s": Tw,
                     "white_noise_sd": slip_wn, "slip_late_vs_force_s": slip_late,
                     "rolling_radius_ratio_error": e_rr,
                     "slip_offset_effect": "s_meas = (1+s)*(1+e) - 1 = s + e*(1+s)"},
            "force": {"dynamometer_resonance_Hz": fn, "damping_ratio": zeta,
                      "discretisation": "bilinear with prewarp at 2 kHz truth rate",
                      "noise_sd": "60 N + 0.003*Fz_nominal"},
            "model_form_deviation": {"amp_rel_peak": mp["dev_amp"], "k": mp["dev_k"],
                                     "formula": "F += amp*y1*Fz*sign(s)*sin(k*pi*min(|s|,1)) (in the truth force)"},
            "load": {"noise_rel_sd": 0.003},
            "speed": {"gps_rate_Hz": 10.0, "gps_noise_sd_mps": gps_noise, "interpolation": "linear"},
            "channel_delay_effect": {"force_delay_s": dF, "others_advance_s": adv}}
    return {"rows": rows, "profile": prof, "per_run": per_run}


def record_H(rng, runs, truth, eff, mp):
    fs = 250.0; jit = 0.3e-3; fc = U(rng, 38.0, 42.0)
    al = 1 - math.exp(-2 * np.pi * fc * HS)
    dF, adv = _delays(eff)
    chans = np.stack([truth["S"], truth["F"], truth["Fz"], truth["V"]], axis=2)  # N, nr, 4
    N = chans.shape[0]
    out = np.empty_like(chans)
    y = chans[0].copy()
    for j in range(N):
        y = y + al * (chans[j] - y)
        out[j] = y
    tg = truth["t"]
    rows = []
    per_run = {}
    for i, r in enumerate(runs):
        n = r["n"]
        T_end = (n - 1) / FS
        kk = np.arange(0, T_end - 0.02, 1 / fs)
        u = rng.uniform(-jit, jit, len(kk)); u[0] = 0.0
        tk = kk + u
        m = len(tk)
        rw_sd = U(rng, 2e-4, 6e-4)
        rw = np.cumsum(rng.normal(0, rw_sd / math.sqrt(m), m))
        slip = np.interp(tk + adv, tg[:n], out[:n, i, 0]) + rng.normal(0, 0.002, m) + rw
        Ft = np.interp(tk - dF, tg[:n], out[:n, i, 1])
        force = Ft + rng.normal(0, 1, m) * (30 + 0.005 * np.abs(Ft))
        gain = U(rng, -0.008, 0.008)
        load = np.interp(tk + 0.003 + adv, tg[:n], out[:n, i, 2]) * (1 + gain)
        speed = np.interp(tk + adv, tg[:n], out[:n, i, 3]) * (1 + rng.normal(0, 0.003, m))
        keep = rng.random(m) >= 0.003
        keep[0] = True
        per_run[r["name"]] = {"H_load_gain_error": gain, "H_slip_randomwalk_sd_end": rw_sd,
                              "H_dropped_samples": int((~keep).sum())}
        rows.append((r["name"], r["scenario"], tk[keep], slip[keep], load[keep], speed[keep],
                     int(r["cond"] == "wet"), force[keep]))
    prof = {"name": "H", "description": "truck-mounted rig, 250 Hz",
            "sample_rate_Hz": fs, "timestamp_jitter_s": jit,
            "jitter_model": "sample k taken at k/250 + U(-0.3,0.3) ms (first sample at 0); the recorded "
                            "time_s is that jittered time rounded to 0.1 ms",
            "analog_lowpass": {"order": 1, "cutoff_Hz": fc, "channels": "all four"},
            "slip": {"white_noise_sd": 0.002, "random_walk": "per run, sd at run end U(2e-4,6e-4)"},
            "force": {"noise_sd": "30 N + 0.005*|F|"},
            "load": {"gain_error_per_run": "U(-0.008,0.008), see runs", "load_early_s": 0.003},
            "speed": {"noise_rel_sd": 0.003},
            "dropped_fraction": 0.003,
            "channel_delay_effect": {"force_delay_s": dF, "others_advance_s": adv}}
    return {"rows": rows, "profile": prof, "per_run": per_run}


# ----------------------------------------------------------------------------- output
def write_csv(path, rows):
    with open(path, "w") as fh:
        fh.write("run,scenario,time_s,slip,load_N,speed_mps,wetness,force_N\n")
        for (name, scen, t, s, L, v, w, F) in rows:
            t = np.round(t, 4) + 0.0
            s = np.round(s, 5) + 0.0
            L = np.round(L) + 0.0
            v = np.round(v, 3) + 0.0
            F = np.round(F) + 0.0
            pre = f"{name},{scen},"
            fh.write("".join(f"{pre}{a:.4f},{b:.5f},{c:.0f},{d:.3f},{w},{e:.0f}\n"
                             for a, b, c, d, e in zip(t.tolist(), s.tolist(), L.tolist(),
                                                      v.tolist(), F.tolist())))


def _json_default(o):
    if isinstance(o, (np.floating,)):
        return float(o)
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(type(o))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", required=True)
    ap.add_argument("--seeds", nargs=2, type=int, required=True)
    ap.add_argument("--only", nargs="*")
    ap.add_argument("--nshard", type=int, default=1)
    ap.add_argument("--shard", type=int, default=0)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    camps = [(s, p, e) for s in range(a.seeds[0], a.seeds[1] + 1) for p in PROFILES for e in EFFECTS]
    if a.only:
        camps = [c for c in camps if c[2] in a.only or f"{c[1]}_{c[2]}_{c[0]}" in a.only]
    camps = [c for i, c in enumerate(camps) if i % a.nshard == a.shard]
    for (s, p, e) in camps:
        t0 = time.time()
        rows, tj = make_campaign(s, p, e)
        base = os.path.join(a.out, f"{p}_{e}_{s}")
        write_csv(base + ".csv", rows)
        with open(base + ".truth.json", "w") as fh:
            json.dump(tj, fh, indent=1, default=_json_default)
        print(f"{p}_{e}_{s}: {time.time() - t0:.1f} s, {os.path.getsize(base + '.csv') / 1e6:.1f} MB, "
              f"form={tj['effect']['form']}", flush=True)


if __name__ == "__main__":
    main()

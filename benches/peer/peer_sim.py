#!/usr/bin/env python3
"""Independent numpy/scipy peer of the Rust nonlinear time-domain simulation (`aeroelastic simulate`).

It reads the same bridge configuration (and optionally an absorber design), builds the same
nondimensional model (docs/MODEL.md §2-§5, §7, §8), integrates it with
scipy.integrate.solve_ivp(method="DOP853") and prints a JSON summary on stdout:

    python3 benches/peer/peer_sim.py configs/runyang.json --speed 65 --modes 6 \
        [--design configs/designs/h-paper.json] [--duration 1200] [--rtol 1e-7]

What is mirrored from the Rust code (crates/model/src):
  units.rs       omega = sqrt(k_d/(m_d l^4)), U = U_w/(l omega), mu = M/(m_d l), t_hat = omega t
  bridge.rs      m_bar, J_bar, alpha_c, eta_c, gamma, b_c, lambda_c, rho_bar; parabola curvature
                 m_0 g l / H_c with m_0 = m_c + m_d/2
  cable.rs       a_j = 2 c/(j pi) (odd j), 0 (even j)   [parabola only; catenary is refused]
  galerkin.rs    diagonal masses m_bar/2, J_bar/2; K = diag + rank-one cable term;
                 damping (c/2) = m_bar zeta w2 and J_bar zeta w3 with w2, w3 the lowest
                 undamped frequencies of each field
  aero.rs        quasi-steady loads: alpha_I = atan(-(udot + a b thetadot)/U), ...
  assembly.rs    Gauss-Legendre projection of the loads; device point forces f_i and moments
                 s_i f_i; device accelerations ydd_i = -f_i/mu_i - sum_k phi_k(x_i)(qdd_k + s_i pdd_k)
  design.rs      cluster expansion (pairs, spacing, one device per side s = +-b_c/2)
  absorber/      VE law f = c ydot + k y; Bouc-Wen law in the normalized form of bouc_wen.rs
  simulate.rs    initial state, per-component absolute tolerances (`tolerances()`), LCO
                 amplitude over the last 25 % of the run, traveled distance as a carried,
                 uncontrolled running integral

Integration paths:
  default              scipy.integrate.solve_ivp(method="DOP853"), Bouc-Wen signs evaluated live
                       inside the right-hand side (bouc_wen.rs `evaluate`): the error control
                       copes with the kinks, as the Rust code does with
                       simulation.switching_events = false;
  --switching-events   the Bouc-Wen signs (sgn ydot_i, sgn z_i) are frozen over each step and the
                       steps are landed on their changes, as the Rust code does by default since
                       commit 2bb8e3c (assembly.rs `first_switch` / `update_regimes`,
                       integrate.rs `locate_switch`). Same scipy DOP853 stepper, driven step by
                       step (solve_ivp cannot cut a step and change the right-hand side).

Differences that are deliberate (and documented in README.md):
  * the integrator is scipy's DOP853 (8th order), not the Rust DOPRI5 (5th order);
  * the Rust error norm is an RMS over the controlled (dynamic) states only; scipy's norm is an
    RMS over all states.  The running integral ∫|udot(l/4)| is given an infinite absolute
    tolerance (it never limits the step) and the tolerances of the controlled states are scaled
    by sqrt(m/n) so that scipy's RMS over n components equals the Rust RMS over the m
    controlled ones (disable with --no-norm-compensation);
  * amplitudes are taken from the dense-output samples (every sample_interval_s) and refined
    by a parabola through the three samples around each local extremum (the Rust code also
    looks at every accepted step end, which are denser than the samples).  The raw sample
    maxima are reported too.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

import numpy as np
import scipy
from scipy.integrate import DOP853, solve_ivp

PI = math.pi


# ----------------------------------------------------------------------------------------
# Model construction
# ----------------------------------------------------------------------------------------

def gauss_legendre_01(n: int):
    """n-point Gauss-Legendre nodes and weights mapped to [0, 1] (quadrature.rs)."""
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (x + 1.0), 0.5 * w


class Bridge:
    """The nondimensional bridge of bridge.rs / galerkin.rs."""

    def __init__(self, cfg: dict, modes: int | None):
        d, c = cfg["deck"], cfg["cables"]
        env, aero = cfg["environment"], cfg["aerodynamics"]
        an = dict(modes_per_field=8, quadrature_points=32, cable_profile="parabola",
                  cable_length="given")
        an.update(cfg.get("analysis", {}))
        if an["cable_profile"] != "parabola":
            raise SystemExit("peer_sim.py implements the parabola cable profile only")
        if an["cable_length"] != "given":
            raise SystemExit("peer_sim.py implements cable_length = 'given' only")
        if "polynomial" not in aero["coefficients"]:
            raise SystemExit("peer_sim.py implements polynomial aerodynamic coefficients only")
        n = int(modes if modes is not None else an["modes_per_field"])
        self.n = n
        self.quadrature_points = int(an["quadrature_points"])

        l = d["span_m"]
        kd = d["bending_stiffness_n_m2"]
        md = d["mass_per_length_kg_m"]
        self.l = l
        self.md = md
        self.omega = math.sqrt(kd / (md * l ** 4))               # units.rs
        m0 = c["mass_per_length_kg_m"] + md / 2.0
        curvature = m0 * env["gravity_m_s2"] * l / c["horizontal_tension_n"]
        self.curvature = curvature
        lambda_c = c["length_m"] / l
        mc = c["mass_per_length_kg_m"]
        Bc = d["cable_spacing_m"]
        self.m_bar = (md + 2.0 * mc) / md
        self.j_bar = (d["mass_moment_of_inertia_kg_m2_m"] + mc * Bc ** 2 / 2.0) / (md * l * l)
        alpha_c = c["youngs_modulus_pa"] * c["area_m2"] * l * l / kd
        eta_c = c["horizontal_tension_n"] * l * l / kd
        gamma = d["torsional_stiffness_n_m2"] / kd
        b_c = Bc / l
        zeta = d["structural_damping_ratio"]
        self.b_c = b_c
        self.half_cable_spacing = b_c / 2.0

        k = np.arange(1, n + 1, dtype=float)
        kpi = k * PI
        a = np.where(k % 2 == 1, 2.0 * curvature / kpi, 0.0)     # cable.rs, parabola
        self.cable = a
        self.mass_v = self.m_bar / 2.0
        self.mass_t = self.j_bar / 2.0
        diag_v = 0.5 * (kpi ** 4 + 2.0 * eta_c * kpi ** 2)
        diag_t = 0.5 * (gamma + eta_c * b_c * b_c / 2.0) * kpi ** 2
        fac_v = 2.0 * alpha_c / lambda_c
        fac_t = b_c * b_c / 2.0 * alpha_c / lambda_c
        self.K_v = np.diag(diag_v) + fac_v * np.outer(a, a)
        self.K_t = np.diag(diag_t) + fac_t * np.outer(a, a)
        w2 = math.sqrt(max(np.linalg.eigvalsh(self.K_v / self.mass_v)[0], 0.0))
        w3 = math.sqrt(max(np.linalg.eigvalsh(self.K_t / self.mass_t)[0], 0.0))
        self.w_vertical, self.w_torsional = w2, w3
        self.damp_v = self.m_bar * zeta * w2                    # c2/2
        self.damp_t = self.j_bar * zeta * w3                    # c3/2

        poly = aero["coefficients"]["polynomial"]
        self.b = d["width_m"] / l
        self.rho_bar = env["air_density_kg_m3"] * l * l / md
        self.pitch_arm = aero.get("pitch_rate_lever_arm", 0.25) * self.b
        self.drag = np.array(poly["drag"], float)
        self.lift = np.array(poly["lift"], float)
        self.moment = np.array(poly["moment"], float)

    # units.rs
    def time(self, s):
        return s * self.omega

    def speed(self, v):
        return v / (self.l * self.omega)

    def omega_hat(self, hz):
        return 2.0 * PI * hz / self.omega

    def length(self, m):
        return m / self.l

    def mass_ratio(self, kg):
        return kg / (self.md * self.l)


class Devices:
    """Absorber array expanded from a design document (design.rs), as per-device arrays."""

    def __init__(self, design: dict | None, br: Bridge):
        x, side, mu = [], [], []
        c_, kb_, k3_, klin_ = [], [], [], []
        hyst = []                       # device index of each hysteretic state z
        kh_, zmax_, r_, nexp_ = [], [], [], []
        self.cluster_names = []
        self.cluster_ranges = []
        clusters = design["clusters"] if design else []
        span = br.l
        for ci, cl in enumerate(clusters):
            pairs = int(cl["pairs"])
            half = (pairs - 1) / 2.0 * cl["spacing_m"]
            if not (0.0 < cl["centre_m"] - half and cl["centre_m"] + half < span):
                raise SystemExit(f"cluster {ci}: devices outside the span")
            n_dev = 2 * pairs
            m = br.mass_ratio(cl["mass_kg"]) / n_dev
            law = cl["law"]
            wt = br.omega_hat(law["tuning_frequency_hz"])
            zt = law["damping_ratio"]
            start = len(x)
            for p in range(pairs):
                x_m = cl["centre_m"] + (p - (pairs - 1) / 2.0) * cl["spacing_m"]
                for s in (1.0, -1.0):
                    x.append(br.length(x_m))
                    side.append(s * br.half_cable_spacing)
                    mu.append(m)
                    i = len(x) - 1
                    if law["type"] == "viscoelastic":
                        k = m * wt * wt
                        c_.append(2.0 * m * zt * wt)
                        kb_.append(k)
                        k3_.append(0.0)
                        klin_.append(k)
                    elif law["type"] == "hysteretic":
                        ka = m * wt * wt
                        kb = law["post_yield_stiffness_ratio"] * ka
                        yy = br.length(law["yield_displacement_m"])
                        c_.append(2.0 * m * zt * wt)
                        kb_.append(kb)
                        k3_.append(law["hardening_ratio"] * ka / (yy * yy))
                        klin_.append(ka)
                        hyst.append(i)
                        kh_.append(ka - kb)
                        zmax_.append((ka - kb) * yy)
                        r_.append(law["loop_shape"])
                        nexp_.append(law["exponent"])
                    else:
                        raise SystemExit(f"unknown law type {law['type']!r}")
            self.cluster_names.append(cl.get("name") or f"cluster {ci + 1}")
            self.cluster_ranges.append((start, len(x)))
        self.count = len(x)
        self.x = np.array(x)
        self.side = np.array(side)
        self.mu = np.array(mu)
        self.damping = np.array(c_)
        self.stiffness = np.array(kb_)           # k (VE) or k_b (Bouc-Wen)
        self.cubic = np.array(k3_)
        self.k_lin = np.array(klin_)             # linearized stiffness (VE k, Bouc-Wen k_a)
        self.hyst = np.array(hyst, dtype=int)
        self.kh = np.array(kh_)
        self.zmax = np.array(zmax_)
        self.loop = np.array(r_)
        self.exponent = np.array(nexp_)
        self.has_cubic = bool(np.any(self.cubic != 0.0))


# ----------------------------------------------------------------------------------------
# Right-hand side (assembly.rs), vectorized
# ----------------------------------------------------------------------------------------

class System:
    """dx/dt_hat of state [q (N), p (N), qd (N), pd (N), y (D), yd (D), z (H), ∫|udot(1/4)|]."""

    def __init__(self, br: Bridge, dev: Devices, speed_hat: float):
        n = br.n
        self.n, self.D, self.H = n, dev.count, len(dev.hyst)
        self.dim_dynamic = 4 * n + 2 * self.D + self.H
        self.dim = self.dim_dynamic + 1
        k = np.arange(1, n + 1, dtype=float)
        xq, wq = gauss_legendre_01(br.quadrature_points)
        self.phi_quad = np.sin(np.outer(xq, k) * PI)                   # G x N
        self.phi_quad_tw = np.ascontiguousarray(self.phi_quad.T * wq)  # N x G (weights folded in)
        self.phi_dev = np.sin(np.outer(dev.x, k) * PI)                 # D x N
        self.phi_dev_T = np.ascontiguousarray(self.phi_dev.T)           # N x D
        self.phi_dev_T_side = np.ascontiguousarray(self.phi_dev.T * dev.side)
        self.phi_quarter = np.sin(k * PI * 0.25)
        self.U = speed_hat
        self.P = 0.5 * br.rho_bar * speed_hat ** 2
        self.arm = br.pitch_arm
        deg = max(len(br.lift), len(br.drag), len(br.moment))
        C = np.zeros((deg, 3))
        C[:len(br.lift), 0] = br.lift * br.b * self.P
        C[:len(br.drag), 1] = br.drag * br.b * self.P
        C[:len(br.moment), 2] = br.moment * br.b * br.b * self.P
        self.coef = C                                                  # (deg x 3), P folded in
        self.powers = np.arange(deg, dtype=float)
        self.inv_mv, self.inv_mt = 1.0 / br.mass_v, 1.0 / br.mass_t
        self.Kv_m = br.K_v * self.inv_mv
        self.Kt_m = br.K_t * self.inv_mt
        self.cv_m = br.damp_v * self.inv_mv
        self.ct_m = br.damp_t * self.inv_mt
        self.dev = dev
        self.inv_mu = 1.0 / dev.mu if self.D else np.zeros(0)
        # Bouc-Wen exponent handling (bouc_wen.rs: integer powers when possible)
        e = dev.exponent
        if self.H and np.all(e == e[0]):
            self.exp_mode = "one" if e[0] == 1.0 else "const"
            self.exp_value = float(e[0])
        else:
            self.exp_mode = "array"
            self.exp_value = None
        e_int = (e == np.round(e)) & (e <= 64.0)
        self.exp_odd = e_int & (np.round(e) % 2 == 1)        # zeta^n = sgn(zeta)|zeta|^n
        self.inv_zmax = 1.0 / dev.zmax if self.H else np.zeros(0)
        # frozen regimes (off by default: the signs are evaluated live)
        self.frozen = False
        self.regime_y = np.zeros(self.H)
        self.regime_z = np.zeros(self.H)
        self.one_minus_r = 1.0 - dev.loop if self.H else np.zeros(0)
        self.nfev = 0
        n4 = 4 * n
        self.sl = dict(
            q=slice(0, n), p=slice(n, 2 * n), qd=slice(2 * n, 3 * n), pd=slice(3 * n, n4),
            y=slice(n4, n4 + self.D), yd=slice(n4 + self.D, n4 + 2 * self.D),
            z=slice(n4 + 2 * self.D, n4 + 2 * self.D + self.H),
        )
        self.i_trav = self.dim_dynamic

    def _power(self, r, signed: bool):
        """r^n of bouc_wen.rs; with `signed`, integer n gives the signed power zeta^n."""
        e = self.exp_value if self.exp_mode == "const" else self.dev.exponent
        p = np.abs(r) ** e if signed else r ** e
        if signed:
            p = np.where(self.exp_odd, np.sign(r) * p, p)
        return p

    def rhs(self, t, x):
        self.nfev += 1
        n = self.n
        q = x[0:n]
        pqd = x[n:4 * n].reshape(3, n)            # rows: p, qd, pd
        qd = pqd[1]
        pd = pqd[2]
        dx = np.empty(self.dim)
        # 1. aerodynamic loads at the Gauss-Legendre points, projected on sin(k pi x)
        if self.U > 0.0:
            th, ud, thd = (self.phi_quad @ pqd.T).T          # theta, udot, thetadot at x_g
            ratio = -(ud + self.arm * thd) / self.U
            alpha_e = th + np.arctan(ratio)
            inv = 1.0 / np.sqrt(1.0 + ratio * ratio)
            L, Dr, M = (np.power.outer(alpha_e, self.powers) @ self.coef).T
            f2 = (L + Dr * ratio) * inv
            gen_v = self.phi_quad_tw @ f2
            gen_t = self.phi_quad_tw @ M
        else:
            gen_v = np.zeros(n)
            gen_t = np.zeros(n)
        # 2. device forces on the deck
        if self.D:
            sl = self.sl
            dev = self.dev
            y = x[sl["y"]]
            yd = x[sl["yd"]]
            f = dev.damping * yd + dev.stiffness * y
            if dev.has_cubic:
                f += dev.cubic * (y * y * y)
            if self.H:
                z = x[sl["z"]]
                ydh = yd[dev.hyst]
                f[dev.hyst] += z
                if self.frozen:
                    # signs (sgn ydot, sgn z) frozen over the step (assembly.rs
                    # `evaluate_in_regime`): sgn(ydot z)|z|^n -> s_y s_z (s_z z)^n, smooth
                    sz = self.regime_z
                    zeta = sz * z * self.inv_zmax
                    sgn = self.regime_y * sz
                    if self.exp_mode == "one":
                        rz = zeta
                    else:
                        rz = self._power(zeta, signed=True)
                else:
                    # live signs (bouc_wen.rs `evaluate`)
                    rz = np.abs(z) * self.inv_zmax
                    if self.exp_mode != "one":
                        rz = self._power(rz, signed=False)
                    sgn = np.sign(ydh * z)
                shape = dev.loop * sgn + self.one_minus_r
                dx[sl["z"]] = dev.kh * ydh * (1.0 - shape * rz)
            gen_v = gen_v + self.phi_dev_T @ f
            gen_t = gen_t + self.phi_dev_T_side @ f
        # 3. deck accelerations (diagonal generalized masses)
        qdd = gen_v * self.inv_mv - self.Kv_m @ q - self.cv_m * qd
        pdd = gen_t * self.inv_mt - self.Kt_m @ pqd[0] - self.ct_m * pd
        dx[0:2 * n] = x[2 * n:4 * n]
        dx[2 * n:3 * n] = qdd
        dx[3 * n:4 * n] = pdd
        # 4. device accelerations
        if self.D:
            dx[sl["y"]] = yd
            dx[sl["yd"]] = (-f * self.inv_mu - qdd @ self.phi_dev_T
                            - dev.side * (pdd @ self.phi_dev_T))
        # running integral ∫|udot(1/4)| dt_hat
        dx[self.i_trav] = abs(self.phi_quarter @ qd)
        return dx


# ----------------------------------------------------------------------------------------
# Simulation (simulate.rs)
# ----------------------------------------------------------------------------------------

def tolerances(br: Bridge, dev: Devices, sysm: System, atol: float) -> np.ndarray:
    """simulate.rs `tolerances()`: atol times each dynamic state's scale."""
    n = br.n
    metre = br.length(1.0)
    w_ref = br.w_torsional
    v = np.empty(sysm.dim_dynamic)
    v[0:n] = atol * metre
    v[n:2 * n] = atol
    v[2 * n:3 * n] = atol * metre * w_ref
    v[3 * n:4 * n] = atol * w_ref
    if dev.count:
        w_t = np.maximum(np.sqrt(dev.k_lin / dev.mu), w_ref)
        v[sysm.sl["y"]] = atol * metre
        v[sysm.sl["yd"]] = atol * metre * w_t
        if sysm.H:
            v[sysm.sl["z"]] = atol * np.maximum(dev.k_lin[dev.hyst], sys.float_info.min) * metre
    return v


def refined_peak(s: np.ndarray) -> float:
    """max |s| of a sampled signal, each local extremum refined by a 3-point parabola."""
    a = np.abs(s)
    if a.size < 3:
        return float(a.max()) if a.size else 0.0
    best = float(a.max())
    i = np.nonzero((a[1:-1] >= a[:-2]) & (a[1:-1] >= a[2:]))[0] + 1
    if i.size:
        sm, s0, sp = s[i - 1], s[i], s[i + 1]
        same = (np.sign(sm) == np.sign(s0)) & (np.sign(sp) == np.sign(s0))
        den = sm - 2.0 * s0 + sp
        ok = same & (den != 0.0)
        vertex = s0[ok] - (sp[ok] - sm[ok]) ** 2 / (8.0 * den[ok])
        if vertex.size:
            best = max(best, float(np.abs(vertex).max()))
    return best


def integrate_solve_ivp(sysm: System, x0, t_end, t_eval, rtol, atol, diverged):
    """The default path: scipy.integrate.solve_ivp(method="DOP853"), signs evaluated live."""
    sol = solve_ivp(sysm.rhs, (0.0, t_end), x0, method="DOP853", t_eval=t_eval,
                    rtol=rtol, atol=atol, events=diverged, max_step=t_end)
    status = {0: "done", 1: "diverged"}.get(sol.status, "failed")
    t_div = float(sol.t_events[0][0]) if sol.status == 1 else None
    x_end = sol.y_events[0][0] if sol.status == 1 else sol.y[:, -1]
    return sol.t, sol.y, x_end, status, t_div, sol.message, (0, None)


def first_sign_change(dense, comp, sign0, t_old, t_new, tol=1e-14):
    """For each component comp[i] of a scipy DOP853 dense output, whose sign is sign0[i] at
    t_old and not at t_new: the first time at which its sign differs from sign0[i], to `tol`
    relative in t (as the bisection of assembly.rs `first_switch`), returned on the switched
    side. Illinois (modified regula falsi) on the polynomial of Dop853DenseOutput, in scalar
    Python: usually only one or two components switch in a step."""
    h, t0 = dense.h, dense.t_old
    eps = tol * max(abs(t_new), 1e-300)
    F = dense.F[::-1, :]

    def make(i, s):
        coef = F[:, i].tolist()
        y0 = float(dense.y_old[i])

        def f(t):
            x = (t - t0) / h
            y = 0.0
            for m, c in enumerate(coef):
                y = (y + c) * (x if m % 2 == 0 else 1.0 - x)
            return s * (y + y0)
        return f

    funcs = [make(i, s) for i, s in zip(comp.tolist(), sign0.tolist())]
    ends = [(f(t_old), f(t_new)) for f in funcs]
    # visit the components in the order of a linear estimate of their roots; once one root is
    # known, a component still on its frozen side there switches later and is skipped
    guess = [t_old + a / (a - b) * (t_new - t_old) if a > b else t_new for a, b in ends]
    out = np.full(len(comp), np.inf)
    best = t_new
    for j in sorted(range(len(comp)), key=guess.__getitem__):
        f = funcs[j]
        lo, hi = t_old, t_new
        flo, fhi = max(ends[j][0], 5e-324), min(ends[j][1], 0.0)
        if best < t_new:
            fb = f(best)
            if fb > 0.0:
                continue
            hi, fhi = best, fb
        side = 0
        for _ in range(200):
            if hi - lo <= eps:
                break
            c = lo - flo * (hi - lo) / (fhi - flo)
            if not (lo < c < hi):
                c = 0.5 * (lo + hi)
            fc = f(c)
            if fc > 0.0:
                lo, flo = c, fc
                if side == 1:
                    fhi *= 0.5
                side = 1
            else:
                hi, fhi = c, fc
                if side == -1:
                    flo *= 0.5
                side = -1
        out[j] = hi
        best = min(best, hi)
    return out


def integrate_switching(sysm: System, x0, t_end, t_eval, rtol, atol, diverged):
    """Optional path (--switching-events): the Bouc-Wen signs are frozen over each step and
    the steps are landed on their changes, as the Rust integrator does by default since
    commit 2bb8e3c (integrate.rs / assembly.rs `first_switch`, `update_regimes`).

    Same scipy DOP853 stepper as solve_ivp uses, driven step by step: after an accepted step,
    if a frozen sign of ydot_i or z_i no longer matches the state, the earliest sign change is
    located on the step's dense output (`first_sign_change`), the step is accepted only up to it (state
    from the dense output), the sign is flipped and the stepper restarted there with the step
    size it had proposed.
    """
    H = sysm.H
    sl_yd, sl_z = sysm.sl["yd"], sysm.sl["z"]
    hyst = sysm.dev.hyst
    idx = np.concatenate([np.arange(sl_yd.start, sl_yd.stop)[hyst],
                          np.arange(sl_z.start, sl_z.stop)])          # 2H switching components
    frozen = np.zeros(2 * H)                                         # [sgn ydot (H), sgn z (H)]
    sysm.frozen = True

    def set_regime():
        sysm.regime_y = frozen[:H].copy()
        sysm.regime_z = frozen[H:].copy()

    def fill_unknown(x):
        v = np.sign(x[idx])
        m = (frozen == 0.0) & (v != 0.0)
        if m.any():
            frozen[m] = v[m]
            set_regime()
            return True
        return False

    fill_unknown(x0)
    set_regime()
    solver = DOP853(sysm.rhs, 0.0, x0, t_end, rtol=rtol, atol=atol, max_step=t_end)
    samples_t, samples_x = [0.0], [x0.copy()]
    next_sample = 1
    n_eval = len(t_eval)
    status, t_div, message, landings, accepted = "done", None, "reached t_end", 0, 0
    while True:
        if solver.status != "running":
            if solver.status == "failed":
                status, message = "failed", "DOP853 step failed"
            break
        msg = solver.step()
        if solver.status == "failed":
            status, message = "failed", msg or "DOP853 step failed"
            break
        t_old, t_new = solver.t_old, solver.t
        accepted += 1
        dense = None
        now = np.sign(solver.y[idx])
        bad = np.nonzero((frozen != 0.0) & (now != 0.0) & (now != frozen))[0]
        t_cut, which = None, None
        if bad.size:
            dense = solver.dense_output()
            b = first_sign_change(dense, idx[bad], frozen[bad], t_old, t_new)
            j = int(np.argmin(b))
            if t_old < b[j] < t_new:
                t_cut, which = float(b[j]), int(bad[j])
        t_end_step = t_new if t_cut is None else t_cut
        # samples in (t_old, t_end_step]
        while next_sample < n_eval and t_eval[next_sample] <= t_end_step + 1e-12 * t_end:
            if dense is None:
                dense = solver.dense_output()
            ts = min(t_eval[next_sample], t_end_step)
            samples_t.append(ts)
            samples_x.append(dense(ts))
            next_sample += 1
        if t_cut is not None:
            landings += 1
            x_cut = dense(t_cut)
            frozen[which] = -frozen[which] if frozen[which] != 0.0 else 1.0
            fill_unknown(x_cut)
            set_regime()
            h = solver.h_abs
            if diverged(t_cut, x_cut) < 0:
                status, t_div = "diverged", t_cut
                break
            solver = DOP853(sysm.rhs, t_cut, x_cut, t_end, rtol=rtol, atol=atol,
                            max_step=t_end, first_step=min(h, t_end - t_cut))
            continue
        if fill_unknown(solver.y):
            solver.f = sysm.rhs(solver.t, solver.y)    # regime changed: refresh FSAL derivative
        if diverged(t_new, solver.y) < 0:
            status, t_div = "diverged", t_new
            break
        if solver.t >= t_end:
            break
    x_end = solver.y if t_cut is None else x_cut
    sysm.frozen = False
    return (np.array(samples_t), np.array(samples_x).T, x_end, status, t_div, message,
            (landings, accepted))


def simulate(cfg: dict, design: dict | None, speed_m_s: float, modes: int | None,
             duration_s: float | None, rtol: float | None, compensate: bool = True,
             switching_events: bool = False) -> dict:
    started = time.perf_counter()
    simcfg = dict(duration_s=1200.0, sample_interval_s=0.2, relative_tolerance=1e-7,
                  absolute_tolerance=1e-9, divergence_bound_m=150.0, divergence_bound_deg=45.0,
                  max_steps=5_000_000, min_step_s=1e-7, initial_vertical_amplitude_m=0.01,
                  initial_torsional_amplitude_rad=0.001)
    simcfg.update(cfg.get("simulation", {}))
    if duration_s is not None:
        simcfg["duration_s"] = duration_s
    if rtol is not None:
        simcfg["relative_tolerance"] = rtol
    br = Bridge(cfg, modes)
    dev = Devices(design, br)
    sysm = System(br, dev, br.speed(speed_m_s))
    n = br.n
    x0 = np.zeros(sysm.dim)
    k = np.arange(1, n + 1, dtype=float)
    x0[0:n] = br.length(simcfg["initial_vertical_amplitude_m"]) / k
    x0[n:2 * n] = simcfg["initial_torsional_amplitude_rad"] / k

    t_end = br.time(simcfg["duration_s"])
    dt = br.time(simcfg["sample_interval_s"])
    n_samples = int(math.floor(t_end / dt * (1.0 + 1e-12)))
    t_eval = np.minimum(np.arange(n_samples + 1) * dt, t_end)
    if t_eval[-1] < t_end * (1 - 1e-12):
        t_eval = np.append(t_eval, t_end)

    rt = simcfg["relative_tolerance"]
    atol_dyn = tolerances(br, dev, sysm, simcfg["absolute_tolerance"])
    m, ntot = sysm.dim_dynamic, sysm.dim
    c = math.sqrt(m / ntot) if compensate else 1.0
    atol = np.append(atol_dyn * c, 1e300)        # running integral: never limits the step
    rt_eff = rt * c

    # Divergence (simulate.rs): |u| or |theta| anywhere on the deck (65-point grid) > bound.
    bound = br.length(simcfg["divergence_bound_m"])
    bound_rad = math.radians(simcfg["divergence_bound_deg"])
    phi_check = np.sin(np.outer(np.arange(65) / 64.0, k) * PI)
    steps = [-1]  # solve_ivp evaluates events once at t0 and once per accepted step

    def diverged(t, x):
        steps[0] += 1
        g = phi_check @ x[0:2 * n].reshape(2, n).T
        return min(bound - np.abs(g[:, 0]).max(), bound_rad - np.abs(g[:, 1]).max())
    diverged.terminal = True

    t_solve = time.perf_counter()
    path = integrate_switching if (switching_events and sysm.H) else integrate_solve_ivp
    ts, X, x_end, status, t_div, message, (landings, accepted) = path(
        sysm, x0, t_end, t_eval, rt_eff, atol, diverged)
    solve_time = time.perf_counter() - t_solve

    deg = 180.0 / PI
    u_m = br.l * (sysm.phi_quarter @ X[0:n])
    th_deg = deg * (sysm.phi_quarter @ X[n:2 * n])
    ok = status == "done"
    win = ts >= 0.75 * t_end
    mid = ts >= 0.875 * t_end
    u_amp = refined_peak(u_m[win]) if win.any() else None
    th_amp = refined_peak(th_deg[win]) if win.any() else None
    first, second = win & ~mid, mid

    def agree(a, b):
        return abs(a - b) <= 0.01 * max(a, b, 1e-300)
    settled = bool(ok and first.any() and second.any()
                   and agree(refined_peak(u_m[first]), refined_peak(u_m[second]))
                   and agree(refined_peak(th_deg[first]), refined_peak(th_deg[second])))
    traveled = br.l * float(x_end[sysm.i_trav])
    ud_m_s = br.l * br.omega * (sysm.phi_quarter @ X[2 * n:3 * n])
    traveled_samples = float(np.trapezoid(np.abs(ud_m_s), ts / br.omega))
    clusters = []
    for name, (a, b) in zip(dev.cluster_names, dev.cluster_ranges):
        ys = X[4 * n + a:4 * n + b]
        clusters.append(dict(name=name, max_stroke_m_sampled=br.l * float(np.abs(ys).max())))
    wall = time.perf_counter() - started
    out = dict(
        implementation="python-peer (numpy %s, scipy %s DOP853)" % (np.__version__,
                                                                   scipy.__version__),
        integration=("DOP853 stepper, frozen Bouc-Wen signs, steps landed on switches"
                     if path is integrate_switching else "solve_ivp(DOP853), live signs"),
        speed_m_s=speed_m_s,
        duration_s=simcfg["duration_s"],
        modes_per_field=n,
        devices=dev.count,
        hysteretic_states=sysm.H,
        state_dimension=sysm.dim,
        relative_tolerance=rt,
        norm_compensation=c,
        u_amplitude_m=u_amp if ok else None,
        theta_amplitude_deg=th_amp if ok else None,
        u_amplitude_sampled_m=float(np.abs(u_m[win]).max()) if win.any() else None,
        theta_amplitude_sampled_deg=float(np.abs(th_deg[win]).max()) if win.any() else None,
        settled=settled,
        traveled_distance_m=traveled,
        traveled_distance_samples_m=traveled_samples,
        diverged=status == "diverged",
        divergence_time_s=(t_div / br.omega) if t_div is not None else None,
        status=status,
        solver_message=message,
        nfev=int(sysm.nfev),
        accepted_steps=steps[0] if path is integrate_solve_ivp else accepted,
        switch_landings=landings,
        samples=int(ts.size),
        clusters=clusters,
        solve_time_s=solve_time,
        wall_time_s=wall,
    )
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("config", help="bridge configuration JSON")
    ap.add_argument("--design", help="absorber design JSON (default: uncontrolled)")
    ap.add_argument("--speed", type=float, required=True, help="wind speed U_w [m/s]")
    ap.add_argument("--modes", type=int, default=None, help="Galerkin modes per field")
    ap.add_argument("--duration", type=float, default=None, help="simulated time [s]")
    ap.add_argument("--rtol", type=float, default=None, help="relative tolerance")
    ap.add_argument("--sample-interval", type=float, default=None,
                    help="sampling interval of the dense output [s] (overrides "
                         "simulation.sample_interval_s; amplitudes are taken from the samples)")
    ap.add_argument("--no-norm-compensation", action="store_true",
                    help="use scipy's RMS over all states without the sqrt(m/n) rescaling")
    ap.add_argument("--switching-events", action="store_true",
                    help="freeze the Bouc-Wen signs over each step and land steps on their "
                         "changes (mirrors the Rust default since commit 2bb8e3c); the "
                         "default evaluates the signs live inside solve_ivp")
    a = ap.parse_args(argv)
    with open(a.config) as fh:
        cfg = json.load(fh)
    if a.sample_interval is not None:
        cfg.setdefault("simulation", {})["sample_interval_s"] = a.sample_interval
    design = None
    if a.design:
        with open(a.design) as fh:
            design = json.load(fh)
    out = simulate(cfg, design, a.speed, a.modes, a.duration, a.rtol,
                   compensate=not a.no_norm_compensation,
                   switching_events=a.switching_events)
    if design:
        out["configuration"] = design.get("name", a.design)
    else:
        out["configuration"] = "uncontrolled"
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()

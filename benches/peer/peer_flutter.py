#!/usr/bin/env python3
"""Independent numpy peer of the linear flutter analysis (`aeroelastic flutter`, docs/MODEL.md §6).

Written from MODEL.md, not from the Rust source. It reuses only the model construction of
peer_sim.py (Bridge: scales, generalized masses, stiffness and structural damping; Devices:
the expanded absorber array; System: the nonlinear right-hand side, for the finite-difference
cross-check) and builds its own linear matrices:

    python3 benches/peer/peer_flutter.py configs/runyang.json --modes 8
    python3 benches/peer/peer_flutter.py configs/runyang.json --modes 6 --design configs/designs/ve-paper.json
    python3 benches/peer/peer_flutter.py configs/runyang.json --modes 6 --growth 57 65
    python3 benches/peer/peer_flutter.py configs/runyang.json --modes 8 --natural
    python3 benches/peer/peer_flutter.py configs/runyang.json --modes 8 --crosscheck 30 53.2 65
    python3 benches/peer/peer_flutter.py configs/runyang.json --modes 8 --static-equilibrium

It prints one JSON document on stdout.

Linear model (nondimensional, time t_hat = omega t, MODEL.md §2-§4, §6, §7)
----------------------------------------------------------------------------
Displacement dofs x = [q (N), p (N), y (D)] (deck sine amplitudes of u and theta, device
relative displacements). With the aerodynamic loads linearized about the undeformed state
(MODEL.md §6, P = rho_bar U^2/2, a = lever arm = b/4):

    dF2/dtheta = P b CL'(0)        dF2/dudot = -P b (CL'(0)+CD(0))/U    dF2/dthetadot = a dF2/dudot
    dM/dtheta  = P b^2 CM'(0)      dM/dudot  = -P b^2 CM'(0)/U          dM/dthetadot  = a dM/dudot

Projected on sin(j pi x): int_0^1 sin(j pi x) sin(k pi x) dx = delta_jk / 2 (exact; the option
--projection quadrature uses the config's Gauss-Legendre rule instead, as the nonlinear RHS does).
Device i (x_i, side s_i, mass ratio mu_i) with the linear law f_i = c_i ydot_i + k_i y_i
(viscoelastic: k, c; Bouc-Wen linearized at rest: a spring of its initial stiffness k_a plus its
damper c, the cubic term vanishing at rest):

    (m_bar/2) qdd + (c2/2) qd + K_v q - A_v(p, qd, pd) - sum_i phi(x_i) f_i = 0
    (J_bar/2) pdd + (c3/2) pd + K_t p - A_t(p, qd, pd) - sum_i s_i phi(x_i) f_i = 0
    mu_i (ydd_i + phi(x_i).qdd + s_i phi(x_i).pdd) + f_i = 0

i.e. M xdd + C xd + K x = 0, and the first-order state matrix A = [[0, I], [-M^-1 K, -M^-1 C]].
Eigenvalues lambda = sigma +- i w_d (numpy.linalg.eigvals), f = w_d omega / (2 pi) Hz, growth
rate sigma omega rad/s, damping ratio -sigma/|lambda|.

Flutter conditions
------------------
sigma_(j)(U) = j-th largest real part among the eigenvalues with Im >= 0 (one per conjugate pair).
It is continuous in U; "j modes are unstable" <=> sigma_(j) > 0. The scan (default 0.05 m/s
from 0.05 to 100 m/s) finds every interval where the number of unstable modes changes, and each
change is located by bisection of the sign of the corresponding sigma_(j) (default to 1e-6 m/s).
The first flutter condition is the first crossing of sigma_(1), the second the first crossing of
sigma_(2), etc. At the crossing the eigenvector of the crossing eigenvalue is computed
(numpy.linalg.eig) and its deck part classified: weights w_k = (m_bar/2)|q_k|^2 + (J_bar/2)|p_k|^2;
symmetric if the odd k carry more than half of sum w_k, skew otherwise.

Cross-check (--crosscheck)
--------------------------
The Jacobian of peer_sim.System.rhs (the nonlinear model, quadrature-projected) is taken by central
finite differences about the zero state (the undeformed state; with CL(0), CM(0) != 0 it is not
an equilibrium, but MODEL.md §6 linearizes there; analytically the Jacobian there is exactly the §6
linearization because d(cos alpha_I)/d alpha_I = 0 and d(sin alpha_I)/d alpha_I = 1 at 0). Its
eigenvalues are matched one to one to those of A (scipy.optimize.linear_sum_assignment) and
the max |lambda_fd - lambda| / |lambda| is reported, for A with the exact and with the quadrature
projection. With Bouc-Wen devices, the nonlinear model's z states add one zero eigenvalue each
(z - (k_a - k_b) y is conserved by the linearized law), which are matched to zeros.

--static-equilibrium (informational, the MODEL.md §6 option, not the default)
-----------------------------------------------------------------------------
Solves the static wind equilibrium of the nonlinear model (zero velocities; deck only; scipy
fsolve) and linearizes there by central differences of the nonlinear RHS; reports the first
flutter condition found that way.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

# one BLAS thread: the matrices are small (<= 100 x 100) and threads only contend on a shared
# machine (a 2-core box with another job ran 10x slower with OpenBLAS's default threading)
for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import numpy as np  # noqa: E402
import scipy  # noqa: E402
from scipy.optimize import fsolve, linear_sum_assignment

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from peer_sim import Bridge, Devices, System, gauss_legendre_01  # noqa: E402

PI = math.pi


def poly_value(c, a):
    return float(sum(ck * a ** k for k, ck in enumerate(c)))


def poly_slope(c, a):
    return float(sum(k * ck * a ** (k - 1) for k, ck in enumerate(c) if k > 0))


class LinearFlutter:
    """The linear model of MODEL.md §6 with the devices' states: M xdd + C xd + K x = 0."""

    def __init__(self, br: Bridge, dev: Devices, projection: str = "exact"):
        self.br, self.dev = br, dev
        n, D = br.n, dev.count
        self.n, self.D = n, D
        self.ndof = 2 * n + D
        k = np.arange(1, n + 1, dtype=float)
        self.k = k
        if projection == "exact":
            G = 0.5 * np.eye(n)
        elif projection == "quadrature":
            xq, wq = gauss_legendre_01(br.quadrature_points)
            S = np.sin(np.outer(xq, k) * PI)
            G = (S.T * wq) @ S
        else:
            raise SystemExit(f"unknown projection {projection!r}")
        self.G = G
        iq, ip, iy = slice(0, n), slice(n, 2 * n), slice(2 * n, 2 * n + D)
        self.iq, self.ip, self.iy = iq, ip, iy
        M = np.zeros((self.ndof, self.ndof))
        K = np.zeros_like(M)
        C = np.zeros_like(M)
        M[iq, iq] = br.mass_v * np.eye(n)
        M[ip, ip] = br.mass_t * np.eye(n)
        K[iq, iq] = br.K_v
        K[ip, ip] = br.K_t
        C[iq, iq] = br.damp_v * np.eye(n)
        C[ip, ip] = br.damp_t * np.eye(n)
        if D:
            phi = np.sin(np.outer(dev.x, k) * PI)              # D x N
            kd = dev.k_lin                                     # VE k, Bouc-Wen k_a
            cd = dev.damping
            mu = dev.mu
            s = dev.side
            M[iy, iq] = mu[:, None] * phi
            M[iy, ip] = (mu * s)[:, None] * phi
            M[iy, iy] = np.diag(mu)
            K[iy, iy] = np.diag(kd)
            C[iy, iy] = np.diag(cd)
            K[iq, iy] = -phi.T * kd
            C[iq, iy] = -phi.T * cd
            K[ip, iy] = -(phi.T * s) * kd
            C[ip, iy] = -(phi.T * s) * cd
        self.M0, self.K0, self.C0 = M, K, C
        self.Minv = np.linalg.inv(M)
        self.cl1 = poly_slope(br.lift, 0.0)
        self.cd0 = poly_value(br.drag, 0.0)
        self.cm1 = poly_slope(br.moment, 0.0)
        self.arm = br.pitch_arm

    def aero_derivatives(self, U_w: float) -> dict:
        U = self.br.speed(U_w)
        P = 0.5 * self.br.rho_bar * U * U
        b = self.br.b
        f_u = -P * b * (self.cl1 + self.cd0) / U
        m_u = -P * b * b * self.cm1 / U
        return dict(F2_theta=P * b * self.cl1, F2_udot=f_u, F2_thetadot=f_u * self.arm,
                    M_theta=P * b * b * self.cm1, M_udot=m_u, M_thetadot=m_u * self.arm)

    def matrices(self, U_w: float):
        K = self.K0.copy()
        C = self.C0.copy()
        if U_w > 0.0:
            d = self.aero_derivatives(U_w)
            iq, ip, G = self.iq, self.ip, self.G
            K[iq, ip] -= d["F2_theta"] * G
            C[iq, iq] -= d["F2_udot"] * G
            C[iq, ip] -= d["F2_thetadot"] * G
            K[ip, ip] -= d["M_theta"] * G
            C[ip, iq] -= d["M_udot"] * G
            C[ip, ip] -= d["M_thetadot"] * G
        return self.M0, C, K

    def state_matrix(self, U_w: float) -> np.ndarray:
        _, C, K = self.matrices(U_w)
        m = self.ndof
        A = np.zeros((2 * m, 2 * m))
        A[:m, m:] = np.eye(m)
        A[m:, :m] = -self.Minv @ K
        A[m:, m:] = -self.Minv @ C
        return A

    def eigvals(self, U_w: float) -> np.ndarray:
        return np.linalg.eigvals(self.state_matrix(U_w))

    def sigmas(self, U_w: float) -> np.ndarray:
        """Real parts, descending, of the eigenvalues with Im >= 0 (one per conjugate pair)."""
        lam = self.eigvals(U_w)
        lam = lam[lam.imag >= 0.0]
        return np.sort(lam.real)[::-1]

    def ranked(self, U_w: float, j: int):
        """The eigenvalue carrying sigma_(j) (1-based) and its eigenvector."""
        w, V = np.linalg.eig(self.state_matrix(U_w))
        keep = np.nonzero(w.imag >= 0.0)[0]
        order = keep[np.argsort(-w[keep].real, kind="stable")]
        i = order[j - 1]
        return w[i], V[:, i]

    def classify(self, vec: np.ndarray) -> dict:
        n = self.n
        q, p = vec[:n], vec[n:2 * n]
        wv = self.br.mass_v * np.abs(q) ** 2
        wt = self.br.mass_t * np.abs(p) ** 2
        w = wv + wt
        tot = float(w.sum())
        odd = self.k % 2 == 1
        frac_odd = float(w[odd].sum()) / tot
        return dict(symmetry="symmetric" if frac_odd > 0.5 else "skew",
                    symmetric_fraction=frac_odd,
                    vertical_fraction=float(wv.sum()) / tot,
                    dominant_k=int(np.argmax(w)) + 1)

    def describe(self, lam: complex, vec=None) -> dict:
        om = self.br.omega
        out = dict(sigma_hat=float(lam.real), omega_d_hat=float(lam.imag),
                   frequency_hz=float(lam.imag) * om / (2 * PI),
                   growth_rate_rad_s=float(lam.real) * om,
                   damping_ratio=float(-lam.real / abs(lam)) if abs(lam) > 0 else None)
        if vec is not None:
            out.update(self.classify(vec))
        return out


# ----------------------------------------------------------------------------------------
# scan and bisection
# ----------------------------------------------------------------------------------------

def bisect(f, lo, hi, tol):
    """f(lo) <= 0 < f(hi) or f(lo) > 0 >= f(hi): shrink [lo, hi] to width <= tol."""
    flo = f(lo) > 0.0
    n = 0
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if (f(mid) > 0.0) == flo:
            lo = mid
        else:
            hi = mid
        n += 1
    return lo, hi, n


def flutter_scan(lf: LinearFlutter, u_from, u_to, step, tol, max_rank=4) -> dict:
    count = int(round((u_to - u_from) / step))
    speeds = u_from + step * np.arange(count + 1)
    sig = [lf.sigmas(float(u)) for u in speeds]
    nun = np.array([int(np.sum(s > 0.0)) for s in sig])
    events = []
    for i in range(len(speeds) - 1):
        c0, c1 = nun[i], nun[i + 1]
        if c0 == c1:
            continue
        ranks = range(c0 + 1, c1 + 1) if c1 > c0 else range(c1 + 1, c0 + 1)
        for j in ranks:
            if j > max_rank:
                continue
            f = (lambda u, j=j: lf.sigmas(u)[j - 1])
            lo, hi, nb = bisect(f, float(speeds[i]), float(speeds[i + 1]), tol)
            unstable_side = hi if c1 > c0 else lo
            lam, vec = lf.ranked(unstable_side, j)
            ev = dict(kind="destabilizing" if c1 > c0 else "restabilizing", rank=j,
                      speed_m_s=0.5 * (lo + hi), bracket_m_s=[lo, hi], bisections=nb)
            ev.update(lf.describe(lam, vec))
            u0, h = ev["speed_m_s"], 1e-3
            ev["growth_rate_slope_rad_s_per_m_s"] = (f(u0 + h) - f(u0 - h)) / (2 * h) * lf.br.omega
            events.append(ev)
    conditions = []
    for j in range(1, max_rank + 1):
        up = [e for e in events if e["rank"] == j and e["kind"] == "destabilizing"]
        if up:
            conditions.append(up[0])
    conditions.sort(key=lambda e: e["speed_m_s"])
    return dict(scan=dict(from_m_s=u_from, to_m_s=u_to, step_m_s=step, bisection_tol_m_s=tol,
                          points=len(speeds),
                          max_sigma_hat=[float(s[0]) for s in sig],
                          speeds_m_s=[float(u) for u in speeds]),
                events=events, flutter=conditions)


# ----------------------------------------------------------------------------------------
# natural frequencies, growth rates
# ----------------------------------------------------------------------------------------

def natural_frequencies(br: Bridge) -> dict:
    """Undamped, no wind, no devices: lowest symmetric (odd k) and skew (even k) mode per field."""
    k = np.arange(1, br.n + 1)
    out = {}
    for field, Kf, m in (("vertical", br.K_v, br.mass_v), ("torsional", br.K_t, br.mass_t)):
        for name, sel in (("symmetric", k % 2 == 1), ("skew", k % 2 == 0)):
            idx = np.nonzero(sel)[0]
            if idx.size == 0:
                continue
            w2 = np.linalg.eigvalsh(Kf[np.ix_(idx, idx)] / m)
            out[f"{field}_{name}_hz"] = math.sqrt(w2[0]) * br.omega / (2 * PI)
    return out


def growth_rates(lf: LinearFlutter, speeds) -> list:
    out = []
    for u in speeds:
        w = lf.eigvals(float(u))
        w = w[w.imag >= 0.0]
        i = int(np.argmax(w.real))
        d = lf.describe(w[i])
        d["speed_m_s"] = float(u)
        out.append(d)
    return out


# ----------------------------------------------------------------------------------------
# finite-difference cross-check against the nonlinear right-hand side of peer_sim.py
# ----------------------------------------------------------------------------------------

def fd_jacobian(sysm: System, x0: np.ndarray, rel_step: float = 1e-6) -> np.ndarray:
    """Central differences of System.rhs over the dynamic states (running integral dropped)."""
    m = sysm.dim_dynamic
    J = np.zeros((m, m))
    for j in range(m):
        h = rel_step
        xp = x0.copy()
        xm = x0.copy()
        xp[j] += h
        xm[j] -= h
        J[:, j] = (sysm.rhs(0.0, xp)[:m] - sysm.rhs(0.0, xm)[:m]) / (2.0 * h)
    return J


def match_eigs(a: np.ndarray, b: np.ndarray):
    """One-to-one matching of two eigenvalue sets; returns max |a-b|/|b| (b != 0), max |a-b|."""
    cost = np.abs(a[:, None] - b[None, :])
    r, c = linear_sum_assignment(cost)
    d = np.abs(a[r] - b[c])
    nb = np.abs(b[c])
    nz = nb > 0.0
    rel = float(np.max(d[nz] / nb[nz])) if nz.any() else 0.0
    return rel, float(np.max(d)), float(np.max(d[~nz])) if (~nz).any() else 0.0


def crosscheck(br: Bridge, dev: Devices, speeds, rel_step=1e-6) -> list:
    lf_exact = LinearFlutter(br, dev, "exact")
    lf_quad = LinearFlutter(br, dev, "quadrature")
    out = []
    for u in speeds:
        sysm = System(br, dev, br.speed(float(u)))
        x0 = np.zeros(sysm.dim)
        J = fd_jacobian(sysm, x0, rel_step)
        lam_fd = np.linalg.eigvals(J)
        row = dict(speed_m_s=float(u), about="zero (undeformed) state",
                   state_dimension_fd=int(J.shape[0]), fd_relative_step=rel_step)
        for tag, lf in (("exact_projection", lf_exact), ("quadrature_projection", lf_quad)):
            lam = lf.eigvals(float(u))
            ref = np.concatenate([lam, np.zeros(sysm.H)])   # Bouc-Wen z: conserved combination
            rel, ab, ab0 = match_eigs(lam_fd, ref)
            smax_fd = float(np.max(lam_fd.real))
            smax = float(np.max(lam.real))
            row[tag] = dict(max_rel_eig_diff=rel, max_abs_eig_diff=ab,
                            max_abs_diff_of_extra_zero_eigs=ab0,
                            max_sigma_hat_fd=smax_fd, max_sigma_hat_linear=smax,
                            max_sigma_diff_rel_to_abs_lambda=abs(smax_fd - smax)
                            / float(np.max(np.abs(lam))))
        # the analytic state matrix vs the FD Jacobian, entry by entry (exact projection,
        # reordered to the System state order [q, p, qd, pd, y, yd]); devices' z rows skipped
        A = lf_exact.state_matrix(float(u))
        n, D = br.n, dev.count
        m = lf_exact.ndof
        order = np.concatenate([np.arange(0, 2 * n), m + np.arange(0, 2 * n),
                                2 * n + np.arange(D), m + 2 * n + np.arange(D)]).astype(int)
        A_sys = A[np.ix_(order, order)]
        if sysm.H == 0:
            Jd = J
            row["max_abs_entry_diff_over_max_entry"] = float(np.max(np.abs(Jd - A_sys))
                                                             / np.max(np.abs(A_sys)))
        out.append(row)
    return out


# ----------------------------------------------------------------------------------------
# informational: linearization about the static wind equilibrium (the MODEL.md §6 option)
# ----------------------------------------------------------------------------------------

def static_equilibrium(br: Bridge, U_w: float, guess=None):
    sysm = System(br, Devices(None, br), br.speed(U_w))
    n = br.n

    def residual(qp):
        x = np.zeros(sysm.dim)
        x[:2 * n] = qp
        return sysm.rhs(0.0, x)[2 * n:4 * n]

    g = np.zeros(2 * n) if guess is None else guess
    sol, info, ier, msg = fsolve(residual, g, full_output=True, xtol=1e-13)
    if ier != 1:
        raise RuntimeError(f"static equilibrium at {U_w} m/s: {msg}")
    return sysm, sol


def sigma_static(br: Bridge, U_w: float, rel_step=1e-6):
    sysm, qp = static_equilibrium(br, U_w)
    x = np.zeros(sysm.dim)
    x[:2 * br.n] = qp
    J = fd_jacobian(sysm, x, rel_step)
    lam = np.linalg.eigvals(J)
    return lam, qp, sysm


def static_option(br: Bridge, u_from, u_to, step, tol) -> dict:
    def smax(u):
        lam, _, _ = sigma_static(br, u)
        return float(np.max(lam.real))
    speeds = u_from + step * np.arange(int(round((u_to - u_from) / step)) + 1)
    prev = None
    for u in speeds:
        s = smax(float(u))
        if prev is not None and prev[1] <= 0.0 < s:
            lo, hi, nb = bisect(smax, prev[0], float(u), tol)
            lam, qp, sysm = sigma_static(br, hi)
            lam = lam[lam.imag >= 0.0]
            i = int(np.argmax(lam.real))
            n = br.n
            k = np.arange(1, n + 1)
            th_mid = float(np.sin(k * PI * 0.5) @ qp[n:])
            u_mid = float(np.sin(k * PI * 0.5) @ qp[:n]) * br.l
            return dict(speed_m_s=0.5 * (lo + hi), bracket_m_s=[lo, hi],
                        frequency_hz=float(lam[i].imag) * br.omega / (2 * PI),
                        static_theta_midspan_deg=math.degrees(th_mid),
                        static_u_midspan_m=u_mid,
                        scan=dict(from_m_s=u_from, to_m_s=u_to, step_m_s=step, tol_m_s=tol))
        prev = (float(u), s)
    return dict(speed_m_s=None, scan=dict(from_m_s=u_from, to_m_s=u_to, step_m_s=step))


# ----------------------------------------------------------------------------------------

def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("config", help="bridge configuration JSON")
    ap.add_argument("--design", help="absorber design JSON (default: uncontrolled)")
    ap.add_argument("--modes", type=int, default=None, help="Galerkin modes per field")
    ap.add_argument("--from", dest="u_from", type=float, default=0.05, help="scan start [m/s]")
    ap.add_argument("--to", dest="u_to", type=float, default=100.0, help="scan end [m/s]")
    ap.add_argument("--step", type=float, default=0.05, help="scan step [m/s]")
    ap.add_argument("--tol", type=float, default=1e-6, help="bisection width [m/s]")
    ap.add_argument("--projection", choices=("exact", "quadrature"), default="exact",
                    help="projection of the linearized loads on the sine modes")
    ap.add_argument("--growth", type=float, nargs="*", default=[],
                    help="speeds [m/s] at which to report the largest real part")
    ap.add_argument("--natural", action="store_true", help="natural frequencies (no wind)")
    ap.add_argument("--crosscheck", type=float, nargs="*", default=None,
                    help="speeds [m/s] of the finite-difference eigenvalue cross-check")
    ap.add_argument("--static-equilibrium", action="store_true",
                    help="also: first flutter speed linearized about the static wind "
                         "equilibrium (MODEL.md §6 option; informational)")
    ap.add_argument("--no-scan", action="store_true", help="skip the flutter scan")
    ap.add_argument("--with-loci", action="store_true",
                    help="include the scanned max real part in the output")
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    with open(a.config) as fh:
        cfg = json.load(fh)
    design = None
    if a.design:
        with open(a.design) as fh:
            design = json.load(fh)
    br = Bridge(cfg, a.modes)
    dev = Devices(design, br)
    lf = LinearFlutter(br, dev, a.projection)
    out = dict(implementation="python-peer peer_flutter.py (numpy %s, scipy %s)"
               % (np.__version__, scipy.__version__),
               config=a.config, design=a.design, modes_per_field=br.n, devices=dev.count,
               state_dimension=2 * lf.ndof, projection=a.projection,
               omega_rad_s=br.omega,
               aero_slopes=dict(CL1=lf.cl1, CD0=lf.cd0, CM1=lf.cm1, lever_arm=lf.arm / br.b))
    if a.natural:
        out["natural_frequencies"] = natural_frequencies(br)
    if not a.no_scan:
        res = flutter_scan(lf, a.u_from, a.u_to, a.step, a.tol)
        if not a.with_loci:
            res["scan"].pop("max_sigma_hat")
            res["scan"].pop("speeds_m_s")
        out.update(res)
    if a.growth:
        out["growth"] = growth_rates(lf, a.growth)
    if a.crosscheck is not None:
        out["crosscheck"] = crosscheck(br, dev, a.crosscheck or [30.0, 53.2, 65.0])
    if a.static_equilibrium:
        if dev.count:
            raise SystemExit("--static-equilibrium: uncontrolled bridge only")
        first = out.get("flutter", [{}])[0].get("speed_m_s", 53.0) if not a.no_scan else 53.0
        out["static_equilibrium_option"] = static_option(
            br, max(a.u_from, math.floor(first) - 5.0), math.floor(first) + 5.0, a.step, a.tol)
    out["wall_time_s"] = time.perf_counter() - t0
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()

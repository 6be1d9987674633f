#!/usr/bin/env python3
"""Writes benches/peer/reference.json: independent reference values for configs/runyang.json,
computed by the Python peer only (peer_flutter.py for the linear flutter analysis, peer_sim.py
for the nonlinear LCO), never from the Rust output.

    python3 benches/peer/make_reference.py [--out benches/peer/reference.json] [--skip-lco]

Run from the repository root. About 30 s of CPU on one core (the two 1200 s LCO runs take
most of it). Every entry records the single peer command line that reproduces it.
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import platform
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import peer_flutter as pf  # noqa: E402  (sets single-threaded BLAS before numpy is imported)
import peer_sim as ps  # noqa: E402
import numpy as np  # noqa: E402
import scipy  # noqa: E402

CONFIG = "configs/runyang.json"
VE = "configs/designs/ve-paper.json"
H = "configs/designs/h-paper.json"
FL = "python3 benches/peer/peer_flutter.py"
SIM = "python3 benches/peer/peer_sim.py"
SCAN = dict(u_from=0.05, u_to=100.0, step=0.05, tol=1e-6)


def load(path):
    with open(path) as fh:
        return json.load(fh)


def model(n, design=None):
    br = ps.Bridge(load(CONFIG), n)
    return br, ps.Devices(load(design) if design else None, br)


def condition(ev: dict) -> dict:
    keys = ("speed_m_s", "bracket_m_s", "frequency_hz", "symmetry", "symmetric_fraction",
            "vertical_fraction", "dominant_k", "growth_rate_slope_rad_s_per_m_s", "omega_d_hat")
    return {k: ev[k] for k in keys}


def flutter_entry(n, design=None) -> dict:
    br, dev = model(n, design)
    lf = pf.LinearFlutter(br, dev, "exact")
    res = pf.flutter_scan(lf, SCAN["u_from"], SCAN["u_to"], SCAN["step"], SCAN["tol"])
    fl = res["flutter"]
    cmd = f"{FL} {CONFIG} --modes {n}" + (f" --design {design}" if design else "")
    restab = [e for e in res["events"] if e["kind"] == "restabilizing"]
    return dict(command=cmd, first=condition(fl[0]), second=condition(fl[1]),
                all_destabilizing=[condition(e) for e in fl],
                restabilizations_m_s=[e["speed_m_s"] for e in restab],
                state_dimension=2 * lf.ndof)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=os.path.join(HERE, "reference.json"))
    ap.add_argument("--skip-lco", action="store_true", help="(testing) skip the 1200 s runs")
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    ref = dict(
        about=("Independent reference values for configs/runyang.json from the Python peer "
               "(benches/peer/peer_flutter.py, peer_sim.py), written from docs/MODEL.md; "
               "not copied from the Rust code's output. Speeds in m/s, frequencies in Hz, "
               "growth rates sigma*omega in rad/s, LCO amplitudes at l/4 in m and degrees."),
        generated=datetime.date.today().isoformat(),
        generator="python3 benches/peer/make_reference.py",
        software=dict(python=platform.python_version(), numpy=np.__version__,
                      scipy=scipy.__version__, blas_threads=os.environ.get("OPENBLAS_NUM_THREADS")),
        config=CONFIG,
        conventions=dict(
            linearization="MODEL.md §6 about the undeformed state (exact sine projection, "
                          "½δ_jk); devices as linear k (VE) or k_a (Bouc-Wen) plus c",
            flutter_scan=("0.05 m/s scan from 0.05 to 100 m/s of sigma_(j), the j-th largest real "
                          "part among eigenvalues with Im >= 0; each sign change of sigma_(j) "
                          "bisected to a bracket <= 1e-6 m/s; 'first' = first sigma_(1) "
                          "crossing, 'second' = first sigma_(2) crossing"),
            frequency="Im(lambda) omega / (2 pi) of the crossing eigenvalue at the upper end "
                      "of the bisection bracket (within 1e-6 m/s of the crossing)",
            symmetry="odd k (symmetric) vs even k (skew) share of sum_k (m_bar/2)|q_k|^2 + "
                     "(J_bar/2)|p_k|^2 of the crossing eigenvector",
            growth_rate_slope="d(sigma omega)/dU_w at the crossing, central difference ±1e-3 m/s",
        ),
    )

    br8, _ = model(8)
    nat = pf.natural_frequencies(br8)
    nat["command"] = f"{FL} {CONFIG} --modes 8 --natural --no-scan"
    nat["note"] = "undamped, no wind, no devices; lowest odd-k (symmetric) and even-k (skew) mode per field"
    ref["natural_frequencies_hz_N8"] = nat

    ref["flutter_uncontrolled"] = {str(n): flutter_entry(n) for n in (4, 6, 8, 10)}
    ref["flutter_ve_paper"] = {str(n): flutter_entry(n, VE) for n in (6, 8)}
    ref["flutter_ve_paper"]["design"] = VE
    ref["flutter_h_paper_linearized"] = {str(n): flutter_entry(n, H) for n in (6, 8)}
    ref["flutter_h_paper_linearized"]["design"] = H
    ref["flutter_h_paper_linearized"]["note"] = ("extra: Bouc-Wen devices linearized at rest "
                                                 "(spring k_a plus damper c)")

    br6, dev6 = model(6)
    lf6 = pf.LinearFlutter(br6, dev6, "exact")
    ref["growth_rate_uncontrolled_N6"] = dict(
        command=f"{FL} {CONFIG} --modes 6 --growth 57 65 --no-scan",
        values={f"{u:g}": dict(growth_rate_rad_s=g["growth_rate_rad_s"], sigma_hat=g["sigma_hat"],
                              frequency_hz=g["frequency_hz"], damping_ratio=g["damping_ratio"])
                for u, g in zip((57.0, 65.0), pf.growth_rates(lf6, (57.0, 65.0)))},
        note="largest real part among all eigenvalues, times omega (rad/s)")

    # cross-check of the state matrix against the nonlinear RHS
    cc = {}
    for tag, n, design, speeds in (("uncontrolled_N8", 8, None, (30.0, 53.2, 65.0)),
                                   ("ve_paper_N6", 6, VE, (30.0, 57.5, 65.0)),
                                   ("h_paper_N6", 6, H, (30.0, 57.5, 65.0))):
        br, dev = model(n, design)
        rows = pf.crosscheck(br, dev, speeds)
        cc[tag] = dict(
            command=f"{FL} {CONFIG} --modes {n}" + (f" --design {design}" if design else "")
            + " --no-scan --crosscheck " + " ".join(f"{s:g}" for s in speeds),
            max_rel_eig_diff_exact_projection=max(r["exact_projection"]["max_rel_eig_diff"] for r in rows),
            max_rel_eig_diff_quadrature_projection=max(r["quadrature_projection"]["max_rel_eig_diff"] for r in rows),
            rows=rows)
    ref["eigenvalue_crosscheck"] = cc

    st = pf.static_option(br8, 48.0, 58.0, SCAN["step"], SCAN["tol"])
    st["command"] = f"{FL} {CONFIG} --modes 8 --no-scan --static-equilibrium"
    st["note"] = ("informational, NOT the MODEL.md §6 default: linearized (central differences of "
                  "the nonlinear RHS) about the static wind equilibrium instead of the undeformed "
                  "state; first crossing of the largest real part")
    ref["flutter_about_static_equilibrium_N8"] = st

    if not a.skip_lco:
        lco = {}
        for n in (6, 8):
            for dt in (None, 0.005):
                cfg = load(CONFIG)
                cmd = f"{SIM} {CONFIG} --speed 65 --modes {n} --duration 1200 --rtol 1e-7"
                if dt is not None:
                    cfg["simulation"]["sample_interval_s"] = dt
                    cmd += f" --sample-interval {dt:g}"
                r = ps.simulate(cfg, None, 65.0, n, 1200.0, 1e-7)
                lco[str(n) if dt is None else f"{n}_sampled_{dt:g}s"] = dict(
                    command=cmd, sample_interval_s=cfg["simulation"]["sample_interval_s"],
                    u_amplitude_m=r["u_amplitude_m"], theta_amplitude_deg=r["theta_amplitude_deg"],
                    u_amplitude_sampled_m=r["u_amplitude_sampled_m"],
                    theta_amplitude_sampled_deg=r["theta_amplitude_sampled_deg"],
                    settled=r["settled"], traveled_distance_m=r["traveled_distance_m"],
                    nfev=r["nfev"], status=r["status"], solve_time_s=r["solve_time_s"])
        ref["lco_uncontrolled_65_m_s"] = dict(
            note=("keys '6', '8': peer_sim.py defaults (solve_ivp DOP853, rtol 1e-7, atol 1e-9 "
                  "scaled, samples every 0.2 s, amplitude = max |.| over the last 25 % refined by "
                  "a 3-point parabola at each sampled extremum; initial state of MODEL.md §8). "
                  "Keys '*_sampled_0.005s': the same integration (same steps, same nfev) sampled "
                  "every 0.005 s (same steps; a few more RHS calls for the dense output), so the peak extraction is converged: the theta amplitude from "
                  "0.2 s samples is off by about 2e-4 relative, u by < 3e-6. Pin tight "
                  "tolerances against the 0.005 s values (integration: rtol 1e-9 changes them by "
                  "< 1e-7 relative at N = 8)."),
            values=lco)
    ref["wall_time_s"] = time.perf_counter() - t0
    with open(a.out, "w") as fh:
        json.dump(ref, fh, indent=2, ensure_ascii=False)
        fh.write("\n")
    print(f"wrote {a.out} in {ref['wall_time_s']:.1f} s", file=sys.stderr)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Runs the Rust `bridge simulate` and the Python peer (peer_sim.py) on the same case(s) and
prints a side-by-side table: LCO amplitudes at l/4, traveled distance, relative differences,
RHS evaluations, wall times and the speed ratio.

    python3 benches/peer/compare.py                                  # uncontrolled, 65 m/s, N=6, 1200 s
    python3 benches/peer/compare.py --design configs/designs/h-paper.json
    python3 benches/peer/compare.py --with-uncontrolled --design configs/designs/h-paper.json \
        --duration 300                                               # both cases, shorter runs

The Rust binary is used as built (target/release/bridge); nothing is compiled here.
Paths are taken relative to the repository root (the script changes into it).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))


def run_json(cmd: list[str]) -> tuple[dict, float]:
    t0 = time.perf_counter()
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    elapsed = time.perf_counter() - t0
    if p.returncode != 0:
        sys.stderr.write(f"command failed ({p.returncode}): {' '.join(cmd)}\n{p.stderr}\n")
        raise SystemExit(1)
    return json.loads(p.stdout), elapsed


def rust_case(a, design: str | None) -> tuple[dict, float]:
    out = a.rust_out + ("" if design is None else "-" + os.path.splitext(os.path.basename(design))[0])
    cmd = [a.bridge, "simulate", a.config, "--speed", str(a.speed), "--modes", str(a.modes),
           "--json", "--out", out]
    if design is not None:
        cmd += ["--design", design, "--no-uncontrolled"]
    if a.duration is not None:
        cmd += ["--duration", str(a.duration)]
    if a.rtol is not None:
        cmd += ["--rtol", str(a.rtol)]
    best = None
    for _ in range(max(1, a.rust_repeat)):
        doc, el = run_json(cmd)
        if best is None or doc["wall_time_s"] < best[0]["wall_time_s"]:
            best = (doc, el)
    return best


def python_case(a, design: str | None) -> tuple[dict, float]:
    cmd = [a.python, os.path.join(HERE, "peer_sim.py"), a.config, "--speed", str(a.speed),
           "--modes", str(a.modes)]
    if design is not None:
        cmd += ["--design", design]
    if a.duration is not None:
        cmd += ["--duration", str(a.duration)]
    if a.rtol is not None:
        cmd += ["--rtol", str(a.rtol)]
    return run_json(cmd)


def rel(a, b):
    if a is None or b is None:
        return "n/a"
    if b == 0:
        return "n/a"
    return f"{(a - b) / b * 100:+.3f} %"


def fmt(x, spec):
    return "null" if x is None else format(x, spec)


def table(name: str, r: dict, r_el: float, py: dict, py_el: float) -> str:
    rows = [
        ("quantity", "Rust (DOPRI5)", "Python (DOP853)", "Py - Rust (rel.)"),
        ("u amplitude at l/4 [m]", fmt(r["u_amplitude_m"], ".5f"), fmt(py["u_amplitude_m"], ".5f"),
         rel(py["u_amplitude_m"], r["u_amplitude_m"])),
        ("  (Python, raw sample max)", "", fmt(py["u_amplitude_sampled_m"], ".5f"),
         rel(py["u_amplitude_sampled_m"], r["u_amplitude_m"])),
        ("theta amplitude at l/4 [deg]", fmt(r["theta_amplitude_deg"], ".5f"),
         fmt(py["theta_amplitude_deg"], ".5f"), rel(py["theta_amplitude_deg"], r["theta_amplitude_deg"])),
        ("  (Python, raw sample max)", "", fmt(py["theta_amplitude_sampled_deg"], ".5f"),
         rel(py["theta_amplitude_sampled_deg"], r["theta_amplitude_deg"])),
        ("traveled distance [m]", fmt(r["traveled_distance_m"], ".4f"),
         fmt(py["traveled_distance_m"], ".4f"), rel(py["traveled_distance_m"], r["traveled_distance_m"])),
        ("settled (last 2 windows, 1 %)", str(r["settled"]), str(py["settled"]), ""),
        ("diverged", str(r["diverged"]), str(py["diverged"]), ""),
        ("accepted steps", str(r["steps"]), str(py["accepted_steps"]), ""),
        ("rejected steps", str(r["rejected_steps"]), "n/a", ""),
        ("RHS evaluations", str(r["rhs_evaluations"]), str(py["nfev"]),
         f"x{py['nfev'] / r['rhs_evaluations']:.2f}"),
        ("wall time, simulation [s]", f"{r['wall_time_s']:.3f}", f"{py['wall_time_s']:.3f}",
         f"Python/Rust = {py['wall_time_s'] / r['wall_time_s']:.1f}"),
        ("wall time, whole process [s]", f"{r_el:.3f}", f"{py_el:.3f}",
         f"Python/Rust = {py_el / r_el:.1f}"),
        ("wall time per RHS evaluation [us]", f"{r['wall_time_s'] / r['rhs_evaluations'] * 1e6:.2f}",
         f"{py['wall_time_s'] / py['nfev'] * 1e6:.2f}",
         f"Python/Rust = {(py['wall_time_s'] / py['nfev']) / (r['wall_time_s'] / r['rhs_evaluations']):.0f}"),
    ]
    w = [max(len(row[i]) for row in rows) for i in range(4)]
    lines = [f"== {name}: U = {py['speed_m_s']} m/s, N = {py['modes_per_field']} per field, "
             f"{py['duration_s']} s, rtol = {py['relative_tolerance']} =="]
    for j, row in enumerate(rows):
        lines.append("  ".join(c.ljust(w[i]) if i == 0 else c.rjust(w[i]) for i, c in enumerate(row)))
        if j == 0:
            lines.append("  ".join("-" * x for x in w))
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--config", default="configs/runyang.json")
    ap.add_argument("--design", action="append", default=[],
                    help="design JSON (repeatable); none = the uncontrolled bridge")
    ap.add_argument("--with-uncontrolled", action="store_true",
                    help="also run the uncontrolled case when --design is given")
    ap.add_argument("--speed", type=float, default=65.0)
    ap.add_argument("--modes", type=int, default=6)
    ap.add_argument("--duration", type=float, default=None, help="[s], default from the config")
    ap.add_argument("--rtol", type=float, default=None)
    ap.add_argument("--bridge", default=os.path.join(ROOT, "target", "release", "bridge"))
    ap.add_argument("--python", default=sys.executable)
    ap.add_argument("--rust-out", default="/tmp/peer-rust", help="Rust --out folder prefix")
    ap.add_argument("--rust-repeat", type=int, default=3,
                    help="run Rust this many times and keep the fastest (its runs are short)")
    ap.add_argument("--save", default=None, help="write both JSON summaries to this file")
    a = ap.parse_args()
    cases = ([None] if (not a.design or a.with_uncontrolled) else []) + a.design
    saved = []
    for d in cases:
        name = "uncontrolled" if d is None else d
        r, r_el = rust_case(a, d)
        py, py_el = python_case(a, d)
        print(table(name, r, r_el, py, py_el))
        print()
        saved.append(dict(case=name, rust=r, rust_process_s=r_el, python=py, python_process_s=py_el))
    if a.save:
        for s in saved:
            s["rust"].pop("cases", None)
        with open(a.save, "w") as fh:
            json.dump(saved, fh, indent=2)


if __name__ == "__main__":
    main()

//! The nonlinear first-order system of the controlled aeroelastic bridge (MODEL.md §3–§5, §7):
//! Galerkin deck coordinates, device relative displacements and velocities, the hysteretic
//! forces z of the H-TMDs, and running integrals (traveled distance at l/4, energies).
//!
//! State layout (nondimensional):
//! `[q (N), p (N), q̇ (N), ṗ (N), y (D), ẏ (D), z (D_h), ∫|u̇(¼)|, W_aero, W_struct, W_dev (C)]`.
//!
//! Right-hand side, per evaluation and without allocation:
//! 1. u̇, θ, θ̇ at the Gauss–Legendre points, quasi-steady loads F₂, M there (§5), projected on
//!    sin(jπx̂) with the quadrature weights (§4);
//! 2. each device's restoring force f_i (and ż_i), added to the deck as the point force f_i and
//!    moment s_i f_i at x̂_i (§7: −μ_i Ÿ_i = f_i);
//! 3. deck accelerations with the constant diagonal generalized masses (m̄/2, J̄/2; the mass
//!    matrix is diagonal because the device inertia enters only through f_i), the stiffness
//!    applied in O(N) through its rank-one cable term;
//! 4. device accelerations ÿ_i = −f_i/μ_i − Σ_k φ_k(x̂_i)(q̈_k + s_i p̈_k).

use crate::absorber::{sign, AbsorberArray, Regime, RestoringLaw};
use crate::bridge::Bridge;
use crate::galerkin::{basis, Field, Galerkin};
use crate::quadrature::gauss_legendre;
use std::sync::Arc;

/// Index ranges of the state vector.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    /// Modes per field N.
    pub n: usize,
    /// Devices D.
    pub devices: usize,
    /// Devices with a hysteretic state.
    pub hysteretic: usize,
    /// Clusters (one dissipated-work integral each).
    pub clusters: usize,
}

impl Layout {
    pub fn q(&self) -> usize {
        0
    }
    pub fn p(&self) -> usize {
        self.n
    }
    pub fn q_dot(&self) -> usize {
        2 * self.n
    }
    pub fn p_dot(&self) -> usize {
        3 * self.n
    }
    pub fn y(&self) -> usize {
        4 * self.n
    }
    pub fn y_dot(&self) -> usize {
        4 * self.n + self.devices
    }
    pub fn z(&self) -> usize {
        4 * self.n + 2 * self.devices
    }
    /// First running integral: ∫|u̇(l/4)| dt̂.
    pub fn traveled(&self) -> usize {
        self.z() + self.hysteretic
    }
    /// Aerodynamic work on the deck.
    pub fn work_aero(&self) -> usize {
        self.traveled() + 1
    }
    /// Work dissipated by the structural damping.
    pub fn work_struct(&self) -> usize {
        self.traveled() + 2
    }
    /// Work done on the devices of cluster c (∫ Σ f_i ẏ_i).
    pub fn work_device(&self, c: usize) -> usize {
        self.traveled() + 3 + c
    }
    /// Number of dynamic states (those under error control).
    pub fn dynamic(&self) -> usize {
        self.traveled()
    }
    /// Total state dimension.
    pub fn len(&self) -> usize {
        self.traveled() + 3 + self.clusters
    }
    /// Whether the layout is empty (never: N ≥ 1).
    pub fn is_empty(&self) -> bool {
        false
    }
}

/// One device's precomputed data.
#[derive(Debug, Clone)]
struct DeviceData {
    mu: f64,
    side: f64,
    /// Index of the device's z in the state, if hysteretic.
    z: Option<usize>,
}

/// The nonlinear system at one wind speed.
#[derive(Debug, Clone)]
pub struct AeroelasticSystem {
    pub layout: Layout,
    galerkin: Galerkin,
    aero: crate::aero::QuasiSteady,
    speed: f64,
    pressure: f64,
    /// sin(kπx_g) at the quadrature points, row-major G × N.
    phi_quad: Vec<f64>,
    weights: Vec<f64>,
    /// sin(kπx̂_i) per device, row-major D × N.
    phi_dev: Vec<f64>,
    devices: Vec<DeviceData>,
    laws: Vec<(Arc<dyn RestoringLaw>, std::ops::Range<usize>)>,
    /// sin(kπ/4).
    phi_quarter: Vec<f64>,
    // Scratch (no allocation per evaluation).
    gen_v: Vec<f64>,
    gen_t: Vec<f64>,
    kq: Vec<f64>,
    kp: Vec<f64>,
    force: Vec<f64>,
    evaluations: u64,
    /// Frozen signs per hysteretic device (index j = z index − layout.z()), when
    /// `frozen_regimes`; the device of each j.
    regimes: Vec<Regime>,
    hysteretic_device: Vec<usize>,
    frozen_regimes: bool,
}

impl AeroelasticSystem {
    /// The system of `bridge` with `array` at nondimensional wind speed `speed` (> 0 for
    /// aerodynamic loads; 0 gives the structure alone).
    pub fn new(bridge: &Bridge, array: &AbsorberArray, speed: f64) -> AeroelasticSystem {
        let g = bridge.galerkin.clone();
        let n = g.n;
        let (xq, wq) = gauss_legendre(bridge.quadrature_points);
        let mut phi_quad = Vec::with_capacity(xq.len() * n);
        for &x in &xq {
            phi_quad.extend((1..=n).map(|k| basis(k, x)));
        }
        let mut phi_dev = Vec::with_capacity(array.len() * n);
        for d in &array.devices {
            phi_dev.extend((1..=n).map(|k| basis(k, d.x)));
        }
        let hysteretic = array.hysteretic_devices();
        let layout = Layout {
            n,
            devices: array.len(),
            hysteretic,
            clusters: array.clusters.len(),
        };
        let mut devices: Vec<DeviceData> = array
            .devices
            .iter()
            .map(|d| DeviceData {
                mu: d.mu,
                side: d.side,
                z: None,
            })
            .collect();
        let mut next_z = layout.z();
        for c in &array.clusters {
            if c.law.has_hysteretic_state() {
                for i in c.devices.clone() {
                    devices[i].z = Some(next_z);
                    next_z += 1;
                }
            }
        }
        let mut hysteretic_device = vec![0; hysteretic];
        for (i, d) in devices.iter().enumerate() {
            if let Some(j) = d.z {
                hysteretic_device[j - layout.z()] = i;
            }
        }
        let laws = array
            .clusters
            .iter()
            .map(|c| (c.law.clone(), c.devices.clone()))
            .collect();
        AeroelasticSystem {
            layout,
            aero: bridge.aero.clone(),
            speed,
            pressure: bridge.aero.pressure(speed),
            phi_quad,
            weights: wq,
            phi_dev,
            devices,
            laws,
            phi_quarter: (1..=n).map(|k| basis(k, 0.25)).collect(),
            gen_v: vec![0.0; n],
            gen_t: vec![0.0; n],
            kq: vec![0.0; n],
            kp: vec![0.0; n],
            force: vec![0.0; array.len()],
            evaluations: 0,
            regimes: vec![[0.0, 0.0]; hysteretic],
            hysteretic_device,
            frozen_regimes: false,
            galerkin: g,
        }
    }

    /// Number of right-hand-side evaluations so far.
    pub fn evaluations(&self) -> u64 {
        self.evaluations
    }

    /// Nondimensional wind speed U.
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// u(l/4) and θ(l/4) and their rates from a state.
    pub fn quarter_span(&self, x: &[f64]) -> [f64; 4] {
        let l = self.layout;
        let mut out = [0.0; 4];
        for (k, &phi) in self.phi_quarter.iter().enumerate() {
            out[0] += phi * x[l.q() + k];
            out[1] += phi * x[l.p() + k];
            out[2] += phi * x[l.q_dot() + k];
            out[3] += phi * x[l.p_dot() + k];
        }
        out
    }

    /// The clusters' laws and device ranges.
    pub fn laws(&self) -> &[(Arc<dyn RestoringLaw>, std::ops::Range<usize>)] {
        &self.laws
    }

    /// Index of a device's hysteretic state, if any.
    pub fn z_index(&self, device: usize) -> Option<usize> {
        self.devices[device].z
    }

    /// Evaluates dx/dt̂ = f(x).
    // The loops index several length-N arrays in step; iterator chains would hide the maths.
    #[allow(clippy::needless_range_loop)]
    pub fn rhs(&mut self, x: &[f64], dx: &mut [f64]) {
        self.evaluations += 1;
        let l = self.layout;
        let n = l.n;
        let (q, rest) = x.split_at(n);
        let (p, rest) = rest.split_at(n);
        let (qd, rest) = rest.split_at(n);
        let (pd, _) = rest.split_at(n);
        // 1. Aerodynamic generalized forces by Gauss–Legendre quadrature.
        self.gen_v.iter_mut().for_each(|v| *v = 0.0);
        self.gen_t.iter_mut().for_each(|v| *v = 0.0);
        if self.speed > 0.0 {
            for (row, &w) in self.phi_quad.chunks_exact(n).zip(&self.weights) {
                let (mut ud, mut th, mut thd) = (0.0, 0.0, 0.0);
                for k in 0..n {
                    ud += row[k] * qd[k];
                    th += row[k] * p[k];
                    thd += row[k] * pd[k];
                }
                let (f2, m) = self
                    .aero
                    .section_loads(self.pressure, self.speed, ud, th, thd);
                let (wf, wm) = (w * f2, w * m);
                for k in 0..n {
                    self.gen_v[k] += row[k] * wf;
                    self.gen_t[k] += row[k] * wm;
                }
            }
        }
        let mut p_aero = 0.0;
        for k in 0..n {
            p_aero += self.gen_v[k] * qd[k] + self.gen_t[k] * pd[k];
        }
        // 2. Device forces onto the deck.
        let (yi, ydi) = (l.y(), l.y_dot());
        for (c, (law, range)) in self.laws.iter().enumerate() {
            let mut power = 0.0;
            for i in range.clone() {
                let y = x[yi + i];
                let yd = x[ydi + i];
                let dev = &self.devices[i];
                let (f, zdot) = match dev.z {
                    Some(j) if self.frozen_regimes => {
                        law.evaluate_in_regime(y, yd, x[j], self.regimes[j - l.z()])
                    }
                    Some(j) => law.evaluate(y, yd, x[j]),
                    None => law.evaluate(y, yd, 0.0),
                };
                if let Some(j) = dev.z {
                    dx[j] = zdot;
                }
                self.force[i] = f;
                power += f * yd;
                let row = &self.phi_dev[i * n..(i + 1) * n];
                let sf = dev.side * f;
                for k in 0..n {
                    self.gen_v[k] += row[k] * f;
                    self.gen_t[k] += row[k] * sf;
                }
            }
            dx[l.work_device(c)] = power;
        }
        // 3. Deck accelerations.
        let g = &self.galerkin;
        g.apply_stiffness(Field::Vertical, q, &mut self.kq);
        g.apply_stiffness(Field::Torsional, p, &mut self.kp);
        let (inv_mv, inv_mt) = (1.0 / g.mass_vertical, 1.0 / g.mass_torsional);
        let mut p_struct = 0.0;
        for k in 0..n {
            dx[l.q() + k] = qd[k];
            dx[l.p() + k] = pd[k];
            dx[l.q_dot() + k] = (self.gen_v[k] - self.kq[k] - g.damping_vertical * qd[k]) * inv_mv;
            dx[l.p_dot() + k] = (self.gen_t[k] - self.kp[k] - g.damping_torsional * pd[k]) * inv_mt;
            p_struct += g.damping_vertical * qd[k] * qd[k] + g.damping_torsional * pd[k] * pd[k];
        }
        // 4. Device accelerations.
        for (i, dev) in self.devices.iter().enumerate() {
            let row = &self.phi_dev[i * n..(i + 1) * n];
            let mut deck = 0.0;
            for k in 0..n {
                deck += row[k] * (dx[l.q_dot() + k] + dev.side * dx[l.p_dot() + k]);
            }
            dx[yi + i] = x[ydi + i];
            dx[ydi + i] = -self.force[i] / dev.mu - deck;
        }
        // Running integrals.
        let mut ud_quarter = 0.0;
        for k in 0..n {
            ud_quarter += self.phi_quarter[k] * qd[k];
        }
        dx[l.traveled()] = ud_quarter.abs();
        dx[l.work_aero()] = p_aero;
        dx[l.work_struct()] = p_struct;
    }

    /// Freezes the signs of the switching laws over each integration step and lands steps on
    /// their sign changes (see [`crate::integrate::OdeSystem::locate_switch`]); without it the
    /// signs are evaluated live and the error control absorbs the kinks.
    pub fn set_frozen_regimes(&mut self, on: bool) {
        self.frozen_regimes = on && !self.hysteretic_device.is_empty();
    }

    /// Earliest sign change of ẏ_i or z_i of a hysteretic device inside the trial step, against
    /// the frozen regime; the identifier is 2j (ẏ) or 2j + 1 (z).
    pub fn first_switch(&self, step: &crate::integrate::StepView) -> Option<(f64, usize)> {
        if !self.frozen_regimes {
            return None;
        }
        let l = self.layout;
        let mut best: Option<(f64, usize)> = None;
        for (j, &i) in self.hysteretic_device.iter().enumerate() {
            for (c, idx) in [(0, l.y_dot() + i), (1, l.z() + j)] {
                let frozen = self.regimes[j][c];
                let now = sign(step.y_new[idx]);
                if frozen == 0.0 || now == 0.0 || now == frozen {
                    continue;
                }
                // Bisection on the dense output for the root of this component.
                let (mut a, mut b) = (step.t_old, step.t_new);
                for _ in 0..60 {
                    let m = 0.5 * (a + b);
                    if sign(step.interpolate(idx, m)) == frozen {
                        a = m;
                    } else {
                        b = m;
                    }
                    if b - a <= 1e-14 * b.abs().max(1e-300) {
                        break;
                    }
                }
                if best.is_none_or(|(t, _)| b < t) {
                    best = Some((b, 2 * j + c));
                }
            }
        }
        best
    }

    /// The frozen signs (sgn ẏ, sgn z) of each hysteretic device, indexed like its z state
    /// (j = z index − `layout.z()`); 0 means not yet known. Read by the Jacobian of
    /// [`crate::orbits::AeroelasticField`] so that it linearizes the regime the step uses.
    pub fn regimes(&self) -> &[Regime] {
        &self.regimes
    }

    /// Applies a switch (flips the frozen sign it names) and sets every still-unknown sign from
    /// the state. Returns whether any sign changed.
    pub fn update_regimes(&mut self, x: &[f64], switched: Option<usize>) -> bool {
        if !self.frozen_regimes {
            return false;
        }
        let l = self.layout;
        let mut changed = false;
        if let Some(code) = switched {
            let (j, c) = (code / 2, code % 2);
            let r = &mut self.regimes[j][c];
            *r = if *r == 0.0 { 1.0 } else { -*r };
            changed = true;
        }
        for (j, &i) in self.hysteretic_device.iter().enumerate() {
            for (c, idx) in [(0, l.y_dot() + i), (1, l.z() + j)] {
                if self.regimes[j][c] == 0.0 && x[idx] != 0.0 {
                    self.regimes[j][c] = sign(x[idx]);
                    changed = true;
                }
            }
        }
        changed
    }

    /// Mechanical energy of the deck (kinetic + elastic) and the device masses (kinetic) of a
    /// state, nondimensional. The devices' spring energy is not included: it is part of the
    /// work ∫ f ẏ done on them, so that W_aero = W_struct + W_dev + ΔE exactly.
    pub fn mechanical_energy(&mut self, x: &[f64]) -> f64 {
        let l = self.layout;
        let n = l.n;
        let g = &self.galerkin;
        g.apply_stiffness(Field::Vertical, &x[l.q()..l.q() + n], &mut self.kq);
        g.apply_stiffness(Field::Torsional, &x[l.p()..l.p() + n], &mut self.kp);
        let mut e = 0.0;
        for k in 0..n {
            let (qd, pd) = (x[l.q_dot() + k], x[l.p_dot() + k]);
            e += 0.5 * (g.mass_vertical * qd * qd + g.mass_torsional * pd * pd);
            e += 0.5 * (x[l.q() + k] * self.kq[k] + x[l.p() + k] * self.kp[k]);
        }
        for (i, dev) in self.devices.iter().enumerate() {
            let row = &self.phi_dev[i * n..(i + 1) * n];
            let mut abs_vel = x[l.y_dot() + i];
            for k in 0..n {
                abs_vel += row[k] * (x[l.q_dot() + k] + dev.side * x[l.p_dot() + k]);
            }
            e += 0.5 * dev.mu * abs_vel * abs_vel;
        }
        e
    }
}

//! The bridge as a [`VectorField`]: the nonlinear aeroelastic system of MODEL.md §3–§7
//! ([`AeroelasticSystem`]) restricted to its dynamic states
//! `[q, p, q̇, ṗ, y, ẏ, z]` (the running integrals — traveled distance, works — are not part of
//! an orbit), the wind speed U as parameter, and an analytic Jacobian.
//!
//! Jacobian (per evaluation, no allocation): with r = −(u̇ + a b θ̇)/U, α_E = θ + arctan r,
//! cos α_I = 1/√(1+r²), F₂ = P(b C_L cos α_I + b C_D sin α_I), M = P b² C_M (MODEL.md §5),
//!
//! ```text
//! ∂F₂/∂θ = P(bC_L' cos α_I + bC_D' sin α_I)          ∂M/∂θ = P b² C_M'
//! ∂F₂/∂r = ∂F₂/∂θ · cos²α_I + P(−bC_L r + bC_D) cos³α_I      ∂M/∂r = ∂M/∂θ · cos²α_I
//! ∂/∂u̇ = −∂/∂r / U,  ∂/∂θ̇ = −a b ∂/∂r / U,  ∂/∂U = 2(·)/U − r ∂/∂r / U,
//! ```
//!
//! projected on sin(jπx̂)sin(kπx̂) with the quadrature weights (§4); the stiffness and damping
//! blocks are the Galerkin matrices; each device law is differentiated in its frozen regime by
//! central differences (it is a polynomial in y, ẏ, z there), and the device rows follow
//! ÿ_i = −f_i/μ_i − Σ_k φ_k(x̂_i)(q̈_k + s_i p̈_k) (§7). `jacobian_matches_finite_differences`
//! checks the whole matrix against differences of [`AeroelasticSystem::rhs`].

use super::vector_field::{ProductWorkspace, VectorField};
use crate::absorber::{AbsorberArray, RestoringLaw};
use crate::assembly::{AeroelasticSystem, Layout};
use crate::bridge::Bridge;
use crate::galerkin::{basis, Field};
use crate::integrate::StepView;
use crate::quadrature::gauss_legendre;
use nalgebra::{DMatrix, DMatrixView};
use std::sync::Arc;

/// One device's data for the Jacobian.
#[derive(Debug, Clone)]
struct DeviceRow {
    mu: f64,
    side: f64,
    law: Arc<dyn RestoringLaw>,
    /// State index of z and index into the frozen regimes, if hysteretic.
    z: Option<(usize, usize)>,
}

/// The bridge's nonlinear vector field at a wind speed.
pub struct AeroelasticField<'a> {
    bridge: &'a Bridge,
    array: &'a AbsorberArray,
    system: AeroelasticSystem,
    layout: Layout,
    speed: f64,
    switching: bool,
    full_x: Vec<f64>,
    full_dx: Vec<f64>,
    phi_quad: Vec<f64>,
    quad_weights: Vec<f64>,
    phi_dev: Vec<f64>,
    devices: Vec<DeviceRow>,
    stiffness_v: DMatrix<f64>,
    stiffness_t: DMatrix<f64>,
    lift_b: Vec<f64>,
    drag_b: Vec<f64>,
    moment_b2: Vec<f64>,
    scales: Vec<f64>,
    /// Kinematic rows (q ← q̇, p ← ṗ, y ← ẏ).
    kinematic: Vec<(usize, usize)>,
    /// [φ_k(x̂_i) | s_i φ_k(x̂_i)] per device (D × 2N).
    phi_eff: DMatrix<f64>,
    // Scratch (no allocation per evaluation): law partials, deck rows of ∂f/∂x (2N × n,
    // column-major) and of ∂f/∂U, the products P = deck·S and Φ_eff·P.
    partials: Vec<[f64; 6]>,
    deck: Vec<f64>,
    deck_dp: Vec<f64>,
    product: DMatrix<f64>,
    device_product: DMatrix<f64>,
}

/// Quasi-steady section loads and their partials (MODEL.md §5) from the pre-multiplied
/// coefficients (b C_L, b C_D, b² C_M): (F₂, M, ∂F₂/∂θ, ∂F₂/∂r, ∂M/∂θ, ∂M/∂r, r).
#[allow(clippy::too_many_arguments)]
#[inline]
fn section_partials(
    lift_b: &[f64],
    drag_b: &[f64],
    moment_b2: &[f64],
    arm: f64,
    speed: f64,
    pressure: f64,
    u_dot: f64,
    theta: f64,
    theta_dot: f64,
) -> [f64; 7] {
    let r = -(u_dot + arm * theta_dot) / speed;
    let alpha = theta + r.atan();
    let c = 1.0 / (1.0 + r * r).sqrt();
    let s = r * c;
    let (l, dl) = horner2(lift_b, alpha);
    let (d, dd) = horner2(drag_b, alpha);
    let (m, dm) = horner2(moment_b2, alpha);
    let f_th = pressure * (dl * c + dd * s);
    let m_th = pressure * dm;
    let c2 = c * c;
    let f_r = f_th * c2 + pressure * (-l * r + d) * c2 * c;
    let m_r = m_th * c2;
    [
        pressure * (l * c + d * s),
        pressure * m,
        f_th,
        f_r,
        m_th,
        m_r,
        r,
    ]
}

/// Value and derivative of Σ c_k α^k (Horner).
#[inline]
fn horner2(c: &[f64], a: f64) -> (f64, f64) {
    let (mut v, mut d) = (0.0, 0.0);
    for &k in c.iter().rev() {
        d = d * a + v;
        v = v * a + k;
    }
    (v, d)
}

impl<'a> AeroelasticField<'a> {
    /// The field of `bridge` with `array` at nondimensional wind speed `speed` (> 0). Switching
    /// laws run with frozen regimes and event landing, as in the simulator.
    pub fn new(bridge: &'a Bridge, array: &'a AbsorberArray, speed: f64) -> Self {
        let mut system = AeroelasticSystem::new(bridge, array, speed);
        system.set_frozen_regimes(true);
        let layout = system.layout;
        let n = bridge.galerkin.n;
        let (xq, wq) = gauss_legendre(bridge.quadrature_points);
        let mut phi_quad = Vec::with_capacity(xq.len() * n);
        for &x in &xq {
            phi_quad.extend((1..=n).map(|k| basis(k, x)));
        }
        let mut phi_dev = Vec::with_capacity(array.len() * n);
        for d in &array.devices {
            phi_dev.extend((1..=n).map(|k| basis(k, d.x)));
        }
        let mut devices = Vec::with_capacity(array.len());
        for (i, d) in array.devices.iter().enumerate() {
            let law = array.clusters[d.cluster].law.clone();
            let z = system.z_index(i).map(|j| (j, j - layout.z()));
            devices.push(DeviceRow {
                mu: d.mu,
                side: d.side,
                law,
                z,
            });
        }
        let aero = &bridge.aero;
        let scale = |c: &[f64], s: f64| c.iter().map(|v| v * s).collect::<Vec<f64>>();
        let b = aero.b;
        let s = &bridge.scales;
        let metre = s.length(1.0);
        // Rotation scale: 1 m of deck-edge displacement, (1 m)/(B/2).
        let rad = metre / (0.5 * b);
        let w_ref = bridge.galerkin.field_frequencies(Field::Torsional)[0];
        let mut scales = vec![0.0; layout.dynamic()];
        for k in 0..n {
            scales[layout.q() + k] = metre;
            scales[layout.p() + k] = rad;
            scales[layout.q_dot() + k] = metre * w_ref;
            scales[layout.p_dot() + k] = rad * w_ref;
        }
        for c in &array.clusters {
            let (k_lin, _) = c.law.linearized();
            for i in c.devices.clone() {
                let mu = array.devices[i].mu;
                let w_t = (k_lin / mu).sqrt().max(w_ref);
                scales[layout.y() + i] = metre;
                scales[layout.y_dot() + i] = metre * w_t;
                if let Some(j) = system.z_index(i) {
                    scales[j] = k_lin.max(f64::MIN_POSITIVE) * metre;
                }
            }
        }
        let nx = layout.dynamic();
        let mut kinematic: Vec<(usize, usize)> = (0..n)
            .flat_map(|k| {
                [
                    (layout.q() + k, layout.q_dot() + k),
                    (layout.p() + k, layout.p_dot() + k),
                ]
            })
            .collect();
        kinematic.extend((0..array.len()).map(|i| (layout.y() + i, layout.y_dot() + i)));
        let phi_eff = DMatrix::from_fn(array.len(), 2 * n, |i, k| {
            let d = &array.devices[i];
            if k < n {
                basis(k + 1, d.x)
            } else {
                d.side * basis(k - n + 1, d.x)
            }
        });
        AeroelasticField {
            bridge,
            array,
            layout,
            speed,
            switching: array.clusters.iter().any(|c| c.law.switches()),
            full_x: vec![0.0; layout.len()],
            full_dx: vec![0.0; layout.len()],
            phi_quad,
            quad_weights: wq,
            phi_dev,
            devices,
            stiffness_v: bridge.galerkin.stiffness(Field::Vertical),
            stiffness_t: bridge.galerkin.stiffness(Field::Torsional),
            lift_b: scale(&aero.coefficients.lift.coefficients, b),
            drag_b: scale(&aero.coefficients.drag.coefficients, b),
            moment_b2: scale(&aero.coefficients.moment.coefficients, b * b),
            scales,
            kinematic,
            phi_eff,
            partials: vec![[0.0; 6]; array.len()],
            deck: vec![0.0; 2 * n * nx],
            deck_dp: vec![0.0; 2 * n],
            product: DMatrix::zeros(2 * n, nx + 1),
            device_product: DMatrix::zeros(array.len(), nx + 1),
            system,
        }
    }

    /// State layout of the underlying system (the field's state is its first
    /// `layout.dynamic()` components).
    pub fn layout(&self) -> Layout {
        self.layout
    }

    /// The bridge.
    pub fn bridge(&self) -> &'a Bridge {
        self.bridge
    }

    /// The absorber array.
    pub fn array(&self) -> &'a AbsorberArray {
        self.array
    }

    /// u(l/4), θ(l/4), u̇(l/4), θ̇(l/4) (nondimensional) of a state.
    pub fn quarter_span(&self, x: &[f64]) -> [f64; 4] {
        self.system.quarter_span(x)
    }

    /// The full simulator state (running integrals zero) of a field state.
    pub fn full_state(&self, x: &[f64]) -> Vec<f64> {
        let mut v = vec![0.0; self.layout.len()];
        v[..x.len()].copy_from_slice(x);
        v
    }

    fn rebuild(&mut self) {
        self.system = AeroelasticSystem::new(self.bridge, self.array, self.speed);
        self.system.set_frozen_regimes(true);
    }

    /// Partials of a device law in its regime: (∂f/∂y, ∂f/∂ẏ, ∂f/∂z, ∂ż/∂y, ∂ż/∂ẏ, ∂ż/∂z).
    fn law_partials(&self, dev: &DeviceRow, y: f64, yd: f64, z: f64, i: usize) -> [f64; 6] {
        let regime = dev.z.map(|(_, j)| self.system.regimes()[j]);
        let eval = |y: f64, yd: f64, z: f64| match regime {
            Some(r) => dev.law.evaluate_in_regime(y, yd, z, r),
            None => dev.law.evaluate(y, yd, z),
        };
        let l = self.layout;
        let sy = self.scales[l.y() + i];
        let syd = self.scales[l.y_dot() + i];
        let hy = 1e-5 * sy.max(y.abs());
        let hyd = 1e-5 * syd.max(yd.abs());
        let (a, b) = (eval(y + hy, yd, z), eval(y - hy, yd, z));
        let (c, d) = (eval(y, yd + hyd, z), eval(y, yd - hyd, z));
        let mut out = [
            (a.0 - b.0) / (2.0 * hy),
            (c.0 - d.0) / (2.0 * hyd),
            0.0,
            (a.1 - b.1) / (2.0 * hy),
            (c.1 - d.1) / (2.0 * hyd),
            0.0,
        ];
        if let Some((zi, _)) = dev.z {
            let hz = 1e-5 * self.scales[zi].max(z.abs());
            let (e, f) = (eval(y, yd, z + hz), eval(y, yd, z - hz));
            out[2] = (e.0 - f.0) / (2.0 * hz);
            out[5] = (e.1 - f.1) / (2.0 * hz);
        }
        out
    }

    /// The deck-acceleration rows of ∂f/∂x (2N × n, column-major: q̈ rows then p̈ rows) into
    /// `self.deck`, their ∂/∂U into `self.deck_dp`, and the law partials of every device.
    // The loops index several arrays in step; iterator chains would hide the maths.
    #[allow(clippy::needless_range_loop)]
    fn assemble_deck(&mut self, x: &[f64]) {
        let l = self.layout;
        let nm = l.n;
        let rows = 2 * nm;
        // Law partials first (they read the frozen regimes).
        let mut partials = std::mem::take(&mut self.partials);
        for (i, dev) in self.devices.iter().enumerate() {
            let z = dev.z.map(|(zi, _)| x[zi]).unwrap_or(0.0);
            partials[i] = self.law_partials(dev, x[l.y() + i], x[l.y_dot() + i], z, i);
        }
        self.partials = partials;
        let g = &self.bridge.galerkin;
        let deck = &mut self.deck;
        let dp = &mut self.deck_dp;
        deck.iter_mut().for_each(|v| *v = 0.0);
        dp.iter_mut().for_each(|v| *v = 0.0);
        // Aerodynamic blocks (generalized forces, divided by the masses below).
        let u = self.speed;
        if u > 0.0 {
            let pressure = self.bridge.aero.pressure(u);
            let arm = self.bridge.aero.pitch_arm;
            for (row, &w) in self.phi_quad.chunks_exact(nm).zip(&self.quad_weights) {
                let (mut ud, mut th, mut thd) = (0.0, 0.0, 0.0);
                for k in 0..nm {
                    ud += row[k] * x[l.q_dot() + k];
                    th += row[k] * x[l.p() + k];
                    thd += row[k] * x[l.p_dot() + k];
                }
                let [f, m, f_th, f_r, m_th, m_r, r] = section_partials(
                    &self.lift_b,
                    &self.drag_b,
                    &self.moment_b2,
                    arm,
                    u,
                    pressure,
                    ud,
                    th,
                    thd,
                );
                let (f_ud, f_thd) = (-f_r / u, -arm * f_r / u);
                let (m_ud, m_thd) = (-m_r / u, -arm * m_r / u);
                let f_u = 2.0 * f / u - r * f_r / u;
                let m_u = 2.0 * m / u - r * m_r / u;
                for j in 0..nm {
                    let wj = w * row[j];
                    dp[j] += wj * f_u;
                    dp[nm + j] += wj * m_u;
                }
                for k in 0..nm {
                    let wk = w * row[k];
                    let (cp, cqd, cpd) = (
                        (l.p() + k) * rows,
                        (l.q_dot() + k) * rows,
                        (l.p_dot() + k) * rows,
                    );
                    for j in 0..nm {
                        let c = wk * row[j];
                        deck[cp + j] += c * f_th;
                        deck[cqd + j] += c * f_ud;
                        deck[cpd + j] += c * f_thd;
                        deck[cp + nm + j] += c * m_th;
                        deck[cqd + nm + j] += c * m_ud;
                        deck[cpd + nm + j] += c * m_thd;
                    }
                }
            }
        }
        // Structure.
        for k in 0..nm {
            let (cq, cp) = ((l.q() + k) * rows, (l.p() + k) * rows);
            for j in 0..nm {
                deck[cq + j] -= self.stiffness_v[(j, k)];
                deck[cp + nm + j] -= self.stiffness_t[(j, k)];
            }
            deck[(l.q_dot() + k) * rows + k] -= g.damping_vertical;
            deck[(l.p_dot() + k) * rows + nm + k] -= g.damping_torsional;
        }
        // Devices onto the deck: f_i at x̂_i, s_i f_i as a moment.
        for (i, dev) in self.devices.iter().enumerate() {
            let d = &self.partials[i];
            let phi = &self.phi_dev[i * nm..(i + 1) * nm];
            let z = dev.z.map(|(zi, _)| (zi, d[2]));
            for (col, v) in [(l.y() + i, d[0]), (l.y_dot() + i, d[1])]
                .into_iter()
                .chain(z)
            {
                let c = col * rows;
                for j in 0..nm {
                    deck[c + j] += phi[j] * v;
                    deck[c + nm + j] += dev.side * phi[j] * v;
                }
            }
        }
        // Divide by the generalized masses.
        let (inv_mv, inv_mt) = (1.0 / g.mass_vertical, 1.0 / g.mass_torsional);
        for col in deck.chunks_exact_mut(rows) {
            col[..nm].iter_mut().for_each(|v| *v *= inv_mv);
            col[nm..].iter_mut().for_each(|v| *v *= inv_mt);
        }
        dp[..nm].iter_mut().for_each(|v| *v *= inv_mv);
        dp[nm..].iter_mut().for_each(|v| *v *= inv_mt);
    }
}

impl VectorField for AeroelasticField<'_> {
    fn dim(&self) -> usize {
        self.layout.dynamic()
    }

    fn parameter(&self) -> f64 {
        self.speed
    }

    fn set_parameter(&mut self, value: f64) {
        self.speed = value;
        self.rebuild();
    }

    #[inline]
    fn rhs(&mut self, x: &[f64], dx: &mut [f64]) {
        let n = x.len();
        self.full_x[..n].copy_from_slice(x);
        self.system.rhs(&self.full_x, &mut self.full_dx);
        dx.copy_from_slice(&self.full_dx[..n]);
    }

    /// The full Jacobian from the deck rows: kinematic unit rows, the deck rows, the device
    /// rows ÿ_i = −f_i/μ_i − Σ_k φ_k(x̂_i)(q̈_k + s_i p̈_k) and the z rows.
    fn jacobian(&mut self, x: &[f64], jac: &mut DMatrix<f64>, df_dp: &mut [f64]) {
        let l = self.layout;
        let nm = l.n;
        let n = x.len();
        self.assemble_deck(x);
        jac.fill(0.0);
        for &(i, j) in &self.kinematic {
            jac[(i, j)] = 1.0;
        }
        let rows = 2 * nm;
        for c in 0..n {
            for k in 0..nm {
                jac[(l.q_dot() + k, c)] = self.deck[c * rows + k];
                jac[(l.p_dot() + k, c)] = self.deck[c * rows + nm + k];
            }
        }
        for k in 0..nm {
            df_dp[l.q_dot() + k] = self.deck_dp[k];
            df_dp[l.p_dot() + k] = self.deck_dp[nm + k];
        }
        for (i, dev) in self.devices.iter().enumerate() {
            df_dp[l.y() + i] = 0.0;
            let row = l.y_dot() + i;
            for c in 0..=n {
                let col: &[f64] = if c < n {
                    &self.deck[c * rows..(c + 1) * rows]
                } else {
                    &self.deck_dp
                };
                let acc: f64 = col
                    .iter()
                    .enumerate()
                    .map(|(k, v)| self.phi_eff[(i, k)] * v)
                    .sum();
                if c < n {
                    jac[(row, c)] = -acc;
                } else {
                    df_dp[row] = -acc;
                }
            }
            let d = self.partials[i];
            jac[(row, l.y() + i)] -= d[0] / dev.mu;
            jac[(row, l.y_dot() + i)] -= d[1] / dev.mu;
            if let Some((zi, _)) = dev.z {
                jac[(row, zi)] -= d[2] / dev.mu;
                jac[(zi, l.y() + i)] = d[3];
                jac[(zi, l.y_dot() + i)] = d[4];
                jac[(zi, zi)] = d[5];
                df_dp[zi] = 0.0;
            }
        }
        for &(i, _) in &self.kinematic {
            df_dp[i] = 0.0;
        }
    }

    /// The structured product: the 2N deck rows of ∂f/∂x times S (one matrix product P),
    /// the device rows from P by a second product with [φ_k(x̂_i) | s_i φ_k(x̂_i)], the
    /// kinematic and z rows from S directly — 2N(n+1)(n + D) multiplications instead of
    /// (2N + D + D_h) n (n+1).
    fn jacobian_product(
        &mut self,
        x: &[f64],
        s: &[f64],
        out: &mut [f64],
        _w: &mut ProductWorkspace,
    ) {
        let l = self.layout;
        let nm = l.n;
        let n = x.len();
        let rows = 2 * nm;
        self.assemble_deck(x);
        {
            let deck = DMatrixView::from_slice(&self.deck, rows, n);
            let sv = DMatrixView::from_slice(s, n, n + 1);
            self.product.gemm(1.0, &deck, &sv, 0.0);
        }
        for k in 0..rows {
            self.product[(k, n)] += self.deck_dp[k];
        }
        if l.devices > 0 {
            self.device_product
                .gemm(1.0, &self.phi_eff, &self.product, 0.0);
        }
        for c in 0..=n {
            let base = c * n;
            let (sc, oc) = (&s[base..base + n], &mut out[base..base + n]);
            let p = &self.product.as_slice()[c * rows..(c + 1) * rows];
            oc[l.q_dot()..l.q_dot() + nm].copy_from_slice(&p[..nm]);
            oc[l.p_dot()..l.p_dot() + nm].copy_from_slice(&p[nm..]);
            for &(i, j) in &self.kinematic {
                oc[i] = sc[j];
            }
            for (i, dev) in self.devices.iter().enumerate() {
                let d = &self.partials[i];
                let (sy, syd) = (sc[l.y() + i], sc[l.y_dot() + i]);
                let sz = dev.z.map(|(zi, _)| sc[zi]).unwrap_or(0.0);
                oc[l.y_dot() + i] =
                    -self.device_product[(i, c)] - (d[0] * sy + d[1] * syd + d[2] * sz) / dev.mu;
                if let Some((zi, _)) = dev.z {
                    oc[zi] = d[3] * sy + d[4] * syd + d[5] * sz;
                }
            }
        }
    }

    fn kinematic_rows(&self) -> Vec<(usize, usize)> {
        self.kinematic.clone()
    }

    fn scales(&self) -> Vec<f64> {
        self.scales.clone()
    }

    fn parameter_scale(&self) -> f64 {
        self.bridge.scales.speed(1.0)
    }

    /// The static wind equilibrium: the deck under the static loads P b C_L(θ), P b² C_M(θ),
    /// at rest, with the devices unloaded (y = ẏ = z = 0: a device at rest carries no force,
    /// μ_i Ÿ_i = −f_i = 0). Newton on the 2N deck displacements only, so that the neutral
    /// directions of the hysteretic states (a family of equilibria z − (k_a − k_b) y = const)
    /// do not make the system singular.
    fn equilibrium(&mut self, guess: &[f64]) -> Result<Vec<f64>, String> {
        let l = self.layout;
        let n = l.n;
        let nx = l.dynamic();
        let mut x = vec![0.0; nx];
        x[..2 * n].copy_from_slice(&guess[..2 * n]);
        let mut jac = DMatrix::zeros(nx, nx);
        let mut fp = vec![0.0; nx];
        let mut f = vec![0.0; nx];
        for _ in 0..50 {
            self.reset_regimes();
            self.rhs(&x, &mut f);
            self.jacobian(&x, &mut jac, &mut fp);
            let block = DMatrix::from_fn(2 * n, 2 * n, |r, c| jac[(l.q_dot() + r, c)]);
            let rhs = nalgebra::DVector::from_fn(2 * n, |r, _| -f[l.q_dot() + r]);
            let step = block
                .lu()
                .solve(&rhs)
                .ok_or("singular static stiffness (aerostatic divergence?)")?;
            let mut size = 0.0f64;
            for r in 0..2 * n {
                x[r] += step[r];
                size = size.max(step[r].abs() / self.scales[r]);
            }
            if !size.is_finite() {
                return Err("the static equilibrium diverged".into());
            }
            if size < 1e-13 {
                return Ok(x);
            }
        }
        Err("the static equilibrium did not converge in 50 iterations".into())
    }

    fn is_smooth(&self) -> bool {
        !self.switching
    }

    fn reset_regimes(&mut self) {
        if self.switching {
            self.rebuild();
        }
    }

    fn locate_switch(&self, step: &StepView) -> Option<(f64, usize)> {
        self.system.first_switch(step)
    }

    fn after_step(&mut self, x: &[f64], switched: Option<usize>) -> bool {
        self.system.update_regimes(x, switched)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::CoefficientSource;
    use crate::{BridgeConfig, DesignConfig};
    use std::path::Path;

    fn root() -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
    }

    fn bridge(n: usize, static_loads: bool) -> Bridge {
        let mut cfg = BridgeConfig::load(&root().join("configs/runyang.json")).unwrap();
        cfg.analysis.modes_per_field = n;
        if !static_loads {
            if let CoefficientSource::Polynomial { lift, moment, .. } =
                &mut cfg.aerodynamics.coefficients
            {
                lift[0] = 0.0;
                moment[0] = 0.0;
            }
        }
        Bridge::new(&cfg).unwrap()
    }

    fn array(bridge: &Bridge, design: &str) -> AbsorberArray {
        if design.is_empty() {
            AbsorberArray::empty()
        } else {
            DesignConfig::load(&root().join(design))
                .unwrap()
                .build(bridge)
                .unwrap()
        }
    }

    /// A state with every component nonzero: deck displacements of ~1 m and ~3°, device
    /// strokes of ~0.5 m, hysteretic forces at ~half their saturation, signs mixed.
    fn state(field: &AeroelasticField) -> Vec<f64> {
        let sc = field.scales();
        (0..field.dim())
            .map(|i| {
                let sign = if (i * 7 + 3) % 5 < 2 { -1.0 } else { 1.0 };
                sign * sc[i] * (0.3 + 0.1 * ((i * 13) % 7) as f64)
            })
            .collect()
    }

    /// f with the regime frozen from `x` (as during an integration step).
    fn f_frozen(field: &mut AeroelasticField, regime_from: &[f64], x: &[f64]) -> Vec<f64> {
        field.reset_regimes();
        field.after_step(regime_from, None);
        let mut out = vec![0.0; x.len()];
        field.rhs(x, &mut out);
        out
    }

    /// The analytic Jacobian and ∂f/∂U equal central differences of
    /// [`AeroelasticSystem::rhs`] in the frozen regime (relative 1e-6 of each row's scale),
    /// uncontrolled, with VE-TMDs and with H-TMDs (N = 3, 60 m/s, a generic state).
    #[test]
    fn jacobian_matches_finite_differences() {
        let b = bridge(3, true);
        for design in [
            "",
            "configs/designs/ve-paper.json",
            "configs/designs/h-paper.json",
        ] {
            let arr = array(&b, design);
            let speed = b.scales.speed(60.0);
            let mut field = AeroelasticField::new(&b, &arr, speed);
            let x = state(&field);
            let n = field.dim();
            let sc = field.scales();
            field.reset_regimes();
            field.after_step(&x, None);
            let mut jac = DMatrix::zeros(n, n);
            let mut fp = vec![0.0; n];
            field.jacobian(&x, &mut jac, &mut fp);
            let f0 = f_frozen(&mut field, &x, &x);
            for j in 0..n {
                let h = 1e-6 * sc[j];
                let mut xp = x.clone();
                xp[j] += h;
                let a = f_frozen(&mut field, &x, &xp);
                xp[j] -= 2.0 * h;
                let c = f_frozen(&mut field, &x, &xp);
                for i in 0..n {
                    let fd = (a[i] - c[i]) / (2.0 * h);
                    // Row scale: |f_i| per unit scaled change of any state.
                    let row = (0..n)
                        .map(|k| (jac[(i, k)] * sc[k]).abs())
                        .fold(f0[i].abs(), f64::max);
                    assert!(
                        (fd - jac[(i, j)]).abs() * sc[j] <= 1e-6 * row.max(1e-300),
                        "{design}: J[{i},{j}] = {} vs {fd}",
                        jac[(i, j)]
                    );
                }
            }
            let h = 1e-6 * speed;
            let mut plus = AeroelasticField::new(&b, &arr, speed + h);
            let mut minus = AeroelasticField::new(&b, &arr, speed - h);
            let (a, c) = (f_frozen(&mut plus, &x, &x), f_frozen(&mut minus, &x, &x));
            for i in 0..n {
                let fd = (a[i] - c[i]) / (2.0 * h);
                assert!(
                    (fd - fp[i]).abs()
                        <= 1e-6
                            * fd.abs()
                                .max(fp[i].abs())
                                .max(1e-12 * f0[i].abs().max(1e-300)),
                    "{design}: ∂f{i}/∂U = {} vs {fd}",
                    fp[i]
                );
            }
        }
    }

    /// The structured variational product equals the dense one (H-TMDs: every block present).
    #[test]
    fn structured_product_equals_dense() {
        let b = bridge(4, true);
        let arr = array(&b, "configs/designs/h-paper.json");
        let mut field = AeroelasticField::new(&b, &arr, b.scales.speed(62.0));
        let x = state(&field);
        let n = field.dim();
        field.reset_regimes();
        field.after_step(&x, None);
        let s = DMatrix::from_fn(n, n + 1, |i, j| {
            ((i * 31 + j * 17) % 11) as f64 / 11.0 - 0.4
        });
        let mut w = ProductWorkspace::new(&field);
        let (mut a, mut c) = (DMatrix::zeros(n, n + 1), DMatrix::zeros(n, n + 1));
        field.jacobian_product(&x, s.as_slice(), a.as_mut_slice(), &mut w);
        crate::orbits::vector_field::dense_jacobian_product(
            &mut field,
            &x,
            s.as_slice(),
            c.as_mut_slice(),
            &mut w,
        );
        let err = (&a - &c).amax() / c.amax();
        assert!(err < 1e-12, "relative difference {err}");
    }

    /// MODEL.md §6 is the linearization of §5 about the undeformed deck: without static loads
    /// (C_L(0) = C_M(0) = 0) the undeformed deck is the equilibrium, and the eigenvalues of
    /// the analytic Jacobian there are those of the linear flutter matrix A(U) (to 1e-9
    /// relative), plus one exact zero per hysteretic state (the neutral direction
    /// z − (k_a − k_b) y = const of a device at rest).
    #[test]
    fn jacobian_at_rest_has_the_linear_flutter_spectrum() {
        let b = bridge(4, false);
        for design in ["", "configs/designs/h-paper.json"] {
            let arr = array(&b, design);
            let speed = b.scales.speed(55.0);
            let mut field = AeroelasticField::new(&b, &arr, speed);
            let n = field.dim();
            let eq = field.equilibrium(&vec![0.0; n]).unwrap();
            assert!(
                eq.iter().all(|v| v.abs() < 1e-14),
                "the rest state is the equilibrium"
            );
            let mut jac = DMatrix::zeros(n, n);
            let mut fp = vec![0.0; n];
            field.jacobian(&eq, &mut jac, &mut fp);
            let ours = crate::eigen::eigenvalues(jac).unwrap();
            let lin = crate::linear::LinearSystem::new(&b, &arr).matrix(speed);
            let theirs = crate::eigen::eigenvalues(lin).unwrap();
            let scale = theirs.iter().map(|l| l.norm()).fold(0.0, f64::max);
            let zeros = ours.iter().filter(|l| l.norm() < 1e-9 * scale).count();
            assert_eq!(zeros, arr.hysteretic_devices(), "{design}");
            for l in &theirs {
                let d = ours
                    .iter()
                    .map(|m| (m - l).norm())
                    .fold(f64::INFINITY, f64::min);
                assert!(d < 1e-9 * scale, "{design}: eigenvalue {l} missing ({d})");
            }
        }
    }
}

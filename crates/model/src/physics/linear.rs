//! The linearized aeroelastic first-order system (MODEL.md §6) with the states of an absorber
//! array (§7): ż = A(U) z, z = [q, p, y, q̇, ṗ, ẏ] (N + N + D displacements, then velocities).
//!
//! Deck (generalized coordinates, mass m = m̄/2 or J̄/2, damping d = c/2):
//!   m_v q̈_j = −(K_v q)_j − d_v q̇_j + ½(F_θ p_j + F_u̇ q̇_j + F_θ̇ ṗ_j) + Σ_i φ_j(x̂_i) f_i
//!   m_t p̈_j = −(K_t p)_j − d_t ṗ_j + ½(M_θ p_j + M_u̇ q̇_j + M_θ̇ ṗ_j) + Σ_i s_i φ_j(x̂_i) f_i
//! (the uniform aerodynamic derivatives project with ∫ sin jπx̂ sin kπx̂ = δ_jk/2), and for
//! each device f_i = k_i y_i + c_i ẏ_i (the law linearized at rest) and
//!   ÿ_i = −f_i/μ_i − Σ_k φ_k(x̂_i)(q̈_k + s_i p̈_k).

use crate::absorber::AbsorberArray;
use crate::bridge::Bridge;
use crate::galerkin::{basis, Field};
use nalgebra::DMatrix;

/// U-independent parts of the linear system.
#[derive(Debug, Clone)]
pub struct LinearSystem {
    /// Modes per field N.
    pub n: usize,
    /// Number of devices D.
    pub devices: usize,
    /// Generalized masses.
    mass_v: f64,
    mass_t: f64,
    /// Structural part: rows of deck accelerations (2N × 2(2N+D)) without wind.
    structural: DMatrix<f64>,
    /// φ_k(x̂_i) and s_i per device.
    device_basis: DMatrix<f64>,
    device_side: Vec<f64>,
    device_mu: Vec<f64>,
    device_kc: Vec<(f64, f64)>,
    aero: crate::aero::QuasiSteady,
    /// Generalized masses for energy weights: m̄/2 for q, J̄/2 for p, μ for y.
    pub weights: Vec<f64>,
}

impl LinearSystem {
    /// Precomputes the wind-independent blocks.
    pub fn new(bridge: &Bridge, array: &AbsorberArray) -> LinearSystem {
        let g = &bridge.galerkin;
        let n = g.n;
        let nd = array.len();
        let nx = 2 * n + nd;
        let device_basis = DMatrix::from_fn(nd, n, |i, k| basis(k + 1, array.devices[i].x));
        let device_side: Vec<f64> = array.devices.iter().map(|d| d.side).collect();
        let device_mu: Vec<f64> = array.devices.iter().map(|d| d.mu).collect();
        let mut device_kc = vec![(0.0, 0.0); nd];
        for c in &array.clusters {
            let kc = c.law.linearized();
            for i in c.devices.clone() {
                device_kc[i] = kc;
            }
        }
        // Deck acceleration rows (times generalized mass), columns over [x, ẋ].
        let mut s = DMatrix::zeros(2 * n, 2 * nx);
        let kv = g.stiffness(Field::Vertical);
        let kt = g.stiffness(Field::Torsional);
        for j in 0..n {
            for k in 0..n {
                s[(j, k)] = -kv[(j, k)];
                s[(n + j, n + k)] = -kt[(j, k)];
            }
            s[(j, nx + j)] = -g.damping_vertical;
            s[(n + j, nx + n + j)] = -g.damping_torsional;
            for i in 0..nd {
                let (k_i, c_i) = device_kc[i];
                let phi = device_basis[(i, j)];
                let sd = device_side[i];
                s[(j, 2 * n + i)] += phi * k_i;
                s[(j, nx + 2 * n + i)] += phi * c_i;
                s[(n + j, 2 * n + i)] += sd * phi * k_i;
                s[(n + j, nx + 2 * n + i)] += sd * phi * c_i;
            }
        }
        let mut weights = vec![g.mass_vertical; n];
        weights.extend(std::iter::repeat_n(g.mass_torsional, n));
        weights.extend(device_mu.iter().copied());
        LinearSystem {
            n,
            devices: nd,
            mass_v: g.mass_vertical,
            mass_t: g.mass_torsional,
            structural: s,
            device_basis,
            device_side,
            device_mu,
            device_kc,
            aero: bridge.aero.clone(),
            weights,
        }
    }

    /// Number of displacement coordinates 2N + D.
    pub fn coordinates(&self) -> usize {
        2 * self.n + self.devices
    }

    /// The input matrix B of ż = A z + B Q for generalized deck forces Q = [Q_v, Q_θ] (2N,
    /// nondimensional, e.g. the buffeting loads of MODEL.md §9.5): q̈_j gains Q_v,j/m_v, p̈_j
    /// gains Q_θ,j/m_t and each device ÿ_i minus the deck's acceleration at it.
    pub fn force_input(&self) -> DMatrix<f64> {
        let (n, nd) = (self.n, self.devices);
        let nx = 2 * n + nd;
        let mut b = DMatrix::zeros(2 * nx, 2 * n);
        for j in 0..n {
            b[(nx + j, j)] = 1.0 / self.mass_v;
            b[(nx + n + j, n + j)] = 1.0 / self.mass_t;
            for i in 0..nd {
                let phi = self.device_basis[(i, j)];
                b[(nx + 2 * n + i, j)] = -phi / self.mass_v;
                b[(nx + 2 * n + i, n + j)] = -self.device_side[i] * phi / self.mass_t;
            }
        }
        b
    }

    /// The state matrix A(U) at nondimensional wind speed U ≥ 0.
    pub fn matrix(&self, speed: f64) -> DMatrix<f64> {
        let n = self.n;
        let nd = self.devices;
        let nx = 2 * n + nd;
        let d = self.aero.derivatives(speed);
        let mut deck = self.structural.clone();
        for j in 0..n {
            // Vertical row j: ½(F_θ p_j + F_u̇ q̇_j + F_θ̇ ṗ_j).
            deck[(j, n + j)] += 0.5 * d.f_theta;
            deck[(j, nx + j)] += 0.5 * d.f_u_dot;
            deck[(j, nx + n + j)] += 0.5 * d.f_theta_dot;
            deck[(n + j, n + j)] += 0.5 * d.m_theta;
            deck[(n + j, nx + j)] += 0.5 * d.m_u_dot;
            deck[(n + j, nx + n + j)] += 0.5 * d.m_theta_dot;
        }
        for j in 0..n {
            deck.row_mut(j).scale_mut(1.0 / self.mass_v);
            deck.row_mut(n + j).scale_mut(1.0 / self.mass_t);
        }
        let mut a = DMatrix::zeros(2 * nx, 2 * nx);
        for i in 0..nx {
            a[(i, nx + i)] = 1.0;
        }
        a.view_mut((nx, 0), (2 * n, 2 * nx)).copy_from(&deck);
        for i in 0..nd {
            let row = nx + 2 * n + i;
            let (k_i, c_i) = self.device_kc[i];
            let mu = self.device_mu[i];
            a[(row, 2 * n + i)] -= k_i / mu;
            a[(row, nx + 2 * n + i)] -= c_i / mu;
            // − Σ_k φ_k(x̂_i)(q̈_k + s_i p̈_k)
            for k in 0..n {
                let phi = self.device_basis[(i, k)];
                let sd = self.device_side[i];
                for col in 0..2 * nx {
                    let acc = deck[(k, col)] + sd * deck[(n + k, col)];
                    if acc != 0.0 {
                        a[(row, col)] -= phi * acc;
                    }
                }
            }
        }
        a
    }
}

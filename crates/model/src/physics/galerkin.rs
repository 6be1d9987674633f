//! Galerkin reduction of the deck equations (MODEL.md §4) on the basis sin(kπx̂), k = 1..N,
//! for each field: u = Σ q_k sin(kπx̂), θ = Σ p_k sin(kπx̂).
//!
//! vertical: M = (m̄/2) I, K_jk = ½[(kπ)⁴ + 2η_c (kπ)²] δ_jk + 2(α_c/λ_c) a_j a_k
//! torsion:  M = (J̄/2) I, K_jk = ½(γ + η_c b_c²/2)(kπ)² δ_jk + (b_c²/2)(α_c/λ_c) a_j a_k
//! damping:  (c₂/2) I and (c₃/2) I, with c₂ = 2 m̄ ζ ω₂, c₃ = 2 J̄ ζ ω₃ (MODEL.md §3).
//!
//! The cable term is a rank-one update, so K·q costs O(N).

use nalgebra::{DMatrix, SymmetricEigen};
use std::f64::consts::PI;

/// Nondimensional structural parameters of MODEL.md §2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StructuralParameters {
    /// m̄ = (m_d + 2m_c)/m_d.
    pub m_bar: f64,
    /// J̄ = (J_d + m_c B_c²/2)/(m_d l²).
    pub j_bar: f64,
    /// α_c = E_c A_c l²/k_d.
    pub alpha_c: f64,
    /// η_c = H_c l²/k_d.
    pub eta_c: f64,
    /// γ = k_θ/k_d.
    pub gamma: f64,
    /// b_c = B_c/l.
    pub b_c: f64,
    /// λ_c = L_c/l (or Irvine's L_e/l).
    pub lambda_c: f64,
    /// Structural damping factor ζ.
    pub zeta: f64,
}

/// The modes' field.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Field {
    Vertical,
    Torsional,
}

/// Galerkin matrices of the deck for N modes per field.
#[derive(Debug, Clone)]
pub struct Galerkin {
    /// Modes per field N.
    pub n: usize,
    /// Generalized mass m̄/2 (vertical).
    pub mass_vertical: f64,
    /// Generalized mass J̄/2 (torsional).
    pub mass_torsional: f64,
    /// Diagonal stiffness ½[(kπ)⁴ + 2η_c(kπ)²].
    pub stiffness_diag_vertical: Vec<f64>,
    /// Diagonal stiffness ½(γ + η_c b_c²/2)(kπ)².
    pub stiffness_diag_torsional: Vec<f64>,
    /// Cable coefficients a_j.
    pub cable: Vec<f64>,
    /// Rank-one factor 2α_c/λ_c (vertical).
    pub cable_factor_vertical: f64,
    /// Rank-one factor (b_c²/2)(α_c/λ_c) (torsional).
    pub cable_factor_torsional: f64,
    /// Generalized damping c₂/2.
    pub damping_vertical: f64,
    /// Generalized damping c₃/2.
    pub damping_torsional: f64,
}

impl Galerkin {
    /// Assembles the matrices and sets the damping from the lowest frequency of each field.
    pub fn new(p: &StructuralParameters, cable: Vec<f64>, n: usize) -> Galerkin {
        let kpi = |k: usize| k as f64 * PI;
        let mut g = Galerkin {
            n,
            mass_vertical: p.m_bar / 2.0,
            mass_torsional: p.j_bar / 2.0,
            stiffness_diag_vertical: (1..=n)
                .map(|k| 0.5 * (kpi(k).powi(4) + 2.0 * p.eta_c * kpi(k).powi(2)))
                .collect(),
            stiffness_diag_torsional: (1..=n)
                .map(|k| 0.5 * (p.gamma + p.eta_c * p.b_c * p.b_c / 2.0) * kpi(k).powi(2))
                .collect(),
            cable,
            cable_factor_vertical: 2.0 * p.alpha_c / p.lambda_c,
            cable_factor_torsional: p.b_c * p.b_c / 2.0 * p.alpha_c / p.lambda_c,
            damping_vertical: 0.0,
            damping_torsional: 0.0,
        };
        let w2 = g.field_frequencies(Field::Vertical)[0];
        let w3 = g.field_frequencies(Field::Torsional)[0];
        // Generalized damping (c/2) with c₂ = 2 m̄ ζ ω₂, c₃ = 2 J̄ ζ ω₃.
        g.damping_vertical = p.m_bar * p.zeta * w2;
        g.damping_torsional = p.j_bar * p.zeta * w3;
        g
    }

    /// Generalized mass of a field.
    pub fn mass(&self, field: Field) -> f64 {
        match field {
            Field::Vertical => self.mass_vertical,
            Field::Torsional => self.mass_torsional,
        }
    }

    /// Generalized damping of a field.
    pub fn damping(&self, field: Field) -> f64 {
        match field {
            Field::Vertical => self.damping_vertical,
            Field::Torsional => self.damping_torsional,
        }
    }

    /// Dense stiffness matrix of a field.
    pub fn stiffness(&self, field: Field) -> DMatrix<f64> {
        let (diag, factor) = match field {
            Field::Vertical => (&self.stiffness_diag_vertical, self.cable_factor_vertical),
            Field::Torsional => (&self.stiffness_diag_torsional, self.cable_factor_torsional),
        };
        DMatrix::from_fn(self.n, self.n, |j, k| {
            let d = if j == k { diag[j] } else { 0.0 };
            d + factor * self.cable[j] * self.cable[k]
        })
    }

    /// out = K·x for a field, in O(N) using the rank-one structure.
    #[inline]
    pub fn apply_stiffness(&self, field: Field, x: &[f64], out: &mut [f64]) {
        let (diag, factor) = match field {
            Field::Vertical => (&self.stiffness_diag_vertical, self.cable_factor_vertical),
            Field::Torsional => (&self.stiffness_diag_torsional, self.cable_factor_torsional),
        };
        let s: f64 = factor * self.cable.iter().zip(x).map(|(a, x)| a * x).sum::<f64>();
        let n = self.n;
        for (((o, &d), &x), &c) in out[..n]
            .iter_mut()
            .zip(&diag[..n])
            .zip(&x[..n])
            .zip(&self.cable[..n])
        {
            *o = d * x + s * c;
        }
    }

    /// Undamped natural circular frequencies (nondimensional, ascending) and eigenvectors.
    pub fn field_modes(&self, field: Field) -> (Vec<f64>, DMatrix<f64>) {
        let k = self.stiffness(field) / self.mass(field);
        let eig = SymmetricEigen::new(k);
        let mut order: Vec<usize> = (0..self.n).collect();
        order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
        let freqs = order
            .iter()
            .map(|&i| eig.eigenvalues[i].max(0.0).sqrt())
            .collect();
        let vecs = DMatrix::from_fn(self.n, self.n, |r, c| eig.eigenvectors[(r, order[c])]);
        (freqs, vecs)
    }

    /// Undamped natural circular frequencies of a field (nondimensional, ascending).
    pub fn field_frequencies(&self, field: Field) -> Vec<f64> {
        self.field_modes(field).0
    }
}

/// Basis function sin(kπx̂), k ≥ 1.
#[inline]
pub fn basis(k: usize, x: f64) -> f64 {
    (k as f64 * PI * x).sin()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn no_cables() -> StructuralParameters {
        StructuralParameters {
            m_bar: 1.4152,
            j_bar: 1.0e-4,
            alpha_c: 0.0,
            eta_c: 0.0,
            gamma: 0.966,
            b_c: 0.023,
            lambda_c: 1.026,
            zeta: 0.005,
        }
    }

    /// With the cables removed (η_c = α_c = 0) the deck is a simply supported beam: vertical
    /// frequencies (kπ)²/√m̄ and torsional kπ√(γ/J̄) (nondimensional), to 1e-10 relative.
    #[test]
    fn beam_limit_frequencies() {
        let p = no_cables();
        let g = Galerkin::new(&p, vec![0.0; 10], 10);
        let fv = g.field_frequencies(Field::Vertical);
        let ft = g.field_frequencies(Field::Torsional);
        for k in 1..=10 {
            let v = (k as f64 * PI).powi(2) / p.m_bar.sqrt();
            let t = k as f64 * PI * (p.gamma / p.j_bar).sqrt();
            assert!(((fv[k - 1] - v) / v).abs() < 1e-10, "vertical k={k}");
            assert!(((ft[k - 1] - t) / t).abs() < 1e-10, "torsional k={k}");
        }
    }

    /// K·x by the rank-one formula equals the dense product.
    #[test]
    fn rank_one_product_matches_dense() {
        let mut p = no_cables();
        p.alpha_c = 2.8e3;
        p.eta_c = 1.28e3;
        let cable: Vec<f64> = (1..=7)
            .map(|j| {
                if j % 2 == 1 {
                    2.0 * 0.789 / (j as f64 * PI)
                } else {
                    0.0
                }
            })
            .collect();
        let g = Galerkin::new(&p, cable, 7);
        let x: Vec<f64> = (0..7).map(|i| (i as f64 * 0.37).cos()).collect();
        for field in [Field::Vertical, Field::Torsional] {
            let dense = g.stiffness(field) * nalgebra::DVector::from_column_slice(&x);
            let mut out = vec![0.0; 7];
            g.apply_stiffness(field, &x, &mut out);
            for i in 0..7 {
                assert!((out[i] - dense[i]).abs() < 1e-9 * dense[i].abs().max(1.0));
            }
        }
    }
}

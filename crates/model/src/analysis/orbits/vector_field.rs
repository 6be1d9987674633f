//! The problem: an autonomous vector field ẋ = f(x, U) with one scalar parameter U, its
//! Jacobian ∂f/∂x and its parameter derivative ∂f/∂U, and — for piecewise-smooth fields such as
//! the Bouc–Wen devices of MODEL.md §7 — the switching hooks of the integrator
//! ([`crate::integrate::OdeSystem::locate_switch`], `after_step`).
//!
//! Everything downstream (the flow and its variational equations, shooting, continuation,
//! Hopf analysis) sees only this trait; the bridge implements it in
//! [`crate::orbits::AeroelasticField`], the tests with normal forms of known answer.

use crate::integrate::StepView;
use nalgebra::{DMatrix, DMatrixView, DMatrixViewMut};

/// An autonomous vector field with a parameter.
///
/// ## Requirements
/// - `rhs` is continuous in x (across switching surfaces too: the sensitivities then pass the
///   switches with identity saltation) and smooth inside each regime.
/// - `jacobian` linearizes the regime `rhs` currently uses (for switched fields: the frozen one).
/// - `scales` gives a typical magnitude of every component; it sets the norm of the
///   continuation, the Newton tolerances and the absolute integration tolerances.
pub trait VectorField {
    /// State dimension n.
    fn dim(&self) -> usize;
    /// Current parameter U.
    fn parameter(&self) -> f64;
    /// Sets the parameter U (and resets any switching regime).
    fn set_parameter(&mut self, value: f64);
    /// Writes f(x, U) into `dx`.
    fn rhs(&mut self, x: &[f64], dx: &mut [f64]);
    /// Writes ∂f/∂x (n × n) into `jac` and ∂f/∂U into `df_dp`. Default: central differences
    /// ([`finite_difference_jacobian`]).
    fn jacobian(&mut self, x: &[f64], jac: &mut DMatrix<f64>, df_dp: &mut [f64]) {
        finite_difference_jacobian(self, x, jac, df_dp);
    }
    /// Rows i whose component is a kinematic identity f_i(x, U) = x_j (such as q̇ = v), as
    /// pairs (i, j): their Jacobian rows are unit rows and ∂f_i/∂U = 0, which the variational
    /// equations exploit. Default: none.
    fn kinematic_rows(&self) -> Vec<(usize, usize)> {
        Vec::new()
    }
    /// The right-hand side of the variational equations: `out` = ∂f/∂x · S + [0 | ∂f/∂U] for
    /// S (n × (n+1)), both column-major slices. Default: [`dense_jacobian_product`]; a field
    /// with structure (the bridge: device rows are combinations of the deck rows) may do it
    /// in fewer operations.
    fn jacobian_product(
        &mut self,
        x: &[f64],
        s: &[f64],
        out: &mut [f64],
        work: &mut ProductWorkspace,
    ) {
        dense_jacobian_product(self, x, s, out, work);
    }
    /// Typical magnitude of each state component (> 0).
    fn scales(&self) -> Vec<f64>;
    /// Typical magnitude of a parameter change (> 0).
    fn parameter_scale(&self) -> f64 {
        1.0
    }
    /// An equilibrium f(x, U) = 0 near `guess`. Default: Newton with the full Jacobian.
    fn equilibrium(&mut self, guess: &[f64]) -> Result<Vec<f64>, String> {
        newton_equilibrium(self, guess)
    }
    /// Whether f is smooth everywhere (no switching surfaces): the Hopf normal-form
    /// coefficients need its second and third derivatives.
    fn is_smooth(&self) -> bool {
        true
    }
    /// Forgets the switching regimes (before integrating from a new initial state).
    fn reset_regimes(&mut self) {}
    /// Earliest switching event inside a trial step (see `OdeSystem::locate_switch`); the
    /// state occupies the first n components of the integrated vector.
    fn locate_switch(&self, _step: &StepView) -> Option<(f64, usize)> {
        None
    }
    /// Applies a switch after an accepted step; returns whether the regime changed.
    fn after_step(&mut self, _x: &[f64], _switched: Option<usize>) -> bool {
        false
    }
    /// f(x, U) outside an integration: the switching regime is taken from x itself.
    fn rhs_at(&mut self, x: &[f64], dx: &mut [f64]) {
        self.reset_regimes();
        self.after_step(x, None);
        self.rhs(x, dx);
    }
}

/// Scratch of [`VectorField::jacobian_product`].
pub struct ProductWorkspace {
    /// ∂f/∂x and ∂f/∂U.
    pub jac: DMatrix<f64>,
    pub df_dp: Vec<f64>,
    /// Kinematic rows (i, j) and the other rows.
    pub kinematic: Vec<(usize, usize)>,
    pub dense: Vec<usize>,
    /// The dense rows of the Jacobian, and their product with S.
    pub jac_dense: DMatrix<f64>,
    pub product: DMatrix<f64>,
}

impl ProductWorkspace {
    /// Scratch sized for `field`.
    pub fn new<F: VectorField + ?Sized>(field: &F) -> Self {
        let n = field.dim();
        let kinematic = field.kinematic_rows();
        let mut is_kin = vec![false; n];
        for &(i, _) in &kinematic {
            is_kin[i] = true;
        }
        let dense: Vec<usize> = (0..n).filter(|&i| !is_kin[i]).collect();
        let nd = dense.len();
        ProductWorkspace {
            jac: DMatrix::zeros(n, n),
            df_dp: vec![0.0; n],
            kinematic,
            dense,
            jac_dense: DMatrix::zeros(nd, n),
            product: DMatrix::zeros(nd, n + 1),
        }
    }
}

/// ∂f/∂x · S + [0 | ∂f/∂U] from the full Jacobian: kinematic rows copied from S, the other
/// rows by one matrix product.
pub fn dense_jacobian_product<F: VectorField + ?Sized>(
    field: &mut F,
    x: &[f64],
    s: &[f64],
    out: &mut [f64],
    w: &mut ProductWorkspace,
) {
    let n = x.len();
    let s = DMatrixView::from_slice(s, n, n + 1);
    let mut out = DMatrixViewMut::from_slice(out, n, n + 1);
    field.jacobian(x, &mut w.jac, &mut w.df_dp);
    for c in 0..n {
        for (k, &i) in w.dense.iter().enumerate() {
            w.jac_dense[(k, c)] = w.jac[(i, c)];
        }
    }
    w.product.gemm(1.0, &w.jac_dense, &s, 0.0);
    for c in 0..=n {
        for (k, &i) in w.dense.iter().enumerate() {
            out[(i, c)] = w.product[(k, c)];
        }
        for &(i, j) in &w.kinematic {
            out[(i, c)] = s[(j, c)];
        }
    }
    for &i in &w.dense {
        out[(i, n)] += w.df_dp[i];
    }
}

/// Central-difference Jacobian and parameter derivative, with steps 1e-6 of each component's
/// scale (or of its value, if larger). Accurate to about 1e-9 relative for smooth fields.
pub fn finite_difference_jacobian<F: VectorField + ?Sized>(
    field: &mut F,
    x: &[f64],
    jac: &mut DMatrix<f64>,
    df_dp: &mut [f64],
) {
    let n = field.dim();
    let scales = field.scales();
    let mut xp = x.to_vec();
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    for j in 0..n {
        let h = 1e-6 * scales[j].max(x[j].abs());
        xp[j] = x[j] + h;
        field.rhs(&xp, &mut fp);
        xp[j] = x[j] - h;
        field.rhs(&xp, &mut fm);
        xp[j] = x[j];
        for i in 0..n {
            jac[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    let p = field.parameter();
    let h = 1e-6 * field.parameter_scale().max(p.abs());
    field.set_parameter(p + h);
    field.rhs(x, &mut fp);
    field.set_parameter(p - h);
    field.rhs(x, &mut fm);
    field.set_parameter(p);
    for i in 0..n {
        df_dp[i] = (fp[i] - fm[i]) / (2.0 * h);
    }
}

/// Newton's method on f(x) = 0 with the full Jacobian; converged when the step is below 1e-12
/// of the scales.
pub fn newton_equilibrium<F: VectorField + ?Sized>(
    field: &mut F,
    guess: &[f64],
) -> Result<Vec<f64>, String> {
    let n = field.dim();
    let scales = field.scales();
    let mut x = guess.to_vec();
    let mut jac = DMatrix::zeros(n, n);
    let mut fp = vec![0.0; n];
    let mut f = vec![0.0; n];
    for _ in 0..50 {
        field.rhs(&x, &mut f);
        field.jacobian(&x, &mut jac, &mut fp);
        let rhs = nalgebra::DVector::from_iterator(n, f.iter().map(|v| -v));
        let step = jac
            .clone()
            .lu()
            .solve(&rhs)
            .ok_or_else(|| "singular Jacobian at the equilibrium".to_string())?;
        let mut size = 0.0f64;
        for i in 0..n {
            x[i] += step[i];
            size = size.max(step[i].abs() / scales[i]);
        }
        if !size.is_finite() {
            return Err("Newton diverged".into());
        }
        if size < 1e-12 {
            return Ok(x);
        }
    }
    Err("Newton did not converge in 50 iterations".into())
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The Hopf normal form with a quintic term and an amplitude-dependent frequency,
    /// ż = (μ + iω)z + (a + ib)|z|²z − |z|⁴z (z = x + iy), plus a decoupled stable direction
    /// ẇ = −w: the test field of the orbit modules (known branch, period and multipliers).
    #[derive(Debug, Clone)]
    pub struct NormalForm {
        pub mu: f64,
        pub omega: f64,
        pub a: f64,
        pub b: f64,
    }

    impl VectorField for NormalForm {
        fn dim(&self) -> usize {
            3
        }
        fn parameter(&self) -> f64 {
            self.mu
        }
        fn set_parameter(&mut self, value: f64) {
            self.mu = value;
        }
        fn rhs(&mut self, x: &[f64], dx: &mut [f64]) {
            let r2 = x[0] * x[0] + x[1] * x[1];
            let g = self.mu + self.a * r2 - r2 * r2;
            let w = self.omega + self.b * r2;
            dx[0] = g * x[0] - w * x[1];
            dx[1] = w * x[0] + g * x[1];
            dx[2] = -x[2];
        }
        fn scales(&self) -> Vec<f64> {
            vec![1.0; 3]
        }
    }

    /// The finite-difference Jacobian of the normal form equals the analytic one.
    #[test]
    fn finite_difference_jacobian_is_accurate() {
        let mut f = NormalForm {
            mu: 0.1,
            omega: 2.0,
            a: 1.0,
            b: 0.3,
        };
        let x = [0.4, -0.3, 0.2];
        let mut j = DMatrix::zeros(3, 3);
        let mut fp = vec![0.0; 3];
        finite_difference_jacobian(&mut f, &x, &mut j, &mut fp);
        let r2 = x[0] * x[0] + x[1] * x[1];
        let g = f.mu + f.a * r2 - r2 * r2;
        let dg = |k: usize| (f.a - 2.0 * r2) * 2.0 * x[k];
        let w = f.omega + f.b * r2;
        let dw = |k: usize| f.b * 2.0 * x[k];
        let exact = [
            [
                g + dg(0) * x[0] - dw(0) * x[1],
                dg(1) * x[0] - w - dw(1) * x[1],
                0.0,
            ],
            [
                w + dw(0) * x[0] + dg(0) * x[1],
                dw(1) * x[0] + g + dg(1) * x[1],
                0.0,
            ],
            [0.0, 0.0, -1.0],
        ];
        for i in 0..3 {
            for k in 0..3 {
                assert!((j[(i, k)] - exact[i][k]).abs() < 1e-8, "J[{i}{k}]");
            }
        }
        assert!((fp[0] - x[0]).abs() < 1e-9 && (fp[1] - x[1]).abs() < 1e-9);
        let eq = newton_equilibrium(&mut f, &[0.0, 0.0, 0.1]).unwrap();
        assert!(eq.iter().all(|v| v.abs() < 1e-12));
    }
}

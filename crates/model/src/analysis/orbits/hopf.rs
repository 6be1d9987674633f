//! Hopf points of a [`VectorField`] and their criticality.
//!
//! **Location.** Starting from a guess (U₀, λ₀ ≈ iω₀) — for the bridge the linear flutter
//! analysis of MODEL.md §6, which linearizes about the undeformed deck — the equilibrium
//! x_e(U) of the nonlinear field is followed (for the bridge: the static wind equilibrium),
//! the eigenvalue λ(U) of ∂f/∂x(x_e(U)) nearest to the previous one is tracked, and
//! Re λ(U) = 0 is solved by the secant method. The critical right eigenvector q
//! (A q = iω q, ‖q‖ = 1) and the adjoint p (Aᵀp = −iω p, ⟨p, q⟩ = p̄ᵀq = 1) come from the real
//! Schur form ([`crate::eigen::SchurFactors`]).
//!
//! **First Lyapunov coefficient** (smooth fields only), Kuznetsov's invariant formula
//!
//! ```text
//! c₁ = ½ ⟨p, C(q,q,q̄) + B(q̄, h₂₀) + 2 B(q, h₁₁)⟩,  h₁₁ = −A⁻¹B(q,q̄),  h₂₀ = (2iω − A)⁻¹B(q,q),
//! ℓ₁ = Re c₁ / ω,
//! ```
//!
//! with B and C the second and third derivatives of f at x_e, evaluated by central differences
//! (polarization of f(x_e ± h v), Richardson-extrapolated in h) in the coordinates scaled by
//! the field's `scales`. ℓ₁ < 0: supercritical (a stable cycle grows as √(U − U_H) past the
//! Hopf point); ℓ₁ > 0: subcritical (an unstable cycle exists before it). On the normal form
//! ż = (β + iω) z + c₁ z|z|² with x ≈ x_e + 2 Re(z q), the cycle has |z|² = −β/Re c₁ and
//! β ≈ σ'(U − U_H) (σ' = d Re λ/dU), so a linear output c·x oscillates with half range
//! 2|c·q| |z|: its square grows with slope 4|c·q|² σ' / (−Re c₁) per unit U.
//!
//! ## Requirements
//! - a simple pair ±iω crossing transversally (σ' ≠ 0), no other eigenvalue on the axis
//!   (exact zero eigenvalues of neutral directions are ignored by the tracking);
//! - for ℓ₁: f smooth (C³) at x_e — not the Bouc–Wen devices, whose |z|ⁿ and sgn terms make
//!   the onset non-smooth.
//!
//! ## Reference
//! - Yu. A. Kuznetsov, *Elements of Applied Bifurcation Theory*, 3rd ed., Springer 2004,
//!   §3.5 and §5.4 (eq. 5.39: the invariant expression of ℓ₁), §10.2 (Hopf detection).

use super::vector_field::VectorField;
use super::OrbitError;
use crate::eigen::{SchurFactors, C64};
use nalgebra::{DMatrix, DVector};

/// A located Hopf point of the equilibrium branch.
#[derive(Debug, Clone)]
pub struct HopfPoint {
    /// Parameter U_H.
    pub parameter: f64,
    /// The equilibrium x_e(U_H).
    pub equilibrium: Vec<f64>,
    /// ω (Im of the critical eigenvalue).
    pub omega: f64,
    /// Right eigenvector, ‖q‖₂ = 1.
    pub q: DVector<C64>,
    /// Adjoint eigenvector, ⟨p, q⟩ = 1.
    pub p: DVector<C64>,
    /// d Re λ / dU at U_H.
    pub growth_rate_slope: f64,
    /// Eigenvalues with a positive real part besides the critical pair.
    pub other_unstable: usize,
    /// Largest real part of the other eigenvalues (exact zeros of neutral directions
    /// excluded; −∞ if there are none).
    pub other_growth_rate: f64,
}

/// Equilibrium and the eigenvalue tracked from `previous` at parameter `u`.
fn tracked<F: VectorField>(
    field: &mut F,
    u: f64,
    guess: &[f64],
    previous: C64,
) -> Result<(Vec<f64>, C64, DMatrix<f64>), OrbitError> {
    field.set_parameter(u);
    let eq = field
        .equilibrium(guess)
        .map_err(|e| OrbitError::Solver(format!("equilibrium: {e}")))?;
    let n = field.dim();
    let mut a = DMatrix::zeros(n, n);
    let mut fp = vec![0.0; n];
    field.jacobian(&eq, &mut a, &mut fp);
    let values = crate::eigen::eigenvalues(a.clone())
        .ok_or_else(|| OrbitError::Solver("eigenvalues did not converge".into()))?;
    let lambda = values
        .into_iter()
        .filter(|l| l.im > 0.0)
        .min_by(|x, y| (x - previous).norm().total_cmp(&(y - previous).norm()))
        .ok_or_else(|| OrbitError::Solver("no complex eigenvalue to track".into()))?;
    Ok((eq, lambda, a))
}

/// Locates the Hopf point near (`parameter`, `eigenvalue`) to `tolerance` in the parameter
/// (within 10 parameter scales of the guess).
pub fn locate_hopf<F: VectorField>(
    field: &mut F,
    parameter: f64,
    eigenvalue: C64,
    tolerance: f64,
) -> Result<HopfPoint, OrbitError> {
    let zero = vec![0.0; field.dim()];
    let (mut u0, mut u1) = (parameter, parameter + 10.0 * tolerance);
    let (eq0, l0, _) = tracked(field, u0, &zero, eigenvalue)?;
    let (mut eq1, mut l1, _) = tracked(field, u1, &eq0, l0)?;
    let mut l_prev = l0;
    for _ in 0..30 {
        let ds = l1.re - l_prev.re;
        if ds == 0.0 {
            break;
        }
        let u2 = u1 - l1.re * (u1 - u0) / ds;
        if !u2.is_finite() || (u2 - parameter).abs() > 10.0 * field.parameter_scale() {
            return Err(OrbitError::Solver(format!(
                "the Hopf point near U = {parameter} could not be located"
            )));
        }
        let predicted = l1 + (l1 - l_prev) * ((u2 - u1) / (u1 - u0));
        let (eq2, l2, _) = tracked(field, u2, &eq1, predicted)?;
        u0 = u1;
        l_prev = l1;
        u1 = u2;
        l1 = l2;
        eq1 = eq2;
        if (u1 - u0).abs() < 1e-4 * tolerance {
            break;
        }
    }
    let uh = u1;
    let (eq, lambda, a) = tracked(field, uh, &eq1, l1)?;
    // Transversality by central differences.
    let h = tolerance;
    let (_, lp, _) = tracked(field, uh + h, &eq, lambda)?;
    let (_, lm, _) = tracked(field, uh - h, &eq, lambda)?;
    field.set_parameter(uh);
    let slope = (lp.re - lm.re) / (2.0 * h);
    let (q, p) = eigenvectors(&a, lambda)?;
    let values = crate::eigen::eigenvalues(a.clone()).unwrap_or_default();
    let scale = lambda.norm().max(1e-300);
    let others: Vec<C64> = values
        .into_iter()
        .filter(|v| {
            (*v - lambda).norm() > 1e-6 * scale && (*v - lambda.conj()).norm() > 1e-6 * scale
        })
        .filter(|v| v.norm() > 1e-9 * scale)
        .collect();
    let other_unstable = others.iter().filter(|v| v.re > 1e-9 * scale).count();
    let other_growth_rate = others
        .iter()
        .map(|v| v.re)
        .fold(f64::NEG_INFINITY, f64::max);
    Ok(HopfPoint {
        parameter: uh,
        equilibrium: eq,
        omega: lambda.im,
        q,
        p,
        growth_rate_slope: slope,
        other_unstable,
        other_growth_rate,
    })
}

/// Right eigenvector q (‖q‖ = 1) for `lambda` and adjoint p (Aᵀp = λ̄p, p̄ᵀq = 1).
fn eigenvectors(a: &DMatrix<f64>, lambda: C64) -> Result<(DVector<C64>, DVector<C64>), OrbitError> {
    let n = a.nrows();
    let pick = |m: &DMatrix<f64>, target: C64| -> Result<DVector<C64>, OrbitError> {
        let f = SchurFactors::new(m.clone())
            .ok_or_else(|| OrbitError::Solver("Schur factorization failed".into()))?;
        let (l, b) = f
            .eigenvalues()
            .into_iter()
            .min_by(|x, y| (x.0 - target).norm().total_cmp(&(y.0 - target).norm()))
            .ok_or_else(|| OrbitError::Solver("no eigenvalues".into()))?;
        Ok(f.eigenvector(l, b, n))
    };
    let q = pick(a, lambda)?;
    let mut p = pick(&a.transpose(), lambda.conj())?;
    let c = p.dotc(&q);
    if c.norm() == 0.0 {
        return Err(OrbitError::Solver(
            "adjoint orthogonal to the eigenvector".into(),
        ));
    }
    p /= c.conj();
    Ok((q, p))
}

/// Hopf criticality.
#[derive(Debug, Clone, Copy)]
pub struct Criticality {
    /// c₁ of the normal form.
    pub c1: C64,
    /// ℓ₁ = Re c₁ / ω.
    pub first_lyapunov: f64,
}

/// Multilinear forms of f at a point by central differences in scaled coordinates.
struct Derivatives<'f, F: VectorField> {
    field: &'f mut F,
    x0: Vec<f64>,
    scales: Vec<f64>,
    h: f64,
}

impl<F: VectorField> Derivatives<'_, F> {
    fn f_at(&mut self, dirs: &[(f64, &[f64])]) -> DVector<f64> {
        let n = self.x0.len();
        let mut x = self.x0.clone();
        for (c, d) in dirs {
            for i in 0..n {
                x[i] += c * d[i];
            }
        }
        let mut out = vec![0.0; n];
        self.field.rhs(&x, &mut out);
        DVector::from_vec(out)
    }

    /// Size of a direction in scaled units (max |v_i|/s_i).
    fn size(&self, v: &[f64]) -> f64 {
        v.iter()
            .zip(&self.scales)
            .map(|(a, s)| (a / s).abs())
            .fold(0.0, f64::max)
    }

    /// B(a, b) for real a, b (polarization, Richardson in h).
    fn b(&mut self, a: &DVector<f64>, b: &DVector<f64>) -> DVector<f64> {
        let (sa, sb) = (self.size(a.as_slice()), self.size(b.as_slice()));
        if sa == 0.0 || sb == 0.0 {
            return DVector::zeros(a.len());
        }
        let (an, bn) = (a / sa, b / sb);
        let one = |s: &mut Self, h: f64| {
            let (av, bv) = (an.as_slice(), bn.as_slice());
            (s.f_at(&[(h, av), (h, bv)])
                - s.f_at(&[(h, av), (-h, bv)])
                - s.f_at(&[(-h, av), (h, bv)])
                + s.f_at(&[(-h, av), (-h, bv)]))
                / (4.0 * h * h)
        };
        let h = self.h;
        let (b1, b2) = (one(self, h), one(self, 2.0 * h));
        (b1 * 4.0 - b2) / 3.0 * (sa * sb)
    }

    /// C(v, v, v) for real v (central stencil, Richardson in h).
    fn c3(&mut self, v: &DVector<f64>) -> DVector<f64> {
        let s = self.size(v.as_slice());
        if s == 0.0 {
            return DVector::zeros(v.len());
        }
        let vn = v / s;
        let one = |d: &mut Self, h: f64| {
            let w = vn.as_slice();
            (d.f_at(&[(2.0 * h, w)]) - d.f_at(&[(h, w)]) * 2.0 + d.f_at(&[(-h, w)]) * 2.0
                - d.f_at(&[(-2.0 * h, w)]))
                / (2.0 * h * h * h)
        };
        let h = self.h;
        let (c1, c2) = (one(self, h), one(self, 2.0 * h));
        (c1 * 4.0 - c2) / 3.0 * (s * s * s)
    }

    /// C(u, u, v) = [C(u+v)³ − C(u−v)³ − 2C(v)³]/6.
    fn c_uuv(&mut self, u: &DVector<f64>, v: &DVector<f64>) -> DVector<f64> {
        (self.c3(&(u + v)) - self.c3(&(u - v)) - self.c3(v) * 2.0) / 6.0
    }

    /// B for complex arguments.
    fn bc(&mut self, a: &DVector<C64>, b: &DVector<C64>) -> DVector<C64> {
        let (ar, ai) = (a.map(|c| c.re), a.map(|c| c.im));
        let (br, bi) = (b.map(|c| c.re), b.map(|c| c.im));
        let rr = self.b(&ar, &br);
        let ii = self.b(&ai, &bi);
        let ri = self.b(&ar, &bi);
        let ir = self.b(&ai, &br);
        DVector::from_fn(a.len(), |k, _| C64::new(rr[k] - ii[k], ri[k] + ir[k]))
    }
}

/// The first Lyapunov coefficient at a Hopf point (the field must be smooth); the field's
/// parameter must be the Hopf point's.
pub fn first_lyapunov<F: VectorField>(
    field: &mut F,
    hopf: &HopfPoint,
) -> Result<Criticality, OrbitError> {
    if !field.is_smooth() {
        return Err(OrbitError::Solver(
            "the first Lyapunov coefficient needs a smooth vector field".into(),
        ));
    }
    let n = field.dim();
    field.set_parameter(hopf.parameter);
    let mut a = DMatrix::zeros(n, n);
    let mut fp = vec![0.0; n];
    field.jacobian(&hopf.equilibrium, &mut a, &mut fp);
    let scales = field.scales();
    let mut d = Derivatives {
        field,
        x0: hopf.equilibrium.clone(),
        scales,
        h: 1e-2,
    };
    let (q, p) = (&hopf.q, &hopf.p);
    let qb = q.map(|c| c.conj());
    let (a_re, b_im) = (q.map(|c| c.re), q.map(|c| c.im));
    // B(q, q̄) = B(a,a) + B(b,b) (real); B(q, q) complex.
    let bqqb = d.b(&a_re, &a_re) + d.b(&b_im, &b_im);
    let bqq = d.bc(q, q);
    // C(q,q,q̄) = [C(a,a,a) + C(a,b,b)] + i[C(a,a,b) + C(b,b,b)].
    let caaa = d.c3(&a_re);
    let cbbb = d.c3(&b_im);
    let caab = d.c_uuv(&a_re, &b_im);
    let cabb = d.c_uuv(&b_im, &a_re);
    let cqqqb = DVector::from_fn(n, |k, _| C64::new(caaa[k] + cabb[k], caab[k] + cbbb[k]));
    let h11 = a
        .clone()
        .lu()
        .solve(&(-&bqqb))
        .ok_or_else(|| OrbitError::Solver("singular Jacobian at the Hopf point".into()))?;
    let ac = a.map(|v| C64::new(v, 0.0));
    let shifted = DMatrix::from_fn(n, n, |i, j| {
        let diag = if i == j {
            C64::new(0.0, 2.0 * hopf.omega)
        } else {
            C64::new(0.0, 0.0)
        };
        diag - ac[(i, j)]
    });
    let h20 = shifted
        .lu()
        .solve(&bqq)
        .ok_or_else(|| OrbitError::Solver("2iω is an eigenvalue at the Hopf point".into()))?;
    let h11c = h11.map(|v| C64::new(v, 0.0));
    let bq_h11 = d.bc(q, &h11c);
    let bqb_h20 = d.bc(&qb, &h20);
    let total = cqqqb + bqb_h20 + bq_h11 * C64::new(2.0, 0.0);
    let c1 = p.dotc(&total) * 0.5;
    d.field.set_parameter(hopf.parameter);
    Ok(Criticality {
        c1,
        first_lyapunov: c1.re / hopf.omega,
    })
}

//! Limit-cycle continuation with stability (issue 11): shooting, monodromy, pseudo-arclength
//! continuation, special points and Hopf criticality — first on normal forms with a known
//! answer, then on the Runyang bridge against time simulations (MODEL.md §8).

mod common;
#[allow(unused_imports)]
use common::*;

use model::eigen::C64;
use model::orbits::continuation::{Branch, BranchPoint, Control, Start};
use model::orbits::flow::FlowSettings;
use model::orbits::hopf::{first_lyapunov, locate_hopf};
use model::orbits::{Continuation, ContinuationSettings, Shooting, SpecialKind, VectorField};
use std::f64::consts::PI;

/// ż = (μ + iω)z + (a + ib)|z|²z − |z|⁴z (z = x₀ + i x₁), v̇ = (μ − μ_NS + iν)v
/// (v = x₂ + i x₃), ẇ = −w (w = x₄). Cycles: r² = s with μ = −a s + s² (a fold of cycles at
/// s = a/2, μ = −a²/4), period T = 2π/(ω + b s); multipliers e^{2s(a−2s)T} (radial),
/// e^{(μ−μ_NS ± iν)T} (a Neimark–Sacker point at μ = μ_NS) and e^{−T}. Kuznetsov (Elements,
/// §3.5): c₁ = 2(a + ib) for ‖q‖ = 1, ℓ₁ = 2a/ω.
#[derive(Clone)]
struct FoldAndTorus {
    mu: f64,
    omega: f64,
    a: f64,
    b: f64,
    mu_ns: f64,
    nu: f64,
}

impl VectorField for FoldAndTorus {
    fn dim(&self) -> usize {
        5
    }
    fn parameter(&self) -> f64 {
        self.mu
    }
    fn set_parameter(&mut self, value: f64) {
        self.mu = value;
    }
    fn rhs(&mut self, x: &[f64], dx: &mut [f64]) {
        let s = x[0] * x[0] + x[1] * x[1];
        let g = self.mu + self.a * s - s * s;
        let w = self.omega + self.b * s;
        dx[0] = g * x[0] - w * x[1];
        dx[1] = w * x[0] + g * x[1];
        let h = self.mu - self.mu_ns;
        dx[2] = h * x[2] - self.nu * x[3];
        dx[3] = self.nu * x[2] + h * x[3];
        dx[4] = -x[4];
    }
    fn scales(&self) -> Vec<f64> {
        vec![1.0; 5]
    }
}

/// ż = (μ + iω)z − |z|²z (cycles r² = μ, T = 2π/ω, radial multiplier e^{−2μT}) and a
/// transverse plane twisted by half a turn per revolution:
/// ẇ = ḡw + Δ[[c, s], [s, −c]]w + (ω/2)Jw, (c, s) = z/|z|, ḡ ± Δ = (μ − μ_PD, −1). With
/// w = R(θ/2)v, v̇ = diag(μ − μ_PD, −1)v, so the transverse multipliers are −e^{(μ−μ_PD)T} and
/// −e^{−T}: a period doubling at μ = μ_PD.
#[derive(Clone)]
struct TwistedPlane {
    mu: f64,
    omega: f64,
    mu_pd: f64,
}

impl VectorField for TwistedPlane {
    fn dim(&self) -> usize {
        4
    }
    fn parameter(&self) -> f64 {
        self.mu
    }
    fn set_parameter(&mut self, value: f64) {
        self.mu = value;
    }
    fn rhs(&mut self, x: &[f64], dx: &mut [f64]) {
        let s = x[0] * x[0] + x[1] * x[1];
        let g = self.mu - s;
        dx[0] = g * x[0] - self.omega * x[1];
        dx[1] = self.omega * x[0] + g * x[1];
        let r = s.sqrt();
        let (c, sn) = (x[0] / r, x[1] / r);
        let g1 = self.mu - self.mu_pd;
        let (gm, d) = (0.5 * (g1 - 1.0), 0.5 * (g1 + 1.0));
        let half = 0.5 * self.omega;
        dx[2] = gm * x[2] + d * (c * x[2] + sn * x[3]) - half * x[3];
        dx[3] = gm * x[3] + d * (sn * x[2] - c * x[3]) + half * x[2];
    }
    fn scales(&self) -> Vec<f64> {
        vec![1.0; 4]
    }
}

fn tight_flow(n: usize) -> FlowSettings {
    FlowSettings {
        rtol: 1e-11,
        atol: vec![1e-13; n],
        h_min: 1e-12,
        max_steps: 1_000_000,
    }
}

fn settings(min: f64, max: f64) -> ContinuationSettings {
    ContinuationSettings {
        ds_initial: 0.02,
        ds_min: 1e-6,
        ds_max: 0.1,
        max_parameter_step: 0.05,
        parameter_min: min,
        parameter_max: max,
        max_points: 500,
        newton_tolerance: 1e-10,
        max_chord_iterations: 8,
        locate_tolerance: 1e-4,
    }
}

fn run<F: VectorField>(solver: &mut Shooting<F>, s: ContinuationSettings, start: &Start) -> Branch {
    Continuation::new(solver, s)
        .run(start, None, |_, _| Control::Continue)
        .expect("branch")
}

fn special(b: &Branch, kind: SpecialKind) -> Vec<&BranchPoint> {
    b.points
        .iter()
        .filter(|p| p.special.as_ref().is_some_and(|s| s.kind == kind))
        .collect()
}

/// Largest distance from each analytic multiplier of modulus above 1e-3 to its nearest
/// computed one (each used once). Tiny multipliers (strongly contracting directions) next to
/// the deflated trivial one are only determined to ~√ε of the monodromy's accuracy and do not
/// bear on stability, so they are not compared.
fn multiplier_error(found: &[C64], exact: &[C64]) -> f64 {
    assert_eq!(found.len(), exact.len(), "{found:?} vs {exact:?}");
    let mut left: Vec<C64> = found.to_vec();
    let mut worst = 0.0f64;
    for e in exact.iter().filter(|m| m.norm() > 1e-3) {
        let (k, d) = left
            .iter()
            .enumerate()
            .map(|(k, f)| (k, (f - e).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        worst = worst.max(d);
        left.remove(k);
    }
    worst
}

/// The fold-and-torus normal form continued from its Hopf point: every point lies on the
/// analytic branch μ = −a r² + r⁴ with period 2π/(ω + b r²) and the analytic multipliers
/// (to 1e-6); the fold is found at μ = −a²/4 and the Neimark–Sacker point at μ_NS, each to
/// 1e-4 (the location tolerance); ℓ₁ = 2a/ω and the predicted onset slope match Kuznetsov's
/// formulas.
#[test]
fn normal_form_branch_fold_and_torus_match_the_analytic_answer() {
    let nf = FoldAndTorus {
        mu: 0.0,
        omega: 1.0,
        a: 1.0,
        b: 0.2,
        mu_ns: 0.3,
        nu: 0.7,
    };
    let mut field = nf.clone();
    let hopf = locate_hopf(&mut field, 0.01, C64::new(0.0, 1.0), 1e-8).unwrap();
    assert!(hopf.parameter.abs() < 1e-8, "Hopf at {}", hopf.parameter);
    assert!((hopf.omega - 1.0).abs() < 1e-10 && (hopf.growth_rate_slope - 1.0).abs() < 1e-6);
    let crit = first_lyapunov(&mut field, &hopf).unwrap();
    assert!(
        (crit.c1 - C64::new(2.0, 0.4)).norm() < 1e-6,
        "c1 = {}",
        crit.c1
    );
    assert!((crit.first_lyapunov - 2.0).abs() < 1e-6);
    // Onset: the half range of x₀ squared grows like 4|q₀|²σ'/(−Re c₁) per unit μ, which for
    // this normal form is −1/a (r² = −μ/a near μ = 0).
    let slope = 4.0 * hopf.q[0].norm_sqr() * hopf.growth_rate_slope / (-crit.c1.re);
    assert!((slope + 1.0 / nf.a).abs() < 1e-6, "onset slope {slope}");

    let mut u: Vec<f64> = hopf.equilibrium.clone();
    u.push(2.0 * PI / hopf.omega);
    let mut direction: Vec<f64> = hopf.q.iter().map(|c| c.re).collect();
    direction.extend([0.0, 0.0]);
    let start = Start::Predictor {
        u,
        p: hopf.parameter,
        direction,
        ds: 0.02,
    };
    let mut solver = Shooting::new(nf.clone(), tight_flow(5), 1.0);
    let b = run(&mut solver, settings(-0.5, 0.5), &start);
    assert!(b.points.len() > 20);
    for p in &b.points {
        let s = p.u[0] * p.u[0] + p.u[1] * p.u[1];
        let mu = p.p;
        assert!(
            (mu - (-nf.a * s + s * s)).abs() < 1e-6,
            "μ = {mu}, r² = {s}"
        );
        let t = 2.0 * PI / (nf.omega + nf.b * s);
        assert!((p.u[5] - t).abs() < 1e-6 * t, "T = {} vs {t}", p.u[5]);
        let h = mu - nf.mu_ns;
        let exact = [
            C64::new((2.0 * s * (nf.a - 2.0 * s) * t).exp(), 0.0),
            C64::from_polar((h * t).exp(), nf.nu * t),
            C64::from_polar((h * t).exp(), -nf.nu * t),
            C64::new((-t).exp(), 0.0),
        ];
        assert!(
            multiplier_error(&p.multipliers, &exact) < 1e-6,
            "{:?}",
            p.multipliers
        );
        let radial_unstable = s < nf.a / 2.0 - 1e-3;
        let torus_unstable = mu > nf.mu_ns + 1e-3;
        if radial_unstable || torus_unstable {
            assert!(p.unstable > 0);
        } else if s > nf.a / 2.0 + 1e-3 && mu < nf.mu_ns - 1e-3 {
            assert_eq!(p.unstable, 0, "μ = {mu}");
        }
    }
    let folds = special(&b, SpecialKind::Fold);
    assert_eq!(folds.len(), 1, "one fold");
    let f = folds[0].special.as_ref().unwrap();
    assert!(
        (f.parameter + nf.a * nf.a / 4.0).abs() < 1e-4,
        "fold at {}",
        f.parameter
    );
    let ns = special(&b, SpecialKind::NeimarkSacker);
    assert_eq!(ns.len(), 1, "one Neimark–Sacker point");
    let t = ns[0].special.as_ref().unwrap();
    assert!(
        (t.parameter - nf.mu_ns).abs() < 1e-4,
        "NS at {}",
        t.parameter
    );
    assert!(special(&b, SpecialKind::PeriodDoubling).is_empty());
    // The branch ends on the upper parameter bound.
    assert!((b.points.last().unwrap().p - 0.5).abs() < 1e-12);
}

/// The twisted-plane normal form continued from a rough orbit guess at μ = 0.2: the branch is
/// r² = μ, T = 2π/ω, multipliers e^{−2μT}, −e^{(μ−μ_PD)T}, −e^{−T} (to 1e-6), and the period
/// doubling is located at μ_PD to 1e-4.
#[test]
fn twisted_plane_period_doubling_is_located() {
    let tp = TwistedPlane {
        mu: 0.2,
        omega: 1.3,
        mu_pd: 0.35,
    };
    let t0 = 2.0 * PI / tp.omega;
    // A rough guess: 5 % off in radius and period, a small transverse offset.
    let start = Start::Guess {
        u: vec![0.2f64.sqrt() * 1.05, 0.0, 0.01, 0.0, t0 * 1.05],
        p: 0.2,
        increasing: true,
    };
    let mut solver = Shooting::new(tp.clone(), tight_flow(4), 1.0);
    let b = run(&mut solver, settings(0.1, 0.6), &start);
    for p in &b.points {
        let s = p.u[0] * p.u[0] + p.u[1] * p.u[1];
        assert!((s - p.p).abs() < 1e-7 && (p.u[4] - t0).abs() < 1e-7);
        assert!(
            p.u[2].abs() < 1e-8 && p.u[3].abs() < 1e-8,
            "w = 0 on the cycle"
        );
        let exact = [
            C64::new((-2.0 * p.p * t0).exp(), 0.0),
            C64::new(-((p.p - tp.mu_pd) * t0).exp(), 0.0),
            C64::new(-(-t0).exp(), 0.0),
        ];
        assert!(
            multiplier_error(&p.multipliers, &exact) < 1e-6,
            "{:?}",
            p.multipliers
        );
    }
    let pd = special(&b, SpecialKind::PeriodDoubling);
    assert_eq!(pd.len(), 1);
    let s = pd[0].special.as_ref().unwrap();
    assert!(
        (s.parameter - tp.mu_pd).abs() < 1e-4,
        "PD at {}",
        s.parameter
    );
    assert!(b.points.first().unwrap().p == 0.2 && (b.points.last().unwrap().p - 0.6).abs() < 1e-12);
}

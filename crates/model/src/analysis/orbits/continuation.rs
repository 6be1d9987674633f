//! Pseudo-arclength continuation of a branch of solutions of G(u, p) = 0 (u ∈ ℝᵐ, m
//! equations, one parameter p), with step control and detection and location of the
//! special points of a branch of periodic orbits (folds, branch points, period doublings,
//! Neimark–Sacker points) from the Floquet multipliers each point carries.
//!
//! One step from an accepted point X_k = (u_k, p_k) with unit tangent τ_k (in the weighted
//! norm ‖X‖² = Σ wᵢ²Xᵢ²):
//!
//! 1. predictor X̂ = X_k + ds τ_k;
//! 2. corrector on G(X) = 0, ⟨τ_k, X − X̂⟩_W = 0 by chord iterations: the bordered matrix
//!    [G_X(X_k); τ_kᵀW²] is factorized once and reused; if the iterations stall, it is
//!    rebuilt at the current iterate (full Newton), at most twice;
//! 3. the new point's Jacobian (and Floquet multipliers) are computed once at convergence; its
//!    tangent τ solves [G_X; τ_kᵀW²] τ = [0; 1], normalized and oriented along τ_k.
//!
//! Step control: the step grows by 1.5 after an easy corrector (≤ 5 chord iterations: they
//! cost one orbit integration each, a Jacobian costs n + 1), shrinks by 0.7 after a hard one
//! (≥ 8), is halved (and the step retried) on failure or when the tangent turns
//! by more than 30°, and is capped so that |Δp| ≤ `max_parameter_step`.
//!
//! Special points are detected between consecutive points by a sign change of τ_p (fold: the
//! parameter turns back) or a change in the number of unstable multipliers, and located by
//! bracketing along the predictor segment of the step (each trial point corrected) until the
//! parameter is known to `locate_tolerance`. A fold is located on τ_p (the root of its linear
//! interpolation), its parameter from the parabola through the bracket (exact to third order);
//! a multiplier crossing by regula falsi (Illinois) on the critical multiplier's modulus minus
//! one, each trial classified by its unstable count, its parameter by interpolating that
//! modulus to 1.
//!
//! ## Requirements
//! - G is C¹ near the branch (for periodic orbits of piecewise-smooth fields: continuous
//!   fields with transversal switching, see [`crate::orbits::flow`]);
//! - the weights make the unknowns comparable (1 per typical change).
//!
//! ## Reference
//! - E. L. Allgower, K. Georg, *Introduction to Numerical Continuation Methods*, SIAM 2003,
//!   ch. 2–3 (predictor–corrector, chord steps) and §9 (detecting bifurcation points).
//! - E. J. Doedel et al., AUTO-07P manual, §10 (pseudo-arclength, step control, fold and
//!   Floquet test functions); R. Veltz, BifurcationKit.jl (`PALC`, event location).

use super::floquet::{critical_multiplier, crossing_kind, unstable_count, Crossing};
use super::OrbitError;
use crate::eigen::C64;
use nalgebra::{DMatrix, DVector};
use serde::Serialize;
use std::sync::atomic::{AtomicBool, Ordering};

/// G at a point together with its Jacobian and the stability data of the point.
#[derive(Debug, Clone)]
pub struct Linearization {
    /// G(u, p), m entries.
    pub residual: Vec<f64>,
    /// [∂G/∂u | ∂G/∂p], m × (m + 1).
    pub jacobian: DMatrix<f64>,
    /// Nontrivial Floquet multipliers (by decreasing modulus).
    pub multipliers: Vec<C64>,
}

/// A zero problem G(u, p) = 0 to continue in p.
pub trait ZeroProblem {
    /// Number of unknowns u (and of equations).
    fn dim(&self) -> usize;
    /// Weights of the unknowns u and of p in the arclength norm (1/typical change).
    fn weights(&self) -> (Vec<f64>, f64);
    /// G(u, p).
    fn residual(&mut self, u: &[f64], p: f64) -> Result<Vec<f64>, OrbitError>;
    /// G, its Jacobian and the multipliers at (u, p).
    fn linearize(&mut self, u: &[f64], p: f64) -> Result<Linearization, OrbitError>;
    /// Moves the reference of any equation that depends on the last accepted point (the
    /// phase condition of periodic orbits) to (u, p), and updates `jacobian` (a Jacobian
    /// computed before the move) accordingly.
    fn set_reference(&mut self, u: &[f64], p: f64, jacobian: Option<&mut DMatrix<f64>>);
}

/// Settings of the continuation.
#[derive(Debug, Clone)]
pub struct ContinuationSettings {
    /// First step (weighted arclength).
    pub ds_initial: f64,
    pub ds_min: f64,
    pub ds_max: f64,
    /// Largest parameter change per step.
    pub max_parameter_step: f64,
    /// The branch ends when p leaves [min, max]; the last point is placed on the bound.
    pub parameter_min: f64,
    pub parameter_max: f64,
    /// Points budget.
    pub max_points: usize,
    /// Corrector convergence: weighted norm of the Newton step, relative to the weighted norm
    /// of the point (or absolute below 1).
    pub newton_tolerance: f64,
    /// Chord iterations per Jacobian.
    pub max_chord_iterations: usize,
    /// Special points are located to this parameter accuracy.
    pub locate_tolerance: f64,
    /// Detect and locate special points (false: the points carry their multipliers only).
    pub locate: bool,
}

/// What a special point is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SpecialKind {
    /// The branch's origin on an equilibrium.
    Hopf,
    /// Fold (limit point) of cycles: the parameter turns back, a multiplier crosses +1.
    Fold,
    /// A real multiplier crosses +1 without a fold (symmetry-breaking branch point).
    BranchPoint,
    /// A real multiplier crosses −1.
    PeriodDoubling,
    /// A complex pair of multipliers crosses the unit circle (torus).
    NeimarkSacker,
}

impl SpecialKind {
    /// Short label (CSV, figure legend).
    /// The name in a figure or a sentence ("Hopf", "Neimark–Sacker").
    pub fn display_name(self) -> &'static str {
        match self {
            SpecialKind::Hopf => "Hopf",
            SpecialKind::Fold => "fold",
            SpecialKind::BranchPoint => "branch point",
            SpecialKind::PeriodDoubling => "period doubling",
            SpecialKind::NeimarkSacker => "Neimark–Sacker",
        }
    }

    pub fn label(self) -> &'static str {
        match self {
            SpecialKind::Hopf => "hopf",
            SpecialKind::Fold => "fold",
            SpecialKind::BranchPoint => "branch-point",
            SpecialKind::PeriodDoubling => "period-doubling",
            SpecialKind::NeimarkSacker => "neimark-sacker",
        }
    }
}

/// A located special point.
#[derive(Debug, Clone, Serialize)]
pub struct SpecialPoint {
    pub kind: SpecialKind,
    /// Parameter of the special point (interpolated inside the final bracket).
    pub parameter: f64,
    /// Parameters of the two corrected points bracketing it (≤ `locate_tolerance` apart, or
    /// both within it of `parameter` for a fold).
    pub bracket: (f64, f64),
    /// The multiplier that crossed (on the unstable side), if any.
    pub multiplier: Option<(f64, f64)>,
}

/// A point of the branch.
#[derive(Debug, Clone)]
pub struct BranchPoint {
    pub u: Vec<f64>,
    pub p: f64,
    /// Unit tangent (weighted norm), m + 1 entries.
    pub tangent: Vec<f64>,
    pub multipliers: Vec<C64>,
    pub unstable: usize,
    /// Set on the point inserted at a located special point.
    pub special: Option<SpecialPoint>,
    jacobian: DMatrix<f64>,
}

impl BranchPoint {
    /// Largest modulus of the nontrivial multipliers.
    pub fn largest_multiplier(&self) -> f64 {
        self.multipliers.first().map(|m| m.norm()).unwrap_or(0.0)
    }
}

/// Why a branch ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case", tag = "reason", content = "detail")]
pub enum EndReason {
    /// The parameter reached the end of its range.
    ParameterRange,
    /// The points budget was used up.
    MaxPoints,
    /// The corrector failed even with the smallest step.
    StepTooSmall(String),
    /// The observer stopped the branch (amplitude bound, return to an equilibrium, ...).
    Stopped(String),
    /// Ctrl-C.
    Interrupted,
    /// The branch could not start: no orbit was found near its starting point.
    NoFirstOrbit(String),
}

impl std::fmt::Display for EndReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            EndReason::ParameterRange => write!(f, "end of the wind-speed range"),
            EndReason::MaxPoints => write!(f, "points budget used up"),
            EndReason::StepTooSmall(why) => write!(f, "step too small ({why})"),
            EndReason::Stopped(why) => write!(f, "stopped: {why}"),
            EndReason::Interrupted => write!(f, "interrupted"),
            EndReason::NoFirstOrbit(why) => write!(f, "no first orbit ({why})"),
        }
    }
}

/// A computed branch.
#[derive(Debug, Clone)]
pub struct Branch {
    pub points: Vec<BranchPoint>,
    pub end: EndReason,
    /// Jacobian evaluations (for shooting: variational integrations).
    pub linearizations: usize,
    /// Residual evaluations (plain integrations).
    pub residuals: usize,
}

/// How to start a branch.
#[derive(Debug, Clone)]
pub enum Start {
    /// From a predictor (u, p) + ds·direction with the arclength constraint along `direction`
    /// (e.g. an equilibrium at a Hopf point and the critical eigenvector); the Jacobian is
    /// evaluated at the predictor.
    Predictor {
        u: Vec<f64>,
        p: f64,
        direction: Vec<f64>,
        ds: f64,
    },
    /// From an approximate solution at fixed p (e.g. the end of a time simulation); the branch
    /// is then continued towards increasing p if `increasing`, else decreasing.
    Guess {
        u: Vec<f64>,
        p: f64,
        increasing: bool,
    },
}

/// Observer decision after each accepted point.
pub enum BranchControl {
    Continue,
    Stop(String),
}

/// Where a located special point sits relative to the step it was found in.
enum Located {
    Start,
    Inside,
    End,
}

/// Corrector failure (step to be retried smaller).
#[derive(Debug)]
struct Failure(String);

/// The continuation machinery bound to a problem.
pub struct Continuation<'a, P: ZeroProblem> {
    problem: &'a mut P,
    settings: ContinuationSettings,
    w: Vec<f64>,
    linearizations: usize,
    residuals: usize,
}

impl<'a, P: ZeroProblem> Continuation<'a, P> {
    /// Prepares a continuation of `problem`.
    pub fn new(problem: &'a mut P, settings: ContinuationSettings) -> Self {
        let (mut w, wp) = problem.weights();
        w.push(wp);
        Continuation {
            problem,
            settings,
            w,
            linearizations: 0,
            residuals: 0,
        }
    }

    /// The problem.
    pub fn problem(&mut self) -> &mut P {
        self.problem
    }

    fn m(&self) -> usize {
        self.w.len() - 1
    }

    fn norm(&self, x: &[f64]) -> f64 {
        x.iter()
            .zip(&self.w)
            .map(|(a, w)| (a * w).powi(2))
            .sum::<f64>()
            .sqrt()
    }

    fn dot(&self, a: &[f64], b: &[f64]) -> f64 {
        a.iter()
            .zip(b)
            .zip(&self.w)
            .map(|((a, b), w)| a * b * w * w)
            .sum()
    }

    fn linearize(&mut self, x: &[f64]) -> Result<Linearization, OrbitError> {
        self.linearizations += 1;
        let m = self.m();
        self.problem.linearize(&x[..m], x[m])
    }

    /// Chord/Newton corrector from `pred` on G = 0 and c·(X − pred) = 0 (c given
    /// unweighted), starting with `jacobian` (m × (m+1)).
    fn correct(
        &mut self,
        pred: &[f64],
        c: &[f64],
        jacobian: &DMatrix<f64>,
    ) -> Result<(Vec<f64>, usize), Failure> {
        let m = self.m();
        let bordered = |jac: &DMatrix<f64>| {
            let mut b = DMatrix::zeros(m + 1, m + 1);
            b.view_mut((0, 0), (m, m + 1)).copy_from(jac);
            for (j, v) in c.iter().enumerate() {
                b[(m, j)] = *v;
            }
            b.lu()
        };
        let mut lu = bordered(jacobian);
        let mut x = pred.to_vec();
        let mut previous = f64::INFINITY;
        let mut refreshes = 0;
        let mut iterations = 0;
        let max = self.settings.max_chord_iterations;
        let mut since_refresh = 0;
        loop {
            iterations += 1;
            since_refresh += 1;
            self.residuals += 1;
            let g = self
                .problem
                .residual(&x[..m], x[m])
                .map_err(|e| Failure(e.to_string()))?;
            let mut rhs = DVector::from_iterator(m + 1, g.into_iter().chain([0.0]));
            rhs[m] = c
                .iter()
                .zip(&x)
                .zip(pred)
                .map(|((c, x), p)| c * (x - p))
                .sum();
            rhs.neg_mut();
            let step = lu
                .solve(&rhs)
                .ok_or_else(|| Failure("singular bordered Jacobian".into()))?;
            let size = self.norm(step.as_slice());
            if !size.is_finite() {
                return Err(Failure("the corrector diverged".into()));
            }
            for (xi, s) in x.iter_mut().zip(step.iter()) {
                *xi += s;
            }
            if size <= self.settings.newton_tolerance * self.norm(&x).max(1.0) {
                return Ok((x, iterations));
            }
            let stalled = since_refresh >= max || (since_refresh > 1 && size > 0.5 * previous);
            previous = size;
            if stalled {
                if refreshes == 2 {
                    return Err(Failure(format!(
                        "the corrector did not converge (last step {size:.2e})"
                    )));
                }
                refreshes += 1;
                since_refresh = 0;
                previous = f64::INFINITY;
                let lin = self.linearize(&x).map_err(|e| Failure(e.to_string()))?;
                lu = bordered(&lin.jacobian);
            }
        }
    }

    /// Unit tangent at a point with Jacobian `jac`, oriented along `along`.
    fn tangent(&self, jac: &DMatrix<f64>, along: &[f64]) -> Result<Vec<f64>, Failure> {
        let m = self.m();
        let mut b = DMatrix::zeros(m + 1, m + 1);
        b.view_mut((0, 0), (m, m + 1)).copy_from(jac);
        for j in 0..=m {
            b[(m, j)] = along[j] * self.w[j] * self.w[j];
        }
        let mut rhs = DVector::zeros(m + 1);
        rhs[m] = 1.0;
        let t = b
            .lu()
            .solve(&rhs)
            .ok_or_else(|| Failure("singular tangent system".into()))?;
        let norm = self.norm(t.as_slice());
        if !(norm.is_finite() && norm > 0.0) {
            return Err(Failure("degenerate tangent".into()));
        }
        let mut t: Vec<f64> = t.iter().map(|v| v / norm).collect();
        if self.dot(&t, along) < 0.0 {
            t.iter_mut().for_each(|v| *v = -*v);
        }
        Ok(t)
    }

    /// Corrects from `from` along its tangent with step `ds` and returns the new point.
    fn step_from(&mut self, from: &BranchPoint, ds: f64) -> Result<(BranchPoint, usize), Failure> {
        let mut x0: Vec<f64> = from.u.clone();
        x0.push(from.p);
        let pred: Vec<f64> = x0
            .iter()
            .zip(&from.tangent)
            .map(|(x, t)| x + ds * t)
            .collect();
        let c: Vec<f64> = from
            .tangent
            .iter()
            .zip(&self.w)
            .map(|(t, w)| t * w * w)
            .collect();
        let (x, iterations) = self.correct(&pred, &c, &from.jacobian)?;
        self.finish_point(x, &from.tangent, iterations)
    }

    /// Linearizes at a corrected point and builds the point (its tangent oriented along
    /// `along`); moves the problem's reference to it.
    fn finish_point(
        &mut self,
        x: Vec<f64>,
        along: &[f64],
        iterations: usize,
    ) -> Result<(BranchPoint, usize), Failure> {
        let m = self.m();
        let lin = self.linearize(&x).map_err(|e| Failure(e.to_string()))?;
        let tangent = self.tangent(&lin.jacobian, along)?;
        let mut point = BranchPoint {
            u: x[..m].to_vec(),
            p: x[m],
            tangent,
            unstable: unstable_count(&lin.multipliers),
            multipliers: lin.multipliers,
            special: None,
            jacobian: lin.jacobian,
        };
        self.problem
            .set_reference(&point.u, point.p, Some(&mut point.jacobian));
        Ok((point, iterations))
    }

    /// Corrects an approximate solution at fixed p.
    fn solve_fixed(&mut self, guess: &[f64], along: &[f64]) -> Result<BranchPoint, Failure> {
        let m = self.m();
        let lin = self.linearize(guess).map_err(|e| Failure(e.to_string()))?;
        let mut c = vec![0.0; m + 1];
        c[m] = 1.0;
        let (x, it) = self.correct(guess, &c, &lin.jacobian)?;
        Ok(self.finish_point(x, along, it)?.0)
    }

    /// The first point of a branch. A predictor whose corrector fails is retried with
    /// steps 4 and 16 times shorter (closer to the start, where the linear direction is
    /// better: a hysteretic device yielding at millimetres bends the branch within its first
    /// step), and the shortest step's failure is reported.
    fn first_point(&mut self, start: &Start) -> Result<BranchPoint, Failure> {
        let Start::Predictor { ds, .. } = start else {
            return self.first_point_once(start, 1.0);
        };
        let mut failure = None;
        for shrink in [1.0, 0.25, 0.0625] {
            if shrink * ds < self.settings.ds_min {
                break;
            }
            match self.first_point_once(start, shrink) {
                Ok(p) => return Ok(p),
                Err(f) => failure = Some(f),
            }
        }
        Err(failure.unwrap_or_else(|| Failure("the first step is below ds_min".into())))
    }

    /// One attempt at the first point, the predictor step scaled by `shrink`.
    fn first_point_once(&mut self, start: &Start, shrink: f64) -> Result<BranchPoint, Failure> {
        let m = self.m();
        match start {
            Start::Predictor {
                u,
                p,
                direction,
                ds,
            } => {
                let ds = shrink * ds;
                let norm = self.norm(direction);
                let dir: Vec<f64> = direction.iter().map(|d| d / norm).collect();
                let mut pred: Vec<f64> = u.clone();
                pred.push(*p);
                for (x, d) in pred.iter_mut().zip(&dir) {
                    *x += ds * d;
                }
                self.problem.set_reference(&pred[..m], pred[m], None);
                let lin = self.linearize(&pred).map_err(|e| Failure(e.to_string()))?;
                let c: Vec<f64> = dir.iter().zip(&self.w).map(|(d, w)| d * w * w).collect();
                let (x, it) = self.correct(&pred, &c, &lin.jacobian)?;
                // Orient the first tangent away from the start (along the predictor).
                Ok(self.finish_point(x, &dir, it)?.0)
            }
            Start::Guess { u, p, increasing } => {
                let mut x = u.clone();
                x.push(*p);
                self.problem.set_reference(u, *p, None);
                let mut along = vec![0.0; m + 1];
                along[m] = if *increasing { 1.0 } else { -1.0 } / self.w[m];
                self.solve_fixed(&x, &along)
            }
        }
    }

    /// A step of arclength `ds` from `last` whose tangent turns by at most 30°.
    fn step_turning_little(
        &mut self,
        last: &BranchPoint,
        ds: f64,
    ) -> Result<(BranchPoint, usize), Failure> {
        match self.step_from(last, ds) {
            Ok((p, it)) if self.dot(&p.tangent, &last.tangent) >= 30f64.to_radians().cos() => {
                Ok((p, it))
            }
            Ok(_) => Err(Failure("the tangent turned by more than 30°".into())),
            Err(f) => Err(f),
        }
    }

    /// The point on the parameter bound `bound` between `last` and `point` (beyond it), solved
    /// at fixed parameter from the linear interpolation.
    fn land_on_bound(
        &mut self,
        last: &BranchPoint,
        point: &BranchPoint,
        bound: f64,
    ) -> Result<BranchPoint, EndReason> {
        self.problem.set_reference(&last.u, last.p, None);
        let frac = (bound - last.p) / (point.p - last.p);
        let mut guess: Vec<f64> = last
            .u
            .iter()
            .zip(&point.u)
            .map(|(a, b)| a + frac * (b - a))
            .collect();
        guess.push(bound);
        self.solve_fixed(&guess, &last.tangent).map_err(|f| {
            EndReason::StepTooSmall(format!(
                "cannot place the last point on the range bound {bound}: {}",
                f.0
            ))
        })
    }

    /// Continues a branch from `start`. `observe` sees every accepted point (special points
    /// included) and may stop the branch; `interrupt` (Ctrl-C) ends it with the points so far.
    pub fn run(
        &mut self,
        start: &Start,
        interrupt: Option<&AtomicBool>,
        mut observe: impl FnMut(&mut P, &BranchPoint) -> BranchControl,
    ) -> Result<Branch, OrbitError> {
        let s = self.settings.clone();
        let first = self
            .first_point(start)
            .map_err(|f| OrbitError::Solver(format!("no first orbit: {}", f.0)))?;
        let mut points = vec![first];
        let mut end = None;
        if let BranchControl::Stop(r) = observe(self.problem, &points[0]) {
            end = Some(EndReason::Stopped(r));
        }
        let mut ds = s.ds_initial;
        while end.is_none() {
            if interrupt.is_some_and(|f| f.load(Ordering::Relaxed)) {
                end = Some(EndReason::Interrupted);
                break;
            }
            if points.len() >= s.max_points {
                end = Some(EndReason::MaxPoints);
                break;
            }
            let last = points.last().expect("at least one point").clone();
            let m = self.m();
            let tp = last.tangent[m].abs();
            if tp > 0.0 {
                ds = ds.min(s.max_parameter_step / tp);
            }
            ds = ds.clamp(s.ds_min, s.ds_max);
            let (mut point, iterations) = match self.step_turning_little(&last, ds) {
                Ok(v) => v,
                Err(f) => {
                    if ds <= s.ds_min * (1.0 + 1e-12) {
                        end = Some(EndReason::StepTooSmall(f.0));
                        break;
                    }
                    ds = (0.5 * ds).max(s.ds_min);
                    // The failed step may have moved the reference: put it back.
                    self.problem.set_reference(&last.u, last.p, None);
                    continue;
                }
            };
            // Leaving the range: land the last point on the bound.
            let beyond = if point.p > s.parameter_max {
                Some(s.parameter_max)
            } else if point.p < s.parameter_min {
                Some(s.parameter_min)
            } else {
                None
            };
            if let Some(bound) = beyond {
                match self.land_on_bound(&last, &point, bound) {
                    Ok(p) => point = p,
                    Err(why) => {
                        end = Some(why);
                        break;
                    }
                }
            }
            // Special points between `last` and `point` (the located point may be either end).
            let located = if s.locate {
                self.locate(&last, &point, ds)
            } else {
                None
            };
            if let Some((at, sp)) = located {
                self.problem.set_reference(&point.u, point.p, None);
                match at {
                    Located::Start => {
                        points.last_mut().expect("last").special = sp.special;
                    }
                    Located::End => point.special = sp.special,
                    Located::Inside => {
                        let stop = observe(self.problem, &sp);
                        points.push(sp);
                        if let BranchControl::Stop(r) = stop {
                            end = Some(EndReason::Stopped(r));
                            break;
                        }
                    }
                }
            }
            let stop = observe(self.problem, &point);
            points.push(point);
            if let BranchControl::Stop(r) = stop {
                end = Some(EndReason::Stopped(r));
                break;
            }
            if beyond.is_some() {
                end = Some(EndReason::ParameterRange);
                break;
            }
            ds = adapted_step(ds, iterations);
        }
        Ok(Branch {
            points,
            end: end.unwrap_or(EndReason::ParameterRange),
            linearizations: self.linearizations,
            residuals: self.residuals,
        })
    }

    /// The solution at parameter `p` between two consecutive branch points `a` and `b`
    /// (Newton at fixed p from their linear interpolation).
    pub fn solve_between(
        &mut self,
        a: &BranchPoint,
        b: &BranchPoint,
        p: f64,
    ) -> Result<BranchPoint, OrbitError> {
        self.problem.set_reference(&a.u, a.p, None);
        let frac = if b.p != a.p {
            (p - a.p) / (b.p - a.p)
        } else {
            0.0
        };
        let mut guess: Vec<f64> =
            a.u.iter()
                .zip(&b.u)
                .map(|(x, y)| x + frac * (y - x))
                .collect();
        guess.push(p);
        self.solve_fixed(&guess, &a.tangent).map_err(|f| {
            OrbitError::Solver(format!("no orbit at the requested parameter: {}", f.0))
        })
    }

    /// Jacobian evaluations and residual evaluations so far.
    pub fn counts(&self) -> (usize, usize) {
        (self.linearizations, self.residuals)
    }

    /// Locates a special point between two consecutive points, if any; returns the corrected
    /// point at it (marked). Leaves the problem's reference at `from`.
    fn locate(
        &mut self,
        from: &BranchPoint,
        to: &BranchPoint,
        ds: f64,
    ) -> Option<(Located, BranchPoint)> {
        let m = self.m();
        // A fold turns the parameter back and moves one real multiplier through +1: a sign
        // change of τ_p without a change of the unstable count is noise of a nearly vertical
        // tangent (next to a Hopf point, τ_p ∝ amplitude) and is ignored.
        let fold =
            from.tangent[m] * to.tangent[m] < 0.0 && from.unstable.abs_diff(to.unstable) == 1;
        let crossing = from.unstable != to.unstable;
        if !fold && !crossing {
            return None;
        }
        let tol = self.settings.locate_tolerance;
        // Bracketing on the step length s ∈ (0, ds) along from's predictor.
        let (mut lo, mut hi) = ((0.0, from.clone()), (ds, to.clone()));
        let side = |p: &BranchPoint| -> bool {
            if fold {
                p.tangent[m] * from.tangent[m] > 0.0
            } else {
                p.unstable == from.unstable
            }
        };
        let fold_estimate = |a: &(f64, BranchPoint), b: &(f64, BranchPoint)| fold_estimate(m, a, b);
        // Multiplier crossings: regula falsi (Illinois) on ψ = |μ_c| − 1 of the tracked
        // critical multiplier; the side of a trial point is decided by its unstable count.
        let crit0 = critical_multiplier(&from.multipliers, &to.multipliers);
        let psi = |p: &BranchPoint, near: Option<C64>| -> Option<(f64, C64)> {
            let c = near?;
            p.multipliers
                .iter()
                .min_by(|a, b| (*a - c).norm().total_cmp(&(*b - c).norm()))
                .map(|m| (m.norm() - 1.0, *m))
        };
        let mut psi_lo = psi(from, crit0);
        let mut psi_hi = psi(to, crit0);
        let mut kept: (u8, u8) = (0, 0);
        for _ in 0..40 {
            let converged = if fold {
                let (_, pf) = fold_estimate(&lo, &hi);
                (lo.1.p - pf).abs() < tol && (hi.1.p - pf).abs() < tol
            } else {
                (hi.1.p - lo.1.p).abs() < tol
            };
            if converged || hi.0 - lo.0 < 1e-9 * ds {
                break;
            }
            let width = hi.0 - lo.0;
            let s = if fold {
                fold_estimate(&lo, &hi).0
            } else {
                match (psi_lo, psi_hi) {
                    (Some((a, _)), Some((b, _))) if a * b < 0.0 => lo.0 + width * a / (a - b),
                    _ => 0.5 * (lo.0 + hi.0),
                }
            };
            let s = if s.is_finite() {
                s.clamp(lo.0 + 0.05 * width, hi.0 - 0.05 * width)
            } else {
                0.5 * (lo.0 + hi.0)
            };
            self.problem.set_reference(&from.u, from.p, None);
            let Ok((trial, _)) = self.step_from(from, s) else {
                break;
            };
            let near = psi_lo.or(psi_hi).map(|(_, m)| m);
            let value = psi(&trial, near);
            if side(&trial) {
                lo = (s, trial);
                psi_lo = value;
                kept = (0, kept.1 + 1);
                if kept.1 >= 2 {
                    psi_hi = psi_hi.map(|(v, m)| (0.5 * v, m));
                }
            } else {
                hi = (s, trial);
                psi_hi = value;
                kept = (kept.0 + 1, 0);
                if kept.0 >= 2 {
                    psi_lo = psi_lo.map(|(v, m)| (0.5 * v, m));
                }
            }
        }
        self.problem.set_reference(&from.u, from.p, None);
        let critical = critical_multiplier(&lo.1.multipliers, &hi.1.multipliers);
        let (kind, parameter) = if fold {
            (SpecialKind::Fold, fold_estimate(&lo, &hi).1)
        } else {
            crossing_at(&lo.1, &hi.1, critical)
        };
        let (s, mut point) = if (lo.1.p - parameter).abs() <= (hi.1.p - parameter).abs() {
            (lo.0, lo.1.clone())
        } else {
            (hi.0, hi.1.clone())
        };
        let at = if s == 0.0 {
            Located::Start
        } else if s == ds {
            Located::End
        } else {
            Located::Inside
        };
        point.special = Some(SpecialPoint {
            kind,
            parameter,
            bracket: (lo.1.p, hi.1.p),
            multiplier: critical.map(|c| (c.re, c.im)),
        });
        Some((at, point))
    }
}

/// A fold between two points at step lengths a.0 < b.0: τ_p linear in s between them, its
/// root s_f, and p(s_f) from ∫τ_p ds.
fn fold_estimate(m: usize, a: &(f64, BranchPoint), b: &(f64, BranchPoint)) -> (f64, f64) {
    let (ta, tb) = (a.1.tangent[m], b.1.tangent[m]);
    let sf = a.0 + ta * (b.0 - a.0) / (ta - tb);
    (sf, a.1.p + 0.5 * ta * (sf - a.0))
}

/// The kind of a multiplier crossing between `before` and `after` (from the critical
/// multiplier: +1 a branch point, −1 a period doubling, a complex pair a Neimark–Sacker
/// point) and its parameter, where the critical multiplier's modulus, interpolated between
/// the two points, is 1.
fn crossing_at(
    before: &BranchPoint,
    after: &BranchPoint,
    critical: Option<C64>,
) -> (SpecialKind, f64) {
    let kind = match critical.map(crossing_kind) {
        Some(Crossing::PlusOne) | None => SpecialKind::BranchPoint,
        Some(Crossing::MinusOne) => SpecialKind::PeriodDoubling,
        Some(Crossing::ComplexPair) => SpecialKind::NeimarkSacker,
    };
    // The multiplier nearest to the critical one in the complex plane on each side.
    let modulus = |set: &[C64]| -> Option<f64> {
        let c = critical?;
        set.iter()
            .min_by(|a, b| (*a - c).norm().total_cmp(&(*b - c).norm()))
            .map(|m| m.norm())
    };
    let p = match (modulus(&before.multipliers), modulus(&after.multipliers)) {
        (Some(a), Some(b)) if (b - a).abs() > 0.0 => {
            let f = ((1.0 - a) / (b - a)).clamp(0.0, 1.0);
            before.p + f * (after.p - before.p)
        }
        _ => 0.5 * (before.p + after.p),
    };
    (kind, p)
}

/// The next arclength step after a corrector that took `iterations` Newton iterations: longer
/// after ≤ 5, shorter after ≥ 8.
fn adapted_step(ds: f64, iterations: usize) -> f64 {
    if iterations <= 5 {
        1.5 * ds
    } else if iterations >= 8 {
        0.7 * ds
    } else {
        ds
    }
}

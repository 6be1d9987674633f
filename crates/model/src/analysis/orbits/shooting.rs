//! The periodic-orbit formulation: single shooting. A periodic orbit of ẋ = f(x, U) is a zero
//! of
//!
//! ```text
//! G(x₀, T; U) = [ φ(x₀, T; U) − x₀ ;  ⟨r, x₀ − x̃⟩ ]       (n + 1 equations, n + 1 unknowns)
//! ```
//!
//! with the phase condition a Poincaré section through the reference point x̃ (the last
//! accepted orbit) orthogonal to the flow there: r = W²f(x̃)/‖W f(x̃)‖ (W the weights). Its
//! Jacobian,
//!
//! ```text
//! [ M − I   f(φ(x₀,T))   ∂φ/∂U ]
//! [  rᵀ         0          0   ]
//! ```
//!
//! comes from one integration of the variational equations ([`super::flow`]); M is the
//! monodromy matrix, whose nontrivial eigenvalues are the Floquet multipliers.
//!
//! Why shooting and not collocation: (1) the Bouc–Wen devices make the field piecewise
//! smooth; shooting integrates it with the simulator's own Dormand–Prince scheme, which lands
//! its steps on the switching events, whereas collocation polynomials lose their order across
//! the kinks unless the mesh is adapted to every event of every device (up to 4 × 30 per
//! period); (2) the bridge's multipliers stay moderate (lightly damped structure, no fast
//! unstable modes), so the monodromy over one period is well conditioned and multiple shooting
//! is not needed; (3) the unknowns are n + 1 (≤ 123 at N = 8 with 30 hysteretic devices)
//! instead of n·m·(mesh points), and the same integrator gives the transients that seed and
//! check the orbits.
//!
//! ## Requirements
//! - the orbit crosses the section transversally (f(x̃) ≠ 0: not at an equilibrium);
//! - the field is C¹ along the orbit, or continuous with transversal switching (identity
//!   saltation, see [`super::flow`]).
//!
//! ## Reference
//! - R. Seydel, *Practical Bifurcation and Stability Analysis*, 3rd ed., Springer 2010, §7.3
//!   (shooting for periodic orbits, the phase condition, the monodromy matrix).
//! - Yu. A. Kuznetsov, *Elements of Applied Bifurcation Theory*, 3rd ed., §10.3.

use super::continuation::{Linearization, ZeroProblem};
use super::flow::{flow, FlowResult, FlowSettings};
use super::vector_field::VectorField;
use super::{floquet, OrbitError};
use nalgebra::DMatrix;

/// Single shooting for the periodic orbits of a vector field.
pub struct Shooting<F: VectorField> {
    field: F,
    settings: FlowSettings,
    /// 1/scale of each state component.
    weights: Vec<f64>,
    /// 1/scale of the period.
    period_weight: f64,
    reference: Vec<f64>,
    phase: Vec<f64>,
    scratch: Vec<f64>,
    counters: Counters,
    /// Variational right-hand sides after which every linearization is refused (None: no
    /// limit), so that a branch's work is bounded inside a point's corrector too.
    work_budget: Option<u64>,
}

/// Work done by the shooting problem: integrations of the orbit alone and of the variational
/// equations, with their steps and right-hand-side evaluations (load-independent cost).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct Counters {
    pub orbit_integrations: u64,
    pub orbit_steps: u64,
    pub orbit_rhs_evaluations: u64,
    pub variational_integrations: u64,
    pub variational_steps: u64,
    /// Evaluations of the variational right-hand side (each: f, ∂f/∂x and a matrix product).
    pub variational_rhs_evaluations: u64,
}

impl Counters {
    /// The sum of two counters.
    pub fn plus(&self, o: &Counters) -> Counters {
        Counters {
            orbit_integrations: self.orbit_integrations + o.orbit_integrations,
            orbit_steps: self.orbit_steps + o.orbit_steps,
            orbit_rhs_evaluations: self.orbit_rhs_evaluations + o.orbit_rhs_evaluations,
            variational_integrations: self.variational_integrations + o.variational_integrations,
            variational_steps: self.variational_steps + o.variational_steps,
            variational_rhs_evaluations: self.variational_rhs_evaluations
                + o.variational_rhs_evaluations,
        }
    }

    fn add(&mut self, stats: &crate::integrate::Stats, variational: bool) {
        let steps = stats.accepted_steps + stats.rejected_steps;
        if variational {
            self.variational_integrations += 1;
            self.variational_steps += steps;
            self.variational_rhs_evaluations += stats.rhs_evaluations;
        } else {
            self.orbit_integrations += 1;
            self.orbit_steps += steps;
            self.orbit_rhs_evaluations += stats.rhs_evaluations;
        }
    }
}

impl<F: VectorField> Shooting<F> {
    /// Shooting for `field` with integration `settings`; `period_scale` is a typical change of
    /// the period (for the arclength norm).
    pub fn new(field: F, settings: FlowSettings, period_scale: f64) -> Self {
        let n = field.dim();
        let weights = field.scales().iter().map(|s| 1.0 / s).collect();
        Shooting {
            field,
            settings,
            weights,
            period_weight: 1.0 / period_scale,
            reference: vec![0.0; n],
            phase: vec![0.0; n],
            scratch: vec![0.0; n],
            counters: Counters::default(),
            work_budget: None,
        }
    }

    /// Refuses every linearization (monodromy) once `budget` variational right-hand sides
    /// have been evaluated: the corrector then fails and the branch ends where it is.
    pub fn with_work_budget(mut self, budget: u64) -> Self {
        self.work_budget = Some(budget);
        self
    }

    /// Work done so far.
    pub fn counters(&self) -> Counters {
        self.counters
    }

    /// The vector field.
    pub fn field(&mut self) -> &mut F {
        &mut self.field
    }

    /// The integration settings.
    pub fn settings(&self) -> &FlowSettings {
        &self.settings
    }

    fn at_parameter(&mut self, p: f64) {
        if self.field.parameter() != p {
            self.field.set_parameter(p);
        }
    }

    /// Integrates one period from `u` = (x₀, T) at parameter p, calling `sample(t, x)` at
    /// `samples_per_step` points per step (see [`flow`]).
    pub fn sample_orbit(
        &mut self,
        u: &[f64],
        p: f64,
        samples_per_step: usize,
        sample: impl FnMut(f64, &[f64]),
    ) -> Result<FlowResult, OrbitError> {
        let n = self.field.dim();
        self.at_parameter(p);
        let r = flow(
            &mut self.field,
            &u[..n],
            u[n],
            &self.settings,
            false,
            samples_per_step,
            sample,
        )?;
        self.counters.add(&r.stats, false);
        Ok(r)
    }

    /// A corrector step that sends the period T to zero or below (a Newton step far outside
    /// its basin, e.g. at a non-smooth hysteretic onset) is refused in those words.
    fn check_period(&self, period: f64) -> Result<(), OrbitError> {
        if period.is_finite() && period > 0.0 {
            return Ok(());
        }
        Err(OrbitError::Solver(format!(
            "the corrector sent the period to {period:.3e} (nondimensional; it must stay > 0): \
             no periodic orbit near this guess"
        )))
    }

    fn phase_residual(&self, x: &[f64]) -> f64 {
        self.phase
            .iter()
            .zip(x.iter().zip(&self.reference))
            .map(|(r, (x, x0))| r * (x - x0))
            .sum()
    }
}

impl<F: VectorField> ZeroProblem for Shooting<F> {
    fn dim(&self) -> usize {
        self.field.dim() + 1
    }

    fn weights(&self) -> (Vec<f64>, f64) {
        let mut w = self.weights.clone();
        w.push(self.period_weight);
        (w, 1.0 / self.field.parameter_scale())
    }

    fn residual(&mut self, u: &[f64], p: f64) -> Result<Vec<f64>, OrbitError> {
        let n = self.field.dim();
        self.check_period(u[n])?;
        let r = self.sample_orbit(u, p, 0, |_, _| {})?;
        let mut g: Vec<f64> = r.end.iter().zip(&u[..n]).map(|(a, b)| a - b).collect();
        g.push(self.phase_residual(&u[..n]));
        Ok(g)
    }

    fn linearize(&mut self, u: &[f64], p: f64) -> Result<Linearization, OrbitError> {
        let n = self.field.dim();
        self.check_period(u[n])?;
        if let Some(budget) = self.work_budget {
            let spent = self.counters.variational_rhs_evaluations;
            if spent > budget {
                return Err(OrbitError::Solver(format!(
                    "work budget: {spent} variational right-hand sides > {budget} (--max-work)"
                )));
            }
        }
        self.at_parameter(p);
        let r = flow(
            &mut self.field,
            &u[..n],
            u[n],
            &self.settings,
            true,
            0,
            |_, _| {},
        )?;
        self.counters.add(&r.stats, true);
        let sens = r.sensitivity.expect("requested");
        let mut jac = DMatrix::zeros(n + 1, n + 2);
        let mut mono = sens.state;
        jac.view_mut((0, 0), (n, n)).copy_from(&mono);
        for i in 0..n {
            jac[(i, i)] -= 1.0;
        }
        self.field.rhs_at(&r.end, &mut self.scratch);
        for i in 0..n {
            jac[(i, n)] = self.scratch[i];
            jac[(i, n + 1)] = sens.parameter[i];
            jac[(n, i)] = self.phase[i];
        }
        let mut residual: Vec<f64> = r.end.iter().zip(&u[..n]).map(|(a, b)| a - b).collect();
        residual.push(self.phase_residual(&u[..n]));
        // Multipliers: the flow direction at x₀.
        self.field.rhs_at(&u[..n], &mut self.scratch);
        let multipliers =
            floquet::nontrivial_multipliers(&mono, &self.scratch).map_err(OrbitError::Solver)?;
        mono.fill(0.0);
        Ok(Linearization {
            residual,
            jacobian: jac,
            multipliers,
        })
    }

    fn set_reference(&mut self, u: &[f64], p: f64, jacobian: Option<&mut DMatrix<f64>>) {
        let n = self.field.dim();
        self.at_parameter(p);
        self.reference.copy_from_slice(&u[..n]);
        self.field.rhs_at(&u[..n], &mut self.scratch);
        let norm = self
            .scratch
            .iter()
            .zip(&self.weights)
            .map(|(f, w)| (f * w).powi(2))
            .sum::<f64>()
            .sqrt();
        for i in 0..n {
            let w2 = self.weights[i] * self.weights[i];
            self.phase[i] = if norm > 0.0 {
                w2 * self.scratch[i] / norm
            } else {
                0.0
            };
        }
        if let Some(jac) = jacobian {
            for i in 0..n {
                jac[(n, i)] = self.phase[i];
            }
            jac[(n, n)] = 0.0;
            jac[(n, n + 1)] = 0.0;
        }
    }
}

//! The flow φ(x₀, t; U) of a [`VectorField`] and, on request, its derivatives from the
//! variational equations
//!
//! ```text
//! ẋ = f(x, U),   Ṡ = ∂f/∂x(x, U) · S + [0 | ∂f/∂U],   S(0) = [I | 0]   (n × (n+1))
//! ```
//!
//! integrated together with the same adaptive Dormand–Prince 5(4) as the simulator
//! ([`crate::integrate`]), with error control on x only, so that the steps (and the switching
//! events they land on) are those of the plain flow. At the end S = [∂φ/∂x₀ | ∂φ/∂U]; over one
//! period ∂φ/∂x₀ is the monodromy matrix.
//!
//! Switching events: the field's switching hooks are called on the state part. Because the
//! Bouc–Wen field is continuous across its switching surfaces (MODEL.md §7: ż ∝ ẏ and |z|ⁿ
//! with n ≥ 1 vanish on ẏ = 0 and z = 0), the saltation matrix
//! I + (f⁺ − f⁻)∇hᵀ/(∇h·f⁻) is the identity: S passes an event unchanged, and only the
//! Jacobian of the new regime is used after it. `tests/continuation.rs` checks the resulting
//! monodromy against finite differences of the flow across events.
//!
//! ## Requirements
//! - the field's Jacobian linearizes the regime its right-hand side uses (frozen signs);
//! - switching surfaces are crossed transversally (no sliding, no grazing).
//!
//! ## Reference
//! - E. Hairer, S. P. Nørsett, G. Wanner, *Solving ODEs I*, 2nd ed., §I.14 (variational
//!   equations, internal numerical differentiation) and §II.6 (dense output);
//! - R. I. Leine, H. Nijmeijer, *Dynamics and Bifurcations of Non-smooth Mechanical Systems*,
//!   Springer 2004, §3.4 (saltation matrices; the identity for continuous fields).

use super::vector_field::{ProductWorkspace, VectorField};
use super::OrbitError;
use crate::integrate::{integrate, OdeSystem, Settings, Stats, StepControl, StepView, Stop};
use nalgebra::{DMatrix, DVector};

/// Integration settings of the flow (in the field's own time unit).
#[derive(Debug, Clone)]
pub struct FlowSettings {
    pub rtol: f64,
    /// Absolute tolerance per state component.
    pub atol: Vec<f64>,
    /// Smallest step allowed.
    pub h_min: f64,
    /// Step budget per integration.
    pub max_steps: u64,
}

/// Derivatives of the flow at the end of an integration.
#[derive(Debug, Clone)]
pub struct Sensitivity {
    /// ∂φ/∂x₀ (n × n): over one period, the monodromy matrix.
    pub state: DMatrix<f64>,
    /// ∂φ/∂U (n).
    pub parameter: DVector<f64>,
}

/// Result of one integration of the flow.
#[derive(Debug, Clone)]
pub struct FlowResult {
    /// φ(x₀, t).
    pub end: Vec<f64>,
    pub sensitivity: Option<Sensitivity>,
    pub stats: Stats,
}

/// The plain flow as an [`OdeSystem`].
struct Plain<'a, F: VectorField>(&'a mut F);

impl<F: VectorField> OdeSystem for Plain<'_, F> {
    fn dim(&self) -> usize {
        self.0.dim()
    }
    #[inline]
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        self.0.rhs(y, dy)
    }
    fn locate_switch(&mut self, step: &StepView) -> Option<(f64, usize)> {
        self.0.locate_switch(step)
    }
    fn after_step(&mut self, y: &mut [f64], switched: Option<usize>) -> bool {
        self.0.after_step(y, switched)
    }
}

/// State and sensitivities [x, vec(S)] (S column-major, n × (n+1)) as an [`OdeSystem`].
struct Variational<'a, F: VectorField> {
    field: &'a mut F,
    n: usize,
    work: ProductWorkspace,
}

impl<F: VectorField> OdeSystem for Variational<'_, F> {
    fn dim(&self) -> usize {
        self.n + self.n * (self.n + 1)
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        let n = self.n;
        let (x, s) = y.split_at(n);
        let (dx, ds) = dy.split_at_mut(n);
        self.field.rhs(x, dx);
        self.field.jacobian_product(x, s, ds, &mut self.work);
    }
    fn locate_switch(&mut self, step: &StepView) -> Option<(f64, usize)> {
        self.field.locate_switch(step)
    }
    fn after_step(&mut self, y: &mut [f64], switched: Option<usize>) -> bool {
        self.field.after_step(&y[..self.n], switched)
    }
}

/// Integrates the flow of `field` from `x0` over `duration` (> 0), with the variational
/// equations if `sensitivity`. `sample(t, x)` is called at `samples_per_step` evenly spaced
/// times of every accepted step (dense output; the step's start included) and at the end, in
/// time order — for amplitudes along an orbit. The field's switching regimes are reset first.
pub fn flow<F: VectorField>(
    field: &mut F,
    x0: &[f64],
    duration: f64,
    settings: &FlowSettings,
    sensitivity: bool,
    samples_per_step: usize,
    mut sample: impl FnMut(f64, &[f64]),
) -> Result<FlowResult, OrbitError> {
    let n = field.dim();
    assert_eq!(x0.len(), n, "state dimension");
    if !(duration.is_finite() && duration > 0.0) {
        return Err(OrbitError::Solver(format!(
            "the integration time must be > 0 (got {duration})"
        )));
    }
    field.reset_regimes();
    let ode = Settings {
        rtol: settings.rtol,
        atol: settings.atol.clone(),
        controlled: n,
        h_min: settings.h_min,
        h_max: duration,
        max_steps: settings.max_steps,
        h_initial: 0.0,
    };
    let mut buffer = vec![0.0; n];
    let reached = std::cell::Cell::new(0.0);
    let mut observer = |v: &StepView| -> StepControl {
        reached.set(v.t_new);
        if samples_per_step > 0 {
            for k in 0..samples_per_step {
                let t = v.t_old + (v.t_new - v.t_old) * k as f64 / samples_per_step as f64;
                for (i, b) in buffer.iter_mut().enumerate() {
                    *b = v.interpolate(i, t);
                }
                sample(t, &buffer);
            }
        }
        if v.y_new[..n].iter().any(|a| !a.is_finite()) {
            return StepControl::Stop("the state became non-finite".into());
        }
        StepControl::Continue
    };
    let (end, sens, (stats, stop)) = if sensitivity {
        let mut y = vec![0.0; n + n * (n + 1)];
        y[..n].copy_from_slice(x0);
        for i in 0..n {
            y[n + i * n + i] = 1.0;
        }
        let work = ProductWorkspace::new(field);
        let mut sys = Variational { field, n, work };
        let out = integrate(&mut sys, 0.0, &mut y, duration, &ode, &mut observer);
        let s = DMatrix::from_column_slice(n, n + 1, &y[n..]);
        let sens = Sensitivity {
            state: s.columns(0, n).into_owned(),
            parameter: s.column(n).into_owned(),
        };
        (y[..n].to_vec(), Some(sens), out)
    } else {
        let mut y = x0.to_vec();
        let out = integrate(
            &mut Plain(field),
            0.0,
            &mut y,
            duration,
            &ode,
            &mut observer,
        );
        (y, None, out)
    };
    if let Some(stop) = stop {
        let (time, reason) = match stop {
            Stop::Observer(r) => (reached.get(), r),
            Stop::StepTooSmall { t, h } => (t, format!("step size {h:.3e} below the floor")),
            Stop::StepBudget { t } => (t, "step budget exhausted".into()),
            Stop::NonFinite { t } => (t, "the error estimate became non-finite".into()),
        };
        return Err(OrbitError::Integration { time, reason });
    }
    if samples_per_step > 0 {
        sample(duration, &end);
    }
    Ok(FlowResult {
        end,
        sensitivity: sens,
        stats,
    })
}

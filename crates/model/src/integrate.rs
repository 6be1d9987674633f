//! Adaptive Dormand–Prince 5(4) integrator with dense output (Hairer, Nørsett & Wanner,
//! *Solving ODEs I*, §II.4–II.6: the DOPRI5 tableau, PI step-size control, and the
//! 4th-order continuous extension of `contd5`).
//!
//! Written here rather than taken from a crate because the simulation needs control that the
//! libraries do not give together: error control on a prefix of the state (running integrals
//! are carried but not controlled), a per-component absolute tolerance, a step-size floor and
//! a step budget that end in a clear error, an observer on every accepted step that can stop
//! the run (divergence, Ctrl-C), and exact dense output at arbitrary sample times.

/// Butcher tableau of DOPRI5.
mod tableau {
    pub const C2: f64 = 1.0 / 5.0;
    pub const C3: f64 = 3.0 / 10.0;
    pub const C4: f64 = 4.0 / 5.0;
    pub const C5: f64 = 8.0 / 9.0;
    pub const A21: f64 = 1.0 / 5.0;
    pub const A31: f64 = 3.0 / 40.0;
    pub const A32: f64 = 9.0 / 40.0;
    pub const A41: f64 = 44.0 / 45.0;
    pub const A42: f64 = -56.0 / 15.0;
    pub const A43: f64 = 32.0 / 9.0;
    pub const A51: f64 = 19372.0 / 6561.0;
    pub const A52: f64 = -25360.0 / 2187.0;
    pub const A53: f64 = 64448.0 / 6561.0;
    pub const A54: f64 = -212.0 / 729.0;
    pub const A61: f64 = 9017.0 / 3168.0;
    pub const A62: f64 = -355.0 / 33.0;
    pub const A63: f64 = 46732.0 / 5247.0;
    pub const A64: f64 = 49.0 / 176.0;
    pub const A65: f64 = -5103.0 / 18656.0;
    pub const A71: f64 = 35.0 / 384.0;
    pub const A73: f64 = 500.0 / 1113.0;
    pub const A74: f64 = 125.0 / 192.0;
    pub const A75: f64 = -2187.0 / 6784.0;
    pub const A76: f64 = 11.0 / 84.0;
    pub const E1: f64 = 71.0 / 57600.0;
    pub const E3: f64 = -71.0 / 16695.0;
    pub const E4: f64 = 71.0 / 1920.0;
    pub const E5: f64 = -17253.0 / 339200.0;
    pub const E6: f64 = 22.0 / 525.0;
    pub const E7: f64 = -1.0 / 40.0;
    pub const D1: f64 = -12715105075.0 / 11282082432.0;
    pub const D3: f64 = 87487479700.0 / 32700410799.0;
    pub const D4: f64 = -10690763975.0 / 1880347072.0;
    pub const D5: f64 = 701980252875.0 / 199316789632.0;
    pub const D6: f64 = -1453857185.0 / 822651844.0;
    pub const D7: f64 = 69997945.0 / 29380423.0;
}
use tableau::*;

/// A first-order system dy/dt = f(t, y).
pub trait OdeSystem {
    /// State dimension.
    fn dim(&self) -> usize;
    /// Writes f(t, y) into `dy`.
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]);
    /// For a switched system whose right-hand side is smooth inside a frozen regime: the
    /// earliest time in (t_old, t_new) of an accepted trial step at which a switching function
    /// changes sign, with an identifier. The integrator then shortens the step to land on it.
    fn locate_switch(&self, _step: &StepView) -> Option<(f64, usize)> {
        None
    }
    /// Called after each accepted step: `switched` is the switch the step landed on (to be
    /// applied); returns whether the regime changed (the FSAL derivative is then recomputed).
    fn after_step(&mut self, _y: &[f64], _switched: Option<usize>) -> bool {
        false
    }
}

/// Integration settings (in the system's own time unit).
#[derive(Debug, Clone)]
pub struct Settings {
    pub rtol: f64,
    /// Absolute tolerance per controlled component.
    pub atol: Vec<f64>,
    /// The first `controlled` components enter the error norm; the rest are carried along.
    pub controlled: usize,
    /// Smallest step allowed.
    pub h_min: f64,
    /// Largest step allowed.
    pub h_max: f64,
    /// Step budget (accepted + rejected).
    pub max_steps: u64,
    /// First trial step (0 = automatic).
    pub h_initial: f64,
}

/// Counters of a run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct Stats {
    pub accepted_steps: u64,
    pub rejected_steps: u64,
    pub rhs_evaluations: u64,
    /// Steps ended early on a regime switch (counted in `accepted_steps`).
    pub switch_landings: u64,
}

/// Why a run ended early.
#[derive(Debug, Clone, PartialEq)]
pub enum Stop {
    /// The observer asked to stop (divergence, interruption); carries its reason.
    Observer(String),
    /// The step size fell below `h_min` at time t.
    StepTooSmall { t: f64, h: f64 },
    /// The step budget was exhausted at time t.
    StepBudget { t: f64 },
    /// The error estimate was not finite (blow-up) at time t.
    NonFinite { t: f64 },
}

/// The accepted step handed to the observer, with dense output over [t_old, t_new].
pub struct StepView<'a> {
    pub t_old: f64,
    pub t_new: f64,
    /// Length of the step the dense output was built for (≥ t_new − t_old).
    h: f64,
    pub y_new: &'a [f64],
    cont: &'a [Vec<f64>; 5],
}

impl StepView<'_> {
    /// Dense output of component `i` at time t ∈ [t_old, t_new].
    #[inline]
    pub fn interpolate(&self, i: usize, t: f64) -> f64 {
        let s = if self.h != 0.0 {
            (t - self.t_old) / self.h
        } else {
            1.0
        };
        let s1 = 1.0 - s;
        let c = self.cont;
        c[0][i] + s * (c[1][i] + s1 * (c[2][i] + s * (c[3][i] + s1 * c[4][i])))
    }
    /// Dense output of all components into `out`.
    pub fn interpolate_all(&self, t: f64, out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.interpolate(i, t);
        }
    }
}

/// Observer decision after each accepted step.
pub enum Control {
    Continue,
    Stop(String),
}

/// Integrates from (t0, y) to t_end; `y` holds the final state. The observer sees every
/// accepted step. Returns the counters and, if the run ended early, why.
pub fn integrate<S: OdeSystem>(
    system: &mut S,
    t0: f64,
    y: &mut [f64],
    t_end: f64,
    settings: &Settings,
    mut observer: impl FnMut(&StepView) -> Control,
) -> (Stats, Option<Stop>) {
    let n = system.dim();
    assert_eq!(y.len(), n, "state dimension");
    let mut k: [Vec<f64>; 7] = std::array::from_fn(|_| vec![0.0; n]);
    let mut y_stage = vec![0.0; n];
    let mut y_new = vec![0.0; n];
    let mut cont: [Vec<f64>; 5] = std::array::from_fn(|_| vec![0.0; n]);
    let mut stats = Stats::default();
    let mut t = t0;
    system.rhs(t, y, &mut k[0]);
    stats.rhs_evaluations += 1;
    let mut h = if settings.h_initial > 0.0 {
        settings.h_initial
    } else {
        let (k0, k1) = k.split_at_mut(1);
        initial_step(
            system,
            t,
            y,
            &k0[0],
            settings,
            &mut y_stage,
            &mut k1[0],
            &mut stats,
        )
    };
    h = h.min(settings.h_max).max(settings.h_min);
    let (beta, expo1, safe, facc1, facc2) = (0.04, 0.2 - 0.04 * 0.75, 0.9, 1.0 / 0.2, 1.0 / 10.0);
    let mut facold: f64 = 1e-4;
    let mut last_rejected = false;
    if system.after_step(y, None) {
        system.rhs(t, y, &mut k[0]);
        stats.rhs_evaluations += 1;
    }
    loop {
        if t >= t_end {
            return (stats, None);
        }
        if stats.accepted_steps + stats.rejected_steps >= settings.max_steps {
            return (stats, Some(Stop::StepBudget { t }));
        }
        let last = t + h >= t_end;
        if last {
            h = t_end - t;
        }
        // Stages.
        let [k1, k2, k3, k4, k5, k6, k7] = &mut k;
        for i in 0..n {
            y_stage[i] = y[i] + h * A21 * k1[i];
        }
        system.rhs(t + C2 * h, &y_stage, k2);
        for i in 0..n {
            y_stage[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
        }
        system.rhs(t + C3 * h, &y_stage, k3);
        for i in 0..n {
            y_stage[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        }
        system.rhs(t + C4 * h, &y_stage, k4);
        for i in 0..n {
            y_stage[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        }
        system.rhs(t + C5 * h, &y_stage, k5);
        for i in 0..n {
            y_stage[i] =
                y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        }
        system.rhs(t + h, &y_stage, k6);
        for i in 0..n {
            y_new[i] =
                y[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
        }
        system.rhs(t + h, &y_new, k7);
        stats.rhs_evaluations += 6;
        // Error estimate (RMS over the controlled components).
        let mut err = 0.0;
        for i in 0..settings.controlled {
            let e =
                h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            let sc = settings.atol[i] + settings.rtol * y[i].abs().max(y_new[i].abs());
            err += (e / sc) * (e / sc);
        }
        err = (err / settings.controlled.max(1) as f64).sqrt();
        if !err.is_finite() {
            return (stats, Some(Stop::NonFinite { t }));
        }
        let fac11 = err.powf(expo1);
        let fac = (fac11 / facold.powf(beta) / safe).clamp(facc2, facc1);
        let mut h_new = h / fac;
        if err <= 1.0 {
            // Dense output coefficients (contd5).
            for i in 0..n {
                let ydiff = y_new[i] - y[i];
                let bspl = h * k1[i] - ydiff;
                cont[0][i] = y[i];
                cont[1][i] = ydiff;
                cont[2][i] = bspl;
                cont[3][i] = ydiff - h * k7[i] - bspl;
                cont[4][i] = h
                    * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
            }
            let t_trial = if last { t_end } else { t + h };
            let trial = StepView {
                t_old: t,
                t_new: t_trial,
                h,
                y_new: &y_new,
                cont: &cont,
            };
            if let Some((ts, which)) = system.locate_switch(&trial) {
                if ts > t && ts < t_trial {
                    // A switch inside the step: the frozen regime is right on [t, ts], so the
                    // step's dense output is accurate there. Accept the step up to ts from it,
                    // apply the switch and restart (one extra evaluation, no step thrown away).
                    trial.interpolate_all(ts, &mut y_stage);
                    stats.switch_landings += 1;
                    facold = err.max(1e-4);
                    stats.accepted_steps += 1;
                    let t_old = t;
                    t = ts;
                    y.copy_from_slice(&y_stage);
                    system.after_step(y, Some(which));
                    system.rhs(t, y, k1);
                    stats.rhs_evaluations += 1;
                    let view = StepView {
                        t_old,
                        t_new: t,
                        h,
                        y_new: y,
                        cont: &cont,
                    };
                    if let Control::Stop(reason) = observer(&view) {
                        return (stats, Some(Stop::Observer(reason)));
                    }
                    last_rejected = false;
                    h = h_new.min(settings.h_max);
                    if h < settings.h_min {
                        return (stats, Some(Stop::StepTooSmall { t, h }));
                    }
                    continue;
                }
            }
            facold = err.max(1e-4);
            stats.accepted_steps += 1;
            let t_old = t;
            t = t_trial;
            y.copy_from_slice(&y_new);
            std::mem::swap(k1, k7); // FSAL
            if system.after_step(y, None) {
                system.rhs(t, y, k1);
                stats.rhs_evaluations += 1;
            }
            let view = StepView {
                t_old,
                t_new: t,
                h: t - t_old,
                y_new: y,
                cont: &cont,
            };
            if let Control::Stop(reason) = observer(&view) {
                return (stats, Some(Stop::Observer(reason)));
            }
            if last_rejected {
                h_new = h_new.min(h);
            }
            last_rejected = false;
        } else {
            h_new = h / (fac11 / safe).min(facc1);
            stats.rejected_steps += 1;
            last_rejected = true;
        }
        h = h_new.min(settings.h_max);
        if h < settings.h_min {
            return (stats, Some(Stop::StepTooSmall { t, h }));
        }
    }
}

/// Hairer's starting-step heuristic (`hinit`).
#[allow(clippy::too_many_arguments)]
fn initial_step<S: OdeSystem>(
    system: &mut S,
    t: f64,
    y: &[f64],
    f0: &[f64],
    s: &Settings,
    y1: &mut [f64],
    f1: &mut [f64],
    stats: &mut Stats,
) -> f64 {
    let m = s.controlled.max(1);
    let norm = |v: &[f64]| -> f64 {
        let mut acc = 0.0;
        for i in 0..s.controlled {
            let sc = s.atol[i] + s.rtol * y[i].abs();
            acc += (v[i] / sc).powi(2);
        }
        (acc / m as f64).sqrt()
    };
    let (d0, d1) = (norm(y), norm(f0));
    let h0 = if d0 < 1e-10 || d1 < 1e-10 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    let h0 = h0.min(s.h_max);
    for i in 0..y.len() {
        y1[i] = y[i] + h0 * f0[i];
    }
    system.rhs(t + h0, y1, f1);
    stats.rhs_evaluations += 1;
    let diff: Vec<f64> = f1.iter().zip(f0).map(|(a, b)| a - b).collect();
    let d2 = norm(&diff) / h0;
    let h1 = if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(0.2)
    };
    (100.0 * h0).min(h1).min(s.h_max)
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Oscillator {
        w: f64,
        z: f64,
    }
    impl OdeSystem for Oscillator {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
            dy[0] = y[1];
            dy[1] = -self.w * self.w * y[0] - 2.0 * self.z * self.w * y[1];
        }
    }

    fn settings(rtol: f64) -> Settings {
        Settings {
            rtol,
            atol: vec![rtol * 1e-3; 2],
            controlled: 2,
            h_min: 1e-12,
            h_max: 1.0,
            max_steps: 1_000_000,
            h_initial: 0.0,
        }
    }

    /// Damped oscillator: final state and dense output match the closed form
    /// x(t) = e^{−ζωt}(cos ω_d t + ζω/ω_d sin ω_d t).
    #[test]
    fn damped_oscillator_closed_form() {
        let (w, z) = (2.0f64, 0.05f64);
        let wd = w * (1.0 - z * z).sqrt();
        let exact = |t: f64| (-z * w * t).exp() * ((wd * t).cos() + z * w / wd * (wd * t).sin());
        let mut sys = Oscillator { w, z };
        let mut y = [1.0, 0.0];
        let mut max_dense_err = 0.0f64;
        let (stats, stop) = integrate(&mut sys, 0.0, &mut y, 20.0, &settings(1e-10), |v| {
            let tm = 0.5 * (v.t_old + v.t_new);
            max_dense_err = max_dense_err.max((v.interpolate(0, tm) - exact(tm)).abs());
            Control::Continue
        });
        assert!(stop.is_none());
        assert!((y[0] - exact(20.0)).abs() < 1e-8, "{}", y[0] - exact(20.0));
        assert!(max_dense_err < 1e-7, "dense output error {max_dense_err}");
        assert_eq!(
            stats.rhs_evaluations,
            1 + 1 + 6 * (stats.accepted_steps + stats.rejected_steps)
        );
    }

    /// The step budget ends the run with a clear reason.
    #[test]
    fn step_budget_is_reported() {
        let mut sys = Oscillator { w: 2.0, z: 0.0 };
        let mut y = [1.0, 0.0];
        let mut s = settings(1e-12);
        s.max_steps = 10;
        let (_, stop) = integrate(&mut sys, 0.0, &mut y, 100.0, &s, |_| Control::Continue);
        assert!(matches!(stop, Some(Stop::StepBudget { .. })));
    }
}

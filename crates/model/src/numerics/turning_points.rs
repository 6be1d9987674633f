//! Turning points of a scalar output of the state inside an integration step: the zeros of its
//! rate on the step's dense output. The LCO amplitudes (maxima of |u(l/4)|, |θ(l/4)|), the device
//! strokes and the traveled distance D = ∫|u̇(l/4)| dt, which is the total variation of u(l/4)
//! (MODEL.md §8), are taken from the step ends *and* these points, so that they do not depend on
//! where the integrator's steps happen to end (DOP853's steps are about 4× longer than DOPRI5's):
//! the values are those of the computed solution, accurate to its tolerance.

use crate::integrate::StepView;

/// Most subintervals of a step searched for a sign change of the rate: at most one turning
/// point is found in each (the steps are short against the periods of the outputs).
pub const MAX_SUBINTERVALS: usize = 4;

/// A scalar output g = Σ_k w_k y_{value+k} of the state, whose rate is ġ = Σ_k w_k y_{rate+k}.
#[derive(Debug, Clone, Copy)]
pub struct Output<'a> {
    pub value: usize,
    pub rate: usize,
    pub weights: &'a [f64],
}

impl Output<'_> {
    /// g of a state.
    #[inline]
    pub fn of(&self, y: &[f64]) -> f64 {
        let y = &y[self.value..self.value + self.weights.len()];
        self.weights.iter().zip(y).map(|(w, y)| w * y).sum()
    }
    /// g on the dense output at t.
    #[inline]
    pub fn value_at(&self, v: &StepView, t: f64) -> f64 {
        self.combine(v, self.value, t)
    }
    /// ġ on the dense output at t.
    #[inline]
    pub fn rate_at(&self, v: &StepView, t: f64) -> f64 {
        self.combine(v, self.rate, t)
    }
    fn combine(&self, v: &StepView, first: usize, t: f64) -> f64 {
        self.weights
            .iter()
            .enumerate()
            .map(|(k, &w)| w * v.interpolate(first + k, t))
            .sum()
    }
}

/// The turning points of an output inside one step, in time order: (t, g(t)).
#[derive(Debug, Clone, Copy)]
pub struct TurningPoints {
    points: [(f64, f64); MAX_SUBINTERVALS],
    len: usize,
}

impl TurningPoints {
    /// Searches (t_old, t_new) of the step, split into `subintervals` (1 to
    /// [`MAX_SUBINTERVALS`]) equal parts: the rate at their ends on the dense output, then
    /// Illinois regula falsi on each part whose ends differ in sign, to 1e-10 of the step (g
    /// there is then accurate to the square of that).
    pub fn find(v: &StepView, output: &Output, subintervals: usize) -> TurningPoints {
        let parts = subintervals.clamp(1, MAX_SUBINTERVALS);
        let mut found = TurningPoints {
            points: [(0.0, 0.0); MAX_SUBINTERVALS],
            len: 0,
        };
        let span = v.t_new - v.t_old;
        if span <= 0.0 {
            return found;
        }
        let at = |j: usize| {
            if j == parts {
                v.t_new
            } else {
                v.t_old + span * j as f64 / parts as f64
            }
        };
        let (mut a, mut ga) = (v.t_old, output.rate_at(v, v.t_old));
        for j in 1..=parts {
            let b = at(j);
            let gb = output.rate_at(v, b);
            if ga * gb < 0.0 {
                let t = regula_falsi(|t| output.rate_at(v, t), a, b, ga, gb, 1e-10 * span);
                found.points[found.len] = (t, output.value_at(v, t));
                found.len += 1;
            } else if gb == 0.0 && j < parts {
                found.points[found.len] = (b, output.value_at(v, b));
                found.len += 1;
            }
            (a, ga) = (b, gb);
        }
        found
    }

    /// The points, in time order.
    pub fn iter(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.points[..self.len].iter().copied()
    }

    /// Total variation of g from the step start (where it is `g_old`) to t ≤ t_new (where it is
    /// `g_t`): Σ |Δg| between the turning points before t.
    pub fn variation(&self, g_old: f64, t: f64, g_t: f64) -> f64 {
        let mut last = g_old;
        let mut total = 0.0;
        for (_, g) in self.iter().take_while(|&(tp, _)| tp < t) {
            total += (g - last).abs();
            last = g;
        }
        total + (g_t - last).abs()
    }
}

/// A zero of f in (a, b), where f(a) = fa and f(b) = fb have opposite signs: Illinois regula
/// falsi, stopped when the iterate moves by less than `tol`.
fn regula_falsi(f: impl Fn(f64) -> f64, a: f64, b: f64, fa: f64, fb: f64, tol: f64) -> f64 {
    let (mut a, mut b, mut fa, mut fb) = (a, b, fa, fb);
    let mut side = 0i8;
    let mut c = a;
    for _ in 0..100 {
        let next = (a * fb - b * fa) / (fb - fa);
        let fc = f(next);
        let settled = (next - c).abs() <= tol;
        c = next;
        if fc == 0.0 || settled {
            break;
        }
        if fc * fb > 0.0 {
            (b, fb) = (c, fc);
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            (a, fa) = (c, fc);
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::{integrate_with, OdeSystem, RungeKuttaPair, Settings, StepControl};

    /// y = sin t, ẏ = cos t as a system; y's turning points are at t = π/2 + mπ.
    struct Harmonic;
    impl OdeSystem for Harmonic {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
            dy[0] = y[1];
            dy[1] = -y[0];
        }
    }

    /// On y = sin t over [0, 20] with steps of at most 1 (so, one part per step suffices):
    /// every turning point π/2 + mπ is
    /// found once, with |y| = 1 there to 1e-9, and the accumulated variation equals the exact
    /// total variation of sin over [0, 20] to 1e-8 (each method).
    #[test]
    fn finds_every_turning_point_of_a_sine() {
        let t_end = 20.0;
        let exact_variation = {
            let m = ((t_end - std::f64::consts::FRAC_PI_2) / std::f64::consts::PI).floor() as i32;
            // 1 to the first peak, 2 per half period after it, then from the last extremum
            // (−1)^m to sin t_end.
            1.0 + 2.0 * m as f64 + (t_end.sin() - (-1f64).powi(m)).abs()
        };
        for method in [RungeKuttaPair::Dopri5, RungeKuttaPair::Dop853] {
            let s = Settings {
                rtol: 1e-12,
                atol: vec![1e-14; 2],
                controlled: 2,
                h_min: 1e-9,
                h_max: 1.0,
                max_steps: 100_000,
                h_initial: 0.0,
            };
            let output = Output {
                value: 0,
                rate: 1,
                weights: &[1.0],
            };
            let mut times = Vec::new();
            let mut variation = 0.0;
            let mut y = [0.0, 1.0];
            let (_, stop) = integrate_with(method, &mut Harmonic, 0.0, &mut y, t_end, &s, |v| {
                let tp = TurningPoints::find(v, &output, 1);
                for (t, g) in tp.iter() {
                    assert!((g.abs() - 1.0).abs() < 1e-9, "{method:?}: |y| = {g} at {t}");
                    times.push(t);
                }
                variation += tp.variation(output.value_at(v, v.t_old), v.t_new, output.of(v.y_new));
                StepControl::Continue
            });
            assert!(stop.is_none());
            let expected: Vec<f64> = (0..)
                .map(|m| std::f64::consts::FRAC_PI_2 + m as f64 * std::f64::consts::PI)
                .take_while(|&t| t < t_end)
                .collect();
            assert_eq!(times.len(), expected.len(), "{method:?}: {times:?}");
            for (t, e) in times.iter().zip(&expected) {
                assert!((t - e).abs() < 1e-6, "{method:?}: {t} vs {e}");
            }
            assert!(
                (variation - exact_variation).abs() < 1e-8,
                "{method:?}: {variation} vs {exact_variation}"
            );
        }
    }
}

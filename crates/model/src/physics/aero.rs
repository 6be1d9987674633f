//! Quasi-steady nonlinear aerodynamics (MODEL.md §5, paper eqs. 2–4) and its linearization
//! about the undeformed state (MODEL.md §6).
//!
//! α_I = arctan(−(u̇ + a b θ̇)/U), α_E = θ + α_I, P = ½ρ̄U²,
//! L = P b C_L(α_E), D = P b C_D(α_E), M = P b² C_M(α_E), F₂ = L cos α_I + D sin α_I,
//! with a = 1/4 (the "b/4" term; sign convention pinned by tests).

use serde::Serialize;

/// A polynomial Σ c_k α^k in α (rad), ascending coefficients.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Polynomial {
    pub coefficients: Vec<f64>,
}

impl Polynomial {
    /// A polynomial from ascending coefficients.
    pub fn new(coefficients: Vec<f64>) -> Polynomial {
        Polynomial { coefficients }
    }
    /// Value at α (Horner).
    #[inline]
    pub fn value(&self, a: f64) -> f64 {
        self.coefficients
            .iter()
            .rev()
            .fold(0.0, |acc, &c| acc * a + c)
    }
    /// Derivative at α.
    #[inline]
    pub fn derivative(&self, a: f64) -> f64 {
        self.coefficients
            .iter()
            .enumerate()
            .skip(1)
            .rev()
            .fold(0.0, |acc, (k, &c)| acc * a + k as f64 * c)
    }
}

/// Static coefficients of the deck section.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AeroCoefficients {
    pub drag: Polynomial,
    pub lift: Polynomial,
    pub moment: Polynomial,
}

/// Linear aerodynamic derivatives about the undeformed state (MODEL.md §6), per unit P = 1
/// removed: multiply by P(U) as in [`QuasiSteady::derivatives`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AeroDerivatives {
    /// ∂F₂/∂θ.
    pub f_theta: f64,
    /// ∂F₂/∂u̇.
    pub f_u_dot: f64,
    /// ∂F₂/∂θ̇.
    pub f_theta_dot: f64,
    /// ∂M/∂θ.
    pub m_theta: f64,
    /// ∂M/∂u̇.
    pub m_u_dot: f64,
    /// ∂M/∂θ̇.
    pub m_theta_dot: f64,
}

/// The quasi-steady load model of a deck section (nondimensional).
#[derive(Debug, Clone, PartialEq)]
pub struct QuasiSteady {
    pub coefficients: AeroCoefficients,
    /// b = B/l.
    pub b: f64,
    /// ρ̄ = ρ l²/m_d.
    pub rho_bar: f64,
    /// Lever arm of the pitch-rate term, a·b (MODEL.md §5: b/4).
    pub pitch_arm: f64,
    // Coefficients pre-multiplied for the hot path: (b C_D), (b C_L), (b² C_M).
    drag_b: Vec<f64>,
    lift_b: Vec<f64>,
    moment_b2: Vec<f64>,
}

impl QuasiSteady {
    /// A load model; `lever_fraction` is a in α_I = arctan(−(u̇ + a b θ̇)/U).
    pub fn new(coefficients: AeroCoefficients, b: f64, rho_bar: f64, lever_fraction: f64) -> Self {
        let scale = |p: &Polynomial, s: f64| p.coefficients.iter().map(|c| c * s).collect();
        QuasiSteady {
            drag_b: scale(&coefficients.drag, b),
            lift_b: scale(&coefficients.lift, b),
            moment_b2: scale(&coefficients.moment, b * b),
            coefficients,
            b,
            rho_bar,
            pitch_arm: lever_fraction * b,
        }
    }

    /// Dynamic pressure P = ½ρ̄U².
    #[inline]
    pub fn pressure(&self, speed: f64) -> f64 {
        0.5 * self.rho_bar * speed * speed
    }

    /// Vertical force F₂ and moment M per unit span at one section, given P, U and the local
    /// u̇, θ, θ̇ (MODEL.md §5). `speed` must be > 0.
    #[inline(always)]
    pub fn section_loads(
        &self,
        pressure: f64,
        speed: f64,
        u_dot: f64,
        theta: f64,
        theta_dot: f64,
    ) -> (f64, f64) {
        let ratio = -(u_dot + self.pitch_arm * theta_dot) / speed;
        let alpha_i = ratio.atan();
        let alpha_e = theta + alpha_i;
        // cos(arctan r) = 1/√(1+r²), sin(arctan r) = r/√(1+r²).
        let inv = 1.0 / (1.0 + ratio * ratio).sqrt();
        let (cos_i, sin_i) = (inv, ratio * inv);
        let horner = |c: &[f64]| c.iter().rev().fold(0.0, |acc, &k| acc * alpha_e + k);
        let lift = horner(&self.lift_b);
        let drag = horner(&self.drag_b);
        let moment = horner(&self.moment_b2);
        (pressure * (lift * cos_i + drag * sin_i), pressure * moment)
    }

    /// Linear buffeting derivatives at wind speed U > 0 (MODEL.md §9.5): the loads of a gust
    /// u (along-wind) and w (vertical) about the undeformed state, [∂F₂/∂u, ∂F₂/∂w, ∂M/∂u,
    /// ∂M/∂w] = [2P b C_L(0)/U, P b (C_L'(0) + C_D(0))/U, 2P b² C_M(0)/U, P b² C_M'(0)/U].
    pub fn buffeting_derivatives(&self, speed: f64) -> [f64; 4] {
        if speed <= 0.0 {
            return [0.0; 4];
        }
        let p = self.pressure(speed);
        let c = &self.coefficients;
        let b = self.b;
        [
            2.0 * p * b * c.lift.value(0.0) / speed,
            p * b * (c.lift.derivative(0.0) + c.drag.value(0.0)) / speed,
            2.0 * p * b * b * c.moment.value(0.0) / speed,
            p * b * b * c.moment.derivative(0.0) / speed,
        ]
    }

    /// Linear derivatives at wind speed U > 0 (MODEL.md §6):
    /// ∂F₂/∂θ = P b C_L', ∂F₂/∂u̇ = −P b (C_L' + C_D)/U, ∂F₂/∂θ̇ = −P b (C_L' + C_D) a b/U,
    /// ∂M/∂θ = P b² C_M', ∂M/∂u̇ = −P b² C_M'/U, ∂M/∂θ̇ = −P b² C_M' a b/U.
    pub fn derivatives(&self, speed: f64) -> AeroDerivatives {
        if speed <= 0.0 {
            return AeroDerivatives::default();
        }
        let p = self.pressure(speed);
        let cl1 = self.coefficients.lift.derivative(0.0);
        let cd0 = self.coefficients.drag.value(0.0);
        let cm1 = self.coefficients.moment.derivative(0.0);
        let b = self.b;
        AeroDerivatives {
            f_theta: p * b * cl1,
            f_u_dot: -p * b * (cl1 + cd0) / speed,
            f_theta_dot: -p * b * (cl1 + cd0) * self.pitch_arm / speed,
            m_theta: p * b * b * cm1,
            m_u_dot: -p * b * b * cm1 / speed,
            m_theta_dot: -p * b * b * cm1 * self.pitch_arm / speed,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn runyang() -> AeroCoefficients {
        AeroCoefficients {
            drag: Polynomial::new(vec![0.041, 0.131, 3.962, -1.258, -11.399]),
            lift: Polynomial::new(vec![0.005, 6.097, -0.209, -64.819, -6.698, 284.183]),
            moment: Polynomial::new(vec![0.0119, 1.052, -0.395, -14.668, 2.248, 75.832]),
        }
    }

    #[test]
    fn polynomial_value_and_derivative() {
        let p = Polynomial::new(vec![1.0, -2.0, 3.0]);
        assert_eq!(p.value(2.0), 1.0 - 4.0 + 12.0);
        assert_eq!(p.derivative(2.0), -2.0 + 12.0);
    }

    /// The linear derivatives equal finite differences of the nonlinear section loads
    /// (MODEL.md §6 is the linearization of §5 about the undeformed state).
    #[test]
    fn derivatives_match_finite_differences() {
        let q = QuasiSteady::new(runyang(), 35.9 / 1490.0, 147.9, 0.25);
        let u = 16.6;
        let p = q.pressure(u);
        let d = q.derivatives(u);
        let h = 1e-7;
        let fd = |f: &dyn Fn(f64) -> (f64, f64)| {
            let (a, b) = (f(h), f(-h));
            ((a.0 - b.0) / (2.0 * h), (a.1 - b.1) / (2.0 * h))
        };
        let (ft, mt) = fd(&|x| q.section_loads(p, u, 0.0, x, 0.0));
        let (fu, mu) = fd(&|x| q.section_loads(p, u, x, 0.0, 0.0));
        let (fr, mr) = fd(&|x| q.section_loads(p, u, 0.0, 0.0, x));
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-6 * b.abs().max(1e-9);
        assert!(close(ft, d.f_theta) && close(mt, d.m_theta));
        assert!(close(fu, d.f_u_dot) && close(mu, d.m_u_dot));
        assert!(close(fr, d.f_theta_dot) && close(mr, d.m_theta_dot));
    }

    /// MODEL.md §5: with the Runyang coefficients C_D > 0 within ±20° and C_L saturates near
    /// +0.8 (paper Fig. 1).
    #[test]
    fn runyang_coefficients_shape() {
        let c = runyang();
        let deg = std::f64::consts::PI / 180.0;
        for a in -20i32..=20 {
            assert!(c.drag.value(a as f64 * deg) > 0.0, "C_D({a}°) ≤ 0");
        }
        // The saturation of C_L: a local maximum of 0.778940 at 11.944° (the MODEL.md §5
        // polynomial evaluated independently on a 0.001° grid, Python), and −0.964012 at −20°.
        let (arg, max) = (0..=15_000)
            .map(|i| {
                let a = i as f64 * 1e-3;
                (a, c.lift.value(a * deg))
            })
            .fold((0.0, f64::MIN), |b, p| if p.1 > b.1 { p } else { b });
        assert!((max - 0.778940).abs() < 1e-5, "C_L max {max}");
        assert!((arg - 11.944).abs() < 0.01, "C_L max at {arg}°");
        let at_minus_20 = c.lift.value(-20.0 * deg);
        assert!((at_minus_20 + 0.964012).abs() < 1e-5, "{at_minus_20}");
    }
}

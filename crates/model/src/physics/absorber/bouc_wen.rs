//! Hysteretic TMD: the Bouc–Wen law modified to harden (MODEL.md §7, paper section 3).
//!
//! f = c ẏ + k_b y + k_3 y³ + z,  ż = [(k_a − k_b) − (γ_h + β_h sgn(ẏ z)) |z|^n] ẏ.
//!
//! Physical parametrization (all validated in [`crate::design`]):
//! k_a = μ ω_t² (initial tangent, set by the tuning frequency), k_b = r_k k_a with
//! 0 ≤ r_k < 1, yield displacement y_y > 0 so that z saturates at z_max = (k_a − k_b) y_y,
//! loop shape r_β = β_h/(β_h + γ_h) ∈ [0.5, 1] (β_h ≥ |γ_h|, β_h + γ_h > 0: the admissibility
//! conditions that make the loop dissipative and bounded), cubic hardening k_3 = h k_a / y_y²
//! with h ≥ 0, exponent n ≥ 1, viscous ratio ζ_t (c = 2μζ_tω_t). Then
//! β_h + γ_h = (k_a − k_b)/z_max^n and the rate is written without overflow as
//! ż = (k_a − k_b) ẏ [1 − (r_β sgn(ẏ z) + 1 − r_β) |z/z_max|^n].
//!
//! Two formulations are offered to the simulator: z as a state integrated with the rate above
//! ([`RestoringLaw::evaluate_in_regime`]), or z as a function of the stroke on the current branch
//! between velocity reversals ([`BoucWen::branch_z`], rate-independent; see
//! [`super::hysteresis_branch`]), which is not stiff however small y_y is.

use super::hysteresis_branch::BranchCurves;
use super::{sign, Regime, RestoringLaw};
use std::sync::Arc;

/// Modified Bouc–Wen law (nondimensional).
#[derive(Debug, Clone, PartialEq)]
pub struct BoucWen {
    /// Initial tangent stiffness k_a.
    pub initial_stiffness: f64,
    /// Post-yield stiffness k_b.
    pub post_yield_stiffness: f64,
    /// Cubic hardening k_3.
    pub cubic_stiffness: f64,
    /// Viscous damping c.
    pub damping: f64,
    /// Saturation force z_max = (k_a − k_b) y_y.
    pub z_max: f64,
    /// r_β = β_h/(β_h + γ_h).
    pub loop_shape: f64,
    /// Exponent n ≥ 1.
    pub exponent: f64,
    integer_exponent: Option<i32>,
    /// Loading and unloading curves s(τ) of the rate-independent form.
    curves: Arc<BranchCurves>,
    /// y_y = z_max/(k_a − k_b).
    yield_displacement: f64,
}

/// The branch a device is on, in the rate-independent formulation: z is a function of the
/// stroke y between velocity reversals (MODEL.md §7; [`super::hysteresis_branch`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BranchState {
    /// Direction of motion sgn ẏ on the branch; 0 before it is known (then z is continued
    /// with the initial tangent k_a − k_b).
    pub sigma_y: f64,
    /// Sign of z on the branch (|z| = s z_max).
    pub sigma_z: f64,
    /// Whether |z| grows along the branch (sgn ẏ = sgn z).
    pub loading: bool,
    /// Stroke and hysteretic force where the branch starts.
    pub y_anchor: f64,
    pub z_anchor: f64,
    /// Branch coordinate of the start: L⁻¹(s) when loading, U⁻¹(s) when unloading.
    pub tau_anchor: f64,
}

impl BranchState {
    /// A device at rest with z = 0 and an unknown direction.
    pub fn at_rest(y: f64) -> BranchState {
        BranchState::unknown(y, 0.0)
    }
    /// A device at stroke y and hysteretic force z whose direction of motion is not yet known.
    pub fn unknown(y: f64, z: f64) -> BranchState {
        BranchState {
            sigma_y: 0.0,
            sigma_z: sign(z),
            loading: true,
            y_anchor: y,
            z_anchor: z,
            tau_anchor: 0.0,
        }
    }
}

/// Physical parameters of a hysteretic device (already nondimensional lengths and rates).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoucWenParameters {
    /// Device mass ratio μ.
    pub mu: f64,
    /// Nondimensional tuning circular frequency ω_t.
    pub omega_t: f64,
    /// Viscous damping ratio ζ_t.
    pub damping_ratio: f64,
    /// k_b/k_a ∈ [0, 1).
    pub post_yield_stiffness_ratio: f64,
    /// Yield displacement y_y/l > 0.
    pub yield_displacement: f64,
    /// β_h/(β_h+γ_h) ∈ [0.5, 1].
    pub loop_shape: f64,
    /// h = k_3 y_y²/k_a ≥ 0.
    pub hardening_ratio: f64,
    /// n ≥ 1.
    pub exponent: f64,
}

impl BoucWen {
    /// Builds the law from its physical parametrization.
    pub fn new(p: BoucWenParameters) -> BoucWen {
        let ka = p.mu * p.omega_t * p.omega_t;
        let kb = p.post_yield_stiffness_ratio * ka;
        let integer_exponent = if p.exponent.fract() == 0.0 && p.exponent <= 64.0 {
            Some(p.exponent as i32)
        } else {
            None
        };
        BoucWen {
            initial_stiffness: ka,
            post_yield_stiffness: kb,
            cubic_stiffness: p.hardening_ratio * ka / (p.yield_displacement * p.yield_displacement),
            damping: 2.0 * p.mu * p.damping_ratio * p.omega_t,
            z_max: (ka - kb) * p.yield_displacement,
            loop_shape: p.loop_shape,
            exponent: p.exponent,
            integer_exponent,
            curves: Arc::new(BranchCurves::new(p.exponent, 2.0 * p.loop_shape - 1.0)),
            yield_displacement: p.yield_displacement,
        }
    }

    /// Yield displacement y_y = z_max/(k_a − k_b).
    pub fn yield_displacement(&self) -> f64 {
        self.yield_displacement
    }

    /// Restoring force f = c ẏ + k_b y + k_3 y³ + z.
    #[inline]
    pub fn force(&self, y: f64, y_dot: f64, z: f64) -> f64 {
        self.damping * y_dot + self.post_yield_stiffness * y + self.cubic_stiffness * y * y * y + z
    }

    /// z and dz/dy at stroke y on branch `b` (rate-independent form, MODEL.md §7): with the
    /// branch coordinate p = sgn(ẏ)(y − y_a)/y_y travelled from the start,
    /// z = sgn(z) z_max L(τ_a + p) when loading and sgn(z) z_max U(τ_a − p) when unloading.
    #[inline]
    pub fn branch_z(&self, b: &BranchState, y: f64) -> (f64, f64) {
        let kh = self.initial_stiffness - self.post_yield_stiffness;
        if b.sigma_y == 0.0 {
            return (b.z_anchor + kh * (y - b.y_anchor), kh);
        }
        let p = b.sigma_y * (y - b.y_anchor) / self.yield_displacement;
        let (s, ds) = if b.loading {
            self.curves.loading(b.tau_anchor + p)
        } else if b.tau_anchor - p >= 0.0 || !self.smooth_zero_crossing() {
            self.curves.unloading(b.tau_anchor - p)
        } else {
            // Past the zero crossing of z the branch reloads with the other sign of z.
            let (s, ds) = self.curves.loading(p - b.tau_anchor);
            (-s, ds)
        };
        // dz/dy = sgn(z) z_max (±ds/dτ) sgn(ẏ)/y_y = k_h ds/dτ in both cases.
        (b.sigma_z * self.z_max * s, kh * ds)
    }

    /// The branch through (y, z) for motion in direction `sigma_y` (±1): loading if z = 0 or
    /// sgn z = sgn ẏ, unloading otherwise.
    pub fn branch_through(&self, y: f64, z: f64, sigma_y: f64) -> BranchState {
        let s = (z.abs() / self.z_max).min(1.0);
        let sigma_z = if z == 0.0 { sigma_y } else { sign(z) };
        let loading = sigma_z == sigma_y;
        BranchState {
            sigma_y,
            sigma_z,
            loading,
            y_anchor: y,
            z_anchor: z,
            tau_anchor: if loading {
                self.curves.loading_coordinate(s)
            } else {
                self.curves.unloading_coordinate(s)
            },
        }
    }

    /// Whether z(y) is smooth enough where it crosses zero for the integrator to step across
    /// it: for n > 1 the unloading and reloading curves agree there in slope and curvature
    /// (U'' = L'' = 0 at s = 0), so an unloading branch simply continues into the reloading
    /// one; for n = 1 the curvature jumps (U'' = a, L'' = −1 at s = 0) and the steps land on
    /// the crossing (measured: 2.3× fewer evaluations for the H paper design at 65 m/s with
    /// landing, 1.2–1.5× fewer without it for n = 2, 3).
    pub fn smooth_zero_crossing(&self) -> bool {
        self.exponent > 1.0
    }

    /// On an unloading branch of a law with n = 1, the stroke at which z reaches 0 (then the
    /// branch continues as loading in the same direction with the opposite sign of z); `None`
    /// for n > 1, whose unloading branch runs on through the crossing.
    pub fn zero_crossing_stroke(&self, b: &BranchState) -> Option<f64> {
        (!self.smooth_zero_crossing() && b.sigma_y != 0.0 && !b.loading)
            .then(|| b.y_anchor + b.sigma_y * b.tau_anchor * self.yield_displacement())
    }

    /// β_h and γ_h of the classical form ż = [(k_a−k_b) − (γ_h + β_h sgn(ẏz))|z|^n] ẏ.
    pub fn beta_gamma(&self) -> (f64, f64) {
        let sum =
            (self.initial_stiffness - self.post_yield_stiffness) / self.z_max.powf(self.exponent);
        (self.loop_shape * sum, (1.0 - self.loop_shape) * sum)
    }
}

impl RestoringLaw for BoucWen {
    fn name(&self) -> &'static str {
        "hysteretic"
    }
    fn has_hysteretic_state(&self) -> bool {
        true
    }
    fn linearized(&self) -> (f64, f64) {
        // At rest z ≈ (k_a − k_b) y, so the tangent stiffness is k_a.
        (self.initial_stiffness, self.damping)
    }
    #[inline]
    fn evaluate(&self, y: f64, y_dot: f64, z: f64) -> (f64, f64) {
        self.evaluate_in_regime(y, y_dot, z, [sign(y_dot), sign(z)])
    }
    fn switches(&self) -> bool {
        true
    }
    /// With σ_y = sgn ẏ and σ_z = sgn z: sgn(ẏz)|z|^n ẏ = σ_y σ_z ẏ |z|^n and, for integer n,
    /// |z|^n = (σ_z z)^n — a polynomial in the state once the signs are frozen.
    #[inline]
    fn evaluate_in_regime(&self, y: f64, y_dot: f64, z: f64, regime: Regime) -> (f64, f64) {
        let f = self.force(y, y_dot, z);
        let [sy, sz] = regime;
        let zeta = sz * z / self.z_max;
        let power = match self.integer_exponent {
            Some(1) => zeta,
            Some(2) => zeta * zeta,
            Some(n) => zeta.powi(n),
            None => zeta.abs().powf(self.exponent),
        };
        let shape = self.loop_shape * sy * sz + 1.0 - self.loop_shape;
        let z_dot =
            (self.initial_stiffness - self.post_yield_stiffness) * y_dot * (1.0 - shape * power);
        (f, z_dot)
    }
    fn as_bouc_wen(&self) -> Option<&BoucWen> {
        Some(self)
    }
    fn stored_energy(&self, y: f64, z: f64) -> f64 {
        let kh = self.initial_stiffness - self.post_yield_stiffness;
        0.5 * self.post_yield_stiffness * y * y
            + 0.25 * self.cubic_stiffness * y.powi(4)
            + if kh > 0.0 { 0.5 * z * z / kh } else { 0.0 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law() -> BoucWen {
        law_with_exponent(2.0)
    }

    fn law_with_exponent(exponent: f64) -> BoucWen {
        BoucWen::new(BoucWenParameters {
            mu: 3.3e-5,
            omega_t: 615.0,
            damping_ratio: 0.0,
            post_yield_stiffness_ratio: 0.1,
            yield_displacement: 0.2 / 1490.0,
            loop_shape: 0.75,
            hardening_ratio: 0.0,
            exponent,
        })
    }

    /// The exponent shapes the virgin loading curve (MODEL.md §7): with ds/dτ = 1 − sⁿ from
    /// s = 0, n = 1 gives s = 1 − e^{−τ} and n = 2 gives s = tanh τ (closed forms); at one
    /// yield displacement (τ = 1) z/z_max = 0.63212 and 0.76159, on the branch and as the
    /// integrated rate law gives it.
    #[test]
    fn exponent_shapes_the_loading_curve() {
        for (n, expected) in [(1.0, 1.0 - (-1.0f64).exp()), (2.0, 1.0f64.tanh())] {
            let law = law_with_exponent(n);
            let yy = law.yield_displacement();
            let b = law.branch_through(0.0, 0.0, 1.0);
            let (z, _) = law.branch_z(&b, yy);
            assert!(
                (z / law.z_max - expected).abs() < 1e-9,
                "n = {n}: {}",
                z / law.z_max
            );
            // The same from the rate law, integrated along y by RK4 (ẏ = 1).
            let (steps, mut zi) = (20_000, 0.0);
            let h = yy / steps as f64;
            let rate = |y: f64, z: f64| law.evaluate(y, 1.0, z).1;
            for k in 0..steps {
                let y = k as f64 * h;
                let k1 = rate(y, zi);
                let k2 = rate(y + h / 2.0, zi + h / 2.0 * k1);
                let k3 = rate(y + h / 2.0, zi + h / 2.0 * k2);
                let k4 = rate(y + h, zi + h * k3);
                zi += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            }
            assert!(
                (zi / law.z_max - expected).abs() < 1e-6,
                "n = {n}: {}",
                zi / law.z_max
            );
        }
    }

    /// Integrates z under an imposed stroke y = A sin(t) with small RK4 steps; returns
    /// (max |z|, ∮ z dy over the last cycle).
    fn drive(law: &BoucWen, amplitude: f64) -> (f64, f64, f64) {
        let steps = 20_000;
        let h = 2.0 * std::f64::consts::PI / steps as f64;
        let mut z = 0.0;
        let (mut zmax, mut area, mut max_linear_err) = (0.0f64, 0.0, 0.0f64);
        let kh = law.initial_stiffness - law.post_yield_stiffness;
        for cycle in 0..4 {
            for i in 0..steps {
                let t = i as f64 * h;
                let rate = |t: f64, z: f64| {
                    let yd = amplitude * t.cos();
                    law.evaluate(amplitude * t.sin(), yd, z).1
                };
                let k1 = rate(t, z);
                let k2 = rate(t + h / 2.0, z + h / 2.0 * k1);
                let k3 = rate(t + h / 2.0, z + h / 2.0 * k2);
                let k4 = rate(t + h, z + h * k3);
                let z_new = z + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
                if cycle == 3 {
                    let dy = amplitude * ((t + h).sin() - t.sin());
                    area += 0.5 * (z + z_new) * dy;
                    zmax = zmax.max(z_new.abs());
                }
                if cycle == 0 && i < steps / 4 {
                    let lin = kh * amplitude * (t + h).sin();
                    max_linear_err = max_linear_err.max((z_new - lin).abs() / (kh * amplitude));
                }
                z = z_new;
            }
        }
        (zmax, area, max_linear_err)
    }

    /// Large strokes: z saturates at z_max (MODEL.md §7) and the loop area is positive.
    #[test]
    fn saturates_at_z_max_with_positive_loop_area() {
        let law = law();
        let yy = law.z_max / (law.initial_stiffness - law.post_yield_stiffness);
        let (zmax, area, _) = drive(&law, 20.0 * yy);
        assert!(zmax <= law.z_max * (1.0 + 1e-6), "{zmax} > {}", law.z_max);
        assert!(zmax > 0.98 * law.z_max, "{zmax} vs {}", law.z_max);
        assert!(area > 0.0);
        // A nearly rigid-plastic loop: area ≈ 4 z_max A (upper bound).
        assert!(area < 4.0 * law.z_max * 20.0 * yy);
    }

    /// Tiny strokes give the linear law z ≈ (k_a − k_b) y (relative error ~ (A/y_y)^n).
    #[test]
    fn tiny_strokes_are_linear() {
        let law = law();
        let yy = law.z_max / (law.initial_stiffness - law.post_yield_stiffness);
        let (_, _, err) = drive(&law, 1e-4 * yy);
        assert!(err < 1e-6, "{err}");
    }

    /// The loop area ∮ f dy under an imposed stroke y = A sin t equals the energy dissipated
    /// over the cycle, ∫ f ẏ dt (the elastic k_b, k_3 parts return their energy), and is
    /// positive; with viscous damping and hardening included. Both integrated independently:
    /// the area by the trapezoid rule in y, the work by RK4 in t.
    #[test]
    fn loop_area_equals_dissipated_energy() {
        let mut law = law();
        law.damping = 0.02 * law.initial_stiffness;
        let yy = law.z_max / (law.initial_stiffness - law.post_yield_stiffness);
        law.cubic_stiffness = 0.05 * law.initial_stiffness / (yy * yy);
        let a = 5.0 * yy;
        let steps = 40_000;
        let h = 2.0 * std::f64::consts::PI / steps as f64;
        let rate = |t: f64, s: [f64; 2]| -> [f64; 2] {
            let (y, yd) = (a * t.sin(), a * t.cos());
            let (f, zd) = law.evaluate(y, yd, s[0]);
            [zd, f * yd]
        };
        let mut s = [0.0, 0.0];
        let (mut area, mut work0) = (0.0, 0.0);
        for cycle in 0..3 {
            if cycle == 2 {
                work0 = s[1];
            }
            for i in 0..steps {
                let t = i as f64 * h;
                let add = |s: [f64; 2], k: [f64; 2], c: f64| [s[0] + c * k[0], s[1] + c * k[1]];
                let k1 = rate(t, s);
                let k2 = rate(t + h / 2.0, add(s, k1, h / 2.0));
                let k3 = rate(t + h / 2.0, add(s, k2, h / 2.0));
                let k4 = rate(t + h, add(s, k3, h));
                let new = [
                    s[0] + h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
                    s[1] + h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
                ];
                if cycle == 2 {
                    let (y0, y1) = (a * t.sin(), a * (t + h).sin());
                    let f0 = law.evaluate(y0, a * t.cos(), s[0]).0;
                    let f1 = law.evaluate(y1, a * (t + h).cos(), new[0]).0;
                    area += 0.5 * (f0 + f1) * (y1 - y0);
                }
                s = new;
            }
        }
        let work = s[1] - work0;
        assert!(area > 0.0);
        assert!(
            (work / area - 1.0).abs() < 1e-4,
            "work {work} vs loop area {area}"
        );
    }

    /// Rate-independent form (MODEL.md §7): under an imposed stroke y = A sin t, z from the
    /// loading/unloading branches — switched at the velocity reversals t = π/2 + kπ and at the
    /// zero crossings of z — equals z integrated from its rate law by RK4 (n = 1, 2, 2.7;
    /// strokes of 0.5 and 20 yield displacements), to 1e-7 of z_max.
    #[test]
    fn branches_reproduce_the_integrated_rate_law() {
        use std::f64::consts::PI;
        for &(n, r_beta) in &[(1.0, 0.75), (2.0, 0.6), (2.7, 0.9)] {
            let p = BoucWenParameters {
                mu: 3.3e-5,
                omega_t: 615.0,
                damping_ratio: 0.0,
                post_yield_stiffness_ratio: 0.1,
                yield_displacement: 0.2 / 1490.0,
                loop_shape: r_beta,
                hardening_ratio: 0.0,
                exponent: n,
            };
            let law = BoucWen::new(p);
            let yy = law.yield_displacement();
            for amplitude in [0.5 * yy, 20.0 * yy] {
                let steps = 200_000;
                let h = 3.0 * PI / steps as f64;
                let (mut z, mut worst) = (0.0f64, 0.0f64);
                let mut branch = BranchState::at_rest(0.0);
                for i in 0..steps {
                    let t = i as f64 * h;
                    let rate = |t: f64, z: f64| {
                        law.evaluate(amplitude * t.sin(), amplitude * t.cos(), z).1
                    };
                    let k1 = rate(t, z);
                    let k2 = rate(t + h / 2.0, z + h / 2.0 * k1);
                    let k3 = rate(t + h / 2.0, z + h / 2.0 * k2);
                    let k4 = rate(t + h, z + h * k3);
                    z += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
                    let t1 = t + h;
                    let y1 = amplitude * t1.sin();
                    // Branch changes: start, velocity reversals, zero crossings of z.
                    let direction = sign(t1.cos());
                    if branch.sigma_y == 0.0 || direction != branch.sigma_y {
                        let y0 = amplitude * t.sin();
                        let z0 = law.branch_z(&branch, y0).0;
                        branch = law.branch_through(y0, z0, direction);
                    }
                    if let Some(y0) = law.zero_crossing_stroke(&branch) {
                        if branch.sigma_y * (y1 - y0) > 0.0 {
                            branch = law.branch_through(y0, 0.0, branch.sigma_y);
                        }
                    }
                    let zb = law.branch_z(&branch, y1).0;
                    worst = worst.max((zb - z).abs() / law.z_max);
                }
                assert!(
                    worst < 1e-7,
                    "n {n}, A/y_y {}: |Δz|/z_max = {worst}",
                    amplitude / yy
                );
            }
        }
    }

    /// β_h ≥ |γ_h| and β_h + γ_h > 0 for the whole loop-shape range.
    #[test]
    fn admissible_beta_gamma() {
        for r in [0.5, 0.75, 1.0] {
            let mut l = law();
            l.loop_shape = r;
            let (b, g) = l.beta_gamma();
            assert!(b >= g.abs() && b + g > 0.0);
        }
    }
}

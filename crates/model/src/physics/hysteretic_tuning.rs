//! The engineer's parametrization of a hysteretic TMD (MODEL.md §7): how a designer tunes it,
//! mapped to and from the physical parameters of the design file.
//!
//! A Bouc–Wen device is a spring k_a until it yields at y_y, then a spring k_b < k_a in
//! parallel with its viscous damper c and the cubic hardening k_3. An engineer tunes it like a
//! linear TMD that yields into its tuning: the **post-yield frequency** f_b = √(k_b/μ)/2π (the
//! linear tuning it behaves like on a large cycle), the **pre-yield to post-yield frequency
//! ratio** r = f_a/f_b = √(k_a/k_b) > 1 (how stiff, i.e. detuned, it is before it yields), the
//! **post-yield damping ratio** ζ_b = c/(2μ ω_b), the yield displacement, and the **hardening
//! stroke** y_h at which the cubic spring doubles the post-yield force (k_3 y_h³ = k_b y_h). In
//! the design file's terms (f_t = f_a, ζ_t relative to f_a, h = k_3 y_y²/k_a):
//!
//! ```text
//! f_t = r f_b,   k_b/k_a = 1/r²,   ζ_t = ζ_b / r,   h = (y_y / (r y_h))²
//! ```

use crate::design::{DesignConfig, LawConfig};
use serde::{Deserialize, Serialize};

/// Engineer parameters of a hysteretic law (the rest — y_y, loop shape, n — are the design
/// file's own).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HystereticTuning {
    /// f_b (Hz).
    pub post_yield_frequency_hz: f64,
    /// r = f_a/f_b (∞ for k_b = 0).
    pub pre_to_post_frequency_ratio: f64,
    /// ζ_b = c/(2 μ ω_b).
    pub post_yield_damping_ratio: f64,
    /// y_h (m); ∞ without hardening.
    pub hardening_stroke_m: f64,
}

impl HystereticTuning {
    /// The engineer parameters of a hysteretic law (`None` for a visco-elastic one).
    pub fn of(law: &LawConfig) -> Option<HystereticTuning> {
        let LawConfig::Hysteretic {
            tuning_frequency_hz,
            damping_ratio,
            post_yield_stiffness_ratio,
            yield_displacement_m,
            hardening_ratio,
            ..
        } = *law
        else {
            return None;
        };
        let r = 1.0 / post_yield_stiffness_ratio.sqrt();
        Some(HystereticTuning {
            post_yield_frequency_hz: tuning_frequency_hz / r,
            pre_to_post_frequency_ratio: r,
            post_yield_damping_ratio: damping_ratio * r,
            hardening_stroke_m: if hardening_ratio > 0.0 {
                yield_displacement_m / (r * hardening_ratio.sqrt())
            } else {
                f64::INFINITY
            },
        })
    }

    /// Writes these parameters into a hysteretic law (its y_y, loop shape and exponent are
    /// kept; a visco-elastic law is left alone).
    pub fn apply(&self, law: &mut LawConfig) {
        if let LawConfig::Hysteretic {
            tuning_frequency_hz,
            damping_ratio,
            post_yield_stiffness_ratio,
            yield_displacement_m,
            hardening_ratio,
            ..
        } = law
        {
            let r = self.pre_to_post_frequency_ratio;
            *tuning_frequency_hz = r * self.post_yield_frequency_hz;
            *post_yield_stiffness_ratio = 1.0 / (r * r);
            *damping_ratio = self.post_yield_damping_ratio / r;
            *hardening_ratio = if self.hardening_stroke_m.is_finite() {
                (*yield_displacement_m / (r * self.hardening_stroke_m)).powi(2)
            } else {
                0.0
            };
        }
    }
}

/// How a visco-elastic design is turned into a "yielding VE" ([`yielding_ve`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct YieldingVe {
    /// r = f_a/f_b: how much stiffer than its VE tuning the device is before it yields.
    pub pre_to_post_frequency_ratio: f64,
    pub yield_displacement_m: f64,
    pub exponent: f64,
    pub loop_shape: f64,
}

impl Default for YieldingVe {
    fn default() -> Self {
        YieldingVe {
            pre_to_post_frequency_ratio: 2.0,
            yield_displacement_m: 0.005,
            exponent: 1.0,
            loop_shape: 0.75,
        }
    }
}

impl YieldingVe {
    /// Checks the settings; `path` names them in the message (e.g. `seeds[0].as_yielding_ve`).
    pub fn validate(&self, path: &str) -> crate::error::Result<()> {
        use crate::design::spec as d;
        use crate::fields::{Bound, FieldSpec};
        const RATIO: FieldSpec = FieldSpec::new(
            "pre_to_post_frequency_ratio",
            "-",
            Bound::LeftOpen(1.0, 100.0),
        );
        RATIO.check_at(
            &format!("{path}.pre_to_post_frequency_ratio"),
            self.pre_to_post_frequency_ratio,
        )?;
        d::YIELD.check_at(
            &format!("{path}.yield_displacement_m"),
            self.yield_displacement_m,
        )?;
        d::EXPONENT.check_at(&format!("{path}.exponent"), self.exponent)?;
        d::LOOP.check_at(&format!("{path}.loop_shape"), self.loop_shape)?;
        Ok(())
    }
}

/// The "yielding VE" of a visco-elastic design: every visco-elastic cluster becomes a
/// hysteretic one that behaves like the VE device after it yields (post-yield frequency and
/// damping ratio = the VE tuning frequency and damping ratio) and is `r` times stiffer in
/// frequency before (detuned, so it does not act on small motions), without hardening;
/// positions, pairs and masses are kept. Hysteretic clusters are left as they are.
pub fn yielding_ve(design: &DesignConfig, how: &YieldingVe) -> DesignConfig {
    let mut d = design.clone();
    d.name = format!("{} as yielding VE", design.name);
    for c in &mut d.clusters {
        if let LawConfig::Viscoelastic {
            tuning_frequency_hz,
            damping_ratio,
        } = c.law
        {
            let mut law = LawConfig::Hysteretic {
                tuning_frequency_hz,
                damping_ratio,
                post_yield_stiffness_ratio: 0.5,
                yield_displacement_m: how.yield_displacement_m,
                loop_shape: how.loop_shape,
                hardening_ratio: 0.0,
                exponent: how.exponent,
            };
            HystereticTuning {
                post_yield_frequency_hz: tuning_frequency_hz,
                pre_to_post_frequency_ratio: how.pre_to_post_frequency_ratio,
                post_yield_damping_ratio: damping_ratio,
                hardening_stroke_m: f64::INFINITY,
            }
            .apply(&mut law);
            c.law = law;
        }
    }
    d
}

/// The linear equivalent of a design: every hysteretic cluster becomes the visco-elastic device
/// it is at rest — tuning frequency f_a and damping ratio ζ_t (relative to f_a), the law
/// linearized about y = z = 0 as the flutter analysis sees it (MODEL.md §6, §7). Visco-elastic
/// clusters are left as they are.
pub fn linear_equivalent(design: &DesignConfig) -> DesignConfig {
    let mut d = design.clone();
    for c in &mut d.clusters {
        if let LawConfig::Hysteretic {
            tuning_frequency_hz,
            damping_ratio,
            ..
        } = c.law
        {
            c.law = LawConfig::Viscoelastic {
                tuning_frequency_hz,
                damping_ratio,
            };
        }
    }
    d
}

/// How a visco-elastic design is written as hysteretic devices that do not yield
/// ([`linear_hysteretic`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LinearHysteretic {
    /// k_b/k_a of the devices (what they become if they do yield).
    pub post_yield_stiffness_ratio: f64,
    /// Above the strokes, so that the devices stay on their pre-yield branch.
    pub yield_displacement_m: f64,
    /// Large: the Bouc–Wen loop stays close to the pre-yield line up to y_y.
    pub exponent: f64,
    pub loop_shape: f64,
}

/// The visco-elastic clusters of a design written as H-TMDs whose pre-yield state is the VE
/// device (f_t, ζ_t relative to f_t, no hardening) and which yield only above
/// `how.yield_displacement_m`: while the strokes stay below it, the array is the VE array (the
/// H design space contains the VE one). Hysteretic clusters are left as they are.
pub fn linear_hysteretic(design: &DesignConfig, how: &LinearHysteretic) -> DesignConfig {
    let mut d = design.clone();
    d.name = format!("{} as non-yielding H", design.name);
    for c in &mut d.clusters {
        if let LawConfig::Viscoelastic {
            tuning_frequency_hz,
            damping_ratio,
        } = c.law
        {
            c.law = LawConfig::Hysteretic {
                tuning_frequency_hz,
                damping_ratio,
                post_yield_stiffness_ratio: how.post_yield_stiffness_ratio,
                yield_displacement_m: how.yield_displacement_m,
                loop_shape: how.loop_shape,
                hardening_ratio: 0.0,
                exponent: how.exponent,
            };
        }
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law() -> LawConfig {
        LawConfig::Hysteretic {
            tuning_frequency_hz: 0.4,
            damping_ratio: 0.02,
            post_yield_stiffness_ratio: 0.25,
            yield_displacement_m: 0.01,
            loop_shape: 0.75,
            hardening_ratio: 0.0004,
            exponent: 2.0,
        }
    }

    /// f_b = f_a √(k_b/k_a), c = 2μζ_t ω_a = 2μζ_b ω_b, and k_3 y_h³ = k_b y_h (with
    /// k_3 = h k_a/y_y²), then back.
    #[test]
    fn engineer_parameters_round_trip() {
        let t = HystereticTuning::of(&law()).unwrap();
        assert!((t.post_yield_frequency_hz - 0.2).abs() < 1e-12);
        assert!((t.pre_to_post_frequency_ratio - 2.0).abs() < 1e-12);
        assert!((t.post_yield_damping_ratio * 0.2 - 0.02 * 0.4).abs() < 1e-12);
        // k_3 y_h² = k_b with k_a = 1: h/y_y² · y_h² = 1/r².
        let k3 = 0.0004 / (0.01f64 * 0.01);
        assert!((k3 * t.hardening_stroke_m.powi(2) - 0.25).abs() < 1e-12);
        let mut back = law();
        if let LawConfig::Hysteretic {
            tuning_frequency_hz,
            ..
        } = &mut back
        {
            *tuning_frequency_hz = 9.0;
        }
        t.apply(&mut back);
        let (
            LawConfig::Hysteretic {
                tuning_frequency_hz: a,
                damping_ratio: b,
                post_yield_stiffness_ratio: c,
                hardening_ratio: d,
                ..
            },
            LawConfig::Hysteretic {
                tuning_frequency_hz: a0,
                damping_ratio: b0,
                post_yield_stiffness_ratio: c0,
                hardening_ratio: d0,
                ..
            },
        ) = (back, law())
        else {
            unreachable!()
        };
        for (x, y) in [(a, a0), (b, b0), (c, c0), (d, d0)] {
            assert!((x - y).abs() < 1e-12 * y.abs().max(1e-12), "{x} vs {y}");
        }
    }
}

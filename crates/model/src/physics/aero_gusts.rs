//! The turbulent wind at the quadrature points of the aerodynamic kernel (MODEL.md §9.3),
//! laid out for [`crate::aero_loads::AeroLoads`]: per time sample and per block of
//! [`LANES`] points, the gust ratios u/U and w/U at the block's left-half points and at their
//! mirrors x ↦ 1 − x, and their value at the current time by a periodic cubic (Catmull–Rom)
//! interpolation of the samples (C¹ in time, so the integrator's error control sees no kinks).

use crate::aero_loads::LANES;
use crate::physics::turbulence::WindField;
use crate::simd::{F64x4, Real};
use crate::units::Scales;

/// Which wind speed sets the dynamic pressure of the loads (MODEL.md §9.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PressureSpeed {
    /// ½ρ(U + u)²: the along-wind component, as the smooth-flow model uses ½ρU² (**choice**;
    /// reduces to it bit for bit when u = w = 0).
    AlongWind,
    /// ½ρ|V_rel|² = ½ρ(U + u)²(1 + r²), r = tan α_I: the relative speed.
    Relative,
}

/// Gust samples and the interpolated current values.
#[derive(Debug, Clone)]
pub struct GustTable {
    /// Blocks of the kernel's left half.
    blocks: usize,
    /// Per sample, per block: [u/U left, w/U left, u/U right, w/U right].
    rows: Vec<[F64x4; 4]>,
    /// Nondimensional sample interval and number of samples in the field's period.
    dt: f64,
    samples: usize,
    pub(crate) pressure: PressureSpeed,
    /// The values at the time of the last [`GustTable::set_time`].
    pub(crate) current: Vec<[F64x4; 4]>,
}

impl GustTable {
    /// The table of `field` (generated at the `points` Gauss–Legendre points of the span, in
    /// their ascending order) for the nondimensional mean speed `speed`.
    // The lanes index four arrays of a block in step.
    #[allow(clippy::needless_range_loop)]
    pub fn new(
        field: &WindField,
        points: usize,
        speed: f64,
        scales: &Scales,
        pressure: PressureSpeed,
    ) -> GustTable {
        debug_assert_eq!(field.points(), points);
        let half = points.div_ceil(2);
        let blocks = half.div_ceil(LANES);
        let samples = field.samples();
        // Physical velocity (m/s) → nondimensional ratio to U.
        let ratio = scales.speed(1.0) / speed;
        let mut rows = Vec::with_capacity(samples * blocks);
        for n in 0..samples {
            let row = field.row(n);
            for b in 0..blocks {
                let mut lanes = [[0.0; LANES]; 4];
                for lane in 0..LANES {
                    let g = b * LANES + lane;
                    if g >= half {
                        break;
                    }
                    let mirror = points - 1 - g;
                    lanes[0][lane] = row[2 * g] * ratio;
                    lanes[1][lane] = row[2 * g + 1] * ratio;
                    lanes[2][lane] = row[2 * mirror] * ratio;
                    lanes[3][lane] = row[2 * mirror + 1] * ratio;
                }
                rows.push(lanes.map(F64x4::from_array));
            }
        }
        GustTable {
            blocks,
            rows,
            dt: scales.time(field.time_step_s()),
            samples,
            pressure,
            current: vec![[F64x4::ZERO; 4]; blocks],
        }
    }

    /// A steady table for tests: gust ratios (u/U, w/U) per Gauss point, in ascending order.
    #[cfg(test)]
    pub(crate) fn steady(ratios: &[(f64, f64)], pressure: PressureSpeed) -> GustTable {
        let points = ratios.len();
        let half = points.div_ceil(2);
        let blocks = half.div_ceil(LANES);
        let mut rows = Vec::new();
        for b in 0..blocks {
            let mut lanes = [[0.0; LANES]; 4];
            for (lane, g) in (b * LANES..half.min((b + 1) * LANES)).enumerate() {
                let mirror = points - 1 - g;
                lanes[0][lane] = ratios[g].0;
                lanes[1][lane] = ratios[g].1;
                lanes[2][lane] = ratios[mirror].0;
                lanes[3][lane] = ratios[mirror].1;
            }
            rows.push(lanes.map(F64x4::from_array));
        }
        GustTable {
            blocks,
            current: rows.clone(),
            rows,
            dt: 1.0,
            samples: 1,
            pressure,
        }
    }

    /// Interpolates the gusts at nondimensional time `t` (≥ 0; the field is periodic).
    pub fn set_time(&mut self, t: f64) {
        let position = t.max(0.0) / self.dt;
        let i = position.floor();
        let s = position - i;
        let i = i as usize;
        let (s2, s3) = (s * s, s * s * s);
        let weights = [
            0.5 * (-s + 2.0 * s2 - s3),
            0.5 * (2.0 - 5.0 * s2 + 3.0 * s3),
            0.5 * (s + 4.0 * s2 - 3.0 * s3),
            0.5 * (s3 - s2),
        ]
        .map(F64x4::splat);
        let m = self.samples;
        let rows = [i + m - 1, i, i + 1, i + 2].map(|r| (r % m) * self.blocks);
        for (b, out) in self.current.iter_mut().enumerate() {
            let mut acc = [F64x4::ZERO; 4];
            for (&w, &r) in weights.iter().zip(&rows) {
                for (a, &v) in acc.iter_mut().zip(&self.rows[r + b]) {
                    *a += w * v;
                }
            }
            *out = acc;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Catmull–Rom reproduces the samples at the sample times and cubic polynomials between
    /// them exactly (its defining property: it is exact for polynomials of degree ≤ 2 and C¹;
    /// here checked on a quadratic in time).
    #[test]
    fn interpolation_is_exact_on_quadratics() {
        let samples = 16;
        let dt = 0.5;
        let f = |t: f64| 0.3 + 0.2 * t - 0.05 * t * t;
        let mut table = GustTable {
            blocks: 1,
            rows: (0..samples)
                .map(|n| [F64x4::splat(f(n as f64 * dt)); 4])
                .collect(),
            dt,
            samples,
            pressure: PressureSpeed::AlongWind,
            current: vec![[F64x4::ZERO; 4]],
        };
        for t in [1.0, 1.2, 2.75, 3.1, 5.0] {
            table.set_time(t);
            let got = table.current[0][0].to_array()[0];
            assert!((got - f(t)).abs() < 1e-12, "t = {t}: {got} vs {}", f(t));
        }
    }
}

//! Branch-free arctangent for the aerodynamic kernel (the inflow angle α_I = arctan r of
//! MODEL.md §5 at every quadrature point of every right-hand-side evaluation).
//!
//! The rational approximation and its range reduction are those of the Cephes library
//! (S. L. Moshier, `atan.c`, also Go's `math/atan.go`): |x| ≤ 0.66 directly,
//! 0.66 < |x| ≤ tan(3π/8) through π/4 + atan((|x| − 1)/(|x| + 1)), beyond through
//! π/2 − atan(1/|x|), then atan(t) ≈ t + t·z·P(z)/Q(z) with z = t², deg P = 4, deg Q = 5.
//! Written here without branches on the lanes (the three cases are selected lane by lane, and a
//! vector whose lanes all lie in |x| ≤ 0.66, the usual inflow angles, skips the reduction) so
//! that the kernel runs on SSE2 vectors ([`crate::simd`]); only IEEE operations (+, −, ×, ÷, no FMA) are
//! used, so the result is the same on every machine. Accuracy against `f64::atan` over the whole
//! real line (test below, 5.2 M points): at most 1 ulp, mean 0.055 ulp.

use crate::simd::Real;

// The coefficients as published (Cephes), more digits than an f64 holds.
#[allow(clippy::excessive_precision)]
const P: [f64; 5] = [
    -8.750608600031904122785e-01,
    -1.615753718733365076637e+01,
    -7.500855792314704667340e+01,
    -1.228866684490136173410e+02,
    -6.485021904942025371773e+01,
];
#[allow(clippy::excessive_precision)]
const Q: [f64; 5] = [
    2.485846490142306297962e+01,
    1.650270098316988542046e+02,
    4.328810604912902668951e+02,
    4.853903996359136964868e+02,
    1.945506571482613964425e+02,
];
/// tan(3π/8).
const TAN_3PI_8: f64 = 2.414_213_562_373_095;
/// π/2 − fl(π/2).
#[allow(clippy::excessive_precision)]
const MORE_BITS: f64 = 6.123233995736765886130e-17;

/// arctan x (radians), for every f64 including ±0, ±∞ and NaN, or lane by lane for an
/// [`F64x4`](crate::simd::F64x4) (bit-identical to the scalar result per lane).
#[inline(always)]
pub fn atan<T: Real>(x: T) -> T {
    let a = x.abs();
    let middle = a.gt(T::splat(0.66));
    if !T::any(middle) {
        // No lane needs a reduction (the usual case for inflow angles): the same operations as
        // below without the identities t = a/1, + 0.
        return series(a).copysign(x);
    }
    let far = a.gt(T::splat(TAN_3PI_8));
    let one = T::splat(1.0);
    // Reduced argument t = num/den and the offset added back.
    let num = T::select(far, T::splat(-1.0), T::select(middle, a - one, a));
    let den = T::select(far, a, T::select(middle, a + one, one));
    let base = T::select(
        far,
        T::splat(std::f64::consts::FRAC_PI_2),
        T::select(middle, T::splat(std::f64::consts::FRAC_PI_4), T::splat(0.0)),
    );
    let extra = T::select(
        far,
        T::splat(MORE_BITS),
        T::select(middle, T::splat(0.5 * MORE_BITS), T::splat(0.0)),
    );
    let t = num / den;
    let z = t * t;
    let r = base + ((t * correction(z) + extra) + t);
    r.copysign(x)
}

/// atan t for |t| ≤ 0.66: t + t·z·P(z)/Q(z).
#[inline(always)]
fn series<T: Real>(t: T) -> T {
    t * correction(t * t) + t
}

/// z·P(z)/Q(z), z = t².
#[inline(always)]
fn correction<T: Real>(z: T) -> T {
    let c = T::splat;
    let p = (((c(P[0]) * z + c(P[1])) * z + c(P[2])) * z + c(P[3])) * z + c(P[4]);
    let q = ((((z + c(Q[0])) * z + c(Q[1])) * z + c(Q[2])) * z + c(Q[3])) * z + c(Q[4]);
    z * p / q
}

#[cfg(test)]
mod tests {
    use super::atan;

    /// Distance in units in the last place between two finite f64 of the same sign.
    fn ulps(a: f64, b: f64) -> u64 {
        if a == b {
            return 0;
        }
        assert_eq!(a.is_sign_negative(), b.is_sign_negative(), "{a} vs {b}");
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    /// Against `f64::atan` (the platform libm, correctly rounded or within 1 ulp) on a
    /// log-spaced sweep of |x| from 1e-300 to 1e300 of both signs, a dense uniform sweep over
    /// [−10, 10] that crosses the reduction thresholds 0.66 and tan(3π/8), and the values
    /// next to each threshold: at most 1 ulp (measured: 1), mean ≤ 0.1 ulp (measured: 0.055).
    #[test]
    fn within_one_ulp_of_libm_on_the_whole_line() {
        let mut xs = Vec::new();
        for i in 0..=600_000 {
            let e = -300.0 + 600.0 * i as f64 / 600_000.0;
            xs.push(10f64.powf(e));
        }
        for i in 0..=2_000_000 {
            xs.push(-10.0 + 20.0 * i as f64 / 2_000_000.0);
        }
        for th in [0.66f64, super::TAN_3PI_8, 1.0] {
            let mut v = th;
            for _ in 0..1000 {
                xs.push(v);
                v = f64::from_bits(v.to_bits() + 1);
            }
            let mut v = th;
            for _ in 0..1000 {
                v = f64::from_bits(v.to_bits() - 1);
                xs.push(v);
            }
        }
        xs.extend([f64::MIN_POSITIVE, 5e-324, f64::MAX, 1e16, 1e17]);
        let (mut worst, mut total, mut count) = (0u64, 0u64, 0u64);
        for &a in &xs {
            for x in [a, -a] {
                let d = ulps(atan(x), x.atan());
                worst = worst.max(d);
                total += d;
                count += 1;
            }
        }
        let mean = total as f64 / count as f64;
        eprintln!("atan vs libm: worst {worst} ulp, mean {mean:.4} ulp over {count} points");
        assert!(worst <= 1, "worst {worst} ulp");
        assert!(mean <= 0.1, "mean {mean} ulp");
    }

    /// The 4-lane version equals the scalar one bit for bit.
    #[test]
    fn lanes_equal_scalar() {
        use crate::simd::F64x4;
        let mut x = -12.0;
        while x < 12.0 {
            let v = [x, 0.6 * x, 0.05 * x + 0.01, 1e5 * x];
            let small = [0.05 * x, -0.05 * x, 0.01 * x, 0.0];
            let out_small = atan(F64x4::from_array(small)).to_array();
            for l in 0..4 {
                assert_eq!(
                    out_small[l].to_bits(),
                    atan(small[l]).to_bits(),
                    "{}",
                    small[l]
                );
            }
            let out = atan(F64x4::from_array(v)).to_array();
            for l in 0..4 {
                assert_eq!(out[l].to_bits(), atan(v[l]).to_bits(), "{}", v[l]);
            }
            x += 1e-3;
        }
    }

    /// Special values: ±0 keep their sign, ±∞ give ±π/2, NaN propagates.
    #[test]
    fn special_values() {
        assert_eq!(atan(0.0).to_bits(), 0.0f64.to_bits());
        assert_eq!(atan(-0.0).to_bits(), (-0.0f64).to_bits());
        assert_eq!(atan(f64::INFINITY), std::f64::consts::FRAC_PI_2);
        assert_eq!(atan(f64::NEG_INFINITY), -std::f64::consts::FRAC_PI_2);
        assert!(atan(f64::NAN).is_nan());
    }
}

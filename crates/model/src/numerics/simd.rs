//! A 4-lane f64 vector for the right-hand-side kernels, and the [`Real`] arithmetic shared by
//! it and plain `f64` (so that one generic function, e.g. [`crate::atan::atan`], serves both).
//!
//! On x86_64 a [`F64x4`] is two SSE2 registers: SSE2 is part of the x86_64 baseline, so there is
//! no runtime feature detection and no `target-cpu`. Elsewhere it is a plain array. Every
//! operation is the IEEE operation lane by lane (no FMA, no reassociation), so a lane of a vector
//! computation is bit-identical to the same computation in `f64`, on every machine. (Forcing the
//! array version on x86_64 reproduced the pinned solver statistics and the amplitudes bit for
//! bit; it was 14 % slower on the uncontrolled N = 8 run, which LLVM does not fully vectorize.)

use std::ops::{Add, AddAssign, Div, Mul, Sub};

/// Arithmetic common to `f64` and [`F64x4`]: the four IEEE operations, square root, and
/// branch-free selection.
pub trait Real:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self>
{
    /// Result of a lane-wise comparison.
    type Mask: Copy;
    fn splat(x: f64) -> Self;
    fn abs(self) -> Self;
    fn sqrt(self) -> Self;
    /// The magnitude of `self` with the sign bit of `sign`.
    fn copysign(self, sign: Self) -> Self;
    /// Lane-wise `self > other` (false for NaN).
    fn gt(self, other: Self) -> Self::Mask;
    /// Lane-wise `if mask { a } else { b }`.
    fn select(mask: Self::Mask, a: Self, b: Self) -> Self;
    /// Whether any lane of a mask is true.
    fn any(mask: Self::Mask) -> bool;
}

impl Real for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(x: f64) -> f64 {
        x
    }
    #[inline(always)]
    fn abs(self) -> f64 {
        f64::abs(self)
    }
    #[inline(always)]
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn copysign(self, sign: f64) -> f64 {
        f64::copysign(self, sign)
    }
    #[inline(always)]
    fn gt(self, other: f64) -> bool {
        self > other
    }
    #[inline(always)]
    fn select(mask: bool, a: f64, b: f64) -> f64 {
        if mask {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn any(mask: bool) -> bool {
        mask
    }
}

#[cfg(target_arch = "x86_64")]
mod imp {
    // SSE2 intrinsics are safe to call where SSE2 is enabled (always on x86_64) since Rust 1.87;
    // the `unsafe` blocks keep older compilers (rust-version 1.85) working.
    #![allow(unused_unsafe)]
    use std::arch::x86_64::*;

    /// Four f64 lanes in two SSE2 registers.
    #[derive(Clone, Copy, Debug)]
    pub struct F64x4(__m128d, __m128d);

    impl F64x4 {
        pub const ZERO: F64x4 = F64x4::from_array([0.0; 4]);

        #[inline(always)]
        pub const fn from_array(a: [f64; 4]) -> F64x4 {
            // SAFETY: [f64; 2] and __m128d have the same size, and every bit pattern is valid.
            unsafe {
                F64x4(
                    std::mem::transmute::<[f64; 2], __m128d>([a[0], a[1]]),
                    std::mem::transmute::<[f64; 2], __m128d>([a[2], a[3]]),
                )
            }
        }
        #[inline(always)]
        pub fn to_array(self) -> [f64; 4] {
            // SAFETY: as in `from_array`.
            let (lo, hi) = unsafe {
                (
                    std::mem::transmute::<__m128d, [f64; 2]>(self.0),
                    std::mem::transmute::<__m128d, [f64; 2]>(self.1),
                )
            };
            [lo[0], lo[1], hi[0], hi[1]]
        }
        #[inline(always)]
        pub(super) fn splat(x: f64) -> F64x4 {
            let v = unsafe { _mm_set1_pd(x) };
            F64x4(v, v)
        }
        #[inline(always)]
        pub(super) fn add(self, o: F64x4) -> F64x4 {
            unsafe { F64x4(_mm_add_pd(self.0, o.0), _mm_add_pd(self.1, o.1)) }
        }
        #[inline(always)]
        pub(super) fn sub(self, o: F64x4) -> F64x4 {
            unsafe { F64x4(_mm_sub_pd(self.0, o.0), _mm_sub_pd(self.1, o.1)) }
        }
        #[inline(always)]
        pub(super) fn mul(self, o: F64x4) -> F64x4 {
            unsafe { F64x4(_mm_mul_pd(self.0, o.0), _mm_mul_pd(self.1, o.1)) }
        }
        #[inline(always)]
        pub(super) fn div(self, o: F64x4) -> F64x4 {
            unsafe { F64x4(_mm_div_pd(self.0, o.0), _mm_div_pd(self.1, o.1)) }
        }
        #[inline(always)]
        pub(super) fn sqrt(self) -> F64x4 {
            unsafe { F64x4(_mm_sqrt_pd(self.0), _mm_sqrt_pd(self.1)) }
        }
        #[inline(always)]
        pub(super) fn abs(self) -> F64x4 {
            unsafe {
                let s = _mm_set1_pd(-0.0);
                F64x4(_mm_andnot_pd(s, self.0), _mm_andnot_pd(s, self.1))
            }
        }
        #[inline(always)]
        pub(super) fn copysign(self, sign: F64x4) -> F64x4 {
            unsafe {
                let s = _mm_set1_pd(-0.0);
                F64x4(
                    _mm_or_pd(_mm_andnot_pd(s, self.0), _mm_and_pd(s, sign.0)),
                    _mm_or_pd(_mm_andnot_pd(s, self.1), _mm_and_pd(s, sign.1)),
                )
            }
        }
        #[inline(always)]
        pub(super) fn gt(self, o: F64x4) -> F64x4 {
            unsafe { F64x4(_mm_cmpgt_pd(self.0, o.0), _mm_cmpgt_pd(self.1, o.1)) }
        }
        #[inline(always)]
        pub(super) fn select(mask: F64x4, a: F64x4, b: F64x4) -> F64x4 {
            unsafe {
                F64x4(
                    _mm_or_pd(_mm_and_pd(mask.0, a.0), _mm_andnot_pd(mask.0, b.0)),
                    _mm_or_pd(_mm_and_pd(mask.1, a.1), _mm_andnot_pd(mask.1, b.1)),
                )
            }
        }
        #[inline(always)]
        pub(super) fn any(mask: F64x4) -> bool {
            unsafe { _mm_movemask_pd(_mm_or_pd(mask.0, mask.1)) != 0 }
        }
    }
}

#[cfg(not(target_arch = "x86_64"))]
mod imp {
    /// Four f64 lanes.
    #[derive(Clone, Copy, Debug)]
    pub struct F64x4([f64; 4]);

    impl F64x4 {
        pub const ZERO: F64x4 = F64x4([0.0; 4]);

        #[inline(always)]
        pub const fn from_array(a: [f64; 4]) -> F64x4 {
            F64x4(a)
        }
        #[inline(always)]
        pub fn to_array(self) -> [f64; 4] {
            self.0
        }
        #[inline(always)]
        fn map2(self, o: F64x4, f: impl Fn(f64, f64) -> f64) -> F64x4 {
            F64x4(std::array::from_fn(|l| f(self.0[l], o.0[l])))
        }
        #[inline(always)]
        pub(super) fn splat(x: f64) -> F64x4 {
            F64x4([x; 4])
        }
        #[inline(always)]
        pub(super) fn add(self, o: F64x4) -> F64x4 {
            self.map2(o, |a, b| a + b)
        }
        #[inline(always)]
        pub(super) fn sub(self, o: F64x4) -> F64x4 {
            self.map2(o, |a, b| a - b)
        }
        #[inline(always)]
        pub(super) fn mul(self, o: F64x4) -> F64x4 {
            self.map2(o, |a, b| a * b)
        }
        #[inline(always)]
        pub(super) fn div(self, o: F64x4) -> F64x4 {
            self.map2(o, |a, b| a / b)
        }
        #[inline(always)]
        pub(super) fn sqrt(self) -> F64x4 {
            self.map2(self, |a, _| a.sqrt())
        }
        #[inline(always)]
        pub(super) fn abs(self) -> F64x4 {
            self.map2(self, |a, _| a.abs())
        }
        #[inline(always)]
        pub(super) fn copysign(self, sign: F64x4) -> F64x4 {
            self.map2(sign, f64::copysign)
        }
        #[inline(always)]
        pub(super) fn gt(self, o: F64x4) -> F64x4 {
            let t = f64::from_bits(u64::MAX);
            self.map2(o, |a, b| if a > b { t } else { 0.0 })
        }
        #[inline(always)]
        pub(super) fn select(mask: F64x4, a: F64x4, b: F64x4) -> F64x4 {
            F64x4(std::array::from_fn(|l| {
                if mask.0[l].to_bits() != 0 {
                    a.0[l]
                } else {
                    b.0[l]
                }
            }))
        }
        #[inline(always)]
        pub(super) fn any(mask: F64x4) -> bool {
            mask.0.iter().any(|m| m.to_bits() != 0)
        }
    }
}

pub use imp::F64x4;

impl Add for F64x4 {
    type Output = F64x4;
    #[inline(always)]
    fn add(self, o: F64x4) -> F64x4 {
        F64x4::add(self, o)
    }
}
impl AddAssign for F64x4 {
    #[inline(always)]
    fn add_assign(&mut self, o: F64x4) {
        *self = F64x4::add(*self, o);
    }
}
impl Sub for F64x4 {
    type Output = F64x4;
    #[inline(always)]
    fn sub(self, o: F64x4) -> F64x4 {
        F64x4::sub(self, o)
    }
}
impl Mul for F64x4 {
    type Output = F64x4;
    #[inline(always)]
    fn mul(self, o: F64x4) -> F64x4 {
        F64x4::mul(self, o)
    }
}
impl Div for F64x4 {
    type Output = F64x4;
    #[inline(always)]
    fn div(self, o: F64x4) -> F64x4 {
        F64x4::div(self, o)
    }
}

impl Real for F64x4 {
    /// All-ones lanes where true.
    type Mask = F64x4;
    #[inline(always)]
    fn splat(x: f64) -> F64x4 {
        F64x4::splat(x)
    }
    #[inline(always)]
    fn abs(self) -> F64x4 {
        F64x4::abs(self)
    }
    #[inline(always)]
    fn sqrt(self) -> F64x4 {
        F64x4::sqrt(self)
    }
    #[inline(always)]
    fn copysign(self, sign: F64x4) -> F64x4 {
        F64x4::copysign(self, sign)
    }
    #[inline(always)]
    fn gt(self, other: F64x4) -> F64x4 {
        F64x4::gt(self, other)
    }
    #[inline(always)]
    fn select(mask: F64x4, a: F64x4, b: F64x4) -> F64x4 {
        F64x4::select(mask, a, b)
    }
    #[inline(always)]
    fn any(mask: F64x4) -> bool {
        F64x4::any(mask)
    }
}

impl F64x4 {
    /// Sum of the lanes in a fixed order, (l₀ + l₁) + (l₂ + l₃).
    #[inline(always)]
    pub fn sum(self) -> f64 {
        let a = self.to_array();
        (a[0] + a[1]) + (a[2] + a[3])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each lane of every operation equals the f64 operation bit for bit, including signed
    /// zeros, infinities and the NaN rules of comparisons.
    #[test]
    fn lanes_equal_scalar_operations() {
        let a = [1.5, -0.0, f64::INFINITY, -3.25e-300];
        let b = [-2.0, 0.0, 7.0, f64::NAN];
        let (va, vb) = (F64x4::from_array(a), F64x4::from_array(b));
        let same = |v: F64x4, f: &dyn Fn(f64, f64) -> f64| {
            let v = v.to_array();
            for l in 0..4 {
                let s = f(a[l], b[l]);
                assert!(
                    v[l].to_bits() == s.to_bits() || (v[l].is_nan() && s.is_nan()),
                    "lane {l}: {} vs {s}",
                    v[l]
                );
            }
        };
        same(va + vb, &|x, y| x + y);
        same(va - vb, &|x, y| x - y);
        same(va * vb, &|x, y| x * y);
        same(va / vb, &|x, y| x / y);
        same(Real::sqrt(va.abs()), &|x, _| x.abs().sqrt());
        same(Real::copysign(va, vb), &|x, y| x.copysign(y));
        same(F64x4::select(va.gt(vb), va, vb), &|x, y| {
            if x > y {
                x
            } else {
                y
            }
        });
        assert!(F64x4::any(va.gt(vb)) && !F64x4::any(vb.gt(F64x4::splat(f64::INFINITY))));
        assert_eq!(va.sum(), (a[0] + a[1]) + (a[2] + a[3]));
    }
}

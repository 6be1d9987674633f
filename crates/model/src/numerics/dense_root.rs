//! Roots of a function of the dense output inside one integration step: switching events of
//! the hysteretic laws and the extrema of the response are located with it.
//!
//! The Illinois variant of regula falsi (Dowell & Jarratt, *BIT* 11, 1971): superlinear on the
//! smooth polynomial pieces of the dense output, and it always keeps a bracket, so it cannot
//! leave the step; it stops when the bracket is below 1e-14 of the time.

/// The time in [a, b] where `g` changes sign, given `ga = g(a)` and `gb = g(b)` of opposite
/// signs (or zero); returns the end of the final bracket on the side of `b`, so that the sign
/// there is already the new one.
pub fn sign_change(
    mut a: f64,
    mut b: f64,
    mut ga: f64,
    mut gb: f64,
    g: impl Fn(f64) -> f64,
) -> f64 {
    if gb == 0.0 {
        return b;
    }
    if ga * gb >= 0.0 {
        // No bracket (e.g. a switching function already past zero at the start of the step,
        // by the rounding of the previous landing): bisect on the sign of g(b) towards the
        // earliest point with that sign, so that the event is applied at once, a hair after a.
        let side = gb > 0.0;
        for _ in 0..200 {
            let m = 0.5 * (a + b);
            if (g(m) > 0.0) == side {
                b = m;
            } else {
                a = m;
            }
            if b - a <= 1e-14 * b.abs().max(a.abs()).max(1e-300) {
                break;
            }
        }
        return b;
    }
    let mut side = 0i8;
    for _ in 0..100 {
        if b - a <= 1e-14 * b.abs().max(a.abs()).max(1e-300) {
            break;
        }
        let mut m = (a * gb - b * ga) / (gb - ga);
        if !(m > a && m < b) {
            m = 0.5 * (a + b);
        }
        let gm = g(m);
        if gm == 0.0 {
            return m;
        }
        if (gm > 0.0) == (ga > 0.0) {
            a = m;
            ga = gm;
            if side == -1 {
                gb *= 0.5;
            }
            side = -1;
        } else {
            b = m;
            gb = gm;
            if side == 1 {
                ga *= 0.5;
            }
            side = 1;
        }
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_roots_to_the_tolerance() {
        let evaluations = std::cell::Cell::new(0);
        let g = |t: f64| {
            evaluations.set(evaluations.get() + 1);
            (t - 0.3).powi(3) + 0.1 * (t - 0.3)
        };
        let t = sign_change(0.0, 1.0, g(0.0), g(1.0), g);
        assert!((t - 0.3).abs() < 1e-14, "{t}");
        assert!(evaluations.get() < 30, "{} evaluations", evaluations.get());
        // A root at the end of the interval.
        let t = sign_change(0.0, 2.0, -1.0, 0.0, |x| x - 2.0);
        assert_eq!(t, 2.0);
        // No bracket (already past the switch at the start): a hair after the start.
        let t = sign_change(1.0, 2.0, -1e-18, -1.0, |x| -x);
        assert!(t > 1.0 && t - 1.0 < 1e-13, "{t}");
    }
}

//! The error function and its inverse, to double precision, for the
//! Beckmann distribution's masking and sampling.
//!
//! `erf` sums its Maclaurin series `2/sqrt(pi) sum (-1)^n x^(2n+1) / (n! (2n+1))`
//! below |x| = 3 (cancellation costs at most four digits there) and uses
//! Laplace's continued fraction for `erfc` above (Abramowitz & Stegun
//! 7.1.5 and 7.1.14). `erf_inv` starts from Giles' single-precision
//! polynomial ("Approximating the erfinv function", GPU Computing Gems
//! Jade, 2011) and takes three Newton steps on `erf(x) = y`.

use std::f64::consts::PI;

/// The error function `erf(x) = 2/sqrt(pi) integral_0^x exp(-t^2) dt`.
pub fn erf(x: f64) -> f64 {
    let a = x.abs();
    let value = if a < 3.0 {
        let (mut term, mut sum, mut n) = (a, a, 0.0);
        while term.abs() > 1e-17 * sum.abs() {
            n += 1.0;
            term *= -a * a / n;
            sum += term / (2.0 * n + 1.0);
        }
        sum * 2.0 / PI.sqrt()
    } else if a < 6.0 {
        1.0 - erfc_continued_fraction(a)
    } else {
        1.0
    };
    value.copysign(x)
}

/// `erfc(x) = exp(-x^2)/sqrt(pi) / (x + (1/2)/(x + 1/(x + (3/2)/(x + ...))))`
/// for `x >= 3`, evaluated from its 60th term back.
fn erfc_continued_fraction(x: f64) -> f64 {
    let mut f = x;
    for k in (1..=60).rev() {
        f = x + 0.5 * k as f64 / f;
    }
    (-x * x).exp() / (PI.sqrt() * f)
}

/// The inverse error function on `(-1, 1)` (infinite at +-1).
pub fn erf_inv(y: f64) -> f64 {
    if y <= -1.0 {
        return f64::NEG_INFINITY;
    }
    if y >= 1.0 {
        return f64::INFINITY;
    }
    let mut x = erf_inv_giles(y);
    for _ in 0..3 {
        let slope = 2.0 / PI.sqrt() * (-x * x).exp();
        if slope == 0.0 {
            break;
        }
        x -= (erf(x) - y) / slope;
    }
    x
}

fn erf_inv_giles(y: f64) -> f64 {
    let w = -((1.0 - y) * (1.0 + y)).ln();
    let p = if w < 5.0 {
        let w = w - 2.5;
        [
            2.810_226_36e-08,
            3.432_739_39e-07,
            -3.523_387_7e-06,
            -4.391_506_54e-06,
            0.000_218_580_87,
            -0.001_253_725_03,
            -0.004_177_681_64,
            0.246_640_727,
            1.501_409_41,
        ]
        .iter()
        .fold(0.0, |p, c| c + p * w)
    } else {
        let w = w.sqrt() - 3.0;
        [
            -0.000_200_214_257,
            0.000_100_950_558,
            0.001_349_343_22,
            -0.003_673_428_44,
            0.005_739_507_73,
            -0.007_622_461_3,
            0.009_438_870_47,
            1.001_674_06,
            2.832_976_82,
        ]
        .iter()
        .fold(0.0, |p, c| c + p * w)
    };
    p * y
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn erf_matches_tabulated_values() {
        // Abramowitz & Stegun table 7.1 and erf(3), erf(4) to 15 digits.
        for (x, e) in [
            (0.0, 0.0),
            (0.5, 0.520_499_877_813_046_5),
            (1.0, 0.842_700_792_949_714_9),
            (2.0, 0.995_322_265_018_952_7),
            (3.0, 0.999_977_909_503_001_4),
            (4.0, 0.999_999_984_582_742_1),
        ] {
            assert!((erf(x) - e).abs() < 1e-14, "erf({x}) = {} vs {e}", erf(x));
            assert_eq!(erf(-x), -erf(x));
        }
        // Both branches meet at 3.
        assert!((erf(3.0 - 1e-12) - erf(3.0)).abs() < 1e-13);
    }

    #[test]
    fn erf_inv_inverts_erf() {
        for k in -999..=999 {
            let y = k as f64 / 1000.0;
            assert!((erf(erf_inv(y)) - y).abs() < 1e-14, "{y}");
        }
        assert!((erf(erf_inv(1.0 - 1e-12)) - (1.0 - 1e-12)).abs() < 1e-15);
        assert_eq!(erf_inv(1.0), f64::INFINITY);
    }
}

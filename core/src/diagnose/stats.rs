//! Student's t and F distributions through the regularised incomplete beta function (continued
//! fraction of Press et al., Numerical Recipes, 3rd ed., section 6.4), and the chi-square
//! distribution through the regularised incomplete gamma function (series and continued
//! fraction, section 6.2), with `libm`.

/// Upper tail of the chi-square distribution, `P(X >= x)` with `dof` degrees of freedom:
/// `Q(dof/2, x/2)`.
pub fn chi_square_upper_p(x: f64, dof: f64) -> f64 {
    if x.is_nan() || dof <= 0.0 {
        return 1.0;
    }
    if x <= 0.0 {
        return 1.0;
    }
    if x == f64::INFINITY {
        return 0.0;
    }
    upper_incomplete_gamma(dof / 2.0, x / 2.0)
}

/// Regularised upper incomplete gamma `Q(a, x) = 1 - P(a, x)`, `a > 0`, `x >= 0`.
pub fn upper_incomplete_gamma(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    let front = libm::exp(-x + a * libm::log(x) - libm::lgamma(a));
    if x < a + 1.0 {
        // Series for P.
        let (mut term, mut sum, mut n) = (1.0 / a, 1.0 / a, a);
        for _ in 0..1000 {
            n += 1.0;
            term *= x / n;
            sum += term;
            if term.abs() < sum.abs() * 1e-16 {
                break;
            }
        }
        (1.0 - sum * front).max(0.0)
    } else {
        // Lentz's continued fraction for Q.
        const TINY: f64 = 1e-300;
        let guard = |v: f64| if v.abs() < TINY { TINY } else { v };
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / TINY;
        let mut d = 1.0 / guard(b);
        let mut h = d;
        for i in 1..1000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = 1.0 / guard(an * d + b);
            c = guard(b + an / c);
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() < 1e-16 {
                break;
            }
        }
        (front * h).clamp(0.0, 1.0)
    }
}

/// Two-sided p-value of a t statistic with `dof` degrees of freedom:
/// `P(|T| >= |t|) = I_{dof/(dof+t^2)}(dof/2, 1/2)`.
pub fn t_two_sided_p(t: f64, dof: f64) -> f64 {
    if !t.is_finite() {
        return if t.is_nan() { 1.0 } else { 0.0 };
    }
    if dof <= 0.0 {
        return 1.0;
    }
    incomplete_beta(dof / 2.0, 0.5, dof / (dof + t * t))
}

/// Upper tail of the F distribution with `d1` and `d2` degrees of freedom:
/// `P(F >= f) = I_{d2/(d2 + d1 f)}(d2/2, d1/2)`.
pub fn f_upper_p(f: f64, d1: f64, d2: f64) -> f64 {
    if f.is_nan() || d1 <= 0.0 || d2 <= 0.0 || f <= 0.0 {
        return 1.0;
    }
    if f == f64::INFINITY {
        return 0.0;
    }
    incomplete_beta(d2 / 2.0, d1 / 2.0, d2 / (d2 + d1 * f))
}

/// Regularised incomplete beta `I_x(a, b)`, `a, b > 0`, `0 <= x <= 1`.
pub fn incomplete_beta(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let front = libm::exp(
        libm::lgamma(a + b) - libm::lgamma(a) - libm::lgamma(b)
            + a * libm::log(x)
            + b * libm::log(1.0 - x),
    );
    if x < (a + 1.0) / (a + b + 2.0) {
        front * continued_fraction(a, b, x) / a
    } else {
        1.0 - front * continued_fraction(b, a, 1.0 - x) / b
    }
}

fn continued_fraction(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    const EPS: f64 = 1e-15;
    let guard = |v: f64| if v.abs() < TINY { TINY } else { v };
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 / guard(1.0 - qab * x / qap);
    let mut h = d;
    for m in 1..=500 {
        let m = m as f64;
        let m2 = 2.0 * m;
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 / guard(1.0 + aa * d);
        c = guard(1.0 + aa / c);
        h *= d * c;
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 / guard(1.0 + aa * d);
        c = guard(1.0 + aa / c);
        let del = d * c;
        h *= del;
        if (del - 1.0).abs() < EPS {
            break;
        }
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_tabulated_t_quantiles() {
        // Two-sided 5 % critical values of Student's t (any statistics table).
        for (dof, t) in [
            (1.0, 12.706),
            (5.0, 2.571),
            (10.0, 2.228),
            (30.0, 2.042),
            (120.0, 1.980),
        ] {
            let p = t_two_sided_p(t, dof);
            assert!((p - 0.05).abs() < 2e-4, "dof {dof}: p {p}");
        }
        // 1 % at 20 dof.
        assert!((t_two_sided_p(2.845, 20.0) - 0.01).abs() < 1e-4);
        assert_eq!(t_two_sided_p(0.0, 10.0), 1.0);
        assert!(t_two_sided_p(50.0, 58.0) < 1e-40);
    }

    #[test]
    fn matches_tabulated_f_quantiles() {
        // Upper 5 % and 1 % points of F (any statistics table).
        for (d1, d2, f05, f01) in [
            (1.0, 10.0, 4.965, 10.044),
            (5.0, 20.0, 2.711, 4.103),
            (12.0, 16.0, 2.425, 3.553),
            (10.0, 40.0, 2.077, 2.801),
        ] {
            let p = f_upper_p(f05, d1, d2);
            assert!((p - 0.05).abs() < 3e-4, "F({d1}, {d2}): p {p}");
            let p = f_upper_p(f01, d1, d2);
            assert!((p - 0.01).abs() < 1e-4, "F({d1}, {d2}): p {p}");
        }
        // F(1, d) is t^2.
        assert!((f_upper_p(2.228 * 2.228, 1.0, 10.0) - t_two_sided_p(2.228, 10.0)).abs() < 1e-12);
        assert_eq!(f_upper_p(0.0, 3.0, 10.0), 1.0);
    }

    #[test]
    fn matches_tabulated_chi_square_quantiles() {
        // Upper 5 % and 1 % points of chi-square (any statistics table).
        for (dof, x05, x01) in [
            (1.0, 3.841, 6.635),
            (5.0, 11.070, 15.086),
            (10.0, 18.307, 23.209),
            (38.0, 53.384, 61.162),
            (50.0, 67.505, 76.154),
            (60.0, 79.082, 88.379),
            (100.0, 124.342, 135.807),
        ] {
            let p = chi_square_upper_p(x05, dof);
            assert!((p - 0.05).abs() < 2e-4, "dof {dof}: p {p}");
            let p = chi_square_upper_p(x01, dof);
            assert!((p - 0.01).abs() < 1e-4, "dof {dof}: p {p}");
        }
        // The mean sits near the middle; 0 and infinity at the ends.
        assert!((chi_square_upper_p(2.0, 2.0) - libm::exp(-1.0)).abs() < 1e-12);
        assert_eq!(chi_square_upper_p(0.0, 10.0), 1.0);
        assert_eq!(chi_square_upper_p(f64::INFINITY, 10.0), 0.0);
    }
}

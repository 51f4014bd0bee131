//! The statistics of an ensemble study (paper section 3.3): Pearson's correlation coefficient
//! with the p-value of its two-sided t-test, means and quantiles.
//!
//! The t-test is the one the paper uses for its correlations of the critical stress with the
//! mean thickness and with α: under the null hypothesis of no correlation (and normally
//! distributed data), t = r·√((n − 2)/(1 − r²)) follows Student's t distribution with n − 2
//! degrees of freedom.

use serde::Serialize;
use statrs::distribution::{ContinuousCDF, StudentsT};

/// Pearson's r between two samples, with its t statistic and two-sided p-value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Correlation {
    /// The number of pairs.
    pub n: usize,
    /// Pearson's correlation coefficient, in [−1, 1].
    pub r: f64,
    /// t = r·√((n − 2)/(1 − r²)); infinite when |r| = 1.
    #[serde(serialize_with = "finite_or_null")]
    pub t: f64,
    /// The two-sided p-value P(|T| ≥ |t|) for T ~ Student's t with n − 2 degrees of freedom.
    pub p_value: f64,
}

/// JSON has no infinity: an infinite t (|r| = 1) is written as `null`.
fn finite_or_null<S: serde::Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    if v.is_finite() {
        s.serialize_f64(*v)
    } else {
        s.serialize_none()
    }
}

/// Why a correlation could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CorrelationError {
    #[error("the samples have different lengths ({0} and {1})")]
    LengthMismatch(usize, usize),
    #[error("a t-test on r needs at least 3 pairs, got {0}")]
    TooFew(usize),
    #[error("one of the samples is constant, so r is undefined")]
    ConstantSample,
    #[error("a value is not finite")]
    NotFinite,
}

/// Pearson's r of `x` and `y` and its t-test (see the module documentation).
pub fn correlation(x: &[f64], y: &[f64]) -> Result<Correlation, CorrelationError> {
    if x.len() != y.len() {
        return Err(CorrelationError::LengthMismatch(x.len(), y.len()));
    }
    let n = x.len();
    if n < 3 {
        return Err(CorrelationError::TooFew(n));
    }
    if x.iter().chain(y).any(|v| !v.is_finite()) {
        return Err(CorrelationError::NotFinite);
    }
    // r does not change when a sample is scaled, so both are divided by their largest
    // magnitude first: values near f64::MAX would otherwise overflow the sums. Two passes
    // (means first) keep the sums of products accurate when the means are large compared
    // with the spread, as for critical loads of tens of kN/m.
    let scale = |v: &[f64]| {
        v.iter()
            .fold(0.0f64, |m, a| m.max(a.abs()))
            .max(f64::MIN_POSITIVE)
    };
    let (kx, ky) = (scale(x), scale(y));
    let x: Vec<f64> = x.iter().map(|a| a / kx).collect();
    let y: Vec<f64> = y.iter().map(|b| b / ky).collect();
    let mx = mean(&x);
    let my = mean(&y);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(&y) {
        let (dx, dy) = (a - mx, b - my);
        sxy += dx * dy;
        sxx += dx * dx;
        syy += dy * dy;
    }
    if sxx == 0.0 || syy == 0.0 {
        return Err(CorrelationError::ConstantSample);
    }
    let r = (sxy / (sxx * syy).sqrt()).clamp(-1.0, 1.0);
    let (t, p_value) = t_test(r, n);
    Ok(Correlation { n, r, t, p_value })
}

/// The t statistic of a correlation coefficient `r` from `n` ≥ 3 pairs and its two-sided
/// p-value, 2·P(T > |t|) with T ~ Student's t on n − 2 degrees of freedom.
pub fn t_test(r: f64, n: usize) -> (f64, f64) {
    let dof = n as f64 - 2.0;
    if !r.is_finite() || n < 3 {
        return (f64::NAN, f64::NAN);
    }
    if r.abs() >= 1.0 {
        return (r.signum() * f64::INFINITY, 0.0);
    }
    let t = r * (dof / (1.0 - r * r)).sqrt();
    // The survival function keeps small p-values accurate where 1 − cdf would round to 0.
    let p = match StudentsT::new(0.0, 1.0, dof) {
        Ok(dist) => (2.0 * dist.sf(t.abs())).min(1.0),
        Err(_) => f64::NAN,
    };
    (t, p)
}

/// The arithmetic mean (NaN for an empty sample); finite for any finite sample (the sum of
/// values near f64::MAX overflows, the sum of their n-th parts does not).
pub fn mean(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    let sum = x.iter().sum::<f64>();
    if sum.is_finite() {
        sum / n
    } else {
        x.iter().map(|v| v / n).sum()
    }
}

/// The sample standard deviation (divisor n − 1; NaN for fewer than two values).
pub fn standard_deviation(x: &[f64]) -> f64 {
    if x.len() < 2 {
        return f64::NAN;
    }
    let m = mean(x);
    (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (x.len() - 1) as f64).sqrt()
}

/// The quantile of probability `q` ∈ [0, 1] of an ascending sample, by linear interpolation
/// between order statistics (Hyndman and Fan's type 7, the default of R and NumPy):
/// position h = (n − 1)q, value x[⌊h⌋] + (h − ⌊h⌋)(x[⌊h⌋+1] − x[⌊h⌋]). NaN for an empty sample.
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let h = (sorted.len() - 1) as f64 * q.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn correlation_of_a_table_worked_by_hand() {
        // x = 1, 2, 3, 4 and y = 1, 3, 2, 4: deviations (−1.5, −0.5, 0.5, 1.5) and
        // (−1.5, 0.5, −0.5, 1.5), Σdxdy = 4, Σdx² = Σdy² = 5, so r = 4/5 exactly.
        let c = correlation(&[1.0, 2.0, 3.0, 4.0], &[1.0, 3.0, 2.0, 4.0]).unwrap();
        assert!((c.r - 0.8).abs() < 1e-15, "r = {}", c.r);
        // t = r√(2/(1 − r²)) = 0.8·√(2/0.36) = 1.885618...
        assert!((c.t - 0.8 * (2.0f64 / 0.36).sqrt()).abs() < 1e-14);
        // With 2 degrees of freedom the t distribution has CDF 1/2 + t/(2√(2 + t²)), so
        // p = 1 − t/√(2 + t²), which for n = 4 simplifies to 1 − |r| = 0.2.
        assert!((c.p_value - 0.2).abs() < 1e-12, "p = {}", c.p_value);
    }

    #[test]
    fn p_value_with_one_degree_of_freedom_is_the_cauchy_tail() {
        // n = 3: t has 1 degree of freedom (the Cauchy law), p = 1 − (2/π)·atan|t|.
        let x = [0.0, 1.0, 2.0];
        let y = [0.0, 2.0, 1.0];
        let c = correlation(&x, &y).unwrap();
        // Deviations (−1, 0, 1) and (−1, 1, 0): Σdxdy = 1, Σdx² = Σdy² = 2, r = 1/2.
        assert!((c.r - 0.5).abs() < 1e-15);
        let t: f64 = 0.5 * (1.0f64 / 0.75).sqrt();
        let expected = 1.0 - 2.0 / std::f64::consts::PI * t.atan();
        assert!(
            (c.p_value - expected).abs() < 1e-12,
            "{} vs {expected}",
            c.p_value
        );
    }

    #[test]
    fn sign_scale_and_shift_invariance() {
        let x = [0.3, 1.7, 2.2, 5.1, 4.4, 3.0];
        let y = [10.0, 9.0, 12.5, 14.0, 11.0, 13.0];
        let a = correlation(&x, &y).unwrap();
        let shifted: Vec<f64> = y.iter().map(|v| -3.0 * v + 1e5).collect();
        let b = correlation(&x, &shifted).unwrap();
        assert!((a.r + b.r).abs() < 1e-12);
        assert!((a.p_value - b.p_value).abs() < 1e-12);
        assert!(a.p_value > 0.0 && a.p_value < 1.0);
    }

    #[test]
    fn small_p_values_do_not_round_to_zero() {
        // r = 0.39 from 1000 pairs, as in the paper: t = 13.38 on 998 dof, so p is far below
        // 1e-30; the paper reports it as "0 to machine precision" (1 − cdf rounds to 0), the
        // survival function keeps it positive.
        let (t, p) = t_test(0.39, 1000);
        assert!((t - 0.39 * (998.0f64 / (1.0 - 0.39 * 0.39)).sqrt()).abs() < 1e-12);
        assert!(p > 0.0 && p < 1e-30, "p = {p}");
        let (_, p_alpha) = t_test(-0.18, 1000);
        // t = 5.78, whose normal tail 2φ(t)/t is 7.7e-9; the paper gives p = 3e-8 for its
        // r = −0.18 (rounded to two digits), the same order.
        assert!(p_alpha > 5e-9 && p_alpha < 5e-8, "p = {p_alpha}");
    }

    #[test]
    fn degenerate_inputs_are_refused() {
        assert_eq!(
            correlation(&[1.0, 2.0], &[1.0, 2.0]),
            Err(CorrelationError::TooFew(2))
        );
        assert_eq!(
            correlation(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0]),
            Err(CorrelationError::ConstantSample)
        );
        assert!(correlation(&[1.0, 2.0, 3.0], &[1.0, 2.0]).is_err());
        let perfect = correlation(&[1.0, 2.0, 3.0], &[2.0, 4.0, 6.0]).unwrap();
        // Values near f64::MAX: the same r as the scaled-down sample, no overflow.
        let huge = correlation(&[1e308, 1e308, 3e307, 4e307], &[1.0, 3.0, 2.0, 4.0]).unwrap();
        let small = correlation(&[1.0, 1.0, 0.3, 0.4], &[1.0, 3.0, 2.0, 4.0]).unwrap();
        assert!((huge.r - small.r).abs() < 1e-14 && huge.p_value.is_finite());
        assert!(t_test(f64::NAN, 10).1.is_nan());
        assert_eq!(perfect.p_value, 0.0);
        assert!((perfect.r - 1.0).abs() < 1e-15);
    }

    #[test]
    fn quantiles_interpolate_between_order_statistics() {
        let x = [10.0, 20.0, 30.0, 40.0, 50.0];
        assert_eq!(quantile(&x, 0.0), 10.0);
        assert_eq!(quantile(&x, 0.5), 30.0);
        assert_eq!(quantile(&x, 1.0), 50.0);
        // h = 4 · 0.05 = 0.2: 10 + 0.2 · 10.
        assert!((quantile(&x, 0.05) - 12.0).abs() < 1e-12);
        // h = 4 · 0.75 = 3: exactly the fourth value.
        assert_eq!(quantile(&x, 0.75), 40.0);
        assert!(quantile(&[], 0.5).is_nan());
        assert_eq!(quantile(&[7.0], 0.3), 7.0);
        assert!((standard_deviation(&[1.0, 2.0, 3.0, 4.0]) - (5.0f64 / 3.0).sqrt()).abs() < 1e-15);
    }
}

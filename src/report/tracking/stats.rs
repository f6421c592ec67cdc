//! The statistics of the tracking report: CEP95, standard deviation, nearest-rank percentiles
//! and the mean / p95 / max summaries of the error tables.
//!
//! Conventions: a percentile is the nearest-rank one (the smallest sample with at least `p` of
//! the samples at or below it), so CEP95 is a sample radius, as a field test would report it;
//! the standard deviation is the sample one (n - 1). Empty inputs give NaN, never a panic.

pub use crate::core::stats::percentile;

/// CEP95: the radius of the circle about the truth holding 95% of the horizontal errors
/// (`radii_m`, each `hypot(east, north)`), metres.
pub fn cep95_m(radii_m: &[f64]) -> f64 {
    percentile(radii_m, 0.95)
}

pub fn mean(values: &[f64]) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    values.iter().sum::<f64>() / values.len() as f64
}

/// Sample standard deviation (about the sample mean, n - 1); NaN for fewer than two values.
pub fn std_dev(values: &[f64]) -> f64 {
    if values.len() < 2 {
        return f64::NAN;
    }
    let m = mean(values);
    let ss: f64 = values.iter().map(|v| (v - m).powi(2)).sum();
    (ss / (values.len() - 1) as f64).sqrt()
}

/// Count, mean, p95 and max of a set of non-negative errors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    pub n: usize,
    pub mean: f64,
    pub p95: f64,
    pub max: f64,
}

impl Summary {
    pub fn of(values: &[f64]) -> Self {
        Self {
            n: values.len(),
            mean: mean(values),
            p95: percentile(values, 0.95),
            max: values.iter().copied().fold(f64::NAN, f64::max),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_percentiles_and_sample_std() {
        let v: Vec<f64> = (1..=20).map(f64::from).collect();
        assert_eq!(percentile(&v, 0.95), 19.0);
        assert_eq!(percentile(&v, 1.0), 20.0);
        assert_eq!(percentile(&v, 0.01), 1.0);
        assert_eq!(cep95_m(&[3.0]), 3.0);
        assert!(cep95_m(&[]).is_nan());
        assert!((std_dev(&[1.0, 2.0, 3.0, 4.0]) - 1.290_994_448_735_805_6).abs() < 1e-12);
        assert!(std_dev(&[1.0]).is_nan());
        let s = Summary::of(&[0.5, 2.0, 1.0]);
        assert_eq!((s.n, s.mean, s.p95, s.max), (3, 3.5 / 3.0, 2.0, 2.0));
    }
}

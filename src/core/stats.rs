//! Summary statistics the product reports (percentiles of errors and timings).
//!
//! Owns: the one percentile definition, nearest-rank: the smallest sample with at least the
//! fraction `p` of the samples at or below it (so a p95 is a value that was measured, as a field
//! test reports it), and the RMS. Empty inputs give NaN, never a panic; NaN samples sort last.

/// The nearest-rank `fraction` quantile (0 < fraction <= 1) of `values`; NaN when empty.
pub fn percentile(values: &[f64], fraction: f64) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let rank = (fraction * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}

/// Root mean square of `values`; NaN when empty.
pub fn rms(values: &[f64]) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    (values.iter().map(|v| v * v).sum::<f64>() / values.len() as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_percentiles_are_samples() {
        let v: Vec<f64> = (1..=20).map(f64::from).rev().collect();
        assert_eq!(percentile(&v, 0.95), 19.0);
        assert_eq!(percentile(&v, 0.5), 10.0);
        assert_eq!(percentile(&v, 1.0), 20.0);
        assert_eq!(percentile(&v, 0.01), 1.0);
        assert_eq!(percentile(&[3.0], 0.95), 3.0);
        assert!(percentile(&[], 0.95).is_nan());
    }

    #[test]
    fn rms_of_known_values() {
        assert!((rms(&[3.0, 4.0]) - (12.5f64).sqrt()).abs() < 1e-15);
        assert!(rms(&[]).is_nan());
    }
}

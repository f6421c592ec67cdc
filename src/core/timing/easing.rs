//! The easing `e(s)`: the degree-9 smoothstep `126s^5 - 420s^6 + 540s^7 - 315s^8 + 70s^9`, the
//! lowest-degree polynomial from 0 to 1 with zero first to fourth derivatives at both ends, so an
//! eased transition starts and ends at rest and stays C4 in time (DESIGN section 5).

/// Coefficients of `s^5 .. s^9`.
const COEFFICIENTS: [f64; 5] = [126.0, -420.0, 540.0, -315.0, 70.0];

/// `e` and its first four derivatives at `s`, clamped to `[0, 1]` (at rest outside).
pub fn smoothstep9(s: f64) -> [f64; 5] {
    let s = s.clamp(0.0, 1.0);
    let mut out = [0.0; 5];
    for (n, o) in out.iter_mut().enumerate() {
        *o = COEFFICIENTS
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let power = 5 + i;
                let falling: f64 = (0..n).map(|j| (power - j) as f64).product();
                c * falling * s.powi((power - n) as i32)
            })
            .sum();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_from_rest_to_rest() {
        let (start, end) = (smoothstep9(0.0), smoothstep9(1.0));
        assert_eq!(start, [0.0; 5]);
        assert!((end[0] - 1.0).abs() < 1e-12);
        for d in &end[1..] {
            assert!(d.abs() < 1e-9, "{end:?}");
        }
        // Symmetric about the middle: e(1 - s) = 1 - e(s), steepest at s = 1/2 (630/256).
        let mid = smoothstep9(0.5);
        assert!((mid[0] - 0.5).abs() < 1e-15 && (mid[1] - 630.0 / 256.0).abs() < 1e-12);
        assert!((smoothstep9(0.2)[0] + smoothstep9(0.8)[0] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let eps = 1e-6;
        for s in [0.1, 0.37, 0.5, 0.9] {
            let (up, down, here) = (smoothstep9(s + eps), smoothstep9(s - eps), smoothstep9(s));
            for n in 0..4 {
                let numeric = (up[n] - down[n]) / (2.0 * eps);
                assert!((numeric - here[n + 1]).abs() < 1e-5 * (1.0 + here[n + 1].abs()));
            }
        }
    }
}

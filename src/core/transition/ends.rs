//! What an end that touches a sphere asks of the blend there: owns the bounds on `w_0` and
//! `w_N` that make the camera leave such a start, and reach such an end, from outside.
//!
//! At `u = 0` both basis paths stand at the start camera, so the blended point is the camera
//! whatever `w_0`; its velocity is not: `sigma'(0) = sigma_B'(0) + w_0 (sigma_A'(0) -
//! sigma_B'(0))` (the `w'` term vanishes with `sigma_A - sigma_B`). A camera standing on a
//! sphere must leave it outward or along it, `n . sigma'(0) >= 0` with `n` the sphere's outward
//! normal there: a half-line of `w_0`. It must likewise reach an end on a sphere from outside,
//! `n . sigma'(1) <= 0`, a half-line of `w_N`. Leaving inward, the path would be inside the
//! sphere for a stretch too short for any check between samples to find (a few nanometres of
//! arc next to the camera) and the plan's objective would beat every safe plan's; the repairs
//! between samples would otherwise chase the dip toward the end a fraction of an interval at a
//! time. The QP keeps its margin inside the bound, so the path leaves a hair outward.

use crate::core::transition::basis::BasisPaths;
use crate::core::transition::blend::BlendProblem;

/// An end nearer than this to a sphere touches it, metres: a dip next to it would be shallower
/// and shorter than the continuous-path check resolves.
pub const TOUCH_M: f64 = 1e-6;

/// The box of every `w_k` before any side is chosen: `[0, 1]`, narrowed at each end that
/// touches a sphere to the blends that leave it (or reach it) from outside. A bound that no
/// blend in `[0, 1]` meets is left out (the basis paths themselves graze the sphere there):
/// the continuous-path check and its repairs then judge that end.
pub fn end_boxes(problem: &BlendProblem, paths: &BasisPaths) -> Vec<(f64, f64)> {
    let n = problem.samples;
    let mut boxes = vec![(0.0_f64, 1.0_f64); n + 1];
    // (sample, u, camera, +1 to leave it outward, -1 to arrive from outside)
    let ends = [
        (0, 0.0, problem.start_m, 1.0),
        (n, 1.0, problem.end_m, -1.0),
    ];
    for (k, u, camera, sense) in ends {
        let (speed_a, speed_b) = (paths.a.derivatives(u)[1], paths.b.derivatives(u)[1]);
        let scale = speed_a.norm().max(speed_b.norm());
        for subject in &problem.subjects {
            let offset = camera - subject.position_m;
            if offset.norm() - subject.d_min_m >= TOUCH_M {
                continue;
            }
            // sense n . sigma' = alpha + w beta >= 0.
            let normal = offset.normalize();
            let alpha = sense * normal.dot(&speed_b);
            let beta = sense * normal.dot(&(speed_a - speed_b));
            if beta.abs() <= 1e-12 * scale {
                continue;
            }
            let bound = -alpha / beta;
            let (lo, hi) = boxes[k];
            let narrowed = if beta > 0.0 {
                (lo.max(bound), hi)
            } else {
                (lo, hi.min(bound))
            };
            if narrowed.0 <= narrowed.1 {
                boxes[k] = narrowed;
            }
        }
    }
    boxes
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::geometry::{Side, Vec3};
    use crate::core::transition::blend::{BlendSubject, DEFAULT_LAMBDA, DEFAULT_V_MAX};

    #[test]
    fn a_start_on_a_sphere_is_left_outward_and_a_free_end_is_not_bounded() {
        // The start on A's sphere (radius 2), straight out along +y from A; the end 3.2 m from A
        // and 7.1 m from B, so the basis path around A leaves outward (its distance grows) and
        // the one around B, turning toward the end, leaves into A's sphere.
        let subjects = [
            BlendSubject {
                position_m: Vec3::new(0.0, 0.0, 1.6),
                d_min_m: 2.0,
            },
            BlendSubject {
                position_m: Vec3::new(4.0, 0.0, 1.6),
                d_min_m: 2.0,
            },
        ];
        let problem = BlendProblem {
            subjects,
            start_m: Vec3::new(0.0, 2.0, 1.6),
            end_m: Vec3::new(-3.0, -1.0, 1.6),
            samples: 50,
            lambda: DEFAULT_LAMBDA,
            v_max: DEFAULT_V_MAX,
            side: Side::Positive,
        };
        let paths = problem.basis();
        let boxes = end_boxes(&problem, &paths);
        assert_eq!(boxes[50], (0.0, 1.0));
        assert!(boxes[1..50].iter().all(|b| *b == (0.0, 1.0)));
        let n = Vec3::y();
        let (a, b) = (paths.a.derivatives(0.0)[1], paths.b.derivatives(0.0)[1]);
        let departure = |w: f64| n.dot(&(b + (a - b) * w));
        assert!(departure(0.0) < 0.0 && departure(1.0) > 0.0);
        // Every blend in the box leaves outward, and the box ends where the departure is
        // tangent.
        let (lo, hi) = boxes[0];
        assert!(lo > 0.0 && hi == 1.0, "{lo} {hi}");
        for w in [0.5 * (lo + hi), hi] {
            assert!(departure(w) > 0.0, "w = {w}: {}", departure(w));
        }
        assert!(departure(lo).abs() < 1e-12 * a.norm().max(b.norm()));
        assert!(departure(lo - 1e-3) < 0.0);
    }
}

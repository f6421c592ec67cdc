//! From tracked states to the planner's subjects: a tracked subject stands where its tracker
//! says, looks where its gaze says (the configured gaze while the heading is unknown), and its
//! safety sphere grows by the tracker's position uncertainty (DESIGN section 8), so that a plan
//! stays clear of where the person may really be.

use crate::core::geometry::horizontal_unit;
use crate::core::model::Subject;
use crate::tracking::TrackedState;

pub use crate::core::estimation::UNCERTAINTY_SIGMAS;

/// `template` (name, height, `d_min`, fallback gaze) moved to a tracked state.
pub fn tracked_subject(template: &Subject, state: &TrackedState) -> Subject {
    let gaze = state
        .gaze
        .as_ref()
        .and_then(horizontal_unit)
        .unwrap_or(template.gaze);
    Subject {
        name: template.name.clone(),
        position_m: state.position_m,
        gaze,
        height_m: template.height_m,
        d_min_m: template.d_min_m + UNCERTAINTY_SIGMAS * state.sigma_m,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::geometry::Vec3;
    use crate::tracking::FixMode;

    #[test]
    fn the_sphere_grows_by_three_sigma_and_the_gaze_is_levelled() {
        let template = Subject {
            name: "Ana".into(),
            position_m: Vec3::zeros(),
            gaze: Vec3::x(),
            height_m: 1.7,
            d_min_m: 2.0,
        };
        let mut state = TrackedState {
            tracker: "Ana".into(),
            t_s: 0.0,
            position_m: Vec3::new(1.0, 2.0, 1.6),
            velocity_m_s: Vec3::zeros(),
            fix: FixMode::Float,
            sigma_m: 0.3,
            orientation: None,
            gaze: Some(Vec3::new(0.0, 0.8, -0.6)),
            stale: false,
            fix_age_s: 0.0,
        };
        let s = tracked_subject(&template, &state);
        assert!((s.d_min_m - 2.9).abs() < 1e-12);
        assert!((s.gaze - Vec3::y()).norm() < 1e-12);
        assert_eq!(s.position_m, state.position_m);
        state.gaze = None;
        assert_eq!(tracked_subject(&template, &state).gaze, Vec3::x());
    }
}

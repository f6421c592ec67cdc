//! A whole plan from one camera pose to another (usually a composed shot): the blend problem the
//! scene poses, its optimal safe blend, and the timed, flyable trajectory.

use crate::core::flight::VehicleProfile;
use crate::core::geometry::Side;
use crate::core::model::{CameraPose, Scene};
use crate::core::timing::{
    CameraMove, DEFAULT_RATE_HZ, TimedTrajectory, TimingError, time_move, time_move_around,
};
use crate::core::transition::blend::{
    BlendProblem, BlendSolution, BlendSubject, DEFAULT_LAMBDA, DEFAULT_SAMPLES, DEFAULT_V_MAX,
    InvalidProblem,
};
use crate::core::transition::solver::{BlendOutcome, BlendWorkspace};

/// The planner's parameters (DESIGN section 5 defaults).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanSettings {
    pub samples: usize,
    pub lambda: f64,
    pub v_max: f64,
    pub rate_hz: f64,
    /// How far inside the planning spheres the link-loss rest point may reach, metres: a caller
    /// that grew every `d_min` by a flight margin keeps the rest point outside the true
    /// spheres only (0: outside the spheres as given).
    pub rest_point_allowance_m: f64,
}

impl Default for PlanSettings {
    fn default() -> Self {
        Self {
            samples: DEFAULT_SAMPLES,
            lambda: DEFAULT_LAMBDA,
            v_max: DEFAULT_V_MAX,
            rate_hz: DEFAULT_RATE_HZ,
            rest_point_allowance_m: 0.0,
        }
    }
}

/// A planned transition.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    pub problem: BlendProblem,
    pub blend: BlendSolution,
    pub trajectory: TimedTrajectory,
}

/// Why no plan exists.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlanError {
    #[error("the transition cannot be posed: {0}")]
    Invalid(#[from] InvalidProblem),
    #[error("no safe blend: {reason}")]
    NoSafeBlend {
        reason: String,
        blocked: Vec<(usize, usize)>,
    },
    #[error("not flyable: {0}")]
    NotFlyable(#[from] TimingError),
}

/// The blend problem of moving the camera from `from` to `to` around the scene's subjects.
pub fn blend_problem(
    scene: &Scene,
    from: &CameraPose,
    to: &CameraPose,
    side: Side,
    settings: &PlanSettings,
) -> BlendProblem {
    BlendProblem {
        subjects: scene.subjects.each_ref().map(|s| BlendSubject {
            position_m: s.position_m,
            d_min_m: s.d_min_m,
        }),
        start_m: from.look_from_m,
        end_m: to.look_from_m,
        samples: settings.samples,
        lambda: settings.lambda,
        v_max: settings.v_max,
        side,
    }
}

/// Plan the transition from `from` to `to`: the optimal continuously safe blend, eased and timed
/// for `profile`, with look-at and field of view interpolated alike.
pub fn plan_move(
    scene: &Scene,
    from: &CameraPose,
    to: &CameraPose,
    side: Side,
    profile: &VehicleProfile,
    settings: &PlanSettings,
    workspace: &mut BlendWorkspace,
) -> Result<Plan, PlanError> {
    let problem = blend_problem(scene, from, to, side, settings);
    problem.validate()?;
    let blend = match workspace.solve(&problem) {
        BlendOutcome::Solved(s) => s,
        BlendOutcome::Infeasible { reason, blocked } => {
            return Err(PlanError::NoSafeBlend { reason, blocked });
        }
    };
    let mv = CameraMove {
        problem,
        paths: problem.basis(),
        w: blend.w.clone(),
        v: blend.v.clone(),
        look_at_m: [from.look_at_m, to.look_at_m],
        fov_rad: [from.fov_rad, to.fov_rad],
    };
    let trajectory = if settings.rest_point_allowance_m > 0.0 {
        let true_spheres: Vec<BlendSubject> = mv
            .problem
            .subjects
            .iter()
            .map(|s| BlendSubject {
                position_m: s.position_m,
                d_min_m: (s.d_min_m - settings.rest_point_allowance_m).max(0.0),
            })
            .collect();
        time_move_around(&mv, profile, settings.rate_hz, &true_spheres)?
    } else {
        time_move(&mv, profile, settings.rate_hz)?
    };
    Ok(Plan {
        problem,
        blend,
        trajectory,
    })
}

//! A whole plan from one camera pose to another (usually a composed shot): the blend problem the
//! scene poses, its optimal safe blend, and the timed, flyable trajectory.
//!
//! A flying vehicle is never exactly where it was sent: it may stand a few centimetres inside
//! the flight margin a caller grew the spheres by, or (a subject walked at it) inside a true
//! sphere. Such a start is not refused: that subject's sphere yields to the start's distance
//! for this move ([`Yield`]), so the camera never comes closer to that subject than it already
//! is, and the move ends on the shot, outside every grown sphere. Every other sphere, the
//! link-loss rule and the end are kept as given.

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
    /// The spheres that yielded to where the move starts (none for a start outside them all).
    pub yielded: Vec<Yield>,
}

/// A subject's sphere that yielded to a start within it: for this move the camera keeps the
/// start's distance from that subject instead of the sphere's radius.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Yield {
    pub subject: usize,
    /// The sphere as planned (with any margin), the true sphere (without it), and the start's
    /// distance it yielded to, m.
    pub planned_m: f64,
    pub true_m: f64,
    pub start_m: f64,
}

impl Yield {
    /// What the director is told, with the subject's name.
    /// Whether the start is inside the true sphere too (the margin alone did not cover it).
    pub fn inside_true_sphere(&self) -> bool {
        self.start_m < self.true_m
    }

    pub fn describe(&self, name: &str) -> String {
        if self.inside_true_sphere() {
            let depth_m = self.true_m - self.start_m;
            format!(
                "starts {depth_m:.2} m inside {name}'s safety sphere: the move leaves it, never \
                 closer to {name} than {:.2} m",
                self.start_m
            )
        } else {
            let depth_m = self.planned_m - self.start_m;
            format!(
                "starts {depth_m:.3} m inside {name}'s flight margin: it yields to {:.3} m for \
                 this move",
                self.start_m
            )
        }
    }
}

/// A start this much inside a sphere yields it to this much less than the start's distance, so
/// that the start itself is strictly outside.
const YIELD_CLEARANCE_M: f64 = 1e-6;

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
    #[error("no safe move from the camera's motion: {0}")]
    MovingStart(String),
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
    let mut problem = blend_problem(scene, from, to, side, settings);
    let yielded = yield_to_start(&mut problem, settings.rest_point_allowance_m);
    problem.validate()?;
    let blend = match workspace.solve(&problem) {
        BlendOutcome::Solved(s) => s,
        BlendOutcome::Infeasible { reason, blocked } => {
            return Err(PlanError::NoSafeBlend { reason, blocked });
        }
    };
    let mv = camera_move(&problem, &blend, from, to);
    let trajectory = if settings.rest_point_allowance_m > 0.0 || !yielded.is_empty() {
        // The link-loss rule keeps the true spheres (those without the margin); a yielded one
        // is no larger than the start's distance.
        let true_spheres: Vec<BlendSubject> = mv
            .problem
            .subjects
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let true_m = (scene.subjects[i].d_min_m - settings.rest_point_allowance_m).max(0.0);
                BlendSubject {
                    position_m: s.position_m,
                    d_min_m: true_m.min(s.d_min_m),
                }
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
        yielded,
    })
}

/// The untimed move of a solved blend from `from` to `to`.
pub fn camera_move(
    problem: &BlendProblem,
    blend: &BlendSolution,
    from: &CameraPose,
    to: &CameraPose,
) -> CameraMove {
    CameraMove {
        problem: *problem,
        paths: problem.basis(),
        w: blend.w.clone(),
        v: blend.v.clone(),
        look_at_m: [from.look_at_m, to.look_at_m],
        fov_rad: [from.fov_rad, to.fov_rad],
    }
}

/// Shrink each sphere the start stands inside to the start's distance (see the module's doc);
/// `margin_m` is how much of each radius is flight margin. A subject at the start itself
/// cannot yield (the problem stays invalid).
fn yield_to_start(problem: &mut BlendProblem, margin_m: f64) -> Vec<Yield> {
    let start = problem.start_m;
    let mut yielded = Vec::new();
    for (subject, s) in problem.subjects.iter_mut().enumerate() {
        let start_m = (start - s.position_m).norm();
        if start_m >= s.d_min_m || start_m.is_nan() || start_m <= YIELD_CLEARANCE_M {
            continue;
        }
        yielded.push(Yield {
            subject,
            planned_m: s.d_min_m,
            true_m: (s.d_min_m - margin_m).max(0.0),
            start_m,
        });
        s.d_min_m = start_m - YIELD_CLEARANCE_M;
    }
    yielded
}

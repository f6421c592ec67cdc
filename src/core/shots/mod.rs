//! Canonical static shots (paper section 6, DESIGN section 4): from the subjects, a shot type,
//! the primary subject and the session side to a safe camera pose with its diagnostics.
//!
//! Owns the composition rules: rule of thirds and lead room, shot sizes in heads, the line of
//! action and session side, the safety push-back with crop compensation, and the exact
//! two-point composition of over-the-shoulder shots with both eye points in the frame (searching
//! the pitch within the shot's range). The parameters of each shot type come from a
//! [`ShotLibrary`] (data, `assets/shots.toml`). A shot that cannot be made safe is an error,
//! never an unsafe pose: every returned pose is checked against every safety sphere, and an
//! over-the-shoulder pose against the frame.
//!
//! Composition, for a camera of yaw from `theta` and pitch `phi`: the framed point `E` (the
//! primary's eye point, or the mean of both eye points) goes to screen target `(x, y)` at depth
//! `z = N h_head / (2 (1 - y) t_v)` — the frame below the eye line at that depth holds `N` heads
//! (for `y = 1/3`, `z = 3 N h_head / (4 t_v)`) — so `C = E - ((2x-1) t_h z r + (1-2y) t_v z u + z f)`.

mod diagnostics;
pub mod library;
pub mod over_shoulder;
pub mod place;
#[cfg(test)]
mod tests;

use crate::core::geometry::{
    LineOfAction, Side, Vec3, horizontal_unit, rotate_about_up, signed_angle_about_up, up,
};
use crate::core::model::{CameraPose, Scene, Subject};
use crate::core::projection::{CameraBasis, Projector};

pub use diagnostics::{Crop, Shot, ShotWarning, SubjectView};
pub use library::{
    Distances, Frame, FramingRules, ShotDistance, ShotLibrary, ShotSpec, ShotType, ThetaFrom,
};
use over_shoulder::TwoPointProblem;
use place::{
    SAFETY_MARGIN_M, Sphere, fit_depth_m, min_clearance_m, place_camera, push_back_distance_m,
};

/// Step by which a single-subject shot's bearing turns toward the session side when lead room
/// would carry the camera across the line of action, degrees.
const BEARING_STEP_DEG: f64 = 5.0;

/// What to compose: the shot type, the primary subject (single-subject shots; default the first
/// subject) and the side of the line of action (default the session side).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShotRequest {
    pub shot: ShotType,
    pub primary: Option<usize>,
    pub side: Option<Side>,
}

/// Why no safe, well-composed pose exists.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ShotError {
    #[error("shot type {0} is not in the shot library")]
    NotInLibrary(ShotType),
    #[error("there is no subject number {0}")]
    NoSuchSubject(usize),
    #[error("the subjects stand one above the other: the line of action is undefined")]
    NoLineOfAction,
    #[error("cannot compose {shot}: {reason}")]
    CannotCompose { shot: ShotType, reason: String },
    #[error("cannot make {shot} safe: {reason}")]
    CannotMakeSafe { shot: ShotType, reason: String },
}

/// The side of the line of action a session starts on: the one that sees more faces.
pub fn session_side(scene: &Scene) -> Result<Side, ShotError> {
    let [a, b] = &scene.subjects;
    let line =
        LineOfAction::through(&a.position_m, &b.position_m).ok_or(ShotError::NoLineOfAction)?;
    Ok(line.side_seeing_more_faces(scene.subjects.iter().map(|s| &s.gaze)))
}

/// A composed (and, if need be, pushed back and cropped) camera before diagnostics.
#[derive(Clone, Copy, Debug)]
struct Composed {
    basis: CameraBasis,
    look_from_m: Vec3,
    tan_half_h: f64,
    /// The framed point (primary eye point, or mean eye point), its target on the frame and
    /// its depth.
    framed_m: Vec3,
    target: (f64, f64),
    depth_m: f64,
    /// Depth at which the uncropped frame has the shot's size (after any widening).
    reference_depth_m: f64,
    widened: bool,
}

/// Everything the composition of one request needs, resolved once.
struct Setting<'a> {
    scene: &'a Scene,
    spec: &'a ShotSpec,
    rules: &'a FramingRules,
    line: LineOfAction,
    side: Side,
    /// Primary and other subject indices (single-subject shots).
    primary: Option<(usize, usize)>,
    spheres: [Sphere; 2],
    tan_half_h_max: f64,
    heads: f64,
}

/// Compose `request` in `scene` with the parameters of `library`.
pub fn compose(
    scene: &Scene,
    library: &ShotLibrary,
    request: &ShotRequest,
) -> Result<Shot, ShotError> {
    let spec = library
        .spec(request.shot)
        .ok_or(ShotError::NotInLibrary(request.shot))?;
    let [a, b] = &scene.subjects;
    let line =
        LineOfAction::through(&a.position_m, &b.position_m).ok_or(ShotError::NoLineOfAction)?;
    let side = match request.side {
        Some(s) => s,
        None => session_side(scene)?,
    };
    let primary = match spec.frame {
        Frame::Both => None,
        Frame::Primary | Frame::OverShoulder => {
            let p = request.primary.unwrap_or(0);
            if p > 1 {
                return Err(ShotError::NoSuchSubject(p));
            }
            Some((p, 1 - p))
        }
    };
    let setting = Setting {
        scene,
        spec,
        rules: &library.framing,
        line,
        side,
        primary,
        spheres: scene.subjects.each_ref().map(|s| Sphere {
            centre_m: s.position_m,
            radius_m: s.d_min_m,
        }),
        tan_half_h_max: (0.5 * scene.camera.fov_max_rad).tan(),
        heads: library.distances.heads(spec.distance),
    };
    let composed = match spec.frame {
        Frame::Both | Frame::Primary => setting.compose_on_axis()?,
        Frame::OverShoulder => setting.compose_over_shoulder()?,
    };
    setting.verify(&composed)?;
    let framed_subjects: &[usize] = match (spec.frame, primary) {
        (Frame::Primary, Some((p, _))) => &[p][..],
        _ => &[0, 1][..],
    };
    let head_height_m = setting.framed_point().1;
    Ok(diagnostics::describe(diagnostics::Described {
        scene,
        rules: &library.framing,
        shot: request.shot,
        primary: primary.map(|(p, _)| p),
        side,
        pose: CameraPose {
            look_from_m: composed.look_from_m,
            look_at_m: composed.look_from_m + composed.basis.forward * composed.depth_m,
            fov_rad: 2.0 * composed.tan_half_h.atan(),
        },
        cropped: composed.depth_m > composed.reference_depth_m,
        widened: composed.widened,
        framed_m: composed.framed_m,
        framed_target: composed.target,
        head_height_m,
        nominal_heads: setting.heads,
        framed_subjects,
    }))
}

impl Setting<'_> {
    fn subject(&self, i: usize) -> &Subject {
        &self.scene.subjects[i]
    }

    fn aspect(&self) -> f64 {
        self.scene.camera.aspect
    }

    /// The framed point and the head height that sizes the shot.
    fn framed_point(&self) -> (Vec3, f64) {
        match self.primary {
            Some((p, _)) => (self.subject(p).position_m, self.subject(p).head_height_m()),
            None => {
                let [a, b] = &self.scene.subjects;
                (
                    0.5 * (a.position_m + b.position_m),
                    0.5 * (a.head_height_m() + b.head_height_m()),
                )
            }
        }
    }

    /// Uncropped depth that shows `heads` head heights below the eye line at target `y`.
    fn desired_depth_m(&self, head_height_m: f64) -> f64 {
        let tan_half_v = self.tan_half_h_max / self.aspect();
        self.heads * head_height_m / (2.0 * (1.0 - self.spec.target[1]) * tan_half_v)
    }

    /// Horizontal unit bearing from the framed point toward the camera, from `theta`.
    fn bearing(&self) -> Vec3 {
        let theta = self.spec.theta_deg.to_radians();
        let into_side = self.line.normal_into(self.side);
        // Toward the other subject (two-subject shots: toward B).
        let toward_other = match self.primary {
            Some((p, o)) => {
                horizontal_unit(&(self.subject(o).position_m - self.subject(p).position_m))
                    .unwrap_or(self.line.direction)
            }
            None => self.line.direction,
        };
        match self.spec.theta_from {
            ThetaFrom::LineNormal => into_side * theta.cos() + toward_other * theta.sin(),
            ThetaFrom::Line => toward_other * theta.cos() + into_side * theta.sin(),
            ThetaFrom::Gaze => {
                let p = self.primary.map_or(0, |(p, _)| p);
                let gaze = horizontal_unit(&self.subject(p).gaze).unwrap_or(toward_other);
                self.gaze_bearing(&gaze, &toward_other, &into_side, theta)
            }
        }
    }

    /// `theta` away from the gaze, turned toward the session side (toward the other subject when
    /// the gaze points straight into the session side), then kept at least `side_margin_deg`
    /// from the line of action on the session side.
    fn gaze_bearing(&self, gaze: &Vec3, toward_other: &Vec3, into_side: &Vec3, theta: f64) -> Vec3 {
        let turn = signed_angle_about_up(gaze, into_side);
        let sign = if turn.abs() > 1e-12 {
            turn.signum()
        } else {
            let t = signed_angle_about_up(gaze, toward_other);
            if t < 0.0 { -1.0 } else { 1.0 }
        };
        let bearing = rotate_about_up(gaze, sign * theta);
        let margin = self.rules.side_margin_deg.to_radians();
        if bearing.dot(into_side) >= margin.sin() {
            return bearing;
        }
        // Clamp onto the session side, next to the line direction nearest the gaze.
        let along = if gaze.dot(&self.line.direction) > 0.0
            || (gaze.dot(&self.line.direction) == 0.0
                && toward_other.dot(&self.line.direction) > 0.0)
        {
            self.line.direction
        } else {
            -self.line.direction
        };
        along * margin.cos() + into_side * margin.sin()
    }

    fn basis_from_bearing(&self, bearing: &Vec3) -> Result<CameraBasis, ShotError> {
        let phi = self.spec.phi_deg.to_radians();
        CameraBasis::looking_along(&(-bearing * phi.cos() + up() * phi.sin()))
            .ok_or_else(|| self.cannot_compose("the pitch leaves no defined camera basis".into()))
    }

    fn cannot_compose(&self, reason: String) -> ShotError {
        ShotError::CannotCompose {
            shot: self.spec.shot,
            reason,
        }
    }

    fn cannot_make_safe(&self, reason: String) -> ShotError {
        ShotError::CannotMakeSafe {
            shot: self.spec.shot,
            reason,
        }
    }

    /// Apex and single-subject shots: fixed orientation, exact single-point placement, widening
    /// (two subjects), then the push-back along `-f` with crop compensation.
    fn compose_on_axis(&self) -> Result<Composed, ShotError> {
        let preferred = self.bearing();
        if self.primary.is_none() {
            return self.compose_along(&preferred);
        }
        // Lead room puts the eyes off the optical axis, which shifts the camera sideways from its
        // bearing: near the line of action that can carry it across. Turn the bearing toward the
        // session side in small steps until the composed camera stands on the session side; the
        // last step is the perpendicular, which always does.
        let into_side = self.line.normal_into(self.side);
        let to_side = signed_angle_about_up(&preferred, &into_side);
        let step = BEARING_STEP_DEG.to_radians();
        let mut first = None;
        for k in 0.. {
            let turn = to_side.signum() * (f64::from(k) * step).min(to_side.abs());
            let result = self.compose_along(&rotate_about_up(&preferred, turn));
            if let Ok(c) = &result
                && self.on_session_side(&c.look_from_m)
            {
                return result;
            }
            let last = turn == to_side;
            first.get_or_insert(result);
            if last {
                break;
            }
        }
        first.expect("at least one bearing was tried")
    }

    fn on_session_side(&self, p_m: &Vec3) -> bool {
        self.line.signed_offset_m(p_m) * self.side.sign() > 0.0
    }

    /// Compose with the camera's horizontal bearing from the framed point fixed.
    fn compose_along(&self, bearing: &Vec3) -> Result<Composed, ShotError> {
        let (framed, head_h) = self.framed_point();
        let basis = self.basis_from_bearing(bearing)?;
        let x = match self.primary {
            None => self.spec.target[0],
            // Lead room: a subject facing screen right goes on the left third.
            Some((p, _)) => {
                if self.subject(p).gaze.dot(&basis.right) >= 0.0 {
                    self.spec.target[0]
                } else {
                    1.0 - self.spec.target[0]
                }
            }
        };
        let target = (x, self.spec.target[1]);
        let mut reference = self.desired_depth_m(head_h);
        let mut widened = false;
        if self.primary.is_none() {
            let eyes = self.scene.subjects.each_ref().map(|s| s.position_m);
            let fit = fit_depth_m(
                &framed,
                &eyes,
                &basis,
                x,
                self.tan_half_h_max,
                self.rules.frame_margin,
            );
            if fit > reference {
                reference = fit;
                widened = true;
            }
        }
        let th_max = self.tan_half_h_max;
        let start = place_camera(&framed, &basis, target, th_max, self.aspect(), reference);
        let mut back = push_back_distance_m(&start, &basis.forward, &self.spheres);
        // Rounding can leave the exact re-placement a hair inside: step out by the margin.
        for _ in 0..16 {
            let depth = reference + back;
            let resolution = reference / depth;
            if resolution < self.rules.min_resolution {
                return Err(self.cannot_make_safe(format!(
                    "the camera must stand {depth:.2} m back to clear the safety spheres, which \
                     needs a crop to {:.0}% of the frame width (the limit is {:.0}%)",
                    100.0 * resolution,
                    100.0 * self.rules.min_resolution
                )));
            }
            let th = th_max * resolution;
            let c = place_camera(&framed, &basis, target, th, self.aspect(), depth);
            if min_clearance_m(&c, &self.spheres) >= 0.0 {
                return Ok(Composed {
                    basis,
                    look_from_m: c,
                    tan_half_h: th,
                    framed_m: framed,
                    target,
                    depth_m: depth,
                    reference_depth_m: reference,
                    widened,
                });
            }
            back += SAFETY_MARGIN_M;
        }
        Err(self.cannot_make_safe("no safe position along the viewing axis".into()))
    }

    /// External shots: the exact two-point composition, searched over depth with the crop, at
    /// the shot's pitch or else the nearest pitch of its range that frames both subjects.
    fn compose_over_shoulder(&self) -> Result<Composed, ShotError> {
        let (p, o) = self.primary.expect("over-shoulder shots have a primary");
        let (primary_eye, other_eye) = (self.subject(p).position_m, self.subject(o).position_m);
        let head_h = self.subject(p).head_height_m();
        let bearing = self.bearing();
        let preferred = self.basis_from_bearing(&bearing)?;
        // The primary takes the third opposite the other subject (DESIGN section 4 tie-break).
        let other_right = (other_eye - primary_eye).dot(&preferred.right) >= 0.0;
        let [tx, ty] = self.spec.target;
        let ox = self
            .spec
            .other_target_x
            .expect("validated: over-shoulder shots have other_target_x");
        let (x1, x2) = if other_right == (tx < 0.5) {
            (tx, ox)
        } else {
            (1.0 - tx, 1.0 - ox)
        };
        let problem = TwoPointProblem {
            primary_eye_m: primary_eye,
            other_eye_m: other_eye,
            primary_target: (x1, ty),
            other_x: x2,
            other_window: self.spec.other_window(self.rules),
            pitch_rad: self.spec.phi_deg.to_radians(),
            aspect: self.aspect(),
            tan_half_h_max: self.tan_half_h_max,
            desired_depth_m: self.desired_depth_m(head_h),
            line: self.line,
            side: self.side,
            spheres: &self.spheres,
            preferred_bearing: bearing,
        };
        let max_depth = problem.desired_depth_m / self.rules.min_resolution;
        let bounds = self.spec.phi_bounds_deg();
        let pitches = over_shoulder::pitch_candidates_rad(self.spec.phi_deg, bounds);
        let pose = problem
            .solve_at_pitches(&pitches, max_depth)
            .map_err(|why| {
                let pitches = if bounds[0] == bounds[1] {
                    format!("at pitch {:.1}°", bounds[0])
                } else {
                    format!("at any pitch from {:.1}° to {:.1}°", bounds[0], bounds[1])
                };
                let [top, bottom] = problem.other_window.1;
                let reason = format!(
                    "no camera up to {max_depth:.1} m from {} (a crop to {:.0}% of the frame \
                     width) {pitches} frames {} at ({x1:.3}, {ty:.3}) with {} at x = {x2:.3} and \
                     y in [{top:.3}, {bottom:.3}]: {}",
                    self.subject(p).name,
                    100.0 * self.rules.min_resolution,
                    self.subject(p).name,
                    self.subject(o).name,
                    why.describe()
                );
                match why {
                    over_shoulder::Rejection::Unsafe => self.cannot_make_safe(reason),
                    _ => self.cannot_compose(reason),
                }
            })?;
        Ok(Composed {
            basis: pose.basis,
            look_from_m: pose.look_from_m,
            tan_half_h: pose.tan_half_h,
            framed_m: primary_eye,
            target: (x1, ty),
            depth_m: pose.depth_m,
            reference_depth_m: problem.desired_depth_m,
            widened: false,
        })
    }

    /// The last word on every pose: outside every sphere, on the session side, and (over the
    /// shoulder) with both eye points in the frame.
    fn verify(&self, c: &Composed) -> Result<(), ShotError> {
        let clearance = min_clearance_m(&c.look_from_m, &self.spheres);
        if clearance.is_nan() || clearance < 0.0 {
            return Err(self.cannot_make_safe(format!(
                "the pose is {:.3} m inside a safety sphere",
                -clearance
            )));
        }
        if !self.on_session_side(&c.look_from_m) {
            return Err(self.cannot_compose(format!(
                "the camera would stand on side {} of the line of action, not the session's side {}",
                self.side.crossed().as_i8(),
                self.side.as_i8()
            )));
        }
        if self.spec.frame == Frame::OverShoulder {
            let projector =
                Projector::from_basis(c.look_from_m, c.basis, c.tan_half_h, self.aspect());
            for s in &self.scene.subjects {
                if !projector
                    .project(&s.position_m)
                    .is_some_and(|e| e.in_frame())
                {
                    return Err(self.cannot_compose(format!(
                        "{}'s eye point would be out of the frame",
                        s.name
                    )));
                }
            }
        }
        Ok(())
    }
}

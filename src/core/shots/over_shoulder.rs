//! Exact two-point composition for over-the-shoulder (external) shots.
//!
//! Owns the closed-form yaw that puts the primary's eye point `E_p` at screen `(x1, y1)` with
//! depth `z` AND the other subject's eye point `E_o` at screen `x2`, for a given pitch and crop,
//! and the search over depth and pitch for a pose that keeps `E_o` inside its window —
//! the no-roll slice of Lino & Christie's toric space (2012, 2015). With the basis of yaw `psi`
//! and the camera placed for `E_p` (see `place`), `E_o` has camera coordinates
//! `x_o = D.r + (2x1-1) t_h z`, `z_o = D.f + z` with `D = E_o - E_p`, and `x_o = (2x2-1) t_h z_o`
//! reads, with `r = (sin psi, -cos psi, 0)` and `f = (cos phi cos psi, cos phi sin psi, sin phi)`:
//!
//! `A sin psi + B cos psi = K`, `A = D_x - k D_y`, `B = -D_y - k D_x`, `k = a2 t_h cos phi`,
//! `K = t_h (a2 sin phi D_z + z (a2 - a1))`, `a_i = 2 x_i - 1`,
//!
//! so `psi = asin(K / R) - delta` or `pi - asin(K / R) - delta` with `R = |(A, B)|`,
//! `delta = atan2(B, A)`. The subject's size is kept by the crop `t_h z = const`; the depth is
//! then searched upward from the desired one until a solution puts the camera behind the other
//! subject with the other's eye point inside its window (the frame less a margin, or the shot's
//! own range of y), on the session side and outside every safety sphere, and the boundary is
//! found by bisection, so the composition is exact at the pose returned.
//!
//! The yaw only fixes the other subject's screen x; its screen y follows from the pitch and the
//! depth. Looking down, the crop that holds the primary's size shows a frame only a few heads
//! tall at the primary, and the other subject, metres nearer the camera, sits far below it at any
//! depth once `s sin(phi)` (the separation across the optical axis) outgrows that frame: then no
//! depth works and only a shallower pitch does (a steeper one, when the other stands higher).
//! [`pitch_candidates_rad`] gives the pitches of the shot's range to try, nearest its own first,
//! and [`TwoPointProblem::solve_at_pitches`] takes the first that has a pose.

use crate::core::geometry::{LineOfAction, Side, Vec3, horizontal_unit};
use crate::core::projection::{CameraBasis, Projector};
use crate::core::shots::place::{SAFETY_MARGIN_M, Sphere, min_clearance_m, place_camera};

/// The fixed part of an over-the-shoulder problem.
#[derive(Clone, Copy, Debug)]
pub struct TwoPointProblem<'a> {
    pub primary_eye_m: Vec3,
    pub other_eye_m: Vec3,
    /// Screen target of the primary's eye point.
    pub primary_target: (f64, f64),
    /// Screen x of the other subject's eye point.
    pub other_x: f64,
    /// Where the other subject's eye point must be on screen: `([left, right], [top, bottom])`.
    pub other_window: ([f64; 2], [f64; 2]),
    pub pitch_rad: f64,
    pub aspect: f64,
    /// `tan(alpha_max / 2)`.
    pub tan_half_h_max: f64,
    /// Depth of the primary that gives the shot size uncropped, metres.
    pub desired_depth_m: f64,
    /// The line of action; the camera stays on `side` of it.
    pub line: LineOfAction,
    pub side: Side,
    pub spheres: &'a [Sphere],
    /// Preferred horizontal bearing from the primary to the camera (from theta).
    pub preferred_bearing: Vec3,
}

/// A solved pose: its basis, position, crop and depth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoPointPose {
    pub basis: CameraBasis,
    pub look_from_m: Vec3,
    pub tan_half_h: f64,
    pub depth_m: f64,
}

/// Why a candidate pose fails, in the order of the checks: a later variant got further. A search
/// that finds nothing reports the furthest any candidate got, the closest it came to a shot.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Rejection {
    /// The two screen targets are further apart than the subjects can appear from any yaw.
    NoYaw,
    /// The other subject is behind the camera or beyond the primary.
    OtherNotBetween,
    /// The other subject's eye point would be outside its window (the frame less its margin).
    OtherOutOfFrame,
    /// The camera would be on the wrong side of the line of action.
    WrongSide,
    /// The camera would be inside a safety sphere.
    Unsafe,
}

impl Rejection {
    pub fn describe(self) -> &'static str {
        match self {
            Rejection::NoYaw => {
                "the two screen targets are further apart than the subjects can appear"
            }
            Rejection::OtherNotBetween => {
                "the other subject would not stand between the camera and the primary"
            }
            Rejection::OtherOutOfFrame => {
                "the other subject's eye point would fall outside its part of the frame"
            }
            Rejection::WrongSide => "the camera would cross the line of action",
            Rejection::Unsafe => "the camera would be inside a safety sphere",
        }
    }
}

impl TwoPointProblem<'_> {
    /// The crop that keeps the primary's size at depth `z`.
    fn tan_half_h_at(&self, depth_m: f64) -> f64 {
        self.tan_half_h_max * self.desired_depth_m / depth_m
    }

    /// Both closed-form yaws at depth `z`, or none.
    pub fn yaws_rad(&self, depth_m: f64) -> Option<[f64; 2]> {
        let th = self.tan_half_h_at(depth_m);
        let d = self.other_eye_m - self.primary_eye_m;
        let a1 = 2.0 * self.primary_target.0 - 1.0;
        let a2 = 2.0 * self.other_x - 1.0;
        let (sp, cp) = self.pitch_rad.sin_cos();
        let k = a2 * th * cp;
        let a = d.x - k * d.y;
        let b = -d.y - k * d.x;
        let big_k = th * (a2 * sp * d.z + depth_m * (a2 - a1));
        let r = a.hypot(b);
        if r <= 0.0 || r.is_nan() || big_k.abs() > r {
            return None;
        }
        let delta = b.atan2(a);
        let s = (big_k / r).asin();
        Some([s - delta, std::f64::consts::PI - s - delta])
    }

    /// The best valid pose at depth `z`, or why there is none.
    pub fn pose_at(&self, depth_m: f64) -> Result<TwoPointPose, Rejection> {
        let th = self.tan_half_h_at(depth_m);
        let yaws = self.yaws_rad(depth_m).ok_or(Rejection::NoYaw)?;
        let mut best: Option<(f64, TwoPointPose)> = None;
        let mut why = Rejection::NoYaw;
        for yaw in yaws {
            let Some(basis) = CameraBasis::from_yaw_pitch(yaw, self.pitch_rad) else {
                continue;
            };
            let c = place_camera(
                &self.primary_eye_m,
                &basis,
                self.primary_target,
                th,
                self.aspect,
                depth_m,
            );
            let projector = Projector::from_basis(c, basis, th, self.aspect);
            let other_depth = projector.camera_coords(&self.other_eye_m).z;
            // In front of the camera by a real margin: as the other's depth goes to zero its
            // screen position goes singular, and a pose found there frames nothing.
            let other_distance = (self.other_eye_m - c).norm();
            if !(other_depth > 0.1 * other_distance && other_depth < depth_m) {
                why = why.max(Rejection::OtherNotBetween);
                continue;
            }
            // The yaw put its x on target; its y is whatever pitch and depth make it.
            let ([left, right], [top, bottom]) = self.other_window;
            if !projector
                .project(&self.other_eye_m)
                .is_some_and(|s| (left..=right).contains(&s.x) && (top..=bottom).contains(&s.y))
            {
                why = why.max(Rejection::OtherOutOfFrame);
                continue;
            }
            if self.line.signed_offset_m(&c) * self.side.sign() <= 0.0 {
                why = why.max(Rejection::WrongSide);
                continue;
            }
            if min_clearance_m(&c, self.spheres) < SAFETY_MARGIN_M {
                why = why.max(Rejection::Unsafe);
                continue;
            }
            let score = horizontal_unit(&(c - self.primary_eye_m))
                .map_or(-2.0, |b| b.dot(&self.preferred_bearing));
            let pose = TwoPointPose {
                basis,
                look_from_m: c,
                tan_half_h: th,
                depth_m,
            };
            if best.as_ref().is_none_or(|(s, _)| score > *s) {
                best = Some((score, pose));
            }
        }
        best.map(|(_, p)| p).ok_or(why)
    }

    /// The valid pose of smallest depth in `[desired, max_depth]`, found on a geometric grid
    /// (0.5 % steps) and refined by bisection to 1e-9 relative; or the furthest rejection seen.
    pub fn solve(&self, max_depth_m: f64) -> Result<TwoPointPose, Rejection> {
        let mut furthest = match self.pose_at(self.desired_depth_m) {
            Ok(p) => return Ok(p),
            Err(why) => why,
        };
        let mut lo = self.desired_depth_m;
        while lo < max_depth_m {
            let hi = (lo * 1.005).min(max_depth_m);
            match self.pose_at(hi) {
                Ok(best) => return Ok(self.bisect(lo, hi, best)),
                Err(why) => furthest = furthest.max(why),
            }
            lo = hi;
        }
        Err(furthest)
    }

    /// The valid pose nearest `lo` (invalid) in `(lo, hi]`, given the valid `best` at `hi`.
    fn bisect(&self, lo: f64, hi: f64, mut best: TwoPointPose) -> TwoPointPose {
        let (mut a, mut b) = (lo, hi);
        while (b - a) > 1e-9 * b {
            let mid = 0.5 * (a + b);
            match self.pose_at(mid) {
                Ok(p) => {
                    best = p;
                    b = mid;
                }
                Err(_) => a = mid,
            }
        }
        best
    }

    /// [`TwoPointProblem::solve`] at each of `pitches_rad` in turn (this problem's own pitch is
    /// ignored): the first pose found, or the furthest rejection over every pitch.
    pub fn solve_at_pitches(
        &self,
        pitches_rad: &[f64],
        max_depth_m: f64,
    ) -> Result<TwoPointPose, Rejection> {
        let mut furthest = Rejection::NoYaw;
        for &pitch_rad in pitches_rad {
            let at_pitch = TwoPointProblem { pitch_rad, ..*self };
            match at_pitch.solve(max_depth_m) {
                Ok(pose) => return Ok(pose),
                Err(why) => furthest = furthest.max(why),
            }
        }
        Err(furthest)
    }
}

/// Pitch search step, degrees: when the shot's own pitch frames no pose, the pitches of its range
/// are tried on this grid, nearest the shot's pitch first.
pub const PITCH_STEP_DEG: f64 = 5.0;

/// The pitches to try, radians: `nominal` and the bounds `[low, high]` (which hold it), and the
/// grid `nominal +- k PITCH_STEP_DEG` between them, nearest `nominal` first, the shallower of two
/// equally near first (the downward one of two equally shallow).
pub fn pitch_candidates_rad(nominal_deg: f64, [low_deg, high_deg]: [f64; 2]) -> Vec<f64> {
    let below = ((nominal_deg - low_deg) / PITCH_STEP_DEG).floor() as i64;
    let above = ((high_deg - nominal_deg) / PITCH_STEP_DEG).floor() as i64;
    let mut out: Vec<f64> = (-below..=above)
        .map(|k| nominal_deg + k as f64 * PITCH_STEP_DEG)
        .chain([low_deg, high_deg])
        .collect();
    out.sort_by(|a, b| {
        let key = |p: &f64| ((p - nominal_deg).abs(), p.abs(), *p);
        key(a)
            .partial_cmp(&key(b))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    out.dedup();
    out.into_iter().map(f64::to_radians).collect()
}

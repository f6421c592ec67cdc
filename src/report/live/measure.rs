//! What the live report measures, tick by tick and per run, from the recorded ticks.
//!
//! Per tick, from the camera the vehicle reported (its position, yaw and gimbal pitch, the
//! shot's field of view) against the subjects' true poses:
//! - the framing error of DESIGN section 10 ([`framing_error`]: the true framed point against
//!   its target, frame widths);
//! - the shot size: the heads visible below the framed point's eye line at its depth, as
//!   `core::shots` measures a composed shot (`(1 - s_y) 2 t_v z / h_head`), against the shot's
//!   own size where the subjects truly are (the shot composed on their true poses: the shot
//!   type's heads, more where it widens to fit both); the error is their ratio less one;
//! - the clearance to the true spheres: the reported position's distance to each subject's
//!   true head centre less its `d_min`, the least of the two.
//!
//! Per run: RMS, p95 and max of the framing error; RMS and max of the size error; the least
//! clearance; the peak of the commanded jerk (the setpoints' own, which the telemetry's rate
//! cannot resolve); the yaw-rate reversals of the commanded yaw rate (a reversal is a sign
//! change between rates of more than [`YAW_REVERSAL_RAD_S`] either way, slower rates in
//! between ignored); and the nearest-rank p50 and p99 of the controller's step time.

use crate::core::framing::{FramingSummary, ReportedCamera, framing_error};
use crate::core::geometry::Vec3;
use crate::core::live::LiveStatus;
use crate::core::model::Scene;
use crate::core::projection::{CameraBasis, MAX_PITCH_RAD, Projector};
use crate::core::shots::{ShotLibrary, ShotRequest, ShotType, compose, session_side};
use crate::core::stats::{percentile, rms};
use crate::sim::SceneScript;

use super::{Run, TickRecord};

/// The least commanded yaw rate whose sign counts for a reversal, rad/s (2 deg/s).
pub const YAW_REVERSAL_RAD_S: f64 = 2.0 * std::f64::consts::PI / 180.0;

/// One tick's figures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TickMeasure {
    pub t_s: f64,
    /// The tick's status: keeping, yielding, escaping, no-shot or hold.
    pub status: &'static str,
    /// Frame widths; `None` before the vehicle reported its camera.
    pub framing_error: Option<f64>,
    /// Heads below the eye line as seen from the reported camera.
    pub heads: Option<f64>,
    /// The shot's size where the subjects truly are, heads.
    pub target_heads: f64,
    /// `heads / target_heads - 1`.
    pub size_error: Option<f64>,
    /// Least distance to a true sphere, metres.
    pub clearance_m: Option<f64>,
    /// The commanded setpoint's jerk, m/s^3.
    pub jerk_m_s3: f64,
    /// The commanded yaw rate, rad/s.
    pub yaw_rate_rad_s: f64,
    pub step_us: f64,
}

/// A run's figures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunSummary {
    pub ticks: usize,
    pub framing: Option<FramingSummary>,
    pub size_rms: f64,
    pub size_max: f64,
    pub min_clearance_m: f64,
    pub peak_jerk_m_s3: f64,
    pub yaw_reversals: usize,
    pub step_p50_us: f64,
    pub step_p99_us: f64,
    /// Ticks that said hold (BRAKE).
    pub holds: usize,
}

fn status_name(status: &LiveStatus) -> &'static str {
    match status {
        LiveStatus::Keeping => "keeping",
        LiveStatus::Yielding { .. } => "yielding",
        LiveStatus::Escaping { .. } => "escaping",
        LiveStatus::NoShot(_) => "no-shot",
        LiveStatus::Hold(_) => "hold",
    }
}

/// Heads of `head_height_m` visible below `framed_m`'s eye line from `camera` with a lens of
/// `fov_rad` and `aspect`; `None` behind the camera.
pub fn apparent_heads(
    camera: &ReportedCamera,
    fov_rad: f64,
    aspect: f64,
    framed_m: &Vec3,
    head_height_m: f64,
) -> Option<f64> {
    let pitch_rad = camera.gimbal_pitch_rad.clamp(-MAX_PITCH_RAD, MAX_PITCH_RAD);
    let basis = CameraBasis::from_yaw_pitch(camera.yaw_rad, pitch_rad)?;
    let projector = Projector::from_basis(camera.position_m, basis, (0.5 * fov_rad).tan(), aspect);
    let s = projector.project(framed_m)?;
    let heads = (1.0 - s.y) * 2.0 * projector.tan_half_v * s.depth_m / head_height_m;
    heads.is_finite().then_some(heads)
}

/// What every tick of one run is measured in.
struct Setting<'a> {
    scene: &'a Scene,
    library: &'a ShotLibrary,
    request: ShotRequest,
    nominal_heads: f64,
}

impl Setting<'_> {
    /// The scene with its subjects where `record` says they truly were.
    fn true_scene(&self, record: &TickRecord) -> Scene {
        let mut scene = self.scene.clone();
        for (subject, truth) in scene.subjects.iter_mut().zip(&record.truth) {
            subject.position_m = truth.position_m;
            subject.gaze = truth.gaze;
        }
        scene
    }

    fn measure(&self, record: &TickRecord) -> TickMeasure {
        let truth = self.true_scene(record);
        let [a, b] = &truth.subjects;
        let (framed_m, head_height_m) = match record.framed {
            Some(p) => (
                truth.subjects[p].position_m,
                truth.subjects[p].head_height_m(),
            ),
            None => (
                0.5 * (a.position_m + b.position_m),
                0.5 * (a.head_height_m() + b.head_height_m()),
            ),
        };
        let target_heads = compose(&truth, self.library, &self.request)
            .map_or(self.nominal_heads, |shot| shot.heads_below_eye_line);
        let camera = record.camera.as_ref();
        let framing = &record.framing;
        let heads = camera.and_then(|c| {
            apparent_heads(c, framing.fov_rad, framing.aspect, &framed_m, head_height_m)
        });
        let clearance_m = camera.map(|c| {
            truth
                .subjects
                .iter()
                .map(|s| (c.position_m - s.position_m).norm() - s.d_min_m)
                .fold(f64::INFINITY, f64::min)
        });
        TickMeasure {
            t_s: record.t_s,
            status: status_name(&record.status),
            framing_error: camera.map(|c| framing_error(c, framing, &framed_m)),
            heads,
            target_heads,
            size_error: heads.map(|h| h / target_heads - 1.0),
            clearance_m,
            jerk_m_s3: record.commanded.jerk_m_s3.norm(),
            yaw_rate_rad_s: record.commanded.yaw_rate_rad_s,
            step_us: record.step_s * 1e6,
        }
    }
}

/// Sign changes between the rates faster than `threshold` either way.
pub fn reversals(rates: &[f64], threshold: f64) -> usize {
    let mut last = 0.0f64;
    let mut count = 0;
    for &r in rates.iter().filter(|r| r.abs() > threshold) {
        if last != 0.0 && r.signum() != last {
            count += 1;
        }
        last = r.signum();
    }
    count
}

/// The run's summary of `measures`.
pub fn summarise(measures: &[TickMeasure]) -> RunSummary {
    let framing: Vec<f64> = measures.iter().filter_map(|m| m.framing_error).collect();
    let size: Vec<f64> = measures.iter().filter_map(|m| m.size_error).collect();
    let steps: Vec<f64> = measures.iter().map(|m| m.step_us).collect();
    let rates: Vec<f64> = measures.iter().map(|m| m.yaw_rate_rad_s).collect();
    RunSummary {
        ticks: measures.len(),
        framing: FramingSummary::of(&framing),
        size_rms: rms(&size),
        size_max: size.iter().map(|e| e.abs()).fold(f64::NAN, f64::max),
        min_clearance_m: measures
            .iter()
            .filter_map(|m| m.clearance_m)
            .fold(f64::NAN, f64::min),
        peak_jerk_m_s3: measures.iter().map(|m| m.jerk_m_s3).fold(0.0, f64::max),
        yaw_reversals: reversals(&rates, YAW_REVERSAL_RAD_S),
        step_p50_us: percentile(&steps, 0.50),
        step_p99_us: percentile(&steps, 0.99),
        holds: measures.iter().filter(|m| m.status == "hold").count(),
    }
}

/// Measure one flight of `shot` in `scene` while the subjects moved as `script` says.
pub fn measure_run(
    script: SceneScript,
    shot: ShotType,
    ticks: Vec<TickRecord>,
    stopped: Option<String>,
    scene: &Scene,
    library: &ShotLibrary,
) -> Run {
    let setting = Setting {
        scene,
        library,
        request: ShotRequest {
            shot,
            primary: None,
            side: session_side(scene).ok(),
        },
        nominal_heads: library
            .spec(shot)
            .map_or(f64::NAN, |spec| library.distances.heads(spec.distance)),
    };
    let measures: Vec<TickMeasure> = ticks.iter().map(|t| setting.measure(t)).collect();
    let summary = summarise(&measures);
    Run {
        script,
        shot,
        ticks,
        stopped,
        measures,
        summary,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reversals_count_sign_changes_above_the_threshold_only() {
        assert_eq!(reversals(&[0.1, 0.2, -0.1, -0.3, 0.2], 0.05), 2);
        // Slow wobbles around zero are not reversals, and do not reset the last sign.
        assert_eq!(reversals(&[0.1, 0.01, -0.01, 0.0, 0.2], 0.05), 0);
        assert_eq!(reversals(&[0.1, -0.01, -0.2], 0.05), 1);
        assert_eq!(reversals(&[], 0.05), 0);
    }

    #[test]
    fn a_level_camera_sees_the_heads_its_depth_gives() {
        // Looking east from the origin at a point on the axis 12 m away: s_y = 1/2, so the
        // frame below the eye line holds t_v z / h heads.
        let camera = ReportedCamera {
            position_m: Vec3::zeros(),
            yaw_rad: 0.0,
            gimbal_pitch_rad: 0.0,
        };
        let fov_rad = 60f64.to_radians();
        let aspect = 16.0 / 9.0;
        let heads = apparent_heads(&camera, fov_rad, aspect, &Vec3::new(12.0, 0.0, 0.0), 0.25)
            .expect("in front");
        let t_v = (0.5 * fov_rad).tan() / aspect;
        assert!((heads - t_v * 12.0 / 0.25).abs() < 1e-9, "{heads}");
        let behind = apparent_heads(&camera, fov_rad, aspect, &Vec3::new(-1.0, 0.0, 0.0), 0.25);
        assert_eq!(behind, None);
    }
}

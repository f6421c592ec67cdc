//! The path script: a walker moving as a unicycle through a list of legs, started on command.
//!
//! Owns [`PathScript`] and [`PathLeg`] (what the walker does) and [`PathPlan`] (the script laid
//! out from a start heading, evaluated as jets). Over each leg the walking speed, the turn rate
//! of the walking direction and the gaze offset go from the previous leg's values (at the start:
//! all 0) to the leg's own with the C2 quintic smoothstep over the leg's first `blend_s`, then
//! hold; after the last leg its values hold for ever. The walking heading is the integral of
//! the turn rate and the distance walked the integral of the speed, both exact (the smoothstep
//! integrates in closed form). The ground velocity `speed · (sin h, cos h)` (east, north) and
//! its acceleration are exact too; only the position needs quadrature, and only inside the
//! blends: there it is tabulated at about 100 Hz with 5-point Gauss-Legendre and read back with
//! quintic Hermite interpolation from the knots' exact value, velocity and acceleration (error
//! far below a micrometre). Where speed and turn rate hold, the walker is on an exact circular
//! arc (or line). The head bobs once per 0.65 m step, 1.5 cm at a walking pace of 1.4 m/s and
//! `2r / (1 + r²)` of that at `r` times the pace: still when standing, flatter at a jog, C2.
//! The reported heading is the gaze: walking heading plus gaze offset; pitch and roll are 0.

use std::f64::consts::TAU;

use super::jet::Jet;
use super::motion::{HEAD_BOB_M, Quintic, STEP_LENGTH_M};

/// One stretch of a path: where speed, turn rate and gaze offset go and how fast.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathLeg {
    /// How long the leg lasts (the last leg's values hold after it). Not finite or negative is 0.
    pub duration_s: f64,
    /// How long the change from the previous leg's values takes, at most `duration_s` (and
    /// [`MAX_BLEND_S`]); 0 is a step.
    pub blend_s: f64,
    /// Walking speed along the walking heading (negative walks backwards).
    pub speed_m_s: f64,
    /// Turn rate of the walking heading, compass sense (positive turns right, clockwise).
    pub yaw_rate_rad_s: f64,
    /// The gaze (reported heading) minus the walking heading.
    pub gaze_offset_rad: f64,
}

/// A walker's legs, in order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PathScript {
    pub legs: Vec<PathLeg>,
}

impl PathScript {
    pub fn new(legs: Vec<PathLeg>) -> Self {
        Self { legs }
    }

    /// From the start to the end of the last leg: every blend is done by then.
    pub fn duration_s(&self) -> f64 {
        self.legs
            .iter()
            .map(|leg| leg_duration_s(leg.duration_s))
            .sum()
    }

    /// The largest walking speed of any leg (the blends never exceed it), m/s.
    pub fn top_speed_m_s(&self) -> f64 {
        self.legs
            .iter()
            .map(|leg| leg.speed_m_s.abs())
            .fold(0.0, f64::max)
    }
}

/// The longest blend; longer ones are shortened to it (it bounds the position table).
pub const MAX_BLEND_S: f64 = 600.0;
/// The spacing the position table's knots aim at (inside a blend they divide it evenly).
const TABLE_STEP_S: f64 = 0.01;
/// The walking pace the 1.5 cm head bob is scaled to.
const BOB_REFERENCE_SPEED_M_S: f64 = 1.4;
/// Gauss-Legendre nodes on [-1, 1] and their weights, 5 points (exact to degree 9).
const GAUSS_NODES: [f64; 5] = [
    -0.906_179_845_938_664,
    -0.538_469_310_105_683_1,
    0.0,
    0.538_469_310_105_683_1,
    0.906_179_845_938_664,
];
const GAUSS_WEIGHTS: [f64; 5] = [
    0.236_926_885_056_189_1,
    0.478_628_670_499_366_5,
    0.568_888_888_888_888_9,
    0.478_628_670_499_366_5,
    0.236_926_885_056_189_1,
];

fn leg_duration_s(duration_s: f64) -> f64 {
    if duration_s.is_finite() {
        duration_s.max(0.0)
    } else {
        0.0
    }
}

/// The walker's state a path's evaluation yields: ground offset from the start (east, north)
/// and head bob (up), and the gaze heading.
#[derive(Clone, Copy, Debug)]
pub(super) struct PathPose {
    pub offset_m: [Jet; 3],
    pub gaze_heading_rad: Jet,
}

/// One knot of a blend's position table: east and north with their exact rates.
#[derive(Clone, Copy, Debug)]
struct Knot {
    east: Jet,
    north: Jet,
}

/// One leg laid out: its profiles, the integrals at its start and its blend's position table.
#[derive(Clone, Debug)]
struct LegPlan {
    start_s: f64,
    duration_s: f64,
    blend_s: f64,
    speed: Quintic,
    yaw_rate: Quintic,
    gaze_offset: Quintic,
    /// Distance walked and walking heading (compass) at the leg's start.
    start_distance_m: f64,
    start_heading_rad: f64,
    /// Knots evenly over `[0, blend_s]`, the first at the leg's start position (one knot for no
    /// blend).
    table: Vec<Knot>,
}

/// The walking state at one instant, without the position.
struct WalkState {
    speed: Jet,
    heading: Jet,
    distance: Jet,
    gaze_offset: Jet,
}

impl LegPlan {
    fn state(&self, tau_s: f64) -> WalkState {
        let integrated = |q: &Quintic, base: f64| {
            let now = q.at(tau_s);
            Jet {
                value: base + q.integral(tau_s),
                rate: now.value,
                accel: now.rate,
            }
        };
        WalkState {
            speed: self.speed.at(tau_s),
            heading: integrated(&self.yaw_rate, self.start_heading_rad),
            distance: integrated(&self.speed, self.start_distance_m),
            gaze_offset: self.gaze_offset.at(tau_s),
        }
    }

    /// Ground velocity east and north as jets (value: velocity, rate: acceleration).
    fn velocity(&self, tau_s: f64) -> [Jet; 2] {
        let state = self.state(tau_s);
        [
            state.speed * state.heading.sin(),
            state.speed * state.heading.cos(),
        ]
    }

    fn knot_spacing_s(&self) -> f64 {
        match self.table.len() {
            0 | 1 => 0.0,
            n => self.blend_s / (n - 1) as f64,
        }
    }

    /// Position east and north at `tau_s >= 0` after the leg's start.
    fn position_m(&self, tau_s: f64) -> [f64; 2] {
        if tau_s < self.blend_s {
            let h = self.knot_spacing_s();
            let k = ((tau_s / h) as usize).min(self.table.len() - 2);
            let (a, b) = (&self.table[k], &self.table[k + 1]);
            let u = (tau_s - k as f64 * h) / h;
            return [
                hermite5(a.east, b.east, h, u),
                hermite5(a.north, b.north, h, u),
            ];
        }
        let end = self.table[self.table.len() - 1];
        let held = self.state(self.blend_s);
        let chord = arc_chord_m(
            held.speed.value,
            held.yaw_rate_value(),
            held.heading.value,
            tau_s - self.blend_s,
        );
        [end.east.value + chord[0], end.north.value + chord[1]]
    }

    /// The knot at `tau_s` given its position.
    fn knot(&self, tau_s: f64, position_m: [f64; 2]) -> Knot {
        let [east, north] = self.velocity(tau_s);
        let jet = |value: f64, v: Jet| Jet {
            value,
            rate: v.value,
            accel: v.rate,
        };
        Knot {
            east: jet(position_m[0], east),
            north: jet(position_m[1], north),
        }
    }

    /// Tabulate the blend from the leg's start position.
    fn build_table(&mut self, start_m: [f64; 2]) {
        let intervals = (self.blend_s / TABLE_STEP_S).ceil() as usize;
        let h = if intervals == 0 {
            0.0
        } else {
            self.blend_s / intervals as f64
        };
        let mut position_m = start_m;
        self.table = vec![self.knot(0.0, position_m)];
        for k in 0..intervals {
            let step = self.displacement_m(k as f64 * h, h);
            position_m = [position_m[0] + step[0], position_m[1] + step[1]];
            // The last knot sits exactly at the blend's end.
            let tau_s = if k + 1 == intervals {
                self.blend_s
            } else {
                (k + 1) as f64 * h
            };
            self.table.push(self.knot(tau_s, position_m));
        }
    }

    /// The ground displacement over `[from_s, from_s + h_s]`, by Gauss-Legendre.
    fn displacement_m(&self, from_s: f64, h_s: f64) -> [f64; 2] {
        let mid_s = from_s + 0.5 * h_s;
        GAUSS_NODES
            .iter()
            .zip(GAUSS_WEIGHTS)
            .fold([0.0, 0.0], |sum, (x, w)| {
                let [e, n] = self.velocity(mid_s + 0.5 * h_s * x);
                let weight = 0.5 * h_s * w;
                [sum[0] + weight * e.value, sum[1] + weight * n.value]
            })
    }
}

impl WalkState {
    fn yaw_rate_value(&self) -> f64 {
        self.heading.rate
    }
}

/// The chord of an arc walked at a constant `speed_m_s` and turn rate for `dt_s` from compass
/// heading `heading_rad`: east, north. Exact for every turn rate, 0 included (a line).
fn arc_chord_m(speed_m_s: f64, yaw_rate_rad_s: f64, heading_rad: f64, dt_s: f64) -> [f64; 2] {
    let half_turn_rad = 0.5 * yaw_rate_rad_s * dt_s;
    let sinc = if half_turn_rad == 0.0 {
        1.0
    } else {
        half_turn_rad.sin() / half_turn_rad
    };
    let length_m = speed_m_s * dt_s * sinc;
    let (s, c) = (heading_rad + half_turn_rad).sin_cos();
    [length_m * s, length_m * c]
}

/// The head bob's amplitude at `speed`: [`HEAD_BOB_M`] at the reference pace, 0 standing.
fn bob_amplitude_m(speed: Jet) -> Jet {
    let r = speed * (1.0 / BOB_REFERENCE_SPEED_M_S);
    r * (r * r + 1.0).recip() * (2.0 * HEAD_BOB_M)
}

/// The quintic Hermite interpolant between `a` at 0 and `b` at `h_s` (values, rates and
/// accelerations), at the fraction `u` of the way.
fn hermite5(a: Jet, b: Jet, h_s: f64, u: f64) -> f64 {
    let (u2, u3) = (u * u, u * u * u);
    let (u4, u5) = (u3 * u, u3 * u2);
    let h2 = h_s * h_s;
    a.value * (1.0 - 10.0 * u3 + 15.0 * u4 - 6.0 * u5)
        + a.rate * h_s * (u - 6.0 * u3 + 8.0 * u4 - 3.0 * u5)
        + a.accel * h2 * (0.5 * u2 - 1.5 * u3 + 1.5 * u4 - 0.5 * u5)
        + b.accel * h2 * (0.5 * u3 - u4 + 0.5 * u5)
        + b.rate * h_s * (-4.0 * u3 + 7.0 * u4 - 3.0 * u5)
        + b.value * (10.0 * u3 - 15.0 * u4 + 6.0 * u5)
}

/// A [`PathScript`] laid out from a start heading, ready to evaluate at any time since its start.
#[derive(Clone, Debug)]
pub(super) struct PathPlan {
    /// At least one leg (an empty script is one standing leg).
    legs: Vec<LegPlan>,
}

impl PathPlan {
    pub(super) fn new(script: &PathScript, start_heading_rad: f64) -> Self {
        let standing = [PathLeg {
            duration_s: 0.0,
            blend_s: 0.0,
            speed_m_s: 0.0,
            yaw_rate_rad_s: 0.0,
            gaze_offset_rad: 0.0,
        }];
        let legs = if script.legs.is_empty() {
            &standing[..]
        } else {
            &script.legs[..]
        };
        let mut plans: Vec<LegPlan> = Vec::with_capacity(legs.len());
        for leg in legs {
            let plan = match plans.last() {
                None => first_leg(leg, start_heading_rad),
                Some(previous) => next_leg(previous, leg),
            };
            plans.push(plan);
        }
        Self { legs: plans }
    }

    /// The pose `tau_s` after the path's start (before it: the start).
    pub(super) fn at(&self, tau_s: f64) -> PathPose {
        let tau_s = tau_s.max(0.0);
        let index = self.legs.partition_point(|leg| leg.start_s <= tau_s);
        let leg = &self.legs[index.saturating_sub(1)];
        let local_s = tau_s - leg.start_s;
        let state = leg.state(local_s);
        let [east_v, north_v] = leg.velocity(local_s);
        let [east_m, north_m] = leg.position_m(local_s);
        let position = |value: f64, v: Jet| Jet {
            value,
            rate: v.value,
            accel: v.rate,
        };
        let step_phase = state.distance * (TAU / STEP_LENGTH_M);
        let bob = bob_amplitude_m(state.speed) * step_phase.sin();
        PathPose {
            offset_m: [position(east_m, east_v), position(north_m, north_v), bob],
            gaze_heading_rad: state.heading + state.gaze_offset,
        }
    }
}

/// `leg` laid out from `start_s`, blending from the state `from` (the previous leg's end) at
/// ground offset `start_m`.
fn lay_out(leg: &PathLeg, start_s: f64, from: &WalkState, start_m: [f64; 2]) -> LegPlan {
    let duration_s = leg_duration_s(leg.duration_s);
    let blend_s = if leg.blend_s.is_finite() {
        leg.blend_s.clamp(0.0, duration_s.min(MAX_BLEND_S))
    } else {
        0.0
    };
    let blend = |from: f64, to: f64| Quintic::new(Jet::constant(from), to, blend_s);
    let mut plan = LegPlan {
        start_s,
        duration_s,
        blend_s,
        speed: blend(from.speed.value, leg.speed_m_s),
        yaw_rate: blend(from.yaw_rate_value(), leg.yaw_rate_rad_s),
        gaze_offset: blend(from.gaze_offset.value, leg.gaze_offset_rad),
        start_distance_m: from.distance.value,
        start_heading_rad: from.heading.value,
        table: Vec::new(),
    };
    plan.build_table(start_m);
    plan
}

fn first_leg(leg: &PathLeg, start_heading_rad: f64) -> LegPlan {
    let rest = WalkState {
        speed: Jet::constant(0.0),
        heading: Jet::constant(start_heading_rad),
        distance: Jet::constant(0.0),
        gaze_offset: Jet::constant(0.0),
    };
    lay_out(leg, 0.0, &rest, [0.0, 0.0])
}

fn next_leg(previous: &LegPlan, leg: &PathLeg) -> LegPlan {
    let end_s = previous.duration_s;
    let state = previous.state(end_s);
    lay_out(
        leg,
        previous.start_s + end_s,
        &state,
        previous.position_m(end_s),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::geometry::Vec3;
    use crate::sim::piksi::jet::{rate3, value3};
    use crate::sim::piksi::motion::{EYE_HEIGHT_M, Motion, MotionScript, Trajectory};

    fn leg(duration_s: f64, blend_s: f64, speed_m_s: f64, yaw_rate_rad_s: f64) -> PathLeg {
        PathLeg {
            duration_s,
            blend_s,
            speed_m_s,
            yaw_rate_rad_s,
            gaze_offset_rad: 0.0,
        }
    }

    /// Stand, turn in place, walk, turn while walking and looking aside, jog, stop.
    fn busy_script() -> PathScript {
        PathScript::new(vec![
            leg(1.0, 0.0, 0.0, 0.0),
            leg(2.0, 1.5, 0.0, 0.8),
            leg(3.0, 1.2, 1.4, 0.0),
            PathLeg {
                gaze_offset_rad: -0.9,
                ..leg(4.0, 2.0, 1.1, -0.4)
            },
            leg(3.0, 0.7, 3.0, 0.1),
            leg(2.0, 2.0, 0.0, 0.0),
        ])
    }

    fn started(script: PathScript, start_m: Vec3, heading_rad: f64) -> Trajectory {
        let mut trajectory = Trajectory::new(Motion::new(
            MotionScript::Path(script),
            start_m,
            heading_rad,
        ));
        assert!(trajectory.start_path(0.0));
        trajectory
    }

    #[test]
    fn path_jets_agree_with_their_finite_differences() {
        let trajectory = started(busy_script(), Vec3::new(3.0, -2.0, 0.5), 2.0);
        let h = 2e-5;
        let mut t_s = 0.013;
        while t_s < 18.0 {
            let (a, b, c) = (
                trajectory.at(t_s - h),
                trajectory.at(t_s),
                trajectory.at(t_s + h),
            );
            for k in 0..3 {
                let rate = (c.head_m[k].value - a.head_m[k].value) / (2.0 * h);
                let accel = (c.head_m[k].rate - a.head_m[k].rate) / (2.0 * h);
                assert!(
                    (rate - b.head_m[k].rate).abs() < 1e-6,
                    "t {t_s} axis {k} rate"
                );
                assert!(
                    (accel - b.head_m[k].accel).abs() < 1e-5,
                    "t {t_s} axis {k} accel {accel} {:?}",
                    b.head_m[k]
                );
            }
            let heading_rate = (c.heading_rad.value - a.heading_rad.value) / (2.0 * h);
            let heading_accel = (c.heading_rad.rate - a.heading_rad.rate) / (2.0 * h);
            assert!(
                (heading_rate - b.heading_rad.rate).abs() < 1e-6,
                "t {t_s} heading"
            );
            assert!(
                (heading_accel - b.heading_rad.accel).abs() < 1e-5,
                "t {t_s} heading"
            );
            t_s += 0.0937;
        }
    }

    #[test]
    fn positions_are_the_integral_of_the_velocity() {
        // Simpson's rule on the exact velocity, 1 ms steps, against the table and the arcs.
        let trajectory = started(busy_script(), Vec3::zeros(), -0.6);
        let step_s = 1e-3;
        let velocity = |t: f64| rate3(&trajectory.at(t).head_m);
        let mut integral = value3(&trajectory.at(0.0).head_m);
        for i in 0..20_000 {
            let t0 = i as f64 * step_s;
            integral += (velocity(t0) + 4.0 * velocity(t0 + 0.5 * step_s) + velocity(t0 + step_s))
                * (step_s / 6.0);
            if i % 97 == 0 || i == 19_999 {
                let head = value3(&trajectory.at(t0 + step_s).head_m);
                assert!(
                    (head - integral).norm() < 1e-6,
                    "t {} off {}",
                    t0 + step_s,
                    (head - integral).norm()
                );
            }
        }
    }

    #[test]
    fn a_straight_leg_covers_its_speed_times_the_time_after_the_blend() {
        let heading_rad = 0.7;
        let trajectory = started(
            PathScript::new(vec![leg(10.0, 2.0, 1.4, 0.0)]),
            Vec3::new(1.0, 1.0, 0.0),
            heading_rad,
        );
        let forward = Vec3::new(heading_rad.sin(), heading_rad.cos(), 0.0);
        let ground = |t: f64| value3(&trajectory.at(t).head_m) - Vec3::new(1.0, 1.0, 0.0);
        for t_s in [2.0, 3.3, 7.9, 10.0, 14.0] {
            let along_m = ground(t_s).dot(&forward);
            // The blend loses half its length: a smoothstep's mean is one half.
            assert!(
                (along_m - 1.4 * (t_s - 1.0)).abs() < 1e-9,
                "t {t_s}: {along_m}"
            );
            assert!((ground(t_s) - along_m * forward).xy().norm() < 1e-9);
            assert!((ground(t_s) - ground(2.0)).dot(&forward) - 1.4 * (t_s - 2.0) < 1e-9);
            let pose = trajectory.at(t_s);
            assert!((rate3(&pose.head_m).xy() - 1.4 * forward.xy()).norm() < 1e-12);
            assert!((pose.heading_rad.value - heading_rad).abs() < 1e-12);
        }
    }

    #[test]
    fn a_constant_turn_rate_traces_a_circle_of_speed_over_turn_rate() {
        let heading_rad = -1.1;
        let start_m = Vec3::new(-4.0, 2.0, 0.0);
        let trajectory = started(
            PathScript::new(vec![leg(30.0, 3.0, 1.0, 0.5)]),
            start_m,
            heading_rad,
        );
        // Turning right (clockwise): the centre is 2 m to the right of the start heading.
        let right = Vec3::new(heading_rad.cos(), -heading_rad.sin(), 0.0);
        let centre = start_m + 2.0 * right;
        let mut t_s = 0.0;
        while t_s < 40.0 {
            let pose = trajectory.at(t_s);
            let radius_m = (value3(&pose.head_m) - centre).xy().norm();
            assert!((radius_m - 2.0).abs() < 1e-6, "t {t_s}: r {radius_m}");
            t_s += 0.173;
        }
    }

    #[test]
    fn a_path_stands_until_started_and_starts_once() {
        let start_m = Vec3::new(1.0, 2.0, 0.0);
        let mut trajectory =
            Trajectory::new(Motion::new(MotionScript::Path(busy_script()), start_m, 0.4));
        assert_eq!(trajectory.path_started_s(), None);
        for t_s in [0.0, 5.0, 100.0] {
            let pose = trajectory.at(t_s);
            assert_eq!(
                value3(&pose.head_m),
                start_m + Vec3::new(0.0, 0.0, EYE_HEIGHT_M)
            );
            assert_eq!(rate3(&pose.head_m), Vec3::zeros());
            assert_eq!(pose.heading_rad, Jet::constant(0.4));
        }
        assert!(trajectory.start_path(5.0));
        assert!(!trajectory.start_path(7.0));
        assert_eq!(trajectory.path_started_s(), Some(5.0));
        // Still standing up to the start, walking after it (the busy script turns from 1 s on).
        assert_eq!(trajectory.at(5.0).heading_rad.value, 0.4);
        assert!(trajectory.at(7.0).heading_rad.value > 0.5);
        let mut standing = Trajectory::new(Motion::new(MotionScript::Standing, start_m, 0.4));
        assert!(!standing.start_path(0.0));
    }

    #[test]
    fn after_the_last_leg_its_speed_and_turn_rate_hold() {
        let script = PathScript::new(vec![leg(2.0, 1.0, 1.4, 0.0), leg(2.0, 1.0, 0.0, 0.0)]);
        assert_eq!(script.duration_s(), 4.0);
        assert_eq!(script.top_speed_m_s(), 1.4);
        let trajectory = started(script, Vec3::zeros(), 0.0);
        let end = trajectory.at(4.0);
        assert!((value3(&end.head_m).y - 1.4 * 2.0).abs() < 1e-9);
        for t_s in [4.0, 9.0, 1e4] {
            let pose = trajectory.at(t_s);
            assert!((value3(&pose.head_m) - value3(&end.head_m)).norm() < 1e-12);
            assert!(rate3(&pose.head_m).norm() < 1e-12);
        }
        let empty = started(PathScript::default(), Vec3::zeros(), 0.3);
        assert_eq!(empty.at(3.0).heading_rad, Jet::constant(0.3));
    }

    #[test]
    fn the_gaze_is_the_walking_heading_plus_the_blended_offset() {
        let script = PathScript::new(vec![PathLeg {
            gaze_offset_rad: 0.5,
            ..leg(4.0, 2.0, 1.0, 0.0)
        }]);
        let trajectory = started(script, Vec3::zeros(), 1.0);
        assert_eq!(trajectory.at(0.0).heading_rad.value, 1.0);
        assert!((trajectory.at(1.0).heading_rad.value - 1.25).abs() < 1e-12);
        assert!((trajectory.at(3.0).heading_rad.value - 1.5).abs() < 1e-12);
        // It walks along the walking heading, not the gaze.
        let v = rate3(&trajectory.at(3.0).head_m);
        assert!((v.x.atan2(v.y) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_simulated_piksi_starts_its_path_once_and_not_in_the_past() {
        use crate::sim::piksi::{NoiseProfile, PiksiConfig, SimError, SimPiksi};
        use crate::sim::solo::config::DEFAULT_HOME;
        let config = |script: MotionScript| {
            let motion = Motion::new(script, Vec3::zeros(), 0.0);
            PiksiConfig::new(7, NoiseProfile::rtk(), motion, DEFAULT_HOME, 1)
        };
        let mut standing = SimPiksi::new(config(MotionScript::Standing));
        assert!(matches!(standing.start_path(0.0), Err(SimError::NotPath)));
        let mut walker = SimPiksi::new(config(MotionScript::Path(busy_script())));
        walker.advance_to(2.0);
        assert!(matches!(walker.start_path(1.0), Ok(true)));
        assert_eq!(walker.path_started_s(), Some(2.0));
        assert!(matches!(walker.start_path(3.0), Ok(false)));
        assert_eq!(walker.path_started_s(), Some(2.0));
        assert!(walker.truth(9.0).head_velocity_m_s.norm() > 1.0);
    }
}

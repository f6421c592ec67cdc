//! Link-loss safety (DESIGN section 9): where the vehicle goes if the setpoint stream dies at one
//! sample of a trajectory, and whether it stays out of every subject's safety sphere on the way.
//!
//! Owns: the drift-and-brake model ([`Excursion`]), its clearance to the spheres, the usage ratio
//! the limit check reports as [`Limit::LinkLossRestPoint`](super::Limit::LinkLossRestPoint), and
//! the shortest duration at which one sample keeps it (the duration search's per-sample bound).
//! Pure.
//!
//! The model. The console streams position, velocity and acceleration setpoints. In GUIDED,
//! ArduCopter 4 advances the last one on its own until GUID_TIMEOUT `T_g` has passed without a
//! new one (`AC_PosControl::input_pos_vel_accel_xy` integrates the target:
//! `q(t) = p + v t + a t^2 / 2`), then zeroes the velocity and acceleration targets and stops at
//! the frozen position target `q(T_g)`. The stop is modelled as braking in a straight line along
//! the velocity it had reached, `w = v + a T_g`, at a constant `a_b` (the profile's conservative
//! figure), so the vehicle flies
//!
//! ```text
//! drift:  q(t) = p + v t + a t^2 / 2,   0 <= t <= T_g
//! brake:  q(T_g) + w_hat s,             0 <= s <= |w|^2 / (2 a_b)
//! ```
//!
//! and comes to rest at the brake segment's end. With no acceleration (ArduCopter 3.x, or a
//! setpoint without one) the drift is straight and the whole excursion is the segment
//! `p + v_hat (|v| T_g + |v|^2 / (2 a_b))`.
//!
//! The rule checks the whole excursion against every sphere, not just its end: that is stronger
//! (a path can cross a sphere and end beyond it) and it is what the vehicle actually flies. Its
//! clearance `c` is the least distance from any point of it to any sphere's surface. The drift is
//! walked as chords, each allowed the most a parabola strays from its chord, `|a| h^2 / 8` for a
//! chord of duration `h`: first [`FAR_CHORDS`] of them; then, where their sag is more than
//! [`COARSE_SHARE`] of the clearance they find, chords short enough to keep it under
//! [`SAG_TOLERANCE_M`] (half a millimetre), up to [`MAX_CHORDS`]. So `c` errs low by at most that
//! much, and is exact with no acceleration. The
//! usage is `r / (r + c)`, with `r = |v| T_g + |a| T_g^2 / 2 + |w|^2 / (2 a_b)` the excursion's
//! reach (the length of a straight one): 1 where the excursion just touches a sphere, below 1
//! when it clears every sphere, above 1 (or infinite) when it enters one. It is continuous in the
//! sample and in the duration, so the duration search can use it to the full.
//!
//! Why slowing down helps: at duration `T` a sample's velocity and acceleration are `v_1 / T`
//! and `a_1 / T^2` (`v_1`, `a_1` at `T = 1`), so with `u = t / T` the drift is
//! `p + v_1 u + a_1 u^2 / 2` for `u <= T_g / T`: one parabola in space whatever the duration,
//! walked for less of its length as `T` grows, and a stop that shrinks as `1 / T^2`. Both shrink
//! onto `p`, which the blend keeps outside every sphere. With no acceleration the shortest safe
//! duration is a closed form (a quadratic in `1 / T`); with one, it is found by bisection
//! ([`shortest_safe_duration_s`]). Three places make a move slow: arriving at an end pose that
//! stands just outside a sphere (a pushed-back shot is 1 mm out) heading into it, where only a
//! slow arrival keeps the drift short enough; a path that touches a sphere while turning away
//! from it, whose tangents just before the touch point enter the sphere within a distance that
//! shrinks to 0 there; and a path that skims a sphere while curving round it, where the drift's
//! parabola must stay inside the thin gap.
//!
//! What the model leaves out: the real stop is jerk-limited and overshoots the frozen target by
//! the vehicle's lag; the profile's `a_b` is chosen low enough to cover that (see the bundled
//! vehicle file).
//!
//! The same rule covers abort-and-hold: the director's BRAKE may come at any sample, and
//! ArduCopter's BRAKE is no hard stop at these speeds. It shapes the velocity to zero with the
//! gain PSC_JERK_XY / BRAKE_MODE_DECEL_RATE, so the speed decays exponentially (a 1.5 s time
//! constant on ArduCopter SITL) and the vehicle runs on straight for about that long times its
//! speed: `p + v s`, `0 <= s <= tau_b` ([`abort_stop_m`], the profile's
//! `brake_mode_time_constant_s`). That segment is kept out of every sphere too, and the rule's
//! usage is the larger of the two; its shortest safe duration is `|v_1| tau_b / F`.

use crate::core::flight::link_profile::LinkProfile;
use crate::core::geometry::{Vec3, segment_distance_m};
use crate::core::transition::blend::BlendSubject;

/// The most the drift's chords may stray from the parabola they stand for near a sphere, metres
/// (while [`MAX_CHORDS`] allows).
pub const SAG_TOLERANCE_M: f64 = 5e-4;
/// The most chords one drift is walked in.
pub const MAX_CHORDS: usize = 32;
/// How many chords the first walk of a drift takes.
pub const FAR_CHORDS: usize = 8;
/// The first walk stands when its sag is at most this share of the clearance it finds (or
/// within the tolerance): its figure is then within 1% of the finer one.
pub const COARSE_SHARE: f64 = 0.01;
/// Relative precision of a bisected shortest safe duration (the duration search itself works to
/// 0.5%).
const DURATION_PRECISION: f64 = 1e-6;
/// Past this no sample is made safe by slowing down, seconds.
const LONGEST_DURATION_S: f64 = 1e6;

/// The setpoint the stream last sent: what the vehicle's target carries on from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Setpoint {
    pub position_m: Vec3,
    pub velocity_m_s: Vec3,
    pub acceleration_m_s2: Vec3,
}

impl Setpoint {
    /// The same point of the path flown `factor` times slower (velocity over `factor`,
    /// acceleration over its square).
    pub fn slowed(&self, factor: f64) -> Setpoint {
        Setpoint {
            position_m: self.position_m,
            velocity_m_s: self.velocity_m_s / factor,
            acceleration_m_s2: self.acceleration_m_s2 / (factor * factor),
        }
    }
}

/// What the vehicle flies if the stream dies at a setpoint: the drift for the timeout, then the
/// straight stop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Excursion {
    setpoint: Setpoint,
    timeout_s: f64,
    /// Unit direction of the stop (zero if the drift ends at rest).
    brake_direction: Vec3,
    brake_m: f64,
}

impl Excursion {
    pub fn new(setpoint: &Setpoint, link: &LinkProfile) -> Excursion {
        let timeout_s = link.guid_timeout_s;
        let end_velocity = setpoint.velocity_m_s + setpoint.acceleration_m_s2 * timeout_s;
        let speed = end_velocity.norm();
        let (brake_direction, brake_m) = if speed > 0.0 {
            (
                end_velocity / speed,
                speed * speed / (2.0 * link.brake_deceleration_m_s2),
            )
        } else {
            (Vec3::zeros(), 0.0)
        };
        Excursion {
            setpoint: *setpoint,
            timeout_s,
            brake_direction,
            brake_m,
        }
    }

    /// The drift's position target `t` seconds after the stream died (`t <= T_g`).
    pub fn drift_at_m(&self, t_s: f64) -> Vec3 {
        let s = &self.setpoint;
        s.position_m + s.velocity_m_s * t_s + s.acceleration_m_s2 * (0.5 * t_s * t_s)
    }

    /// Where the drift ends and the stop begins: the frozen position target.
    pub fn drift_end_m(&self) -> Vec3 {
        self.drift_at_m(self.timeout_s)
    }

    /// Where the vehicle comes to rest.
    pub fn rest_point_m(&self) -> Vec3 {
        self.drift_end_m() + self.brake_direction * self.brake_m
    }

    /// How far the drift can get from the setpoint: `|v| T_g + |a| T_g^2 / 2`, metres.
    pub fn drift_reach_m(&self) -> f64 {
        let (s, t) = (&self.setpoint, self.timeout_s);
        s.velocity_m_s.norm() * t + 0.5 * s.acceleration_m_s2.norm() * t * t
    }

    /// The excursion's reach `r`: the drift's reach and the stop, metres (the length of a
    /// straight excursion, more than that of a curved one).
    pub fn reach_m(&self) -> f64 {
        self.drift_reach_m() + self.brake_m
    }

    /// The chords a drift is walked in to keep within `tolerance_m` of its parabola (at least
    /// one, at most `max_chords`), and their sag.
    fn chords(&self, tolerance_m: f64, max_chords: usize) -> (usize, f64) {
        let accel = self.setpoint.acceleration_m_s2.norm();
        if !(accel > 0.0 && self.timeout_s > 0.0) {
            return (1, if accel.is_nan() { f64::NAN } else { 0.0 });
        }
        let wanted = (self.timeout_s * (accel / (8.0 * tolerance_m)).sqrt()).ceil();
        let chords = if wanted.is_finite() {
            wanted.clamp(1.0, max_chords as f64) as usize
        } else {
            max_chords
        };
        let h = self.timeout_s / chords as f64;
        (chords, accel * h * h / 8.0)
    }

    /// The excursion's clearance to the sphere of `subject`: the least distance from its drift
    /// (in chords, less their sag) and its stop to the sphere's surface, metres; negative when
    /// it enters the sphere, NaN when anything is NaN.
    pub fn clearance_to_m(&self, subject: &BlendSubject) -> f64 {
        let stop = segment_distance_m(
            &self.drift_end_m(),
            &self.rest_point_m(),
            &subject.position_m,
        ) - subject.d_min_m;
        // A first walk in a few chords; where their sag is a large part of what they clear,
        // again in chords within the tolerance.
        let (chords, sag) = self.chords(SAG_TOLERANCE_M, FAR_CHORDS);
        let mut drift = self.drift_clearance_m(subject, chords, sag);
        let coarse_enough = sag <= SAG_TOLERANCE_M || sag <= COARSE_SHARE * (drift + sag);
        if !coarse_enough {
            let (chords, sag) = self.chords(SAG_TOLERANCE_M, MAX_CHORDS);
            drift = self.drift_clearance_m(subject, chords, sag);
        }
        if drift.is_nan() || stop.is_nan() {
            f64::NAN
        } else {
            drift.min(stop)
        }
    }

    /// The least distance from the drift, walked in `chords` chords that stray at most `sag_m`,
    /// to the surface of `subject`'s sphere, less the sag.
    fn drift_clearance_m(&self, subject: &BlendSubject, chords: usize, sag_m: f64) -> f64 {
        let h = self.timeout_s / chords as f64;
        let mut least = f64::INFINITY;
        let mut from = self.setpoint.position_m;
        for k in 1..=chords {
            let to = self.drift_at_m(k as f64 * h);
            least = least.min(segment_distance_m(&from, &to, &subject.position_m));
            from = to;
        }
        least - subject.d_min_m - sag_m
    }

    /// The least of [`Excursion::clearance_to_m`] over `subjects` (infinite with none).
    pub fn clearance_m(&self, subjects: &[BlendSubject]) -> f64 {
        subjects
            .iter()
            .map(|s| self.clearance_to_m(s))
            .fold(f64::INFINITY, |a, b| if b.is_nan() { b } else { a.min(b) })
    }

    /// `r / (r + c)`: at most 1 exactly when the excursion stays outside every sphere. 0 at
    /// rest or with no spheres; infinite when it reaches deeper into a sphere than its reach;
    /// NaN reads as infinite. Spheres at least `2 r` away count with the lower bound `gap - r`
    /// on their clearance (so below 1/2 the figure may read a little high).
    pub fn usage(&self, subjects: &[BlendSubject]) -> f64 {
        let reach = self.reach_m();
        if reach == 0.0 {
            return 0.0;
        }
        // A sphere at least twice the reach away is cleared by at least the reach: its
        // clearance is bounded below by the gap less the reach, without walking the drift. That
        // keeps the usage under 1/2 and errs high there only; the rule's boundary (1) is always
        // walked.
        let clearance = subjects
            .iter()
            .map(|subject| {
                let gap = (self.setpoint.position_m - subject.position_m).norm() - subject.d_min_m;
                if gap >= 2.0 * reach {
                    gap - reach
                } else {
                    self.clearance_to_m(subject)
                }
            })
            .fold(f64::INFINITY, |a, b| if b.is_nan() { b } else { a.min(b) });
        usage_of_reach(reach, clearance)
    }
}

/// A run's usage of its room: its length `reach_m` over its length plus `clearance_m`, its
/// clearance to the spheres (1 where it just touches one); 0 with no spheres to keep out of,
/// infinite where it ends inside one or anything is NaN.
fn usage_of_reach(reach_m: f64, clearance_m: f64) -> f64 {
    if clearance_m == f64::INFINITY {
        return 0.0;
    }
    let room = reach_m + clearance_m;
    if room.is_nan() || room <= 0.0 {
        return f64::INFINITY;
    }
    reach_m / room
}

/// Distance along the ray from `position_m` in the unit `direction` to the first point where it
/// enters the sphere of `subject`: infinite if it never does (it misses, only touches, or leads
/// away), 0 if `position_m` is already inside (or on the surface, heading in).
fn free_run_into_m(position_m: &Vec3, direction: &Vec3, subject: &BlendSubject) -> f64 {
    let w = position_m - subject.position_m;
    let b = direction.dot(&w);
    let q = w.norm_squared() - subject.d_min_m * subject.d_min_m;
    if q.is_nan() || b.is_nan() || q < 0.0 {
        return 0.0;
    }
    if b >= 0.0 {
        return f64::INFINITY;
    }
    let discriminant = b * b - q;
    if discriminant <= 0.0 {
        return f64::INFINITY;
    }
    // The nearer root of s^2 + 2 b s + q = 0, as q / (-b + sqrt(b^2 - q)) (no cancellation).
    q / (-b + discriminant.sqrt())
}

/// Abort-and-hold's BRAKE stop from `setpoint`: straight on along its velocity for
/// `|v| tau_b + |v|^2 / (2 a_l)` (the profile's `brake_mode_time_constant_s` and
/// `brake_mode_lean_decel_m_s2`: the shaped stop, and what the vehicle lags behind it where its
/// lean limit cannot give the shaped deceleration); its start and end.
pub fn abort_stop_m(setpoint: &Setpoint, link: &LinkProfile) -> (Vec3, Vec3) {
    let p = setpoint.position_m;
    let v = setpoint.velocity_m_s;
    let reach_s =
        link.brake_mode_time_constant_s + v.norm() / (2.0 * link.brake_mode_lean_decel_m_s2);
    (p, p + v * reach_s)
}

/// The BRAKE stop's usage, as [`Excursion::usage`] counts it: its length over its length plus
/// its clearance to the spheres.
fn abort_usage(setpoint: &Setpoint, link: &LinkProfile, subjects: &[BlendSubject]) -> f64 {
    let (from, to) = abort_stop_m(setpoint, link);
    let reach = (to - from).norm();
    if reach == 0.0 {
        return 0.0;
    }
    let clearance = subjects
        .iter()
        .map(|s| segment_distance_m(&from, &to, &s.position_m) - s.d_min_m)
        .fold(f64::INFINITY, |a, b| if b.is_nan() { b } else { a.min(b) });
    usage_of_reach(reach, clearance)
}

/// The rule's usage for `setpoint`: the larger of the link-loss excursion's
/// ([`Excursion::usage`]) and abort-and-hold's BRAKE stop's, so that neither the stream dying
/// nor the director's abort at this sample carries the camera into a sphere.
pub fn link_loss_usage(setpoint: &Setpoint, link: &LinkProfile, subjects: &[BlendSubject]) -> f64 {
    let excursion = Excursion::new(setpoint, link).usage(subjects);
    let abort = abort_usage(setpoint, link, subjects);
    if excursion.is_nan() || abort.is_nan() {
        return f64::INFINITY;
    }
    excursion.max(abort)
}

/// The shortest duration `T` at which a sample keeps the rule, given its setpoint at `T = 1`
/// (so at `T` its velocity is divided by `T` and its acceleration by `T^2`), and not below
/// `at_least_s` (a caller that already needs that long asks only whether this sample needs
/// longer). 0 if it never moves or nothing is ahead; infinite if it cannot be made safe.
///
/// With no acceleration, the straight excursion of length `s(T)` keeps out of the spheres while
/// `s` is at most the free run `F` along its ray: the root of
/// `F T^2 - v_1 T_g T - v_1^2 / (2 a_b) = 0`. With one, a bisection from the
/// first doubling of `at_least_s` that keeps the rule, to a relative 1e-6.
pub fn shortest_safe_duration_s(
    at_one_second: &Setpoint,
    link: &LinkProfile,
    subjects: &[BlendSubject],
    at_least_s: f64,
) -> f64 {
    let at_least_s = at_least_s.max(0.0);
    let v = at_one_second.velocity_m_s;
    let speed = v.norm();
    let free_run = if speed > 0.0 {
        subjects
            .iter()
            .map(|s| free_run_into_m(&at_one_second.position_m, &(v / speed), s))
            .fold(f64::INFINITY, f64::min)
    } else {
        f64::INFINITY
    };
    // The BRAKE stop along the velocity, `|v_1| tau_b / T + |v_1|^2 / (2 a_l T^2)`, stays within
    // the free run ahead.
    let abort_s = straight_stop_shortest_s(
        speed,
        free_run,
        link.brake_mode_time_constant_s,
        link.brake_mode_lean_decel_m_s2,
    );
    let at_least_s = at_least_s.max(abort_s);
    if at_one_second.acceleration_m_s2 == Vec3::zeros() {
        return straight_shortest_s(speed, free_run, link).max(at_least_s);
    }
    let keeps = |t: f64| link_loss_usage(&at_one_second.slowed(t), link, subjects) <= 1.0;
    let mut lo = at_least_s.max(1e-9);
    if keeps(lo) {
        return at_least_s;
    }
    let mut hi = 2.0 * lo;
    while !keeps(hi) {
        if hi > LONGEST_DURATION_S {
            return f64::INFINITY;
        }
        lo = hi;
        hi *= 2.0;
    }
    while hi / lo > 1.0 + DURATION_PRECISION {
        let mid = (lo * hi).sqrt();
        if keeps(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

/// The closed form for a straight excursion: speed `v` at `T = 1`, free run `free_run_m`.
fn straight_shortest_s(v: f64, free_run_m: f64, link: &LinkProfile) -> f64 {
    straight_stop_shortest_s(
        v,
        free_run_m,
        link.guid_timeout_s,
        link.brake_deceleration_m_s2,
    )
}

/// The shortest `T` at which a straight run of `v t_s / T + v^2 / (2 a T^2)` (speed `v` at
/// `T = 1`) fits in `free_run_m`: the root of `F T^2 - v t_s T - v^2 / (2 a) = 0`.
fn straight_stop_shortest_s(v: f64, free_run_m: f64, t_s: f64, decel_m_s2: f64) -> f64 {
    if v == 0.0 || free_run_m == f64::INFINITY {
        return 0.0;
    }
    if !(free_run_m > 0.0 && v.is_finite()) {
        return f64::INFINITY;
    }
    let drift = v * t_s;
    let brake = v * v / (2.0 * decel_m_s2);
    (drift + (drift * drift + 4.0 * brake * free_run_m).sqrt()) / (2.0 * free_run_m)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The link-loss excursion alone: a BRAKE stop too short to matter.
    fn link(timeout_s: f64, brake_m_s2: f64) -> LinkProfile {
        LinkProfile {
            guid_timeout_s: timeout_s,
            brake_deceleration_m_s2: brake_m_s2,
            brake_mode_time_constant_s: 1e-9,
            brake_mode_lean_decel_m_s2: 1e9,
            ..LinkProfile::default()
        }
    }

    #[test]
    fn an_abort_anywhere_keeps_braked_straight_on_out_of_the_spheres() {
        // Slow, where BRAKE's straight run (|v| tau_b) reaches further than the drift-and-stop.
        let l = LinkProfile {
            guid_timeout_s: 1.0,
            brake_deceleration_m_s2: 0.8,
            brake_mode_time_constant_s: 1.6,
            brake_mode_lean_decel_m_s2: 4.0,
            ..LinkProfile::default()
        };
        let spheres = [sphere(3.0, 0.0, 0.0, 2.0)];
        // 1 m free along x; at T = 1 the sample moves at 1 m/s.
        let slow = moving(Vec3::zeros(), Vec3::x());
        let (from, to) = abort_stop_m(&slow, &l);
        assert_eq!((from, to), (Vec3::zeros(), Vec3::new(1.725, 0.0, 0.0)));
        // The drift-and-stop needs 1/T + 1/(1.6 T^2) <= 1 (T = 1.435 s); BRAKE
        // 1.6/T + 1/(8 T^2) <= 1 (T = 1.6739 s).
        let t = shortest_safe_duration_s(&slow, &l, &spheres, 0.0);
        let expected = (1.6 + (1.6f64 * 1.6 + 0.5).sqrt()) / 2.0;
        assert!((t - expected).abs() < 1e-12, "{t}");
        assert!((link_loss_usage(&slow.slowed(t), &l, &spheres) - 1.0).abs() < 1e-9);
        assert!(link_loss_usage(&slow.slowed(0.99 * t), &l, &spheres) > 1.0);
        // Its usage counts where the excursion's alone would not.
        let drift_only = Excursion::new(&slow.slowed(t), &l).usage(&spheres);
        assert!(drift_only < 1.0, "{drift_only}");
        // With an acceleration too, the bisection honours it.
        let curving = Setpoint {
            acceleration_m_s2: Vec3::new(0.0, 0.01, 0.0),
            ..slow
        };
        let t = shortest_safe_duration_s(&curving, &l, &spheres, 0.0);
        assert!(link_loss_usage(&curving.slowed(t), &l, &spheres) <= 1.0);
        assert!(t >= 1.6 * (1.0 - 1e-6), "{t}");
    }

    fn sphere(x: f64, y: f64, z: f64, r: f64) -> BlendSubject {
        BlendSubject {
            position_m: Vec3::new(x, y, z),
            d_min_m: r,
        }
    }

    fn moving(p: Vec3, v: Vec3) -> Setpoint {
        accelerating(p, v, Vec3::zeros())
    }

    fn accelerating(p: Vec3, v: Vec3, a: Vec3) -> Setpoint {
        Setpoint {
            position_m: p,
            velocity_m_s: v,
            acceleration_m_s2: a,
        }
    }

    #[test]
    fn with_no_acceleration_the_rest_point_is_one_timeout_of_drift_plus_the_braking_distance() {
        let l = link(1.0, 2.0);
        let e = Excursion::new(&moving(Vec3::zeros(), Vec3::new(3.0, 4.0, 0.0)), &l);
        // 5 m/s: 5 m of drift, 25 / 4 m of braking, along (0.6, 0.8, 0).
        let s = 5.0 + 6.25;
        assert!((e.rest_point_m() - Vec3::new(0.6 * s, 0.8 * s, 0.0)).norm() < 1e-12);
        assert!((e.reach_m() - s).abs() < 1e-12);
        let still = Excursion::new(&moving(Vec3::x(), Vec3::zeros()), &l);
        assert_eq!(still.rest_point_m(), Vec3::x());
        assert_eq!(still.reach_m(), 0.0);
    }

    #[test]
    fn the_last_acceleration_carries_on_through_the_timeout() {
        // 2 m/s east, 1 m/s^2 north, 1 s timeout: the target drifts to (2, 0.5) and is then
        // moving at (2, 1); the stop runs |(2, 1)|^2 / (2 * 2) = 1.25 m along (2, 1) / sqrt 5.
        let l = link(1.0, 2.0);
        let e = Excursion::new(
            &accelerating(Vec3::zeros(), Vec3::new(2.0, 0.0, 0.0), Vec3::y()),
            &l,
        );
        assert!((e.drift_end_m() - Vec3::new(2.0, 0.5, 0.0)).norm() < 1e-12);
        let rest = Vec3::new(2.0, 0.5, 0.0) + Vec3::new(2.0, 1.0, 0.0) * (1.25 / 5f64.sqrt());
        assert!((e.rest_point_m() - rest).norm() < 1e-12);
        assert!((e.reach_m() - (2.0 + 0.5 + 1.25)).abs() < 1e-12);
        // Near a sphere the chords keep within the tolerance of the parabola, up to the cap.
        let (chords, sag) = e.chords(SAG_TOLERANCE_M, MAX_CHORDS);
        assert!(
            sag <= SAG_TOLERANCE_M && chords <= MAX_CHORDS,
            "{chords} {sag}"
        );
    }

    #[test]
    fn the_clearance_is_the_parabolas_least_distance_to_the_surface() {
        // Drifting east at 2 m/s with 1 m/s^2 north for 1 s: the target passes (1, 0.125) at
        // t = 0.5. A sphere of radius 0.5 centred 1 m north of that point is cleared by 0.5 m
        // there, and by more elsewhere (the parabola bends towards it: by a little less).
        let l = link(1.0, 1e9);
        let e = Excursion::new(
            &accelerating(Vec3::zeros(), Vec3::new(2.0, 0.0, 0.0), Vec3::y()),
            &l,
        );
        let above = sphere(1.0, 1.125, 0.0, 0.5);
        // The true least distance, by dense sampling.
        let truth = (0..=100_000)
            .map(|i| (e.drift_at_m(i as f64 * 1e-5) - above.position_m).norm())
            .fold(f64::INFINITY, f64::min)
            - above.d_min_m;
        let c = e.clearance_to_m(&above);
        assert!(
            c <= truth + 1e-9 && truth - c <= COARSE_SHARE * truth + SAG_TOLERANCE_M,
            "{c} vs {truth}"
        );
        assert!(truth < 0.5 && truth > 0.4, "{truth}");
    }

    #[test]
    fn an_acceleration_towards_a_sphere_the_velocity_misses_is_caught() {
        // Flying east past a sphere 1.5 m to the north (radius 1): the velocity alone misses it,
        // but 2 m/s^2 northward bends the drift into it.
        let l = link(1.0, 0.8);
        let spheres = [sphere(3.0, 1.5, 0.0, 1.0)];
        let straight = moving(Vec3::zeros(), Vec3::new(2.0, 0.0, 0.0));
        let curving = accelerating(straight.position_m, straight.velocity_m_s, Vec3::y() * 2.0);
        assert!(link_loss_usage(&straight, &l, &spheres) < 1.0);
        assert!(link_loss_usage(&curving, &l, &spheres) > 1.0);
        // Bending away instead keeps it clear.
        let away = accelerating(straight.position_m, straight.velocity_m_s, -Vec3::y() * 2.0);
        assert!(link_loss_usage(&away, &l, &spheres) < 1.0);
    }

    #[test]
    fn usage_is_one_where_the_excursion_just_reaches_a_sphere() {
        let spheres = [sphere(10.0, 0.0, 0.0, 2.0)];
        let l = link(1.0, 2.0);
        // s(v) = v + v^2 / 4 = 8 m at v = 4 m/s: the excursion ends on the surface.
        let at =
            |v: f64| link_loss_usage(&moving(Vec3::zeros(), Vec3::new(v, 0.0, 0.0)), &l, &spheres);
        assert!((at(4.0) - 1.0).abs() < 1e-12, "{}", at(4.0));
        // Continuous through it: a little slower clears, a little faster enters.
        assert!(at(3.99) < 1.0 && at(3.99) > 0.99);
        assert!(at(4.01) > 1.0 && at(4.01) < 1.01);
        // Passing beside or heading away: the room is the clearance.
        let beside = moving(Vec3::new(0.0, 3.0, 0.0), Vec3::new(4.0, 0.0, 0.0));
        let u = link_loss_usage(&beside, &l, &spheres);
        assert!(
            (u - 8.0 / (8.0 + (2f64.powi(2) + 3.0f64.powi(2)).sqrt() - 2.0)).abs() < 1e-12,
            "{u}"
        );
        assert_eq!(at(0.0), 0.0);
        let nan = moving(Vec3::zeros(), Vec3::new(f64::NAN, 0.0, 0.0));
        assert_eq!(link_loss_usage(&nan, &l, &spheres), f64::INFINITY);
        let nan_accel = accelerating(Vec3::zeros(), Vec3::x(), Vec3::new(0.0, f64::NAN, 0.0));
        assert_eq!(link_loss_usage(&nan_accel, &l, &spheres), f64::INFINITY);
        assert_eq!(
            link_loss_usage(&moving(Vec3::zeros(), Vec3::x()), &l, &[]),
            0.0,
            "no spheres, nothing to hit"
        );
        // Reaching right through a sphere: more than its reach inside.
        let inside = moving(Vec3::new(10.0, 0.0, 0.0), Vec3::new(0.1, 0.0, 0.0));
        assert_eq!(link_loss_usage(&inside, &l, &spheres), f64::INFINITY);
    }

    #[test]
    fn the_closed_form_duration_puts_the_excursion_on_the_surface() {
        let l = link(1.0, 2.0);
        let spheres = [sphere(10.0, 0.0, 0.0, 2.0)];
        // At T = 1 the sample moves at 12 m/s with 8 m free: at T = 3 it moves at 4 m/s, where
        // s = 8 m exactly.
        let fast = moving(Vec3::zeros(), Vec3::new(12.0, 0.0, 0.0));
        let t = shortest_safe_duration_s(&fast, &l, &spheres, 0.0);
        assert!((t - 3.0).abs() < 1e-12, "{t}");
        assert!((link_loss_usage(&fast.slowed(t), &l, &spheres) - 1.0).abs() < 1e-9);
        assert_eq!(shortest_safe_duration_s(&fast, &l, &spheres, 5.0), 5.0);
        let still = moving(Vec3::zeros(), Vec3::zeros());
        assert_eq!(shortest_safe_duration_s(&still, &l, &spheres, 0.0), 0.0);
        let away = moving(Vec3::zeros(), -fast.velocity_m_s);
        assert_eq!(shortest_safe_duration_s(&away, &l, &spheres, 0.0), 0.0);
        let inside = moving(Vec3::new(10.0, 0.0, 0.0), Vec3::x());
        assert_eq!(
            shortest_safe_duration_s(&inside, &l, &spheres, 0.0),
            f64::INFINITY
        );
        // No timeout: braking only, T = v_1 / sqrt(2 a F).
        let nine_free = moving(Vec3::new(-1.0, 0.0, 0.0), fast.velocity_m_s);
        let t = shortest_safe_duration_s(&nine_free, &link(0.0, 2.0), &spheres, 0.0);
        assert!((t - 12.0 / 6.0).abs() < 1e-12, "{t}");
    }

    #[test]
    fn the_bisected_duration_is_the_boundary_of_the_rule() {
        let l = link(1.0, 0.8);
        let spheres = [sphere(4.0, 1.2, 0.0, 1.0)];
        // Heading east past the sphere with an acceleration bending the drift north into it.
        let sample = accelerating(Vec3::zeros(), Vec3::new(6.0, 0.0, 0.0), Vec3::y() * 6.0);
        let t = shortest_safe_duration_s(&sample, &l, &spheres, 1e-3);
        assert!(t.is_finite() && t > 1.0, "{t}");
        let used = link_loss_usage(&sample.slowed(t), &l, &spheres);
        assert!(used <= 1.0 && used > 1.0 - 1e-6, "{used}");
        assert!(link_loss_usage(&sample.slowed(t * (1.0 - 1e-6)), &l, &spheres) > 1.0);
        // A caller that already needs longer gets its own figure back.
        assert_eq!(
            shortest_safe_duration_s(&sample, &l, &spheres, 2.0 * t),
            2.0 * t
        );
    }
}

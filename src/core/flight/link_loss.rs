//! Link-loss safety (DESIGN section 9): where the vehicle goes if the setpoint stream dies at one
//! sample of a trajectory, and whether it stays out of every subject's safety sphere on the way.
//!
//! Owns: the drift-and-brake model, the free run ahead of a sample, the usage ratio the limit
//! check reports as [`Limit::LinkLossRestPoint`](super::Limit::LinkLossRestPoint), and the
//! shortest duration at which one sample keeps it (the duration search's closed form). Pure.
//!
//! The model. In GUIDED, ArduCopter flies on at the last setpoint's velocity `v` until
//! GUID_TIMEOUT `T_g` has passed without a new one, then stops. The stop is modelled as braking in
//! a straight line at a constant `a_b` (the profile's conservative figure), so from position `p`
//! the vehicle flies the straight segment to the rest point
//!
//! ```text
//! rest = p + v T_g + v_hat |v|^2 / (2 a_b) = p + v_hat s(|v|),   s(v) = v T_g + v^2 / (2 a_b).
//! ```
//!
//! The rule checks that whole segment against every sphere, not just its end: that is stronger
//! (a segment can cross a sphere and end beyond it) and it is what the vehicle actually flies.
//! The segment lies on the ray from `p` along `v_hat`; the free run `F` is the distance along that
//! ray to the first sphere it enters (infinite if it enters none; touching a sphere's surface is
//! not entering it). The segment keeps out of every sphere exactly when `s <= F`, so the usage is
//! `s / F`.
//!
//! Why slowing down always helps: the ray's direction is the path's tangent, which does not
//! depend on the duration `T`, while the speed scales as `1 / T`, so `s` shrinks monotonically to
//! 0 as `T` grows and the segment shrinks onto `p`, which the blend keeps outside every sphere.
//! With the speed `v_1` a sample has at `T = 1`, `s(v_1 / T) <= F` is a quadratic in `1 / T`,
//! solved in closed form by [`shortest_safe_duration_s`]. Two places make that slow: arriving at
//! an end pose that stands just outside a sphere (a pushed-back shot is 1 mm out) along a tangent
//! that points into it, where only a slow arrival keeps the drift short enough; and a path that
//! touches a sphere while turning away from it, whose tangents just before the touch point enter
//! the sphere within a distance that shrinks to 0 there, so that a sample landing on the touch
//! point cannot be made safe at any duration.
//!
//! What the model leaves out. It is ArduCopter 3.x's position-velocity GUIDED control, and
//! Copter 4's position-velocity-acceleration control when the setpoints carry no acceleration:
//! with an acceleration, Copter 4 extrapolates it too during the timeout (`p + v t + a t^2 / 2`,
//! `AC_PosControl::input_pos_vel_accel_xy`). And the real stop is jerk-limited, starting from
//! the last commanded acceleration; the profile's `a_b` is chosen low enough to cover that from
//! zero acceleration (see the bundled vehicle file).

use crate::core::flight::profile::LinkProfile;
use crate::core::geometry::Vec3;
use crate::core::transition::blend::BlendSubject;

/// `s(v) = v T_g + v^2 / (2 a_b)`: how far the vehicle goes along its velocity before it comes
/// to rest if the stream dies at speed `speed_m_s`, metres.
pub fn drift_and_brake_distance_m(speed_m_s: f64, link: &LinkProfile) -> f64 {
    speed_m_s * link.guid_timeout_s + speed_m_s * speed_m_s / (2.0 * link.brake_deceleration_m_s2)
}

/// Where the vehicle at `position_m` moving at `velocity_m_s` comes to rest if the stream dies
/// there: `p + v_hat s(|v|)`.
pub fn rest_point_m(position_m: &Vec3, velocity_m_s: &Vec3, link: &LinkProfile) -> Vec3 {
    let speed = velocity_m_s.norm();
    if speed > 0.0 {
        position_m + velocity_m_s * (drift_and_brake_distance_m(speed, link) / speed)
    } else {
        *position_m
    }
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

/// The free run `F` ahead of a vehicle at `position_m` moving along `velocity_m_s`: the distance
/// along its velocity to the first sphere it would enter (infinite if none, or at rest).
pub fn free_run_m(position_m: &Vec3, velocity_m_s: &Vec3, subjects: &[BlendSubject]) -> f64 {
    let speed = velocity_m_s.norm();
    if speed.is_nan() {
        return 0.0;
    }
    if speed == 0.0 {
        return f64::INFINITY;
    }
    let direction = velocity_m_s / speed;
    subjects
        .iter()
        .map(|s| free_run_into_m(position_m, &direction, s))
        .fold(f64::INFINITY, f64::min)
}

/// `s / F`: at most 1 exactly when the drift-and-brake segment from `position_m` stays outside
/// every sphere. 0 at rest; infinite when moving from inside a sphere; NaN reads as infinite.
pub fn link_loss_usage(
    position_m: &Vec3,
    velocity_m_s: &Vec3,
    link: &LinkProfile,
    subjects: &[BlendSubject],
) -> f64 {
    let distance = drift_and_brake_distance_m(velocity_m_s.norm(), link);
    if distance == 0.0 {
        return 0.0;
    }
    let usage = distance / free_run_m(position_m, velocity_m_s, subjects);
    if usage.is_nan() { f64::INFINITY } else { usage }
}

/// The shortest duration `T` at which a sample keeps the rule, given its speed at `T = 1`
/// (`speed_at_one_second_m_s`, so its speed at `T` is that over `T`) and its free run: the root of
/// `F T^2 - v_1 T_g T - v_1^2 / (2 a_b) = 0`. 0 if it never moves or nothing is ahead; infinite if
/// it moves from inside a sphere.
pub fn shortest_safe_duration_s(
    speed_at_one_second_m_s: f64,
    free_run_m: f64,
    link: &LinkProfile,
) -> f64 {
    let v = speed_at_one_second_m_s;
    if v == 0.0 || free_run_m == f64::INFINITY {
        return 0.0;
    }
    if !(free_run_m > 0.0 && v.is_finite()) {
        return f64::INFINITY;
    }
    let drift = v * link.guid_timeout_s;
    let brake = v * v / (2.0 * link.brake_deceleration_m_s2);
    (drift + (drift * drift + 4.0 * brake * free_run_m).sqrt()) / (2.0 * free_run_m)
}

/// [`shortest_safe_duration_s`] for a vehicle at `position_m` whose velocity at `T = 1` is
/// `velocity_at_one_second_m_s`.
pub fn shortest_safe_duration_at_s(
    position_m: &Vec3,
    velocity_at_one_second_m_s: &Vec3,
    link: &LinkProfile,
    subjects: &[BlendSubject],
) -> f64 {
    shortest_safe_duration_s(
        velocity_at_one_second_m_s.norm(),
        free_run_m(position_m, velocity_at_one_second_m_s, subjects),
        link,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn link(timeout_s: f64, brake_m_s2: f64) -> LinkProfile {
        LinkProfile {
            guid_timeout_s: timeout_s,
            brake_deceleration_m_s2: brake_m_s2,
            ..LinkProfile::default()
        }
    }

    fn sphere(x: f64, y: f64, z: f64, r: f64) -> BlendSubject {
        BlendSubject {
            position_m: Vec3::new(x, y, z),
            d_min_m: r,
        }
    }

    #[test]
    fn the_rest_point_is_one_timeout_of_drift_plus_the_braking_distance() {
        let l = link(1.0, 2.0);
        let rest = rest_point_m(&Vec3::zeros(), &Vec3::new(3.0, 4.0, 0.0), &l);
        // 5 m/s: 5 m of drift, 25 / 4 m of braking, along (0.6, 0.8, 0).
        let s = 5.0 + 6.25;
        assert!((rest - Vec3::new(0.6 * s, 0.8 * s, 0.0)).norm() < 1e-12);
        assert_eq!(rest_point_m(&Vec3::x(), &Vec3::zeros(), &l), Vec3::x());
    }

    #[test]
    fn the_free_run_ends_where_the_ray_enters_the_nearest_sphere() {
        let spheres = [sphere(10.0, 0.0, 0.0, 2.0), sphere(5.0, 0.0, 0.0, 1.0)];
        let at = Vec3::zeros();
        assert!((free_run_m(&at, &Vec3::x(), &spheres) - 4.0).abs() < 1e-12);
        // Passing 1.5 m from the small sphere's centre misses it but enters the big one.
        let aside = Vec3::new(0.0, 1.5, 0.0);
        let expected = 10.0 - (4.0f64 - 2.25).sqrt();
        assert!((free_run_m(&aside, &Vec3::x(), &spheres) - expected).abs() < 1e-12);
        // Heading away, or touching only: nothing ahead.
        assert_eq!(free_run_m(&at, &-Vec3::x(), &spheres), f64::INFINITY);
        let touching = Vec3::new(0.0, 2.0, 0.0);
        assert_eq!(
            free_run_m(&touching, &Vec3::x(), &spheres[..1]),
            f64::INFINITY
        );
        // Inside: no room at all.
        assert_eq!(
            free_run_m(&Vec3::new(5.5, 0.0, 0.0), &Vec3::y(), &spheres),
            0.0
        );
    }

    #[test]
    fn usage_is_one_where_the_segment_just_reaches_a_sphere() {
        let spheres = [sphere(10.0, 0.0, 0.0, 2.0)];
        let l = link(1.0, 2.0);
        // s(v) = v + v^2 / 4 = 8 m at v = 4 m/s: the segment ends on the surface.
        let usage = link_loss_usage(&Vec3::zeros(), &Vec3::new(4.0, 0.0, 0.0), &l, &spheres);
        assert!((usage - 1.0).abs() < 1e-12, "{usage}");
        assert_eq!(
            link_loss_usage(&Vec3::zeros(), &Vec3::zeros(), &l, &spheres),
            0.0
        );
        let nan = Vec3::new(f64::NAN, 0.0, 0.0);
        assert_eq!(
            link_loss_usage(&Vec3::zeros(), &nan, &l, &spheres),
            f64::INFINITY
        );
        assert_eq!(
            link_loss_usage(&Vec3::zeros(), &Vec3::x(), &l, &[]),
            0.0,
            "no spheres, nothing to hit"
        );
    }

    #[test]
    fn the_closed_form_duration_puts_the_segment_on_the_surface() {
        let l = link(1.0, 2.0);
        // At T = 1 the sample moves at 12 m/s with 8 m free: at T = 3 it moves at 4 m/s, where
        // s = 8 m exactly.
        let t = shortest_safe_duration_s(12.0, 8.0, &l);
        assert!((t - 3.0).abs() < 1e-12, "{t}");
        assert_eq!(shortest_safe_duration_s(0.0, 8.0, &l), 0.0);
        assert_eq!(shortest_safe_duration_s(12.0, f64::INFINITY, &l), 0.0);
        assert_eq!(shortest_safe_duration_s(12.0, 0.0, &l), f64::INFINITY);
        // No timeout: braking only, T = v_1 / sqrt(2 a F).
        let t = shortest_safe_duration_s(12.0, 9.0, &link(0.0, 2.0));
        assert!((t - 12.0 / 6.0).abs() < 1e-12, "{t}");
    }
}

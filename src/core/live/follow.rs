//! Following a moving goal smoothly: the camera's reference position as a jerk-limited triple
//! integrator, and the view's yaw and pitch as rate- and acceleration-limited double
//! integrators. No overshoot to speak of (critically damped), so no back-and-forth.
//!
//! Position: with the goal `g` and its velocity `g'` (the lead), the jerk is
//! `j = w^3 (g - p) + 3 w^2 (g' - v) - 3 w a` (three poles at `-w`), clipped to the jerk limit;
//! the acceleration and the speed are then held within theirs. A goal moving steadily is
//! followed with no lag; one that jumps is approached in about `5 / w` seconds.
//!
//! Around people: with an [`Orbit`] (the framed point, and how fast its bearing from the camera
//! may turn), the error is measured around the pivot, as an operator walks round the people
//! rather than through them (the radial gap, the arc along the camera's circle, the height), and
//! the camera's speed across its line of sight is held to what the view's yaw rate can follow,
//! so that where the limits bind the shot's size gives, not its placement.

use crate::core::geometry::Vec3;
use crate::core::live::anchor::wrap_rad;

/// Position, velocity and acceleration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kinematic {
    pub position_m: Vec3,
    pub velocity_m_s: Vec3,
    pub acceleration_m_s2: Vec3,
}

impl Kinematic {
    /// At rest at `position_m`.
    pub fn at_rest(position_m: Vec3) -> Self {
        Self {
            position_m,
            velocity_m_s: Vec3::zeros(),
            acceleration_m_s2: Vec3::zeros(),
        }
    }
}

/// The limits of the position's following.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionLimits {
    pub bandwidth_rad_s: f64,
    pub max_speed_m_s: f64,
    pub max_acceleration_m_s2: f64,
    pub max_jerk_m_s3: f64,
}

/// The point a following camera turns about, as it moves (its velocity), and the fastest its
/// bearing from the camera may turn relative to it (a share of the view's yaw-rate limit).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    pub pivot_m: Vec3,
    pub pivot_m_s: Vec3,
    pub max_bearing_rate_rad_s: f64,
}

/// Below this horizontal distance from the pivot its bearing means nothing, metres.
const ORBIT_MIN_RADIUS_M: f64 = 0.5;

impl Orbit {
    /// The camera's horizontal offset from the pivot as (radius, unit radial, unit tangential
    /// counter-clockwise); `None` too close to the pivot for a bearing.
    fn frame(&self, at_m: &Vec3) -> Option<(f64, Vec3, Vec3)> {
        let off = Vec3::new(at_m.x - self.pivot_m.x, at_m.y - self.pivot_m.y, 0.0);
        let radius_m = off.norm();
        (radius_m >= ORBIT_MIN_RADIUS_M).then(|| {
            let radial = off / radius_m;
            (radius_m, radial, Vec3::new(-radial.y, radial.x, 0.0))
        })
    }
}

/// `v` with its length held to at most `max`.
pub fn clamp_norm(v: Vec3, max: f64) -> Vec3 {
    let n = v.norm();
    if n > max && n > 0.0 { v * (max / n) } else { v }
}

/// The jerk that steers `state` towards the goal at `goal_m` moving at `goal_m_s`, clipped to
/// the limit.
pub fn jerk_towards(
    state: &Kinematic,
    goal_m: &Vec3,
    goal_m_s: &Vec3,
    limits: &MotionLimits,
) -> Vec3 {
    let w = limits.bandwidth_rad_s;
    let jerk = (goal_m - state.position_m) * (w * w * w)
        + (goal_m_s - state.velocity_m_s) * (3.0 * w * w)
        - state.acceleration_m_s2 * (3.0 * w);
    clamp_norm(jerk, limits.max_jerk_m_s3)
}

/// The jerk that steers `state` round `orbit`'s pivot towards the goal at `goal_m` moving at
/// `goal_m_s`: the triple pole on the error measured around the pivot (the radial gap, the arc
/// at the camera's radius, the height), fed forward with the goal's radial, angular and vertical
/// rates as they would move the camera, clipped to the limit. Near the pivot (either of them
/// within `ORBIT_MIN_RADIUS_M`) it is `jerk_towards`.
pub fn jerk_around(
    state: &Kinematic,
    goal_m: &Vec3,
    goal_m_s: &Vec3,
    orbit: &Orbit,
    limits: &MotionLimits,
) -> Vec3 {
    let (Some((r_p, radial_p, tangent_p)), Some((r_g, radial_g, tangent_g))) =
        (orbit.frame(&state.position_m), orbit.frame(goal_m))
    else {
        return jerk_towards(state, goal_m, goal_m_s, limits);
    };
    let turn_rad = wrap_rad(tangent_g.y.atan2(tangent_g.x) - tangent_p.y.atan2(tangent_p.x));
    let error = radial_p * (r_g - r_p)
        + tangent_p * (r_p * turn_rad)
        + Vec3::z() * (goal_m.z - state.position_m.z);
    let relative_m_s = goal_m_s - orbit.pivot_m_s;
    let wanted_m_s = orbit.pivot_m_s
        + radial_p * relative_m_s.dot(&radial_g)
        + tangent_p * (relative_m_s.dot(&tangent_g) * r_p / r_g)
        + Vec3::z() * relative_m_s.z;
    // The triple pole as a velocity wanted, `v_d = g' + (w / 3) e`, with the jerk
    // `3 w^2 (v_d - v) - 3 w (a - a_c)`: the same law, but with the part of `v_d` across the
    // line of sight held to the bearing rate first, so that a goal far round the pivot asks for
    // no more than the camera may do (and the radial and vertical terms keep their weight), and
    // the centripetal acceleration `a_c` of the camera's turn fed forward.
    let w = limits.bandwidth_rad_s;
    let mut desired_m_s = wanted_m_s + error * (w / 3.0);
    let max_across_m_s = orbit.max_bearing_rate_rad_s * r_p;
    let across_m_s = (desired_m_s - orbit.pivot_m_s).dot(&tangent_p);
    desired_m_s -= tangent_p * (across_m_s - across_m_s.clamp(-max_across_m_s, max_across_m_s));
    let turning_m_s = (state.velocity_m_s - orbit.pivot_m_s).dot(&tangent_p);
    let centripetal_m_s2 = -radial_p * (turning_m_s * turning_m_s / r_p);
    let jerk = (desired_m_s - state.velocity_m_s) * (3.0 * w * w)
        - (state.acceleration_m_s2 - centripetal_m_s2) * (3.0 * w);
    clamp_norm(jerk, limits.max_jerk_m_s3)
}

/// `state` with its speed across the line of sight to `orbit`'s pivot (relative to the pivot's
/// own motion) held to what the bearing rate allows at its distance; the acceleration that
/// would raise it is dropped.
pub fn hold_bearing_rate(state: Kinematic, orbit: &Orbit) -> Kinematic {
    let Some((radius_m, _, tangent)) = orbit.frame(&state.position_m) else {
        return state;
    };
    let max_m_s = orbit.max_bearing_rate_rad_s * radius_m;
    let across_m_s = (state.velocity_m_s - orbit.pivot_m_s).dot(&tangent);
    if across_m_s.abs() <= max_m_s {
        return state;
    }
    let sign = across_m_s.signum();
    let mut held = state;
    held.velocity_m_s -= tangent * (across_m_s - sign * max_m_s);
    let raising = held.acceleration_m_s2.dot(&tangent) * sign;
    if raising > 0.0 {
        held.acceleration_m_s2 -= tangent * (raising * sign);
    }
    held
}

/// `state` after `dt_s` at `jerk`, its acceleration and speed held within `limits` (a speed at
/// the limit loses the acceleration that would raise it).
///
/// With an `orbit`, the speed across the line of sight to its pivot is held first
/// ([`hold_bearing_rate`]).
pub fn advance(
    state: &Kinematic,
    jerk_m_s3: &Vec3,
    dt_s: f64,
    limits: &MotionLimits,
    orbit: Option<&Orbit>,
) -> Kinematic {
    let acceleration = clamp_norm(
        state.acceleration_m_s2 + jerk_m_s3 * dt_s,
        limits.max_acceleration_m_s2,
    );
    let mean_acceleration = 0.5 * (state.acceleration_m_s2 + acceleration);
    let mut velocity = state.velocity_m_s + mean_acceleration * dt_s;
    let mut acceleration = acceleration;
    if let Some(orbit) = orbit {
        // Held where the camera will be.
        let ahead_m = state.position_m + (state.velocity_m_s + velocity) * (0.5 * dt_s);
        let held = hold_bearing_rate(
            Kinematic {
                position_m: ahead_m,
                velocity_m_s: velocity,
                acceleration_m_s2: acceleration,
            },
            orbit,
        );
        velocity = held.velocity_m_s;
        acceleration = held.acceleration_m_s2;
    }
    let speed = velocity.norm();
    if speed > limits.max_speed_m_s {
        velocity *= limits.max_speed_m_s / speed;
        let along = velocity / limits.max_speed_m_s;
        let raising = acceleration.dot(&along);
        if raising > 0.0 {
            acceleration -= along * raising;
        }
    }
    let position = state.position_m + (state.velocity_m_s + velocity) * (0.5 * dt_s);
    Kinematic {
        position_m: position,
        velocity_m_s: velocity,
        acceleration_m_s2: acceleration,
    }
}

/// An angle (yaw or pitch) and its rate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Angle {
    pub angle_rad: f64,
    pub rate_rad_s: f64,
}

/// The limits of an angle's following.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AngleLimits {
    pub bandwidth_rad_s: f64,
    pub max_rate_rad_s: f64,
    pub max_acceleration_rad_s2: f64,
    /// The angle wraps (yaw) or not (pitch).
    pub wraps: bool,
}

/// `state` one tick towards `goal_rad` (moving at `goal_rate_rad_s`): critically damped, its
/// rate and angular acceleration within `limits`.
pub fn follow_angle(
    state: &Angle,
    goal_rad: f64,
    goal_rate_rad_s: f64,
    dt_s: f64,
    limits: &AngleLimits,
) -> Angle {
    let w = limits.bandwidth_rad_s;
    let error = if limits.wraps {
        wrap_rad(goal_rad - state.angle_rad)
    } else {
        goal_rad - state.angle_rad
    };
    // The fastest rate from which the error can still be closed without overshoot.
    let stopping_rate = (2.0 * limits.max_acceleration_rad_s2 * error.abs()).sqrt();
    let wanted = (goal_rate_rad_s + w * error)
        .clamp(
            -stopping_rate.max(goal_rate_rad_s.abs()),
            stopping_rate.max(goal_rate_rad_s.abs()),
        )
        .clamp(-limits.max_rate_rad_s, limits.max_rate_rad_s);
    let step = limits.max_acceleration_rad_s2 * dt_s;
    let rate = state.rate_rad_s + (wanted - state.rate_rad_s).clamp(-step, step);
    let mut angle = state.angle_rad + 0.5 * (state.rate_rad_s + rate) * dt_s;
    if limits.wraps {
        angle = wrap_rad(angle);
    }
    Angle {
        angle_rad: angle,
        rate_rad_s: rate,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> MotionLimits {
        MotionLimits {
            bandwidth_rad_s: 1.5,
            max_speed_m_s: 6.0,
            max_acceleration_m_s2: 2.0,
            max_jerk_m_s3: 4.0,
        }
    }

    #[test]
    fn a_goal_moving_steadily_is_followed_without_lag_and_within_the_limits() {
        let l = limits();
        let v = Vec3::new(1.4, 0.3, 0.0);
        let mut state = Kinematic::at_rest(Vec3::new(0.5, -0.5, 3.0));
        let dt = 0.04;
        for k in 0..500 {
            let t = k as f64 * dt;
            let goal = Vec3::new(0.0, 0.0, 3.0) + v * t;
            let jerk = jerk_towards(&state, &goal, &v, &l);
            assert!(jerk.norm() <= l.max_jerk_m_s3 + 1e-9);
            state = advance(&state, &jerk, dt, &l, None);
            assert!(state.acceleration_m_s2.norm() <= l.max_acceleration_m_s2 + 1e-9);
            assert!(state.velocity_m_s.norm() <= l.max_speed_m_s + 1e-9);
        }
        let goal = Vec3::new(0.0, 0.0, 3.0) + v * (500.0 * dt);
        assert!(
            (state.position_m - goal).norm() < 0.06,
            "{:?}",
            state.position_m - goal
        );
        assert!((state.velocity_m_s - v).norm() < 1e-3);
    }

    #[test]
    fn a_jump_is_approached_without_overshoot_worth_the_name() {
        let l = limits();
        let mut state = Kinematic::at_rest(Vec3::zeros());
        let goal = Vec3::new(3.0, 0.0, 0.0);
        let mut furthest: f64 = 0.0;
        for _ in 0..500 {
            let jerk = jerk_towards(&state, &goal, &Vec3::zeros(), &l);
            state = advance(&state, &jerk, 0.04, &l, None);
            furthest = furthest.max(state.position_m.x);
        }
        assert!((state.position_m - goal).norm() < 1e-3);
        assert!(furthest < 3.0 + 0.05, "overshot to {furthest}");
    }

    fn bearing(from: &Vec3, pivot: &Vec3) -> f64 {
        (from.y - pivot.y).atan2(from.x - pivot.x)
    }

    #[test]
    fn a_goal_across_the_people_is_reached_round_them_not_through_them() {
        let l = limits();
        let orbit = Orbit {
            pivot_m: Vec3::new(0.0, 0.0, 1.6),
            pivot_m_s: Vec3::zeros(),
            max_bearing_rate_rad_s: 0.8 * 17f64.to_radians(),
        };
        // From one side to the other (175 degrees round), at 5 m.
        let start = Vec3::new(5.0, 0.0, 3.0);
        let goal = Vec3::new(-5.0 * 175f64.to_radians().cos().abs(), 0.44, 3.0);
        let mut state = Kinematic::at_rest(start);
        let dt = 0.04;
        let (mut nearest_m, mut furthest_m) = (f64::INFINITY, 0.0f64);
        let mut last_bearing = bearing(&state.position_m, &orbit.pivot_m);
        let mut fastest_rad_s: f64 = 0.0;
        for _ in 0..1500 {
            let jerk = jerk_around(&state, &goal, &Vec3::zeros(), &orbit, &l);
            state = advance(&state, &jerk, dt, &l, Some(&orbit));
            let off = state.position_m - orbit.pivot_m;
            nearest_m = nearest_m.min(off.x.hypot(off.y));
            furthest_m = furthest_m.max(off.x.hypot(off.y));
            let b = bearing(&state.position_m, &orbit.pivot_m);
            fastest_rad_s = fastest_rad_s.max(wrap_rad(b - last_bearing).abs() / dt);
            last_bearing = b;
        }
        assert!(
            (state.position_m - goal).norm() < 0.05,
            "{:?}",
            state.position_m
        );
        // Round, at about its radius (a chord would pass 0.4 m from the pivot).
        assert!(nearest_m > 4.8, "came within {nearest_m} m of the pivot");
        assert!(furthest_m < 5.2, "drifted out to {furthest_m} m");
        assert!(
            fastest_rad_s <= orbit.max_bearing_rate_rad_s * 1.02,
            "turned at {fastest_rad_s} rad/s"
        );
    }

    #[test]
    fn the_bearing_rate_binds_relative_to_a_moving_pivot_only() {
        let l = limits();
        let v = Vec3::new(1.4, 0.0, 0.0);
        let orbit = |t: f64| Orbit {
            pivot_m: Vec3::new(0.0, 0.0, 1.6) + v * t,
            pivot_m_s: v,
            max_bearing_rate_rad_s: 0.2,
        };
        // A camera 4 m beside a walker, its goal keeping beside it: followed without lag, since
        // its bearing does not turn.
        let mut state = Kinematic {
            position_m: Vec3::new(0.0, -4.0, 3.0),
            velocity_m_s: v,
            acceleration_m_s2: Vec3::zeros(),
        };
        let dt = 0.04;
        for k in 0..250 {
            let t = k as f64 * dt;
            let goal = Vec3::new(0.0, -4.0, 3.0) + v * t;
            let o = orbit(t);
            let jerk = jerk_around(&state, &goal, &v, &o, &l);
            state = advance(&state, &jerk, dt, &l, Some(&o));
        }
        let goal = Vec3::new(0.0, -4.0, 3.0) + v * (250.0 * dt);
        assert!((state.position_m - goal).norm() < 0.05);
        // Held across its line of sight: a state moving across at 3 m/s keeps 0.2 rad/s x 4 m.
        let crossing = Kinematic {
            position_m: Vec3::new(0.0, -4.0, 3.0),
            velocity_m_s: Vec3::new(3.0, 0.5, 0.0),
            acceleration_m_s2: Vec3::new(1.0, 0.0, 0.0),
        };
        let held = hold_bearing_rate(crossing, &orbit(0.0));
        assert!((held.velocity_m_s - Vec3::new(1.4 + 0.8, 0.5, 0.0)).norm() < 1e-12);
        assert!(held.acceleration_m_s2.norm() < 1e-12);
    }

    #[test]
    fn an_angle_turns_within_its_rate_and_stops_on_the_goal() {
        let l = AngleLimits {
            bandwidth_rad_s: 4.0,
            max_rate_rad_s: 17f64.to_radians(),
            max_acceleration_rad_s2: 60f64.to_radians(),
            wraps: true,
        };
        let mut a = Angle {
            angle_rad: 3.0,
            rate_rad_s: 0.0,
        };
        // The short way round from 3.0 to -3.0 is 0.28 rad through pi.
        let mut reversals = 0;
        let mut last_rate: f64 = 0.0;
        for _ in 0..200 {
            a = follow_angle(&a, -3.0, 0.0, 0.04, &l);
            assert!(a.rate_rad_s.abs() <= l.max_rate_rad_s + 1e-12);
            if a.rate_rad_s * last_rate < 0.0 && a.rate_rad_s.abs() > 1e-3 {
                reversals += 1;
            }
            last_rate = a.rate_rad_s;
        }
        assert!(wrap_rad(a.angle_rad + 3.0).abs() < 1e-3, "{}", a.angle_rad);
        assert_eq!(reversals, 0);
    }
}

//! Following a moving goal smoothly: the camera's reference position as a jerk-limited triple
//! integrator, and the view's yaw and pitch as rate- and acceleration-limited double
//! integrators. No overshoot to speak of (critically damped), so no back-and-forth.
//!
//! Position: with the goal `g` and its velocity `g'` (the lead), the jerk is
//! `j = w^3 (g - p) + 3 w^2 (g' - v) - 3 w a` (three poles at `-w`), clipped to the jerk limit;
//! the acceleration and the speed are then held within theirs. A goal moving steadily is
//! followed with no lag; one that jumps is approached in about `5 / w` seconds.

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

/// `state` after `dt_s` at `jerk`, its acceleration and speed held within `limits` (a speed at
/// the limit loses the acceleration that would raise it).
pub fn advance(state: &Kinematic, jerk_m_s3: &Vec3, dt_s: f64, limits: &MotionLimits) -> Kinematic {
    let acceleration = clamp_norm(
        state.acceleration_m_s2 + jerk_m_s3 * dt_s,
        limits.max_acceleration_m_s2,
    );
    let mean_acceleration = 0.5 * (state.acceleration_m_s2 + acceleration);
    let mut velocity = state.velocity_m_s + mean_acceleration * dt_s;
    let mut acceleration = acceleration;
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
            state = advance(&state, &jerk, dt, &l);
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
            state = advance(&state, &jerk, 0.04, &l);
            furthest = furthest.max(state.position_m.x);
        }
        assert!((state.position_m - goal).norm() < 1e-3);
        assert!(furthest < 3.0 + 0.05, "overshot to {furthest}");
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

//! Differential flatness of a quadrotor (DESIGN section 6): from the derivatives of a C4 position
//! trajectory to the thrust and attitude motion the vehicle needs to follow it.
//!
//! Owns: the thrust acceleration `a_T = p'' + g z + k p'` (k a linear drag per second, 0 allowed),
//! the tilt of `a_T` from +z, the thrust-to-weight ratio `|a_T| / g`, and the roll/pitch body rate
//! `|j_perp| / |a_T|`, where `j = d(a_T)/dt = p''' + k p''` and `j_perp` is its part orthogonal to
//! `a_T`. Yaw is flat too and is limited separately (its rate is the trajectory's `psi'`).
//!
//! Why the body rate is `|j_perp| / |a_T|`: the thrust acts along the body z axis, so the body z
//! axis is the unit vector `n = a_T / |a_T|`. Its derivative is `n' = j_perp / |a_T|`, and `|n'|`
//! is the rate at which the thrust axis turns, the roll/pitch part of the body angular velocity.
//!
//! Pure: plain numbers in, plain numbers out; the limits themselves are `profile`'s.

use std::f64::consts::PI;

use crate::core::geometry::{Vec3, horizontal, up};

/// Standard gravity (m/s^2).
pub const GRAVITY_M_S2: f64 = 9.80665;

/// Below this thrust acceleration (m/s^2) the vehicle is in free fall: the thrust axis, and so the
/// attitude, is undefined.
const FREE_FALL_M_S2: f64 = 1e-9;

/// Derivatives of a C4 position trajectory at one instant (ENU, z up).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlatOutput {
    pub velocity_m_s: Vec3,
    pub acceleration_m_s2: Vec3,
    pub jerk_m_s3: Vec3,
}

impl FlatOutput {
    /// At rest: every derivative zero (hovering, or the ends of an eased transition).
    pub fn at_rest() -> Self {
        Self {
            velocity_m_s: Vec3::zeros(),
            acceleration_m_s2: Vec3::zeros(),
            jerk_m_s3: Vec3::zeros(),
        }
    }
}

/// What the vehicle must do to follow it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Effort {
    /// `a_T = p'' + g z + k p'`: the specific thrust the rotors must produce (m/s^2).
    pub thrust_acceleration_m_s2: Vec3,
    /// Angle between `a_T` and +z, in [0, pi]; pi in free fall.
    pub tilt_rad: f64,
    /// `|a_T| / g`: 1 in hover.
    pub thrust_to_weight: f64,
    /// Roll/pitch rate `|j_perp| / |a_T|`; infinite in free fall.
    pub body_rate_rad_s: f64,
}

/// `a_T = p'' + g z + k p'`, with `k` the linear drag per second.
pub fn thrust_acceleration(flat: &FlatOutput, drag_per_s: f64) -> Vec3 {
    flat.acceleration_m_s2 + GRAVITY_M_S2 * up() + drag_per_s * flat.velocity_m_s
}

/// `d(a_T)/dt = p''' + k p''`.
pub fn thrust_jerk(flat: &FlatOutput, drag_per_s: f64) -> Vec3 {
    flat.jerk_m_s3 + drag_per_s * flat.acceleration_m_s2
}

/// Angle of `v` from +z, in [0, pi]. `atan2` keeps full precision near 0 and pi, where `acos`
/// of a cosine loses half the digits.
fn angle_from_up(v: &Vec3) -> f64 {
    horizontal(v).norm().atan2(v.z)
}

/// Rate at which the direction of `thrust` turns when it changes at `thrust_rate`:
/// `|j - (j.n) n| / |a_T|` with `n` the unit thrust direction.
fn turn_rate(thrust: &Vec3, thrust_rate: &Vec3) -> f64 {
    let magnitude = thrust.norm();
    let axis = thrust / magnitude;
    let across = thrust_rate - thrust_rate.dot(&axis) * axis;
    across.norm() / magnitude
}

/// The thrust, attitude and body rate needed to follow `flat` against a linear drag `drag_per_s`.
pub fn effort(flat: &FlatOutput, drag_per_s: f64) -> Effort {
    let thrust = thrust_acceleration(flat, drag_per_s);
    let magnitude = thrust.norm();
    let thrust_to_weight = magnitude / GRAVITY_M_S2;
    if magnitude < FREE_FALL_M_S2 {
        return Effort {
            thrust_acceleration_m_s2: thrust,
            tilt_rad: PI,
            thrust_to_weight,
            body_rate_rad_s: f64::INFINITY,
        };
    }
    Effort {
        thrust_acceleration_m_s2: thrust,
        tilt_rad: angle_from_up(&thrust),
        thrust_to_weight,
        body_rate_rad_s: turn_rate(&thrust, &thrust_jerk(flat, drag_per_s)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn free_fall_is_the_worst_case_not_nan() {
        let falling = FlatOutput {
            acceleration_m_s2: -GRAVITY_M_S2 * up(),
            jerk_m_s3: Vec3::new(1.0, 0.0, 0.0),
            ..FlatOutput::at_rest()
        };
        let e = effort(&falling, 0.0);
        assert_eq!(e.tilt_rad, PI);
        assert_eq!(e.body_rate_rad_s, f64::INFINITY);
        assert_eq!(e.thrust_to_weight, 0.0);
    }

    #[test]
    fn thrust_straight_down_is_tilted_by_pi() {
        let diving = FlatOutput {
            acceleration_m_s2: -2.0 * GRAVITY_M_S2 * up(),
            ..FlatOutput::at_rest()
        };
        let e = effort(&diving, 0.0);
        assert!((e.tilt_rad - PI).abs() < 1e-15);
        assert!((e.thrust_to_weight - 1.0).abs() < 1e-15);
        assert_eq!(e.body_rate_rad_s, 0.0);
    }

    #[test]
    fn jerk_along_the_thrust_turns_nothing() {
        let flat = FlatOutput {
            acceleration_m_s2: Vec3::new(3.0, 0.0, 0.0),
            jerk_m_s3: Vec3::new(3.0, 0.0, GRAVITY_M_S2) * 0.7,
            ..FlatOutput::at_rest()
        };
        assert!(effort(&flat, 0.0).body_rate_rad_s < 1e-15);
    }
}

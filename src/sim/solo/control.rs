//! The position controller: ArduCopter's AC_PosControl in miniature, pure and in ENU metres.
//!
//! Owns two stages, as the real one has them:
//!
//! 1. **Shaping** ([`PositionController::update`], first half): the *desired* trajectory
//!    (position, velocity, acceleration) is pulled toward the mode's *input* by ArduCopter's
//!    jerk-limited kinematic shaping (`shape_pos_vel_accel_xy` / `shape_vel_accel_xy` /
//!    `shape_accel`, AP_Math/control.cpp): a square-root controller on the position error with
//!    gain `0.5 j / a` and half the acceleration limit, then one on the velocity
//!    error with gain `j / a`, the input's own acceleration added as feed-forward, and the change
//!    of acceleration limited to the jerk `j`. An input that is kinematically consistent (a
//!    position moving with its velocity and acceleration) is followed exactly; one without its
//!    acceleration (position + velocity only) lags by about `a_missing / (KPv KPa)`.
//! 2. **Feedback** (second half): position P (square-root limited) to a velocity correction,
//!    velocity PI to an acceleration, plus the desired acceleration as feed-forward. The I term
//!    stands in for ArduCopter's velocity I and its learned hover throttle; it is frozen while the
//!    thrust mapping reports saturation (anti-windup).
//!
//! The output is the acceleration command; [`thrust_command`] turns it into a thrust vector
//! within the tilt and thrust limits (altitude first, as ArduCopter does). Yaw is not here (see
//! `autopilot`). Gains default to the Solo parameter file's (Tools/Frame_params/
//! Solo_Copter-4.param: PSC_VELXY_P 1.41, PSC_VELXY_I 0.51) and ArduCopter's defaults otherwise
//! (PSC_POSXY_P 1, PSC_POSZ_P 1, PSC_VELZ_P 5, PSC_JERK_XY and PSC_JERK_Z 5 m/s^3).

use crate::core::flight::GRAVITY_M_S2;
use crate::core::geometry::Vec3;

/// Horizontal shaping limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HorizontalLimits {
    pub speed_m_s: f64,
    pub accel_m_s2: f64,
    pub jerk_m_s3: f64,
}

/// Vertical shaping limits (both speeds positive).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VerticalLimits {
    pub climb_m_s: f64,
    pub descent_m_s: f64,
    pub accel_m_s2: f64,
    pub jerk_m_s3: f64,
}

/// The limits one mode shapes its input with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeLimits {
    pub horizontal: HorizontalLimits,
    pub vertical: VerticalLimits,
    /// Limit the total velocity and acceleration, not just the corrections (ArduCopter's
    /// `limit_output`: false in GUIDED, whose setpoints carry their own feed-forward).
    pub limit_total: bool,
}

/// What a mode asks of the horizontal axes (ENU; z ignored).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum HorizontalInput {
    /// Be at `position_m` moving at `velocity_m_s` accelerating at `accel_m_s2`.
    Track {
        position_m: Vec3,
        velocity_m_s: Vec3,
        accel_m_s2: Vec3,
    },
    /// Fly `velocity_m_s` (the position target integrates along, so stopping holds).
    Velocity {
        velocity_m_s: Vec3,
        accel_m_s2: Vec3,
    },
    /// No position estimate: stay level (zero horizontal acceleration) and drift.
    Level,
}

/// What a mode asks of the vertical axis (heights above home, up positive).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum VerticalInput {
    Track {
        height_m: f64,
        climb_m_s: f64,
        accel_m_s2: f64,
    },
    /// Climb (or, negative, sink) at this rate.
    Climb { climb_m_s: f64 },
}

/// One step's input.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlInput {
    pub horizontal: HorizontalInput,
    pub vertical: VerticalInput,
}

/// Feedback gains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gains {
    /// PSC_POSXY_P, 1/s.
    pub pos_xy_p: f64,
    /// PSC_VELXY_P, 1/s.
    pub vel_xy_p: f64,
    /// PSC_VELXY_I, 1/s^2.
    pub vel_xy_i: f64,
    /// PSC_VELXY_IMAX, m/s^2.
    pub vel_xy_imax_m_s2: f64,
    /// PSC_POSZ_P, 1/s.
    pub pos_z_p: f64,
    /// PSC_VELZ_P, 1/s.
    pub vel_z_p: f64,
    /// Vertical I (stands in for PSC_ACCZ_I and the hover-throttle learning), 1/s^2.
    pub vel_z_i: f64,
    pub vel_z_imax_m_s2: f64,
}

impl Default for Gains {
    fn default() -> Self {
        Self {
            pos_xy_p: 1.0,
            vel_xy_p: 1.41,
            vel_xy_i: 0.51,
            vel_xy_imax_m_s2: 10.0,
            pos_z_p: 1.0,
            vel_z_p: 5.0,
            vel_z_i: 1.0,
            vel_z_imax_m_s2: 8.0,
        }
    }
}

/// The vehicle's measured position and velocity (the simulator's estimate is the truth).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measured {
    pub position_m: Vec3,
    pub velocity_m_s: Vec3,
}

/// Whether the last thrust command was limited, per axis group.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Saturation {
    pub horizontal: bool,
    pub vertical: bool,
}

/// The shaped trajectory the feedback tracks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Desired {
    pub position_m: Vec3,
    pub velocity_m_s: Vec3,
    pub accel_m_s2: Vec3,
}

/// ArduCopter's `sqrt_controller`: linear (`error p`) near zero, `sqrt(2 a |e|)` beyond
/// `a / p^2`, never overshooting the error within `dt`.
pub fn sqrt_controller(error: f64, p: f64, second_ord_lim: f64, dt_s: f64) -> f64 {
    let rate = if second_ord_lim <= 0.0 {
        error * p
    } else if p <= 0.0 {
        error.signum() * (2.0 * second_ord_lim * error.abs()).sqrt()
    } else {
        let linear_m = second_ord_lim / (p * p);
        if error.abs() > linear_m {
            error.signum() * (2.0 * second_ord_lim * (error.abs() - linear_m / 2.0)).sqrt()
        } else {
            error * p
        }
    };
    if dt_s > 0.0 {
        rate.clamp(-error.abs() / dt_s, error.abs() / dt_s)
    } else {
        rate
    }
}

/// [`sqrt_controller`] along a vector's direction.
pub fn sqrt_controller_vec(error: &Vec3, p: f64, second_ord_lim: f64, dt_s: f64) -> Vec3 {
    let length = error.norm();
    if length <= 0.0 {
        return Vec3::zeros();
    }
    error * (sqrt_controller(length, p, second_ord_lim, dt_s) / length)
}

fn limit_length(v: Vec3, max: f64) -> Vec3 {
    let length = v.norm();
    if length > max && length > 0.0 {
        v * (max / length)
    } else {
        v
    }
}

fn flat(v: &Vec3) -> Vec3 {
    Vec3::new(v.x, v.y, 0.0)
}

/// The controller's state: the desired trajectory and the integrators.
#[derive(Clone, Debug, PartialEq)]
pub struct PositionController {
    desired: Desired,
    integrator_xy_m_s2: Vec3,
    integrator_z_m_s2: f64,
}

impl PositionController {
    /// Desired = the vehicle's state, no integrator: a bumpless start.
    pub fn new(measured: &Measured) -> Self {
        Self {
            desired: Desired {
                position_m: measured.position_m,
                velocity_m_s: measured.velocity_m_s,
                accel_m_s2: Vec3::zeros(),
            },
            integrator_xy_m_s2: Vec3::zeros(),
            integrator_z_m_s2: 0.0,
        }
    }

    pub fn desired(&self) -> &Desired {
        &self.desired
    }

    /// Restart the desired trajectory from the vehicle's state (a mode change); the integrators
    /// keep what they have learned (wind, drag, hover).
    pub fn reset_to(&mut self, measured: &Measured, accel_m_s2: &Vec3) {
        self.desired = Desired {
            position_m: measured.position_m,
            velocity_m_s: measured.velocity_m_s,
            accel_m_s2: *accel_m_s2,
        };
    }

    /// Forget the integrators too (on the ground, disarmed).
    pub fn reset_all(&mut self, measured: &Measured) {
        *self = Self::new(measured);
    }

    /// One step: shape the desired trajectory toward `input`, and return the acceleration
    /// command (ENU, without gravity) that makes the vehicle follow it.
    pub fn update(
        &mut self,
        input: &ControlInput,
        limits: &ShapeLimits,
        gains: &Gains,
        measured: &Measured,
        saturation: Saturation,
        dt_s: f64,
    ) -> Vec3 {
        let accel_xy = self.shape_horizontal(&input.horizontal, limits, measured, dt_s);
        let accel_z = self.shape_vertical(&input.vertical, limits, dt_s);
        self.desired.accel_m_s2 = Vec3::new(accel_xy.x, accel_xy.y, accel_z);
        let command_xy = match input.horizontal {
            HorizontalInput::Level => Vec3::zeros(),
            _ => self.feedback_horizontal(limits, gains, measured, saturation, dt_s),
        };
        let command_z = self.feedback_vertical(limits, gains, measured, saturation, dt_s);
        self.advance(dt_s);
        Vec3::new(command_xy.x, command_xy.y, command_z)
    }

    /// The next desired horizontal acceleration.
    fn shape_horizontal(
        &mut self,
        input: &HorizontalInput,
        limits: &ShapeLimits,
        measured: &Measured,
        dt_s: f64,
    ) -> Vec3 {
        let HorizontalLimits {
            speed_m_s,
            accel_m_s2,
            jerk_m_s3,
        } = limits.horizontal;
        let d = &self.desired;
        let (velocity_target, accel_input) = match *input {
            HorizontalInput::Level => {
                // Follow the vehicle so that regaining position control is bumpless.
                self.desired.position_m.x = measured.position_m.x;
                self.desired.position_m.y = measured.position_m.y;
                self.desired.velocity_m_s.x = measured.velocity_m_s.x;
                self.desired.velocity_m_s.y = measured.velocity_m_s.y;
                return Vec3::zeros();
            }
            HorizontalInput::Track {
                position_m,
                velocity_m_s,
                accel_m_s2: accel_in,
            } => {
                let kp_v = 0.5 * jerk_m_s3 / accel_m_s2;
                let error = flat(&(position_m - d.position_m));
                let correction = limit_length(
                    sqrt_controller_vec(&error, kp_v, 0.5 * accel_m_s2, dt_s),
                    speed_m_s,
                );
                (correction + flat(&velocity_m_s), flat(&accel_in))
            }
            HorizontalInput::Velocity {
                velocity_m_s,
                accel_m_s2: accel_in,
            } => (flat(&velocity_m_s), flat(&accel_in)),
        };
        let velocity_target = if limits.limit_total {
            limit_length(velocity_target, speed_m_s)
        } else {
            velocity_target
        };
        let kp_a = jerk_m_s3 / accel_m_s2;
        let velocity_error = velocity_target - flat(&d.velocity_m_s);
        let correction = limit_length(
            sqrt_controller_vec(&velocity_error, kp_a, jerk_m_s3, dt_s),
            accel_m_s2,
        );
        let mut accel_target = correction + accel_input;
        if limits.limit_total {
            accel_target = limit_length(accel_target, accel_m_s2);
        }
        let current = flat(&d.accel_m_s2);
        current + limit_length(accel_target - current, jerk_m_s3 * dt_s)
    }

    /// The next desired vertical acceleration.
    fn shape_vertical(&mut self, input: &VerticalInput, limits: &ShapeLimits, dt_s: f64) -> f64 {
        let VerticalLimits {
            climb_m_s,
            descent_m_s,
            accel_m_s2,
            jerk_m_s3,
        } = limits.vertical;
        let d = &self.desired;
        let (velocity_target, accel_input) = match *input {
            VerticalInput::Track {
                height_m,
                climb_m_s: climb_in,
                accel_m_s2: accel_in,
            } => {
                let kp_v = 0.5 * jerk_m_s3 / accel_m_s2;
                let correction =
                    sqrt_controller(height_m - d.position_m.z, kp_v, 0.5 * accel_m_s2, dt_s)
                        .clamp(-descent_m_s, climb_m_s);
                (correction + climb_in, accel_in)
            }
            VerticalInput::Climb { climb_m_s: rate } => (rate, 0.0),
        };
        let velocity_target = if limits.limit_total {
            velocity_target.clamp(-descent_m_s, climb_m_s)
        } else {
            velocity_target
        };
        let kp_a = jerk_m_s3 / accel_m_s2;
        let correction = sqrt_controller(velocity_target - d.velocity_m_s.z, kp_a, jerk_m_s3, dt_s)
            .clamp(-accel_m_s2, accel_m_s2);
        let mut accel_target = correction + accel_input;
        if limits.limit_total {
            accel_target = accel_target.clamp(-accel_m_s2, accel_m_s2);
        }
        let current = d.accel_m_s2.z;
        current + (accel_target - current).clamp(-jerk_m_s3 * dt_s, jerk_m_s3 * dt_s)
    }

    fn feedback_horizontal(
        &mut self,
        limits: &ShapeLimits,
        gains: &Gains,
        measured: &Measured,
        saturation: Saturation,
        dt_s: f64,
    ) -> Vec3 {
        let d = &self.desired;
        let error = flat(&(d.position_m - measured.position_m));
        let correction = limit_length(
            sqrt_controller_vec(&error, gains.pos_xy_p, limits.horizontal.accel_m_s2, dt_s),
            limits.horizontal.speed_m_s,
        );
        let velocity_error = flat(&d.velocity_m_s) + correction - flat(&measured.velocity_m_s);
        if !saturation.horizontal {
            self.integrator_xy_m_s2 = limit_length(
                self.integrator_xy_m_s2 + velocity_error * (gains.vel_xy_i * dt_s),
                gains.vel_xy_imax_m_s2,
            );
        }
        flat(&d.accel_m_s2) + velocity_error * gains.vel_xy_p + self.integrator_xy_m_s2
    }

    fn feedback_vertical(
        &mut self,
        limits: &ShapeLimits,
        gains: &Gains,
        measured: &Measured,
        saturation: Saturation,
        dt_s: f64,
    ) -> f64 {
        let d = &self.desired;
        let v = &limits.vertical;
        let correction = sqrt_controller(
            d.position_m.z - measured.position_m.z,
            gains.pos_z_p,
            v.accel_m_s2,
            dt_s,
        )
        .clamp(-v.descent_m_s, v.climb_m_s);
        let velocity_error = d.velocity_m_s.z + correction - measured.velocity_m_s.z;
        if !saturation.vertical {
            self.integrator_z_m_s2 = (self.integrator_z_m_s2
                + velocity_error * gains.vel_z_i * dt_s)
                .clamp(-gains.vel_z_imax_m_s2, gains.vel_z_imax_m_s2);
        }
        d.accel_m_s2.z + velocity_error * gains.vel_z_p + self.integrator_z_m_s2
    }

    /// Move the desired trajectory on by `dt_s` at its acceleration.
    fn advance(&mut self, dt_s: f64) {
        let d = &mut self.desired;
        d.position_m += d.velocity_m_s * dt_s + d.accel_m_s2 * (0.5 * dt_s * dt_s);
        d.velocity_m_s += d.accel_m_s2 * dt_s;
    }
}

/// The thrust vector (specific force, ENU m/s^2) for an acceleration command, and whether it
/// had to be limited: vertical thrust within `[min, max] g` first, then the lean within
/// `max_tilt_rad`, then the total thrust within `max g` taken from the lean (ArduCopter keeps
/// altitude before attitude).
pub fn thrust_command(
    accel_command_m_s2: &Vec3,
    max_tilt_rad: f64,
    thrust_to_weight_min: f64,
    thrust_to_weight_max: f64,
) -> (Vec3, Saturation) {
    let g = GRAVITY_M_S2;
    let wanted_z = accel_command_m_s2.z + g;
    let max_thrust = thrust_to_weight_max * g;
    let thrust_z = wanted_z.clamp(thrust_to_weight_min * g, max_thrust);
    let mut saturation = Saturation {
        horizontal: false,
        vertical: thrust_z != wanted_z,
    };
    let wanted_xy = flat(accel_command_m_s2);
    let max_lean = thrust_z * max_tilt_rad.tan();
    let max_by_thrust = (max_thrust * max_thrust - thrust_z * thrust_z)
        .max(0.0)
        .sqrt();
    let max_xy = max_lean.min(max_by_thrust);
    let thrust_xy = limit_length(wanted_xy, max_xy);
    saturation.horizontal = wanted_xy.norm() > max_xy;
    (Vec3::new(thrust_xy.x, thrust_xy.y, thrust_z), saturation)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> ShapeLimits {
        ShapeLimits {
            horizontal: HorizontalLimits {
                speed_m_s: 10.0,
                accel_m_s2: 2.5,
                jerk_m_s3: 5.0,
            },
            vertical: VerticalLimits {
                climb_m_s: 2.5,
                descent_m_s: 1.5,
                accel_m_s2: 1.0,
                jerk_m_s3: 5.0,
            },
            limit_total: true,
        }
    }

    /// A point mass driven directly by the command (no lag), for the shaping alone.
    fn run(
        input: ControlInput,
        limits: &ShapeLimits,
        seconds: f64,
        mut each: impl FnMut(&Measured, &Vec3),
    ) -> Measured {
        let dt = 0.0025;
        let mut m = Measured {
            position_m: Vec3::zeros(),
            velocity_m_s: Vec3::zeros(),
        };
        let mut c = PositionController::new(&m);
        for _ in 0..(seconds / dt) as usize {
            let a = c.update(
                &input,
                limits,
                &Gains::default(),
                &m,
                Saturation::default(),
                dt,
            );
            each(&m, &a);
            m.position_m += m.velocity_m_s * dt + a * (0.5 * dt * dt);
            m.velocity_m_s += a * dt;
        }
        m
    }

    #[test]
    fn sqrt_controller_is_linear_then_square_root_and_never_overshoots() {
        assert!((sqrt_controller(0.1, 2.0, 4.0, 0.0) - 0.2).abs() < 1e-12);
        // Beyond a / p^2 = 1 m: sqrt(2 a (e - 0.5)).
        assert!((sqrt_controller(-3.0, 2.0, 4.0, 0.0) + (2.0f64 * 4.0 * 2.5).sqrt()).abs() < 1e-12);
        assert!((sqrt_controller(0.01, 100.0, 0.0, 0.01) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_position_step_keeps_speed_and_acceleration_limits_and_settles() {
        let input = ControlInput {
            horizontal: HorizontalInput::Track {
                position_m: Vec3::new(30.0, 0.0, 0.0),
                velocity_m_s: Vec3::zeros(),
                accel_m_s2: Vec3::zeros(),
            },
            vertical: VerticalInput::Track {
                height_m: 5.0,
                climb_m_s: 0.0,
                accel_m_s2: 0.0,
            },
        };
        let lim = limits();
        let (mut peak_v, mut peak_vz, mut peak_a) = (0.0f64, 0.0f64, 0.0f64);
        let end = run(input, &lim, 30.0, |m, a| {
            peak_v = peak_v.max(flat(&m.velocity_m_s).norm());
            peak_vz = peak_vz.max(m.velocity_m_s.z);
            peak_a = peak_a.max(flat(a).norm());
        });
        assert!(peak_v <= 10.0 + 1e-6, "{peak_v}");
        assert!(peak_vz <= 2.5 + 1e-6, "{peak_vz}");
        // Feedback adds a little on top of the shaped 2.5 m/s^2.
        assert!(peak_a < 2.5 * 1.1, "{peak_a}");
        assert!(
            (end.position_m - Vec3::new(30.0, 0.0, 5.0)).norm() < 0.01,
            "{end:?}"
        );
        assert!(end.velocity_m_s.norm() < 0.01);
    }

    #[test]
    fn a_velocity_step_reaches_the_velocity_within_the_jerk_limit() {
        let input = ControlInput {
            horizontal: HorizontalInput::Velocity {
                velocity_m_s: Vec3::new(0.0, 4.0, 0.0),
                accel_m_s2: Vec3::zeros(),
            },
            vertical: VerticalInput::Climb { climb_m_s: -1.0 },
        };
        let lim = limits();
        let mut previous = Vec3::zeros();
        let mut peak_jerk = 0.0f64;
        let end = run(input, &lim, 8.0, |_, a| {
            peak_jerk = peak_jerk.max((flat(a) - flat(&previous)).norm() / 0.0025);
            previous = *a;
        });
        assert!(
            (end.velocity_m_s - Vec3::new(0.0, 4.0, -1.0)).norm() < 1e-3,
            "{end:?}"
        );
        // The command is the shaped acceleration plus feedback of a tiny error.
        assert!(peak_jerk < 5.0 * 1.2, "{peak_jerk}");
    }

    #[test]
    fn thrust_keeps_altitude_first_then_tilt() {
        let tilt = 20f64.to_radians();
        let (t, s) = thrust_command(&Vec3::new(9.0, 0.0, 0.0), tilt, 0.1, 2.0);
        assert!(s.horizontal && !s.vertical);
        assert!((t.z - GRAVITY_M_S2).abs() < 1e-12);
        assert!((t.x / t.z - tilt.tan()).abs() < 1e-12);
        let (t, s) = thrust_command(&Vec3::new(0.0, 0.0, -20.0), tilt, 0.1, 2.0);
        assert!(s.vertical && (t.z - 0.1 * GRAVITY_M_S2).abs() < 1e-12);
        let (t, _) = thrust_command(&Vec3::new(1.0, 1.0, 0.5), tilt, 0.1, 2.0);
        assert_eq!(t, Vec3::new(1.0, 1.0, 0.5 + GRAVITY_M_S2));
    }
}

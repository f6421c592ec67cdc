//! The safety of a live setpoint against people who move: what the vehicle would fly if the
//! stream died now (the link-loss drift and brake of `core::flight::link_loss`) or if the
//! director held now (ArduCopter's BRAKE run), checked in continuous time against spheres that
//! move with their subjects' predicted velocities and grow with the speed uncertainty.
//!
//! A [`MovingSphere`] is `|x - (c + u t)| >= R + k t`. A stop path `q(t)` clears it when the
//! relative path `q(t) - u t` stays `R + k t` from `c`: the path is walked as chords of
//! duration `h`, each allowed the most a curve with acceleration at most `A` strays from its
//! chord, `A h^2 / 8`, and each checked against the radius at its later end, so the clearance
//! returned errs low by at most that sag. The stop paths, from a setpoint `(p, v, a)`:
//!
//! - link loss: `p + v t + a t^2 / 2` for the guided timeout `T_g`, then braking along the
//!   velocity reached at the profile's conservative deceleration `a_b` (DESIGN section 9);
//! - BRAKE: the straight run of `core::flight::link_loss::abort_stop_m`, its length `L`
//!   covered as `L (1 - exp(-t / tau))` with `tau` the run's time (`brake_mode_time_constant_s`
//!   plus the lean allowance), at rest once its speed has decayed below 0.1 m/s (so a camera
//!   that hardly moves is at rest at once), and at its end after `3 tau`.
//!
//! Each is followed until the vehicle is at rest and then `after_stop_s` longer (the people
//! walk on into a stopped vehicle; they are predicted no further).

use crate::core::flight::link_loss::{Setpoint, abort_stop_m};
use crate::core::flight::link_profile::LinkProfile;
use crate::core::geometry::{Vec3, segment_distance_m};

/// A subject's safety sphere as it is predicted to move.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MovingSphere {
    /// The centre now, ENU metres.
    pub centre_m: Vec3,
    pub velocity_m_s: Vec3,
    /// The radius now, metres.
    pub radius_m: f64,
    /// How fast the radius grows with the prediction's age, m/s.
    pub growth_m_s: f64,
}

/// Chords one stop path is walked in.
const CHORDS: usize = 32;

/// A stop path: position at a time, its duration and a bound on its acceleration.
trait StopPath {
    fn at_m(&self, t_s: f64) -> Vec3;
    /// When it comes to rest, seconds.
    fn rest_s(&self) -> f64;
    fn max_acceleration_m_s2(&self) -> f64;
}

struct LinkLossStop {
    setpoint: Setpoint,
    timeout_s: f64,
    brake_direction: Vec3,
    brake_speed_m_s: f64,
    brake_decel_m_s2: f64,
}

impl LinkLossStop {
    fn new(setpoint: &Setpoint, link: &LinkProfile) -> Self {
        let w = setpoint.velocity_m_s + setpoint.acceleration_m_s2 * link.guid_timeout_s;
        let speed = w.norm();
        Self {
            setpoint: *setpoint,
            timeout_s: link.guid_timeout_s,
            brake_direction: if speed > 0.0 {
                w / speed
            } else {
                Vec3::zeros()
            },
            brake_speed_m_s: speed,
            brake_decel_m_s2: link.brake_deceleration_m_s2,
        }
    }
}

impl StopPath for LinkLossStop {
    fn at_m(&self, t_s: f64) -> Vec3 {
        let s = &self.setpoint;
        let drift = t_s.min(self.timeout_s);
        let q = s.position_m + s.velocity_m_s * drift + s.acceleration_m_s2 * (0.5 * drift * drift);
        let braking =
            (t_s - self.timeout_s).clamp(0.0, self.brake_speed_m_s / self.brake_decel_m_s2);
        q + self.brake_direction
            * (self.brake_speed_m_s * braking - 0.5 * self.brake_decel_m_s2 * braking * braking)
    }

    fn rest_s(&self) -> f64 {
        self.timeout_s + self.brake_speed_m_s / self.brake_decel_m_s2
    }

    fn max_acceleration_m_s2(&self) -> f64 {
        let braking = if self.brake_speed_m_s > 0.0 {
            self.brake_decel_m_s2
        } else {
            0.0
        };
        self.setpoint.acceleration_m_s2.norm().max(braking)
    }
}

struct BrakeStop {
    from_m: Vec3,
    run_m: Vec3,
    tau_s: f64,
}

impl BrakeStop {
    fn new(setpoint: &Setpoint, link: &LinkProfile) -> Self {
        let (from_m, to_m) = abort_stop_m(setpoint, link);
        let speed = setpoint.velocity_m_s.norm();
        let run_m = to_m - from_m;
        Self {
            from_m,
            run_m,
            tau_s: if speed > 0.0 {
                run_m.norm() / speed
            } else {
                1.0
            },
        }
    }
}

/// How many time constants a BRAKE run is followed for before its end is taken.
const BRAKE_TAUS: f64 = 3.0;
/// A vehicle slower than this is at rest (ArduCopter's own figure for a stopped vehicle), m/s.
const STOPPED_M_S: f64 = 0.1;

impl StopPath for BrakeStop {
    fn at_m(&self, t_s: f64) -> Vec3 {
        if t_s >= BRAKE_TAUS * self.tau_s {
            return self.from_m + self.run_m;
        }
        self.from_m + self.run_m * (1.0 - (-t_s / self.tau_s).exp())
    }

    fn rest_s(&self) -> f64 {
        // The speed decays as `exp(-t / tau)`: at rest once below the stopped speed.
        let speed = self.run_m.norm() / self.tau_s;
        (self.tau_s * (speed / STOPPED_M_S).ln()).clamp(0.0, BRAKE_TAUS * self.tau_s)
    }

    fn max_acceleration_m_s2(&self) -> f64 {
        self.run_m.norm() / (self.tau_s * self.tau_s)
    }
}

/// The least clearance of `path`, followed until `after_stop_s` after it comes to rest, to
/// `spheres`.
fn path_clearance_m(path: &dyn StopPath, spheres: &[MovingSphere], after_stop_s: f64) -> f64 {
    let h = (path.rest_s() + after_stop_s) / CHORDS as f64;
    let sag = path.max_acceleration_m_s2() * h * h / 8.0;
    let mut least = f64::INFINITY;
    for sphere in spheres {
        let relative = |t: f64| path.at_m(t) - sphere.velocity_m_s * t;
        let mut from = relative(0.0);
        least = least.min((from - sphere.centre_m).norm() - sphere.radius_m);
        if h > 0.0 {
            for k in 1..=CHORDS {
                let t = k as f64 * h;
                let to = relative(t);
                let radius = sphere.radius_m + sphere.growth_m_s * t;
                least = least.min(segment_distance_m(&from, &to, &sphere.centre_m) - radius - sag);
                from = to;
            }
        }
    }
    if least.is_nan() {
        f64::NEG_INFINITY
    } else {
        least
    }
}

/// The least clearance to `spheres` of both stops from `setpoint` (link loss and BRAKE), each
/// followed until `after_stop_s` after it comes to rest: negative where either would enter a
/// sphere.
pub fn stop_clearance_m(
    setpoint: &Setpoint,
    link: &LinkProfile,
    spheres: &[MovingSphere],
    after_stop_s: f64,
) -> f64 {
    let loss = path_clearance_m(&LinkLossStop::new(setpoint, link), spheres, after_stop_s);
    let brake = path_clearance_m(&BrakeStop::new(setpoint, link), spheres, after_stop_s);
    loss.min(brake)
}

/// The path of a camera that goes on escaping: from `(p, v)` at a constant acceleration
/// `a_e` (the escape's, away from the subjects), `p + v t + a_e t^2 / 2`.
struct EscapePath {
    position_m: Vec3,
    velocity_m_s: Vec3,
    acceleration_m_s2: Vec3,
    horizon_s: f64,
}

impl StopPath for EscapePath {
    fn at_m(&self, t_s: f64) -> Vec3 {
        self.position_m + self.velocity_m_s * t_s + self.acceleration_m_s2 * (0.5 * t_s * t_s)
    }

    fn rest_s(&self) -> f64 {
        self.horizon_s
    }

    fn max_acceleration_m_s2(&self) -> f64 {
        self.acceleration_m_s2.norm()
    }
}

/// The least clearance to `spheres` of a camera at `position_m` moving at `velocity_m_s` that
/// goes on escaping at `acceleration_m_s2` for `horizon_s` (with the stream alive): where it is
/// negative, no motion within the escape's acceleration keeps the camera out of the spheres.
pub fn escape_clearance_m(
    position_m: &Vec3,
    velocity_m_s: &Vec3,
    acceleration_m_s2: &Vec3,
    spheres: &[MovingSphere],
    horizon_s: f64,
) -> f64 {
    let path = EscapePath {
        position_m: *position_m,
        velocity_m_s: *velocity_m_s,
        acceleration_m_s2: *acceleration_m_s2,
        horizon_s,
    };
    path_clearance_m(&path, spheres, 0.0)
}

/// The least clearance of the straight tick from `from_m` to `to_m` (taking `dt_s`) to
/// `spheres`, each at its position and radius at the tick's end, less the sag of a tick at
/// `max_acceleration_m_s2`.
pub fn tick_clearance_m(
    from_m: &Vec3,
    to_m: &Vec3,
    dt_s: f64,
    max_acceleration_m_s2: f64,
    spheres: &[MovingSphere],
) -> f64 {
    let sag = max_acceleration_m_s2 * dt_s * dt_s / 8.0;
    spheres
        .iter()
        .map(|s| {
            let relative_to = to_m - s.velocity_m_s * dt_s;
            segment_distance_m(from_m, &relative_to, &s.centre_m)
                - (s.radius_m + s.growth_m_s * dt_s)
                - sag
        })
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::flight::link_profile::GimbalProtocol;

    fn link() -> LinkProfile {
        LinkProfile {
            guid_timeout_s: 1.0,
            brake_deceleration_m_s2: 0.8,
            brake_mode_time_constant_s: 1.6,
            brake_mode_lean_decel_m_s2: 3.5,
            setpoint_rate_hz: 25.0,
            gimbal_protocol: GimbalProtocol::MountControl,
            rc_sticks_present: false,
        }
    }

    fn still(position_m: Vec3) -> Setpoint {
        Setpoint {
            position_m,
            velocity_m_s: Vec3::zeros(),
            acceleration_m_s2: Vec3::zeros(),
        }
    }

    #[test]
    fn a_hovering_camera_clears_a_still_sphere_by_its_gap() {
        let sphere = MovingSphere {
            centre_m: Vec3::zeros(),
            velocity_m_s: Vec3::zeros(),
            radius_m: 2.0,
            growth_m_s: 0.0,
        };
        let c = stop_clearance_m(&still(Vec3::new(5.0, 0.0, 0.0)), &link(), &[sphere], 1.0);
        assert!((c - 3.0).abs() < 1e-12, "{c}");
    }

    #[test]
    fn a_subject_walking_at_a_hovering_camera_is_seen_coming() {
        // 4 m away, walking at it at 1.4 m/s: the link-loss stop of a hovering camera (at rest
        // after the guided timeout, 1 s) followed 2 s more sees it 0.2 m from the camera.
        let sphere = MovingSphere {
            centre_m: Vec3::zeros(),
            velocity_m_s: Vec3::new(1.4, 0.0, 0.0),
            radius_m: 2.0,
            growth_m_s: 0.0,
        };
        let c = stop_clearance_m(&still(Vec3::new(6.0, 0.0, 0.0)), &link(), &[sphere], 2.0);
        assert!((c - (6.0 - 4.2 - 2.0)).abs() < 1e-9, "{c}");
        // Walking past, 3 m to the side, it never comes within 3 m.
        let past = MovingSphere {
            centre_m: Vec3::new(0.0, 3.0, 0.0),
            ..sphere
        };
        let c = stop_clearance_m(&still(Vec3::new(2.0, 0.0, 0.0)), &link(), &[past], 2.0);
        assert!((c - 1.0).abs() < 1e-9, "{c}");
    }

    #[test]
    fn the_clearance_matches_a_fine_walk_of_the_paths() {
        let sphere = MovingSphere {
            centre_m: Vec3::new(0.0, 0.0, 1.6),
            velocity_m_s: Vec3::new(0.8, 0.6, 0.0),
            radius_m: 2.3,
            growth_m_s: 0.2,
        };
        let setpoint = Setpoint {
            position_m: Vec3::new(5.0, 2.0, 3.0),
            velocity_m_s: Vec3::new(-1.0, 0.5, 0.0),
            acceleration_m_s2: Vec3::new(0.3, -0.8, 0.0),
        };
        let link = link();
        let after_stop_s = 1.0;
        let coarse = stop_clearance_m(&setpoint, &link, &[sphere], after_stop_s);
        let fine = [
            Box::new(LinkLossStop::new(&setpoint, &link)) as Box<dyn StopPath>,
            Box::new(BrakeStop::new(&setpoint, &link)),
        ]
        .iter()
        .map(|path| {
            let end_s = path.rest_s() + after_stop_s;
            (0..=30_000)
                .map(|k| {
                    let t = end_s * k as f64 / 30_000.0;
                    (path.at_m(t) - (sphere.centre_m + sphere.velocity_m_s * t)).norm()
                        - (sphere.radius_m + sphere.growth_m_s * t)
                })
                .fold(f64::INFINITY, f64::min)
        })
        .fold(f64::INFINITY, f64::min);
        assert!(coarse <= fine + 1e-9, "{coarse} > {fine}");
        assert!(coarse > fine - 0.05, "{coarse} far below {fine}");
    }
}

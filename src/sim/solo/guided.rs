//! GUIDED mode's targets (ArduCopter `ModeGuided`): takeoff, and the setpoints of
//! SET_POSITION_TARGET_* with their propagation and GUID_TIMEOUT.
//!
//! Owns [`GuidedSetpoint`] (what one setpoint asks, already in ENU), [`YawSetpoint`], and
//! [`Guided`], the sub-mode state. As in ArduCopter a setpoint is not held still between
//! messages: its position moves on with its velocity and its velocity with its acceleration
//! (`update_pos_vel_accel` on the input), so a 25 Hz stream is followed smoothly. When no new
//! setpoint has come for GUID_TIMEOUT (never under 0.1 s), velocity and acceleration targets
//! are zeroed: a position-velocity(-acceleration) target freezes where it had got to (the
//! vehicle brakes within its limits and comes back to it), a velocity or acceleration target
//! becomes "stop", and a yaw rate becomes "hold". A position-only target never times out.
//! A sub-mode change restarts the shaping from the vehicle's state (`pva_control_start`).

use super::control::{ControlInput, HorizontalInput, VerticalInput};
use crate::core::geometry::Vec3;

/// One SET_POSITION_TARGET_* message, decoded (ENU metres, heights above home).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GuidedSetpoint {
    Position {
        position_m: Vec3,
    },
    PosVelAcc {
        position_m: Vec3,
        velocity_m_s: Vec3,
        accel_m_s2: Vec3,
    },
    VelAcc {
        velocity_m_s: Vec3,
        accel_m_s2: Vec3,
    },
    Accel {
        accel_m_s2: Vec3,
    },
}

/// The yaw part of a setpoint (compass headings, clockwise positive).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum YawSetpoint {
    /// Both yaw fields ignored: hold the heading (ArduCopter would use WP_YAW_BEHAVIOR).
    Hold,
    /// Face `heading_rad`, turning on at `rate_rad_s` from there (0 when the rate is ignored).
    Heading {
        heading_rad: f64,
        rate_rad_s: f64,
    },
    Rate {
        rate_rad_s: f64,
    },
}

/// What the yaw controller is asked this step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum YawCommand {
    Hold,
    Heading { heading_rad: f64, rate_rad_s: f64 },
    Rate { rate_rad_s: f64 },
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Submode {
    Takeoff { start_m: Vec3, height_m: f64 },
    Setpoint(GuidedSetpoint),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum SubmodeKind {
    Takeoff,
    Position,
    PosVelAcc,
    VelAcc,
    Accel,
}

impl Submode {
    fn kind(&self) -> SubmodeKind {
        match self {
            Submode::Takeoff { .. } => SubmodeKind::Takeoff,
            Submode::Setpoint(GuidedSetpoint::Position { .. }) => SubmodeKind::Position,
            Submode::Setpoint(GuidedSetpoint::PosVelAcc { .. }) => SubmodeKind::PosVelAcc,
            Submode::Setpoint(GuidedSetpoint::VelAcc { .. }) => SubmodeKind::VelAcc,
            Submode::Setpoint(GuidedSetpoint::Accel { .. }) => SubmodeKind::Accel,
        }
    }
}

/// GUIDED's state.
#[derive(Clone, Debug, PartialEq)]
pub struct Guided {
    submode: Submode,
    received_s: f64,
    yaw: YawSetpoint,
    takeoff_complete: bool,
}

impl Guided {
    /// On entering GUIDED: velocity control at zero (ArduCopter's `init`), i.e. stop and hold.
    pub fn entered(now_s: f64) -> Self {
        Self {
            submode: Submode::Setpoint(GuidedSetpoint::VelAcc {
                velocity_m_s: Vec3::zeros(),
                accel_m_s2: Vec3::zeros(),
            }),
            received_s: now_s,
            yaw: YawSetpoint::Hold,
            takeoff_complete: false,
        }
    }

    /// A new setpoint; true when the sub-mode changed (the shaping restarts).
    pub fn set(&mut self, setpoint: GuidedSetpoint, yaw: YawSetpoint, now_s: f64) -> bool {
        let next = Submode::Setpoint(setpoint);
        let changed = next.kind() != self.submode.kind();
        self.submode = next;
        self.yaw = yaw;
        self.received_s = now_s;
        changed
    }

    /// Start climbing to `height_m` above home from `start_m`.
    pub fn takeoff(&mut self, start_m: Vec3, height_m: f64, now_s: f64) {
        self.submode = Submode::Takeoff { start_m, height_m };
        self.yaw = YawSetpoint::Hold;
        self.received_s = now_s;
        self.takeoff_complete = false;
    }

    pub fn is_taking_off(&self) -> bool {
        matches!(self.submode, Submode::Takeoff { .. }) && !self.takeoff_complete
    }

    /// The takeoff's target height, while in the takeoff sub-mode.
    pub fn takeoff_height_m(&self) -> Option<f64> {
        match self.submode {
            Submode::Takeoff { height_m, .. } => Some(height_m),
            _ => None,
        }
    }

    pub fn mark_takeoff_complete(&mut self) {
        self.takeoff_complete = true;
    }

    /// Seconds since the last setpoint.
    pub fn age_s(&self, now_s: f64) -> f64 {
        now_s - self.received_s
    }

    /// Whether the setpoint stream has timed out (meaningless for takeoff and position).
    pub fn timed_out(&self, now_s: f64, timeout_s: f64) -> bool {
        self.age_s(now_s) > timeout_s
    }

    /// What the position controller is asked now. `desired_velocity_m_s` is the controller's
    /// desired velocity (acceleration control integrates from it).
    pub fn input(&self, now_s: f64, timeout_s: f64, desired_velocity_m_s: &Vec3) -> ControlInput {
        let age_s = self.age_s(now_s).max(0.0);
        let live = age_s <= timeout_s;
        let stop = ControlInput {
            horizontal: HorizontalInput::Velocity {
                velocity_m_s: Vec3::zeros(),
                accel_m_s2: Vec3::zeros(),
            },
            vertical: VerticalInput::Climb { climb_m_s: 0.0 },
        };
        let track = |p: Vec3, v: Vec3, a: Vec3| ControlInput {
            horizontal: HorizontalInput::Track {
                position_m: p,
                velocity_m_s: v,
                accel_m_s2: a,
            },
            vertical: VerticalInput::Track {
                height_m: p.z,
                climb_m_s: v.z,
                accel_m_s2: a.z,
            },
        };
        match self.submode {
            Submode::Takeoff { start_m, height_m } => track(
                Vec3::new(start_m.x, start_m.y, height_m),
                Vec3::zeros(),
                Vec3::zeros(),
            ),
            Submode::Setpoint(GuidedSetpoint::Position { position_m }) => {
                track(position_m, Vec3::zeros(), Vec3::zeros())
            }
            Submode::Setpoint(GuidedSetpoint::PosVelAcc {
                position_m,
                velocity_m_s,
                accel_m_s2,
            }) => {
                let tau_s = age_s.min(timeout_s);
                let p = position_m + velocity_m_s * tau_s + accel_m_s2 * (0.5 * tau_s * tau_s);
                if live {
                    track(p, velocity_m_s + accel_m_s2 * tau_s, accel_m_s2)
                } else {
                    track(p, Vec3::zeros(), Vec3::zeros())
                }
            }
            Submode::Setpoint(GuidedSetpoint::VelAcc {
                velocity_m_s,
                accel_m_s2,
            }) if live => {
                let v = velocity_m_s + accel_m_s2 * age_s;
                ControlInput {
                    horizontal: HorizontalInput::Velocity {
                        velocity_m_s: v,
                        accel_m_s2,
                    },
                    vertical: VerticalInput::Climb { climb_m_s: v.z },
                }
            }
            Submode::Setpoint(GuidedSetpoint::Accel { accel_m_s2 }) if live => ControlInput {
                horizontal: HorizontalInput::Velocity {
                    velocity_m_s: *desired_velocity_m_s,
                    accel_m_s2,
                },
                vertical: VerticalInput::Climb {
                    climb_m_s: desired_velocity_m_s.z,
                },
            },
            Submode::Setpoint(_) => stop,
        }
    }

    /// What the yaw controller is asked now.
    pub fn yaw(&self, now_s: f64, timeout_s: f64) -> YawCommand {
        let age_s = self.age_s(now_s).max(0.0);
        let live = age_s <= timeout_s;
        match self.yaw {
            YawSetpoint::Hold => YawCommand::Hold,
            YawSetpoint::Heading {
                heading_rad,
                rate_rad_s,
            } => {
                let tau_s = age_s.min(timeout_s);
                YawCommand::Heading {
                    heading_rad: heading_rad + rate_rad_s * tau_s,
                    rate_rad_s: if live { rate_rad_s } else { 0.0 },
                }
            }
            YawSetpoint::Rate { rate_rad_s } if live => YawCommand::Rate { rate_rad_s },
            YawSetpoint::Rate { .. } => YawCommand::Hold,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_setpoint_moves_on_until_the_timeout_then_freezes() {
        let mut g = Guided::entered(0.0);
        let changed = g.set(
            GuidedSetpoint::PosVelAcc {
                position_m: Vec3::new(0.0, 0.0, 5.0),
                velocity_m_s: Vec3::new(2.0, 0.0, 0.0),
                accel_m_s2: Vec3::zeros(),
            },
            YawSetpoint::Rate { rate_rad_s: 0.5 },
            10.0,
        );
        assert!(changed);
        let at = |t: f64| match g.input(t, 1.0, &Vec3::zeros()).horizontal {
            HorizontalInput::Track {
                position_m,
                velocity_m_s,
                ..
            } => (position_m, velocity_m_s),
            other => panic!("{other:?}"),
        };
        assert_eq!(
            at(10.5),
            (Vec3::new(1.0, 0.0, 5.0), Vec3::new(2.0, 0.0, 0.0))
        );
        assert_eq!(at(12.0), (Vec3::new(2.0, 0.0, 5.0), Vec3::zeros()));
        assert_eq!(g.yaw(10.5, 1.0), YawCommand::Rate { rate_rad_s: 0.5 });
        assert_eq!(g.yaw(11.5, 1.0), YawCommand::Hold);
        // The same kind again: no restart.
        assert!(!g.set(
            GuidedSetpoint::PosVelAcc {
                position_m: Vec3::zeros(),
                velocity_m_s: Vec3::zeros(),
                accel_m_s2: Vec3::zeros(),
            },
            YawSetpoint::Hold,
            12.0,
        ));
    }

    #[test]
    fn velocity_stops_after_the_timeout_and_position_never_does() {
        let mut g = Guided::entered(0.0);
        g.set(
            GuidedSetpoint::VelAcc {
                velocity_m_s: Vec3::new(1.0, 0.0, 0.5),
                accel_m_s2: Vec3::zeros(),
            },
            YawSetpoint::Hold,
            0.0,
        );
        let input = g.input(2.0, 3.0, &Vec3::zeros());
        assert_eq!(input.vertical, VerticalInput::Climb { climb_m_s: 0.5 });
        let input = g.input(3.5, 3.0, &Vec3::zeros());
        assert_eq!(input.vertical, VerticalInput::Climb { climb_m_s: 0.0 });
        g.set(
            GuidedSetpoint::Position {
                position_m: Vec3::new(1.0, 2.0, 3.0),
            },
            YawSetpoint::Hold,
            0.0,
        );
        let input = g.input(100.0, 3.0, &Vec3::zeros());
        assert!(matches!(
            input.horizontal,
            HorizontalInput::Track { position_m, .. } if position_m == Vec3::new(1.0, 2.0, 3.0)
        ));
    }
}

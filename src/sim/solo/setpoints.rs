//! SET_POSITION_TARGET_GLOBAL_INT and SET_POSITION_TARGET_LOCAL_NED decoded as ArduCopter
//! decodes them (`GCS_MAVLINK_Copter::handle_message_set_position_target_*`).
//!
//! Owns the type_mask rules and the frames. A group (position, velocity, acceleration) counts
//! as ignored if any of its three bits is set. The combinations ArduCopter takes: position +
//! velocity (+ acceleration, from LOCAL_NED only: GLOBAL_INT drops it), velocity (+
//! acceleration), acceleration alone, position alone;
//! any other, or a velocity or acceleration that is NaN or over 1000, stops the vehicle (GUIDED
//! restarts, holding). FORCE_SET with an acceleration is refused (no force control). Yaw is
//! a compass heading in radians (relative to the current heading in the BODY frames), the yaw
//! rate clockwise in rad/s. Frames: GLOBAL(_INT) (altitude "MSL", here the home frame's
//! height), GLOBAL_RELATIVE_ALT(_INT) (above home); LOCAL_NED (from the EKF origin, which is the
//! configured home), LOCAL_OFFSET_NED (from the vehicle), BODY_NED and BODY_OFFSET_NED (from the
//! vehicle, rotated by its heading, velocities too). Terrain frames need terrain data the
//! simulator does not have: ignored, as are other frames.

// ArduCopter still takes the MAVLink-deprecated frame names (GLOBAL_INT, BODY_NED...).
#![allow(deprecated)]

use mavlink::dialects::ardupilotmega::{
    MavFrame, PositionTargetTypemask as Mask, SET_POSITION_TARGET_GLOBAL_INT_DATA,
    SET_POSITION_TARGET_LOCAL_NED_DATA,
};

use super::frames::{World, e7_to_deg, ned_to_enu};
use super::guided::{GuidedSetpoint, YawSetpoint};
use crate::core::geometry::Vec3;

/// ArduCopter's `sane_vel_or_acc_vector` bound.
const INSANE: f64 = 1000.0;

/// What a setpoint message asks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Decoded {
    Setpoint(GuidedSetpoint, YawSetpoint),
    /// An unusable combination or value: stop and hold.
    Stop,
    /// Not for this vehicle (frame, force, coordinates): nothing happens.
    Ignore,
}

/// The vehicle's pose the local frames are relative to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub position_m: Vec3,
    pub heading_rad: f64,
    /// Home's ENU position (GLOBAL_RELATIVE_ALT heights are above it).
    pub home_m: Vec3,
}

fn any(mask: Mask, bits: Mask) -> bool {
    mask.intersects(bits)
}

/// A NED vector (north, east, down) turned from the heading frame to the earth frame, in ENU.
fn body_ned_to_enu(v: &Vec3, heading_rad: f64) -> Vec3 {
    let (s, c) = heading_rad.sin_cos();
    let north = v.x * c - v.y * s;
    let east = v.x * s + v.y * c;
    ned_to_enu(&Vec3::new(north, east, v.z))
}

/// Whether a position + velocity setpoint keeps its acceleration: ArduCopter's LOCAL_NED
/// handler passes it on (`set_destination_posvelaccel`), its GLOBAL_INT handler drops it
/// (`set_destination_posvel`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum WithPosition {
    KeepsAcceleration,
    DropsAcceleration,
}

#[allow(clippy::too_many_arguments)]
fn decode(
    with_position: WithPosition,
    mask: Mask,
    position_m: Option<Vec3>,
    velocity_m_s: Vec3,
    accel_m_s2: Vec3,
    yaw_rad: f32,
    yaw_rate_rad_s: f32,
    yaw_relative: bool,
    heading_rad: f64,
) -> Decoded {
    let pos_ignore = any(
        mask,
        Mask::POSITION_TARGET_TYPEMASK_X_IGNORE
            | Mask::POSITION_TARGET_TYPEMASK_Y_IGNORE
            | Mask::POSITION_TARGET_TYPEMASK_Z_IGNORE,
    );
    let vel_ignore = any(
        mask,
        Mask::POSITION_TARGET_TYPEMASK_VX_IGNORE
            | Mask::POSITION_TARGET_TYPEMASK_VY_IGNORE
            | Mask::POSITION_TARGET_TYPEMASK_VZ_IGNORE,
    );
    let acc_ignore = any(
        mask,
        Mask::POSITION_TARGET_TYPEMASK_AX_IGNORE
            | Mask::POSITION_TARGET_TYPEMASK_AY_IGNORE
            | Mask::POSITION_TARGET_TYPEMASK_AZ_IGNORE,
    );
    let force = mask.contains(Mask::POSITION_TARGET_TYPEMASK_FORCE_SET);
    if force && !acc_ignore {
        return Decoded::Ignore;
    }
    let sane = |v: &Vec3| v.iter().all(|x| x.is_finite() && x.abs() <= INSANE);
    if (!vel_ignore && !sane(&velocity_m_s)) || (!acc_ignore && !sane(&accel_m_s2)) {
        return Decoded::Stop;
    }
    let position_m = match (pos_ignore, position_m) {
        (true, _) => None,
        (false, Some(p)) if p.iter().all(|x| x.is_finite()) => Some(p),
        (false, _) => return Decoded::Ignore,
    };
    let accel = if acc_ignore {
        Vec3::zeros()
    } else {
        accel_m_s2
    };
    let use_yaw = !mask.contains(Mask::POSITION_TARGET_TYPEMASK_YAW_IGNORE) && yaw_rad.is_finite();
    let use_rate = !mask.contains(Mask::POSITION_TARGET_TYPEMASK_YAW_RATE_IGNORE)
        && yaw_rate_rad_s.is_finite();
    let rate = if use_rate {
        f64::from(yaw_rate_rad_s)
    } else {
        0.0
    };
    let yaw = if use_yaw {
        let offset = if yaw_relative { heading_rad } else { 0.0 };
        YawSetpoint::Heading {
            heading_rad: f64::from(yaw_rad) + offset,
            rate_rad_s: rate,
        }
    } else if use_rate {
        YawSetpoint::Rate { rate_rad_s: rate }
    } else {
        YawSetpoint::Hold
    };
    let setpoint = match (position_m, vel_ignore, acc_ignore) {
        (Some(position_m), false, _) => GuidedSetpoint::PosVelAcc {
            position_m,
            velocity_m_s,
            accel_m_s2: match with_position {
                WithPosition::KeepsAcceleration => accel,
                WithPosition::DropsAcceleration => Vec3::zeros(),
            },
        },
        (None, false, _) => GuidedSetpoint::VelAcc {
            velocity_m_s,
            accel_m_s2: accel,
        },
        (None, true, false) => GuidedSetpoint::Accel { accel_m_s2: accel },
        (Some(position_m), true, true) => GuidedSetpoint::Position { position_m },
        _ => return Decoded::Stop,
    };
    Decoded::Setpoint(setpoint, yaw)
}

fn ned(x: f32, y: f32, z: f32) -> Vec3 {
    Vec3::new(f64::from(x), f64::from(y), f64::from(z))
}

pub fn decode_global(
    m: &SET_POSITION_TARGET_GLOBAL_INT_DATA,
    world: &World,
    pose: &Pose,
) -> Decoded {
    let relative = match m.coordinate_frame {
        MavFrame::MAV_FRAME_GLOBAL | MavFrame::MAV_FRAME_GLOBAL_INT => false,
        MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT | MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT => {
            true
        }
        _ => return Decoded::Ignore,
    };
    let lat_ok = (-900_000_000..=900_000_000).contains(&m.lat_int);
    let lon_ok = (-1_800_000_000..=1_800_000_000).contains(&m.lon_int);
    let position_m = (lat_ok && lon_ok).then(|| {
        let (lat, lon, alt) = (e7_to_deg(m.lat_int), e7_to_deg(m.lon_int), f64::from(m.alt));
        if relative {
            world.enu_from_relative(lat, lon, pose.home_m.z + alt)
        } else {
            world.enu_from_absolute(lat, lon, alt)
        }
    });
    decode(
        WithPosition::DropsAcceleration,
        m.type_mask,
        position_m,
        ned_to_enu(&ned(m.vx, m.vy, m.vz)),
        ned_to_enu(&ned(m.afx, m.afy, m.afz)),
        m.yaw,
        m.yaw_rate,
        false,
        pose.heading_rad,
    )
}

pub fn decode_local(m: &SET_POSITION_TARGET_LOCAL_NED_DATA, pose: &Pose) -> Decoded {
    let (offset, rotated) = match m.coordinate_frame {
        MavFrame::MAV_FRAME_LOCAL_NED => (false, false),
        MavFrame::MAV_FRAME_LOCAL_OFFSET_NED => (true, false),
        MavFrame::MAV_FRAME_BODY_NED | MavFrame::MAV_FRAME_BODY_OFFSET_NED => (true, true),
        _ => return Decoded::Ignore,
    };
    let heading = if rotated { pose.heading_rad } else { 0.0 };
    let to_enu = |v: Vec3| body_ned_to_enu(&v, heading);
    let mut position_m = to_enu(ned(m.x, m.y, m.z));
    if offset {
        position_m += pose.position_m;
    }
    decode(
        WithPosition::KeepsAcceleration,
        m.type_mask,
        Some(position_m),
        to_enu(ned(m.vx, m.vy, m.vz)),
        to_enu(ned(m.afx, m.afy, m.afz)),
        m.yaw,
        m.yaw_rate,
        rotated,
        pose.heading_rad,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn local(mask: u16, frame: MavFrame) -> SET_POSITION_TARGET_LOCAL_NED_DATA {
        SET_POSITION_TARGET_LOCAL_NED_DATA {
            time_boot_ms: 0,
            x: 1.0,
            y: 2.0,
            z: -3.0,
            vx: 0.5,
            vy: 0.0,
            vz: 0.0,
            afx: 0.0,
            afy: 0.1,
            afz: 0.0,
            yaw: 1.0,
            yaw_rate: 0.2,
            type_mask: Mask::from_bits_retain(mask),
            target_system: 1,
            target_component: 1,
            coordinate_frame: frame,
        }
    }

    fn pose() -> Pose {
        Pose {
            position_m: Vec3::new(10.0, 20.0, 5.0),
            heading_rad: std::f64::consts::FRAC_PI_2,
            home_m: Vec3::zeros(),
        }
    }

    #[test]
    fn masks_choose_the_submode_as_arducopter_does() {
        let frame = MavFrame::MAV_FRAME_LOCAL_NED;
        // 0x9C0: position + velocity + yaw (acceleration and yaw rate ignored).
        match decode_local(&local(0x9C0, frame), &pose()) {
            Decoded::Setpoint(
                GuidedSetpoint::PosVelAcc {
                    position_m,
                    velocity_m_s,
                    accel_m_s2,
                },
                YawSetpoint::Heading {
                    heading_rad,
                    rate_rad_s,
                },
            ) => {
                assert_eq!(position_m, Vec3::new(2.0, 1.0, 3.0));
                assert_eq!(velocity_m_s, Vec3::new(0.0, 0.5, 0.0));
                assert_eq!(accel_m_s2, Vec3::zeros());
                assert!((heading_rad - 1.0).abs() < 1e-6 && rate_rad_s == 0.0);
            }
            other => panic!("{other:?}"),
        }
        // 0x800 keeps acceleration.
        assert!(matches!(
            decode_local(&local(0x800, frame), &pose()),
            Decoded::Setpoint(GuidedSetpoint::PosVelAcc { accel_m_s2, .. }, _)
                if (accel_m_s2 - Vec3::new(0.1, 0.0, 0.0)).norm() < 1e-6
        ));
        // Position only, velocity only, acceleration only.
        assert!(matches!(
            decode_local(&local(0xDF8, frame), &pose()),
            Decoded::Setpoint(GuidedSetpoint::Position { .. }, YawSetpoint::Hold)
        ));
        assert!(matches!(
            decode_local(&local(0b0100_0100_0111, frame), &pose()),
            Decoded::Setpoint(GuidedSetpoint::VelAcc { .. }, YawSetpoint::Rate { .. })
        ));
        assert!(matches!(
            decode_local(&local(0b1100_0011_1111, frame), &pose()),
            Decoded::Setpoint(GuidedSetpoint::Accel { .. }, _)
        ));
        // Everything ignored: stop. Force with acceleration: refused. Other frames: ignored.
        assert_eq!(decode_local(&local(0x0FFF, frame), &pose()), Decoded::Stop);
        assert_eq!(
            decode_local(&local(0x0200, frame), &pose()),
            Decoded::Ignore
        );
        assert_eq!(
            decode_local(&local(0, MavFrame::MAV_FRAME_GLOBAL), &pose()),
            Decoded::Ignore
        );
        let mut insane = local(0, frame);
        insane.vx = f32::NAN;
        assert_eq!(decode_local(&insane, &pose()), Decoded::Stop);
    }

    #[test]
    fn body_frames_rotate_by_the_heading_and_offset_from_the_vehicle() {
        // Facing east: body forward (x = 1 m) is east, right (y = 2 m) is south.
        match decode_local(&local(0x800, MavFrame::MAV_FRAME_BODY_OFFSET_NED), &pose()) {
            Decoded::Setpoint(
                GuidedSetpoint::PosVelAcc {
                    position_m,
                    velocity_m_s,
                    ..
                },
                YawSetpoint::Heading { heading_rad, .. },
            ) => {
                assert!((position_m - Vec3::new(11.0, 18.0, 8.0)).norm() < 1e-9);
                assert!((velocity_m_s - Vec3::new(0.5, 0.0, 0.0)).norm() < 1e-9);
                assert!((heading_rad - (1.0 + std::f64::consts::FRAC_PI_2)).abs() < 1e-6);
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn global_int_drops_the_acceleration_of_a_position_and_velocity_setpoint_as_arducopter_does() {
        let world = World {
            home: crate::sim::solo::DEFAULT_HOME,
        };
        let global = SET_POSITION_TARGET_GLOBAL_INT_DATA {
            time_boot_ms: 0,
            lat_int: 374_275_000,
            lon_int: -1_221_697_000,
            alt: 3.0,
            vx: 0.5,
            vy: 0.0,
            vz: 0.0,
            afx: 0.3,
            afy: 0.1,
            afz: 0.0,
            yaw: 1.0,
            yaw_rate: 0.2,
            type_mask: Mask::empty(),
            target_system: 1,
            target_component: 1,
            coordinate_frame: MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
        };
        assert!(matches!(
            decode_global(&global, &world, &pose()),
            Decoded::Setpoint(GuidedSetpoint::PosVelAcc { accel_m_s2, velocity_m_s, .. }, _)
                if accel_m_s2 == Vec3::zeros() && velocity_m_s.norm() > 0.4
        ));
        // The same from LOCAL_NED keeps it.
        assert!(matches!(
            decode_local(&local(0, MavFrame::MAV_FRAME_LOCAL_NED), &pose()),
            Decoded::Setpoint(GuidedSetpoint::PosVelAcc { accel_m_s2, .. }, _)
                if (accel_m_s2 - Vec3::new(0.1, 0.0, 0.0)).norm() < 1e-6
        ));
    }
}

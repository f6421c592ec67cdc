//! The SBP messages a Piksi Multi sends, built from one simulated epoch or IMU sample with the
//! `sbp` crate's types, every field filled (the messages have no `Default`).
//!
//! Owns the field encodings: fix-mode flags (POS_LLH 1 SPP, 3 float, 4 fixed, 0 none; BASELINE_NED
//! 3/4, else 0 with zeros), millimetre and mm/s integers, one-sigma accuracies in mm, GNSS time
//! of week for MSG_IMU_RAW (time-status bits 30-31 = 0, milliseconds plus 1/256 ms), and the
//! heartbeat and IMU_AUX constants of the real recordings; and how a firmware shapes an epoch
//! ([`EpochStyle`]: the order of its messages, and whether one without a solution carries its
//! time of week or 0, as firmware 1.1.x does).

use sbp::Sbp;
use sbp::messages::imu::{MsgImuAux, MsgImuRaw};
use sbp::messages::navigation::{MsgBaselineNed, MsgGpsTime, MsgPosLlh, MsgVelNed};
use sbp::messages::system::MsgHeartbeat;

use super::imu::RawReading;
use super::noise::ModeNoise;
use crate::core::geometry::Vec3;
use crate::tracking::FixMode;

/// Milliseconds in a GPS week; times of week roll over here.
pub const WEEK_MS: u64 = 604_800_000;

/// External antenna present (bit 31), SBP protocol 4.1 (bits 16-23, 8-15), no errors: the
/// heartbeat of the IMU recording's receiver.
const HEARTBEAT_FLAGS: u32 = 0x8004_0100;
/// BMI160.
const IMU_TYPE_BMI160: u8 = 0;
/// 39 °C (23 °C + counts / 512), as the recording's IMU_AUX.
const IMU_TEMP_COUNTS: i16 = 8260;
/// MSG_VEL_NED velocity mode 1: measured Doppler derived.
const VEL_MEASURED_DOPPLER: u8 = 1;
/// MSG_GPS_TIME time source: 1 GNSS solution, 2 propagated (no fix now, but had one).
const TIME_FROM_SOLUTION: u8 = 1;
const TIME_PROPAGATED: u8 = 2;

/// The navigation messages of an epoch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum NavMessage {
    GpsTime,
    PosLlh,
    VelNed,
    BaselineNed,
}

/// How a receiver's firmware sends an epoch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct EpochStyle {
    /// The order of the four messages within the epoch.
    pub order: [NavMessage; 4],
    /// A message without a solution (MSG_BASELINE_NED and MSG_VEL_NED without RTK, MSG_POS_LLH
    /// without a fix) goes out with `tow = 0` and `flags = 0`, as firmware 1.1.x sends them.
    pub unsolved_at_tow_zero: bool,
}

impl EpochStyle {
    /// A Piksi Multi (and the recordings): GPS_TIME, POS_LLH, VEL_NED, BASELINE_NED, each with
    /// the epoch's time of week.
    pub const PIKSI_MULTI: EpochStyle = EpochStyle {
        order: [
            NavMessage::GpsTime,
            NavMessage::PosLlh,
            NavMessage::VelNed,
            NavMessage::BaselineNed,
        ],
        unsolved_at_tow_zero: false,
    };
    /// Firmware 1.1.x: the same order, and `tow = 0` on every message without a solution.
    pub const FIRMWARE_1_1: EpochStyle = EpochStyle {
        unsolved_at_tow_zero: true,
        ..EpochStyle::PIKSI_MULTI
    };
}

impl Default for EpochStyle {
    fn default() -> Self {
        EpochStyle::PIKSI_MULTI
    }
}

/// What the receiver computed for one navigation epoch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpochSolution {
    pub sender_id: u16,
    pub week: u16,
    pub tow_ms: u32,
    /// Fixed, Float, Spp, or Invalid for no fix.
    pub mode: FixMode,
    /// The measured antenna, WGS84 degrees and ellipsoidal height.
    pub lat_deg: f64,
    pub lon_deg: f64,
    pub height_m: f64,
    /// The measured antenna relative to the base station (the ENU origin).
    pub baseline_enu_m: Vec3,
    pub velocity_enu_m_s: Vec3,
    /// The current mode's error model (accuracies, satellites); `None` without a fix.
    pub noise: Option<ModeNoise>,
    pub velocity_sigma_m_s: (f64, f64),
}

/// POS_LLH flags bits 0-2 for `mode`.
pub fn pos_llh_flags(mode: FixMode) -> u8 {
    match mode {
        FixMode::Spp => 1,
        FixMode::Dgnss => 2,
        FixMode::Float => 3,
        FixMode::Fixed => 4,
        FixMode::DeadReckoning => 5,
        FixMode::Sbas => 6,
        FixMode::Invalid => 0,
    }
}

fn mm(metres: f64) -> i32 {
    (metres * 1000.0).round() as i32
}

fn accuracy_mm(sigma_m: f64) -> u16 {
    (sigma_m * 1000.0).round().clamp(0.0, f64::from(u16::MAX)) as u16
}

/// GPS_TIME, POS_LLH, VEL_NED, BASELINE_NED, shaped as `style` says, in its order.
pub fn epoch_messages(e: &EpochSolution, style: &EpochStyle) -> [Sbp; 4] {
    let sender_id = Some(e.sender_id);
    let fix = e.noise.filter(|_| e.mode != FixMode::Invalid);
    let rtk = matches!(e.mode, FixMode::Fixed | FixMode::Float);
    let (h_accuracy, v_accuracy, n_sats) = fix.map_or((0, 0, 0), |n| {
        (
            accuracy_mm(n.horizontal.sigma_m()),
            accuracy_mm(n.vertical.sigma_m()),
            n.n_sats,
        )
    });
    let time = MsgGpsTime {
        sender_id,
        wn: e.week,
        tow: e.tow_ms,
        ns_residual: 0,
        flags: if fix.is_some() {
            TIME_FROM_SOLUTION
        } else {
            TIME_PROPAGATED
        },
    };
    let (lat, lon, height) = match fix {
        Some(_) => (e.lat_deg, e.lon_deg, e.height_m),
        None => (0.0, 0.0, 0.0),
    };
    let mut llh = MsgPosLlh {
        sender_id,
        tow: e.tow_ms,
        lat,
        lon,
        height,
        h_accuracy,
        v_accuracy,
        n_sats,
        flags: pos_llh_flags(if fix.is_some() {
            e.mode
        } else {
            FixMode::Invalid
        }),
    };
    // Firmware 1.1.x sends a velocity only with RTK.
    let vel_fix = fix.filter(|_| rtk || !style.unsolved_at_tow_zero);
    let v = e.velocity_enu_m_s;
    let (vel_ned, vel_accuracy) = match vel_fix {
        Some(_) => (
            [mm(v.y), mm(v.x), mm(-v.z)],
            (
                accuracy_mm(e.velocity_sigma_m_s.0),
                accuracy_mm(e.velocity_sigma_m_s.1),
            ),
        ),
        None => ([0; 3], (0, 0)),
    };
    let mut vel = MsgVelNed {
        sender_id,
        tow: e.tow_ms,
        n: vel_ned[0],
        e: vel_ned[1],
        d: vel_ned[2],
        h_accuracy: vel_accuracy.0,
        v_accuracy: vel_accuracy.1,
        n_sats: if vel_fix.is_some() { n_sats } else { 0 },
        flags: if vel_fix.is_some() {
            VEL_MEASURED_DOPPLER
        } else {
            0
        },
    };
    let b = e.baseline_enu_m;
    let mut baseline = if rtk && fix.is_some() {
        MsgBaselineNed {
            sender_id,
            tow: e.tow_ms,
            n: mm(b.y),
            e: mm(b.x),
            d: mm(-b.z),
            h_accuracy,
            v_accuracy,
            n_sats,
            flags: pos_llh_flags(e.mode),
        }
    } else {
        MsgBaselineNed {
            sender_id,
            tow: e.tow_ms,
            n: 0,
            e: 0,
            d: 0,
            h_accuracy: 0,
            v_accuracy: 0,
            n_sats: 0,
            flags: 0,
        }
    };
    if style.unsolved_at_tow_zero {
        // No solution: no time either.
        if llh.flags == 0 {
            llh.tow = 0;
        }
        if vel.flags == 0 {
            vel.tow = 0;
        }
        if baseline.flags == 0 {
            baseline.tow = 0;
        }
    }
    style.order.map(|m| match m {
        NavMessage::GpsTime => time.clone().into(),
        NavMessage::PosLlh => llh.clone().into(),
        NavMessage::VelNed => vel.clone().into(),
        NavMessage::BaselineNed => baseline.clone().into(),
    })
}

/// MSG_IMU_RAW at GNSS time of week `tow_ms` (fraction kept in 1/256 ms).
pub fn imu_raw(sender_id: u16, tow_ms: f64, reading: &RawReading) -> Sbp {
    let whole_ms = tow_ms.floor();
    let mut fraction = ((tow_ms - whole_ms) * 256.0).round();
    let mut whole = whole_ms as u64;
    if fraction >= 256.0 {
        fraction = 0.0;
        whole += 1;
    }
    let (acc, gyr) = reading;
    MsgImuRaw {
        sender_id: Some(sender_id),
        // Time status 0 (bits 30-31): the reference epoch is the start of the GPS week.
        tow: (whole % WEEK_MS) as u32,
        tow_f: fraction as u8,
        acc_x: acc[0],
        acc_y: acc[1],
        acc_z: acc[2],
        gyr_x: gyr[0],
        gyr_y: gyr[1],
        gyr_z: gyr[2],
    }
    .into()
}

pub fn imu_aux(sender_id: u16, imu_conf: u8) -> Sbp {
    MsgImuAux {
        sender_id: Some(sender_id),
        imu_type: IMU_TYPE_BMI160,
        temp: IMU_TEMP_COUNTS,
        imu_conf,
    }
    .into()
}

pub fn heartbeat(sender_id: u16) -> Sbp {
    MsgHeartbeat {
        sender_id: Some(sender_id),
        flags: HEARTBEAT_FLAGS,
    }
    .into()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn imu_time_keeps_its_fraction_and_time_status_zero() {
        let Sbp::MsgImuRaw(raw) = imu_raw(7, 1_000.5, &([0; 3], [0; 3])) else {
            panic!("an IMU_RAW");
        };
        assert_eq!((raw.tow, raw.tow_f), (1_000, 128));
        assert_eq!(raw.tow >> 30, 0);
        let Sbp::MsgImuRaw(raw) = imu_raw(7, 41.9999, &([0; 3], [0; 3])) else {
            panic!("an IMU_RAW");
        };
        assert_eq!((raw.tow, raw.tow_f), (42, 0));
    }
}

//! The simulated Piksi Multi the simulated Solo carries: a [`SimPiksi`] on the external motion
//! script, fed the vehicle's true pose, sending its SBP stream to a loopback address.
//!
//! Owns the pose feed (100 Hz samples, with Euler-angle rates from consecutive samples) and
//! the socket. Its clock is the vehicle's: both start at boot.

use std::net::{SocketAddr, UdpSocket};

use super::config::{SoloConfig, SoloPiksiConfig};
use super::frames::wrap_pi;
use super::vehicle::SoloTruth;
use crate::sim::piksi::{Motion, MotionScript, PiksiConfig, PoseSample, SimError, SimPiksi};

/// How often the vehicle's pose is pushed, s.
const POSE_PERIOD_S: f64 = 0.01;
/// Separates the Piksi's generator from the vehicle's, for the same seed.
const PIKSI_SEED_SALT: u64 = 0x501c_0000_0000_0002;

pub struct OnboardPiksi {
    sim: SimPiksi,
    socket: UdpSocket,
    target: SocketAddr,
    last: Option<PoseSample>,
    pub(super) frames_sent: u64,
    pub(super) send_errors: u64,
}

impl OnboardPiksi {
    /// A receiver on the vehicle of `config`, sending to `piksi.target` (loopback only).
    pub fn new(config: &SoloConfig, piksi: &SoloPiksiConfig) -> Result<Self, SimError> {
        if !piksi.target.ip().is_loopback() {
            return Err(SimError::NotLoopback(piksi.target));
        }
        let local: SocketAddr = match piksi.target {
            SocketAddr::V4(_) => (std::net::Ipv4Addr::LOCALHOST, 0).into(),
            SocketAddr::V6(_) => (std::net::Ipv6Addr::LOCALHOST, 0).into(),
        };
        let socket = UdpSocket::bind(local)?;
        let motion = Motion::new(
            MotionScript::External,
            config.start_m,
            config.start_heading_rad,
        );
        let mut piksi_config = PiksiConfig::new(
            piksi.sender_id,
            piksi.noise.clone(),
            motion,
            config.home,
            config.seed ^ PIKSI_SEED_SALT,
        );
        piksi_config.lever_arm_m = piksi.lever_arm_m;
        Ok(Self {
            sim: SimPiksi::new(piksi_config),
            socket,
            target: piksi.target,
            last: None,
            frames_sent: 0,
            send_errors: 0,
        })
    }

    pub fn local_addr(&self) -> Option<SocketAddr> {
        self.socket.local_addr().ok()
    }

    /// Feed the vehicle's truth (at most every 10 ms), then send every SBP frame due.
    pub fn follow(&mut self, truth: &SoloTruth) {
        let due = self
            .last
            .is_none_or(|last| truth.t_s - last.t_s >= POSE_PERIOD_S - 1e-9);
        if due {
            let rate = |now: f64, before: Option<f64>, dt: f64| match before {
                Some(b) if dt > 0.0 => wrap_pi(now - b) / dt,
                _ => 0.0,
            };
            let dt = self.last.map_or(0.0, |l| truth.t_s - l.t_s);
            let sample = PoseSample {
                t_s: truth.t_s,
                position_m: truth.position_m,
                velocity_m_s: truth.velocity_m_s,
                accel_m_s2: truth.accel_m_s2,
                heading_rad: truth.heading_rad,
                pitch_rad: truth.pitch_rad,
                roll_rad: truth.roll_rad,
                heading_rate_rad_s: rate(truth.heading_rad, self.last.map(|l| l.heading_rad), dt),
                pitch_rate_rad_s: rate(truth.pitch_rad, self.last.map(|l| l.pitch_rad), dt),
                roll_rate_rad_s: rate(truth.roll_rad, self.last.map(|l| l.roll_rad), dt),
            };
            // The script is external, so this cannot be refused.
            let _ = self.sim.push_pose(sample);
            self.last = Some(sample);
        }
        for (_, message) in self.sim.advance_to(truth.t_s) {
            let Ok(bytes) = sbp::to_vec(&message) else {
                self.send_errors += 1;
                continue;
            };
            match self.socket.send_to(&bytes, self.target) {
                Ok(_) => self.frames_sent += 1,
                Err(_) => self.send_errors += 1,
            }
        }
    }
}

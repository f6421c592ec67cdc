//! The director's actions on a live session: asking for telemetry, GUID_TIMEOUT, waiting until
//! the vehicle can arm, arming, take-off, landing and return to launch. Each is explicit (the
//! console never arms, takes off or lands by itself) and each ends at an abort-and-hold: it
//! sends nothing more once a hold has come (see [`Session::brake`]).

use std::time::{Duration, Instant};

use mavlink::dialects::ardupilotmega::{MavCmd, MavMessage};

use crate::link::readiness::{Missing, Readiness};
use crate::link::session::{LinkError, RETRY_EVERY, Session};
use crate::link::vehicle::CopterMode;

/// A take-off has ended once the vehicle is this close to its height...
pub const TAKEOFF_SETTLED_M: f64 = 0.15;
/// ... and climbs or sinks slower than this.
pub const TAKEOFF_SETTLED_M_S: f64 = 0.1;

/// While home is missing, it is asked for this often.
const ASK_HOME_EVERY: Duration = Duration::from_secs(1);
/// HOME_POSITION's message id.
const HOME_POSITION_ID: f32 = 242.0;

/// How long a take-off waits for the vehicle to become armable, and then for the climb.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TakeOffTimeouts {
    /// ArduCopter needs about 40 s from boot (GPS fix, EKF); a real vehicle on a cold start can
    /// need minutes for its GPS.
    pub ready: Duration,
    pub climb: Duration,
}

impl Default for TakeOffTimeouts {
    fn default() -> Self {
        Self {
            ready: Duration::from_secs(120),
            climb: Duration::from_secs(60),
        }
    }
}

impl Session {
    /// Ask for the telemetry the console uses at the rates it needs: MAV_CMD_SET_MESSAGE_INTERVAL
    /// per message, or, where the vehicle refuses or ignores it (older firmware such as the
    /// Solo's), REQUEST_DATA_STREAM for all streams at 10 Hz.
    // REQUEST_DATA_STREAM is deprecated in MAVLink and still what older ArduCopter needs.
    #[allow(deprecated)]
    pub fn request_telemetry(&self) -> Result<(), LinkError> {
        const WANTED: [(u32, f64); 9] = [
            (33, 10.0), // GLOBAL_POSITION_INT
            (32, 10.0), // LOCAL_POSITION_NED
            (30, 10.0), // ATTITUDE
            (1, 2.0),   // SYS_STATUS
            (147, 1.0), // BATTERY_STATUS
            (24, 2.0),  // GPS_RAW_INT
            (242, 0.5), // HOME_POSITION
            (193, 2.0), // EKF_STATUS_REPORT
            (285, 5.0), // GIMBAL_DEVICE_ATTITUDE_STATUS
        ];
        let mut refused = false;
        for (id, rate_hz) in WANTED {
            let params = [id as f32, (1e6 / rate_hz) as f32, 0.0, 0.0, 0.0, 0.0, 0.0];
            let what = format!("message {id} at {rate_hz} Hz");
            match self.command(
                &what,
                MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL,
                params,
                Duration::from_secs(1),
            ) {
                Ok(()) => {}
                Err(LinkError::Io(e)) => return Err(LinkError::Io(e)),
                // No answer at all: firmware that ignores the command will ignore the rest.
                Err(LinkError::Timeout { .. }) => {
                    refused = true;
                    break;
                }
                Err(_) => refused = true,
            }
        }
        if refused {
            let target = self.vehicle();
            self.send(&MavMessage::REQUEST_DATA_STREAM(
                mavlink::dialects::ardupilotmega::REQUEST_DATA_STREAM_DATA {
                    req_message_rate: 10,
                    target_system: target.system_id,
                    target_component: target.component_id,
                    req_stream_id:
                        mavlink::dialects::ardupilotmega::MavDataStream::MAV_DATA_STREAM_ALL,
                    start_stop: 1,
                },
            ))?;
        }
        Ok(())
    }

    /// The vehicle's EKF origin (GPS_GLOBAL_ORIGIN), asked for with MAV_CMD_REQUEST_MESSAGE
    /// until it comes or `timeout` passes (it exists once the GPS has had a fix); `None` where
    /// the vehicle does not say (older firmware), and setpoints then go in WGS84.
    pub fn request_ekf_origin(&self, timeout: Duration) -> Option<crate::link::vehicle::Home> {
        const GPS_GLOBAL_ORIGIN: f32 = 49.0;
        let until = Instant::now() + timeout;
        loop {
            if let Some(origin) = self.state().ekf_origin {
                return Some(origin.value);
            }
            let left = until.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return None;
            }
            // Acknowledged before the message itself comes; a refusal (no origin yet, or no
            // such command) is asked again until the time is up.
            let _ = self.command(
                "asking for the EKF origin",
                MavCmd::MAV_CMD_REQUEST_MESSAGE,
                [GPS_GLOBAL_ORIGIN, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                left.min(Duration::from_millis(500)),
            );
            self.wait_for_news(
                until
                    .saturating_duration_since(Instant::now())
                    .min(RETRY_EVERY),
            );
        }
    }

    /// Read GUID_TIMEOUT (how long the vehicle carries the last setpoint on when setpoints
    /// stop) and set it to the profile's value, confirmed by PARAM_VALUE. Returns the value
    /// the vehicle had, in seconds; an equal value is not written again.
    pub fn configure_guided_timeout(&self, timeout_s: f64) -> Result<f64, LinkError> {
        let timeout = Duration::from_secs(5);
        let was_s = self.read_param("GUID_TIMEOUT", timeout)?;
        if (was_s - timeout_s as f32).abs() > 1e-6 {
            self.set_param("GUID_TIMEOUT", timeout_s as f32, timeout)?;
        }
        Ok(f64::from(was_s))
    }

    /// Arm, explicitly (the console never arms by itself).
    pub fn arm(&self) -> Result<(), LinkError> {
        self.arm_for(self.holds())
    }

    fn arm_for(&self, epoch: u64) -> Result<(), LinkError> {
        let params = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        match self.command_for(
            epoch,
            "arming",
            MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
            params,
            Duration::from_secs(5),
        ) {
            // A refusal of a repeated request (its first acknowledgement lost) is no failure if
            // the heartbeat shows the vehicle armed.
            Err(LinkError::Refused { .. }) if self.is_armed() => Ok(()),
            other => other,
        }
    }

    fn is_armed(&self) -> bool {
        self.state().heartbeat.is_some_and(|h| h.value.armed)
    }

    /// Wait until the vehicle can arm ([`Readiness`]: GPS fix, EKF position, pre-arm checks,
    /// home), calling `progress` with each new state of readiness (what is missing, what the
    /// vehicle says); on timeout the error names what is still missing. An abort-and-hold
    /// ends the wait.
    pub fn wait_ready_to_arm(
        &self,
        timeout: Duration,
        progress: &mut dyn FnMut(&Readiness),
    ) -> Result<(), LinkError> {
        self.wait_ready_for(self.holds(), timeout, progress)
    }

    fn wait_ready_for(
        &self,
        epoch: u64,
        timeout: Duration,
        progress: &mut dyn FnMut(&Readiness),
    ) -> Result<(), LinkError> {
        let what = "waiting until the vehicle can arm";
        let mut last: Option<Readiness> = None;
        let started = Instant::now();
        let mut asked_home_at: Option<Instant> = None;
        loop {
            self.still_wanted(Some(epoch), what)?;
            let now = Instant::now();
            let readiness = Readiness::assess(&self.state(), now);
            if last.as_ref() != Some(&readiness) {
                progress(&readiness);
            }
            // Home comes unasked only when it changes, or at a message rate that a lossy link
            // or a vehicle that ignores message intervals may never have taken: ask for it.
            if readiness.missing.contains(&Missing::Home)
                && asked_home_at.is_none_or(|at| now.duration_since(at) >= ASK_HOME_EVERY)
            {
                asked_home_at = Some(now);
                self.send_for(
                    Some(epoch),
                    what,
                    &self.command_message(
                        MavCmd::MAV_CMD_REQUEST_MESSAGE,
                        [HOME_POSITION_ID, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                        0,
                    ),
                )?;
            }
            if readiness.is_ready() {
                return Ok(());
            }
            if now.duration_since(started) >= timeout {
                return Err(LinkError::NotReady {
                    waited_s: timeout.as_secs_f64(),
                    missing: readiness.summary(),
                });
            }
            last = Some(readiness);
            self.wait_for_news(Duration::from_millis(100));
        }
    }

    /// Wait until the vehicle can arm (see [`Session::wait_ready_to_arm`], at most
    /// `timeouts.ready`), then GUIDED, arm, and take off to `height_m` above home; returns once
    /// the vehicle has come to rest at the height (within [`TAKEOFF_SETTLED_M`], climbing or
    /// sinking slower than [`TAKEOFF_SETTLED_M_S`]: a move planned from a vehicle still
    /// climbing would start off its plan) or `timeouts.climb` passes. An abort-and-hold at any
    /// step ends it there.
    pub fn take_off(
        &self,
        height_m: f64,
        timeouts: TakeOffTimeouts,
        progress: &mut dyn FnMut(&Readiness),
    ) -> Result<(), LinkError> {
        let epoch = self.holds();
        self.wait_ready_for(epoch, timeouts.ready, progress)?;
        self.mode_until_confirmed(
            Some(epoch),
            CopterMode::Guided,
            Duration::from_secs(5),
            RETRY_EVERY,
        )?;
        self.arm_for(epoch)?;
        let params = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, height_m as f32];
        let ground_m = self
            .state()
            .position
            .map_or(0.0, |p| p.value.relative_alt_m);
        match self.command_for(
            epoch,
            "take-off",
            MavCmd::MAV_CMD_NAV_TAKEOFF,
            params,
            Duration::from_secs(5),
        ) {
            // A repeated request (the first acknowledgement lost) is refused once the take-off
            // is under way: no failure if the vehicle is seen climbing soon after.
            Err(refused @ LinkError::Refused { .. }) => {
                let climbing = self.wait_until(
                    Some(epoch),
                    "seeing the climb",
                    Duration::from_secs(3),
                    || {
                        self.is_armed()
                            && self
                                .state()
                                .position
                                .is_some_and(|p| p.value.relative_alt_m > ground_m + 0.05)
                    },
                );
                if climbing.is_err() {
                    return Err(refused);
                }
            }
            other => other?,
        }
        self.wait_until(
            Some(epoch),
            "climbing to the take-off height",
            timeouts.climb,
            || {
                self.state().position.is_some_and(|p| {
                    (p.value.relative_alt_m - height_m).abs() < TAKEOFF_SETTLED_M
                        && p.value.velocity_ned_m_s[2].abs() < TAKEOFF_SETTLED_M_S
                })
            },
        )
    }

    /// Land where the vehicle is (LAND mode), confirmed by the heartbeat.
    pub fn land(&self) -> Result<Duration, LinkError> {
        self.set_mode(CopterMode::Land, Duration::from_secs(5))
    }

    /// Return to launch (RTL mode), confirmed by the heartbeat.
    pub fn return_to_launch(&self) -> Result<Duration, LinkError> {
        self.set_mode(CopterMode::Rtl, Duration::from_secs(5))
    }
}

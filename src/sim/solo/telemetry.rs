//! Telemetry scheduling: which message is due when, ArduCopter's stream groups and their
//! rates, and the requests that change them.
//!
//! Owns [`TelemetryKind`] (the messages the simulator can send unasked), [`Stream`] (the
//! MAV_DATA_STREAM groups ArduCopter puts them in: `GCS_MAVLink_Copter.cpp`'s
//! STREAM_EXTENDED_STATUS, STREAM_POSITION, STREAM_EXTRA1..3) and [`Telemetry`], the schedule.
//! HEARTBEAT goes at 1 Hz always. ArduCopter's SRx_ defaults are 0 and every ground station
//! asks for rates on connect; the simulator starts at the rates Mission Planner asks for, so a
//! bare MAVLink client sees telemetry at once: extended status 2 Hz, position 4 Hz, extra1
//! (ATTITUDE) 4 Hz, extra2 (VFR_HUD) 4 Hz, extra3 2 Hz. HOME_POSITION and AUTOPILOT_VERSION
//! are not streamed (as in ArduCopter): sent when home moves or on request, unless a
//! SET_MESSAGE_INTERVAL asks. REQUEST_DATA_STREAM sets a group's rate (0 or stop: off);
//! MAV_CMD_SET_MESSAGE_INTERVAL one message's interval (0 = default, -1 = off), as
//! `GCS_MAVLINK::set_message_interval` does. Pure: time is an argument.

// REQUEST_DATA_STREAM's MAV_DATA_STREAM groups are deprecated in MAVLink but are how ArduCopter schedules.
#![allow(deprecated)]

use mavlink::dialects::ardupilotmega::MavDataStream;

/// A message the vehicle sends unasked, or on request.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TelemetryKind {
    Heartbeat,
    SysStatus,
    GpsRawInt,
    GlobalPositionInt,
    LocalPositionNed,
    Attitude,
    VfrHud,
    BatteryStatus,
    EkfStatusReport,
    GimbalDeviceAttitudeStatus,
    MountStatus,
    HomePosition,
    AutopilotVersion,
    /// The EKF origin (GPS_GLOBAL_ORIGIN), on request once the GPS has had a fix.
    GpsGlobalOrigin,
}

impl TelemetryKind {
    pub const ALL: [TelemetryKind; 14] = [
        TelemetryKind::Heartbeat,
        TelemetryKind::SysStatus,
        TelemetryKind::GpsRawInt,
        TelemetryKind::GlobalPositionInt,
        TelemetryKind::LocalPositionNed,
        TelemetryKind::Attitude,
        TelemetryKind::VfrHud,
        TelemetryKind::BatteryStatus,
        TelemetryKind::EkfStatusReport,
        TelemetryKind::GimbalDeviceAttitudeStatus,
        TelemetryKind::MountStatus,
        TelemetryKind::HomePosition,
        TelemetryKind::AutopilotVersion,
        TelemetryKind::GpsGlobalOrigin,
    ];

    /// The MAVLink message id.
    pub fn message_id(self) -> u32 {
        match self {
            TelemetryKind::Heartbeat => 0,
            TelemetryKind::SysStatus => 1,
            TelemetryKind::GpsRawInt => 24,
            TelemetryKind::GpsGlobalOrigin => 49,
            TelemetryKind::Attitude => 30,
            TelemetryKind::LocalPositionNed => 32,
            TelemetryKind::GlobalPositionInt => 33,
            TelemetryKind::VfrHud => 74,
            TelemetryKind::BatteryStatus => 147,
            TelemetryKind::AutopilotVersion => 148,
            TelemetryKind::MountStatus => 158,
            TelemetryKind::EkfStatusReport => 193,
            TelemetryKind::HomePosition => 242,
            TelemetryKind::GimbalDeviceAttitudeStatus => 285,
        }
    }

    pub fn from_message_id(id: u32) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.message_id() == id)
    }

    /// The stream group it belongs to (none: heartbeat, and the on-request ones).
    pub fn stream(self) -> Option<Stream> {
        Some(match self {
            TelemetryKind::SysStatus | TelemetryKind::GpsRawInt => Stream::ExtendedStatus,
            TelemetryKind::GlobalPositionInt | TelemetryKind::LocalPositionNed => Stream::Position,
            TelemetryKind::Attitude => Stream::Extra1,
            TelemetryKind::VfrHud => Stream::Extra2,
            TelemetryKind::BatteryStatus
            | TelemetryKind::EkfStatusReport
            | TelemetryKind::GimbalDeviceAttitudeStatus
            | TelemetryKind::MountStatus => Stream::Extra3,
            TelemetryKind::Heartbeat
            | TelemetryKind::HomePosition
            | TelemetryKind::AutopilotVersion
            | TelemetryKind::GpsGlobalOrigin => return None,
        })
    }

    fn index(self) -> usize {
        Self::ALL.iter().position(|k| *k == self).unwrap_or(0)
    }

    /// The interval it starts with (and returns to on "0 = default"), s; `None`: not sent.
    pub fn default_interval_s(self) -> Option<f64> {
        match self {
            TelemetryKind::Heartbeat => Some(1.0),
            _ => self.stream().map(|s| 1.0 / s.default_rate_hz()),
        }
    }
}

/// ArduCopter's stream groups.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Stream {
    ExtendedStatus,
    Position,
    Extra1,
    Extra2,
    Extra3,
}

impl Stream {
    pub const ALL: [Stream; 5] = [
        Stream::ExtendedStatus,
        Stream::Position,
        Stream::Extra1,
        Stream::Extra2,
        Stream::Extra3,
    ];

    pub fn default_rate_hz(self) -> f64 {
        match self {
            Stream::ExtendedStatus | Stream::Extra3 => 2.0,
            Stream::Position | Stream::Extra1 | Stream::Extra2 => 4.0,
        }
    }

    /// The groups a REQUEST_DATA_STREAM names (ALL: every one; the raw-sensor, RC and
    /// controller groups hold nothing simulated).
    pub fn named(stream: MavDataStream) -> &'static [Stream] {
        match stream {
            MavDataStream::MAV_DATA_STREAM_ALL => &Self::ALL,
            MavDataStream::MAV_DATA_STREAM_EXTENDED_STATUS => &[Stream::ExtendedStatus],
            MavDataStream::MAV_DATA_STREAM_POSITION => &[Stream::Position],
            MavDataStream::MAV_DATA_STREAM_EXTRA1 => &[Stream::Extra1],
            MavDataStream::MAV_DATA_STREAM_EXTRA2 => &[Stream::Extra2],
            MavDataStream::MAV_DATA_STREAM_EXTRA3 => &[Stream::Extra3],
            _ => &[],
        }
    }
}

/// The schedule.
#[derive(Clone, Debug, PartialEq)]
pub struct Telemetry {
    interval_s: [Option<f64>; TelemetryKind::ALL.len()],
    next_s: [f64; TelemetryKind::ALL.len()],
}

impl Default for Telemetry {
    fn default() -> Self {
        Self::new()
    }
}

impl Telemetry {
    /// Every message at its default interval, the first due at once.
    pub fn new() -> Self {
        Self {
            interval_s: TelemetryKind::ALL.map(TelemetryKind::default_interval_s),
            next_s: [f64::NEG_INFINITY; TelemetryKind::ALL.len()],
        }
    }

    pub fn interval_s(&self, kind: TelemetryKind) -> Option<f64> {
        self.interval_s[kind.index()]
    }

    fn set(&mut self, kind: TelemetryKind, interval_s: Option<f64>) {
        let i = kind.index();
        self.interval_s[i] = interval_s;
        self.next_s[i] = f64::NEG_INFINITY;
    }

    /// REQUEST_DATA_STREAM: `rate_hz` for the named groups, or off.
    pub fn set_stream(&mut self, stream: MavDataStream, rate_hz: u16, start: bool) {
        let interval_s = (start && rate_hz > 0).then(|| 1.0 / f64::from(rate_hz));
        for group in Stream::named(stream) {
            for kind in TelemetryKind::ALL {
                if kind.stream() == Some(*group) {
                    self.set(kind, interval_s);
                }
            }
        }
    }

    /// MAV_CMD_SET_MESSAGE_INTERVAL: false for a message the simulator does not send.
    pub fn set_message_interval(&mut self, message_id: u32, interval_us: f32) -> bool {
        let Some(kind) = TelemetryKind::from_message_id(message_id) else {
            return false;
        };
        let interval_s = if interval_us == 0.0 {
            match kind.default_interval_s() {
                Some(s) => Some(s),
                None => return false,
            }
        } else if interval_us < 0.0 {
            None
        } else {
            Some((f64::from(interval_us) / 1e6).clamp(1e-3, 60.0))
        };
        self.set(kind, interval_s);
        true
    }

    /// The messages due at `now_s`, each then rescheduled one interval on (or from now if it
    /// fell more than an interval behind).
    pub fn due(&mut self, now_s: f64) -> Vec<TelemetryKind> {
        let mut out = Vec::new();
        for kind in TelemetryKind::ALL {
            let i = kind.index();
            let Some(interval_s) = self.interval_s[i] else {
                continue;
            };
            if self.next_s[i] <= now_s + 1e-9 {
                out.push(kind);
                let next = self.next_s[i] + interval_s;
                self.next_s[i] = if next > now_s {
                    next
                } else {
                    now_s + interval_s
                };
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn count(t: &mut Telemetry, kind: TelemetryKind, seconds: f64) -> usize {
        let dt = 0.0025;
        let mut n = 0;
        let start = (t.next_s[kind.index()]).max(0.0);
        let steps = (seconds / dt).round() as usize;
        for i in 0..steps {
            n += t
                .due(start + i as f64 * dt)
                .iter()
                .filter(|k| **k == kind)
                .count();
        }
        n
    }

    #[test]
    fn defaults_are_the_documented_rates() {
        let mut t = Telemetry::new();
        assert_eq!(count(&mut t, TelemetryKind::Heartbeat, 10.0), 10);
        let mut t = Telemetry::new();
        assert_eq!(count(&mut t, TelemetryKind::GlobalPositionInt, 10.0), 40);
        let mut t = Telemetry::new();
        assert_eq!(count(&mut t, TelemetryKind::HomePosition, 10.0), 0);
    }

    #[test]
    fn requests_change_rates_as_arducopter_does() {
        let mut t = Telemetry::new();
        t.set_stream(MavDataStream::MAV_DATA_STREAM_POSITION, 10, true);
        assert_eq!(t.interval_s(TelemetryKind::LocalPositionNed), Some(0.1));
        assert_eq!(count(&mut t, TelemetryKind::GlobalPositionInt, 2.0), 20);
        t.set_stream(MavDataStream::MAV_DATA_STREAM_ALL, 0, true);
        assert_eq!(t.interval_s(TelemetryKind::Attitude), None);
        assert_eq!(t.interval_s(TelemetryKind::Heartbeat), Some(1.0));
        assert!(t.set_message_interval(30, 20_000.0));
        assert_eq!(t.interval_s(TelemetryKind::Attitude), Some(0.02));
        assert!(t.set_message_interval(30, 0.0));
        assert_eq!(t.interval_s(TelemetryKind::Attitude), Some(0.25));
        assert!(t.set_message_interval(30, -1.0));
        assert_eq!(t.interval_s(TelemetryKind::Attitude), None);
        assert!(!t.set_message_interval(242, 0.0));
        assert!(t.set_message_interval(242, 5e6));
        assert!(!t.set_message_interval(9999, 1e6));
    }
}

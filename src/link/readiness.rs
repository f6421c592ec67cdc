//! Whether the vehicle can arm now, judged from its own reports, and what it still lacks.
//!
//! ArduCopter refuses to arm until its GPS has a 3D fix, its EKF has an absolute position
//! (about 40 s after boot on the real autopilot's SITL, ~10 s of that for the GPS) and its
//! pre-arm checks pass. It says so in SYS_STATUS (the `MAV_SYS_STATUS_PREARM_CHECK` health bit,
//! where the firmware reports it), EKF_STATUS_REPORT's flags and GPS_RAW_INT's fix type, and
//! explains refusals in STATUSTEXT ("PreArm: ...", "Arm: ..."). [`Readiness::assess`] reads all
//! of them; a report older than [`STALE_AFTER_S`] counts as missing. Pure: the time is an
//! argument.

use std::time::Instant;

use crate::link::vehicle::VehicleState;

/// `MAV_SYS_STATUS_PREARM_CHECK`: present where the firmware reports its pre-arm checks, healthy
/// when they pass.
pub const PREARM_CHECK_BIT: u32 = 0x1000_0000;
/// A report older than this no longer says anything about now.
pub const STALE_AFTER_S: f64 = 5.0;
/// STATUSTEXT reasons older than this are not repeated (ArduCopter repeats its own every 30 s
/// at most).
pub const REASONS_KEPT_S: f64 = 30.0;
/// GPS_FIX_TYPE_3D_FIX.
const GPS_3D_FIX: u8 = 3;

/// EKF_STATUS_REPORT flags an armable position estimate must have, each with what its absence
/// means.
const EKF_NEEDED: [(u16, &str); 5] = [
    (0x0001, "no attitude"),
    (0x0002, "no horizontal velocity"),
    (0x0004, "no vertical velocity"),
    (0x0010, "no absolute horizontal position"),
    (0x0020, "no absolute vertical position"),
];
/// EKF_STATUS_REPORT flags that rule arming out.
const EKF_BAD: [(u16, &str); 3] = [
    (0x0080, "constant-position mode (no GPS in use)"),
    (0x0400, "uninitialised"),
    (0x8000, "GPS glitching"),
];

/// One thing the vehicle lacks before it can arm.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Missing {
    Heartbeat,
    /// No 3D fix: the fix type and satellites last reported, if any.
    GpsFix {
        report: Option<(u8, u8)>,
    },
    /// The EKF has no armable estimate: what it lacks (empty: no report).
    Ekf {
        lacking: Vec<&'static str>,
    },
    /// The vehicle reports its pre-arm checks failing.
    PreArmChecks,
    /// No home position yet (it is set from the first good GPS fix).
    Home,
}

impl std::fmt::Display for Missing {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Missing::Heartbeat => write!(f, "no heartbeat from the vehicle"),
            Missing::GpsFix { report: None } => write!(f, "GPS: no report"),
            Missing::GpsFix {
                report: Some((fix, satellites)),
            } => write!(
                f,
                "GPS: no 3D fix (fix type {fix}, {satellites} satellites)"
            ),
            Missing::Ekf { lacking } if lacking.is_empty() => write!(f, "EKF: no status report"),
            Missing::Ekf { lacking } => write!(f, "EKF: {}", lacking.join(", ")),
            Missing::PreArmChecks => write!(f, "pre-arm checks failing"),
            Missing::Home => write!(f, "no home position"),
        }
    }
}

/// What stands between the vehicle and arming now.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Readiness {
    pub missing: Vec<Missing>,
    /// The vehicle's own recent reasons (warning STATUSTEXTs about arming), oldest first.
    pub reasons: Vec<String>,
}

impl Readiness {
    /// Judge `state` at `now`.
    pub fn assess(state: &VehicleState, now: Instant) -> Readiness {
        let fresh = |at: Instant| now.saturating_duration_since(at).as_secs_f64() <= STALE_AFTER_S;
        let mut missing = Vec::new();
        if !state.heartbeat.is_some_and(|h| fresh(h.at)) {
            missing.push(Missing::Heartbeat);
        }
        match state.gps.filter(|g| fresh(g.at)) {
            Some(g) if g.value.fix_type >= GPS_3D_FIX => {}
            report => missing.push(Missing::GpsFix {
                report: report.map(|g| (g.value.fix_type, g.value.satellites)),
            }),
        }
        match state.ekf_flags.filter(|e| fresh(e.at)) {
            Some(e) => {
                let lacking: Vec<&'static str> = EKF_NEEDED
                    .iter()
                    .filter(|(bit, _)| e.value & bit == 0)
                    .map(|(_, what)| *what)
                    .chain(
                        EKF_BAD
                            .iter()
                            .filter(|(bit, _)| e.value & bit != 0)
                            .map(|(_, what)| *what),
                    )
                    .collect();
                if !lacking.is_empty() {
                    missing.push(Missing::Ekf { lacking });
                }
            }
            None => missing.push(Missing::Ekf {
                lacking: Vec::new(),
            }),
        }
        if let Some(s) = state.sensors.filter(|s| fresh(s.at))
            && s.value.present & PREARM_CHECK_BIT != 0
            && s.value.health & PREARM_CHECK_BIT == 0
        {
            missing.push(Missing::PreArmChecks);
        }
        if state.home.is_none() {
            missing.push(Missing::Home);
        }
        let reasons = state
            .status_texts
            .iter()
            .filter(|t| {
                now.saturating_duration_since(t.at).as_secs_f64() <= REASONS_KEPT_S
                    && t.value.is_warning()
                    && is_arming_reason(&t.value.text)
            })
            .map(|t| t.value.text.clone())
            .fold(Vec::new(), |mut kept: Vec<String>, text| {
                kept.retain(|k| *k != text);
                kept.push(text);
                kept
            });
        Readiness { missing, reasons }
    }

    pub fn is_ready(&self) -> bool {
        self.missing.is_empty()
    }

    /// One line: what is missing and what the vehicle said, or "ready to arm".
    pub fn summary(&self) -> String {
        if self.is_ready() {
            return "ready to arm".into();
        }
        let missing: Vec<String> = self.missing.iter().map(ToString::to_string).collect();
        let mut line = missing.join("; ");
        if !self.reasons.is_empty() {
            line.push_str(&format!(" (the vehicle says: {})", self.reasons.join("; ")));
        }
        line
    }
}

/// A STATUSTEXT that explains why the vehicle will not arm.
fn is_arming_reason(text: &str) -> bool {
    text.starts_with("PreArm") || text.starts_with("Arm")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::link::vehicle::{Gps, Heartbeat, Home, Sensors, Stamped, StatusText};

    fn at<T>(value: T, at: Instant) -> Option<Stamped<T>> {
        Some(Stamped { value, at })
    }

    /// What the real ArduCopter (SITL) reports once it can arm.
    fn ready(now: Instant) -> VehicleState {
        VehicleState {
            heartbeat: at(
                Heartbeat {
                    mode: crate::link::vehicle::CopterMode::Stabilize,
                    armed: false,
                    system_status: 3,
                },
                now,
            ),
            gps: at(
                Gps {
                    fix_type: 6,
                    satellites: 10,
                },
                now,
            ),
            ekf_flags: at(0x033f, now),
            sensors: at(
                Sensors {
                    present: 0x5371_fc2f,
                    enabled: 0x5241_9c2f,
                    health: 0x5751_9c2f,
                },
                now,
            ),
            home: at(
                Home {
                    lat_deg: 37.43,
                    lon_deg: -122.17,
                    alt_msl_m: 10.0,
                },
                now,
            ),
            ..VehicleState::default()
        }
    }

    #[test]
    fn the_real_autopilots_reports_once_ready_are_ready() {
        let now = Instant::now();
        let r = Readiness::assess(&ready(now), now);
        assert!(r.is_ready(), "{}", r.summary());
        assert_eq!(r.summary(), "ready to arm");
    }

    #[test]
    fn the_real_autopilots_reports_while_booting_name_what_is_missing() {
        let now = Instant::now();
        // ArduCopter SITL 10 s after boot: GPS 3D fix, EKF in constant-position mode (0xa7),
        // pre-arm checks failing, no home yet.
        let mut state = ready(now);
        state.ekf_flags = at(0x00a7, now);
        state.sensors = at(
            Sensors {
                present: 0x5371_fc2f,
                enabled: 0x5241_9c2f,
                health: 0x4751_9c2f,
            },
            now,
        );
        state.home = None;
        state.status_texts.push(Stamped {
            value: StatusText {
                severity: 2,
                text: "PreArm: Need Position Estimate".into(),
            },
            at: now,
        });
        let r = Readiness::assess(&state, now);
        assert_eq!(
            r.missing,
            vec![
                Missing::Ekf {
                    lacking: vec![
                        "no absolute horizontal position",
                        "constant-position mode (no GPS in use)"
                    ]
                },
                Missing::PreArmChecks,
                Missing::Home
            ]
        );
        assert_eq!(
            r.summary(),
            "EKF: no absolute horizontal position, constant-position mode (no GPS in use); \
             pre-arm checks failing; no home position (the vehicle says: PreArm: Need Position \
             Estimate)"
        );
    }

    #[test]
    fn no_fix_and_stale_reports_count_as_missing() {
        let now = Instant::now();
        let mut state = ready(now);
        state.gps = at(
            Gps {
                fix_type: 1,
                satellites: 3,
            },
            now,
        );
        let r = Readiness::assess(&state, now);
        assert_eq!(
            r.missing,
            vec![Missing::GpsFix {
                report: Some((1, 3))
            }]
        );
        // Ten seconds later nothing has come: every report is stale.
        let later = now + std::time::Duration::from_secs(10);
        let r = Readiness::assess(&ready(now), later);
        assert!(r.missing.contains(&Missing::Heartbeat));
        assert!(r.missing.contains(&Missing::GpsFix { report: None }));
        assert!(r.missing.contains(&Missing::Ekf { lacking: vec![] }));
    }

    #[test]
    fn firmware_without_the_prearm_bit_is_judged_on_gps_and_ekf() {
        let now = Instant::now();
        let mut state = ready(now);
        state.sensors = at(
            Sensors {
                present: 0x0000_fc2f,
                enabled: 0x0000_9c2f,
                health: 0x0000_9c2f,
            },
            now,
        );
        assert!(Readiness::assess(&state, now).is_ready());
    }

    #[test]
    fn reasons_are_the_recent_arming_warnings_once_each() {
        let now = Instant::now();
        let mut state = ready(now);
        let text = |severity, text: &str, at| Stamped {
            value: StatusText {
                severity,
                text: text.into(),
            },
            at,
        };
        state.status_texts = vec![
            text(
                2,
                "PreArm: Need 3D Fix",
                now - std::time::Duration::from_secs(40),
            ),
            text(2, "PreArm: Gyros inconsistent", now),
            text(6, "EKF3 IMU0 is using GPS", now),
            text(2, "PreArm: Gyros inconsistent", now),
            text(4, "Arm: Mode not armable", now),
        ];
        let r = Readiness::assess(&state, now);
        assert_eq!(
            r.reasons,
            vec!["PreArm: Gyros inconsistent", "Arm: Mode not armable"]
        );
    }
}

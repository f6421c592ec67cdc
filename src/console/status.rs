//! The status lines: the vehicle (link heartbeat age, mode, armed, battery, GPS, the tlog) and
//! each tracker (fix mode, rate, age, position sigma, stale warning).

use std::time::Instant;

use egui::{Color32, RichText, Ui};

use crate::director::Director;

const WARN: Color32 = Color32::from_rgb(240, 90, 70);

/// One line for the vehicle.
pub fn vehicle(ui: &mut Ui, director: &Director) {
    let state = director.session().state();
    let now = Instant::now();
    let lost_after_s = crate::link::session::LINK_LOST_AFTER.as_secs_f64();
    match (state.heartbeat_age_s(now), state.silent_s(now)) {
        (_, None) => {
            ui.label(RichText::new("no vehicle yet").color(WARN));
        }
        (_, Some(silent)) if silent > lost_after_s => {
            ui.label(
                RichText::new(format!("LINK LOST ({silent:.0} s)"))
                    .color(WARN)
                    .strong(),
            );
        }
        (Some(age), _) => {
            ui.label(format!("heartbeat {age:.1} s"));
        }
        (None, _) => {
            ui.label(RichText::new("no heartbeat yet").color(WARN));
        }
    }
    if let Some(mode) = state.mode() {
        ui.label(format!("{mode:?}"));
    }
    if let Some(hb) = &state.heartbeat {
        ui.label(if hb.value.armed { "armed" } else { "disarmed" });
    }
    if let Some(b) = &state.battery {
        let pct = b
            .value
            .remaining_pct
            .map_or(String::new(), |p| format!(" {p}%"));
        ui.label(format!("battery {:.1} V{pct}", b.value.voltage_v));
    }
    if let Some(g) = &state.gps {
        ui.label(format!(
            "GPS fix {} ({} sats)",
            g.value.fix_type, g.value.satellites
        ));
    }
    if let Some(p) = director.session().tlog_path() {
        ui.label(format!("tlog {}", p.display()));
    }
}

/// One line per tracker.
pub fn trackers(ui: &mut Ui, director: &Director) {
    let now = Instant::now();
    for t in director.trackers() {
        let stale = t.is_stale(now);
        let text = match (&t.state, t.age_s(now)) {
            (Some(s), Some(age)) => format!(
                "{}: {:?}, {:.0} Hz, {:.2} s old, sigma {:.3} m",
                t.name,
                s.fix,
                t.rates_hz.values().copied().fold(0.0, f64::max),
                age,
                s.sigma_m
            ),
            _ => format!("{}: no state yet", t.name),
        };
        if stale {
            ui.label(RichText::new(format!("{text}  STALE")).color(WARN));
        } else {
            ui.label(text);
        }
    }
}

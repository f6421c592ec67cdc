//! ArduCopter's flight modes as the simulator knows them: their custom-mode numbers, names and
//! what each requires and allows.
//!
//! Owns [`FlightMode`] (the modes simulated) and the names of ArduCopter's other modes, so that
//! a request for one of those can be refused by name. What each mode *does* is `autopilot`'s.

/// A simulated ArduCopter flight mode; the discriminant is its MAVLink custom mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FlightMode {
    /// The start mode. Without a transmitter its throttle is zero: it cannot arm, and a vehicle
    /// switched to it in flight falls.
    Stabilize = 0,
    Guided = 4,
    /// Holds position; without a transmitter its throttle stick reads zero, so it sinks.
    Loiter = 5,
    Rtl = 6,
    Land = 9,
    Brake = 17,
}

impl FlightMode {
    pub const ALL: [FlightMode; 6] = [
        FlightMode::Stabilize,
        FlightMode::Guided,
        FlightMode::Loiter,
        FlightMode::Rtl,
        FlightMode::Land,
        FlightMode::Brake,
    ];

    pub fn from_custom_mode(custom_mode: u32) -> Option<Self> {
        Self::ALL
            .into_iter()
            .find(|m| m.custom_mode() == custom_mode)
    }

    pub fn custom_mode(self) -> u32 {
        self as u32
    }

    /// ArduCopter's name for the mode.
    pub fn name(self) -> &'static str {
        match self {
            FlightMode::Stabilize => "STABILIZE",
            FlightMode::Guided => "GUIDED",
            FlightMode::Loiter => "LOITER",
            FlightMode::Rtl => "RTL",
            FlightMode::Land => "LAND",
            FlightMode::Brake => "BRAKE",
        }
    }

    /// Needs a position estimate to be entered (ArduCopter's `requires_GPS`).
    pub fn requires_position(self) -> bool {
        matches!(
            self,
            FlightMode::Guided | FlightMode::Loiter | FlightMode::Rtl | FlightMode::Brake
        )
    }

    /// May be armed in. ArduCopter also arms in STABILIZE, but only with a transmitter's
    /// throttle to fly it; the simulated Solo has none.
    pub fn allows_arming(self) -> bool {
        matches!(self, FlightMode::Guided | FlightMode::Loiter)
    }

    /// Sets MAV_MODE_FLAG_GUIDED_ENABLED in the heartbeat (ArduCopter's `base_mode`).
    pub fn is_guided_flag(self) -> bool {
        matches!(
            self,
            FlightMode::Guided | FlightMode::Loiter | FlightMode::Rtl | FlightMode::Brake
        )
    }
}

/// ArduCopter's name for any custom mode number, simulated or not.
pub fn arducopter_mode_name(custom_mode: u32) -> Option<&'static str> {
    if let Some(mode) = FlightMode::from_custom_mode(custom_mode) {
        return Some(mode.name());
    }
    Some(match custom_mode {
        1 => "ACRO",
        2 => "ALT_HOLD",
        3 => "AUTO",
        7 => "CIRCLE",
        11 => "DRIFT",
        13 => "SPORT",
        14 => "FLIP",
        15 => "AUTOTUNE",
        16 => "POSHOLD",
        18 => "THROW",
        19 => "AVOID_ADSB",
        20 => "GUIDED_NOGPS",
        21 => "SMART_RTL",
        22 => "FLOWHOLD",
        23 => "FOLLOW",
        24 => "ZIGZAG",
        25 => "SYSTEMID",
        26 => "AUTOROTATE",
        27 => "AUTO_RTL",
        28 => "TURTLE",
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_and_names_round_trip() {
        for mode in FlightMode::ALL {
            assert_eq!(FlightMode::from_custom_mode(mode.custom_mode()), Some(mode));
            assert_eq!(arducopter_mode_name(mode.custom_mode()), Some(mode.name()));
        }
        assert_eq!(FlightMode::Brake.custom_mode(), 17);
        assert_eq!(FlightMode::from_custom_mode(16), None);
        assert_eq!(arducopter_mode_name(16), Some("POSHOLD"));
        assert_eq!(arducopter_mode_name(99), None);
    }
}

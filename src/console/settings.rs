//! What the console keeps between runs (eframe persistence): the endpoints last connected to,
//! the pace factor, the take-off height and the viewport's mode, layers and overlay toggles.
//! Panel sizes are egui's own memory, which eframe keeps too.

use serde::{Deserialize, Serialize};

use crate::console::view3d::ViewSettings;

/// The key under which eframe stores the settings.
pub const STORAGE_KEY: &str = "cinepilot-console";

/// Where the field is: a field configuration (trackers and base station) and a vehicle
/// connection string; empty means the built-in simulator's part.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Endpoints {
    pub field_config: String,
    pub vehicle: String,
}

impl Endpoints {
    /// The built-in simulator: simulated trackers and the simulated Solo.
    pub fn is_simulated(&self) -> bool {
        self.field_config.trim().is_empty() && self.vehicle.trim().is_empty()
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ConsoleSettings {
    pub endpoints: Endpoints,
    /// The director's multiplier on the shortest flyable duration (at least 1).
    pub pace_factor: f64,
    pub takeoff_height_m: f64,
    pub view: ViewSettings,
    /// The map beside the viewport.
    pub show_map: bool,
}

impl Default for ConsoleSettings {
    fn default() -> Self {
        ConsoleSettings {
            endpoints: Endpoints::default(),
            pace_factor: 1.0,
            takeoff_height_m: 3.0,
            view: ViewSettings::default(),
            show_map: true,
        }
    }
}

impl ConsoleSettings {
    /// The settings stored by an earlier run, or the defaults.
    pub fn load(storage: Option<&dyn eframe::Storage>) -> ConsoleSettings {
        storage
            .and_then(|s| eframe::get_value(s, STORAGE_KEY))
            .map(ConsoleSettings::sanitised)
            .unwrap_or_default()
    }

    pub fn save(&self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, STORAGE_KEY, self);
    }

    /// Stored values brought back into range (a hand-edited or older file).
    fn sanitised(mut self) -> ConsoleSettings {
        if !(self.pace_factor.is_finite() && (1.0..=4.0).contains(&self.pace_factor)) {
            self.pace_factor = 1.0;
        }
        if !(self.takeoff_height_m.is_finite() && (1.0..=20.0).contains(&self.takeoff_height_m)) {
            self.takeoff_height_m = 3.0;
        }
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// eframe's storage, in memory.
    #[derive(Default)]
    struct Memory(std::collections::HashMap<String, String>);

    impl eframe::Storage for Memory {
        fn get_string(&self, key: &str) -> Option<String> {
            self.0.get(key).cloned()
        }
        fn set_string(&mut self, key: &str, value: String) {
            self.0.insert(key.to_string(), value);
        }
        fn remove_string(&mut self, key: &str) {
            self.0.remove(key);
        }
        fn flush(&mut self) {}
    }

    #[test]
    fn settings_saved_to_eframe_storage_come_back_on_the_next_start() {
        let mut storage = Memory::default();
        assert_eq!(
            ConsoleSettings::load(Some(&storage)),
            ConsoleSettings::default()
        );
        let mut settings = ConsoleSettings {
            pace_factor: 2.25,
            takeoff_height_m: 5.0,
            show_map: false,
            ..Default::default()
        };
        settings.endpoints.field_config = "field.toml".into();
        settings.view.mode = crate::console::view3d::ViewMode::Orbit;
        settings.view.layers.grid = false;
        settings.save(&mut storage);
        assert_eq!(ConsoleSettings::load(Some(&storage)), settings);
    }

    #[test]
    fn settings_round_trip_and_out_of_range_values_are_reset() {
        let mut settings = ConsoleSettings {
            pace_factor: 1.5,
            ..Default::default()
        };
        settings.endpoints.vehicle = "tcpout:127.0.0.1:5760".into();
        settings.view.overlay.thirds = false;
        let text = serde_json::to_string(&settings).unwrap();
        let back: ConsoleSettings = serde_json::from_str(&text).unwrap();
        assert_eq!(back, settings);
        let bad = ConsoleSettings {
            pace_factor: 0.2,
            takeoff_height_m: f64::NAN,
            ..settings.clone()
        };
        let fixed = bad.sanitised();
        assert_eq!(fixed.pace_factor, 1.0);
        assert_eq!(fixed.takeoff_height_m, 3.0);
        assert!(!fixed.view.overlay.thirds);
        // A file from an older version, with fields missing, takes the defaults for them.
        let old: ConsoleSettings = serde_json::from_str(r#"{"pace_factor": 2.0}"#).unwrap();
        assert_eq!(old.pace_factor, 2.0);
        assert!(old.endpoints.is_simulated());
    }
}

//! The Solo's battery: a 4S lithium pack drained by the current the motors draw.
//!
//! Owns [`BatteryModel`] (the pack's constants) and [`Battery`] (charge used, current, voltage).
//! Current: the avionics' draw always, the motors' at idle when armed on the ground, and in
//! flight the hover current scaled by thrust to the 1.5 power (momentum theory: power grows
//! as thrust^1.5 at constant voltage). Voltage: the open-circuit voltage of the state of charge
//! (a lithium cell's curve: 4.2 V full, a gentle slope, a knee below 15 %) less the sag over the
//! internal resistance. The Solo's 5200 mAh pack, about 18 A in hover, gives some 17 minutes to
//! empty and reaches BATT_LOW_VOLT (14.0 V under load) near 18 % left. Pure.

/// The pack's constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BatteryModel {
    pub cells: u32,
    pub internal_resistance_ohm: f64,
    /// The motors' current in a steady hover, A.
    pub hover_current_a: f64,
    /// Armed, on the ground, propellers idling, A.
    pub idle_current_a: f64,
    /// Flight controller, companion computer, gimbal, camera, A.
    pub avionics_current_a: f64,
}

impl Default for BatteryModel {
    fn default() -> Self {
        Self {
            cells: 4,
            internal_resistance_ohm: 0.03,
            hover_current_a: 18.0,
            idle_current_a: 2.5,
            avionics_current_a: 0.6,
        }
    }
}

/// What the motors are doing, for the current they draw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Load {
    Disarmed,
    Idle,
    /// Flying at this thrust, in weights (1 = hover).
    Flying {
        thrust_to_weight: f64,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub struct Battery {
    model: BatteryModel,
    capacity_mah: f64,
    consumed_mah: f64,
    consumed_wh: f64,
    current_a: f64,
    voltage_v: f64,
}

/// One cell's open-circuit voltage at a state of charge in [0, 1].
fn cell_ocv_v(charge: f64) -> f64 {
    let c = charge.clamp(0.0, 1.0);
    3.5 + 0.7 * c - 0.25 * (1.0 - c).powi(10)
}

impl Battery {
    /// Full.
    pub fn new(model: BatteryModel, capacity_mah: f64) -> Self {
        let mut battery = Self {
            model,
            capacity_mah: capacity_mah.max(1.0),
            consumed_mah: 0.0,
            consumed_wh: 0.0,
            current_a: 0.0,
            voltage_v: 0.0,
        };
        battery.voltage_v = battery.open_circuit_v();
        battery
    }

    fn open_circuit_v(&self) -> f64 {
        f64::from(self.model.cells) * cell_ocv_v(self.remaining_fraction())
    }

    /// Change the capacity (BATT_CAPACITY set), keeping the charge used.
    pub fn set_capacity_mah(&mut self, capacity_mah: f64) {
        if capacity_mah.is_finite() && capacity_mah >= 1.0 {
            self.capacity_mah = capacity_mah;
        }
    }

    pub fn step(&mut self, load: Load, dt_s: f64) {
        let m = &self.model;
        let motors_a = match load {
            Load::Disarmed => 0.0,
            Load::Idle => m.idle_current_a,
            Load::Flying { thrust_to_weight } => {
                m.hover_current_a * thrust_to_weight.max(0.0).powf(1.5)
            }
        };
        self.current_a = m.avionics_current_a + motors_a;
        self.voltage_v =
            (self.open_circuit_v() - self.current_a * m.internal_resistance_ohm).max(0.0);
        self.consumed_mah += self.current_a * dt_s / 3.6;
        self.consumed_wh += self.current_a * self.voltage_v * dt_s / 3600.0;
    }

    /// Left, in [0, 1].
    pub fn remaining_fraction(&self) -> f64 {
        (1.0 - self.consumed_mah / self.capacity_mah).clamp(0.0, 1.0)
    }

    pub fn voltage_v(&self) -> f64 {
        self.voltage_v
    }

    pub fn current_a(&self) -> f64 {
        self.current_a
    }

    pub fn consumed_mah(&self) -> f64 {
        self.consumed_mah
    }

    pub fn consumed_wh(&self) -> f64 {
        self.consumed_wh
    }

    pub fn cells(&self) -> u32 {
        self.model.cells
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hover_drains_the_pack_in_about_seventeen_minutes() {
        let mut b = Battery::new(BatteryModel::default(), 5200.0);
        assert!((b.voltage_v() - 16.8).abs() < 1e-9);
        let mut low_at = None;
        let mut t = 0.0;
        while b.remaining_fraction() > 0.0 {
            b.step(
                Load::Flying {
                    thrust_to_weight: 1.0,
                },
                1.0,
            );
            t += 1.0;
            if low_at.is_none() && b.voltage_v() < 14.0 {
                low_at = Some(b.remaining_fraction());
            }
        }
        assert!((15.0 * 60.0..18.0 * 60.0).contains(&t), "{t} s");
        let low = low_at.unwrap();
        assert!((0.1..0.25).contains(&low), "low at {low}");
        assert!(b.consumed_wh() > 60.0);
    }

    #[test]
    fn disarmed_draws_only_the_avionics() {
        let mut b = Battery::new(BatteryModel::default(), 5200.0);
        b.step(Load::Disarmed, 1.0);
        assert!((b.current_a() - 0.6).abs() < 1e-12);
        b.step(
            Load::Flying {
                thrust_to_weight: 2.0,
            },
            1.0,
        );
        assert!(b.current_a() > 50.0);
    }
}

//! The Solo gimbal's tilt: an earth-frame pitch (the 3DR gimbal stabilises roll and pitch; it
//! does not pan, the vehicle yaws instead) that slews toward its command at a limited rate and
//! stays within its range.
//!
//! Owns [`Gimbal`]: the angle, the command (an angle, or a rate from GIMBAL_MANAGER_SET_PITCHYAW)
//! and the limits (MNT_ANGMIN_TIL..MNT_ANGMAX_TIL and the profile's slew rate). Pure.

/// What the gimbal was last told.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GimbalCommand {
    PitchRad(f64),
    PitchRateRadS(f64),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Gimbal {
    pitch_rad: f64,
    pitch_rate_rad_s: f64,
    command: GimbalCommand,
    min_rad: f64,
    max_rad: f64,
    max_rate_rad_s: f64,
}

impl Gimbal {
    /// Level (or the nearest angle in range), still.
    pub fn new(min_rad: f64, max_rad: f64, max_rate_rad_s: f64) -> Self {
        let pitch_rad = 0.0f64.clamp(min_rad, max_rad);
        Self {
            pitch_rad,
            pitch_rate_rad_s: 0.0,
            command: GimbalCommand::PitchRad(pitch_rad),
            min_rad,
            max_rad,
            max_rate_rad_s,
        }
    }

    /// Earth-frame pitch, radians, negative looks down.
    pub fn pitch_rad(&self) -> f64 {
        self.pitch_rad
    }

    pub fn pitch_rate_rad_s(&self) -> f64 {
        self.pitch_rate_rad_s
    }

    pub fn command(&self) -> GimbalCommand {
        self.command
    }

    /// Change the tilt range (MNT_ANGMIN_TIL / MNT_ANGMAX_TIL set).
    pub fn set_range(&mut self, min_rad: f64, max_rad: f64) {
        if min_rad < max_rad {
            self.min_rad = min_rad;
            self.max_rad = max_rad;
        }
    }

    /// Point at `pitch_rad` (clamped to the range); NaN is ignored.
    pub fn point(&mut self, pitch_rad: f64) {
        if pitch_rad.is_finite() {
            self.command = GimbalCommand::PitchRad(pitch_rad.clamp(self.min_rad, self.max_rad));
        }
    }

    /// Tilt at `rate_rad_s` (limited to the slew rate) until told otherwise; NaN is ignored.
    pub fn tilt_at(&mut self, rate_rad_s: f64) {
        if rate_rad_s.is_finite() {
            self.command = GimbalCommand::PitchRateRadS(
                rate_rad_s.clamp(-self.max_rate_rad_s, self.max_rate_rad_s),
            );
        }
    }

    pub fn step(&mut self, dt_s: f64) {
        if dt_s <= 0.0 {
            return;
        }
        let before = self.pitch_rad;
        let max_step = self.max_rate_rad_s * dt_s;
        self.pitch_rad = match self.command {
            GimbalCommand::PitchRad(target) => {
                before + (target - before).clamp(-max_step, max_step)
            }
            GimbalCommand::PitchRateRadS(rate) => before + rate * dt_s,
        }
        .clamp(self.min_rad, self.max_rad);
        self.pitch_rate_rad_s = (self.pitch_rad - before) / dt_s;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slews_at_its_rate_and_stops_at_its_limits() {
        let mut g = Gimbal::new(-90f64.to_radians(), 0.0, 90f64.to_radians());
        g.point(-45f64.to_radians());
        for _ in 0..25 {
            g.step(0.01);
        }
        // 0.25 s at 90 deg/s: 22.5 deg of the 45.
        assert!((g.pitch_rad().to_degrees() + 22.5).abs() < 1e-9);
        assert!((g.pitch_rate_rad_s().to_degrees() + 90.0).abs() < 1e-6);
        for _ in 0..100 {
            g.step(0.01);
        }
        assert!((g.pitch_rad().to_degrees() + 45.0).abs() < 1e-9);
        g.tilt_at(-1000.0);
        for _ in 0..200 {
            g.step(0.01);
        }
        assert!((g.pitch_rad().to_degrees() + 90.0).abs() < 1e-9);
        g.point(0.5);
        assert_eq!(g.command(), GimbalCommand::PitchRad(0.0));
    }
}

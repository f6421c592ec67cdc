//! The live-shot parameters (how `core::live` follows moving subjects): data, read from the
//! vehicle profile's `[live]` table (every key optional, these defaults otherwise).

/// What gives first when the limits cannot keep the composition.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum YieldOrder {
    /// The camera lags (the shot's size and angle change) while the aim keeps the framed point
    /// at its target; placement yields only where the yaw or gimbal rate binds.
    SizeFirst,
    /// The view keeps the composed pose's own direction: placement yields as soon as the
    /// camera lags.
    PlacementFirst,
}

impl YieldOrder {
    pub fn as_str(self) -> &'static str {
        match self {
            YieldOrder::SizeFirst => "size-first",
            YieldOrder::PlacementFirst => "placement-first",
        }
    }
}

/// How a live shot follows its subjects.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LiveParams {
    /// A standing subject moves the shot only once it leaves a sphere of this radius around
    /// where the shot last put it, metres (sway, tracker noise).
    pub deadband_m: f64,
    /// The same for a standing subject's gaze, radians.
    pub gaze_deadband_rad: f64,
    /// Below this filtered speed a subject stands (the deadband is whole, no lead), m/s.
    pub standing_speed_m_s: f64,
    /// Above this it walks (no deadband, the whole lead); smooth in between, m/s.
    pub moving_speed_m_s: f64,
    /// The shot is composed on the subjects' positions this far ahead, seconds.
    pub lead_s: f64,
    /// The view is aimed at the framed point this far ahead (the vehicle's attitude lag),
    /// seconds.
    pub aim_lead_s: f64,
    /// The camera's following: the bandwidth of its triple pole, rad/s.
    pub follow_bandwidth_rad_s: f64,
    /// The camera's speed, acceleration and jerk while following (the vehicle's own limits
    /// bound them too), m/s, m/s^2, m/s^3.
    pub max_speed_m_s: f64,
    pub max_acceleration_m_s2: f64,
    pub max_jerk_m_s3: f64,
    /// The jerk an escape may use (at most the vehicle's PSC_JERK_XY), m/s^3.
    pub escape_jerk_m_s3: f64,
    /// The view's angular acceleration while following (yaw and gimbal), rad/s^2.
    pub max_angular_acceleration_rad_s2: f64,
    /// The bandwidth of the view's following, rad/s.
    pub aim_bandwidth_rad_s: f64,
    /// How fast the crop may zoom, rad/s of horizontal field of view.
    pub max_zoom_rate_rad_s: f64,
    /// The tightest crop a live shot takes: the linear share of the sensor's width kept. Where
    /// the composition would crop tighter (the camera held back from walking subjects), the
    /// lens stays this wide and the size gives: the footage keeps its resolution, and an aim
    /// error of a degree stays a small part of the frame.
    pub min_resolution: f64,
    /// How much faster than its filtered velocity a walking subject may move, m/s: its sphere
    /// grows by this much per second of the prediction (by its motion share: not at all for
    /// one who stands).
    pub subject_speed_uncertainty_m_s: f64,
    /// How long the subjects are taken to walk on once a stop has brought the vehicle to
    /// rest, seconds: each stop is checked against the moving spheres until then.
    pub after_stop_s: f64,
    /// Below this stop clearance the setpoint already bends towards the escape (the closer,
    /// the more), metres.
    pub escape_margin_m: f64,
    /// The share of the cinematic yaw rate at which the camera's bearing from the framed point
    /// may turn as it follows (the rest is the aim's, to keep the placement): where more is
    /// needed, the camera lags and the size gives.
    pub bearing_rate_share: f64,
    pub yield_order: YieldOrder,
}

impl Default for LiveParams {
    fn default() -> Self {
        Self {
            deadband_m: 0.15,
            gaze_deadband_rad: 8f64.to_radians(),
            standing_speed_m_s: 0.15,
            moving_speed_m_s: 0.35,
            lead_s: 0.3,
            aim_lead_s: 0.15,
            follow_bandwidth_rad_s: 2.5,
            max_speed_m_s: 6.0,
            max_acceleration_m_s2: 1.5,
            max_jerk_m_s3: 5.0,
            escape_jerk_m_s3: 5.0,
            max_angular_acceleration_rad_s2: 60f64.to_radians(),
            aim_bandwidth_rad_s: 4.0,
            max_zoom_rate_rad_s: 10f64.to_radians(),
            // Half the width: where DESIGN section 4 warns that the footage loses too much.
            min_resolution: 0.5,
            subject_speed_uncertainty_m_s: 0.1,
            after_stop_s: 1.0,
            escape_margin_m: 1.0,
            bearing_rate_share: 0.8,
            yield_order: YieldOrder::SizeFirst,
        }
    }
}

impl LiveParams {
    /// 0 for a standing subject, 1 for a walking one, smooth (C1) in between.
    pub fn motion_share(&self, speed_m_s: f64) -> f64 {
        let span = self.moving_speed_m_s - self.standing_speed_m_s;
        if span.is_nan() || span <= 0.0 {
            return if speed_m_s >= self.moving_speed_m_s {
                1.0
            } else {
                0.0
            };
        }
        let u = ((speed_m_s - self.standing_speed_m_s) / span).clamp(0.0, 1.0);
        u * u * (3.0 - 2.0 * u)
    }

    /// The first unusable parameter: its name in the vehicle file (`live.deadband_m`) and the
    /// problem.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        let deg = f64::to_degrees;
        let positive = [
            ("live.follow_bandwidth_rad_s", self.follow_bandwidth_rad_s),
            ("live.max_speed_m_s", self.max_speed_m_s),
            ("live.max_acceleration_m_s2", self.max_acceleration_m_s2),
            ("live.max_jerk_m_s3", self.max_jerk_m_s3),
            ("live.escape_jerk_m_s3", self.escape_jerk_m_s3),
            (
                "live.max_angular_acceleration_deg_s2",
                deg(self.max_angular_acceleration_rad_s2),
            ),
            ("live.aim_bandwidth_rad_s", self.aim_bandwidth_rad_s),
            ("live.max_zoom_rate_deg_s", deg(self.max_zoom_rate_rad_s)),
        ];
        let non_negative = [
            ("live.deadband_m", self.deadband_m),
            ("live.gaze_deadband_deg", deg(self.gaze_deadband_rad)),
            ("live.standing_speed_m_s", self.standing_speed_m_s),
            ("live.lead_s", self.lead_s),
            ("live.aim_lead_s", self.aim_lead_s),
            (
                "live.subject_speed_uncertainty_m_s",
                self.subject_speed_uncertainty_m_s,
            ),
            ("live.after_stop_s", self.after_stop_s),
            ("live.escape_margin_m", self.escape_margin_m),
        ];
        for (name, value) in positive {
            if !(value > 0.0 && value.is_finite()) {
                return Err((name, format!("{value} is not a positive number")));
            }
        }
        for (name, value) in non_negative {
            if !(value >= 0.0 && value.is_finite()) {
                return Err((name, format!("{value} is not zero or more")));
            }
        }
        if !(self.min_resolution > 0.0 && self.min_resolution <= 1.0) {
            return Err((
                "live.min_resolution",
                format!("{} is not in (0, 1]", self.min_resolution),
            ));
        }
        if !(self.bearing_rate_share > 0.0 && self.bearing_rate_share <= 1.0) {
            return Err((
                "live.bearing_rate_share",
                format!("{} is not in (0, 1]", self.bearing_rate_share),
            ));
        }
        if !(self.moving_speed_m_s > self.standing_speed_m_s && self.moving_speed_m_s.is_finite()) {
            return Err((
                "live.moving_speed_m_s",
                format!(
                    "{} must be above live.standing_speed_m_s ({})",
                    self.moving_speed_m_s, self.standing_speed_m_s
                ),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_motion_share_is_zero_standing_one_walking_and_monotone() {
        let p = LiveParams::default();
        assert_eq!(p.motion_share(0.0), 0.0);
        assert_eq!(p.motion_share(p.standing_speed_m_s), 0.0);
        assert_eq!(p.motion_share(1.4), 1.0);
        let mut last = 0.0;
        for k in 0..=100 {
            let s = p.motion_share(k as f64 * 0.01);
            assert!(s >= last);
            last = s;
        }
        assert!(p.check().is_ok());
        let bad = LiveParams {
            moving_speed_m_s: 0.1,
            ..p
        };
        assert_eq!(bad.check().unwrap_err().0, "live.moving_speed_m_s");
    }
}

//! The vehicle link's settings (DESIGN section 9): how the console streams setpoints and the
//! gimbal, and what the vehicle does when they stop coming or the director aborts. Pure data,
//! read by `link_loss` (where the vehicle goes then) and carried in the vehicle profile.

/// How the console sends the gimbal's pitch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GimbalProtocol {
    /// MAVLink gimbal manager protocol v2 (`GIMBAL_MANAGER_SET_PITCHYAW`), current ArduPilot.
    GimbalManagerV2,
    /// `MAV_CMD_DO_MOUNT_CONTROL`, for older firmware such as the Solo's.
    MountControl,
}

impl GimbalProtocol {
    /// The snake_case name the vehicle file uses.
    pub fn as_str(self) -> &'static str {
        match self {
            GimbalProtocol::GimbalManagerV2 => "gimbal_manager_v2",
            GimbalProtocol::MountControl => "mount_control",
        }
    }
}

/// The vehicle link (DESIGN section 9): how the console streams setpoints, and what the vehicle
/// does when they stop coming. The last two fields bound where it goes then (see
/// [`super::link_loss`]).
#[derive(Clone, Debug, PartialEq)]
pub struct LinkProfile {
    /// ArduCopter's GUID_TIMEOUT, which the console sets on connect: how long GUIDED flies on
    /// along the last setpoint (its velocity and acceleration) after the stream stops, seconds. At least 0; ArduCopter itself
    /// never times out sooner than 0.1 s, so 0 models only the braking.
    pub guid_timeout_s: f64,
    /// The deceleration the vehicle is assumed to brake at, in a straight line, once the timeout
    /// has passed (m/s^2, positive). A conservative figure: lower means longer stops.
    pub brake_deceleration_m_s2: f64,
    /// Abort-and-hold's BRAKE stop: ArduCopter shapes the velocity to zero with the gain
    /// PSC_JERK_XY / BRAKE_MODE_DECEL_RATE, so at the speeds flown it decays exponentially and
    /// the vehicle runs on straight for about this long times its speed (seconds, positive; a
    /// conservative figure, longer means longer stops).
    pub brake_mode_time_constant_s: f64,
    /// BRAKE's deceleration where the lean limit binds (about g tan ANGLE_MAX), m/s^2: above
    /// `tau_b` times it the vehicle cannot decelerate as fast as its shaped stop and lags
    /// behind it, so the stop is bounded by `|v| tau_b + |v|^2 / (2 a_l)` (positive).
    pub brake_mode_lean_decel_m_s2: f64,
    /// How often the console sends a setpoint in flight, Hz.
    pub setpoint_rate_hz: f64,
    pub gimbal_protocol: GimbalProtocol,
    /// Whether an RC transmitter is on and centred, so LOITER could hold; without one, holding
    /// means BRAKE.
    pub rc_sticks_present: bool,
}

/// ArduCopter's floor on GUID_TIMEOUT (`ModeGuided::get_timeout_ms` clamps to 0.1 s), seconds.
pub const ARDUCOPTER_MIN_GUID_TIMEOUT_S: f64 = 0.1;

impl Default for LinkProfile {
    /// 1 s timeout, 0.8 m/s^2 braking, 25 Hz setpoints, gimbal manager v2, no RC sticks: the
    /// bundled Solo profile's values except for the gimbal protocol (see its comments).
    fn default() -> Self {
        Self {
            guid_timeout_s: 1.0,
            brake_deceleration_m_s2: 0.8,
            brake_mode_time_constant_s: 1.6,
            brake_mode_lean_decel_m_s2: 3.5,
            setpoint_rate_hz: 25.0,
            gimbal_protocol: GimbalProtocol::GimbalManagerV2,
            rc_sticks_present: false,
        }
    }
}

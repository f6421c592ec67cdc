//! A simulated RTK Piksi standing still, sending SBP to a fresh loopback port: a subject's
//! tracker for tests that write their own field configuration.

use std::net::{SocketAddr, UdpSocket};

use cinepilot::core::geometry::Vec3;
use cinepilot::sim::piksi::{
    LinkImpairment, Motion, MotionScript, NoiseProfile, PiksiConfig, PiksiEmitter, SimPiksi,
};

/// A simulated Piksi standing at `ground_m` (ENU around the simulated Solo's origin), sending
/// to a fresh loopback port; returns it and the port.
pub fn standing_piksi(sender: u16, ground_m: Vec3, heading_rad: f64) -> (PiksiEmitter, u16) {
    let port = UdpSocket::bind("127.0.0.1:0")
        .and_then(|s| s.local_addr())
        .expect("a free port")
        .port();
    let config = PiksiConfig::new(
        sender,
        NoiseProfile::rtk(),
        Motion::new(MotionScript::Standing, ground_m, heading_rad),
        cinepilot::sim::solo::DEFAULT_HOME,
        u64::from(sender),
    );
    let target: SocketAddr = format!("127.0.0.1:{port}").parse().expect("address");
    let emitter = PiksiEmitter::spawn(
        &sender.to_string(),
        SimPiksi::new(config),
        target,
        LinkImpairment::default(),
    )
    .expect("the emitter starts");
    (emitter, port)
}

/// A field configuration (TOML) for trackers `(role, sender, port)`, the simulated Solo's
/// origin as the base station, each antenna 0.22 m above the head centre.
pub fn field_toml(trackers: &[(&str, u16, u16)]) -> String {
    let home = cinepilot::sim::solo::DEFAULT_HOME;
    let mut text = format!(
        "[base]\nlat_deg = {}\nlon_deg = {}\nalt_m = {}\n",
        home.lat_deg, home.lon_deg, home.height_m
    );
    for (role, sender, port) in trackers {
        text += &format!(
            "\n[[trackers]]\nrole = \"{role}\"\nsource = \"udp://127.0.0.1:{port}\"\n\
             sender_id = {sender}\nlever_arm_m = [0.0, 0.0, 0.22]\n"
        );
    }
    text
}

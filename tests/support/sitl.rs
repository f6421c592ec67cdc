//! ArduPilot's real ArduCopter as software in the loop (`../shared/sitl`), for the tests that
//! judge the vehicle link against it (shared with `#[path]`).
//!
//! The tests run only where the environment variable `CINEPILOT_SITL` names the SITL start
//! script (`.ci/run` sets it when `../shared/sitl` is there); elsewhere [`Sitl::start`] says so
//! on stderr and returns `None`. Each test starts its own instance (its own TCP ports, a fresh
//! scratch folder) with its home where the test wants the vehicle, boots it at a raised
//! SIM_SPEEDUP until its EKF can arm, then flies at speed-up 1; the process is killed by its
//! PID when the handle drops, also when the test fails. An observer session on the instance's
//! second serial port watches the vehicle independently of whoever flies it.

#![allow(dead_code)]

use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use cinepilot::core::geometry::Vec3;
use cinepilot::link::setpoint::WorldFrame;
use cinepilot::link::{LinkUrl, Session, SessionSettings};
use cinepilot::tracking::GeodeticOrigin;

/// The variable that names the start script.
pub const SWITCH: &str = "CINEPILOT_SITL";
/// The ENU origin of the SITL tests (the simulated Piksi's default base station).
pub const ORIGIN: GeodeticOrigin = cinepilot::sim::solo::DEFAULT_HOME;
/// SIM_SPEEDUP while booting.
const BOOT_SPEEDUP: u32 = 8;

/// A running ArduCopter SITL instance.
pub struct Sitl {
    child: Child,
    pub instance: u32,
    /// Watches the vehicle on the instance's second serial port.
    pub observer: Session,
}

/// What a SITL instance starts with.
#[derive(Clone, Copy, Debug)]
pub struct SitlSetup {
    /// Its instance number: ports 5760 + 10 N (the flying link), 5762 + 10 N (the observer).
    pub instance: u32,
    /// Where it stands at boot, ENU metres from [`ORIGIN`], and its heading (degrees from
    /// north).
    pub start_m: (f64, f64),
    pub heading_deg: f64,
    /// A servo gimbal on mount 1 (`start.sh --gimbal`).
    pub gimbal: bool,
    /// A steady wind with turbulence (SIM_WIND_SPD m/s from the east, SIM_WIND_TURB 1).
    pub wind_m_s: f64,
}

impl Sitl {
    /// Start and boot an instance; `None` (and a line on stderr) where the switch is not set.
    pub fn start(setup: SitlSetup) -> Option<Sitl> {
        let Some(script) = std::env::var_os(SWITCH) else {
            eprintln!("{SWITCH} is not set: the real-autopilot test does not run");
            return None;
        };
        let (lat, lon, _) = ORIGIN.geodetic(Vec3::new(setup.start_m.0, setup.start_m.1, 0.0));
        let home = format!(
            "{lat:.8},{lon:.8},{},{}",
            ORIGIN.height_m, setup.heading_deg
        );
        let mut command = Command::new(&script);
        command
            .args(["--instance", &setup.instance.to_string()])
            .args(["--speedup", &BOOT_SPEEDUP.to_string()])
            .args(["--home", &home])
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null());
        if setup.gimbal {
            command.arg("--gimbal");
        }
        let child = command.spawn().unwrap_or_else(|e| {
            panic!(
                "{SWITCH}={}: cannot start it: {e}",
                script.to_string_lossy()
            )
        });
        let observer = observe(setup.instance);
        let sitl = Sitl {
            child,
            instance: setup.instance,
            observer,
        };
        sitl.boot(setup.wind_m_s);
        Some(sitl)
    }

    /// The flying link's connection string.
    pub fn url(&self) -> String {
        format!("tcpout:127.0.0.1:{}", 5760 + 10 * self.instance)
    }

    fn boot(&self, wind_m_s: f64) {
        let o = &self.observer;
        o.wait_for_heartbeat(Duration::from_secs(30))
            .expect("SITL's heartbeat");
        o.request_telemetry().expect("telemetry");
        o.wait_ready_to_arm(Duration::from_secs(90), &mut |_| {})
            .expect("SITL ready to arm");
        o.request_ekf_origin(Duration::from_secs(5))
            .expect("SITL's EKF origin");
        let set = |name: &str, value: f32| {
            o.set_param(name, value, Duration::from_secs(5))
                .unwrap_or_else(|e| panic!("{name}: {e}"))
        };
        if wind_m_s > 0.0 {
            set("SIM_WIND_SPD", wind_m_s as f32);
            set("SIM_WIND_DIR", 90.0);
            set("SIM_WIND_TURB", 1.0);
        }
        set("SIM_SPEEDUP", 1.0);
    }

    /// The vehicle as the observer sees it: ENU position (from [`ORIGIN`]) and velocity.
    pub fn vehicle(&self) -> Option<(Vec3, Vec3)> {
        let world = WorldFrame::of_vehicle(Some(ORIGIN), &self.observer.state())?;
        world
            .vehicle_m(&self.observer.state())
            .map(|(p, v, _)| (p, v))
    }

    pub fn speed_m_s(&self) -> f64 {
        self.vehicle().map_or(f64::INFINITY, |(_, v)| v.norm())
    }

    /// Wait until the vehicle moves faster than `speed_m_s`; its speed then.
    pub fn wait_faster_than(&self, speed_m_s: f64, within: Duration) -> f64 {
        let until = Instant::now() + within;
        loop {
            let speed = self.vehicle().map_or(0.0, |(_, v)| v.norm());
            if speed > speed_m_s {
                return speed;
            }
            assert!(
                Instant::now() < until,
                "not faster than {speed_m_s} m/s within {within:?} (at {speed:.2} m/s)"
            );
            self.observer.wait_for_news(Duration::from_millis(50));
        }
    }

    /// Seconds until the speed is below `speed_m_s`, if within `within`.
    pub fn time_to_slow(&self, speed_m_s: f64, within: Duration) -> Option<f64> {
        let started = Instant::now();
        while started.elapsed() < within {
            if self.speed_m_s() < speed_m_s {
                return Some(started.elapsed().as_secs_f64());
            }
            self.observer.wait_for_news(Duration::from_millis(50));
        }
        None
    }

    /// The largest distance from `from` over `seconds`.
    pub fn drift_m(&self, from: Vec3, seconds: f64) -> f64 {
        let started = Instant::now();
        let mut worst = 0.0f64;
        while started.elapsed().as_secs_f64() < seconds {
            if let Some((p, _)) = self.vehicle() {
                worst = worst.max((p - from).norm());
            }
            self.observer.wait_for_news(Duration::from_millis(50));
        }
        worst
    }
}

impl Drop for Sitl {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// An observer session on the instance's second serial port (ground-station id 254, so the
/// flying link's 255 stays its own).
fn observe(instance: u32) -> Session {
    let url = format!("tcpout:127.0.0.1:{}", 5762 + 10 * instance);
    let mut settings = SessionSettings::new(LinkUrl::parse(&url).expect("url"));
    settings.gcs_system_id = 254;
    // The port opens once SITL has started: retry for a while.
    let until = Instant::now() + Duration::from_secs(30);
    loop {
        match Session::open(settings.clone()) {
            Ok(s) => return s,
            Err(e) if Instant::now() > until => panic!("SITL observer on {url}: {e}"),
            Err(_) => std::thread::sleep(Duration::from_millis(200)),
        }
    }
}

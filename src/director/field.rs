//! The built-in simulated field: the simulated Solo (with its own RTK Piksi on board) and one
//! simulated RTK Piksi per subject, swaying where the scene puts it, all on 127.0.0.1, reached
//! through the real MAVLink and SBP adapters like real hardware.

use std::net::{SocketAddr, UdpSocket};

use crate::core::geometry::Vec3;
use crate::core::model::Scene;
use crate::sim::piksi::PiksiControl;
use crate::sim::piksi::{LinkImpairment, Motion, MotionScript, NoiseProfile};
use crate::sim::solo::{DEFAULT_HOME, SoloPiksiConfig};
use crate::sim::{PiksiConfig, PiksiEmitter, SimPiksi, SoloConfig, SoloServer};
use crate::tracking::{GeodeticOrigin, Source, TrackerSettings, TrackerSpec};

/// The first SBP sender id of the simulated trackers (one per subject, in scene order).
const FIRST_SENDER: u16 = 2001;
/// The name of the tracker on the simulated Solo: the drone seen through the tracking path.
pub const DRONE_TRACKER: &str = "Solo (drone)";
/// The simulated field's seed where none is given (the simulated Solo's default too).
pub const DEFAULT_SEED: u64 = 1;

/// Subject tracker `sender`'s seed from the field's: the sender id itself for
/// [`DEFAULT_SEED`], another stream for every other seed.
fn tracker_seed(seed: u64, sender: u16) -> u64 {
    u64::from(sender)
        ^ seed
            .wrapping_sub(DEFAULT_SEED)
            .wrapping_mul(0x9E37_79B9_7F4A_7C15)
}

/// The simulated hardware, running until dropped.
pub struct SimulatedField {
    pub vehicle: SoloServer,
    pub trackers: Vec<PiksiEmitter>,
    /// What the tracking service must listen to: one per subject, in scene order, then the
    /// drone's ([`DRONE_TRACKER`]).
    pub specs: Vec<TrackerSpec>,
    /// The ENU origin: the simulated base station, also the Solo's boot origin.
    pub origin: GeodeticOrigin,
}

/// A loopback UDP port that was free a moment ago.
fn free_port() -> std::io::Result<u16> {
    Ok(UdpSocket::bind("127.0.0.1:0")?.local_addr()?.port())
}

/// Where the simulated Solo stands at boot, and the point it faces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehicleStart {
    /// On the ground under this point, ENU metres.
    pub at_m: Vec3,
    /// It faces this point (as an operator puts a drone down facing the scene).
    pub facing_m: Vec3,
}

impl VehicleStart {
    /// The compass heading (radians clockwise from north) from where it stands to what it
    /// faces; north where that is straight up.
    pub fn heading_rad(&self) -> f64 {
        let d = self.facing_m - self.at_m;
        if d.x.hypot(d.y) < 1e-9 {
            0.0
        } else {
            d.x.atan2(d.y)
        }
    }
}

/// The simulated Solo, booted at `home`, standing on the ground at `start`, sending its
/// telemetry to `gcs` (and, with `onboard`, its Piksi's SBP where that says).
pub fn simulated_vehicle(
    gcs: SocketAddr,
    start: VehicleStart,
    home: GeodeticOrigin,
    onboard: Option<SoloPiksiConfig>,
) -> std::io::Result<SoloServer> {
    let mut config = SoloConfig::with_gcs(gcs);
    config.home = home;
    config.start_m = Vec3::new(start.at_m.x, start.at_m.y, 0.0);
    config.start_heading_rad = start.heading_rad();
    config.piksi = onboard;
    SoloServer::spawn(config).map_err(std::io::Error::other)
}

/// One simulated RTK Piksi per subject of a scene on loopback, each worn as its motion says,
/// and the tracking specs that listen to them (in scene order).
pub struct SubjectTrackers {
    pub emitters: Vec<PiksiEmitter>,
    pub specs: Vec<TrackerSpec>,
}

/// The subjects' ground truth, readable from any thread while their trackers run.
#[derive(Clone)]
pub struct SubjectTruth {
    controls: Vec<PiksiControl>,
}

/// Where a simulated subject truly is and looks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrueSubject {
    /// Head centre at eye level, ENU metres.
    pub position_m: Vec3,
    /// Horizontal unit gaze, ENU.
    pub gaze: Vec3,
}

impl SubjectTruth {
    /// Each subject's true head centre and gaze now (each simulator's own clock), in scene
    /// order.
    pub fn subjects(&self) -> Vec<TrueSubject> {
        self.controls
            .iter()
            .map(|control| {
                let truth = control.truth(control.clock_s());
                // The heading is a compass one (clockwise from north).
                let (east, north) = truth.heading_rad.sin_cos();
                TrueSubject {
                    position_m: truth.head_m,
                    gaze: Vec3::new(east, north, 0.0),
                }
            })
            .collect()
    }
}

impl SubjectTrackers {
    /// Each subject of `scene` swaying where the scene puts it, facing its gaze.
    pub fn swaying(scene: &Scene) -> Vec<Motion> {
        scene
            .subjects
            .iter()
            .map(|subject| {
                // Motions take compass headings (clockwise from north).
                let compass_rad = subject.gaze.x.atan2(subject.gaze.y);
                let ground = Vec3::new(subject.position_m.x, subject.position_m.y, 0.0);
                Motion::new(MotionScript::Swaying, ground, compass_rad)
            })
            .collect()
    }

    /// A tracker per subject of `scene`, worn as `motions` says (in scene order), its
    /// positions relative to `origin`, its noise seeded from `seed`.
    pub fn start(
        scene: &Scene,
        motions: &[Motion],
        origin: GeodeticOrigin,
        seed: u64,
    ) -> std::io::Result<SubjectTrackers> {
        let mut emitters = Vec::new();
        let mut specs = Vec::new();
        for (i, (subject, motion)) in scene.subjects.iter().zip(motions).enumerate() {
            let sender = FIRST_SENDER + i as u16;
            let port = free_port()?;
            let piksi = PiksiConfig::new(
                sender,
                NoiseProfile::rtk(),
                motion.clone(),
                origin,
                tracker_seed(seed, sender),
            );
            let mut settings = TrackerSettings::named(&subject.name);
            settings.sender_id = Some(sender);
            settings.origin = Some(origin);
            settings.lever_arm_m = piksi.lever_arm_m;
            // The tracker's yaw is ENU (counter-clockwise from east).
            settings.initial_yaw_rad = Some(std::f64::consts::FRAC_PI_2 - motion.start_heading_rad);
            // The heading from motion stays on, as a field file's default: the gyro carries the
            // heading and walking corrects its drift.
            let source =
                Source::parse(&format!("udp://127.0.0.1:{port}")).map_err(std::io::Error::other)?;
            specs.push(TrackerSpec { settings, source });
            let target: SocketAddr = ([127, 0, 0, 1], port).into();
            let emitter = PiksiEmitter::spawn(
                &subject.name,
                SimPiksi::new(piksi),
                target,
                LinkImpairment::default(),
            )
            .map_err(std::io::Error::other)?;
            emitters.push(emitter);
        }
        Ok(SubjectTrackers { emitters, specs })
    }

    /// Start every path motion now (a scene script's subjects all at once); false where none
    /// had one to start.
    pub fn start_paths(&self) -> bool {
        let mut any = false;
        for emitter in &self.emitters {
            any |= emitter.control().start_path().unwrap_or(false);
        }
        any
    }

    /// A handle on the subjects' ground truth.
    pub fn truth(&self) -> SubjectTruth {
        SubjectTruth {
            controls: self.emitters.iter().map(PiksiEmitter::control).collect(),
        }
    }

    /// Each subject's true head centre now (the simulators' clocks), in scene order.
    pub fn true_positions_m(&self) -> Vec<Vec3> {
        self.truth()
            .subjects()
            .iter()
            .map(|s| s.position_m)
            .collect()
    }
}

impl SimulatedField {
    /// Start the Solo (sending its telemetry to `gcs`, standing at `vehicle_start`) and a
    /// tracker per subject of `scene`.
    pub fn start(
        scene: &Scene,
        gcs: SocketAddr,
        vehicle_start: VehicleStart,
    ) -> std::io::Result<SimulatedField> {
        let origin = DEFAULT_HOME;
        let drone_port = free_port()?;
        let onboard = SoloPiksiConfig::rtk(([127, 0, 0, 1], drone_port).into());
        let mut drone = TrackerSettings::named(DRONE_TRACKER);
        drone.sender_id = Some(onboard.sender_id);
        drone.origin = Some(origin);
        drone.lever_arm_m = onboard.lever_arm_m;
        let vehicle = simulated_vehicle(gcs, vehicle_start, origin, Some(onboard))?;
        let subjects = SubjectTrackers::start(
            scene,
            &SubjectTrackers::swaying(scene),
            origin,
            DEFAULT_SEED,
        )?;
        let trackers = subjects.emitters;
        let mut specs = subjects.specs;
        specs.push(TrackerSpec {
            settings: drone,
            source: Source::parse(&format!("udp://127.0.0.1:{drone_port}"))
                .map_err(std::io::Error::other)?,
        });
        Ok(SimulatedField {
            vehicle,
            trackers,
            specs,
            origin,
        })
    }
}

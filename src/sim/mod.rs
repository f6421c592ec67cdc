//! Simulation: stand-ins for the field hardware that speak the real protocols on loopback, so
//! the console and its tests run without receivers or vehicles.
//!
//! Owns: [`piksi`], simulated Piksi Multi trackers (a pure seeded SBP generator with motion
//! scripts, Table 1 noise and ground truth, and a UDP emitter thread); [`solo`], a simulated
//! 3DR Solo (a pure ArduCopter stand-in: dynamics, position controller, flight modes,
//! parameters and telemetry; a `sim-solo` thread serving MAVLink 2 over loopback UDP; and a
//! simulated Piksi on the drone following its true pose); [`scripts`], named scene scripts that
//! turn a scene's two subjects into path motions for their trackers. Uses `tracking` for the fix modes and
//! the ENU origin, `core` for geometry and the vehicle profile, `files` for the bundled Solo
//! profile and the `mavlink` crate for framing; nothing in `core` or `tracking` uses it.

pub mod piksi;
pub mod scripts;
pub mod solo;

pub use piksi::{FixRequest, PiksiConfig, PiksiControl, PiksiEmitter, SimError, SimPiksi, Truth};
pub use scripts::{SceneScript, UnknownSceneScript};
pub use solo::{SimSolo, SoloConfig, SoloControl, SoloServer, SoloTruth};

//! Simulation: stand-ins for the field hardware that speak the real protocols on loopback, so
//! the console and its tests run without receivers or vehicles.
//!
//! Owns: [`piksi`], simulated Piksi Multi trackers (a pure seeded SBP generator with motion
//! scripts, Table 1 noise and ground truth, and a UDP emitter thread). Uses `tracking` for the
//! fix modes and the ENU origin and `core` for geometry; nothing in `core` or `tracking` uses
//! it. The simulated Solo (MAVLink) will join here.

pub mod piksi;

pub use piksi::{FixRequest, PiksiConfig, PiksiControl, PiksiEmitter, SimError, SimPiksi, Truth};

//! Tracking (DESIGN section 8): Piksi SBP streams from the subjects' helmets and the drone.
//!
//! Owns: decoding SBP with the `sbp` crate and counting what arrives (frames per type, CRC
//! failures, parse failures), and turning navigation messages into fixes in the local ENU frame
//! (fix modes, WGS84 to ENU, nominal accuracies). This is an adapter around the core: it reads bytes and hands
//! decoded messages on. Filtering, sources, threads and the simulator are still to come
//! (issue 4).

pub mod decode;
pub mod fix;

pub use decode::{StreamStats, decode_all, type_name};
pub use fix::{FixMode, GeodeticOrigin, ned_to_enu};

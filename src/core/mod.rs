//! The pure core: models, geometry, projection, shot composition, transitions and flight limits.
//!
//! Nothing in here performs I/O, reads a clock or knows about a user interface. Every function
//! takes what it needs as arguments and returns plain data, so the console, the command line,
//! the tests and the benchmarks all call the very same code.

pub mod attitude;
pub mod estimation;
pub mod flight;
pub mod framing;
pub mod geometry;
pub mod handover;
pub mod live;
pub mod model;
pub mod plan;
pub mod projection;
pub mod shots;
pub mod stats;
pub mod timing;
pub mod transition;

//! Reports: the paper's evaluations reproduced in simulation, as tables (markdown, CSV) and
//! plots (PNG).
//!
//! Owns: [`tracking`], the tracking evaluation (Table 1 and the world- and screen-space error
//! figure); [`live`], the live shots flown on scripted motion (framing, shot size, clearance,
//! smoothness and planning time per script and shot); [`figure`], what their plots share.
//! Each report drives the product's real paths (the simulated receivers' SBP through
//! the framer and the tracker, shots composed by the core) and compares them with the
//! simulator's ground truth; it never changes them. Uses `sim`, `tracking`, `core`, and
//! `plotters` for the figures; the `cli` layer parses arguments, loads the scene and the shot
//! library, names the output folder and, for `live`, flies the runs through `fly`'s own code
//! (whose ticks this module measures).

pub mod figure;
pub mod live;
pub mod tracking;

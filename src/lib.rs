//! cinepilot: a director console for autonomous drone cinematography.
//!
//! # Architecture map
//!
//! | module | owns | may use |
//! |---|---|---|
//! | [`core`] | models, geometry, the normative projection, canonical shot composition, the transition blend problem and its solver, flight limits (differential flatness, vehicle profiles), tracker state estimation (a constant-velocity Kalman filter, an IMU attitude filter), timing (easing, duration search, timed trajectories) and whole shot-to-shot plans — pure: no I/O, no clock, no UI | nalgebra, clarabel, serde derives |
//! | [`files`] | reading scene, blend-problem, shot-library, vehicle-profile and field-configuration files (TOML or JSON), turning every problem into one message naming the file, field and line | `core` |
//! | [`tracking`] | Piksi SBP trackers: framing and decoding with counts (payloads by the `sbp` crate), sources (TCP, UDP, serial, recordings), per-tracker estimation (epochs, the core's Kalman and attitude filters, lever arm, health), the service (a thread per tracker, wait-free snapshots, events, waker, reconnection, the raw recording of each tracker's bytes) and tracked subjects for the planner | `sbp`, `map_3d`, `core`, `record` |
//! | [`link`] | the vehicle link: connection strings and sockets, MAVLink framing with counts, `.tlog` records, the vehicle's state, setpoints, the session (heartbeat, commands retried until acknowledged, modes confirmed, parameters), steady-rate streaming with live progress, its guards (lost link, geofence now or predicted, stale trackers), abort-and-hold, signing | `mavlink`, `core`, `tracking` (the ENU origin, tracker snapshots), `record` (the `.tlog`'s file) |
//! | [`record`] | the field record: the session folder and its files' paths, record files flushed at least once a second that keep their first write error, the JSON-lines event log, the process's logger (stderr by `RUST_LOG`, the session's log file) | `serde_json`, `tracing-subscriber` |
//! | [`sim`] | simulated field hardware on loopback: Piksi trackers (a pure seeded SBP generator with motion scripts, the paper's Table 1 noise and ground truth; a paced UDP emitter thread with run-time control of fix, loss, delay and target) and the Solo (ArduCopter modes, shaping and control, telemetry, a MAVLink UDP server) | `tracking`, `core`, `sbp`, `mavlink`, `rand` |
//! | [`report`] | the paper's evaluations reproduced in simulation on the product's own paths: tracking (Table 1's stationary and loop-closure trials, the world- and screen-space error of shots planned from RTK and conventional estimates), as markdown and CSV tables and PNG plots | `sim`, `tracking`, `core`, `plotters` |
//! | [`director`] | the director's session without the UI, shared by `fly` and the console: the flight margin, planning around tracked subjects, the built-in simulated field, and the worker thread that composes shots, plans previews, flies them with their guards and runs take-off, landing and RTL, publishing wait-free snapshots; abort-and-hold that never waits for it | `link`, `tracking`, `sim`, `core`, `files` |
//! | [`console`] | the egui/eframe director console: panels, shot buttons, preview and fly, the key map (abort always live), confirmations, status lines, toasts, persisted settings, the wgpu 3D viewport from the drone camera with its overlay, the top-down map | `director`, `egui`, `eframe`, `wgpu` |
//! | [`cli`] | the `cinepilot` subcommands and their output formats (DESIGN section 7) | everything above |
//!
//! Dependencies point one way: `core` uses nothing else in the crate; adapters (`files`,
//! `tracking`, `link`) use `core` (and `record`, which uses nothing of the crate); `sim` and `report` use the adapters; `cli` drives them all.
//! `director` runs the adapters for a flight, `console` draws it, and `cli` drives them all.
//! `main.rs` only parses arguments and is the one place errors become exit codes.

pub mod cli;
pub mod console;
pub mod core;
pub mod director;
pub mod files;
pub mod link;
pub mod record;
pub mod report;
pub mod sim;
pub mod tracking;

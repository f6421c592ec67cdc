//! File adapters: reading scene files, blend problems, the shot library, vehicle profiles and
//! field configurations from disk.
//!
//! Owns: extension-based format choice (TOML or JSON), deserialisation with field paths, and
//! error messages that name the file, the field, the line (where the format gives it) and the
//! problem. Validation itself is the core's; this module only locates it in the text.

mod document;
mod field_file;
mod problem_file;
mod scene_file;
mod shots_file;
mod vehicle_file;

pub use document::FileError;
pub use field_file::{FieldConfig, load_field_config, parse_field_config};
pub use problem_file::{load_problem, parse_problem};
pub use scene_file::{load_scene, parse_scene};
pub use shots_file::{assets_dir, default_shots_path, load_shot_library, parse_shot_library};
pub use vehicle_file::{default_vehicle_path, load_vehicle, parse_vehicle};

//! The director console (issue 6): an egui/eframe desktop application on top of the
//! [`Director`](crate::director::Director), which does all the work on its own threads.
//!
//! Files, one concern each:
//! - `app`: [`ConsoleApp`], the frame: panels, the shot buttons, preview and fly, the
//!   always-visible abort button, the confirmation for take-off, landing and return to launch;
//! - `keys`: the key map, read before any widget so that abort works whatever has focus;
//! - `map`: the top-down map (subjects, safety spheres, line of action, the drone, the previewed
//!   and flown paths);
//! - `preview`: the previewed move's timeline (scrub, play, pause) and its plots;
//! - `status`: the vehicle and tracker status lines.

pub mod app;
pub mod keys;
pub mod map;
pub mod preview;
pub mod status;

pub use app::ConsoleApp;

use crate::director::{Director, DirectorConfig};

/// Open the console window on the built-in simulated field; returns when the window closes.
pub fn run(config: DirectorConfig) -> Result<(), String> {
    let director = Director::start_simulated(config)
        .map_err(|e| format!("cannot start the simulated field: {e}"))?;
    let options = eframe::NativeOptions {
        renderer: eframe::Renderer::Wgpu,
        depth_buffer: 32,
        viewport: egui::ViewportBuilder::default()
            .with_title("cinepilot")
            .with_inner_size([1280.0, 720.0]),
        ..Default::default()
    };
    eframe::run_native(
        "cinepilot",
        options,
        Box::new(move |_cc| Ok(Box::new(ConsoleApp::new(director)))),
    )
    .map_err(|e| format!("cannot open the console window: {e}"))
}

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
//! - `framing_meter`: the live-shot indicator and the framing error (DESIGN section 10) now
//!   and over the last seconds, for live shots and moves alike;
//! - `status`: the vehicle and tracker status lines;
//! - `view3d`: the 3D viewport from the drone camera (wgpu), with its overlay; `drone_view`:
//!   which camera it looks through (the preview's, the vehicle's, or on the ground the vehicle's
//!   after take-off);
//! - `settings`: what persists between runs; `toasts`: warnings as toasts; `frames`: the
//!   console's own frame-rate measurement and screenshot.

pub mod app;
pub mod drone_view;
pub mod frames;
pub mod framing_meter;
pub mod keys;
pub mod map;
pub mod preview;
pub mod settings;
pub mod status;
pub mod toasts;
pub mod view3d;

pub use app::ConsoleApp;
pub use drone_view::{DroneView, ViewSource};

use std::path::{Path, PathBuf};

use crate::console::frames::FrameRecorder;
use crate::console::settings::{ConsoleSettings, Endpoints};
use crate::director::{Director, DirectorConfig};
use crate::link::{LinkUrl, SessionSettings};

/// How the console starts.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Connect to these at start (the command line's `--config` / `--vehicle`); otherwise the
    /// built-in simulator, whatever an earlier run connected to.
    pub endpoints: Option<Endpoints>,
    /// Measure the frame rate for this many seconds, then close (`--measure-frames`).
    pub measure_frames_s: Option<f64>,
    /// Save a screenshot of the window here once it has warmed up (`--screenshot`).
    pub screenshot: Option<PathBuf>,
    /// Preview this shot (0-based) as soon as it can be composed, and play it (`--preview`).
    pub preview: Option<usize>,
}

/// Start a director on `endpoints`: the built-in simulator where both are empty; otherwise the
/// field configuration's trackers (or the scene's subjects standing still) and the vehicle (or
/// the simulated Solo).
pub fn connect(config: DirectorConfig, endpoints: &Endpoints) -> Result<Director, String> {
    if endpoints.is_simulated() {
        return Director::start_simulated(config)
            .map_err(|e| format!("cannot start the simulated field: {e}"));
    }
    let field_path = endpoints.field_config.trim();
    let field = (!field_path.is_empty())
        .then(|| crate::files::load_field_config(Path::new(field_path)))
        .transpose()
        .map_err(|e| e.to_string())?;
    let vehicle = endpoints.vehicle.trim();
    let vehicle = (!vehicle.is_empty())
        .then(|| LinkUrl::parse(vehicle).map(SessionSettings::new))
        .transpose()
        .map_err(|e| format!("vehicle `{vehicle}`: {e}"))?;
    Director::start_configured(config, field, vehicle).map_err(|e| format!("cannot connect: {e}"))
}

/// Open the console window; returns when the window closes.
pub fn run(config: DirectorConfig, options: RunOptions) -> Result<(), String> {
    let start_on = options.endpoints.clone().unwrap_or_default();
    let director = connect(config.clone(), &start_on)?;
    // A screenshot alone measures nothing after it (0 s).
    let measure_s = options
        .measure_frames_s
        .or(options.screenshot.as_ref().map(|_| 0.0));
    let (recorder, summary) = match measure_s {
        Some(s) => {
            let (r, slot) = FrameRecorder::new(s, options.screenshot.clone());
            (Some(r), Some(slot))
        }
        None => (None, None),
    };
    let native = eframe::NativeOptions {
        renderer: eframe::Renderer::Wgpu,
        viewport: egui::ViewportBuilder::default()
            .with_title("cinepilot")
            .with_inner_size([1280.0, 720.0]),
        ..Default::default()
    };
    let cli_endpoints = options.endpoints.clone();
    let preview = options.preview;
    eframe::run_native(
        "cinepilot",
        native,
        Box::new(move |cc| {
            let rendering = cc.wgpu_render_state.as_ref().map(view3d::gpu::register);
            if let Some(r) = &rendering {
                // On a software rasteriser each feathered edge costs triangles and blended
                // pixels that the CPU pays for. Set both ways: egui keeps its tessellation
                // options with the rest of its memory between runs.
                cc.egui_ctx
                    .tessellation_options_mut(|o| o.feathering = !r.software);
            }
            let mut settings = ConsoleSettings::load(cc.storage);
            if let Some(e) = cli_endpoints {
                settings.endpoints = e;
            }
            let mut app = ConsoleApp::new(director)
                .connected_to(start_on)
                .with_settings(settings)
                .with_reconnect(config);
            if let Some(r) = rendering {
                app = app.with_rendering(r);
            }
            if let Some(r) = recorder {
                app = app.with_frame_recorder(r);
            }
            if let Some(i) = preview {
                app = app.with_autoplay(i);
            }
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| format!("cannot open the console window: {e}"))?;
    if let Some(slot) = summary {
        match slot.lock().unwrap_or_else(|e| e.into_inner()).take() {
            Some(Ok(summary)) if options.measure_frames_s.is_some() => {
                println!("console frames: {summary}")
            }
            Some(Ok(_)) => {}
            Some(Err(e)) => return Err(e),
            None => return Err("the window closed before the measurement ended".into()),
        }
    }
    Ok(())
}

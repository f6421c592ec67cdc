//! [`ConsoleApp`]: one frame of the console. It reads the director's latest snapshot, turns
//! keys and clicks into director commands, and never waits for the director.

use std::time::Duration;

use egui::{Button, CentralPanel, Color32, Frame, Panel, RichText, Ui};

use crate::console::drone_view::{self, DroneView, ViewSource};
use crate::console::frames::FrameRecorder;
use crate::console::framing_meter;
use crate::console::preview::{self, PreviewPlots, Timeline};
use crate::console::settings::{ConsoleSettings, Endpoints};
use crate::console::toasts::Toasts;
use crate::console::view3d::gpu::Rendering;
use crate::console::{keys, map, status, view3d};
use crate::core::flight::MovePace;
use crate::core::geometry::Vec3;
use crate::core::timing::TrajectorySample;
use crate::director::{Director, DirectorConfig, FlightState, Snapshot};
use crate::sim::SceneScript;

/// A director action that waits for a confirmation.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Pending {
    TakeOff,
    Land,
    ReturnToLaunch,
}

impl Pending {
    fn what(self) -> &'static str {
        match self {
            Pending::TakeOff => "take off",
            Pending::Land => "land",
            Pending::ReturnToLaunch => "return to launch",
        }
    }
}

/// The console: the director and what the UI alone remembers.
pub struct ConsoleApp {
    director: Director,
    pending: Option<Pending>,
    settings: ConsoleSettings,
    timeline: Timeline,
    /// Which preview the timeline belongs to (its label and duration).
    timeline_of: Option<(String, f64)>,
    /// The plots of that preview.
    plots: PreviewPlots,
    toasts: Toasts,
    /// What a reconnection starts with (`None`: the console cannot reconnect).
    reconnect: Option<DirectorConfig>,
    connect_error: Option<String>,
    /// What the director runs on now.
    connected: Endpoints,
    frames: Option<FrameRecorder>,
    /// A shot to preview, and play, as soon as it can be composed (`--preview`).
    autoplay: Option<usize>,
    play_next_preview: bool,
    /// How the viewport draws on this machine's adapter (`None`: not known).
    rendering: Option<Rendering>,
    /// Whether the next previews are repositioning moves, not filmed. Not kept between runs:
    /// every run starts filming.
    reposition: bool,
    /// The scene script the simulator's subjects play next.
    script: SceneScript,
}

/// How often the console redraws to show the director's latest state.
const REFRESH: Duration = Duration::from_millis(50);
const ABORT_RED: Color32 = Color32::from_rgb(200, 40, 30);
/// A note that what is shown is not live.
const NOTE: Color32 = Color32::from_rgb(230, 190, 60);

impl ConsoleApp {
    pub fn new(director: Director) -> ConsoleApp {
        ConsoleApp {
            director,
            pending: None,
            settings: ConsoleSettings::default(),
            timeline: Timeline::default(),
            timeline_of: None,
            plots: PreviewPlots::default(),
            toasts: Toasts::default(),
            reconnect: None,
            connect_error: None,
            connected: Endpoints::default(),
            frames: None,
            autoplay: None,
            play_next_preview: false,
            rendering: None,
            reposition: false,
            script: SceneScript::WalkTogether,
        }
    }

    /// Preview shot `index` (0-based) as soon as it can be composed, and play the preview.
    pub fn with_autoplay(mut self, index: usize) -> ConsoleApp {
        self.autoplay = Some(index);
        self
    }

    /// Say what the director was started on.
    pub fn connected_to(mut self, endpoints: Endpoints) -> ConsoleApp {
        self.connected = endpoints;
        self
    }

    /// Start with these settings (an earlier run's, or the command line's).
    pub fn with_settings(mut self, settings: ConsoleSettings) -> ConsoleApp {
        self.director.set_pace(settings.pace_factor);
        self.settings = settings;
        self
    }

    /// Let the director connect to other endpoints from the console, starting from `config`.
    pub fn with_reconnect(mut self, config: DirectorConfig) -> ConsoleApp {
        self.reconnect = Some(config);
        self
    }

    /// Say how the viewport draws on this machine's adapter (the Connection section shows it).
    pub fn with_rendering(mut self, rendering: Rendering) -> ConsoleApp {
        self.rendering = Some(rendering);
        self
    }

    /// Record frame times (and a screenshot) and close after a while: see [`FrameRecorder`].
    pub fn with_frame_recorder(mut self, recorder: FrameRecorder) -> ConsoleApp {
        self.frames = Some(recorder);
        self
    }

    pub fn settings(&self) -> &ConsoleSettings {
        &self.settings
    }

    pub fn director(&self) -> &Director {
        &self.director
    }

    /// The preview's timeline: where it is, and whether it plays.
    pub fn timeline(&self) -> Timeline {
        self.timeline
    }

    /// What the drone-camera view shows now (`None`: no camera known yet).
    pub fn current_drone_view(&self) -> Option<DroneView> {
        let snapshot = self.director.snapshot();
        let scrubbed = snapshot
            .preview
            .as_ref()
            .and_then(|p| sample_at(&p.plan.trajectory, self.timeline.t_s));
        self.drone_view(&snapshot, scrubbed.as_ref())
    }

    fn drone_view(
        &self,
        snapshot: &Snapshot,
        scrubbed: Option<&TrajectorySample>,
    ) -> Option<DroneView> {
        drone_view::of(
            snapshot,
            scrubbed,
            &self.timeline,
            self.settings.takeoff_height_m,
            self.director.profile().geofence.min_altitude_m,
        )
    }

    /// One frame.
    pub fn show(&mut self, ui: &mut Ui) {
        let started = std::time::Instant::now();
        let keys = keys::read(ui.ctx());
        if keys.abort {
            self.abort();
        }
        let snapshot = self.director.snapshot();
        if let Some(index) = keys.shot
            && snapshot.shots.get(index).is_some_and(|s| s.pose.is_ok())
        {
            self.director.preview(index);
        }
        if let Some(index) = self.autoplay
            && snapshot.flight == FlightState::Idle
            && snapshot.shots.get(index).is_some_and(|s| s.pose.is_ok())
        {
            self.director.preview(index);
            self.autoplay = None;
            self.play_next_preview = true;
        }
        if keys.fly && snapshot.preview.is_some() {
            self.director.fly();
        }
        if keys.live {
            self.director.set_live(!snapshot.live.enabled);
        }
        let style = ui.style().clone();
        Panel::top("status")
            .frame(bare(Frame::side_top_panel(&style)))
            .show(ui, |ui| self.top_bar(ui, &snapshot));
        Panel::left("shots")
            .frame(bare(Frame::side_top_panel(&style)))
            .resizable(true)
            .show(ui, |ui| self.shot_panel(ui, &snapshot));
        Panel::bottom("log")
            .frame(bare(Frame::side_top_panel(&style)))
            .show(ui, |ui| log(ui, &snapshot));
        let scrubbed = match &snapshot.preview {
            Some(p) => {
                let timing = &p.plan.trajectory.timing;
                let key = (p.label.clone(), timing.duration_s);
                if self.timeline_of.as_ref() != Some(&key) {
                    self.plots = PreviewPlots::of(p, self.director.profile());
                    self.timeline = Timeline {
                        playing: std::mem::take(&mut self.play_next_preview),
                        ..Timeline::default()
                    };
                    self.timeline_of = Some(key);
                }
                let dt = f64::from(ui.input(|i| i.stable_dt)).min(0.1);
                preview::advance(&mut self.timeline, timing.duration_s, dt);
                // While the move flies, the timeline shows its progress.
                if let FlightState::Flying { sent, .. } = &snapshot.flight {
                    self.timeline.playing = false;
                    self.timeline.t_s =
                        (*sent as f64 / p.plan.trajectory.rate_hz).min(timing.duration_s);
                }
                Panel::bottom("preview")
                    .frame(bare(Frame::side_top_panel(&style)))
                    .resizable(true)
                    .show(ui, |ui| {
                        preview::show(ui, timing.duration_s, &self.plots, &mut self.timeline)
                    });
                sample_at(&p.plan.trajectory, self.timeline.t_s)
            }
            None => None,
        };
        if self.settings.show_map {
            Panel::right("map")
                .frame(bare(Frame::side_top_panel(&style)))
                .resizable(true)
                .default_size(380.0)
                .show(ui, |ui| {
                    map::draw(ui, &snapshot, scrubbed.as_ref(), self.director.profile())
                });
        }
        CentralPanel::default()
            .frame(bare(Frame::central_panel(&style)))
            .show(ui, |ui| self.viewport(ui, &snapshot, scrubbed.as_ref()));
        self.confirmation(ui);
        self.toasts.show(ui.ctx(), &snapshot);
        if let Some(frames) = &mut self.frames {
            let previewed = match &snapshot.preview {
                Some(p) => self.timeline.t_s >= 0.4 * p.plan.trajectory.timing.duration_s,
                None => false,
            };
            // Ready for the screenshot: no preview asked for, or the asked one well under way.
            let asked = self.autoplay.is_some() || self.play_next_preview;
            frames.set_ready(!asked && (previewed || self.timeline_of.is_none()));
            frames.ui_time(started.elapsed().as_secs_f64());
            frames.frame(ui.ctx());
            ui.ctx().request_repaint();
        } else if self.timeline.playing {
            // A playing preview is an animation: drawn at the display's rate, each frame's
            // `stable_dt` the time since the last one. (Drawn every REFRESH instead, egui would
            // take each frame for one display interval and play the preview slower.)
            ui.ctx().request_repaint();
        } else {
            ui.ctx().request_repaint_after(REFRESH);
        }
    }

    /// The 3D viewport: the drone camera's view (see [`drone_view::of`]), or the orbit
    /// camera.
    fn viewport(&mut self, ui: &mut Ui, snapshot: &Snapshot, scrubbed: Option<&TrajectorySample>) {
        let view = self.drone_view(snapshot, scrubbed);
        ui.horizontal(|ui| {
            view3d::controls(ui, &mut self.settings.view);
            ui.checkbox(&mut self.settings.show_map, "Map");
        });
        let drone_mode = self.settings.view.mode != view3d::ViewMode::Orbit;
        if let Some(ViewSource::AfterTakeOff { height_m }) = view.as_ref().map(|v| v.source)
            && drone_mode
        {
            ui.label(
                RichText::new(format!(
                    "On the ground: the view from the {height_m:.1} m take-off height, not live"
                ))
                .color(NOTE),
            );
        }
        let virtual_pose = scrubbed.map(TrajectorySample::pose);
        let camera = view.as_ref().map(|v| &v.camera);
        let planned: Vec<Vec3> = snapshot.preview.as_ref().map_or_else(Vec::new, |p| {
            p.plan
                .trajectory
                .samples
                .iter()
                .map(|s| s.look_from_m)
                .collect()
        });
        let input = view3d::ViewInput {
            scene: &snapshot.scene,
            camera,
            target: snapshot.preview.as_ref().and_then(|p| p.target.as_ref()),
            planned_m: &planned,
            flown_m: &snapshot.flown_m,
            drone: snapshot.camera.as_ref(),
            virtual_camera: virtual_pose.as_ref(),
            geofence: Some(&self.director.profile().geofence),
        };
        view3d::show(ui, &input, &mut self.settings.view);
    }

    fn move_pace(&self) -> MovePace {
        if self.reposition {
            MovePace::Repositioning
        } else {
            MovePace::Filmed
        }
    }

    fn abort(&mut self) {
        self.pending = None;
        self.director.abort();
    }

    fn top_bar(&mut self, ui: &mut Ui, snapshot: &Snapshot) {
        ui.horizontal(|ui| {
            let abort = Button::new(RichText::new("ABORT / HOLD  (Space)").size(22.0).strong())
                .fill(ABORT_RED)
                .min_size(egui::vec2(260.0, 44.0));
            if ui.add(abort).clicked() {
                self.abort();
            }
            ui.separator();
            ui.label(RichText::new(flight_text(&snapshot.flight)).strong());
            if let Some(view) = &snapshot.live.view {
                framing_meter::indicator(ui, view);
            }
        });
        ui.horizontal_wrapped(|ui| status::vehicle(ui, &self.director));
        ui.horizontal_wrapped(|ui| status::trackers(ui, &self.director));
    }

    fn shot_panel(&mut self, ui: &mut Ui, snapshot: &Snapshot) {
        ui.heading("Shots");
        for (i, option) in snapshot.shots.iter().enumerate() {
            let label = match keys::shot_key(i) {
                Some(_) => format!("{}  {}", i + 1, option.label),
                None => option.label.clone(),
            };
            let response = ui.add_enabled(option.pose.is_ok(), Button::new(label));
            let response = match &option.pose {
                Err(why) => response.on_disabled_hover_text(why),
                Ok(_) => response,
            };
            if response.clicked() {
                self.director.preview(i);
            }
        }
        ui.separator();
        if let Some(preview) = &snapshot.preview {
            let timing = &preview.plan.trajectory.timing;
            ui.label(RichText::new(format!("Preview: {}", preview.label)).strong());
            ui.label(match preview.pace {
                MovePace::Filmed => format!("filmed: {:.1} s", timing.duration_s),
                MovePace::Repositioning => {
                    format!("repositioning (not filmed): {:.1} s", timing.duration_s)
                }
            });
            ui.label(format!(
                "binding: {}",
                timing.binding_limit.map_or("none", |l| l.as_str())
            ));
            ui.label(format!(
                "clearance {:.2} m",
                preview.plan.blend.min_clearance_m
            ));
            if ui.button("Fly  (Enter)").clicked() {
                self.director.fly();
            }
        } else {
            ui.label("Pick a shot to preview the move.");
        }
        let mut live = snapshot.live.enabled;
        let toggle = ui.checkbox(&mut live, "Live shots  (L)").on_hover_text(
            "on: when a move arrives its shot stays live, the camera keeping the composition as \
             the subjects move (safely: it backs away from anyone who comes at it, and holds \
             where it cannot); moves are then planned from the moving camera. Off: a live shot \
             is locked (its pose held, the safety still on) and moves end at rest",
        );
        if toggle.changed() {
            self.director.set_live(live);
        }
        framing_meter::show(ui, &snapshot.live);
        if self.director.simulates_trackers() {
            self.script_control(ui);
        }
        let pace = egui::Slider::new(&mut self.settings.pace_factor, 1.0..=3.0)
            .text("pace (x shortest)")
            .fixed_decimals(2);
        if ui.add(pace).changed() {
            self.director.set_pace(self.settings.pace_factor);
        }
        let reposition = ui
            .checkbox(&mut self.reposition, "Reposition (not filmed)")
            .on_hover_text(
                "time the next previews by the vehicle's and gimbal's own turn rates, not the \
                 cinematic ones: for getting into position; the spheres, the link-loss rule and \
                 the geofence hold as for any move",
            );
        if reposition.changed() {
            self.director.set_move_pace(self.move_pace());
        }
        ui.separator();
        ui.add(
            egui::Slider::new(&mut self.settings.takeoff_height_m, 1.0..=20.0)
                .text("take-off height (m)"),
        );
        if ui.button("Take off…").clicked() {
            self.pending = Some(Pending::TakeOff);
        }
        if ui.button("Land…").clicked() {
            self.pending = Some(Pending::Land);
        }
        if ui.button("Return to launch…").clicked() {
            self.pending = Some(Pending::ReturnToLaunch);
        }
        ui.separator();
        self.connection(ui, snapshot);
    }

    /// The simulator's scene scripts: the subjects walk, jog, circle, come at the camera.
    fn script_control(&mut self, ui: &mut Ui) {
        ui.horizontal(|ui| {
            egui::ComboBox::from_label("Scene script")
                .selected_text(self.script.to_string())
                .show_ui(ui, |ui| {
                    for script in SceneScript::ALL {
                        ui.selectable_value(&mut self.script, script, script.to_string())
                            .on_hover_text(script.describe());
                    }
                });
            if ui
                .button("Play script")
                .on_hover_text("the simulated subjects move as the script says, from now on")
                .clicked()
            {
                // A script that cannot play is a warning of the director's.
                let _ = self.director.play_script(self.script);
            }
        });
    }

    /// The endpoints: a field configuration and a vehicle connection string (empty: the
    /// built-in simulator's part), connected to only on the director's click, never while a
    /// transition streams.
    fn connection(&mut self, ui: &mut Ui, snapshot: &Snapshot) {
        let now = if self.connected.is_simulated() {
            "simulator".to_string()
        } else {
            [&self.connected.field_config, &self.connected.vehicle]
                .iter()
                .filter(|s| !s.trim().is_empty())
                .map(|s| s.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        };
        egui::CollapsingHeader::new(format!("Connection: {now}")).show(ui, |ui| {
            let e = &mut self.settings.endpoints;
            ui.label("Field configuration (trackers, base):");
            ui.add(egui::TextEdit::singleline(&mut e.field_config).hint_text("simulated trackers"));
            ui.label("Vehicle:");
            ui.add(
                egui::TextEdit::singleline(&mut e.vehicle)
                    .hint_text("simulated Solo (udpin:0.0.0.0:14550, tcpout:127.0.0.1:5760)"),
            );
            let idle = matches!(
                snapshot.flight,
                FlightState::Idle | FlightState::Starting | FlightState::Holding { .. }
            );
            let can = self.reconnect.is_some() && idle;
            let button = ui.add_enabled(can, Button::new("Connect"));
            let button = if self.reconnect.is_none() {
                button.on_disabled_hover_text("this console was started without a configuration")
            } else {
                button.on_disabled_hover_text("not while the vehicle is busy")
            };
            if button.clicked() {
                self.reconnect();
            }
            if let Some(e) = &self.connect_error {
                ui.colored_label(ABORT_RED, e);
            }
            if let Some(r) = &self.rendering {
                ui.label(format!("Rendering: {}", r.describe()));
            }
        });
    }

    fn reconnect(&mut self) {
        let Some(config) = self.reconnect.clone() else {
            return;
        };
        match crate::console::connect(config, &self.settings.endpoints) {
            Ok(director) => {
                self.director = director;
                self.connected = self.settings.endpoints.clone();
                self.director.set_pace(self.settings.pace_factor);
                self.director.set_move_pace(self.move_pace());
                self.connect_error = None;
                self.timeline_of = None;
            }
            Err(e) => self.connect_error = Some(e),
        }
    }

    /// The confirmation for take-off, landing and return to launch.
    fn confirmation(&mut self, ui: &mut Ui) {
        let Some(pending) = self.pending else {
            return;
        };
        let mut decided = None;
        egui::Window::new("Confirm")
            .collapsible(false)
            .resizable(false)
            .show(ui.ctx(), |ui| {
                let question = match pending {
                    Pending::TakeOff => format!(
                        "Arm and take off to {:.1} m in GUIDED?",
                        self.settings.takeoff_height_m
                    ),
                    other => format!("{} now?", capitalised(other.what())),
                };
                ui.label(question);
                ui.horizontal(|ui| {
                    if ui.button(format!("Confirm {}", pending.what())).clicked() {
                        decided = Some(true);
                    }
                    if ui.button("Cancel").clicked() {
                        decided = Some(false);
                    }
                });
            });
        match decided {
            Some(true) => {
                match pending {
                    Pending::TakeOff => self.director.take_off(self.settings.takeoff_height_m),
                    Pending::Land => self.director.land(),
                    Pending::ReturnToLaunch => self.director.return_to_launch(),
                }
                self.pending = None;
            }
            Some(false) => self.pending = None,
            None => {}
        }
    }
}

impl eframe::App for ConsoleApp {
    fn ui(&mut self, ui: &mut Ui, _frame: &mut eframe::Frame) {
        self.show(ui);
    }

    /// The panels' colour, cleared by the GPU, so that no panel fills its area (see [`bare`]).
    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        visuals.panel_fill.to_normalized_gamma_f32()
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        self.settings.save(storage);
    }
}

/// A panel frame without its fill: the window is cleared to the panels' colour instead. On a
/// software rasteriser every filled pixel costs (Mesa's llvmpipe fills about 25 Mpx/s here, so a
/// full-window fill at 1280x720 takes 35 ms), and the panels would otherwise fill the window
/// once more.
fn bare(frame: Frame) -> Frame {
    frame.fill(Color32::TRANSPARENT)
}

/// The sample of `trajectory` at or just before `t_s`.
fn sample_at(
    trajectory: &crate::core::timing::TimedTrajectory,
    t_s: f64,
) -> Option<TrajectorySample> {
    let k = (t_s * trajectory.rate_hz).floor().max(0.0) as usize;
    trajectory
        .samples
        .get(k.min(trajectory.samples.len().saturating_sub(1)))
        .cloned()
}

fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map(|f| f.to_uppercase().collect::<String>() + c.as_str())
        .unwrap_or_default()
}

/// The flight state in words.
pub fn flight_text(flight: &FlightState) -> String {
    match flight {
        FlightState::Starting => "connecting".into(),
        FlightState::Idle => "ready".into(),
        FlightState::Planning { label } => format!("planning {label}"),
        FlightState::Flying {
            label,
            sent,
            planned,
            tracking_error_m,
        } => format!(
            "flying {label}: {}{}",
            if *planned == 0 {
                format!("{sent} setpoints")
            } else {
                format!("{sent}/{planned}")
            },
            tracking_error_m.map_or(String::new(), |e| format!(", tracking error {e:.2} m"))
        ),
        FlightState::Holding { confirmed_ms: None } => {
            "HOLD: BRAKE sent, waiting for the vehicle".into()
        }
        FlightState::Holding {
            confirmed_ms: Some(ms),
        } => format!("HOLDING (BRAKE confirmed in {ms:.0} ms)"),
        FlightState::Acting { what } => format!("{what}…"),
    }
}

fn log(ui: &mut Ui, snapshot: &Snapshot) {
    egui::ScrollArea::vertical()
        .max_height(90.0)
        .stick_to_bottom(true)
        .show(ui, |ui| {
            for line in &snapshot.log {
                ui.label(line);
            }
        });
}

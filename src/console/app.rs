//! [`ConsoleApp`]: one frame of the console. It reads the director's latest snapshot, turns
//! keys and clicks into director commands, and never waits for the director.

use std::time::Duration;

use egui::{Button, CentralPanel, Color32, Panel, RichText, Ui};

use crate::console::preview::{self, Timeline};
use crate::console::{keys, map, status};
use crate::director::{Director, FlightState, Snapshot};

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
    takeoff_height_m: f64,
    timeline: Timeline,
    /// Which preview the timeline belongs to (its label and duration).
    timeline_of: Option<(String, f64)>,
}

/// How often the console redraws to show the director's latest state.
const REFRESH: Duration = Duration::from_millis(50);
const ABORT_RED: Color32 = Color32::from_rgb(200, 40, 30);

impl ConsoleApp {
    pub fn new(director: Director) -> ConsoleApp {
        ConsoleApp {
            director,
            pending: None,
            takeoff_height_m: 3.0,
            timeline: Timeline::default(),
            timeline_of: None,
        }
    }

    pub fn director(&self) -> &Director {
        &self.director
    }

    /// One frame.
    pub fn show(&mut self, ui: &mut Ui) {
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
        if keys.fly && snapshot.preview.is_some() {
            self.director.fly();
        }
        Panel::top("status").show(ui, |ui| self.top_bar(ui, &snapshot));
        Panel::left("shots").show(ui, |ui| self.shot_panel(ui, &snapshot));
        Panel::bottom("log").show(ui, |ui| log(ui, &snapshot));
        let scrubbed = match &snapshot.preview {
            Some(p) => {
                let timing = &p.plan.trajectory.timing;
                let key = (p.label.clone(), timing.duration_s);
                if self.timeline_of.as_ref() != Some(&key) {
                    self.timeline = Timeline::default();
                    self.timeline_of = Some(key);
                }
                let dt = f64::from(ui.input(|i| i.stable_dt)).min(0.1);
                preview::advance(&mut self.timeline, timing.duration_s, dt);
                let profile = self.director.profile().clone();
                Panel::bottom("preview")
                    .show(ui, |ui| preview::show(ui, p, &mut self.timeline, &profile));
                sample_at(&p.plan.trajectory, self.timeline.t_s)
            }
            None => None,
        };
        CentralPanel::default().show(ui, |ui| map::draw(ui, &snapshot, scrubbed.as_ref()));
        self.confirmation(ui);
        ui.ctx().request_repaint_after(REFRESH);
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
            ui.label(format!("{:.1} s", timing.duration_s));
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
        ui.separator();
        ui.add(
            egui::Slider::new(&mut self.takeoff_height_m, 1.0..=20.0).text("take-off height (m)"),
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
                        self.takeoff_height_m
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
                    Pending::TakeOff => self.director.take_off(self.takeoff_height_m),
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
}

/// The sample of `trajectory` at or just before `t_s`.
fn sample_at(
    trajectory: &crate::core::timing::TimedTrajectory,
    t_s: f64,
) -> Option<crate::core::timing::TrajectorySample> {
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
            "flying {label}: {sent}/{planned}{}",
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

//! The console's own measurement of itself (`cinepilot console --measure-frames S`): frame
//! intervals and per-frame UI time over `S` seconds after a warm-up, redrawing continuously, with
//! an optional screenshot of the window (`--screenshot FILE`); then it closes the window and
//! prints a summary. This is how the README's frame rate and screenshot are made.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use egui::{Context, ViewportCommand};

/// Frames before measuring starts, seconds (the field connects, shaders compile).
const WARM_UP_S: f64 = 4.0;
/// The longest a screenshot waits for the console to be ready after the warm-up, seconds.
const SCREENSHOT_WAIT_S: f64 = 30.0;

/// What the recorder measured.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameSummary {
    pub frames: usize,
    pub fps: f64,
    pub interval_p50_ms: f64,
    pub interval_p99_ms: f64,
    pub interval_max_ms: f64,
    /// The console's own work per frame (before egui tessellates and the GPU renders).
    pub ui_p50_ms: f64,
    pub ui_p99_ms: f64,
}

impl std::fmt::Display for FrameSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} frames, {:.1} fps; frame interval p50 {:.2} ms, p99 {:.2} ms, max {:.2} ms; \
             console work per frame p50 {:.2} ms, p99 {:.2} ms",
            self.frames,
            self.fps,
            self.interval_p50_ms,
            self.interval_p99_ms,
            self.interval_max_ms,
            self.ui_p50_ms,
            self.ui_p99_ms
        )
    }
}

/// Records frame times for a while, then closes the window.
#[derive(Debug)]
pub struct FrameRecorder {
    measure_s: f64,
    screenshot: Option<PathBuf>,
    started: Instant,
    last: Option<Instant>,
    intervals_s: Vec<f64>,
    ui_s: Vec<f64>,
    screenshot_asked: bool,
    shot: Arc<std::sync::Mutex<Option<Arc<egui::ColorImage>>>>,
    /// Whether the console shows what the screenshot should (see [`FrameRecorder::set_ready`]).
    ready: bool,
    done: bool,
    result: SummarySlot,
}

/// Where the recorder leaves its summary (or why it has none) when it closes the window.
pub type SummarySlot = Arc<std::sync::Mutex<Option<Result<FrameSummary, String>>>>;

impl FrameRecorder {
    /// Measure for `measure_s` seconds after the warm-up; save a screenshot to `screenshot` at
    /// the end of the warm-up. The summary lands in the returned slot when the window closes.
    pub fn new(measure_s: f64, screenshot: Option<PathBuf>) -> (FrameRecorder, SummarySlot) {
        let result = Arc::new(std::sync::Mutex::new(None));
        (
            FrameRecorder {
                measure_s,
                screenshot,
                started: Instant::now(),
                last: None,
                intervals_s: Vec::new(),
                ui_s: Vec::new(),
                screenshot_asked: false,
                shot: Arc::default(),
                ready: true,
                done: false,
                result: result.clone(),
            },
            result,
        )
    }

    /// The console's own work in the frame just built (layout, plots, draw lists), seconds.
    pub fn ui_time(&mut self, seconds: f64) {
        if self
            .last
            .is_some_and(|_| self.started.elapsed().as_secs_f64() >= WARM_UP_S)
        {
            self.ui_s.push(seconds);
        }
    }

    /// Hold the screenshot back until the console shows what it should (a preview playing).
    pub fn set_ready(&mut self, ready: bool) {
        self.ready = ready;
    }

    /// Call once per frame.
    pub fn frame(&mut self, ctx: &Context) {
        if self.done {
            return;
        }
        let now = Instant::now();
        let elapsed_s = now.duration_since(self.started).as_secs_f64();
        if elapsed_s >= WARM_UP_S
            && let Some(last) = self.last
        {
            self.intervals_s
                .push(now.duration_since(last).as_secs_f64());
        }
        self.last = Some(now);
        if let Some(path) = self.screenshot.clone() {
            let waited_enough = elapsed_s >= WARM_UP_S + SCREENSHOT_WAIT_S;
            if !self.screenshot_asked && elapsed_s >= WARM_UP_S && (self.ready || waited_enough) {
                let slot = self.shot.clone();
                ctx.request_screenshot(move |image| {
                    *slot.lock().unwrap_or_else(|e| e.into_inner()) = Some(image);
                });
                self.screenshot_asked = true;
            }
            let image = self.shot.lock().unwrap_or_else(|e| e.into_inner()).take();
            if let Some(image) = image {
                if let Err(e) = save_png(&path, &image) {
                    self.finish(ctx, Err(e));
                    return;
                }
                eprintln!("console: screenshot saved to {}", path.display());
                self.screenshot = None;
            }
        }
        if elapsed_s >= WARM_UP_S + self.measure_s && self.screenshot.is_none() {
            let mut summary = summarise(&self.intervals_s);
            let ui = sorted(&self.ui_s);
            summary.ui_p50_ms = percentile_ms(&ui, 0.5);
            summary.ui_p99_ms = percentile_ms(&ui, 0.99);
            self.finish(ctx, Ok(summary));
        }
    }

    fn finish(&mut self, ctx: &Context, result: Result<FrameSummary, String>) {
        self.done = true;
        *self.result.lock().unwrap_or_else(|e| e.into_inner()) = Some(result);
        ctx.send_viewport_cmd(ViewportCommand::Close);
    }
}

/// Frame-rate figures of a run of frame intervals.
pub fn summarise(intervals_s: &[f64]) -> FrameSummary {
    let sorted = sorted(intervals_s);
    let total_s: f64 = sorted.iter().sum();
    FrameSummary {
        frames: sorted.len(),
        fps: sorted.len() as f64 / total_s,
        interval_p50_ms: percentile_ms(&sorted, 0.5),
        interval_p99_ms: percentile_ms(&sorted, 0.99),
        interval_max_ms: sorted.last().map_or(f64::NAN, |s| s * 1e3),
        ui_p50_ms: f64::NAN,
        ui_p99_ms: f64::NAN,
    }
}

fn sorted(seconds: &[f64]) -> Vec<f64> {
    let mut v = seconds.to_vec();
    v.sort_by(f64::total_cmp);
    v
}

/// The `q` quantile (nearest rank) of sorted seconds, in milliseconds; NaN when empty.
fn percentile_ms(sorted_s: &[f64], q: f64) -> f64 {
    sorted_s
        .get(((sorted_s.len() as f64 - 1.0) * q).round() as usize)
        .map_or(f64::NAN, |s| s * 1e3)
}

fn save_png(path: &std::path::Path, image: &egui::ColorImage) -> Result<(), String> {
    let [w, h] = image.size;
    let bytes: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_array()).collect();
    image::save_buffer(path, &bytes, w as u32, h as u32, image::ColorType::Rgba8)
        .map_err(|e| format!("{}: cannot save the screenshot: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sixty_hertz_intervals_summarise_as_sixty_fps() {
        let mut intervals = vec![1.0 / 60.0; 99];
        intervals.push(0.05);
        let s = summarise(&intervals);
        assert_eq!(s.frames, 100);
        assert!((s.interval_p50_ms - 16.667).abs() < 0.01);
        assert!((s.interval_max_ms - 50.0).abs() < 1e-9);
        assert!(s.fps > 55.0 && s.fps < 60.0, "{}", s.fps);
    }
}

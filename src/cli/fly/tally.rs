//! What `fly` adds up over its transitions, and the summary line of DESIGN section 7 it ends
//! with (normative: `{"summary": {"transitions", "tracking_rms_m", "tracking_max_m",
//! "min_clearance_m", "stream_jitter_p99_ms", "abort_confirm_ms"}}`, and with `--live` DESIGN
//! section 10's `"framing_rms"` and `"framing_p95"`).

use serde_json::{Value, json};

use crate::core::framing::FramingSummary;
use crate::link::StreamReport;

#[derive(Debug)]
pub struct Tally {
    pub transitions: usize,
    squared_m2: f64,
    compared: usize,
    worst_m: f64,
    jitter_p99_ms: f64,
    /// The least clearance to a filmed subject's true sphere seen while flying.
    pub min_clearance_m: f64,
    /// The time to the BRAKE confirmation, where a hold ended the flight.
    pub abort_confirm_ms: Option<f64>,
    /// Every live tick's framing error (frame widths), where a shot was live (`--live`).
    framing: Option<Vec<f64>>,
}

impl Default for Tally {
    fn default() -> Self {
        Self {
            transitions: 0,
            squared_m2: 0.0,
            compared: 0,
            worst_m: 0.0,
            jitter_p99_ms: 0.0,
            min_clearance_m: f64::INFINITY,
            abort_confirm_ms: None,
            framing: None,
        }
    }
}

impl Tally {
    /// One transition's stream has ended.
    pub fn add(&mut self, report: &StreamReport) {
        self.transitions += 1;
        self.squared_m2 += report.tracking_rms_m.powi(2) * report.compared as f64;
        self.compared += report.compared;
        self.worst_m = self.worst_m.max(report.tracking_max_m);
        self.jitter_p99_ms = self.jitter_p99_ms.max(report.jitter_p99_ms);
    }

    /// A live segment's framing errors (tracked positions), frame widths.
    pub fn add_framing(&mut self, errors: &[f64]) {
        self.framing
            .get_or_insert_with(Vec::new)
            .extend_from_slice(errors);
    }

    /// Whether a live segment was flown: the summary then carries the framing fields.
    pub fn expect_framing(&mut self) {
        self.framing.get_or_insert_with(Vec::new);
    }

    /// The summary line; with a live segment it adds `"framing_rms"` and `"framing_p95"` (DESIGN
    /// section 10: over the live segments, null where no tick was measured).
    pub fn summary(&self) -> Value {
        let rms = if self.compared > 0 {
            (self.squared_m2 / self.compared as f64).sqrt()
        } else {
            0.0
        };
        let clearance = if self.min_clearance_m.is_finite() {
            self.min_clearance_m
        } else {
            0.0
        };
        let mut summary = json!({"transitions": self.transitions, "tracking_rms_m": rms,
                           "tracking_max_m": self.worst_m,
                           "min_clearance_m": clearance,
                           "stream_jitter_p99_ms": self.jitter_p99_ms,
                           "abort_confirm_ms": self.abort_confirm_ms});
        if let Some(errors) = &self.framing {
            let framing = FramingSummary::of(errors);
            summary["framing_rms"] = json!(framing.map(|f| f.rms));
            summary["framing_p95"] = json!(framing.map(|f| f.p95));
        }
        json!({ "summary": summary })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rms_is_over_every_comparison_and_the_worst_and_p99_are_maxima() {
        let mut tally = Tally::default();
        for (rms, compared, max, p99) in [(0.1, 10, 0.3, 0.5), (0.2, 30, 0.2, 0.9)] {
            tally.add(&StreamReport {
                tracking_rms_m: rms,
                compared,
                tracking_max_m: max,
                jitter_p99_ms: p99,
                ..StreamReport::default()
            });
        }
        let s = &tally.summary()["summary"];
        assert_eq!(s["transitions"], 2);
        let expected = ((0.01 * 10.0 + 0.04 * 30.0) / 40.0f64).sqrt();
        assert!((s["tracking_rms_m"].as_f64().unwrap() - expected).abs() < 1e-12);
        assert_eq!(s["tracking_max_m"], 0.3);
        assert_eq!(s["stream_jitter_p99_ms"], 0.9);
        assert_eq!(s["min_clearance_m"], 0.0);
        assert!(s["abort_confirm_ms"].is_null());
    }
}

//! The live report's tables: report.md (also printed), one row per script and shot type, and
//! each run's time series as CSV (one row per live tick; a field the tick could not measure,
//! before the vehicle reported its camera, is empty).

use std::fmt::Write;

use super::measure::YAW_REVERSAL_RAD_S;
use super::{LiveReport, Run};

/// `v` as a percentage with one decimal, or a dash where it is not a number.
fn pct(v: f64) -> String {
    if v.is_finite() {
        format!("{:.1}%", 100.0 * v)
    } else {
        "-".into()
    }
}

fn fixed(v: f64, decimals: usize) -> String {
    if v.is_finite() {
        format!("{v:.decimals$}")
    } else {
        "-".into()
    }
}

/// The table's header and its alignment row.
pub const HEADER: &str = "| script | shot | ticks | framing RMS | framing p95 | framing max \
| size RMS | size max | min clearance (m) | peak jerk (m/s^3) | yaw-rate reversals \
| step p50 (us) | step p99 (us) | stopped |\n\
|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";

/// One row of the table.
pub fn row(run: &Run) -> String {
    let s = &run.summary;
    let (rms, p95, max) = s
        .framing
        .map_or((f64::NAN, f64::NAN, f64::NAN), |f| (f.rms, f.p95, f.max));
    format!(
        "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
        run.script.as_str(),
        run.shot.as_str(),
        s.ticks,
        pct(rms),
        pct(p95),
        pct(max),
        pct(s.size_rms),
        pct(s.size_max),
        fixed(s.min_clearance_m, 2),
        fixed(s.peak_jerk_m_s3, 2),
        s.yaw_reversals,
        fixed(s.step_p50_us, 0),
        fixed(s.step_p99_us, 0),
        run.stopped.as_deref().unwrap_or("-"),
    )
}

/// report.md: what was flown, how it is measured, and the table.
pub fn markdown(report: &LiveReport) -> String {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Live shots on scripted motion\n\n\
         The simulated Solo over MAVLink and simulated RTK trackers over SBP, on 127.0.0.1 \
         (`fly --takeoff 3 --reposition --to SHOT --live --script SCRIPT`), scene `{}`, seed {}. \
         Framing error (DESIGN section 10) in frame widths, from the vehicle's reported \
         position, yaw and gimbal pitch against the subjects' true positions; size: heads below \
         the eye line seen from the reported camera against the shot's own where the subjects \
         truly are (ratio less one); clearance: to the true spheres from the reported position; \
         jerk and yaw rate: the commanded setpoints' (a reversal is a sign change of the yaw \
         rate beyond {:.0} deg/s); step: the wall time of one `LiveController::step`.\n",
        report.scene,
        report.seed,
        YAW_REVERSAL_RAD_S.to_degrees()
    );
    md.push_str(HEADER);
    for run in &report.runs {
        md.push_str(&row(run));
    }
    md
}

/// The CSV columns of a run.
pub const CSV_HEADER: &str = "t_s,status,framing_error,heads,target_heads,size_error,\
clearance_m,jerk_m_s3,yaw_rate_rad_s,step_us,vehicle_x_m,vehicle_y_m,vehicle_z_m,yaw_rad,\
gimbal_pitch_rad,a_x_m,a_y_m,a_z_m,b_x_m,b_y_m,b_z_m,commanded_yaw_rad,commanded_pitch_rad,\
framed,target_x,target_y,fov_rad";

fn opt(v: Option<f64>) -> String {
    v.map_or_else(String::new, |v| format!("{v:.6}"))
}

/// A run's time series, one row per tick.
pub fn run_csv(run: &Run) -> String {
    let mut csv = String::from(CSV_HEADER);
    csv.push('\n');
    for (m, t) in run.measures.iter().zip(&run.ticks) {
        let camera = t.camera.as_ref();
        let _ = write!(
            csv,
            "{:.3},{},{},{},{:.4},{},{},{:.4},{:.5},{:.1},{},{},{},{},{}",
            m.t_s,
            m.status,
            opt(m.framing_error),
            opt(m.heads),
            m.target_heads,
            opt(m.size_error),
            opt(m.clearance_m),
            m.jerk_m_s3,
            m.yaw_rate_rad_s,
            m.step_us,
            opt(camera.map(|c| c.position_m.x)),
            opt(camera.map(|c| c.position_m.y)),
            opt(camera.map(|c| c.position_m.z)),
            opt(camera.map(|c| c.yaw_rad)),
            opt(camera.map(|c| c.gimbal_pitch_rad)),
        );
        for k in 0..2 {
            let p = t.truth.get(k).map(|s| s.position_m);
            for axis in 0..3 {
                let _ = write!(csv, ",{}", opt(p.map(|p| p[axis])));
            }
        }
        // The framing the tick aimed for: the framed subject (`a`, `b`, or `mid` for the
        // midpoint), its place on the frame and the lens.
        let framed = t.framed.map_or("mid", |p| if p == 0 { "a" } else { "b" });
        let _ = write!(
            csv,
            ",{:.6},{:.6},{framed},{:.5},{:.5},{:.6}",
            t.commanded.yaw_rad,
            t.commanded.gimbal_pitch_rad,
            t.framing.target_x,
            t.framing.target_y,
            t.framing.fov_rad
        );
        csv.push('\n');
    }
    csv
}

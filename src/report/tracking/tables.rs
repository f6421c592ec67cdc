//! The report's text: the markdown of `report.md` (also printed to stdout) and the CSV files.
//!
//! Owns the layout and the number formats: metres with four decimals below a metre, frame
//! widths with four decimals, ratios ours / paper with two. CSV fields are plain numbers (no
//! units in the cells; the header names them) and empty where a value does not exist.

use std::fmt::Write;

use super::screen::{ScreenExperiment, ScreenSummary};
use super::stats::Summary;
use super::table1::{LOOP_RADIUS_M, SETTLE_S, Table1Row};
use super::{Profile, TrackingReport};
use crate::core::shots::ShotType;

fn metres(v: f64) -> String {
    if v.is_nan() {
        "-".into()
    } else if v.abs() < 1.0 {
        format!("{v:.4}")
    } else {
        format!("{v:.3}")
    }
}

fn ratio(ours: f64, paper: f64) -> String {
    format!("{:.2}", ours / paper)
}

fn widths(v: f64) -> String {
    if v.is_nan() {
        "-".into()
    } else {
        format!("{v:.4}")
    }
}

fn row_of(rows: &[Table1Row], profile: Profile) -> Option<&Table1Row> {
    rows.iter().find(|r| r.profile == profile)
}

/// Table 1, ours against the paper's.
pub fn table1_markdown(rows: &[Table1Row]) -> String {
    let mut s = String::new();
    s.push_str(
        "| | RTK ours | RTK paper | ratio | Conventional ours | Conventional paper | ratio |\n\
         |---|---:|---:|---:|---:|---:|---:|\n",
    );
    type Metric = fn(&Table1Row) -> (f64, f64);
    let metrics: [(&str, Metric); 4] = [
        ("North-east CEP95 (m)", |r| {
            (r.cep95_m, r.profile.paper().cep95_m)
        }),
        ("Altitude std. dev. (m)", |r| {
            (r.altitude_std_m, r.profile.paper().altitude_std_m)
        }),
        ("Distance error after loop closure (m)", |r| {
            (r.loop_closure_m(), r.profile.paper().loop_closure_m)
        }),
        ("  its north-east part (m)", |r| {
            (
                r.loop_closure_horizontal_m(),
                r.profile.paper().loop_closure_m,
            )
        }),
    ];
    for (name, metric) in metrics {
        let _ = write!(s, "| {name} |");
        for profile in Profile::BOTH {
            match row_of(rows, profile) {
                Some(r) => {
                    let (ours, paper) = metric(r);
                    let _ = write!(
                        s,
                        " {} | {} | {} |",
                        metres(ours),
                        metres(paper),
                        ratio(ours, paper)
                    );
                }
                None => s.push_str(" - | - | - |"),
            }
        }
        s.push('\n');
    }
    s
}

/// Every trial of Table 1.
pub fn trials_markdown(rows: &[Table1Row]) -> String {
    let mut s = String::from(
        "| profile | trial | CEP95 (m) | altitude std (m) | loop closure (m) | its north-east part (m) | loop walked (m) | loop legs |\n\
         |---|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        for (k, ((cep, alt), l)) in r.per_trial.iter().zip(&r.loops).enumerate() {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {:.1} | {} |",
                r.profile.name(),
                k + 1,
                metres(*cep),
                metres(*alt),
                metres(l.distance_m()),
                metres(l.horizontal_m()),
                l.path_length_m,
                l.legs
            );
        }
    }
    s
}

fn screen_line(s: &mut String, label: &str, m: &ScreenSummary) {
    let _ = writeln!(
        s,
        "| {label} | {} | {} | {} | {} | {} | {} | {} | {} |",
        m.planned,
        m.error.n,
        widths(m.error.mean),
        widths(m.error.p95),
        widths(m.error.max),
        m.behind_camera,
        m.not_composed,
        m.inside_true_sphere
    );
}

const SCREEN_HEADER: &str = "| profile | shots planned | measured | mean | p95 | max | eyes behind the camera | not composed | camera inside a true sphere |\n\
     |---|---:|---:|---:|---:|---:|---:|---:|---:|\n";

/// Screen-space error per profile (frame widths).
pub fn screen_markdown(e: &ScreenExperiment) -> String {
    let mut s = String::from(SCREEN_HEADER);
    for profile in Profile::BOTH {
        screen_line(&mut s, profile.name(), &e.screen_summary(profile));
    }
    s
}

/// Screen-space error per profile and shot type (frame widths).
pub fn screen_by_shot_markdown(e: &ScreenExperiment) -> String {
    let mut s = SCREEN_HEADER.replacen("| profile |", "| profile, shot |", 1);
    for profile in Profile::BOTH {
        for shot in ShotType::ALL {
            let m = e.screen_summary_of(profile, shot);
            if m.planned > 0 {
                screen_line(&mut s, &format!("{}, {shot}", profile.name()), &m);
            }
        }
    }
    s
}

fn world_line(s: &mut String, profile: Profile, subject: &str, m: &Summary) {
    let _ = writeln!(
        s,
        "| {} | {subject} | {} | {} | {} | {} |",
        profile.name(),
        m.n,
        metres(m.mean),
        metres(m.p95),
        metres(m.max)
    );
}

/// World-space error per profile and subject (metres, 3-D).
pub fn world_markdown(e: &ScreenExperiment) -> String {
    let mut s = String::from(
        "| profile | subject | epochs | mean (m) | p95 (m) | max (m) |\n\
         |---|---|---:|---:|---:|---:|\n",
    );
    for profile in Profile::BOTH {
        for (i, name) in e.subject_names.iter().enumerate() {
            world_line(&mut s, profile, name, &e.world_summary(profile, Some(i)));
        }
        world_line(&mut s, profile, "both", &e.world_summary(profile, None));
    }
    s
}

/// The whole of `report.md`.
pub fn markdown(report: &TrackingReport) -> String {
    let c = &report.config;
    let t = &c.table1;
    let sc = &c.screen;
    let mut s = String::new();
    let _ = writeln!(s, "# Tracking evaluation in simulation (seed {})\n", t.seed);
    let _ = writeln!(
        s,
        "Simulated Piksi receivers (the paper's Table 1 noise profiles) through the product's \
         path: SBP frames, the framer, the tracker (lever arm 0.22 m down, as the simulator), \
         compared with the simulator's ground truth of the head centre.\n"
    );
    let _ = writeln!(s, "## Table 1: position error\n");
    let skipped = if t.skip_s > 0.0 {
        format!(" (the first {:.1} s of each left out)", t.skip_s)
    } else {
        String::new()
    };
    let _ = writeln!(
        s,
        "{} stationary trials of {:.1} min per profile{skipped}, CEP95 and altitude std. dev. \
         pooled over them; {} loop-closure trials (stand {SETTLE_S:.0} s, walk a seeded random \
         pattern within {LOOP_RADIUS_M:.0} m for about {:.0} s, walk back, stand \
         {SETTLE_S:.0} s), their mean distance error. The ratio is ours / paper.\n",
        t.trials,
        t.trial_s / 60.0,
        t.trials,
        t.loop_walk_s
    );
    s.push_str(&table1_markdown(&report.table1));
    let _ = writeln!(s, "\nPer trial:\n");
    s.push_str(&trials_markdown(&report.table1));
    let _ = writeln!(s, "\n## Screen-space error (frame widths)\n");
    let _ = writeln!(
        s,
        "{} and {} tracked for {:.1} min by both profiles (same true motion; {} sways with small \
         head turns, {} walks slowly between spots); a shot planned every {:.0} s from each \
         profile's estimates, cycling through the shot types and primaries. Error: the true eye \
         points through the planned camera against where the shot composed from the truth puts \
         them, the worst framed subject per shot, in frame widths. \"Inside a true sphere\": the \
         planned camera is closer than d_min to a subject's true head.\n",
        report.screen.subject_names[0],
        report.screen.subject_names[1],
        sc.duration_s / 60.0,
        report.screen.subject_names[0],
        report.screen.subject_names[1],
        sc.shot_interval_s
    );
    s.push_str(&screen_markdown(&report.screen));
    let _ = writeln!(s, "\nBy shot type:\n");
    s.push_str(&screen_by_shot_markdown(&report.screen));
    let _ = writeln!(s, "\n## World-space error (m)\n");
    let _ = writeln!(
        s,
        "Every epoch (10 Hz) of the same session: |estimated - true head centre|.\n"
    );
    s.push_str(&world_markdown(&report.screen));
    s
}

fn csv_number(v: f64) -> String {
    if v.is_finite() {
        format!("{v}")
    } else {
        String::new()
    }
}

/// `table1.csv`: pooled rows (`trial` = `all`) and per-trial rows.
pub fn table1_csv(rows: &[Table1Row]) -> String {
    let mut s = String::from("profile,metric,trial,ours_m,paper_m,ratio\n");
    for r in rows {
        let paper = r.profile.paper();
        let mut line = |metric: &str, trial: &str, ours: f64, paper_m: f64| {
            let _ = writeln!(
                s,
                "{},{metric},{trial},{},{},{}",
                r.profile.name(),
                csv_number(ours),
                csv_number(paper_m),
                csv_number(ours / paper_m)
            );
        };
        line("cep95", "all", r.cep95_m, paper.cep95_m);
        line(
            "altitude_std",
            "all",
            r.altitude_std_m,
            paper.altitude_std_m,
        );
        line(
            "loop_closure",
            "all",
            r.loop_closure_m(),
            paper.loop_closure_m,
        );
        line(
            "loop_closure_horizontal",
            "all",
            r.loop_closure_horizontal_m(),
            paper.loop_closure_m,
        );
        for (k, ((cep, alt), l)) in r.per_trial.iter().zip(&r.loops).enumerate() {
            let trial = (k + 1).to_string();
            line("cep95", &trial, *cep, paper.cep95_m);
            line("altitude_std", &trial, *alt, paper.altitude_std_m);
            line("loop_closure", &trial, l.distance_m(), paper.loop_closure_m);
            line(
                "loop_closure_horizontal",
                &trial,
                l.horizontal_m(),
                paper.loop_closure_m,
            );
        }
    }
    s
}

/// `screen-error.csv`: one row per planned shot and profile.
pub fn screen_csv(e: &ScreenExperiment) -> String {
    let mut s = String::from(
        "t_s,profile,shot,primary,error_frame_widths,subject_0_error_frame_widths,\
         subject_1_error_frame_widths,camera_e_m,camera_n_m,camera_u_m,fov_deg,\
         true_clearance_m,inside_true_sphere,note\n",
    );
    for shot in &e.shots {
        let primary = shot
            .primary
            .map(|p| e.subject_names[p].clone())
            .unwrap_or_default();
        let _ = write!(
            s,
            "{:.1},{},{},{primary},",
            shot.t_s,
            shot.profile.name(),
            shot.shot
        );
        match &shot.result {
            Ok(m) => {
                let of = |i: usize| {
                    m.framed
                        .iter()
                        .find(|f| f.subject == i)
                        .and_then(|f| f.error_frame_widths)
                        .map_or(String::new(), csv_number)
                };
                let note = if m.error_frame_widths().is_none() {
                    "an eye is behind the camera"
                } else {
                    ""
                };
                let _ = writeln!(
                    s,
                    "{},{},{},{},{},{},{},{},{},{note}",
                    m.error_frame_widths().map_or(String::new(), csv_number),
                    of(0),
                    of(1),
                    csv_number(m.camera_m.x),
                    csv_number(m.camera_m.y),
                    csv_number(m.camera_m.z),
                    csv_number(m.fov_deg),
                    csv_number(m.true_clearance_m),
                    m.inside_true_sphere()
                );
            }
            Err(why) => {
                let _ = writeln!(s, ",,,,,,,,,{}", why.replace([',', '\n'], ";"));
            }
        }
    }
    s
}

/// `world-error.csv`: every epoch of every receiver.
pub fn world_csv(e: &ScreenExperiment) -> String {
    let mut s = String::from("t_s,subject,profile,error_e_m,error_n_m,error_u_m,error_m\n");
    for w in &e.world {
        let _ = writeln!(
            s,
            "{:.1},{},{},{:.6},{:.6},{:.6},{:.6}",
            w.t_s,
            e.subject_names[w.subject],
            w.profile.name(),
            w.error_m.x,
            w.error_m.y,
            w.error_m.z,
            w.error_m.norm()
        );
    }
    s
}

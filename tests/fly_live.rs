//! `cinepilot fly --live` as a process with the built-in simulated Solo and simulated trackers
//! moving as a scene script says (DESIGN section 10): the summary line carries the framing
//! error over the live segment, the walk is framed within the targets and the camera
//! stays out of every true sphere; a live shot with no moving subjects keeps its pose.

#[path = "support/fly_child.rs"]
mod fly_child;
#[path = "support/temp_dir.rs"]
mod temp_dir;

use fly_child::Fly;

fn fly_live(name: &str, extra: &[&str]) -> fly_child::FlyOutput {
    let dir = temp_dir::TempDir::new("fly_live", name);
    let mut args: Vec<String> = [
        "--scene",
        "assets/scenes/selfie-pair.toml",
        "--takeoff",
        "3",
        "--reposition",
        "--to",
        "apex",
        "--live",
        "--tlog-dir",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    args.push(dir.0.display().to_string());
    args.extend(extra.iter().map(|s| s.to_string()));
    Fly::spawn(&args).output()
}

#[test]
fn a_pair_walking_together_is_kept_framed_and_clear() {
    let out = fly_live("walk", &["--hold", "24", "--script", "walk-together"]);
    let s = &out.summary;
    let rms = s["framing_rms"].as_f64().expect("framing_rms");
    let p95 = s["framing_p95"].as_f64().expect("framing_p95");
    eprintln!("walk-together on the simulated Solo: framing rms {rms:.4}, p95 {p95:.4}, {s}");
    assert!(rms <= 0.02, "rms {rms}");
    assert!(p95 <= 0.04, "p95 {p95}");
    assert!(
        s["min_clearance_m"].as_f64().expect("clearance") >= 0.0,
        "{s}"
    );
    let live = out.transitions.last().expect("the live line");
    assert_eq!(live["live"], "apex");
    assert!(live["stopped"].is_null(), "{live}");
}

#[test]
fn a_live_shot_of_standing_subjects_holds_its_pose() {
    let out = fly_live("standing", &["--hold", "4"]);
    let s = &out.summary;
    let rms = s["framing_rms"].as_f64().expect("framing_rms");
    assert!(rms <= 0.01, "{s}");
    assert!(s["framing_p95"].as_f64().is_some(), "{s}");
    let live = out.transitions.last().expect("the live line");
    // The stream's tracking error: the vehicle hardly moves.
    assert!(
        live["tracking_rms_m"].as_f64().expect("tracking") < 0.1,
        "{live}"
    );
}

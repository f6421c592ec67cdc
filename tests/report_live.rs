//! `cinepilot report live` through the real binary, on one script and one shot with a short
//! hold (the simulated Solo and trackers on 127.0.0.1, in real time): report.md, the run's CSV
//! and both plots are written and announced, the table is printed, the time series parses and
//! is sane (finite, the framing error's RMS within a loose bound, the camera outside every true sphere,
//! a step time for every tick), and unusable arguments exit 2 naming their flag.

#[path = "support/binary.rs"]
mod binary;
#[path = "support/csv.rs"]
mod csv;
#[path = "support/temp_dir.rs"]
mod temp_dir;

use std::collections::BTreeMap;

use binary::{assert_mentions, bad_input, cinepilot, text};
use csv::csv_rows;
use temp_dir::{TempDir, path_str};

const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];

/// The field `key` as a number, `None` where it is empty (not measured).
fn number(row: &BTreeMap<String, String>, key: &str) -> Option<f64> {
    let field = &row[key];
    (!field.is_empty()).then(|| {
        field
            .parse()
            .unwrap_or_else(|_| panic!("{key} = {field:?} is not a number"))
    })
}

#[test]
fn one_short_run_writes_its_files_and_sane_figures() {
    let tmp = TempDir::new("report_live", "short_run");
    let dir = tmp.0.join("out");
    let out = cinepilot(&[
        "report",
        "live",
        "--scripts",
        "walk-together",
        "--shot-types",
        "apex",
        "--hold",
        "10",
        "--out",
        path_str(&dir),
    ]);
    let stdout = text(&out.stdout);
    assert!(
        out.status.success(),
        "stdout {stdout} stderr {}",
        text(&out.stderr)
    );
    let files = [
        "report.md",
        "walk-together-apex.csv",
        "framing-error.png",
        "clearance.png",
    ];
    for name in files {
        let path = dir.join(name);
        let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(stdout.contains(path_str(&path)), "{name} not announced");
        if name.ends_with(".png") {
            assert_eq!(bytes[..8], PNG_SIGNATURE, "{name}");
        }
    }
    let report = std::fs::read_to_string(dir.join("report.md")).expect("report.md");
    assert!(stdout.contains(&report), "stdout holds the table");
    let row = report
        .lines()
        .find(|l| l.starts_with("| walk-together | apex |"))
        .expect("the run's row");
    assert!(row.ends_with("| - |"), "stopped early: {row}");

    let rows = csv_rows(&dir.join("walk-together-apex.csv"));
    // 25 Hz for 10 s.
    assert!((200..=260).contains(&rows.len()), "{} ticks", rows.len());
    let mut framing = Vec::new();
    for row in &rows {
        let step_us = number(row, "step_us").expect("a step time");
        assert!(step_us.is_finite() && step_us > 0.0, "{row:?}");
        assert!(number(row, "t_s").is_some_and(f64::is_finite));
        assert!(
            number(row, "target_heads").is_some_and(|h| h > 0.0),
            "{row:?}"
        );
        if let Some(e) = number(row, "framing_error") {
            // Behind the camera counts 1; a point far off the frame may count more.
            assert!(e.is_finite() && e >= 0.0, "{row:?}");
            framing.push(e);
            let clearance = number(row, "clearance_m").expect("measured with the framing");
            assert!(clearance >= 0.0, "inside a true sphere: {row:?}");
            assert!(number(row, "size_error").is_some_and(f64::is_finite));
        }
        assert!(matches!(
            row["status"].as_str(),
            "keeping" | "yielding" | "escaping" | "no-shot" | "hold"
        ));
    }
    assert!(framing.len() + 5 >= rows.len(), "most ticks measured");
    let rms = (framing.iter().map(|e| e * e).sum::<f64>() / framing.len() as f64).sqrt();
    eprintln!("walk-together apex, 10 s: framing rms {rms:.4}");
    assert!(rms < 0.10, "framing rms {rms}");
}

#[test]
fn unusable_arguments_exit_2_naming_the_flag() {
    let tmp = TempDir::new("report_live", "bad_arguments");
    let out = path_str(&tmp.0);
    let message = bad_input(&["report", "live", "--hold", "0", "--out", out]);
    assert_mentions(&message, &["--hold"]);
    let message = bad_input(&["report", "live", "--hold", "NaN", "--out", out]);
    assert_mentions(&message, &["--hold"]);
    let message = bad_input(&["report", "live", "--scripts", "moonwalk", "--out", out]);
    assert_mentions(&message, &["--scripts", "moonwalk", "walk-together"]);
    let message = bad_input(&["report", "live", "--shot-types", "wide", "--out", out]);
    assert_mentions(&message, &["--shot-types", "close-apex"]);
    let file = tmp.write("not-a-folder", "x");
    let message = bad_input(&["report", "live", "--out", path_str(&file)]);
    assert_mentions(&message, &["--out", "not a folder"]);
    assert!(!tmp.0.join("report.md").exists());
}

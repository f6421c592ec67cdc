//! `cinepilot report tracking` through the real binary, with short durations: every output
//! file is written (PNGs that are PNGs, CSVs that parse), the conventional receiver's
//! screen-space error is more than ten times the RTK one, the same seed gives the same files,
//! and unusable arguments exit 2.

#[path = "support/binary.rs"]
mod binary;
#[path = "support/csv.rs"]
mod csv;
#[path = "support/temp_dir.rs"]
mod temp_dir;

use std::collections::BTreeMap;
use std::path::Path;

use binary::{assert_mentions, bad_input, cinepilot, text};
use csv::csv_rows;
use temp_dir::{TempDir, path_str};

const FILES: [&str; 7] = [
    "report.md",
    "table1.csv",
    "screen-error.csv",
    "world-error.csv",
    "world-error.png",
    "screen-error.png",
    "table1-scatter.png",
];

const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];

/// A short run into `dir`: two trials of 12 s, 10 s loops, a one-minute session.
fn short_run(dir: &Path, seed: &str) -> String {
    let out = cinepilot(&[
        "report",
        "tracking",
        "--trials",
        "2",
        "--trial-minutes",
        "0.2",
        "--loop-seconds",
        "10",
        "--minutes",
        "1",
        "--seed",
        seed,
        "--out",
        path_str(dir),
    ]);
    let stdout = text(&out.stdout);
    assert!(
        out.status.success(),
        "stdout {stdout} stderr {}",
        text(&out.stderr)
    );
    stdout
}

fn number(row: &BTreeMap<String, String>, key: &str) -> f64 {
    row[key]
        .parse()
        .unwrap_or_else(|_| panic!("{key} = {:?} is not a number", row[key]))
}

#[test]
fn a_short_run_writes_every_file_and_conventional_errors_dwarf_rtk() {
    let tmp = TempDir::new("report_tracking", "short_run");
    let dir = tmp.0.join("out");
    let stdout = short_run(&dir, "7");
    assert_mentions(
        &stdout,
        &[
            "Table 1",
            "CEP95",
            "Screen-space error",
            "World-space error",
        ],
    );
    for name in FILES {
        let path = dir.join(name);
        let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(stdout.contains(path_str(&path)), "{name} not announced");
        if name.ends_with(".png") {
            assert_eq!(bytes[..8], PNG_SIGNATURE, "{name}");
            assert!(
                (20_000..5_000_000).contains(&bytes.len()),
                "{name}: {} bytes",
                bytes.len()
            );
        } else {
            assert!(!bytes.is_empty(), "{name}");
        }
    }
    let report = std::fs::read_to_string(dir.join("report.md")).expect("report.md");
    assert!(stdout.contains(&report), "stdout holds the report's tables");

    let table1 = csv_rows(&dir.join("table1.csv"));
    for profile in ["rtk", "conventional"] {
        for metric in ["cep95", "altitude_std", "loop_closure"] {
            let row = table1
                .iter()
                .find(|r| r["profile"] == profile && r["metric"] == metric && r["trial"] == "all")
                .unwrap_or_else(|| panic!("{profile} {metric}"));
            assert!(number(row, "ours_m") > 0.0 && number(row, "paper_m") > 0.0);
            let ratio = number(row, "ratio");
            assert!(
                ratio > 0.0 && ratio.is_finite(),
                "{profile} {metric} {ratio}"
            );
        }
    }
    assert_eq!(
        table1.len(),
        2 * 4 * 3,
        "pooled and two trials, four metrics, two profiles"
    );

    let world = csv_rows(&dir.join("world-error.csv"));
    assert_eq!(
        world.len(),
        2 * 2 * 601,
        "10 Hz for a minute, two subjects, two profiles"
    );
    for row in &world {
        let e = [
            number(row, "error_e_m"),
            number(row, "error_n_m"),
            number(row, "error_u_m"),
        ];
        let norm = e.iter().map(|v| v * v).sum::<f64>().sqrt();
        assert!((number(row, "error_m") - norm).abs() < 1e-5);
    }

    let screen = csv_rows(&dir.join("screen-error.csv"));
    assert_eq!(
        screen.len(),
        2 * 15,
        "a shot every 4 s for a minute, both profiles"
    );
    let mean_error = |profile: &str| {
        let errors: Vec<f64> = screen
            .iter()
            .filter(|r| r["profile"] == profile && !r["error_frame_widths"].is_empty())
            .map(|r| number(r, "error_frame_widths"))
            .collect();
        assert!(
            errors.len() >= 10,
            "{profile}: {} measured shots",
            errors.len()
        );
        errors.iter().sum::<f64>() / errors.len() as f64
    };
    let (rtk, conventional) = (mean_error("rtk"), mean_error("conventional"));
    eprintln!("mean screen error: rtk {rtk:.4}, conventional {conventional:.4} frame widths");
    assert!(rtk > 0.0 && rtk < 0.05, "rtk {rtk}");
    assert!(
        conventional > 10.0 * rtk,
        "conventional {conventional} vs rtk {rtk}"
    );
    for row in &screen {
        assert!(matches!(
            row["inside_true_sphere"].as_str(),
            "true" | "false" | ""
        ));
    }
}

#[test]
fn the_same_seed_gives_the_same_files() {
    let tmp = TempDir::new("report_tracking", "deterministic");
    let (a, b) = (tmp.0.join("a"), tmp.0.join("b"));
    short_run(&a, "11");
    short_run(&b, "11");
    for name in FILES {
        let (x, y) = (std::fs::read(a.join(name)), std::fs::read(b.join(name)));
        assert!(
            x.expect("first run") == y.expect("second run"),
            "{name} differs"
        );
    }
}

#[test]
fn unusable_arguments_exit_2() {
    let tmp = TempDir::new("report_tracking", "bad_arguments");
    let out = path_str(&tmp.0);
    let message = bad_input(&["report", "tracking", "--trials", "0", "--out", out]);
    assert_mentions(&message, &["--trials"]);
    let message = bad_input(&["report", "tracking", "--minutes", "0", "--out", out]);
    assert_mentions(&message, &["--minutes", "at least"]);
    let message = bad_input(&["report", "tracking", "--trial-minutes", "NaN", "--out", out]);
    assert_mentions(&message, &["--trial-minutes"]);
    let file = tmp.write("not-a-folder", "x");
    let message = bad_input(&["report", "tracking", "--out", path_str(&file)]);
    assert_mentions(&message, &["--out", "not a folder"]);
    // Nothing was written for a refused run.
    assert!(!tmp.0.join("report.md").exists());
}

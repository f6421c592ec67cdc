//! The README as a new user reads it: the field configuration's example (two Piksi Multi on
//! TCP, one Piksi on UDP) is loaded by the real reader, and every cross-reference in the text
//! ("see Field configuration") names a heading of the README.

use std::path::Path;

use cinepilot::files::parse_field_config;
use cinepilot::tracking::Source;

fn readme() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md"))
        .expect("README.md")
}

/// The README's prose and headings, without its fenced code blocks.
fn prose(text: &str) -> Vec<&str> {
    let mut fenced = false;
    text.lines()
        .filter(|line| {
            if line.trim_start().starts_with("```") {
                fenced = !fenced;
                return false;
            }
            !fenced
        })
        .collect()
}

/// The headings' titles, without their `#`s.
fn headings(text: &str) -> Vec<String> {
    prose(text)
        .into_iter()
        .filter(|l| l.starts_with('#'))
        .map(|l| l.trim_start_matches('#').trim().to_string())
        .collect()
}

/// The body of the first fenced block of `language` under the heading `title`.
fn code_block<'a>(text: &'a str, title: &str, language: &str) -> &'a str {
    let heading = format!("\n## {title}\n");
    let section = &text[text
        .find(&heading)
        .unwrap_or_else(|| panic!("no `## {title}`"))..];
    let fence = format!("```{language}\n");
    let start = section
        .find(&fence)
        .unwrap_or_else(|| panic!("no {language} block under {title}"))
        + fence.len();
    let end = section[start..].find("```").expect("the block ends") + start;
    &section[start..end]
}

#[test]
fn the_field_configuration_example_loads_with_the_real_reader() {
    let text = readme();
    let example = code_block(&text, "Field configuration", "toml");
    let config = parse_field_config(Path::new("README.md field.toml"), example)
        .unwrap_or_else(|e| panic!("the README's field configuration: {e}"));
    let tcp = config
        .trackers
        .iter()
        .filter(|t| matches!(t.source, Source::Tcp { .. }))
        .count();
    let udp = config
        .trackers
        .iter()
        .filter(|t| matches!(t.source, Source::Udp { .. }))
        .count();
    assert_eq!((tcp, udp), (2, 1), "two Piksi Multi on TCP and one on UDP");
    assert!(
        config.trackers.iter().any(|t| t.settings.name == "drone"),
        "the example has the drone's tracker"
    );
    // Every field of a tracker is shown at least once.
    for field in [
        "role",
        "source",
        "sender_id",
        "lever_arm_m",
        "heading_deg",
        "heading_from_motion",
        "lat_deg",
        "lon_deg",
        "alt_m",
    ] {
        assert!(
            example.contains(&format!("{field} =")),
            "the example leaves out `{field}`"
        );
    }
}

#[test]
fn every_see_reference_in_the_readme_names_one_of_its_headings() {
    let text = readme();
    let titles = headings(&text);
    // The prose as one line, so that a reference broken over two lines reads whole.
    let flowing = prose(&text)
        .iter()
        .flat_map(|line| line.split_whitespace())
        .collect::<Vec<_>>()
        .join(" ");
    let mut references = 0;
    for (at, _) in flowing.match_indices("ee ") {
        // "see X" or "See X", X capitalised or a `command`: a cross-reference ("see the ..." is
        // plain prose).
        if at == 0 || !matches!(&flowing[at - 1..at], "s" | "S") {
            continue;
        }
        if at >= 2
            && flowing[..at - 1]
                .chars()
                .last()
                .is_some_and(char::is_alphanumeric)
        {
            continue;
        }
        let rest = &flowing[at + 3..];
        if !rest.starts_with(|c: char| c.is_ascii_uppercase() || c == '`') {
            continue;
        }
        if rest.starts_with("DESIGN") {
            // The shared design document's sections, not the README's.
            continue;
        }
        references += 1;
        assert!(
            titles.iter().any(|t| rest.starts_with(t.as_str())),
            "`see {}...` names no heading of the README; headings: {titles:#?}",
            rest.chars().take(40).collect::<String>()
        );
    }
    assert!(references >= 3, "only {references} references found");
}

//! Reading the reports' CSV files in the binary tests (shared with `#[path]`).

#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::Path;

/// Rows of a CSV as maps from the header's names to the fields.
pub fn csv_rows(path: &Path) -> Vec<BTreeMap<String, String>> {
    let contents = std::fs::read_to_string(path).expect("the CSV reads");
    let mut lines = contents.lines();
    let header: Vec<String> = lines
        .next()
        .expect("a header")
        .split(',')
        .map(str::to_owned)
        .collect();
    lines
        .map(|line| {
            let fields: Vec<&str> = line.split(',').collect();
            assert_eq!(fields.len(), header.len(), "{}: {line}", path.display());
            header
                .iter()
                .cloned()
                .zip(fields.into_iter().map(str::to_owned))
                .collect()
        })
        .collect()
}

//! [`SessionFolder`]: one folder per run of the console or `fly`, named by its UTC start time
//! (`cinepilot-YYYYMMDD-HHMMSS`, `-2`, `-3` ... where one of that second exists), and where each
//! of the session's files goes in it:
//!
//! | file | what |
//! |---|---|
//! | `vehicle.tlog` | every MAVLink frame in and out (the `.tlog` format) |
//! | `trackers/NAME.sbp` | each tracker's bytes as received |
//! | `events.jsonl` | the event log (module `events`) |
//! | `cinepilot.log` | the log (ours and the dependencies') |
//! | `plans/NNN-SHOT.json` | each flown plan |

use std::io;
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

/// A session's folder.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SessionFolder {
    root: PathBuf,
}

impl SessionFolder {
    /// A new folder in `parent` (made if need be), named by the current UTC time.
    pub fn create_in(parent: &Path) -> io::Result<Self> {
        std::fs::create_dir_all(parent)?;
        let unix_s = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .unwrap_or_default()
            .as_secs();
        let stamp = utc_stamp(unix_s);
        for n in 1u32.. {
            let name = match n {
                1 => format!("cinepilot-{stamp}"),
                n => format!("cinepilot-{stamp}-{n}"),
            };
            // create_dir (not _all) fails on an existing folder: two sessions never share one.
            match std::fs::create_dir(parent.join(&name)) {
                Ok(()) => return Self::at(&parent.join(name)),
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
                Err(e) => return Err(e),
            }
        }
        unreachable!("some suffix is free")
    }

    /// The folder `root` (made if need be), as the director named it (`--session-dir`).
    pub fn at(root: &Path) -> io::Result<Self> {
        std::fs::create_dir_all(root)?;
        Ok(Self {
            root: root.to_owned(),
        })
    }

    /// The folder `root` as it will be, without making it (its paths, before the session).
    pub fn unmade(root: &Path) -> Self {
        Self {
            root: root.to_owned(),
        }
    }

    pub fn root(&self) -> &Path {
        &self.root
    }

    pub fn tlog_path(&self) -> PathBuf {
        self.root.join("vehicle.tlog")
    }

    /// The raw SBP recording of the tracker named `name`.
    pub fn tracker_path(&self, name: &str) -> PathBuf {
        self.root
            .join("trackers")
            .join(format!("{}.sbp", file_stem(name)))
    }

    pub fn events_path(&self) -> PathBuf {
        self.root.join("events.jsonl")
    }

    pub fn log_path(&self) -> PathBuf {
        self.root.join("cinepilot.log")
    }

    /// The `index`-th flown plan, of shot `shot`.
    pub fn plan_path(&self, index: usize, shot: &str) -> PathBuf {
        self.root
            .join("plans")
            .join(format!("{index:03}-{}.json", file_stem(shot)))
    }
}

/// A name made safe as a file stem: letters, digits, `-` and `_` kept, anything else `_`.
fn file_stem(name: &str) -> String {
    let stem: String = name
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if stem.is_empty() { "_".into() } else { stem }
}

/// `YYYYMMDD-HHMMSS` of a Unix time, UTC (civil-from-days, Howard Hinnant's algorithm).
pub fn utc_stamp(unix_s: u64) -> String {
    let days = (unix_s / 86_400) as i64;
    let secs = unix_s % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}{month:02}{day:02}-{:02}{:02}{:02}",
        secs / 3600,
        secs / 60 % 60,
        secs % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_sessions_in_one_second_get_two_folders() {
        let parent = crate::record::scratch_dir("folder");
        let a = SessionFolder::create_in(&parent).unwrap();
        let b = SessionFolder::create_in(&parent).unwrap();
        assert_ne!(a, b);
        assert!(a.root().is_dir() && b.root().is_dir());
        let name = a.root().file_name().unwrap().to_string_lossy().to_string();
        assert!(
            name.starts_with("cinepilot-20") && name.len() >= "cinepilot-YYYYMMDD-HHMMSS".len()
        );
        std::fs::remove_dir_all(&parent).unwrap();
    }

    #[test]
    fn names_become_safe_file_stems() {
        let f = SessionFolder {
            root: PathBuf::from("/s"),
        };
        assert_eq!(
            f.tracker_path("Maya"),
            PathBuf::from("/s/trackers/Maya.sbp")
        );
        assert_eq!(
            f.tracker_path("../x y"),
            PathBuf::from("/s/trackers/___x_y.sbp")
        );
        assert_eq!(
            f.plan_path(7, "close-apex"),
            PathBuf::from("/s/plans/007-close-apex.json")
        );
    }

    #[test]
    fn utc_stamps_are_civil_dates() {
        assert_eq!(utc_stamp(0), "19700101-000000");
        // 2026-12-14 21:06:23 UTC.
        assert_eq!(utc_stamp(1_797_282_383), "20261214-210623");
        assert_eq!(utc_stamp(951_782_400), "20000229-000000");
        assert_eq!(utc_stamp(1_798_000_000), "20261223-042640");
    }
}

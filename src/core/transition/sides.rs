//! The sides a blend can take: around each run of samples where a sphere bites, below or above
//! its forbidden interval of `w`; and, at each repair site between samples, one of the gaps both
//! spheres leave there. Owns the closed-form forbidden intervals per run, the boxes and lower
//! bound of a choice of sides, and the infeasibility reasons that need no QP.

use crate::core::geometry::Vec3;
use crate::core::transition::basis::BasisPaths;
use crate::core::transition::blend::{BlendProblem, BlendSubject, forbidden_interval};
use crate::core::transition::qp::ExtraPoint;
use crate::core::transition::solver::BlendOutcome;

/// A run of consecutive samples where one sphere forbids an interval of `w` inside `[0, 1]`.
#[derive(Clone, Debug)]
pub(super) struct Run {
    pub(super) subject: usize,
    pub(super) first: usize,
    /// Forbidden `(lo, hi)` per sample of the run.
    pub(super) intervals: Vec<(f64, f64)>,
}

/// Per-sample box `[lo_k, hi_k]` for one choice of sides, narrowing `base` (the boxes before
/// any side is chosen), or `None` if the sides conflict.
pub(super) fn boxes_for(runs: &[Run], choice: u64, base: &[(f64, f64)]) -> Option<Vec<(f64, f64)>> {
    let mut boxes = base.to_vec();
    for (r, run) in runs.iter().enumerate() {
        let above = choice >> r & 1 == 1;
        for (j, &(lo, hi)) in run.intervals.iter().enumerate() {
            let b = &mut boxes[run.first + j];
            if above {
                b.0 = b.0.max(hi);
            } else {
                b.1 = b.1.min(lo);
            }
        }
    }
    boxes.iter().all(|(lo, hi)| lo <= hi).then_some(boxes)
}

pub(super) fn lower_bound(boxes: &[(f64, f64)], h: f64) -> f64 {
    h * boxes
        .iter()
        .map(|&(lo, hi)| (lo - 0.5).max(0.5 - hi).max(0.0).powi(2))
        .sum::<f64>()
}

/// Whether the forbidden intervals cover all of `[0, 1]` (no blend is safe at that sample).
fn covers_unit(bites: &[Option<(f64, f64)>; 2]) -> bool {
    let mut ivs: Vec<(f64, f64)> = bites.iter().flatten().copied().collect();
    ivs.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Sweep from 0: every point of [0, 1] must lie strictly inside some open interval.
    let mut reach = 0.0;
    for (lo, hi) in ivs {
        if lo >= reach {
            return false;
        }
        reach = f64::max(reach, hi);
    }
    reach > 1.0
}

/// Runs of samples where a sphere of the given per-sample radii forbids part of `[0, 1]`, or
/// the samples where the spheres together forbid every blend.
pub(super) fn runs(
    problem: &BlendProblem,
    paths: &BasisPaths,
    radii: &[Vec<f64>; 2],
) -> Result<Vec<Run>, BlendOutcome> {
    let bites: Vec<[Option<(f64, f64)>; 2]> = (0..=problem.samples)
        .map(|k| {
            let u = problem.u(k);
            let (a, b) = (paths.a.at(u), paths.b.at(u));
            [0, 1].map(|i| {
                forbidden_interval(&a, &b, &problem.subjects[i].position_m, radii[i][k])
                    .filter(|&(lo, hi)| lo < 1.0 && hi > 0.0)
            })
        })
        .collect();
    let blocked: Vec<(usize, usize)> = bites
        .iter()
        .enumerate()
        .filter(|(_, b)| covers_unit(b))
        .flat_map(|(k, b)| (0..2).filter(|i| b[*i].is_some()).map(move |i| (k, i)))
        .collect();
    if !blocked.is_empty() {
        return Err(BlendOutcome::Infeasible {
            reason: describe_blocked(
                "every blend of the basis paths is inside a safety sphere",
                &blocked,
            ),
            blocked,
        });
    }
    let mut runs: Vec<Run> = Vec::new();
    for i in 0..2 {
        let mut current: Option<Run> = None;
        for (k, b) in bites.iter().enumerate() {
            match (b[i], current.as_mut()) {
                (Some(iv), Some(run)) => run.intervals.push(iv),
                (Some(iv), None) => {
                    current = Some(Run {
                        subject: i,
                        first: k,
                        intervals: vec![iv],
                    })
                }
                (None, _) => runs.extend(current.take()),
            }
        }
        runs.extend(current.take());
    }
    Ok(runs)
}

/// `what` at `samples 19-31 (subjects 0, 1)`: consecutive samples as ranges.
pub(super) fn describe_blocked(what: &str, blocked: &[(usize, usize)]) -> String {
    let mut samples: Vec<usize> = blocked.iter().map(|(k, _)| *k).collect();
    samples.dedup();
    let mut subjects: Vec<usize> = blocked.iter().map(|(_, i)| *i).collect();
    subjects.sort_unstable();
    subjects.dedup();
    let mut ranges: Vec<String> = Vec::new();
    let mut i = 0;
    while i < samples.len() {
        let mut j = i;
        while j + 1 < samples.len() && samples[j + 1] == samples[j] + 1 {
            j += 1;
        }
        ranges.push(if i == j {
            samples[i].to_string()
        } else {
            format!("{}-{}", samples[i], samples[j])
        });
        i = j + 1;
    }
    let subjects: Vec<String> = subjects.iter().map(usize::to_string).collect();
    format!(
        "{what} at samples {} (subjects {})",
        ranges.join(", "),
        subjects.join(", ")
    )
}

/// Where a repair constrains the blend between samples, and the gaps of `w` that keep the path
/// out of both spheres there, nearest the blend that dipped in first. Like a run's side, one gap
/// is chosen per candidate.
#[derive(Clone, Debug)]
pub(super) struct ExtraSite {
    interval: usize,
    offset: f64,
    gaps: Vec<(f64, f64)>,
    /// Each subject's forbidden interval of `w` at the site, where it has one.
    forbidden: [Option<(f64, f64)>; 2],
}

impl ExtraSite {
    /// The gaps on the sides that `choice` takes of the runs next to this site (a run covering
    /// sample `k` or `k + 1` of the site's interval `k`), nearest first: `w` cannot cross a
    /// sphere's forbidden interval between a sample and the site without entering the sphere.
    /// All gaps where none is consistent (a sphere's interval that vanishes in between).
    fn gaps_for(&self, runs: &[Run], choice: u64) -> Vec<(f64, f64)> {
        let (k, next) = (self.interval, self.interval + 1);
        let consistent: Vec<(f64, f64)> = self
            .gaps
            .iter()
            .copied()
            .filter(|&(gap_lo, gap_hi)| {
                runs.iter().enumerate().all(|(r, run)| {
                    let last = run.first + run.intervals.len() - 1;
                    let adjacent =
                        (run.first..=last).contains(&k) || (run.first..=last).contains(&next);
                    let Some((lo, hi)) = self.forbidden[run.subject].filter(|_| adjacent) else {
                        return true;
                    };
                    if choice >> r & 1 == 1 {
                        gap_lo >= hi
                    } else {
                        gap_hi <= lo
                    }
                })
            })
            .collect();
        if consistent.is_empty() {
            self.gaps.clone()
        } else {
            consistent
        }
    }
}

/// Every choice of one gap per site for the sides `choice` takes of `runs` (only the nearest
/// gap of each once the choices would pass `max_choices`).
pub(super) fn gap_choices(
    sites: &[ExtraSite],
    runs: &[Run],
    choice: u64,
    max_choices: usize,
) -> Vec<Vec<ExtraPoint>> {
    let gaps: Vec<Vec<(f64, f64)>> = sites.iter().map(|s| s.gaps_for(runs, choice)).collect();
    let all = gaps
        .iter()
        .map(Vec::len)
        .fold(1usize, usize::saturating_mul);
    let widths: Vec<usize> = if all <= max_choices {
        gaps.iter().map(Vec::len).collect()
    } else {
        vec![1; sites.len()]
    };
    let mut choices = vec![Vec::new()];
    for ((site, gaps), &width) in sites.iter().zip(&gaps).zip(&widths) {
        choices = choices
            .into_iter()
            .flat_map(|prefix: Vec<ExtraPoint>| {
                gaps[..width].iter().map(move |&(lo, hi)| {
                    let mut next = prefix.clone();
                    next.push(ExtraPoint {
                        interval: site.interval,
                        offset: site.offset,
                        lo,
                        hi,
                    });
                    next
                })
            })
            .collect();
    }
    choices
}

/// The most a sphere may grow where the basis paths are at `a` and `b`: half the clearance of
/// the farther one (at the ends of a move, half the camera's own clearance), so a shot that
/// stands right at a sphere, like an over-the-shoulder external, stays feasible.
pub(super) fn room_m(a: &Vec3, b: &Vec3, subject: &BlendSubject) -> f64 {
    let farther = (a - subject.position_m)
        .norm()
        .max((b - subject.position_m).norm());
    0.5 * (farther - subject.d_min_m).max(0.0)
}

/// The site of a repair at offset `s` into interval `k`: the gaps between both spheres'
/// forbidden intervals of `w` there, each sphere grown by `margin_m` (less where the basis paths
/// leave less room), nearest the blend `w` that dipped in first; `None` when no gap is left.
pub(super) fn extra_site(
    problem: &BlendProblem,
    paths: &BasisPaths,
    (k, s): (usize, f64),
    w: f64,
    margin_m: f64,
) -> Option<ExtraSite> {
    let u = problem.u(k) + s;
    let (a, b) = (paths.a.at(u), paths.b.at(u));
    let by_subject = problem.subjects.each_ref().map(|subject| {
        let radius = subject.d_min_m + margin_m.min(room_m(&a, &b, subject));
        forbidden_interval(&a, &b, &subject.position_m, radius)
    });
    let mut forbidden: Vec<(f64, f64)> = by_subject.iter().flatten().copied().collect();
    forbidden.sort_by(|x, y| x.0.total_cmp(&y.0));
    // The free segments of [0, 1], swept from 0.
    let mut gaps = Vec::new();
    let mut from = 0.0_f64;
    for (lo, hi) in forbidden {
        if lo > from {
            gaps.push((from, lo.min(1.0)));
        }
        from = from.max(hi);
        if from >= 1.0 {
            break;
        }
    }
    if from < 1.0 {
        gaps.push((from, 1.0));
    }
    gaps.retain(|(lo, hi)| lo <= hi);
    let distance = |&(lo, hi): &(f64, f64)| (lo - w).max(w - hi).max(0.0);
    gaps.sort_by(|x, y| distance(x).total_cmp(&distance(y)));
    (!gaps.is_empty()).then_some(ExtraSite {
        interval: k,
        offset: s,
        gaps,
        forbidden: by_subject,
    })
}

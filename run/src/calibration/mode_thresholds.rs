//! Where the failure-mode classifier's thresholds go for a material: from direct shear runs
//! labelled with the mode the laboratory saw in their case (Table 2's I, II, III).
//!
//! The classifier (`rockjoint_core::protocol::failure_mode`) reads the climbing index
//! `c = max dilation / h_p` against two thresholds. How high a block climbs before it cuts
//! through depends on the material (its strength against the normal stress), so the
//! thresholds belong to a calibrated set, not to the geometry alone. For each pair of
//! neighbouring modes that both have runs, gnawing | climbing-gnawing and
//! climbing-gnawing | climbing, the threshold is the index equally many standard deviations
//! from the two groups' means:
//!
//! ```text
//! t = (m_lo s_hi + m_hi s_lo) / (s_lo + s_hi)     (the midpoint when both s are 0)
//! separation z = (m_hi - m_lo) / (s_lo + s_hi)    (t lies z standard deviations from each)
//! ```
//!
//! A boundary without runs on both sides keeps its current threshold. Groups whose means do
//! not rise with the climbing (the lower mode's mean at or above the upper's) cannot be
//! told apart by any threshold: an error, as is a derived pair that crosses. Derive on some
//! packings and count what the thresholds misclassify on others ([`misclassified`]): on the
//! packings they were placed on, the count says only how well the groups separate.

use super::objective::{mean_sd, Stats};
use super::targets::{Target, TestKind};
use rockjoint_core::protocol::failure_mode::{FailureMode, ModeThresholds};

/// One run: its climbing index and the mode its case should show.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub index: f64,
    pub mode: FailureMode,
}

/// One threshold placed between two modes' runs.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Boundary {
    pub threshold: f64,
    pub lower_mode: String,
    pub lower_runs: usize,
    pub lower_mean: f64,
    pub lower_sd: f64,
    pub upper_mode: String,
    pub upper_runs: usize,
    pub upper_mean: f64,
    pub upper_sd: f64,
    /// Standard deviations from the threshold to each mean (infinite for groups without
    /// scatter).
    pub separation: f64,
}

/// The thresholds for a set of runs, and the boundaries they were placed at (none: the
/// threshold kept its value).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Derived {
    pub thresholds: ModeThresholds,
    pub gnawing: Option<Boundary>,
    pub climbing: Option<Boundary>,
}

/// Why no thresholds separate the runs.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ThresholdError {
    #[error(
        "the {lower} runs climb as high as the {upper} ones (mean climbing index {lower_mean:.3} \
         against {upper_mean:.3}): no threshold of the climbing index separates them"
    )]
    Unordered {
        lower: &'static str,
        upper: &'static str,
        lower_mean: f64,
        upper_mean: f64,
    },
    #[error(
        "the thresholds cross (gnawing below {gnawing_max:.3}, climbing from {climbing_min:.3}): \
         the climbing-gnawing band would be empty"
    )]
    Crossed { gnawing_max: f64, climbing_min: f64 },
}

fn boundary(
    samples: &[Sample],
    lower: FailureMode,
    upper: FailureMode,
) -> Result<Option<Boundary>, ThresholdError> {
    let of = |m: FailureMode| -> Vec<f64> {
        samples
            .iter()
            .filter(|s| s.mode == m && s.index.is_finite())
            .map(|s| s.index)
            .collect()
    };
    let (lo, hi) = (of(lower), of(upper));
    if lo.is_empty() || hi.is_empty() {
        return Ok(None);
    }
    let ((m_lo, s_lo), (m_hi, s_hi)) = (mean_sd(&lo), mean_sd(&hi));
    if m_lo >= m_hi {
        return Err(ThresholdError::Unordered {
            lower: lower.name(),
            upper: upper.name(),
            lower_mean: m_lo,
            upper_mean: m_hi,
        });
    }
    let spread = s_lo + s_hi;
    let (threshold, separation) = if spread > 0.0 {
        ((m_lo * s_hi + m_hi * s_lo) / spread, (m_hi - m_lo) / spread)
    } else {
        (0.5 * (m_lo + m_hi), f64::INFINITY)
    };
    Ok(Some(Boundary {
        threshold,
        lower_mode: lower.name().to_string(),
        lower_runs: lo.len(),
        lower_mean: m_lo,
        lower_sd: s_lo,
        upper_mode: upper.name().to_string(),
        upper_runs: hi.len(),
        upper_mean: m_hi,
        upper_sd: s_hi,
        separation,
    }))
}

/// The thresholds `samples` place (module docs), starting from `current` for a boundary
/// without runs on both sides. Runs of a planar joint (sliding) and runs without an index
/// (NaN) take no part.
pub fn derive(samples: &[Sample], current: ModeThresholds) -> Result<Derived, ThresholdError> {
    let gnawing = boundary(samples, FailureMode::Gnawing, FailureMode::ClimbingGnawing)?;
    let climbing = boundary(samples, FailureMode::ClimbingGnawing, FailureMode::Climbing)?;
    let thresholds = ModeThresholds {
        climbing_min_index: climbing
            .as_ref()
            .map_or(current.climbing_min_index, |b| b.threshold),
        gnawing_max_index: gnawing
            .as_ref()
            .map_or(current.gnawing_max_index, |b| b.threshold),
    };
    if thresholds.gnawing_max_index >= thresholds.climbing_min_index {
        return Err(ThresholdError::Crossed {
            gnawing_max: thresholds.gnawing_max_index,
            climbing_min: thresholds.climbing_min_index,
        });
    }
    Ok(Derived {
        thresholds,
        gnawing,
        climbing,
    })
}

/// How many of `samples` (with an index) `thresholds` give another mode than theirs.
pub fn misclassified(samples: &[Sample], thresholds: &ModeThresholds) -> usize {
    samples
        .iter()
        .filter(|s| s.index.is_finite())
        .filter(|s| thresholds.mode_of_index(Some(s.index)) != s.mode)
        .count()
}

/// The thresholds a calibration's validation packings place: derived on the first half of
/// the packings (the larger half for an odd count), counted on the other half.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Check {
    pub derived_on_seeds: Vec<u64>,
    pub checked_on_seeds: Vec<u64>,
    /// None when no thresholds separate the first half's runs (`error` says why).
    pub derived: Option<Derived>,
    pub error: Option<String>,
    /// Runs of the second half with a climbing index.
    pub checked_runs: usize,
    /// Of those, the ones the derived thresholds give another mode than their case's.
    pub misclassified: Option<usize>,
    /// The same count with the thresholds in use.
    pub misclassified_by_current: usize,
}

/// Each packing's runs as samples: the joint targets that name a mode (one per condition),
/// their per-packing climbing indices in `stats`, for the packings `keep` selects by
/// position.
fn samples(targets: &[&Target], stats: &[Stats], keep: impl Fn(usize) -> bool) -> Vec<Sample> {
    let mut seen: Vec<(f64, f64)> = vec![];
    let mut out = vec![];
    for (t, s) in targets.iter().zip(stats) {
        let condition = (t.angle_deg, t.normal_stress_mpa);
        let mode = t.mode.as_deref().and_then(FailureMode::from_name);
        let Some(mode) = mode.filter(|_| t.test == TestKind::JointShear) else {
            continue;
        };
        if seen.contains(&condition) {
            continue;
        }
        seen.push(condition);
        out.extend(
            s.climbing_indices
                .iter()
                .enumerate()
                .filter(|(i, _)| keep(*i))
                .map(|(_, &index)| Sample { index, mode }),
        );
    }
    out
}

/// [`Check`] of the validation statistics `stats` (one per target, over `seeds`); none
/// when no joint target names a mode or no run has a climbing index.
pub fn check(
    targets: &[&Target],
    stats: &[Stats],
    seeds: &[u64],
    current: ModeThresholds,
) -> Option<Check> {
    let half = seeds.len().div_ceil(2);
    let first = samples(targets, stats, |i| i < half);
    let second = samples(targets, stats, |i| i >= half);
    if first.iter().chain(&second).all(|s| !s.index.is_finite()) {
        return None;
    }
    let derived = derive(&first, current);
    Some(Check {
        derived_on_seeds: seeds[..half].to_vec(),
        checked_on_seeds: seeds[half..].to_vec(),
        checked_runs: second.iter().filter(|s| s.index.is_finite()).count(),
        misclassified: derived
            .as_ref()
            .ok()
            .map(|d| misclassified(&second, &d.thresholds)),
        misclassified_by_current: misclassified(&second, &current),
        error: derived.as_ref().err().map(ToString::to_string),
        derived: derived.ok(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use FailureMode::{Climbing, ClimbingGnawing, Gnawing};

    fn runs(mode: FailureMode, indices: &[f64]) -> Vec<Sample> {
        indices
            .iter()
            .map(|&index| Sample { index, mode })
            .collect()
    }

    #[test]
    fn thresholds_sit_equally_many_deviations_from_neighbouring_groups() {
        let mut s = runs(Gnawing, &[0.10, 0.14, 0.12]);
        s.extend(runs(ClimbingGnawing, &[0.40, 0.50, 0.60]));
        s.extend(runs(Climbing, &[0.80, 0.90]));
        let d = derive(&s, ModeThresholds::DEFAULT).unwrap();
        // Gnawing 0.12 (sd 0.02), climbing-gnawing 0.50 (sd 0.10):
        // t = (0.12 * 0.10 + 0.50 * 0.02) / 0.12 = 0.18333, 3.17 sd from each.
        let g = d.gnawing.as_ref().unwrap();
        assert!((g.threshold - 0.183_333).abs() < 1e-5, "{g:?}");
        assert!((g.separation - 0.38 / 0.12).abs() < 1e-9, "{g:?}");
        assert!(((g.threshold - g.lower_mean) / g.lower_sd - g.separation).abs() < 1e-9);
        assert!(((g.upper_mean - g.threshold) / g.upper_sd - g.separation).abs() < 1e-9);
        // Climbing 0.85 (sd 0.0707): t = (0.5 * 0.0707 + 0.85 * 0.1) / 0.1707 = 0.7050.
        let c = d.climbing.as_ref().unwrap();
        assert!((c.threshold - 0.705_0).abs() < 1e-4, "{c:?}");
        assert_eq!(d.thresholds.gnawing_max_index, g.threshold);
        assert_eq!(d.thresholds.climbing_min_index, c.threshold);
        assert_eq!(misclassified(&s, &d.thresholds), 0);
        // The default thresholds call 0.50 and 0.60 climbing.
        assert_eq!(misclassified(&s, &ModeThresholds::DEFAULT), 2);
    }

    #[test]
    fn a_boundary_without_runs_on_both_sides_keeps_its_threshold() {
        let mut s = runs(Gnawing, &[0.05]);
        s.extend(runs(ClimbingGnawing, &[0.35]));
        s.push(Sample {
            index: f64::NAN,
            mode: Climbing,
        });
        let d = derive(&s, ModeThresholds::DEFAULT).unwrap();
        assert!(
            (d.thresholds.gnawing_max_index - 0.2).abs() < 1e-12,
            "midpoint"
        );
        assert_eq!(
            d.thresholds.climbing_min_index,
            ModeThresholds::DEFAULT.climbing_min_index
        );
        assert!(d.climbing.is_none());
        assert_eq!(
            misclassified(&s, &d.thresholds),
            0,
            "the NaN run is not counted"
        );
    }

    #[test]
    fn groups_that_do_not_order_or_thresholds_that_cross_are_refused() {
        let mut s = runs(ClimbingGnawing, &[0.7, 0.8]);
        s.extend(runs(Climbing, &[0.6, 0.65]));
        let e = derive(&s, ModeThresholds::DEFAULT).unwrap_err();
        assert!(matches!(e, ThresholdError::Unordered { .. }), "{e}");
        assert!(
            e.to_string()
                .contains("climbing-gnawing runs climb as high"),
            "{e}"
        );
        // Gnawing runs above the current climbing threshold.
        let mut s = runs(Gnawing, &[0.55, 0.6]);
        s.extend(runs(ClimbingGnawing, &[0.9, 1.0]));
        let e = derive(&s, ModeThresholds::DEFAULT).unwrap_err();
        assert!(matches!(e, ThresholdError::Crossed { .. }), "{e}");
    }
}

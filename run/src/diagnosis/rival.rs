//! Two explanations the table cannot tell apart: the named one and a rival whose AICc on
//! the quantity lies within the decision margin
//! ([`SIGNIFICANT_DELTA_IC`]),
//! and the test that would tell them apart.
//!
//! The rival of a single effect is another single effect within the margin, or a set
//! without it within the margin of the greedy path (that effect, then its best
//! companion); the rival of a set is another set within the margin that does not hold it.
//! Where they differ: both fitted explanations predict the quantity over a grid of the
//! table's conditions (its angles, its lowest, middle and highest normal stress, its cycle
//! counts and amplitudes); the condition where their difference, in units of the
//! measurements' scatter, is largest is the test to run, and the condition column along
//! which that difference changes most is named.

use super::quantity::Judged;
use rockjoint_core::diagnose::criteria::SIGNIFICANT_DELTA_IC;
use rockjoint_core::diagnose::select::Evaluated;
use rockjoint_core::diagnose::verdict::{Pick, Rule};
use rockjoint_core::rom::model::predict;
use rockjoint_core::rom::{Condition, Observation, Quantity};

/// Where two explanations differ most.
#[derive(Clone, Copy, Debug)]
pub struct Apart {
    pub condition: Condition,
    /// The named explanation's prediction there (MPa).
    pub named_mpa: f64,
    /// The rival's (MPa).
    pub rival_mpa: f64,
    /// Their difference in units of the scatter at that strength.
    pub scatters: f64,
    /// The condition column along which the difference changes most.
    pub column: &'static str,
}

/// An explanation within the margin of the named one.
#[derive(Clone, Copy, Debug)]
pub struct Rival {
    pub pick: Pick,
    /// Its AICc on the quantity, against the model.
    pub delta_ic: f64,
    /// What it is compared with: the named explanation's AICc, or the greedy path's.
    pub against_delta_ic: f64,
    pub apart: Option<Apart>,
}

/// The rival of `j`'s verdict, if any.
pub fn rival(j: &Judged, data: &[Observation]) -> Option<Rival> {
    let q = j.quantity;
    let v = j.verdict;
    if !matches!(
        v.rule,
        Rule::Effect | Rule::Combination | Rule::NoiseFloor | Rule::SmallGain
    ) {
        return None;
    }
    let credible = |significant: bool| significant || v.rule == Rule::SmallGain;
    let (named, pick): (&Evaluated, Option<(Pick, f64)>) = match (v.effect, v.combination) {
        (Some(i), _) => {
            let e = &j.effects[i];
            let greedy = j
                .combinations
                .iter()
                .filter(|c| c.significant && c.effects.len() == 2 && c.holds(e.effect))
                .map(|c| c.delta_ic)
                .fold(e.delta_ic, f64::min);
            let single = j
                .effects
                .iter()
                .enumerate()
                .filter(|(k, o)| *k != i && o.acts && credible(o.significant))
                .filter(|(_, o)| o.delta_ic < e.delta_ic + SIGNIFICANT_DELTA_IC)
                .map(|(k, o)| (Pick::Effect(k), o.delta_ic, e.delta_ic));
            let set = j
                .combinations
                .iter()
                .enumerate()
                .filter(|(_, c)| credible(c.significant) && !c.holds(e.effect))
                .filter(|(_, c)| c.delta_ic < greedy + SIGNIFICANT_DELTA_IC)
                .map(|(k, c)| (Pick::Combination(k), c.delta_ic, greedy));
            let best = single.chain(set).min_by(|a, b| a.1.total_cmp(&b.1));
            (&e.evaluated, best.map(|(p, d, against)| (p, d - against)))
        }
        (_, Some(i)) => {
            let c = &j.combinations[i];
            let best = j
                .combinations
                .iter()
                .enumerate()
                .filter(|(k, o)| *k != i && credible(o.significant))
                .filter(|(_, o)| !c.effects.iter().all(|e| o.holds(*e)))
                .filter(|(_, o)| o.delta_ic < c.delta_ic + SIGNIFICANT_DELTA_IC)
                .min_by(|a, b| a.1.delta_ic.total_cmp(&b.1.delta_ic))
                .map(|(k, o)| (Pick::Combination(k), o.delta_ic - c.delta_ic));
            (&c.evaluated, best)
        }
        _ => return None,
    };
    let (pick, gap) = pick?;
    let other = match pick {
        Pick::Effect(k) => &j.effects[k].evaluated,
        Pick::Combination(k) => &j.combinations[k].evaluated,
    };
    let delta_ic = match pick {
        Pick::Effect(k) => j.effects[k].delta_ic,
        Pick::Combination(k) => j.combinations[k].delta_ic,
    };
    let scatter = if j.floor.scatter.relative_sd.is_finite() {
        j.floor.scatter.relative_sd
    } else {
        j.floor.relative_rmse
    };
    Some(Rival {
        pick,
        delta_ic,
        against_delta_ic: delta_ic - gap,
        apart: apart(q, named, other, data, scatter),
    })
}

/// The distinct finite values of one condition column, sorted.
fn levels(data: &[Observation], f: impl Fn(&Condition) -> f64) -> Vec<f64> {
    let mut v: Vec<f64> = data
        .iter()
        .map(|o| f(&o.condition))
        .filter(|x| x.is_finite())
        .collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// The grid of conditions and where the two fits differ most.
fn apart(
    q: Quantity,
    a: &Evaluated,
    b: &Evaluated,
    data: &[Observation],
    scatter: f64,
) -> Option<Apart> {
    let angles = levels(data, |c| c.angle_deg);
    let stresses = {
        let s = levels(data, |c| c.normal_stress_mpa);
        let (lo, hi) = (*s.first()?, *s.last()?);
        let mut v = vec![lo, 0.5 * (lo + hi), hi];
        v.dedup();
        v
    };
    let cycles = levels(data, |c| c.cycles);
    let amplitudes: Vec<f64> = levels(data, |c| c.amplitude)
        .into_iter()
        .filter(|&x| x > 0.0)
        .collect();
    let value = |e: &Evaluated, c: &Condition| {
        let p = predict(&e.spec, &e.fit.params, c);
        match q {
            Quantity::Peak => p.peak_mpa,
            Quantity::Residual => p.residual_mpa,
        }
    };
    let gap = |c: &Condition| {
        let (x, y) = (value(a, c), value(b, c));
        let size = 0.5 * (x.abs() + y.abs());
        (x, y, (x - y).abs() / (scatter.max(1e-6) * size.max(1e-9)))
    };
    let mut best: Option<(Condition, f64, f64, f64)> = None;
    for &angle_deg in &angles {
        for &normal_stress_mpa in &stresses {
            for &n in &cycles {
                let amps = if n > 0.0 && !amplitudes.is_empty() {
                    amplitudes.clone()
                } else {
                    vec![0.0]
                };
                for amplitude in amps {
                    let c = Condition {
                        angle_deg,
                        normal_stress_mpa,
                        amplitude,
                        cycles: n,
                    };
                    let (x, y, z) = gap(&c);
                    if z.is_finite() && best.is_none_or(|b| z > b.3) {
                        best = Some((c, x, y, z));
                    }
                }
            }
        }
    }
    let (condition, named_mpa, rival_mpa, scatters) = best?;
    // The column along which the difference changes most, the others held there.
    let spread = |vary: &dyn Fn(f64) -> Condition, values: &[f64]| {
        let d: Vec<f64> = values.iter().map(|&x| gap(&vary(x)).2).collect();
        let lo = d.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = d.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        hi - lo
    };
    let columns: [(&'static str, f64); 3] = [
        (
            "angle_deg",
            spread(
                &|x| Condition {
                    angle_deg: x,
                    ..condition
                },
                &angles,
            ),
        ),
        (
            "normal_stress_mpa",
            spread(
                &|x| Condition {
                    normal_stress_mpa: x,
                    ..condition
                },
                &stresses,
            ),
        ),
        (
            "cycles",
            spread(
                &|x| Condition {
                    cycles: x,
                    amplitude: if x > 0.0 && condition.amplitude == 0.0 {
                        amplitudes.first().copied().unwrap_or(0.0)
                    } else if x == 0.0 {
                        0.0
                    } else {
                        condition.amplitude
                    },
                    ..condition
                },
                &cycles,
            ),
        ),
    ];
    let column = columns
        .iter()
        .filter(|c| c.1.is_finite())
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map_or("angle_deg", |c| c.0);
    Some(Apart {
        condition,
        named_mpa,
        rival_mpa,
        scatters,
        column,
    })
}

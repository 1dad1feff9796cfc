//! The judgement of one quantity in words: the verdict's explanation, the decision path,
//! a column term's size, what a set of effects adds, the rival and the test that tells
//! them apart, the rows that would settle weak evidence.

use super::columns::TableColumn;
use super::quantity::Judged;
use super::report::VerdictOut;
use super::rival::Rival;
use rockjoint_core::diagnose::criteria::{MIN_ERROR_CUT, SIGNIFICANT_DELTA_IC, SUPPORT_DELTA_IC};
use rockjoint_core::diagnose::noise::{FloorKind, Source, FLOOR_ALPHA};
use rockjoint_core::diagnose::select::{points_for_margin, Evaluated};
use rockjoint_core::diagnose::verdict::{Pick, Rule};
use rockjoint_core::rom::effects::CATALOGUE;

/// Most rows a projection looks at, as a multiple of the table's.
const MAX_ROWS_FACTOR: usize = 20;

fn pct_of(x: f64, of: f64) -> f64 {
    100.0 * (x - of) / of
}

fn name(e: usize) -> &'static str {
    CATALOGUE[e].name()
}

/// "`a`", "`a` and `b`", "`a`, `b` and `c`".
pub fn listed(effects: &[usize]) -> String {
    let names: Vec<String> = effects.iter().map(|&e| format!("`{}`", name(e))).collect();
    match names.len() {
        0 => String::new(),
        1 => names[0].clone(),
        n => format!("{} and {}", names[..n - 1].join(", "), names[n - 1]),
    }
}

/// The effects of a pick.
pub fn effects_of(j: &Judged, p: Pick) -> Vec<usize> {
    match p {
        Pick::Effect(k) => vec![j.effects[k].effect],
        Pick::Combination(k) => j.combinations[k].effects.clone(),
    }
}

fn evaluated_of(j: &Judged, p: Pick) -> (&Evaluated, f64) {
    match p {
        Pick::Effect(k) => (&j.effects[k].evaluated, j.effects[k].delta_ic),
        Pick::Combination(k) => (&j.combinations[k].evaluated, j.combinations[k].delta_ic),
    }
}

/// The verdict's pick (effect or set), if it names one.
fn pick(j: &Judged) -> Option<Pick> {
    match (j.verdict.effect, j.verdict.combination) {
        (Some(k), _) => Some(Pick::Effect(k)),
        (_, Some(k)) => Some(Pick::Combination(k)),
        _ => None,
    }
}

pub fn scatter_words(s: Source) -> &'static str {
    match s {
        Source::Given => "as given by --noise-pct",
        Source::Replicates => "from replicate tests",
        Source::Reference => "from the over-flexible reference fit",
        Source::Unavailable => "no estimate: too few rows for a reference fit",
    }
}

/// The floor test in a clause: "chi-square 61.2 on 55 dof, p = 0.26".
fn floor_clause(j: &Judged) -> String {
    let f = &j.floor;
    match f.kind {
        _ if f.p_value.is_nan() => "no floor test".to_string(),
        FloorKind::ChiSquare => format!(
            "chi-square {:.1} on {} dof, p = {:.2e}",
            f.statistic, f.dof, f.p_value
        ),
        FloorKind::LackOfFit {
            dof_numerator,
            dof_denominator,
        } => format!(
            "lack-of-fit F {:.2} on ({dof_numerator}, {dof_denominator}) dof, p = {:.2e}",
            f.statistic, f.p_value
        ),
    }
}

/// The scatter in a clause: "3.1 %, from replicate tests".
fn scatter_clause(j: &Judged) -> String {
    let f = &j.floor;
    if f.scatter.source == Source::Unavailable {
        return scatter_words(f.scatter.source).to_string();
    }
    format!(
        "{:.1} %, {}",
        100.0 * f.scatter.relative_sd,
        scatter_words(f.scatter.source)
    )
}

/// A column term's fitted factor in words.
pub fn column_size(j: &Judged, c: &super::quantity::ColumnTried, cols: &[TableColumn]) -> String {
    use rockjoint_core::diagnose::column_term::{ColumnForm, ColumnTerm};
    let col = &cols[c.column];
    let n = j.model.spec.param_count();
    let p = &c.evaluated.fit.params.values[n..c.evaluated.fit.params.len];
    let what = format!("{} strength", j.quantity.as_str());
    match c.form {
        ColumnForm::Levels { .. } => {
            let parts: Vec<String> = col
                .labels
                .iter()
                .enumerate()
                .skip(1)
                .map(|(k, l)| format!("x {:.2} where `{}` = {l}", p[k - 1], col.name))
                .collect();
            format!(
                "{what} {} (against `{}` = {})",
                parts.join(", "),
                col.name,
                col.labels[0]
            )
        }
        form => {
            let term = ColumnTerm {
                values: &col.values,
                form,
                quantity: j.quantity,
            };
            let (lo, hi) = col.range();
            format!(
                "{what} x {:.2} at `{}` = {lo} to x {:.2} at {hi} ({form})",
                term.factor_at(p, lo),
                col.name,
                term.factor_at(p, hi),
                form = form.as_str()
            )
        }
    }
}

/// What each member of a set adds given the others: its AICc and RMSE against the set
/// without it.
fn each_adds(j: &Judged, set: &[usize], e: &Evaluated, delta_ic: f64) -> String {
    let q = j.quantity;
    let parts: Vec<String> = set
        .iter()
        .map(|&member| {
            let rest: Vec<usize> = set.iter().copied().filter(|&x| x != member).collect();
            let without = if rest.len() == 1 {
                j.effects
                    .iter()
                    .find(|s| s.effect == rest[0])
                    .map(|s| (&s.evaluated, s.delta_ic))
            } else {
                j.combinations
                    .iter()
                    .find(|c| c.effects == rest)
                    .map(|c| (&c.evaluated, c.delta_ic))
            };
            match without {
                Some((w, d)) => format!(
                    "`{}` given {} lowers AICc by {:.1} and the RMSE from {:.3} to {:.3} MPa",
                    name(member),
                    listed(&rest),
                    d - delta_ic,
                    w.score(q).rmse_mpa,
                    e.score(q).rmse_mpa
                ),
                None => format!(
                    "`{}` cannot be fitted without {} (it needs it, or the table cannot hold it alone)",
                    name(member),
                    listed(&rest)
                ),
            }
        })
        .collect();
    parts.join("; ")
}

/// The rows that would settle weak evidence for `p`, if new rows behave like these.
fn rows_to_settle(j: &Judged, p: Pick) -> Option<usize> {
    let q = j.quantity;
    let (e, _) = evaluated_of(j, p);
    let (m, s) = (j.model.score(q), e.score(q));
    let n = m.points;
    let max = MAX_ROWS_FACTOR * n.max(1);
    let by_margin = points_for_margin(
        n,
        m.rss,
        j.model.fit.free_params,
        s.rss,
        e.fit.free_params,
        max,
    )?;
    let by_floor = if j.floor.p_value.is_nan() {
        by_margin
    } else {
        (n..=max).find(|&k| j.floor.p_value_with(k) < FLOOR_ALPHA)?
    };
    Some(by_margin.max(by_floor))
}

/// The rival and where to test, in a sentence.
fn rival_words(j: &Judged, r: &Rival) -> String {
    let q = j.quantity.as_str();
    let mut s = format!(
        " But {} {} it about as well (AICc {:+.1} against {:+.1}, within the margin of {SIGNIFICANT_DELTA_IC}): the table cannot tell them apart.",
        listed(&effects_of(j, r.pick)),
        if effects_of(j, r.pick).len() > 1 { "explain" } else { "explains" },
        r.delta_ic,
        r.against_delta_ic
    );
    if let Some(a) = &r.apart {
        let c = &a.condition;
        s.push_str(&format!(
            " They differ most at {} deg, {:.2} MPa, N = {}{}: {q} strength {:.3} MPa against {:.3} MPa, {:.1} times the scatter; tests there, varied along `{}`, would settle it.",
            c.angle_deg,
            c.normal_stress_mpa,
            c.cycles,
            if c.cycles > 0.0 {
                format!(", A = {}", c.amplitude)
            } else {
                String::new()
            },
            a.named_mpa,
            a.rival_mpa,
            a.scatters,
            a.column
        ));
    }
    s
}

/// For structure along a column the model reads: the effects acting along it and why
/// none passed.
fn why_none_along(j: &Judged, column: &str) -> String {
    let q = j.quantity;
    let m = j.model.score(q);
    let parts: Vec<String> = CATALOGUE
        .iter()
        .enumerate()
        .filter(|(_, e)| e.reads().contains(&column) && e.acts_on().contains(&q))
        .map(|(i, e)| {
            if j.model.spec.contains(i) {
                return format!("`{}` is in the model", e.name());
            }
            match j.effects.iter().find(|t| t.effect == i) {
                None => format!(
                    "`{}` needs {} first",
                    e.name(),
                    e.requires()
                        .iter()
                        .map(|r| format!("`{r}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
                Some(t) => {
                    let s = t.evaluated.score(q);
                    let cut = 1.0 - s.rmse_mpa / m.rmse_mpa;
                    let mut why = vec![];
                    if t.delta_ic >= -SIGNIFICANT_DELTA_IC {
                        why.push(format!("AICc only {:+.1}", t.delta_ic));
                    }
                    if s.cv_rmse_mpa.partial_cmp(&m.cv_rmse_mpa) != Some(std::cmp::Ordering::Less) {
                        why.push("no lower cross-validated error".to_string());
                    }
                    if cut < MIN_ERROR_CUT {
                        why.push(format!("cuts the RMSE by {:.0} %", 100.0 * cut));
                    }
                    if why.is_empty() {
                        why.push("passes, but another candidate was preferred".into());
                    }
                    format!("`{}`: {}", e.name(), why.join(", "))
                }
            }
        })
        .collect();
    if parts.is_empty() {
        return format!(" No catalogue effect acts along `{column}`.");
    }
    format!(
        " The catalogue effects acting along `{column}`: {}.",
        parts.join("; ")
    )
}

/// The verdict on one quantity, in words.
pub fn quantity_verdict(j: &Judged, cols: &[TableColumn], rival: Option<&Rival>) -> VerdictOut {
    let q = j.quantity.as_str();
    let m = j.model.score(j.quantity);
    let v = j.verdict;
    let f = &j.floor;
    let floor_body = format!(
        "current model's {q} misfit ({:.1} %) {} the measurements' scatter ({}; {}).",
        100.0 * f.relative_rmse,
        if f.at_floor {
            "is within"
        } else if f.p_value.is_nan() {
            "cannot be judged against"
        } else {
            "stands above"
        },
        scatter_clause(j),
        floor_clause(j)
    );
    let floor_words = format!("The {floor_body}");
    let gain = |p: Pick| {
        let (e, d) = evaluated_of(j, p);
        let s = e.score(j.quantity);
        format!(
            "takes the {q} RMSE from {:.3} to {:.3} MPa ({:+.0} %), cross-validated {:.3} -> {:.3} MPa, AICc {:+.1}",
            m.rmse_mpa,
            s.rmse_mpa,
            pct_of(s.rmse_mpa, m.rmse_mpa),
            m.cv_rmse_mpa,
            s.cv_rmse_mpa,
            d
        )
    };
    let rival_text = rival.map_or(String::new(), |r| rival_words(j, r));
    let explanation = match (v.rule, pick(j)) {
        (Rule::NoiseFloor, Some(p)) | (Rule::SmallGain, Some(p)) => {
            let set = effects_of(j, p);
            let why = if v.rule == Rule::NoiseFloor {
                format!("but the misfit is within the measurements' scatter ({}; {})", scatter_clause(j), floor_clause(j))
            } else {
                format!(
                    "but the gain falls short of the margin (AICc lower by more than {SIGNIFICANT_DELTA_IC}; it has some support, more than {SUPPORT_DELTA_IC})"
                )
            };
            let settle = match rows_to_settle(j, p) {
                Some(n) if n > m.points => format!(
                    " About {} more rows like these ({n} in all) would settle it.",
                    n - m.points
                ),
                Some(_) => String::new(),
                None => format!(
                    " No count of rows like these, up to {MAX_ROWS_FACTOR} times the table, would settle it: tests where the candidates differ would."
                ),
            };
            format!(
                "weak evidence for {} in the {q} strength: adding {} {}, {why}.{settle}{rival_text}",
                listed(&set),
                if set.len() > 1 { "them" } else { "it" },
                gain(p),
            )
        }
        (Rule::NoiseFloor, None) => format!(
            "the {q} strength needs nothing: its misfit ({:.1} %, RMSE {:.3} MPa) is within the measurements' scatter ({}; {}).",
            100.0 * f.relative_rmse,
            m.rmse_mpa,
            scatter_clause(j),
            floor_clause(j)
        ),
        (Rule::Column, _) => {
            let c = &j.columns[v.column.unwrap_or(0)];
            let s = c.evaluated.score(j.quantity);
            let best = j
                .effects
                .iter()
                .filter(|e| e.significant)
                .min_by(|a, b| a.delta_ic.total_cmp(&b.delta_ic));
            format!(
                "unexplained structure in the {q} strength: {}; no effect in the catalogue explains it. A column term on `{}` takes the {q} RMSE from {:.3} to {:.3} MPa (cross-validated {:.3} -> {:.3}, AICc {:+.1}){}. Look for the mechanism behind this column, or add it as an effect (docs/extending-rom.md). {floor_words}",
                column_size(j, c, cols),
                cols[c.column].name,
                m.rmse_mpa,
                s.rmse_mpa,
                m.cv_rmse_mpa,
                s.cv_rmse_mpa,
                c.delta_ic,
                best.map_or(String::new(), |e| format!(
                    "; the best effect, `{}`, only reaches AICc {:+.1}",
                    name(e.effect),
                    e.delta_ic
                ))
            )
        }
        (Rule::Effect, Some(p)) => {
            let fx = CATALOGUE[effects_of(j, p)[0]];
            format!(
                "missing effect `{}` in the {q} strength: {}. Adding it {}.{rival_text} {floor_words}",
                fx.name(),
                fx.mechanism(),
                gain(p)
            )
        }
        (Rule::Combination, Some(p)) => {
            let set = effects_of(j, p);
            let (e, d) = evaluated_of(j, p);
            let mechanisms: Vec<String> = set
                .iter()
                .map(|&x| format!("`{}`: {}", name(x), CATALOGUE[x].mechanism()))
                .collect();
            format!(
                "missing effects {}, together, in the {q} strength ({}). Adding them together {}, more than any one effect followed by its best companion; {}.{rival_text} {floor_words}",
                listed(&set),
                mechanisms.join("; "),
                gain(p),
                each_adds(j, &set, e, d)
            )
        }
        (Rule::Trend, _) => {
            let t = &j.trends[v.covariate.unwrap_or(0)];
            format!(
                "unexplained structure in the {q} strength: its residuals follow `{}` (slope {:+.4} MPa per unit, p = {:.1e}){}, and no effect in the catalogue explains it.{} Look for the mechanism behind this column, or add it as an effect (docs/extending-rom.md). {floor_words}",
                t.name,
                t.trend.slope,
                t.trend.p_value,
                if t.in_model { "" } else { ", a column the model does not use" },
                if t.in_model { why_none_along(j, &t.name) } else { String::new() }
            )
        }
        _ => format!(
            "no missing effect found in the {q} strength: no candidate acting on it lowers its AICc by more than {SIGNIFICANT_DELTA_IC} with a lower cross-validated error and cuts its RMSE by {:.0} % or more, and its residuals follow no column; RMSE {:.3} MPa. {}",
            100.0 * MIN_ERROR_CUT,
            m.rmse_mpa,
            if f.at_floor || f.p_value.is_nan() {
                floor_words
            } else {
                format!("But the {floor_body} Something is missing that neither the catalogue, nor a column term, nor a linear trend in one column captures (too few distinct conditions to tell more?).")
            }
        ),
    };
    let covariate = match v.rule {
        Rule::Column => v.column.map(|k| cols[j.columns[k].column].name.clone()),
        Rule::NoiseFloor => v.column.map(|k| cols[j.columns[k].column].name.clone()),
        Rule::Trend => v.covariate.map(|k| j.trends[k].name.clone()),
        _ => None,
    };
    let pointed: Vec<String> = pick(j)
        .map(|p| effects_of(j, p))
        .unwrap_or_default()
        .into_iter()
        .map(|e| name(e).to_string())
        .collect();
    VerdictOut {
        kind: v.kind.as_str().into(),
        effect: pointed.first().cloned(),
        effects: pointed,
        covariate,
        explanation,
        quantity: Some(q.into()),
        rule: Some(v.rule.as_str().into()),
        rival: rival.map(|r| super::report::RivalOut {
            effects: effects_of(j, r.pick)
                .into_iter()
                .map(|e| name(e).to_string())
                .collect(),
            delta_ic: r.delta_ic,
            against_delta_ic: r.against_delta_ic,
            test_condition: r.apart.map(|a| super::report::ConditionOut {
                angle_deg: a.condition.angle_deg,
                normal_stress_mpa: a.condition.normal_stress_mpa,
                amplitude: a.condition.amplitude,
                cycles: a.condition.cycles,
            }),
            named_mpa: r.apart.map(|a| a.named_mpa),
            rival_mpa: r.apart.map(|a| a.rival_mpa),
            scatters: r.apart.map(|a| a.scatters),
            column: r.apart.map(|a| a.column.to_string()),
        }),
        rows_to_settle: match (v.kind, pick(j)) {
            (rockjoint_core::diagnose::VerdictKind::WeakEvidence, Some(p)) => rows_to_settle(j, p),
            _ => None,
        },
    }
}

/// Three or four lines a lab engineer can follow: the floor test, what passed, the rule.
pub fn decision_lines(j: &Judged, cols: &[TableColumn]) -> Vec<String> {
    let q = j.quantity.as_str();
    let m = j.model.score(j.quantity);
    let f = &j.floor;
    let reference = j.reference.as_ref().map_or(String::new(), |r| {
        let mut parts: Vec<String> = r
            .effects
            .iter()
            .map(|&e| format!("`{}`", name(e)))
            .collect();
        parts.extend(
            r.columns
                .iter()
                .map(|&c| format!("a `{}` term", cols[c].name)),
        );
        format!(
            " (the reference: the model with {}, {} parameters{})",
            if parts.is_empty() {
                "nothing added".to_string()
            } else {
                parts.join(", ")
            },
            r.params,
            if r.left_out > 0 {
                format!("; {} addition(s) left out for want of rows", r.left_out)
            } else {
                String::new()
            }
        )
    });
    let mut out = vec![format!(
        "{q} strength ({} points, fitted on {}{}): misfit {:.1} % (RMSE {:.3} MPa) against a scatter of {}{reference}: {} {} {FLOOR_ALPHA}, so {}.",
        m.points,
        j.fitted_on,
        if j.added.is_empty() {
            String::new()
        } else {
            format!(", with {} added for the peak", listed(&j.added))
        },
        100.0 * f.relative_rmse,
        m.rmse_mpa,
        scatter_clause(j),
        floor_clause(j),
        if f.at_floor { ">=" } else { "<" },
        if f.at_floor {
            "at the noise floor"
        } else if f.p_value.is_nan() {
            "no floor"
        } else {
            "above the noise floor"
        }
    )];
    let passing = |names: Vec<String>| {
        if names.is_empty() {
            "none".to_string()
        } else {
            names.join(", ")
        }
    };
    let effects = passing(
        j.effects
            .iter()
            .filter(|e| e.significant)
            .map(|e| format!("`{}` {:+.1}", name(e.effect), e.delta_ic))
            .collect(),
    );
    let sets = passing(
        j.combinations
            .iter()
            .filter(|c| c.significant)
            .take(4)
            .map(|c| format!("{} {:+.1}", listed(&c.effects), c.delta_ic))
            .collect(),
    );
    let columns = passing(
        j.columns
            .iter()
            .filter(|c| c.significant)
            .map(|c| format!("`{}` {:+.1}", cols[c.column].name, c.delta_ic))
            .collect(),
    );
    let skipped: Vec<String> = j
        .effects
        .iter()
        .filter(|e| !e.acts && e.delta_ic < -SIGNIFICANT_DELTA_IC)
        .map(|e| format!("`{}`", name(e.effect)))
        .collect();
    out.push(format!(
        "  passing on the {q} points (AICc lower by more than {SIGNIFICANT_DELTA_IC}, lower cross-validated error, RMSE cut by at least {:.0} %): effects {effects}; sets of effects {sets}; column terms {columns}{}.",
        100.0 * MIN_ERROR_CUT,
        if skipped.is_empty() {
            String::new()
        } else {
            format!(
                " ({} also lower(s) it but act(s) on the other strength only: not credited)",
                skipped.join(", ")
            )
        }
    ));
    out.push(format!(
        "  rule: {}",
        match j.verdict.rule {
            Rule::NoiseFloor if pick(j).is_some() || j.verdict.column.is_some() =>
                "a candidate passes, but the misfit is within the scatter: weak evidence, with the rows that would settle it.",
            Rule::NoiseFloor => "the misfit is within the scatter: no missing effect.",
            Rule::Column => "a column term passes and beats every passing effect by more than 10 in AICc and in cross-validation: unexplained structure.",
            Rule::Effect => "the best passing effect is named: no set of effects without it beats it with its best companion, and no column term beats it, by more than 10 in AICc and in cross-validation.",
            Rule::Combination => "a set of effects passes and beats the best single effect with its best companion by more than 10 in AICc and in cross-validation: the set is named.",
            Rule::Trend => "nothing passes, but the residuals follow a column (Bonferroni-corrected trend test, alpha 0.01).",
            Rule::SmallGain => "nothing passes; the best candidate has some support (AICc lower by more than 2, lower cross-validated error, the error cut): weak evidence.",
            Rule::Nothing => "nothing passes and the residuals follow no column: no missing effect.",
        }
    ));
    out
}

//! Which physical effect is the model missing? The report of `rockjoint diagnose` (its
//! JSON fields), for a ROM model of a strength table.
//!
//! Calibrates the current model to the measurements, then each admissible candidate effect
//! added to it with every parameter refitted, and ranks them by AICc and 10-fold
//! cross-validated RMSE (`rockjoint_core::diagnose`). The verdict names the missing
//! effect, says that none is missing, or names the column the residuals still follow when
//! no candidate explains it.
//!
//! Peak and residual strength are judged apart ([`quantity`]), each against the noise
//! floor of its measurements first, and the columns the model does not read compete with
//! the catalogue as column terms ([`columns`]); the verdict names the quantity it is about,
//! and `decision` says in plain words which rule decided, with its numbers.
//!
//! This file is the procedure, top to bottom (fit the current model, then every candidate,
//! judge each quantity, decide, say why); the JSON schema is [`report`].

pub mod columns;
pub mod quantity;
pub mod report;

pub use report::*;

use crate::error::InputError;
use crate::measurements::Table;
use crate::rom_file;
use crate::rom_model::{describe, trends};
use rockjoint_core::diagnose::{self, VerdictKind};
use rockjoint_core::rom::effects::CATALOGUE;
use rockjoint_core::rom::{ModelSpec, Params};

pub fn names(spec: &ModelSpec) -> Vec<String> {
    spec.effects()
        .map(|i| CATALOGUE[i].name().to_string())
        .collect()
}

/// Diagnoses `table` with the model named by `args` (scatter from the table).
pub fn report_with(
    spec: &ModelSpec,
    start: Option<&Params>,
    how: &str,
    table: &Table,
) -> Result<Report, InputError> {
    report_full(spec, start, how, table, None)
}

/// The checked `--noise-pct`, as a fraction.
fn noise_fraction(noise_pct: Option<f64>) -> Result<Option<f64>, InputError> {
    match noise_pct {
        Some(p) if !(p.is_finite() && p > 0.0 && p < 100.0) => Err(InputError(format!(
            "--noise-pct {p}: must be a percentage in (0, 100)"
        ))),
        p => Ok(p.map(|p| p / 100.0)),
    }
}

fn pct_of(x: f64, of: f64) -> f64 {
    100.0 * (x - of) / of
}

/// [`report_with`] with a known scatter (`noise_pct`, % of the strength).
pub fn report_full(
    spec: &ModelSpec,
    start: Option<&Params>,
    how: &str,
    table: &Table,
    noise_pct: Option<f64>,
) -> Result<Report, InputError> {
    let given = noise_fraction(noise_pct)?;
    let spec = *spec;
    let data = table.observations();
    let d = diagnose::diagnose(&spec, &data, start)
        .map_err(|e| InputError(format!("{}: {e}", table.path.display())))?;
    let rom = rom_file::Rom {
        spec,
        params: d.model.fit.params,
    };
    let trends = trends(&rom, table);
    let scatter = replicate_scatter(table);
    let (cols, columns_skipped) = columns::candidates(table, |c| crate::rom_model::reads(&spec, c));
    let noise = quantity::Noise {
        given,
        columns: &cols,
        table,
    };
    let judged = quantity::judge_all(&spec, start, &data, &noise, &d)?;
    let model = ModelOut {
        effects: names(&spec),
        rmse_mpa: d.model.rmse_mpa,
        cv_rmse_mpa: d.model.cv_rmse_mpa,
        aicc: d.model.aicc,
        description: format!(
            "{}, {how}, fitted to {} ({} rows)",
            describe(&spec),
            table.path.display(),
            table.rows.len()
        ),
    };
    let mut by_cv: Vec<usize> = (0..d.candidates.len()).collect();
    by_cv.sort_by(|&a, &b| {
        d.candidates[a]
            .evaluated
            .cv_rmse_mpa
            .total_cmp(&d.candidates[b].evaluated.cv_rmse_mpa)
            .then(a.cmp(&b))
    });
    let candidates: Vec<CandidateOut> = d
        .candidates
        .iter()
        .enumerate()
        .map(|(k, c)| CandidateOut {
            cv_rank: by_cv.iter().position(|&j| j == k).map_or(0, |p| p + 1),
            effect: CATALOGUE[c.effect].name().into(),
            rmse_mpa: c.evaluated.rmse_mpa,
            cv_rmse_mpa: c.evaluated.cv_rmse_mpa,
            delta_ic: c.delta_ic,
            significant: c.significant,
            mechanism: CATALOGUE[c.effect].mechanism().into(),
            acts_on: CATALOGUE[c.effect]
                .acts_on()
                .iter()
                .map(|q| q.as_str().to_string())
                .collect(),
            fitted: None,
        })
        .collect();

    let mut quantities = Vec::new();
    let mut column_terms = Vec::new();
    let mut decision = Vec::new();
    for j in &judged {
        let q = j.quantity.as_str();
        for c in &j.columns {
            column_terms.push(ColumnTermOut {
                column: cols[c.column].name.clone(),
                quantity: q.into(),
                rmse_mpa: c.evaluated.score(j.quantity).rmse_mpa,
                cv_rmse_mpa: Some(c.evaluated.score(j.quantity).cv_rmse_mpa)
                    .filter(|v| !v.is_nan()),
                delta_ic: c.delta_ic,
                form: c.form.as_str().into(),
                size: column_size(j, c, &cols),
                significant: c.significant,
            });
        }
        decision.extend(decision_lines(j, &cols));
        quantities.push(QuantityOut {
            quantity: q.into(),
            fitted_on: j.fitted_on.into(),
            added_effect: j.added.map(|e| CATALOGUE[e].name().into()),
            points: j.model.score(j.quantity).points,
            rmse_mpa: j.model.score(j.quantity).rmse_mpa,
            cv_rmse_mpa: j.model.score(j.quantity).cv_rmse_mpa,
            noise: NoiseOut {
                source: j.floor.scatter.source.as_str().into(),
                scatter_pct: 100.0 * j.floor.scatter.relative_sd,
                misfit_pct: 100.0 * j.floor.relative_rmse,
                chi_square: j.floor.chi_square,
                dof: j.floor.dof,
                p_value: j.floor.p_value,
                at_floor: j.floor.at_floor,
            },
            candidates: j
                .effects
                .iter()
                .map(|e| QuantityCandidateOut {
                    effect: CATALOGUE[e.effect].name().into(),
                    acts_on_quantity: e.acts,
                    rmse_mpa: e.evaluated.score(j.quantity).rmse_mpa,
                    cv_rmse_mpa: e.evaluated.score(j.quantity).cv_rmse_mpa,
                    delta_ic: e.delta_ic,
                    significant: e.significant,
                })
                .collect(),
            verdict: quantity_verdict(j, &cols),
        });
    }
    // The verdict: the first strength with a finding (peak first), else the peak's.
    let pick = quantities
        .iter()
        .position(|q| q.verdict.kind != VerdictKind::NoMissingEffect.as_str())
        .unwrap_or(0);
    let mut verdict = quantities[pick].verdict.clone();
    for (_, other) in quantities.iter().enumerate().filter(|(k, _)| *k != pick) {
        verdict
            .explanation
            .push_str(&format!(" Meanwhile, {}", other.verdict.explanation));
    }
    Ok(Report {
        data_file: table.path.display().to_string(),
        rows: table.rows.len(),
        replicate_scatter_mpa: scatter,
        model,
        candidates,
        verdict,
        trends: trend_outs(&trends),
        quantities,
        column_terms,
        columns_skipped,
        decision,
    })
}

/// A column term's fitted factor in words.
fn column_size(
    j: &quantity::Judged,
    c: &quantity::ColumnTried,
    cols: &[columns::TableColumn],
) -> String {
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

/// The verdict on one quantity, in words.
fn quantity_verdict(j: &quantity::Judged, cols: &[columns::TableColumn]) -> VerdictOut {
    use rockjoint_core::diagnose::verdict::Rule;
    let q = j.quantity.as_str();
    let m = j.model.score(j.quantity);
    let v = j.verdict;
    let f = &j.floor;
    let explanation = match v.rule {
        Rule::NoiseFloor => format!(
            "the {q} strength needs nothing: its misfit ({:.1} %, RMSE {:.3} MPa) is within the measurements' scatter ({:.1} %, {}): chi-square {:.1} on {} dof, p = {:.2}.",
            100.0 * f.relative_rmse,
            m.rmse_mpa,
            100.0 * f.scatter.relative_sd,
            scatter_words(f.scatter.source),
            f.chi_square,
            f.dof,
            f.p_value
        ),
        Rule::Column => {
            let c = &j.columns[v.column.unwrap_or(0)];
            let s = c.evaluated.score(j.quantity);
            format!(
                "unexplained structure in the {q} strength: {}; no effect in the catalogue explains it. A column term on `{}` takes the {q} RMSE from {:.3} to {:.3} MPa (cross-validated {:.3} -> {:.3}, AICc {:+.1}){}. Look for the mechanism behind this column, or add it as an effect (docs/extending-rom.md).",
                column_size(j, c, cols),
                cols[c.column].name,
                m.rmse_mpa,
                s.rmse_mpa,
                m.cv_rmse_mpa,
                s.cv_rmse_mpa,
                c.delta_ic,
                best_effect(j).map_or(String::new(), |e| format!(
                    "; the best effect, `{}`, only reaches AICc {:+.1}",
                    CATALOGUE[e.effect].name(),
                    e.delta_ic
                ))
            )
        }
        Rule::Effect => {
            let e = &j.effects[v.effect.unwrap_or(0)];
            let s = e.evaluated.score(j.quantity);
            let fx = CATALOGUE[e.effect];
            format!(
                "missing effect `{}` in the {q} strength: {}. Adding it takes the {q} RMSE from {:.3} to {:.3} MPa ({:+.0} %), cross-validated {:.3} -> {:.3} MPa, AICc {:+.1}.",
                fx.name(),
                fx.mechanism(),
                m.rmse_mpa,
                s.rmse_mpa,
                pct_of(s.rmse_mpa, m.rmse_mpa),
                m.cv_rmse_mpa,
                s.cv_rmse_mpa,
                e.delta_ic
            )
        }
        Rule::Trend => {
            let t = &j.trends[v.covariate.unwrap_or(0)];
            format!(
                "unexplained structure in the {q} strength: its residuals follow `{}` (slope {:+.4} MPa per unit, p = {:.1e}){}, and no effect in the catalogue explains it. Look for the mechanism behind this column, or add it as an effect (docs/extending-rom.md).",
                t.name,
                t.trend.slope,
                t.trend.p_value,
                if t.in_model { "" } else { ", a column the model does not use" }
            )
        }
        Rule::Nothing => format!(
            "no missing effect found in the {q} strength: no candidate acting on it lowers its AICc by more than {} with a lower cross-validated error and cuts its RMSE by {:.0} % or more, and its residuals follow no column; RMSE {:.3} MPa. But its misfit ({:.1} %) stands above the measurements' scatter ({:.1} %, {}; chi-square p = {:.1e}): something is missing that neither the catalogue, nor a column term, nor a linear trend in one column captures (too few distinct conditions to tell more?).",
            diagnose::criteria::SIGNIFICANT_DELTA_IC,
            100.0 * diagnose::criteria::MIN_ERROR_CUT,
            m.rmse_mpa,
            100.0 * f.relative_rmse,
            100.0 * f.scatter.relative_sd,
            scatter_words(f.scatter.source),
            f.p_value
        ),
    };
    let explanation = match v.rule {
        Rule::NoiseFloor | Rule::Nothing => explanation,
        _ => format!(
            "{explanation} The current model's {q} misfit ({:.1} %) stands above the measurements' scatter ({:.1} %, {}; chi-square p = {:.1e}).",
            100.0 * f.relative_rmse,
            100.0 * f.scatter.relative_sd,
            scatter_words(f.scatter.source),
            f.p_value
        ),
    };
    let covariate = match v.rule {
        Rule::Column => v.column.map(|k| cols[j.columns[k].column].name.clone()),
        Rule::Trend => v.covariate.map(|k| j.trends[k].name.clone()),
        _ => None,
    };
    VerdictOut {
        kind: v.kind.as_str().into(),
        effect: v
            .effect
            .map(|k| CATALOGUE[j.effects[k].effect].name().into()),
        covariate,
        explanation,
        quantity: Some(q.into()),
        rule: Some(v.rule.as_str().into()),
    }
}

fn scatter_words(s: rockjoint_core::diagnose::noise::Source) -> &'static str {
    use rockjoint_core::diagnose::noise::Source;
    match s {
        Source::Given => "as given by --noise-pct",
        Source::Replicates => "from replicate tests",
        Source::Residuals => "robust scale of the best fit's residuals",
    }
}

/// The best effect that passes on this quantity.
fn best_effect(j: &quantity::Judged) -> Option<&quantity::EffectTried> {
    j.effects
        .iter()
        .filter(|e| e.significant)
        .min_by(|a, b| a.delta_ic.total_cmp(&b.delta_ic))
}

/// Three or four lines a lab engineer can follow: the floor test, what passed, the rule.
fn decision_lines(j: &quantity::Judged, cols: &[columns::TableColumn]) -> Vec<String> {
    use rockjoint_core::diagnose::verdict::Rule;
    let q = j.quantity.as_str();
    let m = j.model.score(j.quantity);
    let f = &j.floor;
    let mut out = vec![format!(
        "{q} strength ({} points, fitted on {}{}): misfit {:.1} % (RMSE {:.3} MPa) against a scatter of {:.1} % ({}): chi-square {:.1} on {} dof, p = {:.2e} {} 0.01, so {}.",
        m.points,
        j.fitted_on,
        j.added.map_or(String::new(), |e| format!(", with `{}` added for the peak", CATALOGUE[e].name())),
        100.0 * f.relative_rmse,
        m.rmse_mpa,
        100.0 * f.scatter.relative_sd,
        scatter_words(f.scatter.source),
        f.chi_square,
        f.dof,
        f.p_value,
        if f.at_floor { ">=" } else { "<" },
        if f.at_floor { "at the noise floor" } else { "above the noise floor" }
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
            .map(|e| format!("`{}` {:+.1}", CATALOGUE[e.effect].name(), e.delta_ic))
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
        .filter(|e| !e.acts && e.delta_ic < -diagnose::criteria::SIGNIFICANT_DELTA_IC)
        .map(|e| format!("`{}`", CATALOGUE[e.effect].name()))
        .collect();
    out.push(format!(
        "  passing on the {q} points (AICc lower by more than {}, lower cross-validated error, RMSE cut by at least {:.0} %): effects {effects}; column terms {columns}{}.",
        diagnose::criteria::SIGNIFICANT_DELTA_IC,
        100.0 * diagnose::criteria::MIN_ERROR_CUT,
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
            Rule::NoiseFloor => "the misfit is within the scatter: no missing effect, whatever a flexible candidate gains.".to_string(),
            Rule::Column => "a column term passes and beats every passing effect by more than 10 in AICc and in cross-validation: unexplained structure.".to_string(),
            Rule::Effect => "the best passing effect is named; no column term beats it by more than 10.".to_string(),
            Rule::Trend => "nothing passes, but the residuals follow a column (Bonferroni-corrected trend test, alpha 0.01).".to_string(),
            Rule::Nothing => "nothing passes and the residuals follow no column: no missing effect.".to_string(),
        }
    ));
    out
}

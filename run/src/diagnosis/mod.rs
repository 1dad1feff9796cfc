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
pub mod combinations;
pub mod quantity;
pub mod reference;
pub mod report;
pub mod rival;
pub mod tried;
pub mod words;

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
pub fn noise_fraction(noise_pct: Option<f64>) -> Result<Option<f64>, InputError> {
    match noise_pct {
        Some(p) if !(p.is_finite() && p > 0.0 && p < 100.0) => Err(InputError(format!(
            "--noise-pct {p}: must be a percentage in (0, 100)"
        ))),
        p => Ok(p.map(|p| p / 100.0)),
    }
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
                size: words::column_size(j, c, &cols),
                significant: c.significant,
            });
        }
        decision.extend(words::decision_lines(j, &cols));
        let rival = rival::rival(j, &data);
        let f = &j.floor;
        let finite = |v: f64| Some(v).filter(|v| v.is_finite());
        quantities.push(QuantityOut {
            quantity: q.into(),
            fitted_on: j.fitted_on.into(),
            added_effects: j
                .added
                .iter()
                .map(|&e| CATALOGUE[e].name().into())
                .collect(),
            points: j.model.score(j.quantity).points,
            rmse_mpa: j.model.score(j.quantity).rmse_mpa,
            cv_rmse_mpa: j.model.score(j.quantity).cv_rmse_mpa,
            noise: NoiseOut::of(
                f,
                j.reference.as_ref().map(|r| ReferenceOut {
                    effects: r
                        .effects
                        .iter()
                        .map(|&e| CATALOGUE[e].name().into())
                        .collect(),
                    columns: r.columns.iter().map(|&c| cols[c].name.clone()).collect(),
                    params: r.params,
                    left_out: r.left_out,
                }),
            ),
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
            combinations: j
                .combinations
                .iter()
                .map(|c| CombinationOut {
                    effects: c
                        .effects
                        .iter()
                        .map(|&e| CATALOGUE[e].name().into())
                        .collect(),
                    rmse_mpa: c.evaluated.score(j.quantity).rmse_mpa,
                    cv_rmse_mpa: finite(c.evaluated.score(j.quantity).cv_rmse_mpa),
                    delta_ic: c.delta_ic,
                    significant: c.significant,
                })
                .collect(),
            verdict: words::quantity_verdict(j, &cols, rival.as_ref()),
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

//! The noise floor of one quantity ([`rockjoint_core::diagnose::noise`]): the scatter
//! given, else from replicate tests, else from a deliberately over-flexible reference fit
//! that is the same whichever candidate is judged.
//!
//! The reference is the current model with, at once, every catalogue effect that acts on
//! the quantity and every column term the table offers (each column in the form it fits
//! best alone), as far as the points allow: it must leave
//! [`MIN_REFERENCE_DOF`] degrees of
//! freedom, and when it cannot, the additions that gained least alone are left out first.
//! It starts from the best of the candidates' fits (extended with neutral parameters), so
//! that it fits at least as well as any of them: a reference the optimiser left worse than
//! a candidate would flatter every misfit.

use super::columns::TableColumn;
use super::combinations::CombinationTried;
use super::tried::{relative_residuals, ColumnTried, EffectTried, Noise};
use crate::error::InputError;
use rockjoint_core::diagnose::column_term::{ColumnTerm, ColumnTerms};
use rockjoint_core::diagnose::noise::{
    self, floor_test, reference_test, FloorTest, Scatter, Source, MIN_REFERENCE_DOF,
};
use rockjoint_core::diagnose::select::{extend, screen_scoped, Evaluated};
use rockjoint_core::rom::fit::Scope;
use rockjoint_core::rom::model::MAX_PARAMS;
use rockjoint_core::rom::{ModelSpec, Observation, Params, Quantity, RomError};

/// What the reference fit holds.
#[derive(Clone, Debug, Default)]
pub struct Reference {
    /// Catalogue effects added to the model.
    pub effects: Vec<usize>,
    /// Column terms (indices into the column candidates).
    pub columns: Vec<usize>,
    /// Free parameters of the reference fit.
    pub params: usize,
    /// Additions left out for want of points.
    pub left_out: usize,
}

/// One addition to the reference, and what it gained alone (RSS on the quantity).
enum Addition {
    Effect(usize),
    Column(usize),
}

/// The floor of quantity `q` for the model `model` (fitted in `scope`).
#[allow(clippy::too_many_arguments)]
pub fn floor(
    q: Quantity,
    spec: &ModelSpec,
    scope: &Scope,
    data: &[Observation],
    noise: &Noise,
    model: &Evaluated,
    effects: &[EffectTried],
    combinations: &[CombinationTried],
    columns: &[ColumnTried],
) -> Result<(FloorTest, Option<Reference>), InputError> {
    let r0 = relative_residuals(spec, scope, &model.fit.params, data, q);
    if let Some(s) = noise.given {
        let given = Scatter {
            relative_sd: s,
            dof: 0,
            source: Source::Given,
        };
        return Ok((
            floor_test(r0.into_iter(), model.fit.free_params, given),
            None,
        ));
    }
    let table = noise.table;
    if let Some(s) = noise::replicate_scatter(data, q, |i, j| table.replicates(i, j)) {
        return Ok((floor_test(r0.into_iter(), model.fit.free_params, s), None));
    }
    let err = |e: RomError| InputError(format!("{}: {e}", table.path.display()));
    let (reference, fitted) = reference_fit(
        q,
        spec,
        scope,
        data,
        noise.columns,
        model,
        effects,
        combinations,
        columns,
    )
    .map_err(err)?;
    let test = match &fitted {
        Some((terms_spec, params, terms)) => {
            let factor = ColumnTerms { terms, quantity: q };
            let s = Scope {
                factor: (!terms.is_empty()).then_some(&factor as _),
                ..*scope
            };
            let r = relative_residuals(terms_spec, &s, params, data, q);
            reference_test(
                r0.into_iter(),
                model.fit.free_params,
                r.into_iter(),
                reference.params,
            )
        }
        None => reference_test(r0.into_iter(), model.fit.free_params, [].into_iter(), 0),
    };
    Ok((test, Some(reference)))
}

type Fitted<'a> = (ModelSpec, Params, Vec<ColumnTerm<'a>>);

/// The reference fit: what it holds, and its spec, parameters and column terms (`None`
/// when nothing could be added within the points).
#[allow(clippy::too_many_arguments)]
fn reference_fit<'a>(
    q: Quantity,
    spec: &ModelSpec,
    scope: &Scope,
    data: &[Observation],
    cols: &'a [TableColumn],
    model: &Evaluated,
    effects: &[EffectTried],
    combinations: &[CombinationTried],
    columns: &[ColumnTried],
) -> Result<(Reference, Option<Fitted<'a>>), RomError> {
    // Everything that could be added, the largest gain alone first.
    let mut additions: Vec<(f64, Addition)> = Vec::new();
    for e in effects.iter().filter(|e| e.acts) {
        additions.push((e.evaluated.score(q).rss, Addition::Effect(e.effect)));
    }
    for (k, c) in columns.iter().enumerate() {
        let reads = rockjoint_core::rom::CONDITION_COLUMNS.contains(&cols[c.column].name.as_str());
        if !reads {
            additions.push((c.evaluated.score(q).rss, Addition::Column(k)));
        }
    }
    // Effects that only come in pairs (one needs the other).
    for c in combinations {
        for &e in &c.effects {
            if !additions
                .iter()
                .any(|(_, a)| matches!(a, Addition::Effect(x) if *x == e))
            {
                additions.push((c.evaluated.score(q).rss, Addition::Effect(e)));
            }
        }
    }
    additions.sort_by(|a, b| a.0.total_cmp(&b.0));
    let points = model.score(q).points;
    let budget = points.saturating_sub(MIN_REFERENCE_DOF);
    let mut reference = Reference {
        params: model.fit.free_params,
        ..Reference::default()
    };
    let mut ref_spec = *spec;
    let mut terms: Vec<ColumnTerm<'a>> = Vec::new();
    for (_, a) in &additions {
        match *a {
            Addition::Effect(e) => {
                let Ok(wider) = ref_spec.with(e) else {
                    reference.left_out += 1;
                    continue;
                };
                let extra = spec.catalogue()[e].params().len();
                if reference.params + extra > budget || !fits(&wider, &terms) {
                    reference.left_out += 1;
                    continue;
                }
                ref_spec = wider;
                reference.params += extra;
                reference.effects.push(e);
            }
            Addition::Column(k) => {
                let c = &columns[k];
                let term = ColumnTerm {
                    values: &cols[c.column].values,
                    form: c.form,
                    quantity: q,
                };
                use rockjoint_core::rom::fit::RowFactor;
                let extra = term.param_count();
                let mut more = terms.clone();
                more.push(term);
                if reference.params + extra > budget || !fits(&ref_spec, &more) {
                    reference.left_out += 1;
                    continue;
                }
                terms = more;
                reference.params += extra;
                reference.columns.push(c.column);
            }
        }
    }
    // A required effect must come with what it needs, or the reference is incomplete.
    for e in reference.effects.clone() {
        if !ref_spec.admits(e) {
            ref_spec = without(&ref_spec, e);
            reference.effects.retain(|&x| x != e);
            reference.params -= spec.catalogue()[e].params().len();
            reference.left_out += 1;
        }
    }
    reference.effects.sort_unstable();
    if reference.effects.is_empty() && terms.is_empty() {
        return Ok((reference, None));
    }
    let factor = ColumnTerms {
        terms: &terms,
        quantity: q,
    };
    let s = Scope {
        factor: (!terms.is_empty()).then_some(&factor as _),
        ..*scope
    };
    // Starts: the model's fit, and every candidate's (effects, sets) that the reference
    // holds, extended with neutral parameters; the best descent is the reference.
    let mut starts: Vec<&Evaluated> = vec![model];
    starts.extend(effects.iter().map(|e| &e.evaluated));
    starts.extend(combinations.iter().map(|c| &c.evaluated));
    starts.retain(|e| e.spec.effects().all(|i| ref_spec.contains(i)));
    starts.sort_by(|a, b| a.score(q).rss.total_cmp(&b.score(q).rss));
    let mut best: Option<Evaluated> = None;
    for from in starts.iter().take(2) {
        let start = s.extend(&ref_spec, &extend(&from.spec, &from.fit.params, &ref_spec));
        match screen_scoped(&ref_spec, data, &s, &start, spec.baseline()) {
            Ok(e) if best.as_ref().is_none_or(|b| e.fit.rss < b.fit.rss) => best = Some(e),
            Ok(_) | Err(RomError::TooFewData { .. }) => {}
            Err(e) => return Err(e),
        }
    }
    let Some(best) = best else {
        return Ok((reference, None));
    };
    reference.params = best.fit.free_params;
    Ok((reference, Some((ref_spec, best.fit.params, terms))))
}

/// The model and column terms fit in the parameter vector.
fn fits(spec: &ModelSpec, terms: &[ColumnTerm]) -> bool {
    use rockjoint_core::rom::fit::RowFactor;
    spec.param_count() + terms.iter().map(|t| t.param_count()).sum::<usize>() <= MAX_PARAMS
}

/// `spec` without effect `e`.
fn without(spec: &ModelSpec, e: usize) -> ModelSpec {
    spec.effects()
        .filter(|&i| i != e)
        .fold(spec.baseline(), |s, i| s.with(i).unwrap_or(s))
}

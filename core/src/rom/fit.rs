//! Least-squares fit of a model to observations: bounded Levenberg-Marquardt.
//!
//! Minimises `S = sum (predicted - measured)^2` over peak strengths and, where a row has
//! one, residual strengths (MPa); a [`Scope`] may restrict the fit to some rows, to one of
//! the two strengths, and multiply one strength by a [`RowFactor`] with parameters of its
//! own (how a diagnosis scores a column the model does not read, with this same fit).
//! A parameter is free when it reaches a fitted strength with data (the quantities each
//! effect declares, [`crate::rom::Effect::acts_on`]). The normal equations `J^T J` and
//! `J^T r` are accumulated row by row from forward-difference derivatives, so nothing is
//! allocated and a table of any length fits in a fixed `MAX_PARAMS`-square system (solved
//! by Cholesky, nalgebra).
//! Bounds are kept by projection: a step is clipped to the box, and a parameter resting
//! on a bound with the gradient pushing outward is held for that iteration. The
//! damping follows Marquardt (`J^T J + lambda diag(J^T J)`), so the fit does not depend
//! on the units of the parameters.
//!
//! Nonlinear effects can have poor local minima: [`fit`] restarts from each effect's
//! listed starting values (one effect at a time, the others at the given start) and
//! keeps the best. Every step is a fixed sequence of `f64` operations: same data, same
//! bits.
//!
//! One algorithm, kept whole: the scoped residuals, the accumulated normal equations,
//! the damped step with its projection, and the restarts.

use super::model::{predict, Prediction, BASELINE, MAX_PARAMS, RESIDUAL_FRACTION};
use super::{ModelSpec, Observation, Params, Quantity, RomError};
use nalgebra::{SMatrix, SVector};

type Matrix = SMatrix<f64, MAX_PARAMS, MAX_PARAMS>;
type Vector = SVector<f64, MAX_PARAMS>;

/// How hard to try.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitOptions {
    /// Levenberg-Marquardt iterations per start.
    pub max_iterations: u32,
    /// Effects whose listed starting values are tried as extra starts.
    pub explore: ModelSpec,
    /// A step that lowers the cost by less than this fraction ends the descent.
    pub tolerance: f64,
}

/// [`FitOptions::tolerance`] of a fit whose parameters are the product (`rockjoint fit`,
/// calibration): to the last digits the descent can resolve.
pub const FINE_TOLERANCE: f64 = 1e-12;

/// [`FitOptions::tolerance`] of the many fits a diagnosis scores: AICc reads
/// `n ln(S/n)`, which a relative change of `1e-9` in `S` moves by `n 1e-9`, far below any
/// margin it is compared with.
pub const SCORING_TOLERANCE: f64 = 1e-9;

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            max_iterations: 200,
            explore: ModelSpec::BASELINE,
            tolerance: FINE_TOLERANCE,
        }
    }
}

/// A factor on one predicted strength, row by row, with parameters of its own (laid out
/// after the model's). Its factor is 1 at its [`RowFactor::default`] parameters.
pub trait RowFactor {
    /// The strength it multiplies.
    fn quantity(&self) -> Quantity;
    /// Number of its parameters.
    fn param_count(&self) -> usize;
    /// Bounds of parameter `k`.
    fn bounds(&self, k: usize) -> (f64, f64);
    /// Its neutral parameter `k` (factor 1 everywhere).
    fn default(&self, k: usize) -> f64;
    /// The factor on row `row` (index into the data) with parameters `p`.
    fn factor(&self, p: &[f64], row: usize) -> f64;
}

/// What a fit sees: which rows, which strengths, and an optional row factor.
#[derive(Clone, Copy)]
pub struct Scope<'a> {
    /// Rows `i` of the data with `include(i)`.
    pub include: &'a dyn Fn(usize) -> bool,
    /// Fitted strengths (`[peak, residual]`); a residual counts only where measured.
    pub quantities: [bool; 2],
    pub factor: Option<&'a dyn RowFactor>,
}

impl<'a> Scope<'a> {
    /// Every row, both strengths, no factor.
    pub fn all() -> Scope<'static> {
        Scope {
            include: &|_| true,
            quantities: [true; 2],
            factor: None,
        }
    }

    /// Parameters of `spec` plus the factor's.
    pub fn param_count(&self, spec: &ModelSpec) -> usize {
        spec.param_count() + self.factor.map_or(0, |f| f.param_count())
    }

    /// `params` of `spec`, with the factor's neutral parameters appended.
    pub fn extend(&self, spec: &ModelSpec, params: &Params) -> Params {
        let mut p = *params;
        let n = spec.param_count();
        if let Some(f) = self.factor {
            for k in 0..f.param_count() {
                if n + k < MAX_PARAMS {
                    p.values[n + k] = f.default(k);
                }
            }
        }
        p.len = self.param_count(spec).min(MAX_PARAMS);
        p
    }

    /// The strengths of row `row` as this scope predicts them.
    pub fn predict(&self, spec: &ModelSpec, p: &Params, row: usize, o: &Observation) -> Prediction {
        let mut pred = predict(spec, p, &o.condition);
        if let Some(f) = self.factor {
            let n = spec.param_count();
            let own = p.values.get(n..p.len).unwrap_or(&[]);
            let k = f.factor(own, row);
            match f.quantity() {
                Quantity::Peak => pred.peak_mpa *= k,
                Quantity::Residual => pred.residual_mpa *= k,
            }
        }
        pred
    }

    /// The data points of row `o` this scope fits: `[peak, residual]`.
    pub fn counts(&self, o: &Observation) -> [bool; 2] {
        [
            self.quantities[0],
            self.quantities[1] && o.residual_mpa.is_some(),
        ]
    }
}

/// The outcome of a fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitReport {
    pub params: Params,
    /// Residual sum of squares (MPa^2).
    pub rss: f64,
    /// Data points fitted (peaks plus measured residuals).
    pub points: usize,
    /// Parameters the data could move (the residual fraction only with residual data).
    pub free_params: usize,
    pub iterations: u32,
}

impl FitReport {
    /// Root-mean-square error (MPa).
    pub fn rmse(&self) -> f64 {
        libm::sqrt(self.rss / self.points.max(1) as f64)
    }
}

/// Fits `spec` to every row of `data`, starting from `start` (and the explored starts).
pub fn fit(
    spec: &ModelSpec,
    data: &[Observation],
    start: &Params,
    options: &FitOptions,
) -> Result<FitReport, RomError> {
    fit_rows(spec, data, &|_| true, start, options)
}

/// Fits `spec` to the rows `i` of `data` for which `include(i)` holds.
pub fn fit_rows(
    spec: &ModelSpec,
    data: &[Observation],
    include: &dyn Fn(usize) -> bool,
    start: &Params,
    options: &FitOptions,
) -> Result<FitReport, RomError> {
    let scope = Scope {
        include,
        ..Scope::all()
    };
    fit_scoped(spec, data, &scope, start, options)
}

/// Fits `spec` (and the scope's factor) to what `scope` sees of `data`; `start` holds
/// [`Scope::param_count`] values.
pub fn fit_scoped(
    spec: &ModelSpec,
    data: &[Observation],
    scope: &Scope,
    start: &Params,
    options: &FitOptions,
) -> Result<FitReport, RomError> {
    let n = scope.param_count(spec);
    if n > MAX_PARAMS {
        return Err(RomError::TooManyParams { needed: n });
    }
    if start.len != n {
        return Err(RomError::InvalidParams { index: start.len });
    }
    let include = scope.include;
    let mut points = 0usize;
    let mut has = [false; 2];
    for (row, o) in data.iter().enumerate().filter(|(i, _)| include(*i)) {
        o.validate()
            .map_err(|error| RomError::InvalidObservation { row, error })?;
        let counts = scope.counts(o);
        points += counts.iter().filter(|&&c| c).count();
        has[0] |= counts[0];
        has[1] |= counts[1];
    }
    if points == 0 {
        return Err(RomError::EmptyTable);
    }
    let reaches = |qs: &[Quantity]| qs.iter().any(|q| has[q.index()]);
    let mut free = [false; MAX_PARAMS];
    for (k, (owner, _)) in spec.layout().enumerate().take(MAX_PARAMS) {
        free[k] = match owner {
            None if k == RESIDUAL_FRACTION => has[1],
            None => has[0] || has[1],
            Some(i) => reaches(spec.catalogue()[i].acts_on()),
        };
    }
    if let Some(f) = scope.factor {
        for f_k in free.iter_mut().take(n).skip(spec.param_count()) {
            *f_k = has[f.quantity().index()];
        }
    }
    let free_params = free.iter().filter(|&&f| f).count();
    if points < free_params + 2 {
        return Err(RomError::TooFewData {
            points,
            params: free_params,
        });
    }
    let bounds = Bounds::of(spec, scope.factor);
    let mut start = *start;
    for k in 0..n {
        start.values[k] = bounds.clamp(k, start.values[k]);
    }
    let problem = Problem {
        spec,
        data,
        scope,
        free,
        bounds,
    };
    let mut best = problem.descend(start, options.max_iterations, options.tolerance);
    // Extra starts: each explored effect's listed values, one effect at a time.
    let mut at = BASELINE.len();
    for i in spec.effects() {
        let specs = spec.catalogue()[i].params();
        if options.explore.contains(i) {
            let combos = specs.iter().map(|s| s.starts.len() + 1).product::<usize>();
            for combo in 0..combos {
                let mut p = start;
                let mut rest = combo;
                for (j, s) in specs.iter().enumerate() {
                    let pick = rest % (s.starts.len() + 1);
                    rest /= s.starts.len() + 1;
                    p.values[at + j] = if pick == 0 {
                        s.default
                    } else {
                        s.starts[pick - 1]
                    };
                }
                if p == start {
                    continue;
                }
                let trial = problem.descend(p, options.max_iterations, options.tolerance);
                if trial.1 < best.1 {
                    best = trial;
                }
            }
        }
        at += specs.len();
    }
    Ok(FitReport {
        params: best.0,
        rss: best.1,
        points,
        free_params,
        iterations: best.2,
    })
}

struct Bounds {
    lower: [f64; MAX_PARAMS],
    upper: [f64; MAX_PARAMS],
}

impl Bounds {
    fn of(spec: &ModelSpec, factor: Option<&dyn RowFactor>) -> Self {
        let mut b = Bounds {
            lower: [0.0; MAX_PARAMS],
            upper: [0.0; MAX_PARAMS],
        };
        for (k, (_, s)) in spec.layout().take(MAX_PARAMS).enumerate() {
            b.lower[k] = s.lower;
            b.upper[k] = s.upper;
        }
        if let Some(f) = factor {
            let n = spec.param_count();
            for k in 0..f.param_count().min(MAX_PARAMS.saturating_sub(n)) {
                (b.lower[n + k], b.upper[n + k]) = f.bounds(k);
            }
        }
        b
    }
    fn clamp(&self, k: usize, v: f64) -> f64 {
        if v.is_nan() {
            return self.lower[k];
        }
        v.max(self.lower[k]).min(self.upper[k])
    }
}

struct Problem<'a> {
    spec: &'a ModelSpec,
    data: &'a [Observation],
    scope: &'a Scope<'a>,
    free: [bool; MAX_PARAMS],
    bounds: Bounds,
}

impl Problem<'_> {
    fn rows(&self) -> impl Iterator<Item = (usize, &Observation)> + '_ {
        self.data
            .iter()
            .enumerate()
            .filter(|(i, _)| (self.scope.include)(*i))
    }

    /// Calls `f(point, residual)` for every fitted data point (0: peak, 1: residual
    /// strength) of row `row`.
    fn residuals(&self, p: &Params, row: usize, o: &Observation, mut f: impl FnMut(usize, f64)) {
        let pred = self.scope.predict(self.spec, p, row, o);
        let counts = self.scope.counts(o);
        if counts[0] {
            f(0, pred.peak_mpa - o.peak_mpa);
        }
        if let (true, Some(r)) = (counts[1], o.residual_mpa) {
            f(1, pred.residual_mpa - r);
        }
    }

    fn cost(&self, p: &Params) -> f64 {
        let mut s = 0.0;
        for (i, o) in self.rows() {
            self.residuals(p, i, o, |_, r| s += r * r);
        }
        s
    }

    /// Forward-difference step of parameter `k` (backward at the upper bound).
    fn step(&self, p: &Params, k: usize) -> f64 {
        let range = self.bounds.upper[k] - self.bounds.lower[k];
        // sqrt(machine epsilon), relative to the value or to the range near zero.
        let h = 1.5e-8 * p.values[k].abs().max(range * 1e-3);
        if p.values[k] + h > self.bounds.upper[k] {
            -h
        } else {
            h
        }
    }

    /// Normal equations at `p`: `J^T J`, `J^T r`.
    fn normal_equations(&self, p: &Params) -> (Matrix, Vector) {
        let n = p.len;
        let mut a = Matrix::zeros();
        let mut g = Vector::zeros();
        let mut shifted = [*p; MAX_PARAMS];
        let mut h = [0.0; MAX_PARAMS];
        for k in 0..n {
            if self.free[k] {
                h[k] = self.step(p, k);
                shifted[k].values[k] += h[k];
            }
        }
        for (i, o) in self.rows() {
            let mut base = [0.0; 2];
            self.residuals(p, i, o, |q, r| base[q] = r);
            let counts = self.scope.counts(o);
            let mut jac = [[0.0; MAX_PARAMS]; 2];
            for k in 0..n {
                if self.free[k] {
                    self.residuals(&shifted[k], i, o, |q, r| jac[q][k] = (r - base[q]) / h[k]);
                }
            }
            for ((row, &r), _) in jac.iter().zip(&base).zip(counts).filter(|(_, c)| *c) {
                for j in 0..n {
                    if row[j] == 0.0 {
                        continue;
                    }
                    g[j] += row[j] * r;
                    for k in 0..n {
                        a[(j, k)] += row[j] * row[k];
                    }
                }
            }
        }
        (a, g)
    }

    /// One Levenberg-Marquardt descent from `p`: (params, cost, iterations).
    fn descend(&self, mut p: Params, max_iterations: u32, tolerance: f64) -> (Params, f64, u32) {
        let n = p.len;
        let mut cost = self.cost(&p);
        if !cost.is_finite() {
            return (p, f64::INFINITY, 0);
        }
        let mut lambda = 1e-3;
        let mut iterations = 0;
        let mut fresh = true;
        let (mut a, mut g) = (Matrix::zeros(), Vector::zeros());
        while iterations < max_iterations {
            iterations += 1;
            if fresh {
                (a, g) = self.normal_equations(&p);
                fresh = false;
            }
            // Held parameters: fixed, or on a bound with the descent pointing outward.
            let mut held = [false; MAX_PARAMS];
            for k in 0..MAX_PARAMS {
                held[k] = k >= n
                    || !self.free[k]
                    || (p.values[k] <= self.bounds.lower[k] && g[k] > 0.0)
                    || (p.values[k] >= self.bounds.upper[k] && g[k] < 0.0);
            }
            let scale = (0..n)
                .filter(|&k| !held[k])
                .map(|k| a[(k, k)])
                .fold(0.0, f64::max);
            if scale == 0.0 {
                break; // no free parameter moves the data
            }
            let mut m = a;
            let mut rhs = -g;
            for k in 0..MAX_PARAMS {
                if held[k] {
                    for j in 0..MAX_PARAMS {
                        m[(k, j)] = 0.0;
                        m[(j, k)] = 0.0;
                    }
                    m[(k, k)] = 1.0;
                    rhs[k] = 0.0;
                } else {
                    m[(k, k)] += lambda * a[(k, k)].max(scale * 1e-12);
                }
            }
            let Some(chol) = m.cholesky() else {
                lambda *= 4.0;
                if lambda > 1e16 {
                    break;
                }
                continue;
            };
            let delta = chol.solve(&rhs);
            let mut trial = p;
            let mut moved = 0.0f64;
            for k in 0..n {
                if !held[k] {
                    trial.values[k] = self.bounds.clamp(k, p.values[k] + delta[k]);
                    let range = self.bounds.upper[k] - self.bounds.lower[k];
                    moved = moved.max((trial.values[k] - p.values[k]).abs() / range);
                }
            }
            let trial_cost = self.cost(&trial);
            if trial_cost.is_finite() && trial_cost < cost {
                let gain = (cost - trial_cost) / cost.max(f64::MIN_POSITIVE);
                p = trial;
                cost = trial_cost;
                fresh = true;
                lambda = (lambda / 3.0).max(1e-12);
                if gain < tolerance || moved < 1e-12 {
                    break;
                }
            } else {
                lambda *= 4.0;
                if lambda > 1e16 || moved < 1e-14 {
                    break;
                }
            }
        }
        (p, cost, iterations)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rom::effects::index_of;
    use crate::rom::model::predict;
    use crate::rom::Condition;

    fn table(spec: &ModelSpec, truth: &[f64]) -> heapless::Vec<Observation, 64> {
        let p = Params::from_slice(spec, truth).unwrap();
        let mut v = heapless::Vec::new();
        for (k, angle) in [15.0, 30.0, 45.0].into_iter().enumerate() {
            for s in [1.0, 2.0, 3.0, 4.0] {
                for n in [0.0, 20.0, 100.0, 500.0] {
                    let c = Condition {
                        angle_deg: angle,
                        normal_stress_mpa: s,
                        amplitude: [0.3, 0.5, 0.8][k],
                        cycles: n,
                    };
                    let pred = predict(spec, &p, &c);
                    let _ = v.push(Observation {
                        condition: c,
                        peak_mpa: pred.peak_mpa,
                        residual_mpa: (n > 50.0).then_some(pred.residual_mpa),
                    });
                }
            }
        }
        v
    }

    #[test]
    fn recovers_its_own_parameters_from_exact_data() {
        let spec = ModelSpec::BASELINE
            .with(index_of("asperity_degradation").unwrap())
            .unwrap()
            .with(index_of("cohesion").unwrap())
            .unwrap();
        let truth = [33.0, 0.3, 2.0, 0.8, 150.0];
        let data = table(&spec, &truth);
        let options = FitOptions {
            explore: spec,
            ..FitOptions::default()
        };
        let r = fit(&spec, &data, &Params::defaults(&spec), &options).unwrap();
        assert!(r.rmse() < 1e-6, "rmse {}", r.rmse());
        for (got, want) in r.params.as_slice().iter().zip(truth) {
            assert!((got - want).abs() < 1e-3 * want, "{got} vs {want}");
        }
        assert_eq!(r.free_params, 5);
        assert_eq!(r.points, 48 + 24);
    }

    #[test]
    fn bounds_hold_and_no_residual_data_freezes_the_residual_fraction() {
        let spec = ModelSpec::BASELINE;
        // Strength ratio 0.2 everywhere at 15 deg wants a negative basic friction angle.
        let data: heapless::Vec<Observation, 8> = [1.0, 2.0, 3.0, 4.0]
            .into_iter()
            .map(|s| Observation {
                condition: Condition {
                    angle_deg: 15.0,
                    normal_stress_mpa: s,
                    amplitude: 0.0,
                    cycles: 0.0,
                },
                peak_mpa: 0.2 * s,
                residual_mpa: None,
            })
            .collect();
        let start = Params::defaults(&spec);
        let r = fit(&spec, &data, &start, &FitOptions::default()).unwrap();
        assert_eq!(r.params.values[0], 0.0, "held on its lower bound");
        assert_eq!(r.params.values[1], start.values[1], "no data moves it");
        assert_eq!(r.free_params, 1);
    }

    #[test]
    fn bad_tables_are_errors() {
        let spec = ModelSpec::BASELINE;
        let start = Params::defaults(&spec);
        let opts = FitOptions::default();
        assert_eq!(
            fit(&spec, &[], &start, &opts).unwrap_err(),
            RomError::EmptyTable
        );
        let mut o = table(&spec, &[30.0, 0.1])[0];
        o.peak_mpa = f64::NAN;
        assert!(matches!(
            fit(&spec, &[o, o, o, o], &start, &opts),
            Err(RomError::InvalidObservation { row: 0, .. })
        ));
        o.peak_mpa = 1.0;
        assert_eq!(
            fit(&spec, &[o, o], &start, &opts).unwrap_err(),
            RomError::TooFewData {
                points: 2,
                params: 1
            }
        );
    }
}

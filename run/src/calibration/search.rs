//! The derivative-free search of a stage: Nelder-Mead (the `argmin` crate) over the unit
//! coordinates of the free parameters, each folded onto `[0, 1]`
//! ([`super::parameters::fold`]).
//!
//! The initial simplex is the start and one vertex per dimension, `initial_step` away
//! along it, towards the side of the range with room. The search ends after
//! `max_iterations` iterations or when the standard deviation of the simplex's objective
//! values falls below `tolerance`. Everything is deterministic: the same objective gives
//! the same points in the same order, which is what lets a resumed calibration replay its
//! cached evaluations.

use argmin::core::{CostFunction, Executor, State};
use argmin::solver::neldermead::NelderMead;
use std::sync::Mutex;

/// How a search runs.
#[derive(Clone, Copy, Debug)]
pub struct SearchSettings {
    pub initial_step: f64,
    pub tolerance: f64,
    pub max_iterations: u64,
}

/// Where a search ended: the best point (unbounded coordinates) and why it stopped.
#[derive(Clone, Debug, PartialEq)]
pub struct Found {
    pub point: Vec<f64>,
    pub reason: String,
}

/// The objective as argmin sees it; the caller's error is kept apart (argmin's error type
/// cannot carry it) and handed back by [`minimise`].
struct Problem<'a, E> {
    f: &'a (dyn Fn(&[f64]) -> Result<f64, E> + Sync),
    failure: Mutex<Option<E>>,
}

impl<E> CostFunction for &Problem<'_, E> {
    type Param = Vec<f64>;
    type Output = f64;

    // argmin 0.11's Nelder-Mead unwraps the costs of its initial simplex (a panic on an
    // `Err`), so a failure is never handed to it: it is kept, every later point costs
    // infinity without calling the objective, and [`minimise`] returns the failure.
    fn cost(&self, u: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        let Ok(mut failure) = self.failure.lock() else {
            return Ok(f64::INFINITY);
        };
        if failure.is_some() {
            return Ok(f64::INFINITY);
        }
        match (self.f)(u) {
            Ok(v) => Ok(v),
            Err(e) => {
                *failure = Some(e);
                Ok(f64::INFINITY)
            }
        }
    }
}

/// Minimises `f` from the unit point `x0`. The objective's own error stops the search and
/// is returned as it is (`Err`); a failure of the solver itself (a degenerate simplex)
/// comes back as `Ok(Err(message))`.
pub fn minimise<E>(
    x0: &[f64],
    s: SearchSettings,
    f: &(dyn Fn(&[f64]) -> Result<f64, E> + Sync),
) -> Result<Result<Found, String>, E> {
    let mut simplex = vec![x0.to_vec()];
    for k in 0..x0.len() {
        let mut v = x0.to_vec();
        v[k] += if x0[k] + s.initial_step <= 1.0 {
            s.initial_step
        } else {
            -s.initial_step
        };
        simplex.push(v);
    }
    let solver = match NelderMead::new(simplex).with_sd_tolerance(s.tolerance) {
        Ok(solver) => solver,
        Err(e) => return Ok(Err(format!("Nelder-Mead: {e}"))),
    };
    let problem = Problem {
        f,
        failure: Mutex::new(None),
    };
    let result = Executor::new(&problem, solver)
        .configure(|st| st.max_iters(s.max_iterations))
        .run();
    if let Some(e) = problem.failure.lock().ok().and_then(|mut f| f.take()) {
        return Err(e);
    }
    let result = match result {
        Ok(r) => r,
        Err(e) => return Ok(Err(format!("Nelder-Mead: {e}"))),
    };
    let state = result.state();
    Ok(Ok(Found {
        point: state
            .get_best_param()
            .cloned()
            .unwrap_or_else(|| x0.to_vec()),
        reason: state
            .get_termination_reason()
            .map_or("unknown".to_string(), |r| r.to_string()),
    }))
}

#[cfg(test)]
mod tests {
    use super::super::parameters::fold;
    use super::*;

    const S: SearchSettings = SearchSettings {
        initial_step: 0.25,
        tolerance: 1e-12,
        max_iterations: 200,
    };

    fn bowl(centre: &'static [f64]) -> impl Fn(&[f64]) -> Result<f64, String> + Sync {
        move |u: &[f64]| {
            Ok(u.iter()
                .zip(centre)
                .map(|(&x, c)| (fold(x) - c).powi(2))
                .sum())
        }
    }

    #[test]
    fn finds_the_minimum_inside_the_bounds_and_on_them() {
        let f = bowl(&[0.3, 0.7]);
        let found = minimise(&[0.5, 0.5], S, &f).unwrap().unwrap();
        let at: Vec<f64> = found.point.iter().map(|&x| fold(x)).collect();
        assert!(
            (at[0] - 0.3).abs() < 1e-4 && (at[1] - 0.7).abs() < 1e-4,
            "{at:?}"
        );
        // A minimum beyond the upper bound: the fold mirrors it, the search ends on it.
        let g = |u: &[f64]| -> Result<f64, String> { Ok((fold(u[0]) - 1.4).powi(2)) };
        let found = minimise(&[0.5], S, &g).unwrap().unwrap();
        assert!((fold(found.point[0]) - 1.0).abs() < 1e-4, "{found:?}");
    }

    #[test]
    fn is_deterministic_and_hands_back_the_objectives_error() {
        let f = bowl(&[0.2, 0.9, 0.4]);
        let trace = |log: &Mutex<Vec<Vec<f64>>>| {
            let g = |u: &[f64]| {
                log.lock().unwrap().push(u.to_vec());
                f(u)
            };
            minimise(&[0.5, 0.5, 0.5], S, &g).unwrap().unwrap();
        };
        let (a, b) = (Mutex::new(vec![]), Mutex::new(vec![]));
        trace(&a);
        trace(&b);
        assert_eq!(
            *a.lock().unwrap(),
            *b.lock().unwrap(),
            "the same points in order"
        );
        let calls = Mutex::new(0);
        let failing = |_: &[f64]| -> Result<f64, String> {
            let mut n = calls.lock().unwrap();
            *n += 1;
            if *n == 2 {
                Err("disk full".into())
            } else {
                Ok(1.0)
            }
        };
        assert_eq!(
            minimise(&[0.5, 0.5], S, &failing),
            Err("disk full".to_string())
        );
    }
}

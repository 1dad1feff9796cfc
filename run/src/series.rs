//! A cyclic series on one specimen: N = n1 < n2 < ... cycles at one amplitude, as one chain.
//!
//! The state after n1 cycles is grown into n2 cycles
//! ([`rockjoint_core::protocol::cyclic::CyclicShear::extend_cycles`], the same bits as a
//! fresh n2-cycle run), and so on; at each N a copy of the chain shears on monotonically for
//! the post-cycling strength. A series thus costs the cycles of its longest member once,
//! and the copies run in parallel with the chain. Used by `paper` and by `compare` /
//! `diagnose --model dem`, in FIFO scopes (work spawned first is taken first).

use crate::error::RunError;
use crate::shear_test::{CyclicResult, CyclicRun, Stop};
use crate::specimen::Specimen;
use rockjoint_core::exec::Serial;
use rockjoint_core::params::RunParams;
use rockjoint_core::protocol::cyclic::CyclicSpec;
use std::time::Instant;

/// What a member of a series cost, in seconds of one thread.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Cost {
    /// Cycling from the previous member's count to this one (the first: consolidation and
    /// its cycles).
    pub cycling_s: f64,
    /// The monotonic shear after the cycles.
    pub monotonic_s: f64,
}

/// Grows the chain of `counts` (ascending, each > 0) on `specimen`, pristine (not yet
/// consolidated), with the bounds of `cyclic` (its `cycles` field is replaced). For every
/// count, `on_result(index, count, result, cost)` receives the post-cycling run, from a
/// worker of `scope`, in no particular order; `on_cycle()` is called, on the caller's
/// thread, at the end of every cycle of the chain (for progress). If the chain fails,
/// every count it did not reach gets the failed result.
pub fn grow_chain<'s, F>(
    specimen: Specimen,
    p: &RunParams,
    cyclic: &CyclicSpec,
    counts: &[u32],
    scope: &rayon::ScopeFifo<'s>,
    on_result: F,
    on_cycle: &dyn Fn(),
) -> Result<(), RunError>
where
    F: Fn(usize, u32, &CyclicResult, Cost) + Send + Sync + 's,
{
    // Shared by the branches, which outlive this call (they run in `scope`).
    let on_result = std::sync::Arc::new(on_result);
    let Some(&first) = counts.first() else {
        return Ok(());
    };
    let spec = CyclicSpec {
        cycles: first,
        ..*cyclic
    };
    let mut chain = specimen;
    let mut run = CyclicRun::new(p, &spec, chain.assembly.timestep_s)?;
    for (k, &n) in counts.iter().enumerate() {
        let started = Instant::now();
        if k > 0 {
            run.protocol.extend_cycles(n, &chain.world)?;
        }
        let mut seen = run.protocol.completed_cycles();
        let stop = run.drive(&mut chain.world, &Serial, true, |done, _| {
            while seen < done {
                seen += 1;
                on_cycle();
            }
        });
        let cycling_s = started.elapsed().as_secs_f64();
        if stop != Stop::CyclingDone {
            let mut world = chain.world.clone();
            let result = run.clone().finish(&mut world, p, stop);
            for (j, &m) in counts.iter().enumerate().skip(k) {
                let cost = Cost {
                    cycling_s: if j == k { cycling_s } else { 0.0 },
                    monotonic_s: 0.0,
                };
                on_result(j, m, &result, cost);
            }
            return Ok(());
        }
        let (mut branch, mut branch_run, p) = (chain.clone(), run.clone(), *p);
        let on_result = on_result.clone();
        scope.spawn_fifo(move |_| {
            let started = Instant::now();
            let stop = branch_run.drive(&mut branch.world, &Serial, false, |_, _| {});
            let result = branch_run.finish(&mut branch.world, &p, stop);
            let monotonic_s = started.elapsed().as_secs_f64();
            on_result(
                k,
                n,
                &result,
                Cost {
                    cycling_s,
                    monotonic_s,
                },
            );
        });
    }
    Ok(())
}

//! A cyclic series on one specimen: N = n1 < n2 < ... cycles at one amplitude, as one chain.
//!
//! The state after n1 cycles is grown into n2 cycles
//! ([`rockjoint_core::protocol::cyclic::CyclicShear::extend_cycles`], the same bits as a
//! fresh n2-cycle run), and so on; at each N a copy of the chain shears on monotonically for
//! the post-cycling strength. A series thus costs the cycles of its longest member once,
//! and the copies run in parallel with the chain. Used by `paper` and by `compare` /
//! `diagnose --model dem`.

use crate::cyclic::{CyclicResult, CyclicRun, Stop};
use crate::sim::Specimen;
use rockjoint_core::exec::Serial;
use rockjoint_core::params::RunParams;
use rockjoint_core::protocol::cyclic::CyclicSpec;

/// Grows the chain of `counts` (ascending, each > 0) on `specimen`, pristine (not yet
/// consolidated), with the bounds of `cyclic` (its `cycles` field is replaced). For every
/// count, `on_result(index, count, result)` receives the post-cycling run, from a worker of
/// `scope`, in no particular order. If the chain fails, every count it did not reach gets
/// the failed result.
pub fn grow_chain<'s, F>(
    specimen: Specimen,
    p: &RunParams,
    cyclic: &CyclicSpec,
    counts: &[u32],
    scope: &rayon::Scope<'s>,
    on_result: F,
) -> anyhow::Result<()>
where
    F: Fn(usize, u32, &CyclicResult) + Send + Sync + 's,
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
        if k > 0 {
            run.protocol.extend_cycles(n, &chain.world)?;
        }
        let stop = run.drive(&mut chain.world, &Serial, true, |_, _| {});
        if stop != Stop::CyclingDone {
            let mut world = chain.world.clone();
            let result = run.clone().finish(&mut world, p, stop);
            for (j, &m) in counts.iter().enumerate().skip(k) {
                on_result(j, m, &result);
            }
            return Ok(());
        }
        let (mut branch, mut branch_run, p) = (chain.clone(), run.clone(), *p);
        let on_result = on_result.clone();
        scope.spawn(move |_| {
            let stop = branch_run.drive(&mut branch.world, &Serial, false, |_, _| {});
            let result = branch_run.finish(&mut branch.world, &p, stop);
            on_result(k, n, &result);
        });
    }
    Ok(())
}

//! `summary.json`: what a run was (its parameters, specimen, cost) and what it gave (peak
//! and residual strength, crack counts and what the bonds broke under).

use super::cracks::load_ratios;
use super::ShearResult;
use crate::specimen::Specimen;
use rockjoint_core::contact::BreakKind;
use rockjoint_core::cracks::{CrackEvent, Region};
use rockjoint_core::params::RunParams;
use rockjoint_core::protocol::cyclic::CyclicSpec;
use rockjoint_core::protocol::observe::mm;

/// The summary written to `summary.json`.
#[derive(serde::Serialize, serde::Deserialize, Debug)]
pub struct Summary {
    /// `complete`, or `failed: <why>` when the run stopped early (results up to then).
    pub status: String,
    pub angle_deg: f64,
    pub normal_stress_mpa: f64,
    pub peak_mpa: f64,
    pub residual_mpa: f64,
    pub residual_rule: String,
    pub cracks_tensile: u64,
    pub cracks_shear: u64,
    pub cracks_subordinate: u64,
    pub cracks_primary: u64,
    pub cracks_bulk: u64,
    /// What the bonds broke under (per crack in `cracks.csv`).
    #[serde(default)]
    pub break_loads: BreakLoadSummary,
    pub particles: u32,
    pub bonds: u32,
    pub joint_contacts: u32,
    pub steps: u64,
    pub consolidation_steps: u64,
    pub consolidation_converged: bool,
    /// Neighbour searches (contact-list rebuilds) during the test.
    pub neighbour_searches: u64,
    /// Particles thrown out of the box during the test (they leave it; see
    /// `rockjoint_core::boundary::containment`).
    pub escaped_particles: u32,
    pub timestep_s: f64,
    pub density_scale: f64,
    pub shear_velocity_m_s: f64,
    pub resolution: String,
    pub radius_factor: f64,
    pub porosity: f64,
    pub packing_cached: bool,
    pub seed: u64,
    pub threads: usize,
    pub memory_bytes: usize,
    pub state_hash: String,
    pub elapsed_s: f64,
    pub params: RunParams,
    /// The cyclic stage, for `rockjoint cyclic` (then `peak_mpa` and `residual_mpa` are
    /// those of the monotonic shear after cycling).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cyclic: Option<CyclicSummary>,
    /// With `joint_wear`: how worn the discs are at the end of the run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_wear: Option<super::WearSummary>,
}

/// Why the bonds broke, from the loads of each crack
/// ([`rockjoint_core::cracks::BreakLoads`]): whether the tensile breaks were pulled apart
/// or bent, and how near they came to the shear criterion.
#[derive(serde::Serialize, serde::Deserialize, Debug, Default, Clone, PartialEq)]
pub struct BreakLoadSummary {
    /// Tensile breaks whose bending term `beta |M| R / I` exceeded the pull `-F_n / A`.
    pub tensile_by_bending: u64,
    /// Tensile breaks of a compressed bond (`F_n > 0`): the bending alone broke it.
    pub tensile_under_compression: u64,
    /// Median `tau / tau_c` at the tensile breaks (none without tensile breaks).
    pub tensile_median_shear_ratio: Option<f64>,
    /// Median `sigma_max / sigma_c` at the shear breaks (none without shear breaks).
    pub shear_median_tensile_ratio: Option<f64>,
}

impl BreakLoadSummary {
    pub fn of(cracks: &[CrackEvent]) -> Self {
        let median = |mut v: Vec<f64>| -> Option<f64> {
            v.sort_by(f64::total_cmp);
            let n = v.len();
            (n > 0).then(|| (v[(n - 1) / 2] + v[n / 2]) / 2.0)
        };
        let tensile = || cracks.iter().filter(|e| e.kind == BreakKind::Tensile);
        let shear = cracks.iter().filter(|e| e.kind == BreakKind::Shear);
        BreakLoadSummary {
            tensile_by_bending: tensile().filter(|e| e.loads.bending > e.loads.pull).count() as u64,
            tensile_under_compression: tensile().filter(|e| e.loads.pull < 0).count() as u64,
            tensile_median_shear_ratio: median(
                tensile().map(|e| load_ratios(&e.loads)[2]).collect(),
            ),
            shear_median_tensile_ratio: median(
                shear
                    .map(|e| {
                        let [pull, bending, _] = load_ratios(&e.loads);
                        pull + bending
                    })
                    .collect(),
            ),
        }
    }
}

/// The summary of a run on `spec` (cyclic part left empty).
pub fn summary(
    spec: &Specimen,
    p: &RunParams,
    resolution: String,
    threads: usize,
    result: &ShearResult,
    elapsed_s: f64,
) -> Summary {
    let tally = spec.world.state.cracks;
    Summary {
        status: match &result.error {
            None => "complete".into(),
            Some(e) => format!("failed: {e}"),
        },
        angle_deg: p.specimen.angle_deg,
        normal_stress_mpa: p.loading.normal_stress_pa * 1e-6,
        peak_mpa: result.peak_mpa,
        residual_mpa: result.residual_mpa,
        residual_rule: "mean shear stress over the last 20% of the shear displacement".into(),
        cracks_tensile: tally.tensile,
        cracks_shear: tally.shear,
        cracks_subordinate: tally.by_region[0],
        cracks_primary: tally.by_region[1],
        cracks_bulk: tally.by_region[2],
        break_loads: BreakLoadSummary::of(&result.cracks),
        particles: spec.assembly.particles,
        bonds: spec.assembly.bonds,
        joint_contacts: spec.assembly.joint_contacts,
        steps: result.steps,
        consolidation_steps: result.consolidation_steps,
        consolidation_converged: result.consolidation_converged,
        neighbour_searches: spec.world.state.rebuilds,
        escaped_particles: spec.world.state.escaped,
        timestep_s: spec.assembly.timestep_s,
        density_scale: spec.assembly.density_scale,
        shear_velocity_m_s: p.loading.shear_velocity_m_s,
        resolution,
        radius_factor: p.specimen.radius_factor,
        porosity: spec.packing.porosity,
        packing_cached: spec.cached,
        seed: p.specimen.seed,
        threads,
        memory_bytes: spec.store_bytes,
        state_hash: format!("{:016x}", result.state_hash),
        elapsed_s,
        params: *p,
        cyclic: None,
        joint_wear: result.wear,
    }
}

/// The `cyclic` section of `summary.json`.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone)]
pub struct CyclicSummary {
    pub amplitude: f64,
    pub cycles: u32,
    pub cycles_completed: u32,
    pub lower_bound: String,
    /// `smooth` or `instant` (`loading.reversal`).
    #[serde(default)]
    pub reversal: String,
    pub direct_peak_mpa: f64,
    /// `direct run`, `--peak-mpa` or `lab (Table 2 mean)`.
    pub direct_peak_source: String,
    /// Shear displacement when the first reversal happened (mm): the displacement before
    /// cycling (paper Fig. 18b).
    pub disp_before_cycling_mm: Option<f64>,
    /// Displacement range of the last cycle (mm).
    pub last_cycle_disp_min_mm: Option<f64>,
    pub last_cycle_disp_max_mm: Option<f64>,
    pub cracks_tensile_after_cycling: Option<u64>,
    pub cracks_shear_after_cycling: Option<u64>,
    /// Of those, the cracks at the subordinate and at the primary asperities (the rest are
    /// in the bulk).
    #[serde(default)]
    pub cracks_subordinate_after_cycling: Option<u64>,
    #[serde(default)]
    pub cracks_primary_after_cycling: Option<u64>,
    /// State hash when cycling ended (before the monotonic stage).
    pub state_hash_after_cycling: Option<String>,
    /// Cycle jumps (`--cycle-jump auto`): after which simulated cycle, how many skipped.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub cycle_jumps: Vec<crate::shear_test::cycle_jump::Jump>,
}

impl CyclicSummary {
    /// The section for a cyclic test of `spec` (loading as in `p`) that gave `result`;
    /// `peak_source` says where the direct peak came from.
    pub fn new(
        spec: &CyclicSpec,
        p: &RunParams,
        peak_source: &str,
        result: &crate::shear_test::CyclicResult,
    ) -> Self {
        let cycles = &result.cycles;
        let hash_after_cycling = result.hash_after_cycling;
        let last = cycles.last();
        let by_region = result.cycling_cracks_by_region();
        CyclicSummary {
            amplitude: spec.amplitude,
            cycles: spec.cycles,
            cycles_completed: cycles.last().map_or(0, |c| c.cycle),
            lower_bound: spec.lower_bound.name().into(),
            reversal: p.loading.reversal.name().into(),
            direct_peak_mpa: spec.direct_peak_pa * 1e-6,
            direct_peak_source: peak_source.into(),
            disp_before_cycling_mm: cycles.first().map(|c| mm(c.disp_max)),
            last_cycle_disp_min_mm: last.map(|c| mm(c.disp_min)),
            last_cycle_disp_max_mm: last.map(|c| mm(c.disp_max)),
            cracks_tensile_after_cycling: last.map(|c| c.cracks_tensile),
            cracks_shear_after_cycling: last.map(|c| c.cracks_shear),
            cracks_subordinate_after_cycling: by_region.map(|r| r[Region::Subordinate as usize]),
            cracks_primary_after_cycling: by_region.map(|r| r[Region::Primary as usize]),
            state_hash_after_cycling: hash_after_cycling.map(|h| format!("{h:016x}")),
            cycle_jumps: result.jumps.clone(),
        }
    }
}

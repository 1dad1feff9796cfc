//! What a test produced, as the results files hold it: the curve, the cracks, the peak
//! and residual strength ([`ShearResult`]), the summary of `summary.json`
//! ([`summary::Summary`]), the CSV files ([`csv`]) and the crack statistics of the
//! paper's Figs. 11-17 ([`cracks`]).

pub mod cracks;
pub mod csv;
pub mod summary;

use crate::error::TestFailure;
use crate::store::VecStore;
use rockjoint_core::cracks::{CrackEvent, CrackTally};
use rockjoint_core::params::RunParams;
use rockjoint_core::protocol::direct::CurvePoint;
use rockjoint_core::protocol::observe::{mm, peak_and_residual, stress_pa};
use rockjoint_core::world::World;

/// Everything a direct shear run produced.
pub struct ShearResult {
    pub curve: Vec<CurvePoint>,
    pub cracks: Vec<CrackEvent>,
    pub consolidation_steps: u64,
    pub consolidation_converged: bool,
    pub state_hash: u64,
    pub steps: u64,
    pub peak_mpa: f64,
    pub residual_mpa: f64,
    /// Every crack of the specimen's history at the end of the run (assembly and
    /// consolidation included), by kind and region.
    pub crack_tally: CrackTally,
    /// Frictional work dissipated at the smooth joint's contacts since assembly (J, for
    /// the specimen's thickness; `contact::smooth_joint`).
    pub joint_work_j: f64,
    /// The discs' wear at the end of the run (with `joint_wear` on).
    pub wear: Option<WearSummary>,
    /// Why the run stopped early (the curve and cracks up to then are kept).
    pub error: Option<TestFailure>,
}

/// (shear displacement in mm, shear stress in MPa) of curve rows.
pub fn stress_curve<'a>(
    rows: impl Iterator<Item = &'a CurvePoint>,
    p: &RunParams,
) -> Vec<(f64, f64)> {
    let (w, t) = (p.specimen.width_m, p.specimen.thickness_m);
    rows.map(|c| (mm(c.shear_disp), stress_pa(c.shear_force, w, t) * 1e-6))
        .collect()
}

impl ShearResult {
    /// A run's result: its records, the peak and residual strength of `tau` (the stress
    /// curve of the stage that counts), the final state, and why it stopped early, if it did.
    pub fn new(
        curve: Vec<CurvePoint>,
        cracks: Vec<CrackEvent>,
        (consolidation_steps, consolidation_converged): (u64, bool),
        tau: &[(f64, f64)],
        world: &mut World<VecStore>,
        failure: Option<TestFailure>,
    ) -> ShearResult {
        let (peak_mpa, residual_mpa) = peak_and_residual(tau).unwrap_or((f64::NAN, f64::NAN));
        ShearResult {
            curve,
            cracks,
            consolidation_steps,
            consolidation_converged,
            state_hash: world.state_hash(),
            steps: world.state.step,
            peak_mpa,
            residual_mpa,
            crack_tally: world.state.cracks,
            joint_work_j: rockjoint_core::units::convert::energy_j(world.state.joint_work),
            wear: WearSummary::of(world),
            error: failure,
        }
    }
}

/// How worn the discs are (`contact::joint_wear`): the `joint_wear` section of
/// `summary.json`.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct WearSummary {
    /// Discs with any wear.
    pub worn_discs: u32,
    /// The largest damage `D` (the worn fraction of a disc; its bonds keep `1 - D`).
    pub largest_damage: f64,
    /// The mean `D` over the worn discs.
    pub mean_damage_of_worn: f64,
}

impl WearSummary {
    /// `None` without `joint_wear`.
    pub fn of(world: &mut World<VecStore>) -> Option<WearSummary> {
        use rockjoint_core::contact::joint_wear::DAMAGE_ONE;
        use rockjoint_core::store::Store;
        if !world.constants.wear.is_on() {
            return None;
        }
        let n = world.state.particles as usize;
        let worn: Vec<f64> = world.store.slices().wear[..n]
            .iter()
            .filter(|&&d| d > 0)
            .map(|&d| d as f64 / DAMAGE_ONE as f64)
            .collect();
        Some(WearSummary {
            worn_discs: worn.len() as u32,
            largest_damage: worn.iter().copied().fold(0.0, f64::max),
            mean_damage_of_worn: if worn.is_empty() {
                0.0
            } else {
                worn.iter().sum::<f64>() / worn.len() as f64
            },
        })
    }
}

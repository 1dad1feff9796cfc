//! The simulations a calibration runs, each cut short where its targets allow, and the
//! cache that keeps every finished one.
//!
//! A simulation is a test (uniaxial, intact shear, joint shear) at one condition on one
//! packing with one parameter set. Targets at the same condition share it (a joint's peak
//! and residual come from one run; the UCS and the modulus from one compression).
//!
//! **When a shear run has passed its peak** ([`PeakStop`]): a run that may stop past its
//! peak (a target's `stop_past_peak`) stops once the stress has fallen below `(1 - drop)`
//! of its peak so far *and* the shear displacement is at least `after_mm` beyond that
//! peak. Only some runs may: measured on the three Table 2 cases over ten packings at
//! coarse resolution (docs/calibration.md, "When a run has passed its peak"), every 45 deg
//! / 4 MPa run (gnawing: the primary asperity is sheared through and the stress falls for
//! good) stops after its full-length peak, on average at 4.2 of 10 mm, but a climbing
//! joint's stress is a sawtooth along the whole climb, and 5 of the 20 runs at 15/1 and
//! 30/2 reach their 10 mm maximum after a fall of 30 % lasting 3 mm (two packings lock on
//! a secondary tooth at 8-9 mm); asking the dilation to have stopped rising as well still
//! cuts 3: no rule on the stress or the dilation tells those apart, so those runs go the
//! whole way. Intact shear falls for good once the specimen is
//! sheared through. A run any of whose targets is a residual runs to full length.
//!
//! **The cache**: every finished simulation is written to `sim-<key>.json` in the cache
//! directory, atomically, where `key` hashes everything the result depends on: the test,
//! the full parameter set, the stopping rule, the version of this module's records, and
//! the physics itself, fingerprinted by the state hash of the core's reference run
//! ([`rockjoint_core::reference`], a fraction of a second), so that a build whose
//! stepping differs by one bit never reads another build's results. A calibration that is
//! interrupted and started again re-runs the same deterministic search, finds every
//! finished simulation there and so reaches the same result; a file that does not read
//! or whose inputs differ from its key's is re-run. What the search uses is always the
//! value read back from the file, so a fresh and a resumed calibration see the same bits.

use super::targets::TestKind;
use crate::error::RunError;
use crate::exec::Rayon;
use crate::files::write_atomic;
use crate::packing_cache::PackingCache;
use crate::shear_test::direct::DirectRun;
use crate::specimen::build_specimen;
use crate::store::VecStore;
use crate::uniaxial_test::{run_uniaxial, Sense};
use rockjoint_core::exec::Serial;
use rockjoint_core::params::RunParams;
use rockjoint_core::protocol::direct::Event;
use rockjoint_core::protocol::failure_mode;
use rockjoint_core::protocol::observe::{mm, stress_pa};
use rockjoint_core::reference;
use rockjoint_core::specimen::assembly::grid_cells;
use rockjoint_core::specimen::packing;
use rockjoint_core::state_hash::StateHasher;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::time::Instant;

/// Bump when what a simulation computes or records changes: old cache files then miss.
pub const CACHE_VERSION: u64 = 1;

/// The rule that ends a peak-only shear run (module docs).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PeakStop {
    /// Shear displacement beyond the peak so far (mm).
    pub after_mm: f64,
    /// Relative fall below the peak so far.
    pub drop: f64,
}

impl Default for PeakStop {
    fn default() -> Self {
        // docs/calibration.md, "When a run has passed its peak": right on all ten 45/4
        // packings (1 or 2 mm beyond the peak cut some 15/1 and 30/2 runs as well).
        PeakStop {
            after_mm: 3.0,
            drop: 0.3,
        }
    }
}

/// One simulation: a test at a condition, with full parameters (seed included).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Simulation {
    pub test: TestKind,
    /// Run to `loading.max_disp_m` even past the peak (a residual is wanted).
    pub full_length: bool,
    pub params: RunParams,
    pub peak_stop: PeakStop,
    /// Uniaxial and tension: platen velocity (m/s) and maximum strain.
    pub platen_velocity_m_s: f64,
    pub max_strain: f64,
}

/// What a simulation measured (the cache file's content, with its inputs).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Outcome {
    pub peak_mpa: Option<f64>,
    pub residual_mpa: Option<f64>,
    pub ucs_mpa: Option<f64>,
    pub youngs_modulus_gpa: Option<f64>,
    /// Direct tension: the peak tensile stress (MPa).
    #[serde(default)]
    pub tensile_strength_mpa: Option<f64>,
    /// Shear tests: largest normal displacement (mm; dilation positive).
    pub max_dilation_mm: Option<f64>,
    pub peak_at_mm: Option<f64>,
    /// Shear displacement (mm) or axial strain (uniaxial) where the run ended.
    pub ended_at: f64,
    pub cracks_tensile: u64,
    pub cracks_shear: u64,
    pub state_hash: String,
    /// `complete`, `past its peak` or `failed: ...`.
    pub status: String,
    /// Seconds of one thread (not part of any result).
    pub cost_s: f64,
}

impl Outcome {
    pub fn failed(&self) -> bool {
        self.status.starts_with("failed")
    }
}

#[derive(serde::Serialize, serde::Deserialize)]
struct CacheFile {
    version: u64,
    simulation: Simulation,
    outcome: Outcome,
}

/// The state hash of the core's reference run: what this build's physics computes.
pub fn physics_fingerprint() -> Result<u64, RunError> {
    static FINGERPRINT: OnceLock<Result<u64, rockjoint_core::error::Error>> = OnceLock::new();
    let r = FINGERPRINT.get_or_init(|| {
        let p = reference::params();
        let n = packing::particle_count(&p);
        reference::run(VecStore::new(n + 1, grid_cells(&p)), reference::STEPS)
    });
    Ok((*r)?)
}

impl Simulation {
    /// The hash naming its cache file (module docs), under this build's
    /// [`physics_fingerprint`].
    pub fn key(&self, fingerprint: u64) -> u64 {
        let mut h = StateHasher::default();
        h.u64(CACHE_VERSION);
        h.u64(fingerprint);
        h.bytes(env!("CARGO_PKG_VERSION").as_bytes());
        // serde_json cannot fail on these plain structs of numbers and strings.
        let json = serde_json::to_vec(self).unwrap_or_default();
        h.bytes(&json);
        h.finish()
    }

    fn path(&self, dir: &Path) -> Result<PathBuf, RunError> {
        let key = self.key(physics_fingerprint()?);
        Ok(dir.join(format!("sim-{key:016x}.json")))
    }

    /// The cached outcome, if a valid file for exactly this simulation is there.
    pub fn cached(&self, dir: &Path) -> Result<Option<Outcome>, RunError> {
        let Ok(bytes) = std::fs::read(self.path(dir)?) else {
            return Ok(None);
        };
        let file: Option<CacheFile> = serde_json::from_slice(&bytes).ok();
        Ok(file
            .filter(|f| f.version == CACHE_VERSION && f.simulation == *self)
            .map(|f| f.outcome))
    }

    /// Runs the simulation on one thread, writes its cache file and returns the outcome as
    /// read back from it.
    pub fn run(&self, dir: &Path, packings: Option<&PackingCache>) -> Result<Outcome, RunError> {
        let started = Instant::now();
        let mut outcome = match self.test {
            TestKind::Uniaxial => self.unconfined(Sense::Compression, packings)?,
            TestKind::Tension => self.unconfined(Sense::Tension, packings)?,
            TestKind::IntactShear | TestKind::JointShear => self.shear(packings)?,
        };
        outcome.cost_s = started.elapsed().as_secs_f64();
        let file = CacheFile {
            version: CACHE_VERSION,
            simulation: self.clone(),
            outcome,
        };
        let bytes =
            serde_json::to_vec_pretty(&file).map_err(|e| RunError::Encode(e.to_string()))?;
        let path = self.path(dir)?;
        write_atomic(&path, &bytes).map_err(|error| RunError::Io {
            path: path.clone(),
            error,
        })?;
        let back: CacheFile =
            serde_json::from_slice(&bytes).map_err(|e| RunError::Encode(e.to_string()))?;
        Ok(back.outcome)
    }

    fn unconfined(
        &self,
        sense: Sense,
        packings: Option<&PackingCache>,
    ) -> Result<Outcome, RunError> {
        let r = run_uniaxial(
            &self.params,
            sense,
            self.platen_velocity_m_s,
            self.max_strain,
            packings,
        )?;
        let finite = |v: f64| v.is_finite().then_some(v);
        let compressed = sense == Sense::Compression;
        Ok(Outcome {
            peak_mpa: None,
            residual_mpa: None,
            ucs_mpa: finite(r.strength_mpa).filter(|_| compressed),
            youngs_modulus_gpa: finite(r.youngs_modulus_gpa).filter(|_| compressed),
            tensile_strength_mpa: finite(r.strength_mpa).filter(|_| !compressed),
            max_dilation_mm: None,
            peak_at_mm: None,
            ended_at: r.curve.last().map_or(0.0, |c| c.0),
            cracks_tensile: r.cracks_tensile,
            cracks_shear: r.cracks_shear,
            state_hash: format!("{:016x}", r.state_hash),
            status: match &r.error {
                None => "complete".into(),
                Some(e) => format!("failed: {e}"),
            },
            cost_s: 0.0,
        })
    }

    fn shear(&self, packings: Option<&PackingCache>) -> Result<Outcome, RunError> {
        let p = &self.params;
        let pool = Rayon::new(1)?;
        let mut spec = build_specimen(p, &pool, packings)?;
        let mut run = DirectRun::new(p, spec.assembly.timestep_s)?;
        let (w, t) = (p.specimen.width_m, p.specimen.thickness_m);
        let mut peak = (f64::NEG_INFINITY, 0.0);
        let mut status = "complete".to_string();
        loop {
            match run.next_event(&mut spec.world, &Serial) {
                Err(e) => {
                    status = format!("failed: {e}");
                    break;
                }
                Ok(Event::Finished) => break,
                Ok(Event::Consolidated { .. }) => {}
                Ok(Event::Point(pt)) => {
                    let (d, tau) = (mm(pt.shear_disp), stress_pa(pt.shear_force, w, t) * 1e-6);
                    if tau > peak.0 {
                        peak = (tau, d);
                    }
                    let s = self.peak_stop;
                    if !self.full_length
                        && d >= peak.1 + s.after_mm
                        && tau < (1.0 - s.drop) * peak.0
                    {
                        status = "past its peak".into();
                        break;
                    }
                }
            }
        }
        // The failure, if any, is in `status`; the result is of the curve up to it.
        let result = run.finish(&mut spec.world, p, crate::shear_test::Stop::Finished);
        let max_dil = result
            .curve
            .iter()
            .map(|c| mm(c.normal_disp))
            .fold(f64::NEG_INFINITY, f64::max);
        let finite = |v: f64| v.is_finite().then_some(v);
        let tally = spec.world.state.cracks;
        Ok(Outcome {
            peak_mpa: finite(result.peak_mpa),
            residual_mpa: if status == "complete" {
                finite(result.residual_mpa)
            } else {
                None
            },
            ucs_mpa: None,
            youngs_modulus_gpa: None,
            tensile_strength_mpa: None,
            max_dilation_mm: finite(max_dil),
            peak_at_mm: peak.0.is_finite().then_some(peak.1),
            ended_at: result.curve.last().map_or(0.0, |c| mm(c.shear_disp)),
            cracks_tensile: tally.tensile,
            cracks_shear: tally.shear,
            state_hash: format!("{:016x}", result.state_hash),
            status,
            cost_s: 0.0,
        })
    }
}

/// The failure mode of a mean maximum dilation (mm) on a joint of `angle_deg`.
pub fn mode_of(max_dilation_mm: f64, p: &RunParams) -> &'static str {
    failure_mode::classify(
        max_dilation_mm * 1e-3,
        p.specimen.angle_deg,
        p.specimen.wavelength_m,
    )
    .name()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sim() -> Simulation {
        Simulation {
            test: TestKind::JointShear,
            full_length: false,
            params: RunParams::default(),
            peak_stop: PeakStop::default(),
            platen_velocity_m_s: 0.05,
            max_strain: 0.02,
        }
    }

    #[test]
    fn the_key_follows_the_inputs_and_the_physics() {
        let a = sim();
        let mut b = sim();
        b.params.material.joint_friction = 0.3;
        assert_ne!(a.key(1), b.key(1), "another parameter set");
        assert_ne!(a.key(1), a.key(2), "another build's physics");
        assert_eq!(a.key(1), sim().key(1));
        let mut c = sim();
        c.full_length = true;
        assert_ne!(a.key(1), c.key(1), "another stopping rule");
    }

    #[test]
    fn a_damaged_or_foreign_cache_file_is_not_read() {
        let dir = std::env::temp_dir().join(format!("rj-sim-cache-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let s = sim();
        let path = s.path(&dir).unwrap();
        std::fs::write(&path, b"{ not json").unwrap();
        assert_eq!(s.cached(&dir).unwrap(), None, "garbage");
        let outcome = Outcome {
            peak_mpa: Some(1.0),
            residual_mpa: None,
            ucs_mpa: None,
            youngs_modulus_gpa: None,
            tensile_strength_mpa: None,
            max_dilation_mm: None,
            peak_at_mm: None,
            ended_at: 1.0,
            cracks_tensile: 0,
            cracks_shear: 0,
            state_hash: String::new(),
            status: "complete".into(),
            cost_s: 0.0,
        };
        let mut other = sim();
        other.params.specimen.seed = 9;
        let foreign = CacheFile {
            version: CACHE_VERSION,
            simulation: other,
            outcome: outcome.clone(),
        };
        std::fs::write(&path, serde_json::to_vec(&foreign).unwrap()).unwrap();
        assert_eq!(s.cached(&dir).unwrap(), None, "another simulation's file");
        let own = CacheFile {
            version: CACHE_VERSION,
            simulation: s.clone(),
            outcome: outcome.clone(),
        };
        std::fs::write(&path, serde_json::to_vec(&own).unwrap()).unwrap();
        assert_eq!(s.cached(&dir).unwrap(), Some(outcome));
        let _ = std::fs::remove_dir_all(&dir);
    }
}

//! Physical parameters in SI units; the defaults are the paper's values but where calibrated (below).
//!
//! These are set-up inputs (floats are allowed here: they are converted once to the
//! integer units of [`crate::units`] by [`crate::specimen::assembly`] and never touched by
//! the stepping loop). Every default cites its source in Liu et al. (the seed paper):
//! Table 3 (particles and parallel bonds), Table 4 (smooth joint), section 2 and 4.3
//! (specimen and loading).
//!
//! Calibrated away from the paper by `rockjoint calibrate --targets data/targets/paper.toml`
//! (coarse resolution, the mean over packings 1-3, validated on packings 4-13;
//! docs/calibration.md, "The calibrated defaults"), the moduli and bond strengths to the
//! sandstone (section 2: UCS 60.34 MPa, E 13.63 GPa, c 6.25 MPa, phi 41.29 deg) and two
//! smooth-joint parameters to Table 2:
//!
//! | parameter | paper | default | fitted to |
//! |---|---|---|---|
//! | `material.particle_modulus_pa`, `material.bond_modulus_pa` | 13.5 GPa | 6.34 GPa | E |
//! | `material.bond_tensile_strength_pa` (sd) | 22.5 (5) MPa | 17.4 (3.9) MPa | UCS, intact shear at 4 MPa |
//! | `material.bond_shear_strength_pa` (sd) | 36.5 (5) MPa | 35.4 (4.8) MPa | UCS, intact shear at 4 MPa |
//! | `material.joint_plane_window` | 0 (the joint plane of a contact is the profile segment nearest to it) | 3.89 contact radii | Table 2 |
//! | `material.joint_friction` | 0.3 (Table 4) | 0.248 | Table 2 |
//!
//! The window: a contact cannot resolve profile features smaller than itself; at coarse
//! resolution a disc (radius 1.4-2 mm) is as wide as a secondary tooth (base 4.1-5.7 mm),
//! and point-sampled tooth faces (45 deg on the slope) lock the joint (15 deg / 1 MPa
//! peaked at 3.95 MPa against 1.09 measured with the paper's set). The paper's set stays
//! available: `--config data/paper-parameters.toml`.

use crate::error::Error;

mod ranges;

/// Micro-parameters of the bonded-particle material (paper Table 3) and the smooth joint
/// (paper Table 4).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MaterialParams {
    /// Particle Young's modulus `E_c` (Table 3: 13.5 GPa); contact `k_n = 2 t E_c`, eq. (1).
    pub particle_modulus_pa: f64,
    /// Particle normal-to-shear stiffness ratio `k_n/k_s` (Table 3: 2.6), eq. (2).
    pub particle_stiffness_ratio: f64,
    /// Particle friction coefficient `mu` (Table 3: 0.5).
    pub particle_friction: f64,
    /// Particle density `rho` (Table 3: 2700 kg/m3).
    pub density_kg_m3: f64,
    /// Minimum particle radius at paper resolution (Table 3: 0.35 mm).
    pub radius_min_m: f64,
    /// Maximum particle radius at paper resolution (Table 3: 0.51 mm).
    pub radius_max_m: f64,
    /// Parallel-bond modulus `E_c bar` (Table 3: 13.5 GPa); `k_n bar = E/(R_A+R_B)`, eq. (3).
    pub bond_modulus_pa: f64,
    /// Parallel-bond stiffness ratio `k_n bar / k_s bar` (Table 3: 2.0), eq. (4).
    pub bond_stiffness_ratio: f64,
    /// Parallel-bond radius multiplier `lambda bar` (Table 3: 1.1), eq. (5).
    pub bond_radius_multiplier: f64,
    /// Moment-contribution factor `beta` of the bond's tensile criterion
    /// ([`crate::contact::parallel_bond`]; PFC 5's `pb_mcf`). 1 = beam theory, the PFC2D
    /// bond of the paper (Table 3 names none).
    pub bond_moment_factor: f64,
    /// Mean parallel-bond tensile strength `sigma_c bar` (Table 3: 22.5 MPa).
    pub bond_tensile_strength_pa: f64,
    /// Standard deviation of the tensile strength (Table 3: +-5 MPa).
    pub bond_tensile_strength_sd_pa: f64,
    /// Mean parallel-bond shear strength `tau_c bar` (Table 3: 36.5 MPa).
    pub bond_shear_strength_pa: f64,
    /// Standard deviation of the shear strength (Table 3: +-5 MPa).
    pub bond_shear_strength_sd_pa: f64,
    /// Bonds never break (verification runs: Patton sawtooth, flat-joint friction).
    pub bonds_unbreakable: bool,
    /// Bonds are installed between same-side particles whose gap is at most this fraction
    /// of the smaller radius (PFC's installation gap; 0 = touching or overlapping only).
    pub bond_gap_ratio: f64,
    /// Smooth-joint normal stiffness `k_nj` (Table 4: 100 GPa/m).
    pub joint_normal_stiffness_pa_m: f64,
    /// Smooth-joint shear stiffness `k_sj` (Table 4: 100 GPa/m).
    pub joint_shear_stiffness_pa_m: f64,
    /// Smooth-joint friction coefficient `mu_j` (Table 4: 0.3; calibrated default: see
    /// the module docs).
    pub joint_friction: f64,
    /// Half-width of the stretch of profile a smooth joint takes its plane from, in
    /// multiples of the contact radius `R = lambda min(R_A, R_B)`: the plane is the mean
    /// of the profile over the contact's own width (see `contact::smooth_joint`).
    /// 0 = the segment nearest to the contact (a point sample of the profile, the paper's
    /// model); calibrated default: see the module docs.
    pub joint_plane_window: f64,
    /// The smooth joint's force acts at the contact point, as in PFC, and so turns the
    /// discs on the joint surface (`contact::smooth_joint::contact_point_moments`).
    /// `false` (default): it acts through the centres, the model the calibration was made
    /// with.
    pub joint_contact_moment: bool,
    /// The smooth joint is assigned as PFC assigns it: to the contacts across the profile
    /// that touch when the specimen is assembled (the bonds the joint replaces, paper
    /// section 4.2), for as long as their discs touch. A contact that forms across the
    /// profile later, or again after its discs parted, is an ordinary grain contact
    /// (linear, particle friction), so the blocks can interlock at the particle scale
    /// (Bahaaddini et al. 2013). `false` (default): every contact across the profile is a
    /// smooth joint whenever it touches.
    pub joint_installed_only: bool,
    /// Local non-viscous damping coefficient (PFC default 0.7; docs/design.md).
    pub damping: f64,
    /// Local damping acts on each disc's absolute velocity, as PFC's does. `false`
    /// (default): on its velocity relative to its block's rigid motion
    /// (`dynamics::integrate`), so that the shearing upper block is not dragged.
    pub damping_absolute: bool,
}

impl MaterialParams {
    /// The paper's micro-parameters as its Tables 3 and 4 give them (the smooth joint's
    /// plane from the profile segment nearest to the contact, as in PFC2D), with the two
    /// choices the tables leave open at PFC's values (moment contribution 1, installation
    /// gap 5 %, local damping 0.7). `data/paper-parameters.toml` sets exactly these.
    pub fn paper() -> Self {
        MaterialParams {
            particle_modulus_pa: 13.5e9,
            particle_stiffness_ratio: 2.6,
            particle_friction: 0.5,
            density_kg_m3: 2700.0,
            radius_min_m: 0.35e-3,
            radius_max_m: 0.51e-3,
            bond_modulus_pa: 13.5e9,
            bond_stiffness_ratio: 2.0,
            bond_radius_multiplier: 1.1,
            bond_moment_factor: 1.0,
            bond_tensile_strength_pa: 22.5e6,
            bond_tensile_strength_sd_pa: 5.0e6,
            bond_shear_strength_pa: 36.5e6,
            bond_shear_strength_sd_pa: 5.0e6,
            bonds_unbreakable: false,
            bond_gap_ratio: 0.05,
            joint_normal_stiffness_pa_m: 100e9,
            joint_shear_stiffness_pa_m: 100e9,
            joint_friction: 0.3,
            joint_plane_window: 0.0,
            joint_contact_moment: false,
            joint_installed_only: false,
            damping: 0.7,
            damping_absolute: false,
        }
    }
}

impl Default for MaterialParams {
    /// The paper's set with the parameters `rockjoint calibrate` fitted at coarse
    /// resolution (module docs; `data/calibrated-coarse.toml` holds the same values).
    fn default() -> Self {
        MaterialParams {
            particle_modulus_pa: CALIBRATED_PARTICLE_MODULUS_PA,
            bond_modulus_pa: CALIBRATED_BOND_MODULUS_PA,
            bond_tensile_strength_pa: CALIBRATED_BOND_TENSILE_STRENGTH_PA,
            bond_tensile_strength_sd_pa: CALIBRATED_BOND_TENSILE_STRENGTH_SD_PA,
            bond_shear_strength_pa: CALIBRATED_BOND_SHEAR_STRENGTH_PA,
            bond_shear_strength_sd_pa: CALIBRATED_BOND_SHEAR_STRENGTH_SD_PA,
            joint_friction: CALIBRATED_JOINT_FRICTION,
            joint_plane_window: CALIBRATED_JOINT_PLANE_WINDOW,
            ..MaterialParams::paper()
        }
    }
}

// The calibrated values as `rockjoint calibrate --targets data/targets/paper.toml` wrote
// them (docs/calibration.md, "The calibrated defaults"): every digit kept, so the
// defaults are the set that was validated.
/// Bond modulus (Table 3: 13.5 GPa), and the contact modulus scaled with it (Table 3:
/// 13.5 GPa; the scaling's last bit differs).
const CALIBRATED_BOND_MODULUS_PA: f64 = 6.340890784767542e9;
const CALIBRATED_PARTICLE_MODULUS_PA: f64 = 6.340890784767543e9;
/// Bond tensile strength (Table 3: 22.5 MPa), its scatter at Table 3's CoV.
const CALIBRATED_BOND_TENSILE_STRENGTH_PA: f64 = 1.7381239967945054e7;
const CALIBRATED_BOND_TENSILE_STRENGTH_SD_PA: f64 = 3.862497770654456e6;
/// Bond shear strength (Table 3: 36.5 MPa), its scatter at Table 3's CoV.
const CALIBRATED_BOND_SHEAR_STRENGTH_PA: f64 = 3.5355370810947254e7;
const CALIBRATED_BOND_SHEAR_STRENGTH_SD_PA: f64 = 4.843201480951679e6;
/// Smooth-joint friction (Table 4: 0.3).
const CALIBRATED_JOINT_FRICTION: f64 = 0.24806396484375;
/// Joint-plane window in contact radii (the paper's model: 0).
const CALIBRATED_JOINT_PLANE_WINDOW: f64 = 3.8876953125;

/// The graded set's interaction range: the largest bonded gap over the smaller radius, the
/// top of the range (0.5); with rolling resistance it gives UCS / sigma_t of 10
/// (docs/calibration.md, "The tensile strength").
const GRADED_INTERACTION_GAP_RATIO: f64 = 0.5;
/// The graded set's rolling friction coefficient: the top of the 0.05-0.5 the DEM
/// calibrations of sands and crushed rock use (Ai et al. 2011); it raises the UCS 15 %
/// and leaves the tensile strength (docs/calibration.md, "The tensile strength").
const GRADED_ROLLING_RESISTANCE: f64 = 0.5;

/// The specimen: size, packing and joint geometry (paper sections 2 and 4.3).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SpecimenParams {
    /// Specimen width (section 2: 160 mm).
    pub width_m: f64,
    /// Specimen height (section 2: 120 mm).
    pub height_m: f64,
    /// Out-of-plane thickness `t` of the 2D model (section 4.1: t = 1).
    pub thickness_m: f64,
    /// Porosity of the packing (section 4.3: 0.14), reached by radius expansion before the
    /// isotropic-stress installation (which may open it slightly; the run reports the final value).
    pub porosity: f64,
    /// Isotropic stress locked into the packing before bonding (PFC material genesis; a
    /// small fraction of the strength so the cut specimen does not spring apart).
    pub isotropic_stress_pa: f64,
    /// Radius factor: radii are uniform in `[r_min, r_max] * factor`. See [`Resolution`].
    /// In a graded specimen, the factor away from the joint.
    pub radius_factor: f64,
    /// Radius factor of a band of finer discs about the joint (a graded specimen,
    /// [`crate::specimen::grading`]); 0: none, the specimen is uniform.
    pub band_radius_factor: f64,
    /// The band's margin beyond the teeth on each side of the mean plane (m).
    pub band_margin_m: f64,
    /// Height over which the radius factor rises from the band's to `radius_factor`,
    /// on each side of the band (m).
    pub band_transition_m: f64,
    /// Seed of the packing and of the bond-strength scatter.
    pub seed: u64,
    /// Primary asperity (waviness) base angle `i_w` in degrees; 0 = planar joint.
    pub angle_deg: f64,
    /// Primary wavelength `lambda_w` (section 2: 40 mm).
    pub wavelength_m: f64,
    /// Secondary (unevenness) teeth per primary slope (section 2: 5).
    pub secondary_teeth: u32,
    /// Secondary tooth base angle (section 2: 45 deg).
    pub secondary_angle_deg: f64,
    /// Cut by the joint (the shear specimen). `false` gives an intact bonded block loaded
    /// by top and bottom platens only (uniaxial compression, for calibrating the material).
    pub jointed: bool,
    /// Sheared intact: the shear box and its frames are those of the jointed specimen
    /// (split at the profile), but the contacts across the profile are bonded like any
    /// other and no smooth joint is ever made. `shear` then measures the direct shear
    /// strength of the bonded material itself; over a few normal stresses, its strength
    /// envelope (`c`, `phi`), to set against the rock's (section 2: 6.25 MPa, 41.29 deg).
    /// Cracks are not classified by region (all `bulk`). Needs `jointed`.
    pub intact: bool,
}

impl SpecimenParams {
    /// True when the specimen has a smooth joint along its profile (jointed, not intact).
    pub fn has_smooth_joint(&self) -> bool {
        self.jointed && !self.intact
    }
}

impl Default for SpecimenParams {
    fn default() -> Self {
        SpecimenParams {
            width_m: 0.160,
            height_m: 0.120,
            thickness_m: 1.0,
            porosity: 0.14,
            isotropic_stress_pa: 0.5e6,
            radius_factor: Resolution::Medium.radius_factor(),
            band_radius_factor: 0.0,
            // A secondary tooth's height at 45 deg (2.8 mm) and more: the cracks of the
            // paper's Figs. 11-13 lie within it of the profile.
            band_margin_m: 0.005,
            // About two coarse disc diameters (coarse radii 1.4-2.0 mm).
            band_transition_m: 0.008,
            seed: 1,
            angle_deg: 15.0,
            wavelength_m: 0.040,
            secondary_teeth: 5,
            secondary_angle_deg: 45.0,
            jointed: true,
            intact: false,
        }
    }
}

/// Loading and time integration (paper section 4.3; docs/design.md).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LoadingParams {
    /// Constant normal stress of the CNL test (Table 1: 1, 2, 3, 4 MPa).
    pub normal_stress_pa: f64,
    /// Horizontal velocity of the upper block (section 4.3: 0.2 m/s).
    pub shear_velocity_m_s: f64,
    /// Shear displacement at which the test stops (section 3: 10 mm).
    pub max_disp_m: f64,
    /// Shear displacement between two rows of the curve.
    pub record_interval_m: f64,
    /// Mass scaling factor (1 = physical density). Density scaling by `s` lengthens the
    /// stable timestep by `sqrt(s)`; stated in the run summary.
    pub density_scale: f64,
    /// Fraction of the critical timestep `sqrt(m/k)` used (PFC uses 0.8).
    pub timestep_safety: f64,
    /// In a graded specimen, weigh each disc smaller than the coarse discs' smallest radius
    /// `R_c` as a disc of radius `R_c` (its mass times `(R_c / R)^2`), so that the timestep
    /// is the coarse specimen's rather than the band's (in 2D the stable timestep is
    /// proportional to the radius: [`crate::dynamics::timestep`]). PFC's density scaling
    /// for quasi-static tests; it makes the band's discs heavier, so its effect on a test
    /// is to be measured against the uniform band-size specimen (docs/calibration.md).
    pub graded_density_scaling: bool,
    /// Steps over which the shear velocity ramps up from zero (avoids a shock).
    pub ramp_steps: u32,
    /// Upper bound on the consolidation steps before shearing starts.
    pub max_consolidation_steps: u32,
    /// How the frame reverses at a bound of a cyclic test ([`crate::protocol::cyclic`]).
    pub reversal: Reversal,
    /// Whether settled cycles may be skipped by extrapolation (the run library's cycle
    /// jump, `rockjoint_run::shear_test::cycle_jump`).
    pub cycle_jump: CycleJump,
}

/// Whether a cyclic test may skip cycles whose loops have settled.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CycleJump {
    /// Every cycle simulated: the reference.
    #[default]
    Off,
    /// Once a cycle repeats the one before, the discs' wear is extrapolated over as many
    /// cycles as keep every disc's damage step small, and cycling resumes from there.
    Auto,
}

impl CycleJump {
    pub fn name(self) -> &'static str {
        match self {
            CycleJump::Off => "off",
            CycleJump::Auto => "auto",
        }
    }
}

/// How the upper frame turns round at a bound of a cyclic test.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Reversal {
    /// The velocity swings over `ramp_steps / 4` steps and the frame slows near a bound,
    /// so that a reversal launches no stress wave (the project's protocol).
    #[default]
    Smooth,
    /// The paper's (section 4.4): `+v` to `-v` from one step to the next, at full speed up
    /// to the bound; every reversal sends a velocity jump of `2 v` into the specimen.
    Instant,
}

impl Reversal {
    pub fn name(self) -> &'static str {
        match self {
            Reversal::Smooth => "smooth",
            Reversal::Instant => "instant",
        }
    }

    /// The reversal of this name (`smooth`, `instant`).
    pub fn from_name(name: &str) -> Option<Reversal> {
        [Reversal::Smooth, Reversal::Instant]
            .into_iter()
            .find(|r| r.name() == name)
    }
}

impl Default for LoadingParams {
    fn default() -> Self {
        LoadingParams {
            normal_stress_pa: 1.0e6,
            shear_velocity_m_s: 0.2,
            max_disp_m: 0.010,
            record_interval_m: 0.02e-3,
            density_scale: 1.0,
            timestep_safety: 0.8,
            graded_density_scaling: false,
            ramp_steps: 2000,
            max_consolidation_steps: 40_000,
            reversal: Reversal::Smooth,
            cycle_jump: CycleJump::Off,
        }
    }
}

/// Named resolutions. Radius factors are chosen so that the particle count at porosity
/// 0.14 is the paper's 20,316 (`Paper`), a quarter of it (`Medium`) or a sixteenth
/// (`Coarse`). `Graded` is a graded specimen ([`crate::specimen::grading`]): coarse discs
/// away from the joint, medium ones in a band about its teeth.
///
/// Why not factor 1.0 for the paper: with radii uniform in [0.35, 0.51] mm, a 160 x 120 mm
/// specimen at 2D porosity 0.14 holds 28,101 discs, not the 20,316 the paper states; the
/// two statements of section 4.3 cannot both hold. We keep the porosity and the count and
/// scale the radii by 1.176 (same size ratio 1.457, Table 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Resolution {
    Coarse,
    Graded,
    Medium,
    Paper,
}

/// Particle count stated for the paper's specimen (section 4.3).
pub const PAPER_PARTICLE_COUNT: f64 = 20_316.0;
/// Discs of radii uniform in [0.35, 0.51] mm at porosity 0.14 in 160 x 120 mm.
const COUNT_AT_FACTOR_ONE: f64 = 28_101.0;

impl Resolution {
    /// Every named resolution, coarsest first.
    pub const ALL: [Resolution; 4] = [
        Resolution::Coarse,
        Resolution::Graded,
        Resolution::Medium,
        Resolution::Paper,
    ];

    /// The radius factor of the specimen's discs (of a graded one's away from the joint).
    pub fn radius_factor(self) -> f64 {
        let divisor = match self {
            Resolution::Coarse | Resolution::Graded => 16.0,
            Resolution::Medium => 4.0,
            Resolution::Paper => 1.0,
        };
        libm::sqrt(COUNT_AT_FACTOR_ONE / (PAPER_PARTICLE_COUNT / divisor))
    }

    /// The radius factor of the band of finer discs about the joint
    /// (`specimen.band_radius_factor`): medium discs for `Graded`, 0 (uniform) for the
    /// others.
    pub fn band_radius_factor(self) -> f64 {
        match self {
            Resolution::Graded => Resolution::Medium.radius_factor(),
            _ => 0.0,
        }
    }

    /// Whether the specimen is graded (a band of finer discs about the joint).
    pub fn is_graded(self) -> bool {
        self.band_radius_factor() > 0.0
    }

    pub fn name(self) -> &'static str {
        match self {
            Resolution::Coarse => "coarse",
            Resolution::Graded => "graded",
            Resolution::Medium => "medium",
            Resolution::Paper => "paper",
        }
    }

    /// The resolution of this name (`coarse`, `graded`, `medium`, `paper`).
    pub fn from_name(name: &str) -> Option<Resolution> {
        Resolution::ALL.into_iter().find(|r| r.name() == name)
    }
}

/// DEM micro-effects beyond the paper's model ([`crate::micro_effects`]); each leaves the paper's model
/// when at its default.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EffectsParams {
    /// `bond_fatigue` ([`crate::contact::bond_fatigue`]).
    pub bond_fatigue: BondFatigueParams,
    /// `joint_dilation` ([`crate::contact::smooth_joint`]).
    pub joint_dilation: JointDilationParams,
    /// `strength_scatter` ([`crate::specimen::strength_scatter`]): on (normal) by default,
    /// as Table 3 has it.
    pub strength_scatter: StrengthScatterParams,
    /// `joint_wear` ([`crate::contact::joint_wear`]).
    pub joint_wear: JointWearParams,
    /// `rolling_resistance` ([`crate::contact::rolling_resistance`]).
    pub rolling_resistance: RollingResistanceParams,
    /// `interaction_range` ([`crate::micro_effects::interaction_range`]).
    pub interaction_range: InteractionRangeParams,
}

/// Bonds between near neighbours that do not touch at assembly
/// ([`crate::micro_effects::interaction_range`]; the paper's model bonds touching discs).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InteractionRangeParams {
    pub enabled: bool,
    /// Every same-side pair whose gap is at most this fraction of the smaller radius gets
    /// a bond (in place of `material.bond_gap_ratio`), in (0, 0.5].
    pub gap_ratio: f64,
}

impl Default for InteractionRangeParams {
    fn default() -> Self {
        InteractionRangeParams {
            enabled: false,
            // Scholtes & Donze 2013's interaction range of about 1.15 for equal discs
            // (bond when d <= gamma (R_A + R_B): gap <= 2 (gamma - 1) R).
            gap_ratio: 0.3,
        }
    }
}

impl RunParams {
    /// The gap (a fraction of the smaller radius) within which same-side discs are bonded
    /// at assembly: `effects.interaction_range`'s when it is on, else
    /// `material.bond_gap_ratio`.
    pub fn bond_gap_ratio(&self) -> f64 {
        let r = &self.effects.interaction_range;
        if r.enabled {
            r.gap_ratio
        } else {
            self.material.bond_gap_ratio
        }
    }
}

/// Rolling resistance of the unbonded grain contacts (`contact::rolling_resistance`; the
/// paper's model has none).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RollingResistanceParams {
    pub enabled: bool,
    /// Rolling friction coefficient `mu_r`: the rolling moment is at most `mu_r R F_n`
    /// (`contact::rolling_resistance` gives the sources and the range).
    pub coefficient: f64,
}

impl Default for RollingResistanceParams {
    fn default() -> Self {
        RollingResistanceParams {
            enabled: false,
            coefficient: 0.25,
        }
    }
}

/// Archard wear of the joint walls (`contact::joint_wear`; the paper's model has none).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct JointWearParams {
    pub enabled: bool,
    /// Archard's dimensionless wear coefficient `k`: 1e-4 (adhesive) to 1e-2 (abrasive)
    /// for rock (`contact::joint_wear` gives the sources).
    pub coefficient: f64,
    /// Archard's hardness `H` of the walls (Pa). Default: the sandstone's UCS (paper
    /// section 2: 60.34 MPa), an upper bound on the wear (a rock's indentation hardness
    /// is several times its UCS).
    pub hardness_pa: f64,
}

impl Default for JointWearParams {
    fn default() -> Self {
        JointWearParams {
            enabled: false,
            coefficient: 1e-3,
            hardness_pa: 60.34e6,
        }
    }
}

/// How bond strengths scatter (Table 3: +-5 MPa, distribution not stated).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StrengthScatterParams {
    /// `normal` (default), `uniform` or `none`.
    pub distribution: crate::specimen::strength_scatter::Distribution,
}

/// Smooth-joint dilation angle `psi` (PFC's smooth joint; Table 4 has none).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct JointDilationParams {
    pub enabled: bool,
    /// `psi` in degrees, [0, 45).
    pub angle_deg: f64,
}

impl Default for JointDilationParams {
    fn default() -> Self {
        JointDilationParams {
            enabled: false,
            angle_deg: 5.0,
        }
    }
}

/// Parameters of [`crate::contact::bond_fatigue`] (not from the paper: to be fitted).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BondFatigueParams {
    pub enabled: bool,
    /// Endurance threshold `rho_e`: load ratios below it never damage a bond.
    pub threshold: f64,
    /// Rate `C`: strength loss `(C / 2) ((rho_p - rho_e) / (1 - rho_e))^2` per cycle to a
    /// peak load ratio `rho_p`.
    pub rate: f64,
}

impl Default for BondFatigueParams {
    fn default() -> Self {
        BondFatigueParams {
            enabled: false,
            threshold: 0.5,
            rate: 0.02,
        }
    }
}

/// Everything a run needs.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunParams {
    pub material: MaterialParams,
    pub specimen: SpecimenParams,
    pub loading: LoadingParams,
    pub effects: EffectsParams,
}

/// Run parameters that passed [`RunParams::validate`]. The only way to make one is
/// [`RunParams::checked`], so what takes one (the packing, the assembly) checks nothing
/// again: parameters are validated once, where they enter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ValidParams(RunParams);

impl ValidParams {
    /// The parameters.
    pub fn get(&self) -> &RunParams {
        &self.0
    }
}

impl core::ops::Deref for ValidParams {
    type Target = RunParams;
    fn deref(&self) -> &RunParams {
        &self.0
    }
}

impl RunParams {
    /// The parameters, checked once ([`RunParams::validate`]).
    pub fn checked(self) -> Result<ValidParams, Error> {
        self.validate()?;
        Ok(ValidParams(self))
    }

    /// The set `rockjoint calibrate` fitted at coarse resolution, on uniform coarse discs
    /// (`data/calibrated-coarse.toml`).
    pub fn calibrated_coarse() -> RunParams {
        let mut p = RunParams::default();
        p.specimen.radius_factor = Resolution::Coarse.radius_factor();
        p.specimen.band_radius_factor = 0.0;
        p
    }

    /// The graded specimen ([`Resolution::Graded`]) with what its calibration
    /// (`data/targets/graded.toml`) starts from (`data/targets/graded-start.toml`): the
    /// band's discs weighed as coarse ones (`loading.graded_density_scaling`: the coarse
    /// timestep), near neighbours bonded (gap 0.5 of the smaller radius) and rolling
    /// resistance 0.5 on the grain contacts, the tensile remedy (docs/calibration.md, "The
    /// tensile strength"), on the coarse set's material (not fitted to this specimen).
    pub fn graded() -> RunParams {
        let mut p = RunParams::default();
        p.specimen.radius_factor = Resolution::Graded.radius_factor();
        p.specimen.band_radius_factor = Resolution::Graded.band_radius_factor();
        p.loading.graded_density_scaling = true;
        p.effects.interaction_range = InteractionRangeParams {
            enabled: true,
            gap_ratio: GRADED_INTERACTION_GAP_RATIO,
        };
        p.effects.rolling_resistance = RollingResistanceParams {
            enabled: true,
            coefficient: GRADED_ROLLING_RESISTANCE,
        };
        p
    }

    /// The set a named resolution starts from: coarse its own calibrated set
    /// ([`RunParams::calibrated_coarse`]), graded [`RunParams::graded`], the others the
    /// defaults on uniform discs of their size.
    pub fn at(resolution: Resolution) -> RunParams {
        match resolution {
            Resolution::Coarse => RunParams::calibrated_coarse(),
            Resolution::Graded => RunParams::graded(),
            r => {
                let mut p = RunParams::default();
                p.specimen.radius_factor = r.radius_factor();
                p.specimen.band_radius_factor = 0.0;
                p
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_resolutions_give_paper_counts() {
        RunParams::default().validate().unwrap();
        for r in Resolution::ALL {
            let p = RunParams::at(r);
            p.validate().unwrap();
            assert_eq!(p.specimen.radius_factor, r.radius_factor(), "{r:?}");
            assert_eq!(
                p.specimen.band_radius_factor,
                r.band_radius_factor(),
                "{r:?}"
            );
            assert_eq!(r.is_graded(), r == Resolution::Graded, "{r:?}");
            assert_eq!(Resolution::from_name(r.name()), Some(r));
        }
        // The graded specimen: coarse discs, a medium band, the coarse timestep.
        let g = RunParams::at(Resolution::Graded);
        assert_eq!(g.specimen.radius_factor, Resolution::Coarse.radius_factor());
        assert_eq!(
            g.specimen.band_radius_factor,
            Resolution::Medium.radius_factor()
        );
        assert!(g.loading.graded_density_scaling);
        assert!(g.effects.interaction_range.enabled && g.effects.rolling_resistance.enabled);
        assert_eq!(Resolution::from_name("fine"), None);
        let f = Resolution::Paper.radius_factor();
        assert!((f - 1.176).abs() < 0.001, "{f}");
        assert!((Resolution::Coarse.radius_factor() / f - 4.0).abs() < 1e-9);
    }

    #[test]
    fn bad_values_name_the_field() {
        let mut p = RunParams::default();
        p.specimen.angle_deg = 80.0;
        assert_eq!(
            p.validate(),
            Err(Error::InvalidParameter {
                name: "specimen.angle_deg",
                reason: "must be in [0, 75) degrees"
            })
        );
        let mut p = RunParams::default();
        p.specimen.jointed = false;
        p.specimen.intact = true;
        assert!(matches!(
            p.validate(),
            Err(Error::InvalidParameter {
                name: "specimen.intact",
                ..
            })
        ));
        p.specimen.jointed = true;
        assert_eq!(p.validate(), Ok(()));
        let mut p = RunParams::default();
        p.loading.normal_stress_pa = f64::NAN;
        assert!(matches!(
            p.validate(),
            Err(Error::InvalidParameter {
                name: "loading.normal_stress_pa",
                ..
            })
        ));
        let mut p = RunParams::default();
        p.loading.normal_stress_pa = -1.0;
        assert!(p.validate().is_err());
    }
}

//! The targets file of a calibration: laboratory values with their weights, the free
//! micro-parameters with their bounds, and the search's settings (TOML).
//!
//! ```toml
//! [search]
//! packings = 3               # packings whose mean is fitted (seeds first_seed, +1, ...)
//! validation_packings = 10   # further packings the result is checked on, never fitted
//! max_iterations = 30        # Nelder-Mead iterations per stage
//!
//! [search.joint]             # a stage's own limit and tolerance (intact or joint)
//! tolerance = 1.0e-3
//!
//! [[parameter]]
//! name = "material.bond_tensile_strength_pa"
//! min = 10.0e6
//! max = 40.0e6
//! scale_with = ["material.bond_tensile_strength_sd_pa"]   # keeps the scatter's CoV
//!
//! [[target]]
//! test = "uniaxial"
//! quantity = "ucs_mpa"
//! value = 60.34
//!
//! [[target]]
//! test = "joint_shear"
//! angle_deg = 15.0
//! normal_stress_mpa = 1.0
//! quantity = "peak_mpa"
//! value = 1.086
//! mode = "climbing"
//! ```
//!
//! Every refusal names the file, the line and the field: an unknown key or parameter,
//! reversed or out-of-range bounds, a target without the condition its test needs, a
//! quantity its test does not measure.

use crate::error::InputError;
use rockjoint_core::params::RunParams;
use rockjoint_core::protocol::failure_mode::FailureMode;
use serde::Deserialize;
use std::path::Path;
use toml::Spanned;

use super::parameters::{field_value, set_field, FreeParameter, Stage};

/// Which test measures a target.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Deserialize, serde::Serialize,
)]
#[serde(rename_all = "snake_case")]
pub enum TestKind {
    /// Unconfined compression of the unjointed bonded block ([`crate::uniaxial_test`]).
    Uniaxial,
    /// Direct tension of the unjointed bonded block, pulled by its bonded platens
    /// ([`crate::uniaxial_test`]).
    Tension,
    /// Direct shear of the intact specimen (`specimen.intact`: the same box, bonded across
    /// the profile) under constant normal stress.
    IntactShear,
    /// Direct shear of the jointed specimen under constant normal stress (Table 2).
    JointShear,
}

impl TestKind {
    pub fn name(self) -> &'static str {
        match self {
            TestKind::Uniaxial => "uniaxial",
            TestKind::Tension => "tension",
            TestKind::IntactShear => "intact_shear",
            TestKind::JointShear => "joint_shear",
        }
    }
    /// Whether the test depends on the bonded material only (the intact stage).
    pub fn is_intact(self) -> bool {
        !matches!(self, TestKind::JointShear)
    }
    /// Whether the test shears (under a normal stress) rather than loads the block
    /// unconfined.
    pub fn is_shear(self) -> bool {
        matches!(self, TestKind::IntactShear | TestKind::JointShear)
    }
}

/// What a target measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// Uniaxial compressive strength (MPa).
    UcsMpa,
    /// Direct tensile strength (MPa): the peak tensile stress of the unconfined block.
    TensileStrengthMpa,
    /// Young's modulus (GPa): the secant slope of the stress-strain curve between 10 % and
    /// 50 % of the peak (the ISRM "average modulus" of the linear part).
    YoungsModulusGpa,
    /// Peak shear stress (MPa).
    PeakMpa,
    /// Residual shear stress (MPa): the mean over the last 20 % of the run, which then runs
    /// to its full `loading.max_disp_m`.
    ResidualMpa,
}

impl Quantity {
    pub fn name(self) -> &'static str {
        match self {
            Quantity::UcsMpa => "ucs_mpa",
            Quantity::TensileStrengthMpa => "tensile_strength_mpa",
            Quantity::YoungsModulusGpa => "youngs_modulus_gpa",
            Quantity::PeakMpa => "peak_mpa",
            Quantity::ResidualMpa => "residual_mpa",
        }
    }
    fn measured_by(self, test: TestKind) -> bool {
        match self {
            Quantity::UcsMpa | Quantity::YoungsModulusGpa => test == TestKind::Uniaxial,
            Quantity::TensileStrengthMpa => test == TestKind::Tension,
            Quantity::PeakMpa | Quantity::ResidualMpa => test.is_shear(),
        }
    }
}

/// The search's settings (`[search]`).
#[derive(Clone, Debug, PartialEq, Deserialize, serde::Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct SearchSettings {
    /// Packings whose mean is fitted (K >= 1; at least 3 is the point of the tool).
    pub packings: u32,
    /// Packings the result is validated on, after the fitting ones (seeds
    /// `first_seed + packings ..`).
    pub validation_packings: u32,
    /// Seed of the first fitting packing.
    pub first_seed: u64,
    /// Nelder-Mead iterations per stage (each one to a few evaluations).
    pub max_iterations: u64,
    /// Stop a stage when the standard deviation of the simplex's objective values falls
    /// below this.
    pub tolerance: f64,
    /// Size of the initial simplex, as a fraction of each parameter's range.
    pub initial_step: f64,
    /// Fit the intact targets first with the parameters of the intact stage, then the
    /// joint targets with the others (`false`: one stage, every parameter, every target).
    pub staged: bool,
    /// Platen velocity of the uniaxial test (m/s).
    pub platen_velocity_m_s: f64,
    /// Axial strain at which a uniaxial test stops if it has not failed.
    pub uniaxial_max_strain: f64,
    /// `[search.intact]`: the intact stage's own iteration limit, tolerance and step.
    pub intact: StageSearch,
    /// `[search.joint]`: the joint stage's (its objective is the noisier one).
    pub joint: StageSearch,
}

/// A stage's own search settings, each overriding `[search]`'s when given: the stages
/// differ in how many parameters they move and in how noisy their objective is.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, serde::Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct StageSearch {
    pub max_iterations: Option<u64>,
    pub tolerance: Option<f64>,
    /// The initial simplex (a fraction of each range): small to refine about a start
    /// already near the optimum.
    pub initial_step: Option<f64>,
}

/// A stage's search settings, its own or `[search]`'s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StageLimits {
    pub max_iterations: u64,
    pub tolerance: f64,
    pub initial_step: f64,
}

impl SearchSettings {
    /// The settings of the stage `name` ("intact", "joint", or "all" when unstaged, which
    /// takes `[search]`'s).
    pub fn for_stage(&self, name: &str) -> StageLimits {
        let none = StageSearch::default();
        let own = match name {
            "intact" => &self.intact,
            "joint" => &self.joint,
            _ => &none,
        };
        StageLimits {
            max_iterations: own.max_iterations.unwrap_or(self.max_iterations),
            tolerance: own.tolerance.unwrap_or(self.tolerance),
            initial_step: own.initial_step.unwrap_or(self.initial_step),
        }
    }
}

impl Default for SearchSettings {
    fn default() -> Self {
        SearchSettings {
            packings: 3,
            validation_packings: 10,
            first_seed: 1,
            max_iterations: 30,
            tolerance: 1e-4,
            initial_step: 0.25,
            staged: true,
            // Quasi-static for the coarse block: tests/tests/uniaxial.rs.
            platen_velocity_m_s: 0.05,
            uniaxial_max_strain: 0.02,
            intact: StageSearch::default(),
            joint: StageSearch::default(),
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawParameter {
    name: Spanned<String>,
    min: Spanned<f64>,
    max: Spanned<f64>,
    start: Option<Spanned<f64>>,
    stage: Option<Stage>,
    #[serde(default)]
    log: bool,
    scale_with: Option<Spanned<Vec<String>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTarget {
    test: TestKind,
    quantity: Spanned<Quantity>,
    value: Spanned<f64>,
    #[serde(default = "one")]
    weight: Spanned<f64>,
    angle_deg: Option<Spanned<f64>>,
    normal_stress_mpa: Option<Spanned<f64>>,
    mode: Option<Spanned<String>>,
    stop_past_peak: Option<Spanned<bool>>,
}

fn one() -> Spanned<f64> {
    Spanned::new(0..0, 1.0)
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTargets {
    #[serde(default)]
    search: SearchSettings,
    #[serde(default)]
    parameter: Vec<Spanned<RawParameter>>,
    #[serde(default)]
    target: Vec<Spanned<RawTarget>>,
}

/// A laboratory value and the test that measures it.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Target {
    pub test: TestKind,
    pub quantity: Quantity,
    pub value: f64,
    pub weight: f64,
    /// Primary asperity angle (joint shear; intact shear: 0).
    pub angle_deg: f64,
    /// Constant normal stress (shear tests).
    pub normal_stress_mpa: f64,
    /// The failure mode expected of the mean dilation (joint shear; reported, not fitted).
    pub mode: Option<String>,
    /// A shear run for this target may stop once past its peak
    /// ([`super::simulation::PeakStop`]); default: for intact shear and for a joint
    /// expected to gnaw, whose stress falls for good once the primary asperity is sheared
    /// through (docs/calibration.md: a climbing joint's 10 mm peak can come after any
    /// earlier one).
    pub stop_past_peak: bool,
    /// Line of its `[[target]]` in the file (for the report).
    pub line: usize,
}

impl Target {
    /// A short label: `joint_shear 30 deg / 2 MPa peak_mpa`.
    pub fn label(&self) -> String {
        match self.test {
            TestKind::Uniaxial | TestKind::Tension => {
                format!("{} {}", self.test.name(), self.quantity.name())
            }
            TestKind::IntactShear => format!(
                "intact_shear {} MPa {}",
                self.normal_stress_mpa,
                self.quantity.name()
            ),
            TestKind::JointShear => format!(
                "joint_shear {} deg / {} MPa {}",
                self.angle_deg,
                self.normal_stress_mpa,
                self.quantity.name()
            ),
        }
    }
}

/// A checked targets file.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Targets {
    pub search: SearchSettings,
    pub parameters: Vec<FreeParameter>,
    pub targets: Vec<Target>,
}

/// Line (1-based) of a byte offset.
fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// Reads and checks a targets file against the base parameters (starts default to their
/// values there).
pub fn load(path: &Path, base: &RunParams) -> Result<Targets, InputError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| InputError(format!("{}: cannot read: {e}", path.display())))?;
    parse(&text, base).map_err(|e| InputError(format!("{}: {e}", path.display())))
}

/// Parses and checks targets text (errors name line and field).
pub fn parse(text: &str, base: &RunParams) -> Result<Targets, String> {
    let raw: RawTargets = crate::config::parse_as(text)?;
    let at = |offset: usize, field: &str, why: String| {
        format!("line {}, field `{field}`: {why}", line_of(text, offset))
    };
    let s = &raw.search;
    let positive = |v: f64| v.is_finite() && v > 0.0;
    for (ok, field, why) in [
        (s.packings >= 1, "search.packings", "must be at least 1"),
        (
            s.max_iterations >= 1,
            "search.max_iterations",
            "must be at least 1",
        ),
        (
            positive(s.tolerance),
            "search.tolerance",
            "must be positive",
        ),
        (
            positive(s.initial_step) && s.initial_step <= 1.0,
            "search.initial_step",
            "must be in (0, 1] (a fraction of each range)",
        ),
        (
            positive(s.platen_velocity_m_s),
            "search.platen_velocity_m_s",
            "must be positive",
        ),
        (
            positive(s.uniaxial_max_strain) && s.uniaxial_max_strain < 0.5,
            "search.uniaxial_max_strain",
            "must be in (0, 0.5)",
        ),
        (
            s.intact.max_iterations.is_none_or(|n| n >= 1),
            "search.intact.max_iterations",
            "must be at least 1",
        ),
        (
            s.intact.tolerance.is_none_or(positive),
            "search.intact.tolerance",
            "must be positive",
        ),
        (
            s.joint.max_iterations.is_none_or(|n| n >= 1),
            "search.joint.max_iterations",
            "must be at least 1",
        ),
        (
            s.joint.tolerance.is_none_or(positive),
            "search.joint.tolerance",
            "must be positive",
        ),
        (
            s.intact
                .initial_step
                .is_none_or(|v| positive(v) && v <= 1.0),
            "search.intact.initial_step",
            "must be in (0, 1] (a fraction of each range)",
        ),
        (
            s.joint.initial_step.is_none_or(|v| positive(v) && v <= 1.0),
            "search.joint.initial_step",
            "must be in (0, 1] (a fraction of each range)",
        ),
    ] {
        if !ok {
            return Err(format!("field `{field}`: {why}"));
        }
    }

    let mut parameters: Vec<FreeParameter> = Vec::new();
    for sp in &raw.parameter {
        let r = sp.get_ref();
        let name = r.name.get_ref().trim().to_string();
        let name_at = r.name.span().start;
        let base_value = field_value(base, &name).map_err(|why| at(name_at, "name", why))?;
        if parameters.iter().any(|q| q.name == name) {
            return Err(at(name_at, "name", format!("`{name}` is listed twice")));
        }
        let (min, max) = (*r.min.get_ref(), *r.max.get_ref());
        if !min.is_finite() {
            return Err(at(
                r.min.span().start,
                "min",
                "must be a finite number".into(),
            ));
        }
        if !max.is_finite() {
            return Err(at(
                r.max.span().start,
                "max",
                "must be a finite number".into(),
            ));
        }
        if min >= max {
            return Err(at(
                r.max.span().start,
                "max",
                format!("bounds reversed or empty: min {min} >= max {max}"),
            ));
        }
        if r.log && min <= 0.0 {
            return Err(at(
                r.min.span().start,
                "min",
                "a log-scaled parameter needs min > 0".into(),
            ));
        }
        // Both bounds must be values the model accepts.
        for (v, sp, field) in [(min, &r.min, "min"), (max, &r.max, "max")] {
            let mut p = *base;
            set_field(&mut p, &name, v).map_err(|why| at(sp.span().start, field, why))?;
            p.validate()
                .map_err(|e| at(sp.span().start, field, format!("{v} is refused: {e}")))?;
        }
        let start = match &r.start {
            Some(st) => {
                let v = *st.get_ref();
                if !(v.is_finite() && (min..=max).contains(&v)) {
                    return Err(at(
                        st.span().start,
                        "start",
                        format!("{v} is outside [{min}, {max}]"),
                    ));
                }
                v
            }
            None => base_value.clamp(min, max),
        };
        let (scale_with, scale_at): (Vec<String>, usize) = match &r.scale_with {
            Some(sw) => (
                sw.get_ref().iter().map(|s| s.trim().into()).collect(),
                sw.span().start,
            ),
            None => (vec![], 0),
        };
        for other in &scale_with {
            field_value(base, other).map_err(|why| at(scale_at, "scale_with", why))?;
            if *other == name {
                return Err(at(
                    scale_at,
                    "scale_with",
                    format!("`{other}` is the parameter itself"),
                ));
            }
        }
        if !scale_with.is_empty() && base_value == 0.0 {
            return Err(at(
                scale_at,
                "scale_with",
                format!("`{name}` is 0 in the base configuration: nothing to scale by"),
            ));
        }
        let stage = r.stage.unwrap_or(if name.starts_with("material.joint_") {
            Stage::Joint
        } else {
            Stage::Intact
        });
        parameters.push(FreeParameter {
            name,
            min,
            max,
            start,
            stage,
            log: r.log,
            scale_with,
        });
    }
    // A field both free and scaled with another would be set twice.
    for p in &parameters {
        for q in &parameters {
            if q.scale_with.contains(&p.name) {
                return Err(format!(
                    "field `scale_with`: `{}` is scaled with `{}` and is free itself",
                    p.name, q.name
                ));
            }
        }
    }

    let mut targets = Vec::new();
    for st in &raw.target {
        let r = st.get_ref();
        let line = line_of(text, st.span().start);
        let here = |field: &str, why: String| format!("line {line}, field `{field}`: {why}");
        let q = *r.quantity.get_ref();
        if !q.measured_by(r.test) {
            return Err(at(
                r.quantity.span().start,
                "quantity",
                format!("a {} test does not measure {}", r.test.name(), q.name()),
            ));
        }
        let v = *r.value.get_ref();
        if !(v.is_finite() && v > 0.0) {
            return Err(at(
                r.value.span().start,
                "value",
                format!("must be positive, got {v}"),
            ));
        }
        let w = *r.weight.get_ref();
        if !(w.is_finite() && w >= 0.0) {
            return Err(at(
                r.weight.span().start,
                "weight",
                format!("must be positive (or 0: reported, not fitted), got {w}"),
            ));
        }
        let needs_stress = r.test.is_shear();
        let normal_stress_mpa = match (&r.normal_stress_mpa, needs_stress) {
            (Some(s), true) => {
                let v = *s.get_ref();
                if !(v.is_finite() && v > 0.0 && v <= 100.0) {
                    return Err(at(
                        s.span().start,
                        "normal_stress_mpa",
                        format!("must be in (0, 100] MPa, got {v}"),
                    ));
                }
                v
            }
            (None, true) => {
                return Err(here(
                    "normal_stress_mpa",
                    format!(
                        "a {} target needs the normal stress it was measured at",
                        r.test.name()
                    ),
                ))
            }
            (Some(s), false) => {
                return Err(at(
                    s.span().start,
                    "normal_stress_mpa",
                    "an unconfined test has no normal stress".into(),
                ))
            }
            (None, false) => 0.0,
        };
        let angle_deg = match (&r.angle_deg, r.test) {
            (Some(a), TestKind::JointShear) => {
                let v = *a.get_ref();
                if !(v.is_finite() && (0.0..75.0).contains(&v)) {
                    return Err(at(
                        a.span().start,
                        "angle_deg",
                        format!("must be in [0, 75) degrees, got {v}"),
                    ));
                }
                v
            }
            (None, TestKind::JointShear) => {
                return Err(here(
                    "angle_deg",
                    "a joint_shear target needs the joint's asperity angle".into(),
                ))
            }
            (Some(a), _) => {
                return Err(at(
                    a.span().start,
                    "angle_deg",
                    format!(
                        "a {} test has no joint (its profile is flat)",
                        r.test.name()
                    ),
                ))
            }
            (None, _) => 0.0,
        };
        let mode = match &r.mode {
            None => None,
            Some(m) if r.test != TestKind::JointShear => {
                return Err(at(
                    m.span().start,
                    "mode",
                    "only a joint has a failure mode".into(),
                ))
            }
            Some(m) => {
                let name = m.get_ref().trim();
                if FailureMode::from_name(name).is_none() {
                    return Err(at(
                        m.span().start,
                        "mode",
                        format!(
                            "unknown failure mode `{name}` (known: sliding, climbing, climbing-gnawing, gnawing)"
                        ),
                    ));
                }
                Some(name.to_string())
            }
        };
        let stop_past_peak = match (&r.stop_past_peak, r.test) {
            (Some(b), TestKind::Uniaxial | TestKind::Tension) => {
                return Err(at(
                    b.span().start,
                    "stop_past_peak",
                    "an unconfined test always ends at failure".into(),
                ))
            }
            (Some(b), _) if *b.get_ref() && q == Quantity::ResidualMpa => {
                return Err(at(
                    b.span().start,
                    "stop_past_peak",
                    "a residual needs the whole run".into(),
                ))
            }
            (Some(b), _) => *b.get_ref(),
            (None, TestKind::Uniaxial | TestKind::Tension) => true,
            (None, _) if q == Quantity::ResidualMpa => false,
            (None, TestKind::IntactShear) => true,
            (None, TestKind::JointShear) => mode.as_deref() == Some(FailureMode::Gnawing.name()),
        };
        let t = Target {
            test: r.test,
            quantity: q,
            value: v,
            weight: w,
            angle_deg,
            normal_stress_mpa,
            mode,
            stop_past_peak,
            line,
        };
        if targets.iter().any(|o: &Target| {
            o.test == t.test
                && o.quantity == t.quantity
                && o.angle_deg == t.angle_deg
                && o.normal_stress_mpa == t.normal_stress_mpa
        }) {
            return Err(here(
                "quantity",
                format!("`{}` is a target twice", t.label()),
            ));
        }
        targets.push(t);
    }
    if targets.iter().all(|t| t.weight == 0.0) {
        return Err("no [[target]] with a positive weight: nothing to calibrate against".into());
    }
    if s.staged {
        for p in &parameters {
            let has = targets
                .iter()
                .any(|t| t.weight > 0.0 && t.test.is_intact() == (p.stage == Stage::Intact));
            if !has {
                return Err(format!(
                    "parameter `{}` is fitted in the {} stage, which has no target (set its `stage`, or `search.staged = false`)",
                    p.name,
                    p.stage.name()
                ));
            }
        }
    }
    Ok(Targets {
        search: raw.search,
        parameters,
        targets,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
[search]
packings = 2

[[parameter]]
name = "material.bond_tensile_strength_pa"
min = 10.0e6
max = 40.0e6
scale_with = ["material.bond_tensile_strength_sd_pa"]

[[parameter]]
name = "material.joint_friction"
min = 0.1
max = 0.5

[[target]]
test = "uniaxial"
quantity = "ucs_mpa"
value = 60.34

[[target]]
test = "joint_shear"
angle_deg = 30.0
normal_stress_mpa = 2.0
quantity = "peak_mpa"
value = 3.968
mode = "climbing-gnawing"
"#;

    fn err(text: &str) -> String {
        parse(text, &RunParams::default()).unwrap_err()
    }

    #[test]
    fn a_good_file_reads_with_stages_and_starts_from_the_base() {
        let base = RunParams {
            material: rockjoint_core::params::MaterialParams::paper(),
            ..RunParams::default()
        };
        let t = parse(GOOD, &base).unwrap();
        assert_eq!(t.search.packings, 2);
        assert_eq!(t.search.validation_packings, 10, "default");
        assert_eq!(t.parameters[0].stage, Stage::Intact);
        assert_eq!(t.parameters[0].start, 22.5e6, "Table 3, from the base");
        assert_eq!(t.parameters[1].stage, Stage::Joint);
        assert_eq!(t.targets[1].mode.as_deref(), Some("climbing-gnawing"));
        assert_eq!(t.targets[1].weight, 1.0);
        assert_eq!(t.targets[1].line, 21, "its [[target]] header");
        assert!(
            !t.targets[1].stop_past_peak,
            "a climbing-gnawing joint runs whole"
        );
        let g = parse(
            &GOOD.replace("climbing-gnawing", "gnawing"),
            &RunParams::default(),
        )
        .unwrap();
        assert!(
            g.targets[1].stop_past_peak,
            "a gnawing joint may stop past its peak"
        );
    }

    #[test]
    fn a_stage_takes_its_own_iterations_and_tolerance() {
        let text = GOOD.replace(
            "packings = 2\n",
            "packings = 2\nmax_iterations = 20\n\n[search.joint]\ntolerance = 1e-3\nmax_iterations = 8\ninitial_step = 0.1\n",
        );
        let t = parse(&text, &RunParams::default()).unwrap();
        let limits = |n, t, s| StageLimits {
            max_iterations: n,
            tolerance: t,
            initial_step: s,
        };
        assert_eq!(t.search.for_stage("joint"), limits(8, 1e-3, 0.1));
        let d = SearchSettings::default();
        assert_eq!(
            t.search.for_stage("intact"),
            limits(20, d.tolerance, d.initial_step),
            "[search]'s, where the stage sets none"
        );
        assert_eq!(t.search.for_stage("all"), t.search.for_stage("intact"));
        let e = err(&text.replace("tolerance = 1e-3", "tolerance = -1e-3"));
        assert!(e.contains("field `search.joint.tolerance`"), "{e}");
        let e = err(&text.replace("max_iterations = 8", "max_iterations = 0"));
        assert!(e.contains("field `search.joint.max_iterations`"), "{e}");
        let e = err(&text.replace("initial_step = 0.1", "initial_step = 1.5"));
        assert!(e.contains("field `search.joint.initial_step`"), "{e}");
        let e = err(&text.replace("[search.joint]", "[search.jiont]"));
        assert!(e.contains("jiont"), "{e}");
    }

    #[test]
    fn bad_files_name_line_and_field() {
        let e = err(&GOOD.replace("max = 40.0e6", "max = 5.0e6"));
        assert!(
            e.contains("line 8, field `max`") && e.contains("reversed"),
            "{e}"
        );
        let e = err(&GOOD.replace("material.joint_friction", "material.joint_fiction"));
        assert!(
            e.contains("line 12, field `name`") && e.contains("joint_fiction"),
            "{e}"
        );
        let e = err(&GOOD.replace("normal_stress_mpa = 2.0\n", ""));
        assert!(e.contains("line 21, field `normal_stress_mpa`"), "{e}");
        let e = err(&GOOD.replace("angle_deg = 30.0\n", ""));
        assert!(
            e.contains("field `angle_deg`") && e.contains("asperity angle"),
            "{e}"
        );
        let e = err(&GOOD.replace("value = 60.34", "value = -60.34"));
        assert!(e.contains("line 19, field `value`"), "{e}");
        let e = err(&GOOD.replace("value = 60.34", "value = nan"));
        assert!(e.contains("field `value`"), "{e}");
        let e = err(&GOOD.replace("quantity = \"ucs_mpa\"", "quantity = \"peak_mpa\""));
        assert!(e.contains("line 18, field `quantity`"), "{e}");
        // A tension target measures the tensile strength, and only it; it has no normal
        // stress.
        let e = err(&GOOD.replace("test = \"uniaxial\"", "test = \"tension\""));
        assert!(
            e.contains("line 18, field `quantity`")
                && e.contains("tension test does not measure ucs_mpa"),
            "{e}"
        );
        let e = err(&GOOD.replace(
            "quantity = \"ucs_mpa\"",
            "quantity = \"tensile_strength_mpa\"",
        ));
        assert!(
            e.contains("uniaxial test does not measure tensile_strength_mpa"),
            "{e}"
        );
        let tension = GOOD.replace(
            "test = \"uniaxial\"\nquantity = \"ucs_mpa\"\nvalue = 60.34\n",
            "test = \"tension\"\nquantity = \"tensile_strength_mpa\"\nvalue = 4.3\n",
        );
        let t = parse(&tension, &RunParams::default()).unwrap();
        assert!(t.targets.iter().any(|t| t.test == TestKind::Tension
            && t.quantity == Quantity::TensileStrengthMpa
            && t.normal_stress_mpa == 0.0));
        let e = err(&tension.replace("value = 4.3\n", "value = 4.3\nnormal_stress_mpa = 1.0\n"));
        assert!(e.contains("unconfined test has no normal stress"), "{e}");
        let e = err(&GOOD.replace("climbing-gnawing", "creeping"));
        assert!(e.contains("field `mode`") && e.contains("creeping"), "{e}");
        let e = err(&GOOD.replace("packings = 2", "packings = 2\nseeds = 4"));
        assert!(e.contains("line 4") && e.contains("seeds"), "{e}");
        let e = err(&GOOD.replace("min = 0.1", "min = -0.1"));
        assert!(
            e.contains("line 13, field `min`") && e.contains("refused"),
            "{e}"
        );
        let e = err(&GOOD.replace("bond_tensile_strength_sd_pa", "bond_tensile_sd"));
        assert!(e.contains("field `scale_with`"), "{e}");
        let e = err(&GOOD.replace("test = \"uniaxial\"\nquantity = \"ucs_mpa\"\nvalue = 60.34\n", "test = \"joint_shear\"\nangle_deg = 30.0\nnormal_stress_mpa = 2.0\nquantity = \"peak_mpa\"\nvalue = 3.0\n"));
        assert!(e.contains("twice"), "{e}");
        // The intact stage's parameter has no intact target left.
        let e = err(&GOOD.replace("test = \"uniaxial\"\nquantity = \"ucs_mpa\"\nvalue = 60.34\n", "test = \"joint_shear\"\nangle_deg = 15.0\nnormal_stress_mpa = 1.0\nquantity = \"peak_mpa\"\nvalue = 1.0\n"));
        assert!(e.contains("intact stage, which has no target"), "{e}");
        let e = err("[search]\npackings = 2\n");
        assert!(e.contains("no [[target]]"), "{e}");
        let e = err(&GOOD
            .replace(
                "mode = ",
                "quantity = \"residual_mpa\"\nstop_past_peak = true\nmode = ",
            )
            .replace("quantity = \"peak_mpa\"\n", ""));
        assert!(
            e.contains("field `stop_past_peak`") && e.contains("whole run"),
            "{e}"
        );
    }

    #[test]
    fn the_bundled_paper_targets_read() {
        let t = parse(
            include_str!("../../../data/targets/paper.toml"),
            &RunParams::default(),
        )
        .unwrap();
        assert!(t.search.packings >= 3);
        let joint: Vec<_> = t
            .targets
            .iter()
            .filter(|t| t.test == TestKind::JointShear)
            .collect();
        assert_eq!(joint.len(), 3, "Table 2's three cases");
        assert!(t
            .targets
            .iter()
            .any(|t| t.quantity == Quantity::UcsMpa && t.value == 60.34));
        assert!(t
            .targets
            .iter()
            .any(|t| t.quantity == Quantity::YoungsModulusGpa && t.value == 13.63));
    }

    #[test]
    fn the_bundled_graded_targets_read_over_their_start() {
        let mut base =
            crate::config::parse(include_str!("../../../data/targets/graded-start.toml")).unwrap();
        // As `calibrate --resolution coarse` runs it: coarse discs, a medium band.
        base.specimen.radius_factor = rockjoint_core::params::Resolution::Coarse.radius_factor();
        assert_eq!(
            base.specimen.band_radius_factor,
            rockjoint_core::params::Resolution::Medium.radius_factor()
        );
        assert!(base.effects.interaction_range.enabled && base.effects.rolling_resistance.enabled);
        assert!(base.loading.graded_density_scaling);
        let t = parse(include_str!("../../../data/targets/graded.toml"), &base).unwrap();
        let tension: Vec<_> = t
            .targets
            .iter()
            .filter(|t| t.test == TestKind::Tension)
            .collect();
        assert_eq!(tension.len(), 1);
        assert!((60.34 / tension[0].value - 14.0).abs() < 0.01);
        assert!(t
            .parameters
            .iter()
            .any(|p| p.name == "effects.interaction_range.gap_ratio"));
        assert_eq!(
            t.targets
                .iter()
                .filter(|t| t.test == TestKind::JointShear)
                .count(),
            3
        );
    }
}

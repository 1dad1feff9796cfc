//! Failure mode of a direct shear test: climbing, climbing-gnawing or gnawing (paper
//! sections 3.1 and 4.3, Figs. 4 and 9).
//!
//! The paper tells the modes apart by what happens to the primary asperities: in
//! *climbing* (mode I) the upper block slides up them and they stay nearly intact; in
//! *gnawing* (mode III) they are sheared off near their base with little climbing; in
//! *climbing-gnawing* (mode II) the block climbs part of the way before cutting through.
//! The measure of that is how far the block rose relative to the primary asperity height:
//!
//! ```text
//! climbing index c = (largest dilation during the test) / h_p,   h_p = (lambda_w / 2) tan(i_w)
//! climbing         if c >= CLIMBING_MIN_INDEX          (0.5)
//! gnawing          if c <  GNAWING_MAX_INDEX           (0.2)
//! climbing-gnawing otherwise
//! ```
//!
//! The two thresholds are placed between the values of the paper's three cases at coarse
//! resolution (paper's parameters: 15 deg / 1 MPa 0.72, 30 deg / 2 MPa 0.40, 45 deg /
//! 4 MPa 0.13; calibrated defaults: 0.75, 0.45, 0.17): a rule fixed on three points, which
//! both parameter sets satisfy. A planar joint (`i_w = 0`) has no asperities to climb or gnaw:
//! its mode is `sliding`. The crack shares by region and kind are reported beside the mode
//! (they do not enter it: at the default parameters they do not separate the three cases).

/// Smallest climbing index of the climbing mode.
pub const CLIMBING_MIN_INDEX: f64 = 0.5;
/// Climbing index below which the primary asperities were gnawed through.
pub const GNAWING_MAX_INDEX: f64 = 0.2;

/// The two thresholds of the climbing index; [`ModeThresholds::DEFAULT`] is the rule
/// above. `rockjoint calibrate` re-derives them from its validation packings
/// (`rockjoint_run::calibration::mode_thresholds`).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ModeThresholds {
    /// Smallest climbing index of the climbing mode.
    pub climbing_min_index: f64,
    /// Climbing index below which the primary asperities were gnawed through.
    pub gnawing_max_index: f64,
}

impl ModeThresholds {
    /// [`CLIMBING_MIN_INDEX`] and [`GNAWING_MAX_INDEX`].
    pub const DEFAULT: ModeThresholds = ModeThresholds {
        climbing_min_index: CLIMBING_MIN_INDEX,
        gnawing_max_index: GNAWING_MAX_INDEX,
    };

    /// The mode of a climbing index `c` (`None`: a planar joint, sliding).
    pub fn mode_of_index(&self, c: Option<f64>) -> FailureMode {
        match c {
            None => FailureMode::Sliding,
            Some(c) if c >= self.climbing_min_index => FailureMode::Climbing,
            Some(c) if c < self.gnawing_max_index => FailureMode::Gnawing,
            Some(_) => FailureMode::ClimbingGnawing,
        }
    }
}

/// The modes of the paper, plus sliding for a planar joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum FailureMode {
    Sliding,
    Climbing,
    ClimbingGnawing,
    Gnawing,
}

impl FailureMode {
    /// The spelling of the reports: `climbing`, `climbing-gnawing`, `gnawing`, `sliding`.
    pub fn name(self) -> &'static str {
        match self {
            FailureMode::Sliding => "sliding",
            FailureMode::Climbing => "climbing",
            FailureMode::ClimbingGnawing => "climbing-gnawing",
            FailureMode::Gnawing => "gnawing",
        }
    }

    /// Every mode, in order of falling climbing index (sliding first: no asperity).
    pub const ALL: [FailureMode; 4] = [
        FailureMode::Sliding,
        FailureMode::Climbing,
        FailureMode::ClimbingGnawing,
        FailureMode::Gnawing,
    ];

    /// A mode from its [`FailureMode::name`].
    pub fn from_name(name: &str) -> Option<FailureMode> {
        FailureMode::ALL.into_iter().find(|m| m.name() == name)
    }

    /// The paper's roman numeral (`I`, `II`, `III`) to a mode.
    pub fn from_paper(numeral: &str) -> Option<FailureMode> {
        match numeral.trim() {
            "I" => Some(FailureMode::Climbing),
            "II" => Some(FailureMode::ClimbingGnawing),
            "III" => Some(FailureMode::Gnawing),
            _ => None,
        }
    }
}

/// Primary asperity height `h_p = (lambda_w / 2) tan(i_w)` (m).
pub fn primary_height_m(angle_deg: f64, wavelength_m: f64) -> f64 {
    0.5 * wavelength_m * libm::tan(angle_deg.to_radians())
}

/// The climbing index `c`; `None` for a planar joint.
pub fn climbing_index(max_dilation_m: f64, angle_deg: f64, wavelength_m: f64) -> Option<f64> {
    let h = primary_height_m(angle_deg, wavelength_m);
    (h > 0.0).then(|| max_dilation_m / h)
}

/// Classifies a test by its largest dilation (m) and the joint geometry.
pub fn classify(max_dilation_m: f64, angle_deg: f64, wavelength_m: f64) -> FailureMode {
    ModeThresholds::DEFAULT.mode_of_index(climbing_index(max_dilation_m, angle_deg, wavelength_m))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn modes_by_climbing_index() {
        let lambda = 0.04;
        // 15 deg: h_p = 5.36 mm.
        let h15 = primary_height_m(15.0, lambda);
        assert!((h15 - 5.359e-3).abs() < 1e-6);
        assert_eq!(classify(0.6 * h15, 15.0, lambda), FailureMode::Climbing);
        assert_eq!(
            classify(0.3 * h15, 15.0, lambda),
            FailureMode::ClimbingGnawing
        );
        assert_eq!(classify(0.1 * h15, 15.0, lambda), FailureMode::Gnawing);
        // Contraction (negative dilation) is gnawing, not an error.
        assert_eq!(classify(-1e-3, 45.0, lambda), FailureMode::Gnawing);
        // The same dilation is climbing on a low asperity and gnawing on a high one.
        assert_eq!(classify(3e-3, 15.0, lambda), FailureMode::Climbing);
        assert_eq!(classify(3e-3, 45.0, lambda), FailureMode::Gnawing);
        assert_eq!(classify(1e-3, 0.0, lambda), FailureMode::Sliding);
        assert_eq!(
            FailureMode::from_paper("II"),
            Some(FailureMode::ClimbingGnawing)
        );
        assert_eq!(FailureMode::ClimbingGnawing.name(), "climbing-gnawing");
        assert_eq!(FailureMode::from_paper("IV"), None);
        for m in FailureMode::ALL {
            assert_eq!(FailureMode::from_name(m.name()), Some(m));
        }
        assert_eq!(FailureMode::from_name("creeping"), None);
        // Other thresholds move the same index across modes.
        let wide = ModeThresholds {
            climbing_min_index: 0.7,
            gnawing_max_index: 0.1,
        };
        assert_eq!(wide.mode_of_index(Some(0.6)), FailureMode::ClimbingGnawing);
        assert_eq!(wide.mode_of_index(Some(0.15)), FailureMode::ClimbingGnawing);
        assert_eq!(
            ModeThresholds::DEFAULT.mode_of_index(Some(0.15)),
            FailureMode::Gnawing
        );
    }
}

//! One test: its conditions and what was measured.

/// The conditions of one shear test (docs/measurements.md columns).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Condition {
    /// Primary asperity angle `i_w` (deg), 0 <= i_w < 90.
    pub angle_deg: f64,
    /// Constant normal stress (MPa), > 0.
    pub normal_stress_mpa: f64,
    /// Cyclic amplitude as a fraction of the direct peak strength, in [0, 1] (0: direct).
    pub amplitude: f64,
    /// Number of pre-peak cycles (0: direct shear).
    pub cycles: f64,
}

/// A test with its measured strengths.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Observation {
    pub condition: Condition,
    /// Peak shear strength (MPa).
    pub peak_mpa: f64,
    /// Residual shear strength (MPa), when measured.
    pub residual_mpa: Option<f64>,
}

/// Largest normal stress a condition may have: ten times the strongest intact rocks'
/// compressive strength (~100-300 MPa). A larger value is almost surely a unit slip (Pa
/// for MPa), and would overflow the squared errors of a comparison.
pub const MAX_NORMAL_STRESS_MPA: f64 = 1000.0;

/// Largest measured strength an observation may have (same reasoning).
pub const MAX_STRENGTH_MPA: f64 = 10_000.0;

/// Why an observation is not usable: the field and the rule it breaks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InvalidObservation {
    pub field: &'static str,
    pub reason: &'static str,
}

impl core::fmt::Display for InvalidObservation {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{}: {}", self.field, self.reason)
    }
}

fn check(ok: bool, field: &'static str, reason: &'static str) -> Result<(), InvalidObservation> {
    if ok {
        Ok(())
    } else {
        Err(InvalidObservation { field, reason })
    }
}

impl Condition {
    /// Checks the physical ranges; the first broken rule is returned.
    pub fn validate(&self) -> Result<(), InvalidObservation> {
        let finite = "must be a finite number";
        check(self.angle_deg.is_finite(), "angle_deg", finite)?;
        check(
            (0.0..90.0).contains(&self.angle_deg),
            "angle_deg",
            "must be in [0, 90) degrees",
        )?;
        check(
            self.normal_stress_mpa.is_finite(),
            "normal_stress_mpa",
            finite,
        )?;
        check(
            self.normal_stress_mpa > 0.0,
            "normal_stress_mpa",
            "must be positive (compression)",
        )?;
        check(
            self.normal_stress_mpa <= MAX_NORMAL_STRESS_MPA,
            "normal_stress_mpa",
            "must be at most 1000 MPa (a value in Pa or kPa?)",
        )?;
        check(self.amplitude.is_finite(), "amplitude", finite)?;
        check(
            (0.0..=1.0).contains(&self.amplitude),
            "amplitude",
            "must be in [0, 1] (a fraction of the direct peak strength)",
        )?;
        check(self.cycles.is_finite(), "cycles", finite)?;
        check(self.cycles >= 0.0, "cycles", "must be >= 0")?;
        Ok(())
    }
}

impl Observation {
    /// Checks the conditions and the measured strengths.
    pub fn validate(&self) -> Result<(), InvalidObservation> {
        self.condition.validate()?;
        check(
            self.peak_mpa.is_finite(),
            "peak_mpa",
            "must be a finite number",
        )?;
        check(self.peak_mpa >= 0.0, "peak_mpa", "must be >= 0")?;
        let too_strong = "must be at most 10000 MPa (a value in Pa or kPa?)";
        check(self.peak_mpa <= MAX_STRENGTH_MPA, "peak_mpa", too_strong)?;
        if let Some(r) = self.residual_mpa {
            check(r.is_finite(), "residual_mpa", "must be a finite number")?;
            check(r >= 0.0, "residual_mpa", "must be >= 0")?;
            check(r <= MAX_STRENGTH_MPA, "residual_mpa", too_strong)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ok() -> Observation {
        Observation {
            condition: Condition {
                angle_deg: 30.0,
                normal_stress_mpa: 2.0,
                amplitude: 0.5,
                cycles: 20.0,
            },
            peak_mpa: 3.9,
            residual_mpa: None,
        }
    }

    #[test]
    fn each_bad_field_is_named() {
        assert_eq!(ok().validate(), Ok(()));
        let mut o = ok();
        o.condition.normal_stress_mpa = -1.0;
        assert_eq!(o.validate().unwrap_err().field, "normal_stress_mpa");
        let mut o = ok();
        o.condition.amplitude = 1.5;
        assert_eq!(o.validate().unwrap_err().field, "amplitude");
        let mut o = ok();
        o.condition.angle_deg = f64::NAN;
        assert_eq!(o.validate().unwrap_err().field, "angle_deg");
        let mut o = ok();
        o.residual_mpa = Some(f64::INFINITY);
        assert_eq!(o.validate().unwrap_err().field, "residual_mpa");
        let mut o = ok();
        o.condition.cycles = -3.0;
        assert_eq!(o.validate().unwrap_err().field, "cycles");
    }

    #[test]
    fn stresses_in_pa_are_caught_as_unit_slips() {
        let mut o = ok();
        o.condition.normal_stress_mpa = 2.0e6;
        let e = o.validate().unwrap_err();
        assert_eq!(
            (e.field, e.reason.contains("in Pa")),
            ("normal_stress_mpa", true)
        );
        o.condition.normal_stress_mpa = MAX_NORMAL_STRESS_MPA;
        assert_eq!(o.validate(), Ok(()));
        o.peak_mpa = 3.9e6;
        assert_eq!(o.validate().unwrap_err().field, "peak_mpa");
        o.peak_mpa = 3.9;
        o.residual_mpa = Some(2.0e6);
        assert_eq!(o.validate().unwrap_err().field, "residual_mpa");
    }
}

//! The physical range of every parameter: [`RunParams::validate`], one check per field,
//! each error naming the field (`material.bond_modulus_pa`) and the range it must lie in.
//! The ranges are those in which the model is defined (a friction coefficient >= 0, a
//! porosity a packing can reach) or the fixed-point units can hold (a specimen within
//! 1 m, a normal stress within 100 MPa: [`crate::units`]).

use super::{EffectsParams, LoadingParams, MaterialParams, RunParams, SpecimenParams};
use crate::error::Error;

fn check(ok: bool, name: &'static str, reason: &'static str) -> Result<(), Error> {
    if ok {
        Ok(())
    } else {
        Err(Error::InvalidParameter { name, reason })
    }
}

fn positive(x: f64, name: &'static str) -> Result<(), Error> {
    check(
        x.is_finite() && x > 0.0,
        name,
        "must be a finite number > 0",
    )
}

impl RunParams {
    /// Checks every parameter against its physical range. Names the field that is wrong.
    pub fn validate(&self) -> Result<(), Error> {
        self.effects.validate()?;
        self.material.validate()?;
        self.specimen.validate(&self.material)?;
        self.loading.validate()
    }
}

impl EffectsParams {
    /// The micro-effects' parameters in their ranges.
    fn validate(&self) -> Result<(), Error> {
        let d = &self.joint_dilation;
        check(
            d.angle_deg.is_finite() && (0.0..45.0).contains(&d.angle_deg),
            "effects.joint_dilation.angle_deg",
            "must be in [0, 45) degrees",
        )?;
        let f = &self.bond_fatigue;
        check(
            f.threshold.is_finite() && (0.0..0.99).contains(&f.threshold),
            "effects.bond_fatigue.threshold",
            "must be in [0, 0.99)",
        )?;
        check(
            f.rate.is_finite() && (0.0..=100.0).contains(&f.rate),
            "effects.bond_fatigue.rate",
            "must be in [0, 100]",
        )?;
        let w = &self.joint_wear;
        check(
            w.coefficient.is_finite() && w.coefficient > 0.0 && w.coefficient <= 1.0,
            "effects.joint_wear.coefficient",
            "must be in (0, 1]",
        )?;
        check(
            w.hardness_pa.is_finite() && (1e6..=1e11).contains(&w.hardness_pa),
            "effects.joint_wear.hardness_pa",
            "must be in [1e6, 1e11] Pa",
        )?;
        let r = &self.rolling_resistance;
        check(
            r.coefficient.is_finite() && r.coefficient > 0.0 && r.coefficient <= 1.0,
            "effects.rolling_resistance.coefficient",
            "must be in (0, 1]",
        )?;
        let g = self.interaction_range.gap_ratio;
        check(
            g.is_finite() && g > 0.0 && g <= 0.5,
            "effects.interaction_range.gap_ratio",
            "must be in (0, 0.5]",
        )?;
        Ok(())
    }
}

impl MaterialParams {
    /// Table 3-4 parameters in their physical ranges.
    fn validate(&self) -> Result<(), Error> {
        let m = self;
        positive(m.particle_modulus_pa, "material.particle_modulus_pa")?;
        positive(
            m.particle_stiffness_ratio,
            "material.particle_stiffness_ratio",
        )?;
        check(
            m.particle_friction.is_finite() && (0.0..=10.0).contains(&m.particle_friction),
            "material.particle_friction",
            "must be in [0, 10]",
        )?;
        positive(m.density_kg_m3, "material.density_kg_m3")?;
        positive(m.radius_min_m, "material.radius_min_m")?;
        positive(m.radius_max_m, "material.radius_max_m")?;
        check(
            m.radius_max_m >= m.radius_min_m,
            "material.radius_max_m",
            "must be >= radius_min_m",
        )?;
        positive(m.bond_modulus_pa, "material.bond_modulus_pa")?;
        positive(m.bond_stiffness_ratio, "material.bond_stiffness_ratio")?;
        check(
            m.bond_radius_multiplier.is_finite()
                && m.bond_radius_multiplier > 0.0
                && m.bond_radius_multiplier <= 2.0,
            "material.bond_radius_multiplier",
            "must be in (0, 2]",
        )?;
        check(
            (0.0..=1.0).contains(&m.bond_moment_factor),
            "material.bond_moment_factor",
            "must be in [0, 1]",
        )?;
        positive(
            m.bond_tensile_strength_pa,
            "material.bond_tensile_strength_pa",
        )?;
        positive(m.bond_shear_strength_pa, "material.bond_shear_strength_pa")?;
        check(
            m.bond_tensile_strength_sd_pa.is_finite() && m.bond_tensile_strength_sd_pa >= 0.0,
            "material.bond_tensile_strength_sd_pa",
            "must be >= 0",
        )?;
        check(
            m.bond_shear_strength_sd_pa.is_finite() && m.bond_shear_strength_sd_pa >= 0.0,
            "material.bond_shear_strength_sd_pa",
            "must be >= 0",
        )?;
        check(
            m.bond_gap_ratio.is_finite() && (0.0..=0.5).contains(&m.bond_gap_ratio),
            "material.bond_gap_ratio",
            "must be in [0, 0.5]",
        )?;
        positive(
            m.joint_normal_stiffness_pa_m,
            "material.joint_normal_stiffness_pa_m",
        )?;
        positive(
            m.joint_shear_stiffness_pa_m,
            "material.joint_shear_stiffness_pa_m",
        )?;
        check(
            m.joint_friction.is_finite() && (0.0..=10.0).contains(&m.joint_friction),
            "material.joint_friction",
            "must be in [0, 10]",
        )?;
        check(
            m.joint_plane_window.is_finite() && (0.0..=10.0).contains(&m.joint_plane_window),
            "material.joint_plane_window",
            "must be in [0, 10] contact radii",
        )?;
        check(
            m.damping.is_finite() && (0.0..1.0).contains(&m.damping),
            "material.damping",
            "must be in [0, 1)",
        )?;
        Ok(())
    }
}

impl SpecimenParams {
    /// The specimen's geometry, and its particles (of `m`) small enough for it.
    fn validate(&self, m: &MaterialParams) -> Result<(), Error> {
        let s = self;
        positive(s.width_m, "specimen.width_m")?;
        positive(s.height_m, "specimen.height_m")?;
        check(
            s.width_m <= 1.0 && s.height_m <= 1.0,
            "specimen.width_m",
            "specimen must fit in 1 m x 1 m",
        )?;
        positive(s.thickness_m, "specimen.thickness_m")?;
        check(
            s.porosity.is_finite() && (0.08..=0.5).contains(&s.porosity),
            "specimen.porosity",
            "must be in [0.08, 0.5]",
        )?;
        check(
            s.isotropic_stress_pa.is_finite() && s.isotropic_stress_pa >= 0.0,
            "specimen.isotropic_stress_pa",
            "must be >= 0",
        )?;
        check(
            s.radius_factor.is_finite() && (0.5..=20.0).contains(&s.radius_factor),
            "specimen.radius_factor",
            "must be in [0.5, 20]",
        )?;
        check(
            s.angle_deg.is_finite() && (0.0..75.0).contains(&s.angle_deg),
            "specimen.angle_deg",
            "must be in [0, 75) degrees",
        )?;
        positive(s.wavelength_m, "specimen.wavelength_m")?;
        check(
            s.secondary_teeth <= 20,
            "specimen.secondary_teeth",
            "must be at most 20",
        )?;
        check(
            s.secondary_angle_deg.is_finite() && (0.0..75.0).contains(&s.secondary_angle_deg),
            "specimen.secondary_angle_deg",
            "must be in [0, 75) degrees",
        )?;
        check(
            s.jointed || !s.intact,
            "specimen.intact",
            "needs specimen.jointed = true (the shear box is split at the profile)",
        )?;
        check(
            s.band_radius_factor == 0.0
                || (s.band_radius_factor.is_finite()
                    && s.band_radius_factor >= 0.5
                    && s.band_radius_factor <= s.radius_factor),
            "specimen.band_radius_factor",
            "must be 0 (no band) or in [0.5, specimen.radius_factor]",
        )?;
        check(
            s.band_margin_m.is_finite() && s.band_margin_m >= 0.0 && s.band_margin_m <= s.height_m,
            "specimen.band_margin_m",
            "must be in [0, specimen.height_m]",
        )?;
        check(
            s.band_transition_m.is_finite()
                && s.band_transition_m >= 0.0
                && s.band_transition_m <= s.height_m,
            "specimen.band_transition_m",
            "must be in [0, specimen.height_m]",
        )?;
        let r_max = m.radius_max_m * s.radius_factor;
        check(
            s.width_m >= 20.0 * r_max && s.height_m >= 20.0 * r_max,
            "specimen.radius_factor",
            "particles too large for the specimen (need at least 10 diameters across)",
        )?;
        Ok(())
    }
}

impl LoadingParams {
    /// The loading's stresses, velocities and displacements in their ranges.
    fn validate(&self) -> Result<(), Error> {
        let l = self;
        check(
            l.normal_stress_pa.is_finite()
                && l.normal_stress_pa > 0.0
                && l.normal_stress_pa <= 100e6,
            "loading.normal_stress_pa",
            "must be in (0, 100] MPa",
        )?;
        positive(l.shear_velocity_m_s, "loading.shear_velocity_m_s")?;
        check(
            l.shear_velocity_m_s <= 10.0,
            "loading.shear_velocity_m_s",
            "must be at most 10 m/s",
        )?;
        positive(l.max_disp_m, "loading.max_disp_m")?;
        check(
            l.max_disp_m <= 0.05,
            "loading.max_disp_m",
            "must be at most 50 mm",
        )?;
        positive(l.record_interval_m, "loading.record_interval_m")?;
        check(
            l.record_interval_m <= l.max_disp_m,
            "loading.record_interval_m",
            "must not exceed max_disp_m",
        )?;
        check(
            l.density_scale.is_finite() && (1.0..=1e6).contains(&l.density_scale),
            "loading.density_scale",
            "must be in [1, 1e6]",
        )?;
        check(
            l.timestep_safety.is_finite() && l.timestep_safety > 0.0 && l.timestep_safety <= 1.0,
            "loading.timestep_safety",
            "must be in (0, 1]",
        )?;
        Ok(())
    }
}

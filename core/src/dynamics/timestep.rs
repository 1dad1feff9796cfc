//! Stable timestep and the per-particle integration coefficients.
//!
//! For a disc of mass `m` held by springs of total stiffness `K`, central differences are
//! stable for `dt < 2 sqrt(m/K)`; PFC uses `dt = f sqrt(m/K)` with safety `f = 0.8`. We bound
//! `K` by `Z_max` contacts (6 in 2D) of the stiffest kind a particle can carry: linear
//! contact plus parallel bond, `k_n + k_n_bar A = 2 t E_c + lambda t E_bar` (both independent
//! of the radius in 2D, eqs. 1 and 3). The rotational degree of freedom (`I = m R^2 / 2`,
//! stiffness `(k_s + k_s_bar A) R^2 + k_n_bar I_bond` per contact) gives a second bound; the
//! smaller `dt` wins. Density scaling multiplies every mass by `s`, so `dt` grows by `sqrt(s)`.
//! This runs once at assembly (floats allowed), giving `dt^2/m` and `dt^2/I` per particle.

use crate::params::RunParams;

/// Contacts per particle assumed in the stability bound (hexagonal packing in 2D).
pub const MAX_COORDINATION: f64 = 6.0;

/// The timestep (s) for a specimen whose smallest radius is `r_min_m`.
pub fn stable_timestep(p: &RunParams, r_min_m: f64) -> f64 {
    let m = &p.material;
    let t = p.specimen.thickness_m;
    let rho = m.density_kg_m3 * p.loading.density_scale;
    let mass = rho * core::f64::consts::PI * r_min_m * r_min_m * t;
    let inertia = 0.5 * mass * r_min_m * r_min_m;
    let kn = 2.0 * t * m.particle_modulus_pa;
    let ks = kn / m.particle_stiffness_ratio;
    let lam = m.bond_radius_multiplier;
    let kn_bond = lam * t * m.bond_modulus_pa;
    let ks_bond = kn_bond / m.bond_stiffness_ratio;
    let rb = lam * r_min_m;
    let kr_bond = m.bond_modulus_pa / (2.0 * r_min_m) * 2.0 * rb * rb * rb * t / 3.0;
    let k_trans = MAX_COORDINATION * (kn + kn_bond);
    let k_rot = MAX_COORDINATION * ((ks + ks_bond) * r_min_m * r_min_m + kr_bond);
    let dt_trans = libm::sqrt(mass / k_trans);
    let dt_rot = libm::sqrt(inertia / k_rot);
    p.loading.timestep_safety * dt_trans.min(dt_rot)
}

/// `(dt^2/m, dt^2/I)` of a disc in SI units.
pub fn coefficients(p: &RunParams, radius_m: f64, dt: f64) -> (f64, f64) {
    scaled_coefficients(p, radius_m, radius_m, dt)
}

/// [`coefficients`] of a disc of radius `radius_m` weighed as one of `mass_radius_m`
/// (density scaling per disc: `m = rho pi R_m^2 t`, `I = m R^2 / 2`). Both its critical
/// timesteps are then those of a disc of `mass_radius_m`, translational and rotational
/// (each stiffness of [`stable_timestep`] is independent of the radius, each rotational one
/// proportional to `R^2`).
pub fn scaled_coefficients(
    p: &RunParams,
    radius_m: f64,
    mass_radius_m: f64,
    dt: f64,
) -> (f64, f64) {
    let rho = p.material.density_kg_m3 * p.loading.density_scale;
    let mass = rho * core::f64::consts::PI * mass_radius_m * mass_radius_m * p.specimen.thickness_m;
    let inertia = 0.5 * mass * radius_m * radius_m;
    (dt * dt / mass, dt * dt / inertia)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_resolution_timestep_is_near_the_papers() {
        // Section 4.3 uses dt = 4.0e-8 s at 0.35-0.51 mm radii.
        let p = RunParams::default();
        let dt = stable_timestep(&p, 0.35e-3);
        assert!(dt > 2e-8 && dt < 8e-8, "{dt}");
        let mut q = p;
        q.loading.density_scale = 100.0;
        assert!((stable_timestep(&q, 0.35e-3) / dt - 10.0).abs() < 1e-9);
    }
}

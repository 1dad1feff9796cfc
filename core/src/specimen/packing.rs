//! Deterministic packing genesis (PFC-style radius expansion in a periodic box).
//!
//! 1. `N = round((1 - n) W H / (pi E[R^2]))` discs, radii uniform in `[R_min, R_max]`
//!    (times the resolution factor; `E[R^2] = (a^2 + ab + b^2)/3`), centres uniform in the
//!    box, all drawn from the seeded [`Rng`]: radii from one stream, positions from another.
//!    A graded specimen ([`super::grading`]) does this strip by strip, bottom to top: each
//!    strip's discs at its own factor, their centres uniform in the strip.
//! 2. Radius expansion: radii grow from half to full size in ten stages, each followed by
//!    relaxation with frictionless linear contacts and local damping, in a periodic box
//!    (no walls, so no wall effects in the cut specimen).
//! 3. Isotropic-stress installation: while the mean stress `p = (1/2A) sum f . d` exceeds
//!    `1.5 sigma_0`, all radii shrink by `dR = (p - sigma_0) A / (N_c k_n d_mean)` (the
//!    linear-spring estimate) and the packing relaxes again. This releases the locked-in
//!    stress of an over-dense packing so the cut specimen does not spring apart.
//!
//! The result (positions and radii) is the same on every target and thread count, since
//! the relaxation is the integer stepping loop itself.

use crate::contact::linear::LinearParams;
use crate::dynamics::timestep;
use crate::error::Error;
use crate::exec::Executor;
use crate::geometry::vector::separation;
use crate::params::{RunParams, ValidParams};
use crate::particle::Particle;
use crate::rng::Rng;
use crate::specimen::grading::{Grading, MAX_STRIPS};
use crate::store::Store;
use crate::units::convert;
use crate::world::{Constants, World};

/// Growth stages of the radius expansion.
pub const GROWTH_STAGES: u32 = 10;
/// Relaxation steps after each growth stage.
pub const STEPS_PER_STAGE: u64 = 200;
/// Relaxation after full size is reached.
pub const FINAL_RELAXATION_STEPS: u64 = 3000;
/// Relaxation after each radius reduction of the stress installation.
pub const STRESS_RELAXATION_STEPS: u64 = 1000;
/// Most radius reductions.
pub const MAX_STRESS_ITERATIONS: u32 = 8;

/// What the genesis produced.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PackingReport {
    pub particles: u32,
    /// Porosity of the final packing (after stress installation).
    pub porosity: f64,
    /// Mean isotropic stress of the final packing (Pa).
    pub pressure_pa: f64,
    pub steps: u64,
}

use crate::units::convert::length_param as len;

/// A strip of [`Grading`] in length units.
#[derive(Clone, Copy, Debug)]
struct StripBounds {
    ra: i64,
    rb: i64,
    y0: i64,
    y1: i64,
    count: usize,
    factor: f64,
}

/// Number of discs the specimen will hold (0 for a grading that cannot be built; the
/// genesis reports why).
pub fn particle_count(p: &RunParams) -> usize {
    Grading::new(p).map_or(0, |g| g.particle_count())
}

/// Integer constants of the packing stage (frictionless, periodic).
pub fn packing_constants(p: &RunParams) -> Result<Constants, Error> {
    let s = &p.specimen;
    let kn = 2.0 * s.thickness_m * p.material.particle_modulus_pa;
    let (f_min, f_max) = Grading::new(p)?.factor_range();
    let r_min = p.material.radius_min_m * f_min;
    Ok(Constants {
        linear: LinearParams {
            normal_stiffness: libm::round(kn) as i64,
            shear_stiffness: 0,
            friction: 0,
        },
        joint_friction: 0,
        joint_dilation: 0,
        joint_normal_coef: 0,
        joint_plane_window: 0,
        joint_contact_moment: false,
        joint_installed_only: false,
        joint_shear_coef: 0,
        damping: convert::fraction(p.material.damping).unwrap_or(0),
        damping_absolute: false,
        wear: crate::contact::joint_wear::JointWear::OFF,
        rolling: crate::contact::rolling_resistance::RollingResistance::OFF,
        skin: len(0.3 * r_min, "material.radius_min_m")?,
        max_radius: len(p.material.radius_max_m * f_max, "material.radius_max_m")?,
        domain: None,
        containment: None,
        fatigue: crate::contact::bond_fatigue::BondFatigue::OFF,
        periodic: Some([
            len(s.width_m, "specimen.width_m")?,
            len(s.height_m, "specimen.height_m")?,
        ]),
    })
}

/// Mean stress of the packing (Pa), active contact count and mean centre distance (m).
fn pressure<S: Store>(world: &mut World<S>, p: &RunParams) -> (f64, u32, f64) {
    let periodic = world.constants.periodic;
    let n = world.state.contacts as usize;
    let s = world.store.slices();
    let (mut sum, mut active, mut dsum) = (0.0f64, 0u32, 0.0f64);
    for (c, f) in s.contacts[..n].iter().zip(s.forces.iter()) {
        if f.force == [0, 0] {
            continue;
        }
        let d = separation(
            s.particles[c.a as usize].pos,
            s.particles[c.b as usize].pos,
            periodic,
        );
        let f = [convert::force_n(f.force[0]), convert::force_n(f.force[1])];
        let dm = [convert::length_m(d[0]), convert::length_m(d[1])];
        sum += f[0] * dm[0] + f[1] * dm[1];
        dsum += libm::sqrt(dm[0] * dm[0] + dm[1] * dm[1]);
        active += 1;
    }
    let area = p.specimen.width_m * p.specimen.height_m * p.specimen.thickness_m;
    (
        sum / (2.0 * area),
        active,
        if active > 0 {
            dsum / active as f64
        } else {
            0.0
        },
    )
}

/// Generates the packing into `world` (its particles `[0, N)`; roles and sides unset).
pub fn generate<S: Store, E: Executor>(
    world: &mut World<S>,
    p: &ValidParams,
    exec: &E,
) -> Result<PackingReport, Error> {
    let p = p.get();
    let s = &p.specimen;
    let grading = Grading::new(p)?;
    let strips = grading.strips();
    let n = grading.particle_count();
    let capacity = world.store.slices().particles.len();
    if n > capacity {
        return Err(Error::CapacityExceeded {
            what: "particles",
            capacity,
            needed: n,
        });
    }
    world.constants = packing_constants(p)?;
    world.profile = None;
    let [w, h] = world.constants.periodic.unwrap_or([0, 0]);
    // Each strip's radius bounds and height range (length units); particles [0, N) are
    // the strips' discs in order.
    let mut bounds: heapless::Vec<StripBounds, MAX_STRIPS> = heapless::Vec::new();
    for strip in strips {
        let f = strip.radius_factor;
        // `bounds` has the capacity of `strips`.
        let _ = bounds.push(StripBounds {
            ra: len(p.material.radius_min_m * f, "material.radius_min_m")?,
            rb: len(p.material.radius_max_m * f, "material.radius_max_m")?,
            // The uniform specimen's single strip is the whole box, exactly.
            y0: if strips.len() == 1 {
                0
            } else {
                len(strip.y0_m, "specimen.height_m")?
            },
            y1: if strips.len() == 1 {
                h
            } else {
                len(strip.y1_m, "specimen.height_m")?
            },
            count: strip.count,
            factor: f,
        });
    }
    let (f_min, f_max) = grading.factor_range();
    let dt = timestep::stable_timestep(p, p.material.radius_min_m * f_min);
    // The strip of each particle, in order.
    let strip_of = |bounds: &heapless::Vec<StripBounds, MAX_STRIPS>| {
        let mut k = 0usize;
        let mut left = bounds.first().map_or(0, |b| b.count);
        let bounds = bounds.clone();
        move || {
            while left == 0 && k + 1 < bounds.len() {
                k += 1;
                left = bounds[k].count;
            }
            left = left.saturating_sub(1);
            bounds[k]
        }
    };

    let mut root = Rng::new(s.seed);
    let radius_seed = root.next_u64();
    let mut positions = Rng::new(root.next_u64());
    let target_radii = || {
        let mut r = Rng::new(radius_seed);
        let mut strip = strip_of(&bounds);
        move || {
            let b = strip();
            r.range_i64(b.ra, b.rb)
        }
    };
    {
        let sl = world.store.slices();
        let mut radius = target_radii();
        let mut strip = strip_of(&bounds);
        for slot in sl.particles[..n].iter_mut() {
            let r = radius();
            let b = strip();
            let pos = [
                positions.range_i64(0, w - 1),
                positions.range_i64(b.y0, b.y1 - 1),
            ];
            let mut q = Particle::at(pos, r / 2);
            let (im, ii) = timestep::coefficients(p, convert::length_m(r), dt);
            q.inv_mass = convert::scaled(im, crate::units::INV_MASS_SHIFT).unwrap_or(0);
            q.inv_inertia = convert::scaled(ii, crate::units::INV_INERTIA_SHIFT).unwrap_or(0);
            *slot = q;
        }
    }
    world.state.particles = n as u32;
    world.state.free = n as u32;
    world.state.upper_frame = 0;
    world.state.contacts = 0;
    world.state.needs_rebuild = true;
    let start_step = world.state.step;

    for stage in 1..=GROWTH_STAGES {
        {
            let sl = world.store.slices();
            let mut radius = target_radii();
            for q in sl.particles[..n].iter_mut() {
                let r = radius() as i128;
                q.radius =
                    (r * (GROWTH_STAGES + stage) as i128 / (2 * GROWTH_STAGES) as i128) as i64;
            }
        }
        world.state.needs_rebuild = true;
        world.run(exec, STEPS_PER_STAGE)?;
    }
    world.run(exec, FINAL_RELAXATION_STEPS)?;

    let target = s.isotropic_stress_pa;
    let kn = 2.0 * s.thickness_m * p.material.particle_modulus_pa;
    let area = s.width_m * s.height_m * s.thickness_m;
    let mut pr = pressure(world, p);
    for _ in 0..MAX_STRESS_ITERATIONS {
        if pr.0 <= 1.5 * target.max(1.0) || pr.1 == 0 {
            break;
        }
        let shrink = (pr.0 - target) * area / (pr.1 as f64 * kn * pr.2);
        {
            let sl = world.store.slices();
            let mut strip = strip_of(&bounds);
            for q in sl.particles[..n].iter_mut() {
                let b = strip();
                // The same strain for every disc: the shrink in proportion to its size
                // (the uniform specimen's one strip: the estimate itself).
                let dr = if grading.is_graded() {
                    convert::length(shrink * b.factor / f_max)
                        .unwrap_or(0)
                        .max(0)
                } else {
                    convert::length(shrink).unwrap_or(0).max(0)
                };
                q.radius = (q.radius - dr).max(b.ra / 2);
                q.vel = [0, 0];
                q.spin = 0;
            }
        }
        world.state.needs_rebuild = true;
        world.run(exec, STRESS_RELAXATION_STEPS)?;
        pr = pressure(world, p);
    }

    let sl = world.store.slices();
    let mut solid = 0.0;
    for q in sl.particles[..n].iter_mut() {
        q.pos = [q.pos[0].rem_euclid(w), q.pos[1].rem_euclid(h)];
        q.vel = [0, 0];
        q.spin = 0;
        q.angle = 0;
        let r = convert::length_m(q.radius);
        solid += core::f64::consts::PI * r * r;
    }
    world.state.needs_rebuild = true;
    Ok(PackingReport {
        particles: n as u32,
        porosity: 1.0 - solid / (s.width_m * s.height_m),
        pressure_pa: pr.0,
        steps: world.state.step - start_step,
    })
}

//! From a packing to a jointed specimen in a shear box (paper section 4.3).
//!
//! 1. The joint profile splits the particles: each is in the upper or lower block by the
//!    side its centre lies on ([`JointProfile::is_upper`]). An unjointed specimen
//!    (`jointed = false`) is one bonded block between two platens, without side frames.
//! 2. The shear-box frames are marked ([`crate::boundary::shear_box`]); particles are
//!    reordered free / upper frame / lower frame, and spatially (rows) within each group
//!    for memory locality. The order is a pure function of the packing.
//! 3. Contacts are searched; every same-side pair with a gap of at most
//!    `bond_gap_ratio * min(R_A, R_B)` gets a parallel bond, every pair across the profile
//!    a smooth joint (an intact specimen, `specimen.intact`, has no smooth joint: pairs
//!    across the profile are bonded like the others). Bond strengths are drawn per bond,
//!    in contact order, from the seeded
//!    [`Rng`], with the Table 3 mean and standard deviation, by default from a normal
//!    distribution truncated at +-2 standard deviations and at 10 % of the mean
//!    ([`super::strength_scatter`]).
//! 4. The stable timestep (with density scaling) fixes `dt^2/m` and `dt^2/I` of every particle
//!    and `dt^2/M` of the upper frame; the CNL target becomes a force.

use super::strength_scatter::{draw, Distribution};
use crate::boundary::shear_box::{role_of, FrameGeometry};
use crate::boundary::Containment;
use crate::boundary::FrameState;
use crate::contact::bond_fatigue::BondFatigue;
use crate::contact::detect;
use crate::contact::joint_wear::JointWear;
use crate::contact::linear::LinearParams;
use crate::contact::parallel_bond::{BondSpec, BondState};
use crate::contact::rolling_resistance::RollingResistance;
use crate::contact::Model;
use crate::dynamics::timestep;
use crate::error::{Error, Site};
use crate::geometry::JointProfile;
use crate::params::{MaterialParams, RunParams, ValidParams};
use crate::particle::{Particle, Role, Side};
use crate::rng::Rng;
use crate::store::{Slices, Store};
use crate::units::{convert, Quantity, INV_INERTIA_SHIFT, INV_MASS_SHIFT};
use crate::world::{Constants, World, WorldState};

/// What the assembly built.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AssemblyReport {
    pub particles: u32,
    pub free: u32,
    pub upper_frame: u32,
    pub lower_frame: u32,
    pub bonds: u32,
    pub joint_contacts: u32,
    pub timestep_s: f64,
    pub density_scale: f64,
    pub min_radius_m: f64,
    pub max_radius_m: f64,
}

use crate::units::convert::length_param as len;

/// Distance beyond the box, in largest radii, at which a contact-free particle has left
/// the test (two frame layers; [`crate::boundary::containment`]).
pub const CONTAINMENT_MARGIN_RADII: i64 = 4;

/// Integer constants of the shear test.
pub fn run_constants(p: &RunParams, max_radius: i64, min_radius: i64) -> Result<Constants, Error> {
    let m = &p.material;
    let t = p.specimen.thickness_m;
    let kn = 2.0 * t * m.particle_modulus_pa;
    let frac = |x: f64, name| {
        convert::fraction(x).ok_or(Error::InvalidParameter {
            name,
            reason: "out of range",
        })
    };
    let coef = |k: f64| libm::round(k * 2.0 * m.bond_radius_multiplier * t) as i64;
    let tol = (p.bond_gap_ratio() * convert::length_m(max_radius) * 1.5)
        .max(0.1 * convert::length_m(min_radius));
    Ok(Constants {
        linear: LinearParams {
            normal_stiffness: libm::round(kn) as i64,
            shear_stiffness: libm::round(kn / m.particle_stiffness_ratio) as i64,
            friction: frac(m.particle_friction, "material.particle_friction")?,
        },
        joint_friction: frac(m.joint_friction, "material.joint_friction")?,
        joint_dilation: if p.effects.joint_dilation.enabled {
            frac(
                libm::tan(p.effects.joint_dilation.angle_deg.to_radians()),
                "effects.joint_dilation.angle_deg",
            )?
        } else {
            0
        },
        joint_normal_coef: coef(m.joint_normal_stiffness_pa_m),
        joint_shear_coef: coef(m.joint_shear_stiffness_pa_m),
        // lambda min(R_A, R_B) per unit of min radius.
        joint_plane_window: frac(
            m.joint_plane_window * m.bond_radius_multiplier,
            "material.joint_plane_window",
        )?,
        joint_contact_moment: m.joint_contact_moment,
        joint_installed_only: m.joint_installed_only,
        damping: frac(m.damping, "material.damping")?,
        damping_absolute: m.damping_absolute,
        skin: len(tol, "material.bond_gap_ratio")?,
        max_radius,
        periodic: None,
        domain: Some(grid_domain(p)?),
        containment: Some(Containment {
            width: len(p.specimen.width_m, "specimen.width_m")?,
            height: len(p.specimen.height_m, "specimen.height_m")?,
            margin: CONTAINMENT_MARGIN_RADII * max_radius,
        }),
        fatigue: fatigue_constants(&p.effects.bond_fatigue)?,
        wear: wear_constants(p)?,
        rolling: rolling_constants(&p.effects.rolling_resistance)?,
    })
}

/// The rolling-resistance law of `effects.rolling_resistance` (off unless enabled).
fn rolling_constants(
    r: &crate::params::RollingResistanceParams,
) -> Result<RollingResistance, Error> {
    if !r.enabled {
        return Ok(RollingResistance::OFF);
    }
    match convert::fraction(r.coefficient) {
        Some(friction) if friction > 0 => Ok(RollingResistance { friction }),
        _ => Err(Error::InvalidParameter {
            name: "effects.rolling_resistance.coefficient",
            reason: "must be in (0, 1], at least 2^-16",
        }),
    }
}

/// The wear law of `effects.joint_wear` (off unless enabled).
fn wear_constants(p: &RunParams) -> Result<JointWear, Error> {
    let w = &p.effects.joint_wear;
    if !w.enabled {
        return Ok(JointWear::OFF);
    }
    JointWear::new(
        w.coefficient,
        w.hardness_pa,
        p.material.joint_friction,
        p.specimen.thickness_m,
    )
    .ok_or(Error::InvalidParameter {
        name: "effects.joint_wear.coefficient",
        reason: "gives no wear law with this hardness, joint friction (> 0) and thickness",
    })
}

/// The integer fatigue constants ([`BondFatigue::OFF`] unless enabled).
fn fatigue_constants(f: &crate::params::BondFatigueParams) -> Result<BondFatigue, Error> {
    if !f.enabled || f.rate == 0.0 {
        return Ok(BondFatigue::OFF);
    }
    let frac = |x: f64, name| {
        convert::fraction(x).ok_or(Error::InvalidParameter {
            name,
            reason: "out of range",
        })
    };
    Ok(BondFatigue {
        threshold: frac(f.threshold, "effects.bond_fatigue.threshold")?,
        // A rate that rounds to 0 would silently switch the effect off.
        rate: frac(f.rate, "effects.bond_fatigue.rate")?.max(1),
    })
}

/// Grid limits: the specimen box with half its width and height of margin on every side.
pub fn grid_domain(p: &RunParams) -> Result<[i64; 4], Error> {
    let (w, h) = (p.specimen.width_m, p.specimen.height_m);
    Ok([
        len(-0.5 * w, "specimen.width_m")?,
        len(-0.5 * h, "specimen.height_m")?,
        len(1.5 * w, "specimen.width_m")?,
        len(1.5 * h, "specimen.height_m")?,
    ])
}

/// Grid cells a store needs for this specimen (packing and test): the grid domain in
/// cells of at least `2 R_max`, plus a border.
pub fn grid_cells(p: &RunParams) -> usize {
    let cell = 2.0 * p.material.radius_max_m * p.specimen.radius_factor;
    let nx = libm::ceil(2.0 * p.specimen.width_m / cell) as usize + 2;
    let ny = libm::ceil(2.0 * p.specimen.height_m / cell) as usize + 2;
    nx * ny
}

fn bond_spec(
    m: &MaterialParams,
    scatter: Distribution,
    t: f64,
    ra: f64,
    rb: f64,
    rng: &mut Rng,
) -> BondSpec {
    let (tensile, shear) = if m.bonds_unbreakable {
        (f64::INFINITY, f64::INFINITY)
    } else {
        (
            draw(
                rng,
                scatter,
                m.bond_tensile_strength_pa,
                m.bond_tensile_strength_sd_pa,
            ),
            draw(
                rng,
                scatter,
                m.bond_shear_strength_pa,
                m.bond_shear_strength_sd_pa,
            ),
        )
    };
    BondSpec {
        radius_a_m: ra,
        radius_b_m: rb,
        modulus_pa: m.bond_modulus_pa,
        stiffness_ratio: m.bond_stiffness_ratio,
        radius_multiplier: m.bond_radius_multiplier,
        moment_factor: m.bond_moment_factor,
        thickness_m: t,
        tensile_strength_pa: tensile,
        shear_strength_pa: shear,
    }
}

/// Turns the packing in `world` (particles `[0, N)`) into the jointed specimen.
pub fn assemble<S: Store>(world: &mut World<S>, p: &ValidParams) -> Result<AssemblyReport, Error> {
    let p = p.get();
    let n = world.state.particles as usize;
    if n == 0 {
        return Err(Error::InvalidState {
            reason: "assemble needs a packing",
        });
    }
    let profile = JointProfile::new(&p.specimen)?;
    let (r_min, r_max) = radius_range(&world.store.slices().particles[..n]);
    let geometry = frame_geometry(p, &profile, r_max)?;
    // The radius the timestep is set by: the smallest, or with graded density scaling the
    // coarse discs' nominal smallest (smaller discs are weighed as discs of it).
    let mass_radius_m = if p.loading.graded_density_scaling && p.specimen.band_radius_factor > 0.0 {
        (p.material.radius_min_m * p.specimen.radius_factor).max(convert::length_m(r_min))
    } else {
        convert::length_m(r_min)
    };
    let dt = timestep::stable_timestep(p, mass_radius_m);
    let roles = assign_roles(
        &mut world.store.slices().particles[..n],
        p,
        &profile,
        &geometry,
        dt,
        mass_radius_m,
        4 * r_max,
    )?;

    world.constants = run_constants(p, r_max, r_min)?;
    // Sides, frames and the damping reference follow the profile either way; the smooth
    // joint (and so every contact across the profile being a joint) only when there is one.
    world.profile = p.specimen.has_smooth_joint().then_some(profile);
    reset_state(&mut world.state, p, &roles, dt)?;
    // No disc is worn yet (a store may come from an earlier run).
    world.store.slices().wear.fill(0);

    // Contacts, then bonds on the same-side pairs close enough.
    {
        let mut sl = world.store.slices();
        detect::rebuild(
            &mut sl,
            &mut world.state,
            &world.constants,
            world.profile.as_ref(),
        )?;
    }
    let nc = world.state.contacts as usize;
    let (bonds, joints) = install_bonds(world.store.slices(), nc, p)?;
    Ok(AssemblyReport {
        particles: n as u32,
        free: roles.free,
        upper_frame: roles.upper,
        lower_frame: n as u32 - roles.free - roles.upper,
        bonds,
        joint_contacts: joints,
        timestep_s: dt,
        density_scale: p.loading.density_scale,
        min_radius_m: convert::length_m(r_min),
        max_radius_m: convert::length_m(r_max),
    })
}

/// The smallest and largest radius of a packing.
fn radius_range(particles: &[Particle]) -> (i64, i64) {
    particles.iter().fold((i64::MAX, 0i64), |(lo, hi), q| {
        (lo.min(q.radius), hi.max(q.radius))
    })
}

/// The shear box's frames around a specimen of particles up to `r_max`.
fn frame_geometry(
    p: &RunParams,
    profile: &JointProfile,
    r_max: i64,
) -> Result<FrameGeometry, Error> {
    let sp = &p.specimen;
    let r_max_m = convert::length_m(r_max);
    Ok(FrameGeometry {
        width: len(sp.width_m, "specimen.width_m")?,
        height: len(sp.height_m, "specimen.height_m")?,
        layer: 2 * r_max,
        sides: sp.jointed,
        side_clearance: profile.primary_height / 2
            + profile.secondary_height
            + len((2e-3f64).max(4.0 * r_max_m), "material.radius_max_m")?,
        mean_y: profile.mean_y,
    })
}

/// How the particles were shared out: free ones, the upper frame's, and its mass in kg.
struct Roles {
    free: u32,
    upper: u32,
    frame_mass_kg: f64,
}

/// Gives every particle its side of the joint, its role, its inverse mass and inertia at
/// timestep `dt`, and puts it at rest; then sorts them by role and rows `row` high.
fn assign_roles(
    parts: &mut [Particle],
    p: &RunParams,
    profile: &JointProfile,
    geometry: &FrameGeometry,
    dt: f64,
    mass_radius_m: f64,
    row: i64,
) -> Result<Roles, Error> {
    let sp = &p.specimen;
    let mut roles = Roles {
        free: 0,
        upper: 0,
        frame_mass_kg: 0.0,
    };
    for q in parts.iter_mut() {
        // An unjointed specimen is one block: no side is "upper", so no contact is a
        // smooth joint and every close pair is bonded.
        q.side = if sp.jointed && profile.is_upper(q.pos) {
            Side::Upper
        } else {
            Side::Lower
        };
        q.role = role_of(q, geometry);
        q.vel = [0, 0];
        q.spin = 0;
        q.angle = 0;
        q.origin = q.pos;
        let r = convert::length_m(q.radius);
        let (im, ii) = timestep::scaled_coefficients(p, r, r.max(mass_radius_m), dt);
        let bad = Error::Overflow {
            quantity: Quantity::Coefficient,
            step: 0,
            index: 0,
            at: Site::Assembly,
        };
        q.inv_mass = convert::scaled(im, INV_MASS_SHIFT).ok_or(bad)?;
        q.inv_inertia = convert::scaled(ii, INV_INERTIA_SHIFT).ok_or(bad)?;
        match q.role {
            Role::Free => roles.free += 1,
            Role::UpperFrame => {
                roles.upper += 1;
                roles.frame_mass_kg += p.material.density_kg_m3
                    * p.loading.density_scale
                    * core::f64::consts::PI
                    * r
                    * r
                    * sp.thickness_m;
            }
            Role::LowerFrame | Role::Escaped => {}
        }
    }
    // Positions are distinct after relaxation, so the key is a total order.
    parts.sort_unstable_by_key(|q| (q.role as u8, q.pos[1] / row, q.pos[0], q.pos[1]));
    Ok(roles)
}

/// The specimen's clock, tallies and frame at assembly, whether its packing was generated
/// or cached.
fn reset_state(st: &mut WorldState, p: &RunParams, roles: &Roles, dt: f64) -> Result<(), Error> {
    let sp = &p.specimen;
    st.step = 0;
    st.rebuilds = 0;
    st.cracks = Default::default();
    st.pending_cracks = 0;
    st.escaped = 0;
    st.joint_work = 0;
    st.free = roles.free;
    st.upper_frame = roles.upper;
    st.contacts = 0;
    st.needs_rebuild = true;
    st.frame = FrameState {
        normal_load: convert::force(p.loading.normal_stress_pa * sp.width_m * sp.thickness_m)
            .ok_or(Error::InvalidParameter {
                name: "loading.normal_stress_pa",
                reason: "out of range",
            })?,
        normal_load_on: true,
        inv_mass: if roles.frame_mass_kg > 0.0 {
            convert::scaled(dt * dt / roles.frame_mass_kg, INV_MASS_SHIFT).unwrap_or(0)
        } else {
            0
        },
        ..FrameState::default()
    };
    Ok(())
}

/// Bonds every same-side contact whose gap is within `bond_gap_ratio` of the smaller
/// radius (strengths drawn from the specimen's seed); returns (bonds, joint contacts).
fn install_bonds(sl: Slices<'_>, nc: usize, p: &RunParams) -> Result<(u32, u32), Error> {
    let sp = &p.specimen;
    let mut rng = Rng::new(sp.seed).fork(0xB0D5);
    let gap_ratio = p.bond_gap_ratio();
    let (mut bonds, mut joints) = (0u32, 0u32);
    for c in sl.contacts[..nc].iter_mut() {
        let (pa, pb) = (&sl.particles[c.a as usize], &sl.particles[c.b as usize]);
        if matches!(c.model, Model::Joint(_)) {
            joints += 1;
            continue;
        }
        let d = [pb.pos[0] - pa.pos[0], pb.pos[1] - pa.pos[1]];
        let dist = libm::hypot(convert::length_m(d[0]), convert::length_m(d[1]));
        let (ra, rb) = (convert::length_m(pa.radius), convert::length_m(pb.radius));
        if dist - ra - rb <= gap_ratio * ra.min(rb) {
            let spec = bond_spec(
                &p.material,
                p.effects.strength_scatter.distribution,
                sp.thickness_m,
                ra,
                rb,
                &mut rng,
            );
            let bond = BondState::new(&spec).ok_or(Error::InvalidParameter {
                name: "material.bond_modulus_pa",
                reason: "bond constants out of the fixed-point range",
            })?;
            c.model = Model::Bonded(bond);
            bonds += 1;
        }
    }
    Ok((bonds, joints))
}

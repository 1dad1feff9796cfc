//! The simulated world: particles, contacts, the shear-box frames, and one timestep.
//!
//! A step reads top to bottom:
//!
//! 1. [`contact::detect::rebuild`] when the two largest displacements since the last
//!    neighbour search add up to more than the skin (cell grid, O(N), contacts kept sorted
//!    by `(a, b)`);
//! 2. the **contact pass**: every contact computes its force from the particle state
//!    ([`contact_step`]), in parallel chunks;
//! 3. bond breaks of the step become crack events, in contact order;
//! 4. the **particle pass**: every free particle gathers its contact forces and is
//!    integrated ([`crate::dynamics::integrate`]), in parallel chunks;
//! 5. the **frame pass**: the rigid upper frame gathers its reaction, the CNL load
//!    sets its vertical motion ([`crate::boundary::cnl_servo`]), the shear velocity its
//!    horizontal one.
//!
//! Storage is provided by the caller through a [`Store`] (no allocation in the core).
//! Memory (x86_64 and thumbv7em alike, all fields are fixed-width integers): a [`Particle`]
//! is 112 bytes plus 12 bytes of index buffers (grid, adjacency start); a [`Contact`] is
//! 112 bytes twice (current list + merge scratch), plus a 32-byte [`ContactForce`] and
//! 8 bytes of adjacency. With the ~3.5 contact records per particle of a bonded packing that
//! is about 1.05 kB per particle ([`memory_per_particle`]); the host reserves 8 records
//! per particle.

use crate::boundary::{Containment, FrameState};
use crate::contact::bond_fatigue::BondFatigue;
use crate::contact::{
    self, detect, linear::LinearParams, smooth_joint, Contact, ContactForce, Kinematics, Model,
};
use crate::error::{Error, Site};
use crate::exec::Executor;
use crate::geometry::JointProfile;
use crate::protocol::cracks::{CrackEvent, CrackTally};
use crate::state_hash::StateHasher;
use crate::units::{
    abs_below, distance_and_reciprocal, isqrt_u128, Checked, Narrowing, Overflow, Proven, Quantity,
    ANGLE_SHIFT, LENGTH_FORCE_TO_MOMENT_SHIFT, RECIP_SHIFT, UNIT_ONE, UNIT_SHIFT,
};

/// What a particle belongs to in the shear box.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[repr(u8)]
pub enum Role {
    /// Moves under its contact forces.
    Free = 0,
    /// Part of the rigid upper frame (sheared, normal load applied).
    UpperFrame = 1,
    /// Part of the rigid lower frame (held).
    LowerFrame = 2,
    /// Thrown out of the box: no longer moves or touches anything
    /// ([`crate::boundary::containment`]).
    Escaped = 3,
}

/// Which block a particle belongs to (by the side of the profile its centre lies on).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[repr(u8)]
pub enum Side {
    Lower = 0,
    Upper = 1,
}

/// One disc. Plain data, integer units of [`crate::units`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Particle {
    pub pos: [i64; 2],
    /// Displacement per step.
    pub vel: [i64; 2],
    pub angle: i64,
    /// Rotation per step.
    pub spin: i64,
    pub radius: i64,
    /// `dt^2 / m` (2^-72 m/N).
    pub inv_mass: i64,
    /// `dt^2 / I` (2^-48 rad/(N m)).
    pub inv_inertia: i64,
    /// Position at the last neighbour search.
    pub anchor: [i64; 2],
    /// Position when the specimen was assembled (reference of the smooth joint).
    pub origin: [i64; 2],
    pub role: Role,
    pub side: Side,
}

impl Particle {
    /// A resting disc at `pos`.
    pub fn at(pos: [i64; 2], radius: i64) -> Self {
        Particle {
            pos,
            vel: [0; 2],
            angle: 0,
            spin: 0,
            radius,
            inv_mass: 0,
            inv_inertia: 0,
            anchor: pos,
            origin: pos,
            role: Role::Free,
            side: Side::Lower,
        }
    }
}

/// Mutable views of every buffer the world works in.
pub struct Slices<'a> {
    pub particles: &'a mut [Particle],
    pub contacts: &'a mut [Contact],
    /// Merge target of the neighbour search; same capacity as `contacts`.
    pub scratch: &'a mut [Contact],
    /// Per contact, what it exerts this step; same capacity as `contacts`.
    pub forces: &'a mut [ContactForce],
    /// Cell grid: `cells + 1` start offsets.
    pub cell_start: &'a mut [u32],
    /// Cell grid: particle indices sorted by cell; capacity = particles.
    pub cell_items: &'a mut [u32],
    /// Per particle: start of its entries in `adjacency`; capacity = particles + 1.
    pub adjacency_start: &'a mut [u32],
    /// Contact index << 1 | (particle is `b`); capacity = 2 x contacts.
    pub adjacency: &'a mut [u32],
    /// Crack events not yet taken by the caller.
    pub cracks: &'a mut [CrackEvent],
}

/// Caller-provided storage (host: `Vec`s; firmware: static arrays).
pub trait Store {
    fn slices(&mut self) -> Slices<'_>;
}

/// A borrowed store (firmware keeps its arrays in a `static` and lends them).
impl<S: Store + ?Sized> Store for &mut S {
    fn slices(&mut self) -> Slices<'_> {
        (**self).slices()
    }
}

/// Integer constants of the stepping loop, compiled from [`crate::params::RunParams`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Constants {
    pub linear: LinearParams,
    /// Smooth-joint friction (2^16 fraction).
    pub joint_friction: i64,
    /// Smooth-joint `tan psi` (2^16 fraction; 0 = no dilation, the paper's model;
    /// micro-effect `joint_dilation`).
    pub joint_dilation: i64,
    /// `k_nj 2 lambda t` and `k_sj 2 lambda t` (N/m per metre of min radius): a new joint
    /// gets stiffness `coef * min(R_A, R_B)`.
    pub joint_normal_coef: i64,
    pub joint_shear_coef: i64,
    /// Half-width of a new joint's plane window per unit of min radius (2^16 fraction;
    /// 0 = the nearest profile segment).
    pub joint_plane_window: i64,
    /// The joint force acts at the contact point (`material.joint_contact_moment`).
    pub joint_contact_moment: bool,
    /// Local damping coefficient (2^16 fraction).
    pub damping: i64,
    /// Neighbour-search margin (length units).
    pub skin: i64,
    /// Largest particle radius (length units).
    pub max_radius: i64,
    /// Periodic box (packing only).
    pub periodic: Option<[i64; 2]>,
    /// Limits `[x_min, y_min, x_max, y_max]` of the neighbour-search grid (length units).
    /// Particles beyond them (fragments thrown far out) are binned into the border cells,
    /// which keeps the search exact (binning by a clamped coordinate never separates two
    /// particles closer than a cell) and the grid within its capacity.
    pub domain: Option<[i64; 4]>,
    /// The box free particles must stay near; `None` for the periodic packing.
    pub containment: Option<Containment>,
    /// Bond fatigue (micro-effect; [`BondFatigue::OFF`] in the base DEM).
    pub fatigue: BondFatigue,
}

/// Counters and bookkeeping of a world.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct WorldState {
    pub step: u64,
    pub particles: u32,
    /// Particles `[0, free)` are free, `[free, free + upper_frame)` the upper frame, the
    /// rest the lower frame.
    pub free: u32,
    pub upper_frame: u32,
    pub contacts: u32,
    pub needs_rebuild: bool,
    pub rebuilds: u64,
    pub frame: FrameState,
    pub cracks: CrackTally,
    /// Crack events in the buffer, not yet drained.
    pub pending_cracks: u32,
    /// Particles that left the box ([`Role::Escaped`]).
    pub escaped: u32,
}

/// A world over a store.
#[derive(Clone)]
pub struct World<S: Store> {
    pub store: S,
    pub constants: Constants,
    pub profile: Option<JointProfile>,
    pub state: WorldState,
}

/// Result of a contact-pass chunk: bonds broken and the first overflow (by index).
#[derive(Clone, Copy, Debug, Default)]
struct ContactOutcome {
    breaks: u32,
    error: Option<(u32, Quantity)>,
}

fn first_error(a: Option<(u32, Quantity)>, b: Option<(u32, Quantity)>) -> Option<(u32, Quantity)> {
    match (a, b) {
        (Some(x), Some(y)) => Some(if x.0 <= y.0 { x } else { y }),
        (x, None) => x,
        (None, y) => y,
    }
}

/// Result of a particle-pass chunk.
#[derive(Clone, Copy, Debug, Default)]
struct ParticleOutcome {
    /// The two largest squared displacements since the last neighbour search.
    disp2: Largest2,
    escaped: u32,
    error: Option<(u32, Quantity)>,
}

/// The two largest of a set of values (order-free: any merge order gives the same pair).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Largest2 {
    pub first: u128,
    pub second: u128,
}

impl Largest2 {
    #[inline(always)]
    pub fn push(&mut self, v: u128) {
        if v > self.first {
            self.second = self.first;
            self.first = v;
        } else if v > self.second {
            self.second = v;
        }
    }

    pub fn merge(mut self, o: Largest2) -> Largest2 {
        self.push(o.first);
        self.push(o.second);
        self
    }

    /// Verlet criterion: some pair may have closed the skin when the two largest
    /// displacements together exceed it (`sqrt` of each, rounded up).
    pub fn exceeds(&self, skin: i64) -> bool {
        let up = |d2: u128| {
            let r = isqrt_u128(d2);
            if r * r < d2 {
                r + 1
            } else {
                r
            }
        };
        up(self.first) + up(self.second) > skin.max(0) as u128
    }
}

/// Unit vector of `d` (length `dist`), with one division.
#[inline(always)]
pub fn unit_vector(d: [i64; 2], dist: u64) -> [i64; 2] {
    if dist == 0 {
        return [UNIT_ONE, 0];
    }
    let shift = (64 - dist.leading_zeros()).saturating_sub(31);
    let ds = (dist >> shift) as i64;
    let inv = (1i64 << 61) / ds;
    let nx = ((d[0] >> shift) as i128 * inv as i128) >> 31;
    let ny = ((d[1] >> shift) as i128 * inv as i128) >> 31;
    [nx as i64, ny as i64]
}

/// Centre-to-centre vector from `a` to `b`, with the minimum image in a periodic box.
#[inline(always)]
pub fn separation(a: [i64; 2], b: [i64; 2], periodic: Option<[i64; 2]>) -> [i64; 2] {
    let mut d = [b[0].wrapping_sub(a[0]), b[1].wrapping_sub(a[1])];
    if let Some(bx) = periodic {
        for k in 0..2 {
            if d[k] > bx[k] / 2 {
                d[k] -= bx[k];
            } else if d[k] < -bx[k] / 2 {
                d[k] += bx[k];
            }
        }
    }
    d
}

/// One contact, one step: kinematics, model update, force and moments.
/// Returns `true` when a bond broke.
#[inline]
pub fn contact_step(
    c: &mut Contact,
    out: &mut ContactForce,
    particles: &[Particle],
    k: &Constants,
    profile: Option<&JointProfile>,
) -> Result<bool, Overflow> {
    let pa = &particles[c.a as usize];
    let pb = &particles[c.b as usize];
    let ovf = |q| Overflow(q);
    let sub = |x: i64, y: i64, q| x.checked_sub(y).ok_or(ovf(q));
    // Positions are bounded by the box (< 2^62 units), so the difference cannot wrap;
    // checked anyway so a runaway particle is an error, not a silent wrap.
    let d = [
        sub(pb.pos[0], pa.pos[0], Quantity::Length)?,
        sub(pb.pos[1], pa.pos[1], Quantity::Length)?,
    ];
    let d = match k.periodic {
        Some(_) => separation(pa.pos, pb.pos, k.periodic),
        None => d,
    };
    let r_sum = pa.radius + pb.radius;
    let dist2 = (d[0] as i128 * d[0] as i128 + d[1] as i128 * d[1] as i128) as u128;
    let bonded = c.is_bonded();
    if !bonded && dist2 >= (r_sum as i128 * r_sum as i128) as u128 {
        // Out of touch: no force; history of unbonded models is cleared, the cached
        // reciprocal distance too, so that the first step of touch computes the same bits
        // whether the record is old or was made by the last neighbour search.
        c.shear_force = 0;
        c.reciprocal_distance = 0;
        if let Model::Joint(j) = &mut c.model {
            j.normal_disp = 0;
            j.shear_force = 0;
            j.dilation = 0;
            j.normal = smooth_joint::UNASSIGNED;
        }
        *out = ContactForce::default();
        return Ok(false);
    }
    let rel_velocity = [
        sub(pb.vel[0], pa.vel[0], Quantity::Velocity)?,
        sub(pb.vel[1], pa.vel[1], Quantity::Velocity)?,
    ];
    if let Model::Joint(j) = &mut c.model {
        // The smooth joint acts along its own plane: it needs neither the distance (the
        // discs touch, from the test above) nor the contact normal or rotations.
        if j.normal == smooth_joint::UNASSIGNED {
            // First step of touch: the plane is the profile segment nearest to where the
            // discs meet (a joint is only ever made when there is a profile).
            if let Some(prof) = profile {
                let half_width = ((k.joint_plane_window as i128 * pa.radius.min(pb.radius) as i128)
                    >> crate::units::FRACTION_SHIFT) as i64;
                j.normal = smooth_joint::plane_normal(prof, pa.pos, pb.pos, half_width);
            }
        }
        let disp = |p: &Particle, k: usize| sub(p.pos[k], p.origin[k], Quantity::Length);
        let kin = Kinematics {
            overlap: 1,
            rel_velocity,
            rel_displacement: [
                sub(disp(pb, 0)?, disp(pa, 0)?, Quantity::Length)?,
                sub(disp(pb, 1)?, disp(pa, 1)?, Quantity::Length)?,
            ],
            ..Kinematics::default()
        };
        let f = j.update(&kin, k.joint_friction, k.joint_dilation)?;
        let moment = if k.joint_contact_moment {
            smooth_joint::contact_point_moments(d, f, pa.radius, pb.radius)?
        } else {
            [0, 0]
        };
        *out = ContactForce { force: f, moment };
        return Ok(false);
    }
    let (dist, recip) = distance_and_reciprocal(dist2, c.reciprocal_distance);
    c.reciprocal_distance = recip;
    let normal = if recip != 0 {
        // n = d / |d| = d * (2^92/|d|) / 2^62, in unit scale (2^30).
        let r = recip as i128;
        [
            ((d[0] as i128 * r) >> (RECIP_SHIFT - UNIT_SHIFT)) as i64,
            ((d[1] as i128 * r) >> (RECIP_SHIFT - UNIT_SHIFT)) as i64,
        ]
    } else {
        unit_vector(d, dist)
    };
    let touch = Touch {
        normal,
        overlap: r_sum - dist as i64,
        rel_velocity,
    };
    // The range gate decides how products are narrowed; both paths give the same bits.
    let mut stiffnesses = (k.linear.normal_stiffness | k.linear.shear_stiffness) as u64;
    if let Model::Bonded(b) = &c.model {
        stiffnesses |= (b.normal_stiffness | b.shear_stiffness | b.rotational_stiffness) as u64;
    }
    if contact::proven_range(
        rel_velocity,
        [pa.spin, pb.spin],
        [pa.radius, pb.radius],
        stiffnesses,
    ) {
        touching::<Proven>(c, out, pa, pb, &touch, k)
    } else {
        touching::<Checked>(c, out, pa, pb, &touch, k)
    }
}

/// Geometry of a touching (or bonded) contact, from [`contact_step`].
struct Touch {
    normal: [i64; 2],
    overlap: i64,
    rel_velocity: [i64; 2],
}

/// The linear and bonded models of one contact, with products narrowed by `N`.
#[inline(always)]
fn touching<N: Narrowing>(
    c: &mut Contact,
    out: &mut ContactForce,
    pa: &Particle,
    pb: &Particle,
    g: &Touch,
    k: &Constants,
) -> Result<bool, Overflow> {
    let ovf = |q| Overflow(q);
    let normal = g.normal;
    let t = [-normal[1], normal[0]];
    let roll = N::mul_shift(pa.spin, pa.radius, ANGLE_SHIFT, Quantity::Velocity)?
        .checked_add(N::mul_shift(
            pb.spin,
            pb.radius,
            ANGLE_SHIFT,
            Quantity::Velocity,
        )?)
        .ok_or(ovf(Quantity::Velocity))?;
    let kin = Kinematics {
        normal,
        overlap: g.overlap,
        rel_velocity: g.rel_velocity,
        rel_displacement: [0, 0],
        d_normal: -contact::dot_unit(g.rel_velocity, normal),
        d_shear: contact::dot_unit(g.rel_velocity, t)
            .checked_sub(roll)
            .ok_or(ovf(Quantity::Velocity))?,
        d_rotation: pb
            .spin
            .checked_sub(pa.spin)
            .ok_or(ovf(Quantity::AngularVelocity))?,
        radius_a: pa.radius,
        radius_b: pb.radius,
    };
    let mut broke = false;
    let (f_n, f_s, bond_moment) = match &mut c.model {
        // Joints returned in contact_step; keep the match total without a panic path.
        Model::Joint(_) => {
            *out = ContactForce::default();
            return Ok(false);
        }
        Model::Linear => {
            let (f_n, f_s) =
                contact::linear::update_with::<N>(&mut c.shear_force, &kin, &k.linear)?;
            (f_n, f_s, 0)
        }
        Model::Bonded(bond) => {
            let outcome = bond.update_with::<N>(&kin, &k.fatigue)?;
            let (bn, bs, bm) = (bond.normal_force, bond.shear_force, bond.moment);
            let (f_n, f_s) =
                contact::linear::update_with::<N>(&mut c.shear_force, &kin, &k.linear)?;
            match outcome {
                None => (
                    f_n.checked_add(bn).ok_or(Overflow(Quantity::Force))?,
                    f_s.checked_add(bs).ok_or(Overflow(Quantity::Force))?,
                    bm,
                ),
                Some(kind) => {
                    // The contact stays `Bonded` until the crack pass of this step reads
                    // the loads it broke under and turns it linear
                    // ([`crate::protocol::cracks::collect`]); its force is the linear one.
                    c.broke = Some(kind);
                    broke = true;
                    (f_n, f_s, 0)
                }
            }
        }
    };
    let force = contact::compose(normal, f_n, f_s)?;
    // Moments formed exactly in i128 (|R f_s| < 2^126) and bounded once. Radii are
    // positive (assembly), so `-r` cannot wrap and the product is one 64x64 multiply.
    let moment = |r: i64, bm: i128| -> Result<i64, Overflow> {
        let m = ((r.wrapping_neg() as i128 * f_s as i128) >> LENGTH_FORCE_TO_MOMENT_SHIFT) + bm;
        if !abs_below(m, contact::CONTACT_LIMIT_LOG2) {
            return Err(Overflow(Quantity::Moment));
        }
        Ok(m as i64)
    };
    let m = [
        moment(pa.radius, -(bond_moment as i128))?,
        moment(pb.radius, bond_moment as i128)?,
    ];
    *out = ContactForce { force, moment: m };
    Ok(broke)
}

/// Sum of contact forces and moments on particle `i` (wrapping: order-free, exact).
#[inline(always)]
pub fn gather(
    i: usize,
    forces: &[ContactForce],
    adjacency_start: &[u32],
    adjacency: &[u32],
) -> ([i64; 2], i64) {
    let mut f = [0i64; 2];
    let mut m = 0i64;
    let (s, e) = (adjacency_start[i] as usize, adjacency_start[i + 1] as usize);
    for &entry in &adjacency[s..e] {
        let c = &forces[(entry >> 1) as usize];
        // Branch-free: +force for `b`, -force for `a` (the side bit is unpredictable).
        let is_b = (entry & 1) as i64;
        let sign = 2 * is_b - 1;
        f[0] = f[0].wrapping_add(sign.wrapping_mul(c.force[0]));
        f[1] = f[1].wrapping_add(sign.wrapping_mul(c.force[1]));
        m = m.wrapping_add(c.moment[is_b as usize]);
    }
    (f, m)
}

impl<S: Store> World<S> {
    /// An empty world over `store`.
    pub fn new(store: S, constants: Constants) -> Self {
        World {
            store,
            constants,
            profile: None,
            state: WorldState {
                step: 0,
                particles: 0,
                free: 0,
                upper_frame: 0,
                contacts: 0,
                needs_rebuild: true,
                rebuilds: 0,
                frame: FrameState::default(),
                cracks: CrackTally::default(),
                pending_cracks: 0,
                escaped: 0,
            },
        }
    }

    /// Runs one timestep.
    pub fn step<E: Executor>(&mut self, exec: &E) -> Result<(), Error> {
        let step = self.state.step;
        if self.state.needs_rebuild {
            let mut s = self.store.slices();
            detect::rebuild(
                &mut s,
                &mut self.state,
                &self.constants,
                self.profile.as_ref(),
            )?;
        }
        let k = self.constants;
        let s = self.store.slices();
        let n_contacts = self.state.contacts as usize;
        let n_free = self.state.free as usize;
        let particles: &[Particle] = s.particles;
        let profile = self.profile.as_ref();

        // 2. Contact pass.
        let outcome = exec.map_reduce_zip(
            &mut s.contacts[..n_contacts],
            &mut s.forces[..n_contacts],
            |offset, chunk, forces| {
                let mut out = ContactOutcome::default();
                for (j, (c, f)) in chunk.iter_mut().zip(forces.iter_mut()).enumerate() {
                    match contact_step(c, f, particles, &k, profile) {
                        Ok(true) => out.breaks += 1,
                        Ok(false) => {}
                        Err(Overflow(q)) => {
                            out.error = first_error(out.error, Some(((offset + j) as u32, q)))
                        }
                    }
                }
                out
            },
            |x, y| ContactOutcome {
                breaks: x.breaks + y.breaks,
                error: first_error(x.error, y.error),
            },
            ContactOutcome::default(),
        );
        if let Some((index, quantity)) = outcome.error {
            return Err(Error::Overflow {
                quantity,
                step,
                index,
                at: Site::Contact,
            });
        }

        // 3. Crack events, in contact order.
        if outcome.breaks > 0 {
            crate::protocol::cracks::collect(
                &mut s.contacts[..n_contacts],
                particles,
                s.cracks,
                &mut self.state,
                self.profile.as_ref(),
                k.periodic,
            )?;
        }

        // 4. Particle pass over the free particles.
        let contacts: &[ContactForce] = s.forces;
        let (adj_start, adj): (&[u32], &[u32]) = (s.adjacency_start, s.adjacency);
        let damping = k.damping;
        let containment = k.containment;
        let frame_offset = self.state.frame.offset;
        // Damping reference of the upper block: the frame's shear velocity and its steady
        // (smoothed) climbing rate; see dynamics::integrate.
        let upper_reference = [
            self.state.frame.velocity[0],
            self.state.frame.smoothed_vertical_velocity,
        ];
        let outcome = exec.map_reduce(
            &mut s.particles[..n_free],
            |offset, chunk| {
                let mut out = ParticleOutcome::default();
                for (j, p) in chunk.iter_mut().enumerate() {
                    if p.role == Role::Escaped {
                        continue;
                    }
                    let (f, m) = gather(offset + j, contacts, adj_start, adj);
                    if let Some(c) = containment {
                        if f == [0, 0] && m == 0 && c.escaped(p, frame_offset) {
                            p.role = Role::Escaped;
                            p.vel = [0, 0];
                            p.spin = 0;
                            out.escaped += 1;
                            continue;
                        }
                    }
                    let reference = if p.side == Side::Upper {
                        upper_reference
                    } else {
                        [0, 0]
                    };
                    match crate::dynamics::integrate::advance(p, f, m, damping, reference) {
                        Ok(d2) => out.disp2.push(d2),
                        Err(Overflow(q)) => {
                            out.error = first_error(out.error, Some(((offset + j) as u32, q)))
                        }
                    }
                }
                out
            },
            |x, y| ParticleOutcome {
                disp2: x.disp2.merge(y.disp2),
                escaped: x.escaped + y.escaped,
                error: first_error(x.error, y.error),
            },
            ParticleOutcome::default(),
        );
        if let Some((index, quantity)) = outcome.error {
            return Err(Error::Overflow {
                quantity,
                step,
                index,
                at: Site::Particle,
            });
        }

        // 5. Frame pass.
        let frame_range = n_free..n_free + self.state.upper_frame as usize;
        let frame_disp2 = crate::boundary::shear_box::advance_upper_frame(
            &mut s.particles[..],
            frame_range,
            contacts,
            adj_start,
            adj,
            &mut self.state.frame,
            damping,
        )
        .map_err(|Overflow(quantity)| Error::Overflow {
            quantity,
            step,
            index: 0,
            at: Site::Boundary,
        })?;

        // The upper frame moves as one: it counts once among the displacements (pairs
        // inside it never interact).
        let mut disp2 = outcome.disp2;
        disp2.push(frame_disp2);
        // An escaped particle's contacts go at the next search.
        self.state.escaped += outcome.escaped;
        if disp2.exceeds(k.skin) || outcome.escaped > 0 {
            self.state.needs_rebuild = true;
        }
        self.state.step += 1;
        Ok(())
    }

    /// Runs `n` steps.
    pub fn run<E: Executor>(&mut self, exec: &E, n: u64) -> Result<(), Error> {
        for _ in 0..n {
            self.step(exec)?;
        }
        Ok(())
    }

    /// Hash of the full integer state (particles, contacts, frame, counters).
    pub fn state_hash(&mut self) -> u64 {
        let st = self.state;
        let s = self.store.slices();
        let mut h = StateHasher::default();
        h.u64(st.step);
        h.u32(st.particles);
        h.u32(st.contacts);
        for p in &s.particles[..st.particles as usize] {
            for v in [
                p.pos[0], p.pos[1], p.vel[0], p.vel[1], p.angle, p.spin, p.radius,
            ] {
                h.i64(v);
            }
            h.u8(p.role as u8);
            h.u8(p.side as u8);
        }
        for (c, f) in s.contacts[..st.contacts as usize]
            .iter()
            .zip(s.forces.iter())
        {
            h.u32(c.a);
            h.u32(c.b);
            h.i64(c.shear_force);
            h.i64(f.force[0]);
            h.i64(f.force[1]);
            h.i64(f.moment[0]);
            h.i64(f.moment[1]);
            match c.model {
                Model::Linear => h.u8(0),
                Model::Bonded(b) => {
                    h.u8(1);
                    for v in [
                        b.normal_force,
                        b.shear_force,
                        b.moment,
                        b.tensile_capacity,
                        b.shear_capacity,
                    ] {
                        h.i64(v);
                    }
                    // Only with bond_fatigue on: the base DEM's hashes stay as they were.
                    if !b.fatigue.at_rest() {
                        h.i64(b.fatigue.peak as i64);
                    }
                }
                Model::Joint(j) => {
                    h.u8(2);
                    for v in [j.normal_disp, j.shear_force, j.normal[0], j.normal[1]] {
                        h.i64(v);
                    }
                    // Only with joint_dilation on: the base DEM's hashes stay as they were.
                    if j.dilation != 0 {
                        h.i64(j.dilation);
                    }
                }
            }
        }
        st.frame.hash_into(&mut h);
        h.u64(st.cracks.tensile);
        h.u64(st.cracks.shear);
        h.finish()
    }

    /// Sum over all particles of the contact forces they receive (force units). Newton's
    /// third law makes this exactly zero in the integer state.
    pub fn net_contact_force(&mut self) -> [i64; 2] {
        let n = self.state.particles as usize;
        let s = self.store.slices();
        let mut total = [0i64; 2];
        for i in 0..n {
            let (f, _) = gather(i, s.forces, s.adjacency_start, s.adjacency);
            total[0] = total[0].wrapping_add(f[0]);
            total[1] = total[1].wrapping_add(f[1]);
        }
        total
    }

    /// Bonds still intact.
    pub fn intact_bonds(&mut self) -> u32 {
        let n = self.state.contacts as usize;
        let s = self.store.slices();
        s.contacts[..n].iter().filter(|c| c.is_bonded()).count() as u32
    }

    /// Contacts currently of the smooth-joint kind.
    pub fn joint_contacts(&mut self) -> u32 {
        let n = self.state.contacts as usize;
        let s = self.store.slices();
        s.contacts[..n]
            .iter()
            .filter(|c| matches!(c.model, Model::Joint(_)))
            .count() as u32
    }

    /// Moves the crack events out of the buffer, in order.
    pub fn drain_cracks(&mut self, mut sink: impl FnMut(&CrackEvent)) {
        let n = self.state.pending_cracks as usize;
        let s = self.store.slices();
        for e in &s.cracks[..n] {
            sink(e);
        }
        self.state.pending_cracks = 0;
    }
}

/// Bytes of storage per particle for a given contacts-per-particle ratio.
pub fn memory_per_particle(contacts_per_particle: f64) -> f64 {
    let particle = core::mem::size_of::<Particle>() + 3 * core::mem::size_of::<u32>();
    let contact = 2 * core::mem::size_of::<Contact>()
        + core::mem::size_of::<ContactForce>()
        + 2 * core::mem::size_of::<u32>();
    particle as f64 + contacts_per_particle * contact as f64
}

#[cfg(test)]
mod tests {
    use super::Largest2;

    #[test]
    fn largest_two_in_any_merge_order() {
        let values = [9u128, 1, 25, 4, 25, 16, 0];
        let mut all = Largest2::default();
        values.iter().for_each(|&v| all.push(v));
        assert_eq!(
            all,
            Largest2 {
                first: 25,
                second: 25
            }
        );
        let (mut a, mut b) = (Largest2::default(), Largest2::default());
        values[..3].iter().for_each(|&v| a.push(v));
        values[3..].iter().for_each(|&v| b.push(v));
        assert_eq!(a.merge(b), all);
        assert_eq!(b.merge(a), all);
    }

    #[test]
    fn verlet_criterion_adds_rounded_up_roots() {
        // sqrt(16) + sqrt(9) = 7: not more than a skin of 7, more than 6.
        let d = Largest2 {
            first: 16,
            second: 9,
        };
        assert!(!d.exceeds(7));
        assert!(d.exceeds(6));
        // sqrt(10) rounds up to 4: 4 + 3 > 6.
        let d = Largest2 {
            first: 10,
            second: 9,
        };
        assert!(d.exceeds(6));
        assert!(!d.exceeds(7));
        assert!(
            !Largest2::default().exceeds(-1),
            "negative skin is treated as 0"
        );
    }
}

//! One timestep: the only module that imports all the others. A step reads top to
//! bottom:
//!
//! 1. [`crate::contact::detect::rebuild`] when the two largest displacements since the last
//!    neighbour search add up to more than the skin (cell grid, O(N), contacts kept sorted
//!    by `(a, b)`);
//! 2. the **contact pass**: every contact computes its force from the particle state
//!    ([`crate::contact::kernel::contact_step`]), in parallel chunks;
//!    then, with `joint_wear`, the discs the sliding joint wore lose strength
//!    ([`crate::contact::joint_wear`]);
//! 3. bond breaks of the step become crack events, in contact order ([`cracks`]);
//! 4. the **particle pass**: every free particle gathers its contact forces and is
//!    integrated ([`crate::dynamics::integrate`]), in parallel chunks;
//! 5. the **frame pass**: the rigid upper frame gathers its reaction, the CNL load
//!    sets its vertical motion ([`crate::boundary::cnl_servo`]), the shear velocity its
//!    horizontal one.

pub mod cracks;

use crate::contact::{detect, detect::Largest2, joint_wear, kernel, ContactForce, Model};
use crate::dynamics::gather;
use crate::error::{Error, Site};
use crate::exec::Executor;
use crate::particle::{Particle, Role, Side};
use crate::store::Store;
use crate::units::{Overflow, Quantity};
use crate::world::World;

/// Result of a contact-pass chunk: bonds broken and the first overflow (by index).
#[derive(Clone, Copy, Debug, Default)]
struct ContactOutcome {
    breaks: u32,
    /// Frictional work of the smooth joint (energy units): a saturating sum of
    /// non-negative terms, the same in any order.
    joint_work: u64,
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

impl<S: Store> World<S> {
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
        let wear: &mut [u64] = s.wear;
        let profile = self.profile.as_ref();

        // 2. Contact pass.
        let wear_seen: &[u64] = wear;
        let outcome = exec.map_reduce_zip(
            &mut s.contacts[..n_contacts],
            &mut s.forces[..n_contacts],
            |offset, chunk, forces| {
                let mut out = ContactOutcome::default();
                for (j, (c, f)) in chunk.iter_mut().zip(forces.iter_mut()).enumerate() {
                    match kernel::contact_step(c, f, particles, wear_seen, &k, profile) {
                        Ok(o) => {
                            out.breaks += o.broke as u32;
                            out.joint_work = out.joint_work.saturating_add(o.joint_work);
                        }
                        Err(Overflow(q)) => {
                            out.error = first_error(out.error, Some(((offset + j) as u32, q)))
                        }
                    }
                }
                out
            },
            |x, y| ContactOutcome {
                breaks: x.breaks + y.breaks,
                joint_work: x.joint_work.saturating_add(y.joint_work),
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

        self.state.joint_work = self.state.joint_work.saturating_add(outcome.joint_work);
        // 2b. Wear of the discs the joint's sliding contacts wore this step, in contact
        // order (integer sums: any order would do).
        if k.wear.is_on() && outcome.joint_work > 0 {
            for c in s.contacts[..n_contacts].iter() {
                if let Model::Joint(j) = &c.model {
                    if j.work > 0 {
                        for i in [c.a as usize, c.b as usize] {
                            let more = k.wear.damage_of(j.work, particles[i].radius);
                            wear[i] = joint_wear::accumulate(wear[i], more);
                        }
                    }
                }
            }
        }

        // 3. Crack events, in contact order.
        if outcome.breaks > 0 {
            cracks::collect(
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
        // (smoothed) climbing rate; see dynamics::integrate. PFC's damping: none.
        let upper_reference = if k.damping_absolute {
            [0, 0]
        } else {
            [
                self.state.frame.velocity[0],
                self.state.frame.smoothed_vertical_velocity,
            ]
        };
        let outcome = exec.map_reduce(
            &mut s.particles[..n_free],
            |offset, chunk| {
                let mut out = ParticleOutcome::default();
                for (j, p) in chunk.iter_mut().enumerate() {
                    if p.role == Role::Escaped {
                        continue;
                    }
                    let (f, m) = gather::gather(offset + j, contacts, adj_start, adj);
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
}

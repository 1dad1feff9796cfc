//! A [`Store`] in fixed-size arrays, for firmware and tests (no allocation).
//!
//! Capacities are const generics: `P` particles, `C` contacts, `G` grid cells, `K` crack
//! events between drains. Place large stores in a `static` (firmware) or on the heap (host
//! code uses its own `Vec`-backed store).

use crate::contact::{Contact, ContactForce, Model};
use crate::protocol::cracks::CrackEvent;
use crate::world::{Particle, Slices, Store};

/// Storage in arrays.
pub struct ArrayStore<const P: usize, const C: usize, const G: usize, const K: usize> {
    pub particles: [Particle; P],
    pub contacts: [Contact; C],
    pub scratch: [Contact; C],
    pub forces: [ContactForce; C],
    pub cell_start: [u32; G],
    pub cell_items: [u32; P],
    pub adjacency_start: [u32; P],
    pub adjacency: [[u32; 2]; C],
    pub cracks: [CrackEvent; K],
}

impl<const P: usize, const C: usize, const G: usize, const K: usize> ArrayStore<P, C, G, K> {
    pub fn new() -> Self {
        let c = Contact::new(0, 0, Model::Linear);
        ArrayStore {
            particles: [Particle::at([0, 0], 0); P],
            contacts: [c; C],
            scratch: [c; C],
            forces: [ContactForce {
                force: [0; 2],
                moment: [0; 2],
            }; C],
            cell_start: [0; G],
            cell_items: [0; P],
            adjacency_start: [0; P],
            adjacency: [[0; 2]; C],
            cracks: [CrackEvent::default(); K],
        }
    }
}

impl<const P: usize, const C: usize, const G: usize, const K: usize> Default
    for ArrayStore<P, C, G, K>
{
    fn default() -> Self {
        Self::new()
    }
}

impl<const P: usize, const C: usize, const G: usize, const K: usize> Store
    for ArrayStore<P, C, G, K>
{
    fn slices(&mut self) -> Slices<'_> {
        // adjacency_start needs P + 1 entries: the last particle slot is given up for it.
        let n = P.saturating_sub(1);
        Slices {
            particles: &mut self.particles[..n],
            contacts: &mut self.contacts,
            scratch: &mut self.scratch,
            forces: &mut self.forces,
            cell_start: &mut self.cell_start,
            cell_items: &mut self.cell_items,
            adjacency_start: &mut self.adjacency_start,
            adjacency: self.adjacency.as_flattened_mut(),
            cracks: &mut self.cracks,
        }
    }
}

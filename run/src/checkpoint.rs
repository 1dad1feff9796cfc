//! Checkpoints of a direct or cyclic test: the whole simulation state, to resume bit for
//! bit.
//!
//! File layout (little-endian): magic `RJCKPT01`, format version (u32), payload length
//! (u64), the payload (postcard encoding of [`Checkpoint`]), then an FNV-1a checksum (u64)
//! of every preceding byte. A file is refused, with the reason, when its magic, version,
//! length or checksum does not match, when the payload does not decode, when its counts
//! disagree with each other, or when the restored world does not hash to the state hash
//! stored with it.
//!
//! What is saved: parameters, the test (direct or cyclic: its protocol's state machine and
//! the curve, cycles and cracks so far), the world's constants and
//! counters, particles, contacts, their last forces (part of the hashed state), the discs'
//! wear damage and the contact adjacency (what the next step reads). Not saved, because the next neighbour
//! search rewrites them before reading: the cell grid and the merge scratch. The joint profile is
//! rebuilt from the parameters (it is a pure function of them).

use crate::error::CheckpointError;
use crate::files::write_atomic;
use crate::shear_test::ShearTest;
use crate::specimen::Specimen;
use crate::store::VecStore;
use rockjoint_core::contact::{Contact, ContactForce};
use rockjoint_core::geometry::JointProfile;
use rockjoint_core::params::RunParams;
use rockjoint_core::particle::Particle;
use rockjoint_core::specimen::assembly::{grid_cells, AssemblyReport};
use rockjoint_core::specimen::packing::PackingReport;
use rockjoint_core::state_hash::StateHasher;
use rockjoint_core::store::Store;
use rockjoint_core::world::{Constants, World, WorldState};
use std::path::Path;

const MAGIC: &[u8; 8] = b"RJCKPT01";
/// Bump when [`Checkpoint`] or anything in it changes shape (2: micro-effect constants,
/// joint dilation state; 3: the bonds' fatigue cycle counters; 4: the bond moment factor in
/// the parameters; 5: direct shear tests as well as cyclic ones; 6: `specimen.intact`;
/// 7: `material.joint_contact_moment`; 8: the loads of each crack event; 9:
/// `loading.reversal` and the cyclic protocol's approach flag; 10: the joint's frictional
/// work, `material.joint_installed_only` and `material.damping_absolute`; 11: the discs'
/// wear damage and `effects.joint_wear`; 12: the bonds' strengths when a cycle began, for
/// the cycle jump with `bond_fatigue`, and the linear contacts' rolling moment with
/// `effects.rolling_resistance`; 13: a graded specimen's band, `specimen.band_*`, and
/// `loading.graded_density_scaling`).
pub const FORMAT_VERSION: u32 = 13;
const HEADER_BYTES: usize = 8 + 4 + 8;
/// Versions count up from 1 by one per format change: a larger value is no version.
const MAX_FORMAT_VERSION: u32 = 0xFFFF;

/// Everything a resumed run needs.
#[derive(serde::Serialize, serde::Deserialize)]
pub struct Checkpoint {
    pub params: RunParams,
    pub resolution: String,
    pub test: ShearTest,
    pub constants: Constants,
    pub state: WorldState,
    pub particles: Vec<Particle>,
    pub contacts: Vec<Contact>,
    pub forces: Vec<ContactForce>,
    pub adjacency_start: Vec<u32>,
    pub adjacency: Vec<u32>,
    /// Per particle, its wear damage (`joint_wear`; all 0 without it).
    pub wear: Vec<u64>,
    pub packing: PackingReport,
    pub assembly: AssemblyReport,
    pub packing_cached: bool,
    /// [`World::state_hash`] when saved: the restored world must hash to it.
    pub state_hash: u64,
}

fn checksum(bytes: &[u8]) -> u64 {
    let mut h = StateHasher::default();
    h.bytes(bytes);
    h.finish()
}

impl Checkpoint {
    /// Captures a specimen and the test on it.
    pub fn capture(
        spec: &mut Specimen,
        params: &RunParams,
        resolution: &str,
        test: ShearTest,
    ) -> Checkpoint {
        let state = spec.world.state;
        let state_hash = spec.world.state_hash();
        let (n, c) = (state.particles as usize, state.contacts as usize);
        let s = spec.world.store.slices();
        Checkpoint {
            params: *params,
            resolution: resolution.to_string(),
            test,
            constants: spec.world.constants,
            state,
            particles: s.particles[..n].to_vec(),
            contacts: s.contacts[..c].to_vec(),
            forces: s.forces[..c].to_vec(),
            adjacency_start: s.adjacency_start[..n + 1].to_vec(),
            adjacency: s.adjacency[..s.adjacency_start[n] as usize].to_vec(),
            wear: s.wear[..n].to_vec(),
            packing: spec.packing,
            assembly: spec.assembly,
            packing_cached: spec.cached,
            state_hash,
        }
    }

    /// The file bytes.
    pub fn encode(&self) -> Result<Vec<u8>, CheckpointError> {
        let payload = postcard::to_allocvec(self).map_err(CheckpointError::Encode)?;
        let mut out = Vec::with_capacity(HEADER_BYTES + payload.len() + 8);
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        out.extend_from_slice(&payload);
        let sum = checksum(&out);
        out.extend_from_slice(&sum.to_le_bytes());
        Ok(out)
    }

    /// Parses file bytes; every refusal says why.
    pub fn decode(bytes: &[u8]) -> Result<Checkpoint, CheckpointError> {
        if bytes.len() < HEADER_BYTES + 8 || &bytes[..8] != MAGIC {
            return Err(CheckpointError::NotACheckpoint);
        }
        let word = |at: usize, n: usize| -> u64 {
            let mut b = [0u8; 8];
            b[..n].copy_from_slice(&bytes[at..at + n]);
            u64::from_le_bytes(b)
        };
        let version = word(8, 4) as u32;
        if version == 0 || version > MAX_FORMAT_VERSION {
            return Err(CheckpointError::Header(version));
        }
        if version != FORMAT_VERSION {
            return Err(CheckpointError::Version {
                found: version,
                reads: FORMAT_VERSION,
            });
        }
        let len = word(12, 8);
        let expected = (HEADER_BYTES as u64)
            .checked_add(len)
            .and_then(|x| x.checked_add(8));
        if expected != Some(bytes.len() as u64) {
            return Err(CheckpointError::Length {
                announced: len,
                actual: bytes.len(),
            });
        }
        let body_end = bytes.len() - 8;
        if checksum(&bytes[..body_end]) != word(body_end, 8) {
            return Err(CheckpointError::Checksum);
        }
        let ck: Checkpoint = postcard::from_bytes(&bytes[HEADER_BYTES..body_end])
            .map_err(CheckpointError::Payload)?;
        ck.check_counts()?;
        Ok(ck)
    }

    fn check_counts(&self) -> Result<(), CheckpointError> {
        let n = self.particles.len();
        let ok = n == self.state.particles as usize
            && self.contacts.len() == self.state.contacts as usize
            && self.forces.len() == self.contacts.len()
            && self.wear.len() == n
            && self.adjacency_start.len() == n + 1
            && self.adjacency_start.windows(2).all(|w| w[0] <= w[1])
            && self.adjacency_start.last().map(|&e| e as usize) == Some(self.adjacency.len())
            && self
                .adjacency
                .iter()
                .all(|&e| ((e >> 1) as usize) < self.contacts.len())
            && self
                .contacts
                .iter()
                .all(|c| c.a < c.b && (c.b as usize) < n);
        if !ok {
            return Err(CheckpointError::Counts);
        }
        self.params.validate().map_err(CheckpointError::Params)?;
        if let ShearTest::Cyclic { spec, .. } = &self.test {
            spec.validate().map_err(CheckpointError::CyclicSpec)?;
        }
        Ok(())
    }

    /// Rebuilds the specimen; checks that it hashes to the saved state.
    pub fn restore(&self) -> Result<Specimen, CheckpointError> {
        let p = &self.params;
        let n = self.particles.len();
        let capacity = rockjoint_core::specimen::packing::particle_count(p) + 1;
        if n > capacity {
            return Err(CheckpointError::TooManyParticles {
                particles: n,
                capacity,
            });
        }
        let mut store = VecStore::new(capacity, grid_cells(p));
        if self.contacts.len() > store.contact_capacity() {
            return Err(CheckpointError::TooManyContacts);
        }
        {
            let s = store.slices();
            s.particles[..n].copy_from_slice(&self.particles);
            s.contacts[..self.contacts.len()].copy_from_slice(&self.contacts);
            s.forces[..self.forces.len()].copy_from_slice(&self.forces);
            s.adjacency_start[..n + 1].copy_from_slice(&self.adjacency_start);
            s.adjacency[..self.adjacency.len()].copy_from_slice(&self.adjacency);
            s.wear[..n].copy_from_slice(&self.wear);
        }
        let store_bytes = store.bytes();
        let mut world = World::new(store, self.constants);
        world.state = self.state;
        world.profile = if p.specimen.has_smooth_joint() {
            Some(JointProfile::new(&p.specimen).map_err(CheckpointError::Profile)?)
        } else {
            None
        };
        let hash = world.state_hash();
        if hash != self.state_hash {
            return Err(CheckpointError::StateHash {
                restored: hash,
                saved: self.state_hash,
            });
        }
        Ok(Specimen {
            world,
            packing: self.packing,
            assembly: self.assembly,
            cached: self.packing_cached,
            store_bytes,
            warnings: vec![],
        })
    }

    /// Writes the checkpoint atomically.
    pub fn save(&self, path: &Path) -> Result<(), CheckpointError> {
        write_atomic(path, &self.encode()?).map_err(|error| CheckpointError::Write {
            path: path.to_path_buf(),
            error,
        })
    }

    /// Reads a checkpoint file.
    pub fn load(path: &Path) -> Result<Checkpoint, CheckpointError> {
        let bytes = std::fs::read(path).map_err(|error| CheckpointError::Read {
            path: path.to_path_buf(),
            error,
        })?;
        Checkpoint::decode(&bytes).map_err(|reason| CheckpointError::File {
            path: path.to_path_buf(),
            reason: Box::new(reason),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A header announcing `len` payload bytes, the payload, then the checksum (`sum`, or
    /// the right one).
    fn framed(version: u32, payload: &[u8], sum: Option<u64>) -> Vec<u8> {
        let mut b = MAGIC.to_vec();
        b.extend_from_slice(&version.to_le_bytes());
        b.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        b.extend_from_slice(payload);
        let s = sum.unwrap_or_else(|| checksum(&b));
        b.extend_from_slice(&s.to_le_bytes());
        b
    }

    fn refusal(bytes: &[u8]) -> CheckpointError {
        match Checkpoint::decode(bytes) {
            Ok(_) => panic!("decoded {} bytes of junk", bytes.len()),
            Err(e) => e,
        }
    }

    #[test]
    fn each_refusal_says_what_is_wrong() {
        assert!(matches!(
            refusal(b"not a checkpoint at all, really"),
            CheckpointError::NotACheckpoint
        ));
        let junk = b"RJCKPT01 but not really a checkpoint";
        assert!(matches!(refusal(junk), CheckpointError::Header(_)));
        let older = framed(FORMAT_VERSION - 1, &[1, 2, 3], None);
        let e = refusal(&older);
        assert!(e.is_version() && !e.is_corrupt(), "{e}");
        let mut short = framed(FORMAT_VERSION, &[1, 2, 3], None);
        short.pop();
        assert!(matches!(
            refusal(&short),
            CheckpointError::Length { announced: 3, .. }
        ));
        let flipped = framed(FORMAT_VERSION, &[1, 2, 3], Some(7));
        let e = refusal(&flipped);
        assert!(
            matches!(e, CheckpointError::Checksum) && e.is_corrupt(),
            "{e}"
        );
        let garbage = framed(FORMAT_VERSION, &[0xff; 16], None);
        let e = refusal(&garbage);
        assert!(
            matches!(e, CheckpointError::Payload(_)) && e.is_corrupt(),
            "{e}"
        );
        assert!(
            e.to_string()
                .starts_with("corrupt: the payload does not decode"),
            "{e}"
        );
    }
}

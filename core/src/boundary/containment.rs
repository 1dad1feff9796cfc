//! Containment: particles thrown out of the shear box leave the test.
//!
//! A laboratory shear box is closed except for the gap at the joint; fragments that squeeze
//! out through that gap fall away and take no further part in the test. In the model such
//! a fragment, once free of every contact, would fly on at constant velocity forever (local
//! damping acts on force, and it has none) and, moving more than half the Verlet skin every
//! few steps, would force a neighbour search every few steps for the rest of the run
//! (measured: 83,546 searches in 452,885 steps of the default `shear` run, two thirds of
//! its time).
//!
//! Rule: a free particle **escapes** when its centre is more than `margin` outside the box
//! `[0, W] x [0, H]`, the box widened by the upper frame's current displacement (the upper
//! block travels with it), and it receives no contact force. An escaped particle stops
//! (velocity and spin zero), gets [`Role::Escaped`](crate::particle::Role) and loses its
//! contacts at the next neighbour search; bonds to it are dropped without a crack event
//! (the fragment broke off earlier, with its cracks counted then). `margin = 4 R_max`, two
//! frame layers, so particles bulging out at the joint gap while still in contact are never
//! taken.

use crate::particle::Particle;

/// The box particles must stay near (length units).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Containment {
    pub width: i64,
    pub height: i64,
    pub margin: i64,
}

impl Containment {
    /// True when `p`, which receives no contact force, has left the box widened by the
    /// upper frame's displacement `frame_offset`.
    #[inline(always)]
    pub fn escaped(&self, p: &Particle, frame_offset: [i64; 2]) -> bool {
        let [x, y] = p.pos;
        let x_lo = frame_offset[0].min(0) - self.margin;
        let x_hi = self.width + frame_offset[0].max(0) + self.margin;
        let y_lo = frame_offset[1].min(0) - self.margin;
        let y_hi = self.height + frame_offset[1].max(0) + self.margin;
        x < x_lo || x > x_hi || y < y_lo || y > y_hi
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_box_moves_with_the_upper_frame() {
        let c = Containment {
            width: 100,
            height: 50,
            margin: 10,
        };
        let at = |x, y| Particle::at([x, y], 1);
        assert!(!c.escaped(&at(-10, 25), [0, 0]));
        assert!(c.escaped(&at(-11, 25), [0, 0]));
        assert!(c.escaped(&at(111, 25), [0, 0]));
        assert!(
            !c.escaped(&at(111, 25), [5, 0]),
            "upper block moved right by 5"
        );
        assert!(c.escaped(&at(50, 61), [0, 0]));
        assert!(!c.escaped(&at(50, 61), [0, 2]), "dilation lifts the top");
        assert!(c.escaped(&at(50, -11), [0, 0]));
    }
}

//! A disc of the bonded-particle model: plain data in the integer units of
//! [`crate::units`], with what it belongs to in the shear box ([`Role`]) and which block
//! ([`Side`]).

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

//! What a particle receives from its contacts: the sum of their forces and moments,
//! through the contact adjacency. Wrapping integer sums: exact and order-free, so any
//! thread count gathers the same bits.

use crate::contact::ContactForce;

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

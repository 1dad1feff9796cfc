//! Integer vectors between disc centres: the separation (minimum image in a periodic box)
//! and its unit vector.

use crate::units::UNIT_ONE;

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

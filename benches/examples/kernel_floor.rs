//! How lean can the bonded contact get under the fixed-point contract? A measuring tool for
//! kernel design decisions, not a second kernel: the product's kernel is
//! `rockjoint_core::contact::kernel`.
//!
//! On the intact bonds of the loaded 30 deg / 2 MPa bench specimen it runs
//! - the product's kernel (`contact_step` on every contact record),
//! - `lean`: the bonded-contact law re-written as one flat loop over compact records
//!   (bond record, 48-byte kinematic particle record, no enum, no per-quantity errors: a
//!   contact outside the range gate or overflowing only counts as "slow"), with the same
//!   arithmetic, checked bit for bit against the kernel (the run fails on a difference),
//! - `cost_if_products_fit_i64`: the same loop with every product but the distance's in
//!   64 bits. Its values are wrong wherever a product exceeds 2^63 (most of them, see the
//!   magnitudes it prints); it measures what the 128-bit products cost, the floor a
//!   contract whose hot products fit 64 bits could reach.
//!
//! and prints the log2 magnitudes (median, 99th percentile, max) of every factor and
//! product of the law. Count instructions per bond with callgrind, one variant at a time:
//! `valgrind --tool=callgrind --collect-atstart=no --toggle-collect='kernel_floor::measured_*'
//! target/release/examples/kernel_floor paper 10`, then `callgrind_annotate --inclusive=yes`
//! (divide each `measured_*` by 10 x the bond or contact count). Arguments: resolution
//! (`coarse`, `medium`, `paper`), repetitions.

use rockjoint_benches::loaded_specimen;
use rockjoint_core::contact::{kernel, Contact, ContactForce, Model};
use rockjoint_core::params::Resolution;
use rockjoint_core::particle::Particle;
use rockjoint_core::store::Store;
use rockjoint_core::units::distance_and_reciprocal;
use rockjoint_core::world::Constants;
use rockjoint_run::exec::Rayon;
use std::collections::BTreeMap;

/// A bond and its linear contact, in one record.
#[derive(Clone, Copy, Debug)]
struct Bond {
    a: u32,
    b: u32,
    kn: i64,
    ks: i64,
    kr: i64,
    tensile_capacity: i64,
    shear_capacity: i64,
    moment_to_force: i64,
    normal_force: i64,
    shear_force: i64,
    moment: i64,
    linear_shear_force: i64,
    reciprocal_distance: u64,
}

/// What the contact pass reads of a particle.
#[derive(Clone, Copy, Debug)]
struct Kin {
    pos: [i64; 2],
    vel: [i64; 2],
    spin: i64,
    radius: i64,
}

/// The products of the law, formed in 128 bits (`Exact`) or 64 (`Wide64`).
trait Products {
    /// `(a b) >> shift`.
    fn mul_shift(a: i64, b: i64, shift: u32) -> i64;
    /// `(a b + c d) >> shift`.
    fn dot2(a: i64, b: i64, c: i64, d: i64, shift: u32) -> i128;
}
struct Exact;
struct Wide64;
impl Products for Exact {
    #[inline(always)]
    fn mul_shift(a: i64, b: i64, shift: u32) -> i64 {
        ((a as i128 * b as i128) >> shift) as i64
    }
    #[inline(always)]
    fn dot2(a: i64, b: i64, c: i64, d: i64, shift: u32) -> i128 {
        (a as i128 * b as i128 + c as i128 * d as i128) >> shift
    }
}
impl Products for Wide64 {
    #[inline(always)]
    fn mul_shift(a: i64, b: i64, shift: u32) -> i64 {
        a.wrapping_mul(b) >> shift
    }
    #[inline(always)]
    fn dot2(a: i64, b: i64, c: i64, d: i64, shift: u32) -> i128 {
        (a.wrapping_mul(b).wrapping_add(c.wrapping_mul(d)) >> shift) as i128
    }
}

/// `|x| < 2^56` (the kernel's CONTACT_LIMIT).
#[inline(always)]
fn outside_limit(x: i128) -> bool {
    (x + (1 << 56) - 1) as u128 > (1u128 << 57) - 2
}

/// The bonded law over `bonds` (the kernel's arithmetic for an intact bond inside the range
/// gate, fatigue off); returns the number that would take the slow path.
#[inline(always)]
fn bonded_pass<P: Products>(
    p: &[Kin],
    bonds: &mut [Bond],
    out: &mut [ContactForce],
    k: &Constants,
) -> u32 {
    let (kn_l, ks_l, mu) = (
        k.linear.normal_stiffness,
        k.linear.shear_stiffness,
        k.linear.friction,
    );
    let mut slow = 0;
    let out = &mut out[..bonds.len()];
    for (c, o) in bonds.iter_mut().zip(out.iter_mut()) {
        let (pa, pb) = (&p[c.a as usize], &p[c.b as usize]);
        let d = [
            pb.pos[0].wrapping_sub(pa.pos[0]),
            pb.pos[1].wrapping_sub(pa.pos[1]),
        ];
        let rv = [
            pb.vel[0].wrapping_sub(pa.vel[0]),
            pb.vel[1].wrapping_sub(pa.vel[1]),
        ];
        let dist2 = (d[0] as i128 * d[0] as i128 + d[1] as i128 * d[1] as i128) as u128;
        let (dist, recip) = distance_and_reciprocal(dist2, c.reciprocal_distance);
        let gate = ((rv[0].unsigned_abs() | rv[1].unsigned_abs()) >> 50)
            | ((pa.spin.unsigned_abs() | pb.spin.unsigned_abs()) >> 44)
            | ((pa.radius | pb.radius) as u64 >> 50)
            | ((c.kn | c.ks | c.kr | kn_l | ks_l) as u64 >> 40);
        if gate != 0 || recip == 0 {
            slow += 1;
            continue;
        }
        let normal = [
            P::mul_shift(d[0], recip as i64, 62),
            P::mul_shift(d[1], recip as i64, 62),
        ];
        let t = [-normal[1], normal[0]];
        let overlap = pa.radius + pb.radius - dist as i64;
        let roll = P::mul_shift(pa.spin, pa.radius, 48) + P::mul_shift(pb.spin, pb.radius, 48);
        let d_normal = -(P::dot2(rv[0], normal[0], rv[1], normal[1], 30) as i64);
        let d_shear = P::dot2(rv[0], t[0], rv[1], t[1], 30) as i64 - roll;
        let d_rotation = pb.spin - pa.spin;
        let (fn_b, o1) = c
            .normal_force
            .overflowing_add(P::mul_shift(c.kn, d_normal, 32));
        let (fs_b, o2) = c
            .shear_force
            .overflowing_sub(P::mul_shift(c.ks, d_shear, 32));
        let (m_b, o3) = c.moment.overflowing_sub(P::mul_shift(c.kr, d_rotation, 24));
        let bending = P::mul_shift(m_b.unsigned_abs() as i64, c.moment_to_force, 32) as i128;
        let broke = bending - fn_b as i128 >= c.tensile_capacity as i128
            || fs_b.unsigned_abs() >= c.shear_capacity as u64;
        let (fn_l, fs_l, o4) = if overlap <= 0 {
            (0, 0, false)
        } else {
            let f_n = P::mul_shift(kn_l, overlap, 32);
            let (trial, o) = c
                .linear_shear_force
                .overflowing_sub(P::mul_shift(ks_l, d_shear, 32));
            let limit = P::mul_shift(f_n.max(0), mu, 16);
            (f_n, trial.max(-limit).min(limit), o)
        };
        let (f_n, o5) = fn_l.overflowing_add(fn_b);
        let (f_s, o6) = fs_l.overflowing_add(fs_b);
        if broke || o1 | o2 | o3 | o4 | o5 | o6 {
            slow += 1;
            continue;
        }
        let fx = P::dot2(f_n, normal[0], f_s, t[0], 30);
        let fy = P::dot2(f_n, normal[1], f_s, t[1], 30);
        let m_a = P::mul_shift(-pa.radius, f_s, 40) as i128 - m_b as i128;
        let m_bb = P::mul_shift(-pb.radius, f_s, 40) as i128 + m_b as i128;
        if outside_limit(fx) | outside_limit(fy) | outside_limit(m_a) | outside_limit(m_bb) {
            slow += 1;
            continue;
        }
        c.normal_force = fn_b;
        c.shear_force = fs_b;
        c.moment = m_b;
        c.linear_shear_force = fs_l;
        c.reciprocal_distance = recip;
        *o = ContactForce {
            force: [fx as i64, fy as i64],
            moment: [m_a as i64, m_bb as i64],
        };
    }
    slow
}

#[inline(never)]
fn measured_kernel(
    contacts: &mut [Contact],
    forces: &mut [ContactForce],
    particles: &[Particle],
    k: &Constants,
    reps: usize,
) {
    for _ in 0..reps {
        for (c, f) in contacts.iter_mut().zip(forces.iter_mut()) {
            let _ = std::hint::black_box(kernel::contact_step(c, f, particles, &[], k, None));
        }
    }
}

#[inline(never)]
fn measured_lean(p: &[Kin], b: &mut [Bond], out: &mut [ContactForce], k: &Constants, n: usize) {
    for _ in 0..n {
        std::hint::black_box(bonded_pass::<Exact>(p, b, out, k));
    }
}

#[inline(never)]
fn measured_cost_if_products_fit_i64(
    p: &[Kin],
    b: &mut [Bond],
    out: &mut [ContactForce],
    k: &Constants,
    n: usize,
) {
    for _ in 0..n {
        std::hint::black_box(bonded_pass::<Wide64>(p, b, out, k));
    }
}

/// log2 of |x| (bits).
fn bits(x: i128) -> u32 {
    128 - x.unsigned_abs().leading_zeros()
}

fn magnitudes(p: &[Kin], bonds: &[Bond]) {
    let mut h: BTreeMap<&str, Vec<u32>> = BTreeMap::new();
    for c in bonds {
        let (pa, pb) = (&p[c.a as usize], &p[c.b as usize]);
        let d = [pb.pos[0] - pa.pos[0], pb.pos[1] - pa.pos[1]];
        let rv = [pb.vel[0] - pa.vel[0], pb.vel[1] - pa.vel[1]];
        let dist2 = (d[0] as i128 * d[0] as i128 + d[1] as i128 * d[1] as i128) as u128;
        let (_, recip) = distance_and_reciprocal(dist2, c.reciprocal_distance);
        let n0 = Exact::mul_shift(d[0], recip as i64, 62);
        let dn = Exact::dot2(
            rv[0],
            n0,
            rv[1],
            Exact::mul_shift(d[1], recip as i64, 62),
            30,
        );
        let dr = pb.spin - pa.spin;
        let mut put = |name: &'static str, v: i128| h.entry(name).or_default().push(bits(v));
        put(
            "separation d",
            d[0].unsigned_abs().max(d[1].unsigned_abs()) as i128,
        );
        put("reciprocal 2^92/d", recip as i128);
        put("d * reciprocal", d[0] as i128 * recip as i128);
        put(
            "relative velocity",
            rv[0].unsigned_abs().max(rv[1].unsigned_abs()) as i128,
        );
        put("spin", pa.spin as i128);
        put("radius", pa.radius as i128);
        put("spin * radius", pa.spin as i128 * pa.radius as i128);
        put("du_n", dn);
        put("dtheta", dr as i128);
        put("k_n du_n", c.kn as i128 * dn);
        put("k_r dtheta", c.kr as i128 * dr as i128);
        put("bond F_n", c.normal_force as i128);
        put("bond F_s", c.shear_force as i128);
        put("bond M", c.moment as i128);
        put("F_n * n", c.normal_force as i128 * n0 as i128);
        put("R * F_s", pa.radius as i128 * c.shear_force as i128);
        put(
            "|M| * moment_to_force",
            c.moment as i128 * c.moment_to_force as i128,
        );
    }
    println!("log2 magnitudes over the bonds (median, p99, max):");
    for (name, mut v) in h {
        v.sort_unstable();
        let n = v.len();
        println!(
            "  {name:>22}: {:>3} {:>3} {:>3}",
            v[n / 2],
            v[n * 99 / 100],
            v[n - 1]
        );
    }
}

fn main() {
    let resolution = match std::env::args().nth(1).as_deref() {
        Some("coarse") => Resolution::Coarse,
        Some("medium") => Resolution::Medium,
        None | Some("paper") => Resolution::Paper,
        Some(other) => panic!("unknown resolution {other}"),
    };
    let reps: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(10);
    let exec = Rayon::new(1).expect("pool");
    let (mut spec, _) = loaded_specimen(resolution, &exec);
    let world = &mut spec.world;
    let k = world.constants;
    let (n_particles, n_contacts) = (
        world.state.particles as usize,
        world.state.contacts as usize,
    );
    let s = world.store.slices();
    let particles = &s.particles[..n_particles];
    let kin: Vec<Kin> = particles
        .iter()
        .map(|q| Kin {
            pos: q.pos,
            vel: q.vel,
            spin: q.spin,
            radius: q.radius,
        })
        .collect();
    let mut index = Vec::new();
    let mut bonds = Vec::new();
    for (j, c) in s.contacts[..n_contacts].iter().enumerate() {
        if let Model::Bonded(b) = c.model {
            index.push(j);
            bonds.push(Bond {
                a: c.a,
                b: c.b,
                kn: b.normal_stiffness,
                ks: b.shear_stiffness,
                kr: b.rotational_stiffness,
                tensile_capacity: b.tensile_capacity,
                shear_capacity: b.shear_capacity,
                moment_to_force: b.moment_to_force,
                normal_force: b.normal_force,
                shear_force: b.shear_force,
                moment: b.moment,
                linear_shear_force: c.shear_force,
                reciprocal_distance: c.reciprocal_distance,
            });
        }
    }
    assert!(!k.fatigue.is_on(), "the lean law has no bond fatigue");
    magnitudes(&kin, &bonds);

    // One step of both from the same state, compared.
    let mut contacts = s.contacts[..n_contacts].to_vec();
    let mut forces = vec![ContactForce::default(); n_contacts];
    for (c, f) in contacts.iter_mut().zip(forces.iter_mut()) {
        kernel::contact_step(c, f, particles, &[], &k, None).expect("kernel");
    }
    let mut lean_bonds = bonds.clone();
    // A record the lean pass leaves (the slow path) keeps this mark.
    let unwritten = ContactForce {
        force: [i64::MIN; 2],
        moment: [i64::MIN; 2],
    };
    let mut lean_forces = vec![unwritten; bonds.len()];
    let slow = bonded_pass::<Exact>(&kin, &mut lean_bonds, &mut lean_forces, &k);
    let differing = index
        .iter()
        .zip(&lean_forces)
        .filter(|(&j, f)| **f != unwritten && forces[j] != **f)
        .count();
    println!(
        "{} intact bonds of {n_contacts} contact records; lean: {slow} would take the slow path, {differing} differ from the kernel",
        bonds.len()
    );
    assert_eq!(differing, 0, "the lean law must give the kernel's bits");

    let clock = std::time::Instant::now();
    measured_kernel(&mut contacts, &mut forces, particles, &k, reps);
    let kernel_ns = clock.elapsed().as_secs_f64() * 1e9 / (n_contacts * reps) as f64;
    let clock = std::time::Instant::now();
    measured_lean(&kin, &mut lean_bonds, &mut lean_forces, &k, reps);
    let lean_ns = clock.elapsed().as_secs_f64() * 1e9 / (bonds.len() * reps) as f64;
    let clock = std::time::Instant::now();
    measured_cost_if_products_fit_i64(&kin, &mut bonds, &mut lean_forces, &k, reps);
    let wide_ns = clock.elapsed().as_secs_f64() * 1e9 / (bonds.len() * reps) as f64;
    println!(
        "ns per record: kernel {kernel_ns:.1}, lean {lean_ns:.1}, products in 64 bits {wide_ns:.1}"
    );
}

use rockjoint::exec::Rayon;
use rockjoint::sim::build_specimen;
use rockjoint::io::packing_cache::PackingCache;
use rockjoint_core::params::{RunParams, Resolution};
use rockjoint_core::protocol::direct::{DirectShear, Event};
use rockjoint_core::contact::Model;
use rockjoint_core::world::{Store, Role, Side};
use rockjoint_core::units::convert::force_n;
fn main() {
    let mut p = RunParams::default();
    p.material.bonds_unbreakable = true;
    p.specimen.angle_deg = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(0.0);
    p.specimen.secondary_teeth = 0;
    p.specimen.radius_factor = Resolution::Coarse.radius_factor();
    p.loading.max_disp_m = 1e-3;
    p.loading.shear_velocity_m_s = std::env::args().nth(3).map(|s| s.parse().unwrap()).unwrap_or(0.2);
    p.loading.ramp_steps = std::env::args().nth(2).map(|s| s.parse().unwrap()).unwrap_or(2000);
    let exec = Rayon::new(2).unwrap();
    let cache = PackingCache::new("/tmp/rjcache".into());
    let mut spec = build_specimen(&p, &exec, Some(&cache)).unwrap();
    let mut proto = DirectShear::new(&p, spec.assembly.timestep_s).unwrap();
    let w = &mut spec.world;
    let mut k = 0;
    loop {
        match proto.advance(w, &exec).unwrap() {
            Event::Finished => break,
            Event::Point(pt) => {
                k += 1;
                if k % 2 != 0 { continue; }
                let n = w.state.contacts as usize;
                let free = w.state.free as usize;
                let s = w.store.slices();
                let (mut fx_joint, mut fy_joint, mut nj, mut fx_lin_cross) = (0.0, 0.0, 0, 0.0);
                for c in &s.contacts[..n] {
                    let pa = &s.particles[c.a as usize]; let pb = &s.particles[c.b as usize];
                    // force on the upper particle
                    let (fx, fy) = if pb.side == Side::Upper { (c.force[0], c.force[1]) } else { (-c.force[0], -c.force[1]) };
                    match c.model { Model::Joint(_) => { if c.force != [0,0] { nj += 1; } fx_joint += force_n(fx); fy_joint += force_n(fy); }
                    _ => if pa.side != pb.side { fx_lin_cross += force_n(fx); } }
                }
                let _ = (free, Role::Free);
                println!("v={:.5} d={:.3} tau={:.4} MPa frameRx={:.1} N  joint Fx={:.1} Fy={:.1} ratio={:.4} active={} cross-linear Fx={:.1}", rockjoint_core::protocol::observe::mm(pt.normal_disp), rockjoint_core::protocol::observe::mm(pt.shear_disp), force_n(pt.shear_force)/0.16e6, force_n(w.state.frame.reaction[0]), fx_joint, fy_joint, -fx_joint/fy_joint, nj, fx_lin_cross);
            }
            _ => {}
        }
    }
}

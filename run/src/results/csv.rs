//! The CSV files of a run: `curve.csv`, `cracks.csv` and, for a cyclic run, its
//! `curve.csv` with a `stage` column and `cycles.csv`.

use super::cracks::{crack_angle_deg, kind_name, load_ratios};
use crate::error::RunError;
use rockjoint_core::cracks::CrackEvent;
use rockjoint_core::params::RunParams;
use rockjoint_core::protocol::cyclic::CycleRecord;
use rockjoint_core::protocol::direct::CurvePoint;
use rockjoint_core::protocol::observe::{mm, stress_pa};
use rockjoint_core::units::convert::energy_j;

/// The bytes a CSV writer holds.
fn bytes(w: ::csv::Writer<Vec<u8>>) -> Result<Vec<u8>, RunError> {
    w.into_inner()
        .map_err(|e| RunError::Encode(e.error().to_string()))
}

/// CSV of the curve.
pub fn curve_csv(curve: &[CurvePoint], p: &RunParams) -> Result<Vec<u8>, RunError> {
    let mut w = ::csv::Writer::from_writer(Vec::new());
    w.write_record([
        "shear_disp_mm",
        "shear_stress_mpa",
        "normal_disp_mm",
        "cracks_tensile",
        "cracks_shear",
        "normal_stress_mpa",
    ])?;
    let (wd, t) = (p.specimen.width_m, p.specimen.thickness_m);
    for c in curve {
        w.write_record([
            format!("{:.6}", mm(c.shear_disp)),
            format!("{:.6}", stress_pa(c.shear_force, wd, t) * 1e-6),
            format!("{:.6}", mm(c.normal_disp)),
            c.cracks_tensile.to_string(),
            c.cracks_shear.to_string(),
            format!("{:.6}", stress_pa(c.normal_force, wd, t) * 1e-6),
        ])?;
    }
    bytes(w)
}

/// CSV of the cracks.
pub fn cracks_csv(cracks: &[CrackEvent]) -> Result<Vec<u8>, RunError> {
    let mut w = ::csv::Writer::from_writer(Vec::new());
    w.write_record([
        "step",
        "x_mm",
        "y_mm",
        "angle_deg",
        "kind",
        "region",
        "pull_over_sigma_c",
        "bending_over_sigma_c",
        "shear_over_tau_c",
    ])?;
    for e in cracks {
        let angle = crack_angle_deg(e);
        let [pull, bending, shear] = load_ratios(&e.loads);
        w.write_record([
            e.step.to_string(),
            format!("{:.4}", mm(e.pos[0])),
            format!("{:.4}", mm(e.pos[1])),
            format!("{angle:.2}"),
            kind_name(e.kind).to_string(),
            e.region.name().to_string(),
            format!("{pull:.4}"),
            format!("{bending:.4}"),
            format!("{shear:.4}"),
        ])?;
    }
    bytes(w)
}

/// `curve.csv` of a cyclic run: the `shear` columns and `stage` (cycling|monotonic).
pub fn cyclic_curve_csv(
    curve: &[CurvePoint],
    stages: &[bool],
    p: &RunParams,
) -> Result<Vec<u8>, RunError> {
    let base = curve_csv(curve, p)?;
    let mut out = Vec::with_capacity(base.len() + 12 * curve.len());
    for (i, line) in base.split_inclusive(|&b| b == b'\n').enumerate() {
        let body = line.strip_suffix(b"\n").unwrap_or(line);
        out.extend_from_slice(body);
        let tag: &[u8] = match i {
            0 => b",stage",
            _ if stages.get(i - 1) == Some(&true) => b",monotonic",
            _ => b",cycling",
        };
        out.extend_from_slice(tag);
        out.push(b'\n');
    }
    Ok(out)
}

/// `cycles.csv`: one row per cycle.
pub fn cycles_csv(cycles: &[CycleRecord], p: &RunParams) -> Result<Vec<u8>, RunError> {
    let (w, t) = (p.specimen.width_m, p.specimen.thickness_m);
    let mut out = ::csv::Writer::from_writer(Vec::new());
    out.write_record([
        "cycle",
        "disp_min_mm",
        "disp_max_mm",
        "normal_disp_mm",
        "cracks_tensile",
        "cracks_shear",
        "stress_max_mpa",
        "stress_min_mpa",
        "step",
        "joint_work_j",
    ])?;
    for c in cycles {
        out.write_record([
            c.cycle.to_string(),
            format!("{:.6}", mm(c.disp_min)),
            format!("{:.6}", mm(c.disp_max)),
            format!("{:.6}", mm(c.normal_disp)),
            c.cracks_tensile.to_string(),
            c.cracks_shear.to_string(),
            format!("{:.6}", stress_pa(c.force_max, w, t) * 1e-6),
            format!("{:.6}", stress_pa(c.force_min, w, t) * 1e-6),
            c.step.to_string(),
            format!("{:.9}", energy_j(c.joint_work)),
        ])?;
    }
    bytes(out)
}

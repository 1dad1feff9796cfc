//! The bundled Table 2 (paper Table 2, data/paper_table2.csv): the measured direct peaks
//! of the three cases, five specimens each, and their failure modes.

use rockjoint_core::protocol::failure_mode::FailureMode;

/// The bundled Table 2 (data/paper_table2.csv).
const TABLE2: &str = include_str!("../../data/paper_table2.csv");

/// One case of Table 2 with its measured mean.
#[derive(Clone, Debug)]
pub struct Case {
    pub angle_deg: f64,
    pub normal_stress_mpa: f64,
    pub measured_mpa: f64,
    /// Each specimen's peak, in file order (`measured_mpa` is their mean).
    pub specimen_peaks_mpa: Vec<f64>,
    pub paper_mode: FailureMode,
}

/// The cases of the bundled Table 2, in file order.
pub fn table2_cases() -> Vec<Case> {
    let mut cases: Vec<Case> = Vec::new();
    let mut reader = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .from_reader(TABLE2.as_bytes());
    for record in reader.records().flatten() {
        let num = |k: usize| record.get(k).and_then(|s| s.trim().parse::<f64>().ok());
        let (Some(angle), Some(sigma), Some(peak)) = (num(1), num(2), num(5)) else {
            continue;
        };
        let Some(mode) = record.get(7).and_then(FailureMode::from_paper) else {
            continue;
        };
        match cases
            .iter_mut()
            .find(|c| c.angle_deg == angle && c.normal_stress_mpa == sigma)
        {
            Some(c) => c.specimen_peaks_mpa.push(peak),
            None => cases.push(Case {
                angle_deg: angle,
                normal_stress_mpa: sigma,
                measured_mpa: f64::NAN,
                specimen_peaks_mpa: vec![peak],
                paper_mode: mode,
            }),
        }
    }
    for c in &mut cases {
        c.measured_mpa =
            c.specimen_peaks_mpa.iter().sum::<f64>() / c.specimen_peaks_mpa.len() as f64;
    }
    cases
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bundled_table2_has_the_three_cases_with_their_means() {
        let cases = table2_cases();
        assert_eq!(cases.len(), 3);
        let expect = [
            (15.0, 1.0, 1.086, FailureMode::Climbing),
            (30.0, 2.0, 3.968, FailureMode::ClimbingGnawing),
            (45.0, 4.0, 5.160, FailureMode::Gnawing),
        ];
        for (c, (a, s, m, mode)) in cases.iter().zip(expect) {
            assert_eq!(
                (c.angle_deg, c.normal_stress_mpa, c.specimen_peaks_mpa.len()),
                (a, s, 5)
            );
            assert!(
                (c.measured_mpa - m).abs() < 1e-3,
                "{} vs {m}",
                c.measured_mpa
            );
            assert_eq!(c.paper_mode, mode);
        }
    }
}

//! Synthetic laboratory tables from a ground truth that is *not* the ROM.
//!
//! Written independently of `rockjoint_core::rom`, with other functional forms for every
//! effect (hyperbolic, stretched-exponential, tanh, linear-exponential where the ROM uses
//! exponentials and powers), so that a test passes only if the workflow recognises the
//! physics, not its own code path. Noise is multiplicative, 3 % standard deviation unless
//! a [`Setup`] says otherwise, from a seeded splitmix64 generator with Box-Muller normals.
//!
//! A [`Setup`] adds what the plain [`table`] lacks: effects the model knows (in forms of
//! the generator's own, e.g. a hyperbolic degradation), a residual strength with a law of
//! its own (or with a residual friction angle below the basic one), and a hidden column
//! (`saturated` 0/1, or `weathering` in [0, 1]) that scales the strength.

use rockjoint_core::rom::{Condition, Observation};

/// The hidden mechanisms the generator can switch on (with its own forms).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Hidden {
    None,
    /// Surviving asperity fraction `exp(-(N / 700)^0.9)`.
    Degradation,
    /// Strength factor `1 + 0.35 tanh(N / 40)`.
    Hardening,
    /// Degradation `exp(-N exp(3.5 (A - 0.5)) / 500)`: faster at larger amplitude.
    AmplitudeRate,
    /// Degradation `exp(-(N / 400) (sigma / 1.5 MPa)^1.5)`: the rate grows faster than
    /// linearly with the normal stress.
    StressRate,
    /// Primary angle times `exp(-sigma / 7 MPa)`.
    ShearThrough,
    /// Second-order angle `30 deg / (1 + sigma / 0.5 MPa)`.
    Unevenness,
    /// Cohesion `1.2 MPa / (1 + N / 60)^2`.
    Cohesion,
    /// Strength falls by 40 % per unit of an extra `moisture` column (0..1) no effect models.
    Moisture,
    /// Surviving asperity fraction `1 / (1 + N / 400)` (hyperbolic, not exponential).
    HyperbolicDegradation,
}

/// The residual strength of the truth: `sigma tan(phi) (1 + 0.25 (i_w / 45 deg) s)` with
/// `s` the surviving asperity fraction (a multiplicative roughness term, not the ROM's
/// added angle).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ResidualLaw {
    /// No residual strength measured.
    None,
    /// `phi` = the basic friction angle.
    Shared,
    /// `phi` = a residual friction angle this many degrees below the basic one.
    FrictionBelow(f64),
}

/// A column the truth hides its weakening in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum HiddenColumn {
    None,
    /// `saturated` = 0 or 1 (a random half): strength x `factor` where 1.
    Saturated(f64),
    /// `weathering` uniform in [0, 1]: strength x (1 - `drop` x weathering).
    Weathering(f64),
}

/// Everything a synthetic table is made of.
#[derive(Clone, Copy, Debug)]
pub struct Setup {
    pub hidden: Hidden,
    /// A mechanism the model is told about, in the generator's form.
    pub known: Hidden,
    /// A second hidden mechanism (two effects missing at once).
    pub also: Hidden,
    pub residual: ResidualLaw,
    pub column: HiddenColumn,
    /// Multiplicative noise (standard deviation).
    pub noise: f64,
    pub rows: usize,
}

impl Setup {
    /// `hidden` alone, 3 % noise, `rows` rows, peak strengths only (as [`table`]).
    pub fn new(hidden: Hidden, rows: usize) -> Setup {
        Setup {
            hidden,
            known: Hidden::None,
            also: Hidden::None,
            residual: ResidualLaw::None,
            column: HiddenColumn::None,
            noise: NOISE,
            rows,
        }
    }
}

/// Basic friction angle of the truth (deg).
pub const TRUE_BASIC_FRICTION_DEG: f64 = 26.0;

/// Multiplicative noise (standard deviation).
pub const NOISE: f64 = 0.03;

/// One synthetic row: the observation, its noise-free value and the extra column.
#[derive(Clone, Copy, Debug)]
pub struct Row {
    pub observation: Observation,
    pub truth_mpa: f64,
    pub moisture: f64,
    /// Noise-free residual strength (NaN when not measured).
    pub residual_truth_mpa: f64,
    /// The hidden column's cell (NaN when the setup has none).
    pub column: f64,
}

struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn uniform(&mut self) -> f64 {
        ((self.next() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

/// Noise-free shear strength of the truth (MPa).
pub fn truth(hidden: Hidden, c: &Condition, moisture: f64) -> f64 {
    strengths(&[hidden], c, moisture, ResidualLaw::None).0
}

/// Noise-free peak and residual strength (MPa) of the truth with every mechanism of
/// `mechanisms` on (the residual NaN for [`ResidualLaw::None`]).
pub fn strengths(
    mechanisms: &[Hidden],
    c: &Condition,
    moisture: f64,
    law: ResidualLaw,
) -> (f64, f64) {
    let sigma = c.normal_stress_mpa;
    let n = c.cycles;
    let mut primary = c.angle_deg;
    let mut secondary = 0.0;
    let mut survive = 1.0;
    let mut factor = 1.0;
    let mut cohesion = 0.0;
    for hidden in mechanisms {
        match hidden {
            Hidden::None => {}
            Hidden::Degradation => survive *= (-(n / 700.0).powf(0.9)).exp(),
            Hidden::Hardening => factor *= 1.0 + 0.35 * (n / 40.0).tanh(),
            Hidden::AmplitudeRate => {
                survive *= (-(n / 500.0) * (3.5 * (c.amplitude - 0.5)).exp()).exp()
            }
            Hidden::StressRate => survive *= (-(n / 400.0) * (sigma / 1.5).powf(1.5)).exp(),
            Hidden::ShearThrough => primary *= (-sigma / 7.0).exp(),
            Hidden::Unevenness => secondary += 30.0 / (1.0 + sigma / 0.5),
            Hidden::Cohesion => cohesion += 1.2 / (1.0 + n / 60.0).powi(2),
            Hidden::Moisture => factor *= 1.0 - 0.4 * (moisture - 0.5),
            Hidden::HyperbolicDegradation => survive *= 1.0 / (1.0 + n / 400.0),
        }
    }
    // Patton's law through the tangent addition formula (not tan(a + b) directly).
    let (tb, ti) = (
        TRUE_BASIC_FRICTION_DEG.to_radians().tan(),
        (survive * (primary + secondary)).to_radians().tan(),
    );
    let peak = factor * sigma * (tb + ti) / (1.0 - tb * ti) + cohesion;
    let roughness = 1.0 + 0.25 * (primary / 45.0) * survive;
    let residual = match law {
        ResidualLaw::None => f64::NAN,
        ResidualLaw::Shared => factor * sigma * tb * roughness,
        ResidualLaw::FrictionBelow(d) => {
            factor * sigma * (TRUE_BASIC_FRICTION_DEG - d).to_radians().tan() * roughness
        }
    };
    (peak, residual)
}

/// About 60 rows over angles 15/30/45, normal stress 1-4 MPa, amplitude 0.3/0.5/0.8 and
/// cycles 0-500 (direct tests have amplitude 0), with 3 % noise.
pub fn table(hidden: Hidden, seed: u64, rows: usize) -> Vec<Row> {
    table_of(&Setup::new(hidden, rows), seed)
}

/// The table of a [`Setup`]: the rows of [`table`] (same conditions and peak noise for the
/// same seed), then the residual strength and the hidden column from a second stream.
pub fn table_of(setup: &Setup, seed: u64) -> Vec<Row> {
    let mut rng = SplitMix(seed);
    let mut extra = SplitMix(seed ^ 0x05ee_d0fc_0100_0001u64);
    let rows = setup.rows;
    const CYCLES: [f64; 7] = [0.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0];
    (0..rows)
        .map(|r| {
            let cycles = CYCLES[r % CYCLES.len()];
            let c = Condition {
                angle_deg: [15.0, 30.0, 45.0][(r / 7) % 3],
                normal_stress_mpa: 1.0 + 3.0 * rng.uniform(),
                amplitude: if cycles == 0.0 {
                    0.0
                } else {
                    [0.3, 0.5, 0.8][(r / 21 + r) % 3]
                },
                cycles,
            };
            let moisture = rng.uniform();
            let (mut t, mut res) = strengths(
                &[setup.hidden, setup.also, setup.known],
                &c,
                moisture,
                setup.residual,
            );
            let column = match setup.column {
                HiddenColumn::None => f64::NAN,
                HiddenColumn::Saturated(f) => {
                    let wet = (extra.uniform() < 0.5) as u8 as f64;
                    let k = if wet == 1.0 { f } else { 1.0 };
                    t *= k;
                    res *= k;
                    wet
                }
                HiddenColumn::Weathering(drop) => {
                    let w = extra.uniform();
                    t *= 1.0 - drop * w;
                    res *= 1.0 - drop * w;
                    w
                }
            };
            let noisy = t * (1.0 + setup.noise * rng.normal());
            let residual_mpa = res
                .is_finite()
                .then(|| res * (1.0 + setup.noise * extra.normal()));
            Row {
                observation: Observation {
                    condition: c,
                    peak_mpa: noisy,
                    residual_mpa,
                },
                truth_mpa: t,
                moisture,
                residual_truth_mpa: res,
                column,
            }
        })
        .collect()
}

/// RMSE of the noise itself (measured minus truth), the floor any model can reach.
pub fn noise_rmse(rows: &[Row]) -> f64 {
    let s: f64 = rows
        .iter()
        .map(|r| (r.observation.peak_mpa - r.truth_mpa).powi(2))
        .sum();
    (s / rows.len() as f64).sqrt()
}

/// The table as measurement CSV (docs/measurements.md), with the `moisture` column.
pub fn csv(rows: &[Row]) -> String {
    csv_with(rows, None)
}

/// The table as CSV, with the hidden column under `column` (its name) when given, and a
/// `mode` text column named for the angle as in the paper's Table 2 (I, II, III).
pub fn csv_with(rows: &[Row], column: Option<&str>) -> String {
    let mut s = format!(
        "# synthetic table (tests/src/ground_truth.rs)\n\
         test_id,angle_deg,normal_stress_mpa,amplitude,cycles,peak_mpa,residual_mpa,moisture{},mode\n",
        column.map_or(String::new(), |c| format!(",{c}"))
    );
    for (i, r) in rows.iter().enumerate() {
        let c = r.observation.condition;
        s.push_str(&format!(
            "T{:03},{},{:.4},{},{},{:.5},{},{:.4}{},{}\n",
            i + 1,
            c.angle_deg,
            c.normal_stress_mpa,
            c.amplitude,
            c.cycles,
            r.observation.peak_mpa,
            r.observation
                .residual_mpa
                .map_or(String::new(), |v| format!("{v:.5}")),
            r.moisture,
            column.map_or(String::new(), |_| format!(",{:.4}", r.column)),
            match c.angle_deg as u32 {
                0..=20 => "I",
                21..=37 => "II",
                _ => "III",
            }
        ));
    }
    s
}

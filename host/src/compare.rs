//! `rockjoint compare`: where does the model fail?
//!
//! Per test: measured, predicted, residual (measured - predicted). Overall RMSE and MAPE,
//! the five worst tests, and the trend of the residuals against every column (the model's
//! conditions and any extra column), with a p-value. Plots in `--out DIR`: parity and
//! residual against each covariate. Every compare appends a line to the ledger.
//!
//! One command over either kind of model (a ROM, the DEM): the report is the run
//! library's (`rockjoint_run::comparison`, `Scored` -> `Report`); this module scores the
//! DEM (a simulation per row, with a progress bar), prints the text and draws the plots.

use crate::io::output::OutputDir;
use crate::io::plot;
use crate::model_choice::ModelArgs;
use clap::Args;
use rockjoint_run::comparison::{report, rom_scored, DemOut, ModelOut, Report, Scored};
use rockjoint_run::ledger;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct CompareArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Directory for the plots (parity.svg, residual_COLUMN.svg) and compare.json.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Replace the results in an existing --out directory.
    #[arg(long)]
    pub force: bool,
    /// Ledger file [default: rockjoint-ledger.csv beside the measurements].
    #[arg(long, value_name = "FILE")]
    pub ledger: Option<PathBuf>,
}

/// The DEM (`--model dem`) run on every row.
pub fn dem_scored(
    args: &ModelArgs,
    table: &rockjoint_run::measurements::Table,
) -> anyhow::Result<Scored> {
    let names = rockjoint_run::rom_model::effect_names(args.effects.as_deref());
    let model = args.dem.model(&names)?;
    let bar = crate::progress::SimulationBar::new("compare --model dem");
    let sims = model.predict_table(table, &bar)?;
    bar.0.finish_and_clear();
    let residuals: Vec<f64> = table
        .rows
        .iter()
        .zip(&sims)
        .map(|(r, p)| r.observation.peak_mpa - p.peak_mpa)
        .collect();
    let effects: Vec<(String, String)> = model
        .effects
        .iter()
        .map(|e| {
            (
                e.clone(),
                rockjoint_run::dem_model::effect_params(&model.base, e),
            )
        })
        .collect();
    let params = effects
        .iter()
        .map(|(e, p)| format!("{e}: {p}"))
        .chain(std::iter::once(format!(
            "{}; seed {}; {} mm; strength_scatter {}",
            model.resolution,
            model.base.specimen.seed,
            model.base.loading.max_disp_m * 1e3,
            rockjoint_run::dem_model::effect_params(&model.base, "strength_scatter")
        )))
        .collect::<Vec<_>>()
        .join("; ");
    Ok(Scored {
        source: model.key(),
        description: format!("{}, run on every test", model.describe()),
        effects: model.key(),
        params,
        predictions: sims.iter().map(|p| (p.peak_mpa, p.residual_mpa)).collect(),
        // The DEM reads all four condition columns.
        trends: rockjoint_run::rom_model::trends_of(&residuals, |_| true, table),
        model: ModelOut::Dem(DemOut {
            kind: "dem",
            resolution: model.resolution.clone(),
            seed: model.base.specimen.seed,
            max_disp_mm: model.base.loading.max_disp_m * 1e3,
            config: model.config.as_ref().map(|c| c.display().to_string()),
            effects,
            simulations: sims,
        }),
    })
}

fn print_text(r: &Report) {
    println!("model: {}", r.model_description);
    match &r.model {
        ModelOut::Rom(saved) => print!("{}", saved.params_table()),
        ModelOut::Dem(dem) => {
            for (e, p) in &dem.effects {
                println!("  {e}: {p}");
            }
        }
    }
    println!();
    println!(
        "{:<10} {:>9} {:>10} {:>10} {:>9}",
        "test", "line", "measured", "predicted", "residual"
    );
    for t in &r.tests {
        println!(
            "{:<10} {:>9} {:>10.3} {:>10.3} {:>+9.3}",
            t.test_id, t.line, t.measured_mpa, t.predicted_mpa, t.residual_mpa
        );
    }
    println!();
    println!(
        "peak strength: RMSE {:.3} MPa, MAPE {:.1} % over {} tests",
        r.rmse_mpa, r.mape_pct, r.rows
    );
    if let Some(rr) = r.residual_strength_rmse_mpa {
        println!("residual strength: RMSE {rr:.3} MPa");
    }
    let worst: Vec<String> = r
        .worst
        .iter()
        .map(|t| format!("{} ({:+.3})", t.test_id, t.residual_mpa))
        .collect();
    println!("worst: {}", worst.join(", "));
    println!();
    println!("residual (measured - predicted) against each column:");
    for t in &r.trends {
        let note = if t.in_model {
            ""
        } else {
            "  (not used by the model)"
        };
        if t.p_value >= 1.0 && t.slope_mpa_per_unit == 0.0 {
            println!("  {:<20} constant in this table{note}", t.covariate);
        } else {
            println!(
                "  {:<20} slope {:>+10.4} MPa/unit  p = {:.2e}{}{note}",
                t.covariate,
                t.slope_mpa_per_unit,
                t.p_value,
                if t.p_value < 0.01 { "  <- trend" } else { "" }
            );
        }
    }
    if !r.text_columns.is_empty() {
        println!(
            "  text columns, kept but not tested: {}",
            r.text_columns.join(", ")
        );
    }
    println!();
    println!("ledger: {}", r.ledger);
    for p in &r.plots {
        println!("plot: {p}");
    }
}

pub fn run(args: &CompareArgs) -> anyhow::Result<()> {
    let out = match &args.out {
        Some(dir) => Some(OutputDir::check(dir, args.force)?),
        None => None,
    };
    let table = args.model.table()?;
    let scored = if args.model.is_dem() {
        dem_scored(&args.model, &table)?
    } else {
        args.model.refuse_dem_options()?;
        rom_scored(&args.model.choose(&table)?, &table)
    };
    let (effects, params) = (scored.effects.clone(), scored.params.clone());
    let mut r = report(scored, &table);

    if let Some(out) = &out {
        out.create()?;
        let parity: Vec<(f64, f64)> = r
            .tests
            .iter()
            .map(|t| (t.measured_mpa, t.predicted_mpa))
            .collect();
        let hi = parity.iter().map(|p| p.0.max(p.1)).fold(0.0, f64::max);
        let svg = plot::scatter(
            &format!("parity: {effects}"),
            "measured peak strength (MPa)",
            "predicted peak strength (MPa)",
            &parity,
            Some([(0.0, 0.0), (hi, hi)]),
        )?;
        r.plots.push(
            out.write("parity.svg", svg.as_bytes())?
                .display()
                .to_string(),
        );
        let e: Vec<f64> = r.tests.iter().map(|t| t.residual_mpa).collect();
        let mut columns: Vec<(String, Vec<f64>)> = vec![
            (
                "angle_deg".into(),
                table
                    .rows
                    .iter()
                    .map(|r| r.observation.condition.angle_deg)
                    .collect(),
            ),
            (
                "normal_stress_mpa".into(),
                table
                    .rows
                    .iter()
                    .map(|r| r.observation.condition.normal_stress_mpa)
                    .collect(),
            ),
            (
                "amplitude".into(),
                table
                    .rows
                    .iter()
                    .map(|r| r.observation.condition.amplitude)
                    .collect(),
            ),
            (
                "cycles".into(),
                table
                    .rows
                    .iter()
                    .map(|r| r.observation.condition.cycles)
                    .collect(),
            ),
        ];
        columns.extend(
            table
                .covariates
                .iter()
                .map(|c| (c.name.clone(), c.values.clone())),
        );
        for (name, xs) in &columns {
            let pts: Vec<(f64, f64)> = xs.iter().copied().zip(e.iter().copied()).collect();
            let (lo, hi) = xs
                .iter()
                .filter(|x| x.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                });
            let zero = lo.is_finite().then_some([(lo, 0.0), (hi, 0.0)]);
            let svg = plot::scatter(
                &format!("residual against {name}"),
                name,
                "measured - predicted (MPa)",
                &pts,
                zero,
            )?;
            r.plots.push(
                out.write(&format!("residual_{name}.svg"), svg.as_bytes())?
                    .display()
                    .to_string(),
            );
        }
    }

    let ledger_path = args
        .ledger
        .clone()
        .unwrap_or_else(|| ledger::default_path(&args.model.measurements));
    r.ledger = ledger_path.display().to_string();
    ledger::append(&ledger_path, &r.ledger_entry(effects, params))?;
    let json = serde_json::to_string_pretty(&r)?;
    if let Some(out) = &out {
        out.write("compare.json", json.as_bytes())?;
    }
    if args.model.json {
        println!("{json}");
    } else {
        print_text(&r);
    }
    Ok(())
}

//! The paper job (`rockjoint paper`, coarse, default parameters), timed whole.
//!
//! `paper/quick`: the three Table 2 direct cases to 10 mm (`paper --quick`), all cores.
//! `paper/full`: the whole job (direct cases and the cyclic series N = 20 .. 500); about
//! 9 minutes an iteration on 2 cores, so criterion's minimum of 10 samples takes 1.5 h: it
//! runs only with `ROCKJOINT_BENCH_FULL_PAPER=1`. The job itself prints its cost profile
//! (seconds of one thread in direct tests, cycling and post-cycling shear) at every run.
//! Report: median wall time per job.

use clap::Parser;
use criterion::{criterion_group, criterion_main, Criterion, SamplingMode};
use rockjoint_cli::paper::PaperArgs;
use std::path::PathBuf;
use std::time::Duration;

#[derive(Parser)]
struct Job {
    #[command(flatten)]
    args: PaperArgs,
}

fn job(extra: &[&str]) -> PaperArgs {
    let target = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target");
    let out = target.join("bench-paper-out");
    let cache = target.join("bench-cache");
    let mut argv = vec![
        "paper".to_string(),
        "--out".into(),
        out.display().to_string(),
        "--force".into(),
        "--cache-dir".into(),
        cache.display().to_string(),
    ];
    argv.extend(extra.iter().map(|s| s.to_string()));
    Job::try_parse_from(argv)
        .expect("the bench's own arguments are valid paper options")
        .args
}

fn paper(c: &mut Criterion) {
    let mut group = c.benchmark_group("paper");
    // One iteration per sample: a job takes tens of seconds.
    group.sampling_mode(SamplingMode::Flat);
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(60));
    let quick = job(&["--quick"]);
    group.bench_function("quick", |b| {
        b.iter(|| rockjoint_cli::paper::run(&quick).expect("paper --quick"))
    });
    if std::env::var_os("ROCKJOINT_BENCH_FULL_PAPER").is_some() {
        let full = job(&[]);
        group.measurement_time(Duration::from_secs(600));
        group.bench_function("full", |b| {
            b.iter(|| rockjoint_cli::paper::run(&full).expect("paper"))
        });
    }
    group.finish();
}

criterion_group!(benches, paper);
criterion_main!(benches);

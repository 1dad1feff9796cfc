//! Progress bars of long runs, on stderr and hidden when stderr is not a terminal.

/// A progress bar on stderr (hidden when stderr is not a terminal).
pub fn progress_bar(len: u64, unit: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::with_draw_target(
        Some(len),
        indicatif::ProgressDrawTarget::stderr(),
    );
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{{msg:>12}} [{{bar:40}}] {{pos}}/{{len}} {unit}  {{elapsed_precise}} eta {{eta}}"
        ))
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

/// Prints `line` on stderr above `bar`; unlike `ProgressBar::println`, also when the bar is
/// hidden, so a run logged to a file keeps its per-step lines.
pub fn line(bar: &indicatif::ProgressBar, line: &str) {
    bar.suspend(|| eprintln!("{line}"));
}

/// A bar counting a DEM model's simulations (its warnings printed above it).
pub struct SimulationBar(pub indicatif::ProgressBar);

impl SimulationBar {
    /// A bar titled `message` (hidden when stderr is not a terminal).
    pub fn new(message: &'static str) -> Self {
        let bar = progress_bar(0, "simulations");
        bar.set_message(message);
        SimulationBar(bar)
    }
}

impl rockjoint_run::dem_model::Progress for SimulationBar {
    fn planned(&self, n: u64) {
        self.0.inc_length(n);
    }
    fn finished(&self) {
        self.0.inc(1);
    }
    fn warning(&self, message: &str) {
        self.0.suspend(|| eprintln!("warning: {message}"));
    }
}

//! A shear test driven event by event from Python (`rockjoint.Test`), as the C ABI's
//! `rj_test` is: build it, advance it to each next event (consolidated, a curve row, a
//! cycle, cycling done, finished), read its state hash, save its state as checkpoint bytes
//! (the CLI's `.rjck` format: `rockjoint shear|cyclic --resume` continues them) or
//! restore one, and take its results at any time (the rest run to the end first).

use crate::error;
use crate::shear::{self, Cyclic, Files, Options, Outcome, Progress};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use rockjoint_core::params::RunParams;
use rockjoint_core::protocol::observe::{mm, stress_pa};
use rockjoint_run::checkpoint::Checkpoint;
use rockjoint_run::exec::Rayon;
use rockjoint_run::shear_test::{ShearTest, Stop, TestEvent};
use rockjoint_run::specimen::Specimen;
use rockjoint_run::TestFailure;
use std::time::Instant;

/// A direct or cyclic test in progress: specimen, protocol, what it produced, worker pool.
#[pyclass(module = "rockjoint._native")]
pub struct Test {
    specimen: Specimen,
    params: RunParams,
    resolution: String,
    test: ShearTest,
    exec: Rayon,
    /// Why the simulation stopped, once it has.
    failed: Option<TestFailure>,
    finished: bool,
    started: Instant,
}

impl Test {
    fn new(
        specimen: Specimen,
        params: RunParams,
        resolution: String,
        test: ShearTest,
        exec: Rayon,
    ) -> Self {
        Test {
            specimen,
            params,
            resolution,
            test,
            exec,
            failed: None,
            finished: false,
            started: Instant::now(),
        }
    }

    /// The event as a dict: `kind` and its fields, in the CSV files' units and names.
    fn event_dict<'py>(&self, py: Python<'py>, event: &TestEvent) -> PyResult<Bound<'py, PyDict>> {
        let (w, t) = (
            self.params.specimen.width_m,
            self.params.specimen.thickness_m,
        );
        let mpa = |force: i64| stress_pa(force, w, t) * 1e-6;
        let d = PyDict::new(py);
        let state = &self.specimen.world.state;
        d.set_item("step", state.step)?;
        match event {
            TestEvent::Consolidated { steps, converged } => {
                d.set_item("kind", "consolidated")?;
                d.set_item("consolidation_steps", steps)?;
                d.set_item("converged", converged)?;
            }
            TestEvent::Point { point, monotonic } => {
                d.set_item("kind", "point")?;
                d.set_item("step", point.step)?;
                d.set_item("shear_disp_mm", mm(point.shear_disp))?;
                d.set_item("shear_stress_mpa", mpa(point.shear_force))?;
                d.set_item("normal_disp_mm", mm(point.normal_disp))?;
                d.set_item("normal_stress_mpa", mpa(point.normal_force))?;
                d.set_item("cracks_tensile", point.cracks_tensile)?;
                d.set_item("cracks_shear", point.cracks_shear)?;
                d.set_item("monotonic", monotonic)?;
            }
            TestEvent::Cycle(c) => {
                d.set_item("kind", "cycle")?;
                d.set_item("cycle", c.cycle)?;
                d.set_item("step", c.step)?;
                d.set_item("disp_min_mm", mm(c.disp_min))?;
                d.set_item("disp_max_mm", mm(c.disp_max))?;
                d.set_item("normal_disp_mm", mm(c.normal_disp))?;
                d.set_item("stress_max_mpa", mpa(c.force_max))?;
                d.set_item("stress_min_mpa", mpa(c.force_min))?;
                d.set_item("cracks_tensile", c.cracks_tensile)?;
                d.set_item("cracks_shear", c.cracks_shear)?;
                d.set_item(
                    "joint_work_j",
                    rockjoint_core::units::convert::energy_j(c.joint_work),
                )?;
            }
            TestEvent::CyclingDone => d.set_item("kind", "cycling_done")?,
            TestEvent::Finished => d.set_item("kind", "finished")?,
        }
        Ok(d)
    }
}

#[pymethods]
impl Test {
    /// A direct shear test on a new specimen (options as `rockjoint.shear`).
    #[staticmethod]
    fn direct(py: Python<'_>, options: &Bound<'_, PyDict>) -> PyResult<Test> {
        let o = Options::from_dict(options)?;
        py.detach(|| {
            let (p, resolution, cache) = o.resolve()?;
            let exec = shear::executor(&o)?;
            let specimen = exec.install(|| shear::specimen(&p, &exec, cache.as_ref()))?;
            let test = ShearTest::direct(&p, specimen.assembly.timestep_s)
                .map_err(|e| error(e.to_string()))?;
            Ok(Test::new(specimen, p, resolution, test, exec))
        })
    }

    /// A cyclic shear test on a new specimen (options and protocol as `rockjoint.cyclic`;
    /// without `peak_mpa` a direct run of the same specimen measures the peak first).
    #[staticmethod]
    fn cyclic(
        py: Python<'_>,
        options: &Bound<'_, PyDict>,
        protocol: &Bound<'_, PyDict>,
    ) -> PyResult<Test> {
        let o = Options::from_dict(options)?;
        let c = Cyclic::from_dict(protocol)?;
        py.detach(|| {
            let (mut p, resolution, cache) = o.resolve()?;
            c.apply_reversal(&mut p)?;
            c.spec(c.peak_mpa.unwrap_or(1.0))?;
            let exec = shear::executor(&o)?;
            let (specimen, test) = exec.install(|| -> PyResult<_> {
                let (peak, source) = match c.peak_mpa {
                    Some(peak) => (peak, "--peak-mpa"),
                    None => {
                        let silent = Progress::new(None);
                        (
                            shear::measure_peak(&p, &exec, cache.as_ref(), &silent)?,
                            "direct run",
                        )
                    }
                };
                let spec = c.spec(peak)?;
                let specimen = shear::specimen(&p, &exec, cache.as_ref())?;
                let test = ShearTest::cyclic(&p, spec, source, specimen.assembly.timestep_s)
                    .map_err(|e| error(e.to_string()))?;
                Ok((specimen, test))
            })?;
            Ok(Test::new(specimen, p, resolution, test, exec))
        })
    }

    /// Restores a test from checkpoint bytes (a CLI `.rjck` file's, or `checkpoint()`'s);
    /// every refusal (not a checkpoint, another version, damaged) says why.
    #[staticmethod]
    #[pyo3(signature = (data, threads=None))]
    fn from_checkpoint(py: Python<'_>, data: &[u8], threads: Option<usize>) -> PyResult<Test> {
        if threads == Some(0) {
            return Err(error("threads: must be at least 1"));
        }
        py.detach(|| {
            let ck = Checkpoint::decode(data).map_err(|e| error(format!("checkpoint: {e}")))?;
            let specimen = ck
                .restore()
                .map_err(|e| error(format!("checkpoint: {e}")))?;
            let exec = Rayon::new(threads.unwrap_or(0))
                .map_err(|e| error(format!("threads: cannot start the worker threads: {e}")))?;
            Ok(Test::new(specimen, ck.params, ck.resolution, ck.test, exec))
        })
    }

    /// `direct` or `cyclic`.
    #[getter]
    fn kind(&self) -> &'static str {
        self.test.kind()
    }

    /// The test has reached its shear displacement.
    #[getter]
    fn finished(&self) -> bool {
        self.finished
    }

    /// The simulation step it is at.
    #[getter]
    fn step(&self) -> u64 {
        self.specimen.world.state.step
    }

    /// Runs the test to its next event and returns it as a dict (`kind`: `consolidated`,
    /// `point`, `cycle`, `cycling_done`, `finished`); after `finished`, `finished` again.
    /// A failed simulation raises, now and on every later call.
    fn next_event<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        if let Some(why) = self.failed {
            return Err(error(format!("the simulation {why}")));
        }
        if self.finished {
            return self.event_dict(py, &TestEvent::Finished);
        }
        let this = &mut *self;
        let next = py.detach(|| {
            let (world, exec, test) = (&mut this.specimen.world, &this.exec, &mut this.test);
            exec.install(|| test.next_event(world, exec))
        });
        match next {
            Ok(event) => {
                self.finished = event == TestEvent::Finished;
                self.event_dict(py, &event)
            }
            Err(why) => {
                self.failed = Some(why);
                Err(error(format!("the simulation {why}")))
            }
        }
    }

    /// The hash of the test's integer state (`summary.json`'s `state_hash`).
    fn state_hash(&mut self) -> String {
        format!("{:016x}", self.specimen.world.state_hash())
    }

    /// The whole state as checkpoint bytes, the CLI's `.rjck` format.
    fn checkpoint<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let this = &mut *self;
        let bytes = py.detach(|| {
            Checkpoint::capture(
                &mut this.specimen,
                &this.params,
                &this.resolution,
                this.test.clone(),
            )
            .encode()
            .map_err(|e| error(format!("checkpoint: {e}")))
        })?;
        Ok(PyBytes::new(py, &bytes))
    }

    /// Runs the rest of the test to its end and returns its results (as `rockjoint.shear`
    /// and `rockjoint.cyclic` do); the test stays finished.
    fn result(&mut self, py: Python<'_>) -> PyResult<Outcome> {
        let this = &mut *self;
        let files = py.detach(|| -> PyResult<Files> {
            let (world, exec, p) = (&mut this.specimen.world, &this.exec, &this.params);
            let stop = match this.failed {
                Some(why) => Stop::Failed(why),
                None if this.finished => Stop::Finished,
                None => exec.install(|| loop {
                    match this.test.next_event(world, exec) {
                        Ok(TestEvent::Finished) => break Stop::Finished,
                        Ok(_) => {}
                        Err(why) => break Stop::Failed(why),
                    }
                }),
            };
            if let Stop::Failed(why) = stop {
                this.failed = Some(why);
            } else {
                this.finished = true;
            }
            let threads = exec.threads();
            let resolution = this.resolution.clone();
            match this.test.clone() {
                ShearTest::Direct(run) => {
                    let r = run.finish(world, p, stop);
                    shear::direct_files(&this.specimen, p, resolution, threads, &r, this.started)
                }
                ShearTest::Cyclic {
                    spec,
                    peak_source,
                    run,
                } => {
                    let r = run.finish(world, p, stop);
                    let run = (&spec, peak_source.as_str());
                    shear::cyclic_files(
                        &this.specimen,
                        p,
                        resolution,
                        threads,
                        run,
                        &r,
                        this.started,
                    )
                }
            }
        })?;
        Ok(files.into_py(py))
    }
}

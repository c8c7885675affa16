//! `kane run`: one scenario file to a trajectory table, a summary and plots.

use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressStyle};

use kane_runtime::coupled::StopReason;

use crate::error::Error;
use crate::figures::run_figures;
use crate::output::{stdout, OutDir};
use crate::registry::Registry;
use crate::scenario::Scenario;
use crate::simulation::{stop_advice, Report};

/// Arguments of `kane run` (help text and example: `main.rs`).
#[derive(clap::Args)]
pub struct Args {
    /// The scenario file (JSON; see the README for the schema).
    pub scenario: PathBuf,
    /// Output directory (created if missing; it must be empty unless --force).
    #[arg(long)]
    pub out: PathBuf,
    /// Replace the contents of a non-empty --out (the new results replace the old ones whole,
    /// once they are complete).
    #[arg(long)]
    pub force: bool,
    /// Skip the PNG plots.
    #[arg(long)]
    pub no_plots: bool,
}

/// Reads and checks a scenario file.
pub fn load(path: &Path) -> Result<Scenario, Error> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Read {
        path: path.display().to_string(),
        source,
    })?;
    Scenario::from_json(&text).map_err(|e| e.in_file(path))
}

/// How a run ended, for its exit status: `Ok` if it finished or stopped at the scenario's own
/// `stop.max_delta_km`, [`Error::Interrupted`] or [`Error::Incomplete`] otherwise (the results
/// are written either way).
pub fn outcome(report: &Report, label: &str, out: &std::path::Path) -> Result<(), Error> {
    match report.stop {
        StopReason::Finished | StopReason::DeltaExceeded { .. } => Ok(()),
        StopReason::Interrupted { .. } => Err(Error::Interrupted(format!(
            "{label}: {}; the partial results are in {}",
            report.summary.stop,
            out.display()
        ))),
        ref stop => Err(Error::Incomplete(format!(
            "{label}: run incomplete: {}; the partial results are in {}{}",
            report.summary.stop,
            out.display(),
            stop_advice(stop)
                .map(|a| format!(" ({a})"))
                .unwrap_or_default()
        ))),
    }
}

/// Runs a scenario with a progress bar on stderr.
pub fn execute(registry: &Registry, s: &Scenario, label: &str) -> Result<Report, Error> {
    let bar = ProgressBar::new(1000);
    bar.set_style(
        ProgressStyle::with_template(
            "{msg:30} [{bar:40}] {percent:>3}% {elapsed_precise} eta {eta}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar.set_message(label.to_string());
    let mut last = 0;
    let report = registry.run(s, &mut |t, t_end| {
        let k = ((t / t_end) * 1000.0) as u64;
        if k > last {
            last = k;
            bar.set_position(k.min(1000));
        }
    });
    bar.finish_and_clear();
    report
}

/// Writes the table, the summary and (unless disabled) the plots into `out` (a staging
/// directory: see [`OutDir`]).
pub fn write(report: &Report, out: &Path, title: &str, plots: bool) -> Result<(), Error> {
    let io = |path: PathBuf, source| Error::Write {
        path: path.display().to_string(),
        source,
    };
    std::fs::create_dir_all(out).map_err(|e| io(out.to_path_buf(), e))?;
    let write = |p: PathBuf, text: String| std::fs::write(&p, text).map_err(|e| io(p, e));
    write(out.join("trajectory.csv"), report.trajectory.csv())?;
    write(
        out.join("summary.json"),
        serde_json::to_string_pretty(&report.summary).expect("summary serialises"),
    )?;
    if let Some(control) = &report.control {
        write(
            out.join("control.json"),
            serde_json::to_string_pretty(&control.json).expect("control report serialises"),
        )?;
    }
    if plots {
        run_figures(report, out, title)?;
    }
    Ok(())
}

/// Runs one scenario file and writes its results.
pub fn run(registry: &Registry, args: Args) -> Result<(), Error> {
    let s = load(&args.scenario)?;
    let out = OutDir::prepare(&args.out, args.force)?;
    crate::interrupt::catch();
    let label = s
        .name
        .clone()
        .unwrap_or_else(|| args.scenario.display().to_string());
    let report = execute(registry, &s, &label).map_err(|e| e.in_file(&args.scenario))?;
    write(&report, out.path(), &label, !args.no_plots)?;
    out.commit()?;
    outcome(&report, &label, &args.out)?;
    let sm = &report.summary;
    stdout(&format!(
        "{label}: {} in {:.2} s wall ({} steps, {} rejected, {:.0} steps/s); max |delta| {} km; results in {}\n",
        sm.stop,
        sm.wall_time_s,
        sm.accepted_steps,
        sm.rejected_steps,
        sm.steps_per_second,
        kane_runtime::display::rounded(sm.max_delta_km),
        args.out.display()
    ))
}

//! `kane sweep`: many runs of one base scenario, on every core, into one table; `--shard i/N`
//! for cluster job arrays and `kane sweep merge` to join the shards.

use std::path::PathBuf;
use std::str::FromStr;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use crate::error::Error;
use crate::output::{stdout, FileTarget};
use crate::registry::Registry;
use crate::sweep::{header, merge, run_line, shard, Outcome, Sweep};

/// Arguments of `kane sweep` (help text and example: `commands/mod.rs`).
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Args {
    /// Join shard tables instead of running.
    #[command(subcommand)]
    pub merge: Option<MergeCommand>,
    /// The sweep file (JSON: base scenario, grid, random sample; README "Sweeps").
    pub sweep: Option<PathBuf>,
    /// The table to write (CSV, one row per run).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Run only shard I of N (1-based): runs k with k mod N = I - 1.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<Shard>,
    /// Worker threads, at least 1 (default: one per core).
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..))]
    pub jobs: Option<u16>,
}

/// `kane sweep merge`.
#[derive(clap::Subcommand)]
pub enum MergeCommand {
    /// Join the tables of every shard into the table of the whole sweep.
    #[command(after_help = "Example:\n  kane sweep merge shard_*.csv --out sweep.csv")]
    Merge {
        /// The shard tables.
        #[arg(required = true)]
        tables: Vec<PathBuf>,
        /// The joined table.
        #[arg(long)]
        out: PathBuf,
    },
}

/// `I/N`: shard I (1-based) of N.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// 1..=count.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Shard, String> {
        let bad = || format!("`{s}` is not I/N with 1 <= I <= N (e.g. 3/8)");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if index == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

/// Runs a sweep (or its shard) or merges shard tables.
pub fn run(registry: &Registry, args: Args) -> Result<(), Error> {
    if let Some(MergeCommand::Merge { tables, out }) = args.merge {
        let target = FileTarget::prepare(&out, "--out", Some("csv"))?;
        let texts = tables
            .iter()
            .map(|p| {
                std::fs::read_to_string(p)
                    .map(|t| (p.display().to_string(), t))
                    .map_err(|source| Error::Read {
                        path: p.display().to_string(),
                        source,
                    })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let joined = merge(&texts)?;
        target.write(joined.as_bytes())?;
        return stdout(&format!(
            "{} runs from {} tables written to {}\n",
            joined.lines().count() - 1,
            tables.len(),
            out.display()
        ));
    }
    let (Some(file), Some(out)) = (args.sweep, args.out) else {
        return Err(Error::Argument(
            "give a sweep file and --out TABLE.csv (or `kane sweep merge`)".into(),
        ));
    };
    // The table can be written: checked before any run.
    let target = FileTarget::prepare(&out, "--out", Some("csv"))?;
    let sweep = Sweep::load(&file)?;
    // The model's joint columns, for their ranges (a checked sweep's run 0 is a scenario).
    let model = sweep.scenario(0)?.model.kind;
    let registered = registry
        .get(&model)
        .map_err(|e| Error::key("model.kind", e.to_string()))?;
    let joints = (registered.joint_columns)();
    // A varied parameter the model does not have would fail every run: named before any.
    let keys = (registered.parameter_keys)();
    for path in sweep.paths() {
        if let Some(key) = path.strip_prefix("model.params.") {
            if !keys.contains(&key) {
                return Err(Error::key(
                    path,
                    format!(
                        "model `{model}` has no parameter `{key}`{}; its parameters: {}",
                        crate::error::did_you_mean(key, keys.iter().copied()),
                        keys.join(", ")
                    ),
                )
                .in_file(&file));
            }
        }
    }
    let runs = match args.shard {
        Some(s) => shard(sweep.len(), s.index, s.count),
        None => (0..sweep.len()).collect(),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.jobs.map_or(0, usize::from))
        .build()
        .map_err(|e| Error::Argument(format!("cannot start the worker threads: {e}")))?;
    let bar = ProgressBar::new(runs.len() as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "sweep [{bar:40}] {pos}/{len} runs, {elapsed_precise} elapsed, eta {eta}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    let started = Instant::now();
    let results: Vec<(String, Outcome)> = pool.install(|| {
        runs.par_iter()
            .map(|&k| {
                let result = run_line(registry, &sweep, &joints, k);
                bar.inc(1);
                result
            })
            .collect()
    });
    bar.finish_and_clear();
    let mut table = header(&sweep, &joints);
    table.push('\n');
    for (line, _) in &results {
        table.push_str(line);
        table.push('\n');
    }
    target.write(table.as_bytes())?;
    let wall = started.elapsed().as_secs_f64();
    let count = |f: fn(&Outcome) -> bool| results.iter().filter(|r| f(&r.1)).count();
    let failed = count(|o| matches!(o, Outcome::Failed(_)));
    stdout(&format!(
        "{} of {} runs{} in {wall:.2} s on {} threads ({:.1} ms per run), {} stopped early, {} failed; table in {}\n",
        runs.len(),
        sweep.len(),
        args.shard.map_or(String::new(), |s| format!(
            " (shard {}/{})",
            s.index, s.count
        )),
        pool.current_num_threads(),
        1e3 * wall / runs.len().max(1) as f64,
        count(|o| *o == Outcome::Partial),
        failed,
        out.display()
    ))?;
    // A failing member is a row; a sweep none of whose runs ran (a misspelt path in the grid,
    // say) is an error, with the table written all the same.
    match results.first() {
        Some((_, Outcome::Failed(first))) if failed == results.len() => {
            Err(Error::Argument(format!(
                "every one of the {failed} runs failed; run {}: {first} (the table is in {})",
                runs[0],
                out.display()
            )))
        }
        _ => Ok(()),
    }
}

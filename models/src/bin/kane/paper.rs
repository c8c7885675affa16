//! `kane paper`: every case study of the paper, run from `scenarios/`, with its figure sets.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

use kane_models::simulation::Report;

use crate::figures::{figures, Curves};
use crate::run::{execute, load, write};

/// Arguments of `kane paper` (help text and example: `main.rs`).
#[derive(clap::Args)]
pub struct Args {
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
    /// Directory holding the scenario files.
    #[arg(long, default_value = "scenarios")]
    pub scenarios: PathBuf,
}

/// One figure set: scenario files (dashed or not) and a title.
struct FigureSet {
    file: &'static str,
    title: &'static str,
    runs: &'static [(&'static str, &'static str, bool)],
}

const SETS: &[FigureSet] = &[
    FigureSet {
        file: "v1_small_halos",
        title: "V.I asymmetric rigid body, small L1 halos (Figs. 5-7)",
        runs: &[
            ("v1_rigid_az500_unperturbed", "Az=500km", false),
            ("v1_rigid_az1000_unperturbed", "Az=1000km", false),
            ("v1_rigid_az5000_unperturbed", "Az=5000km", false),
            ("v1_rigid_az500_perturbed", "Az=500km perturbed", true),
            ("v1_rigid_az1000_perturbed", "Az=1000km perturbed", true),
            ("v1_rigid_az5000_perturbed", "Az=5000km perturbed", true),
        ],
    },
    FigureSet {
        file: "v1_large_halos",
        title: "V.I asymmetric rigid body, large L1 halos (Figs. 9-11)",
        runs: &[
            ("v1_rigid_az10000_unperturbed", "Az=10000km", false),
            ("v1_rigid_az50000_unperturbed", "Az=50000km", false),
            ("v1_rigid_az70000_unperturbed", "Az=70000km", false),
            ("v1_rigid_az10000_perturbed", "Az=10000km perturbed", true),
            ("v1_rigid_az50000_perturbed", "Az=50000km perturbed", true),
            ("v1_rigid_az70000_perturbed", "Az=70000km perturbed", true),
        ],
    },
    FigureSet {
        file: "v2_rods_nutation",
        title: "V.II stacked rods, nutation 5 deg (Figs. 12-15)",
        runs: &[
            ("v2_rods_az500_nutation5", "Az=500km", false),
            ("v2_rods_az5000_nutation5", "Az=5000km", false),
            ("v2_rods_az10000_nutation5", "Az=10000km", false),
            ("v2_rods_az50000_nutation5", "Az=50000km", false),
        ],
    },
    FigureSet {
        file: "v2_rods_spin",
        title: "V.II spin stabilisation, Az = 5000 km (Figs. 16-19)",
        runs: &[
            ("v2_rods_az5000_nutation5", "perturbed", false),
            (
                "v2_rods_az5000_nutation5_spin0p1",
                "w spin (0.1 rad/s)",
                false,
            ),
            (
                "v2_rods_az5000_nutation5_spin10",
                "w spin (10 rad/s)",
                false,
            ),
        ],
    },
    FigureSet {
        file: "v6_sail",
        title: "VI.II locked two-body sail, L2 sail orbit a_c = 0.01 (Fig. 24)",
        runs: &[
            ("v6_sail_ac0p01_nospin", "no spin", false),
            ("v6_sail_ac0p01_spin0p1", "spin 0.1 rad/s about b1", false),
        ],
    },
];

pub fn run(args: Args) -> Result<(), String> {
    let started = Instant::now();
    // Every scenario once, in the order the sets name them.
    let mut reports: BTreeMap<&str, Report> = BTreeMap::new();
    for set in SETS {
        for &(name, _, _) in set.runs {
            if reports.contains_key(name) {
                continue;
            }
            let s = load(&args.scenarios.join(format!("{name}.json")))?;
            let report = execute(&s, name)?;
            write(
                &report,
                &args.out.join(name),
                s.name.as_deref().unwrap_or(name),
                true,
            )?;
            eprintln!(
                "{name}: {} ({:.1} s wall, {} steps)",
                report.summary.stop, report.summary.wall_time_s, report.summary.accepted_steps
            );
            reports.insert(name, report);
        }
    }
    for set in SETS {
        let curves: Vec<Curves> = set
            .runs
            .iter()
            .map(|&(name, label, _)| Curves::from_report(&reports[name], label))
            .collect();
        let dashed: Vec<bool> = set.runs.iter().map(|r| r.2).collect();
        let out = args.out.join("figures").join(set.file);
        std::fs::create_dir_all(&out)
            .map_err(|e| format!("cannot create {}: {e}", out.display()))?;
        figures(&curves, &dashed, &out, set.title)?;
    }
    println!(
        "paper case studies written to {} in {:.1} s",
        args.out.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

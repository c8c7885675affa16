//! `kane paper`: every case study of the paper, with its figure sets. The scenario files of
//! `scenarios/` are built into the program, so it runs from any directory; `--scenarios DIR`
//! reads them from a directory instead.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::run::{execute, load, outcome, write};
use crate::error::Error;
use crate::figures::{figures, Curves};
use crate::output::{note, stdout, OutDir};
use crate::registry::Registry;
use crate::scenario::Scenario;
use crate::simulation::Report;

/// Arguments of `kane paper` (help text and example: `commands/mod.rs`).
#[derive(clap::Args)]
pub struct Args {
    /// Output directory (created if missing; it must be empty unless --force).
    #[arg(long)]
    pub out: PathBuf,
    /// Replace the contents of a non-empty --out (once every case study is complete).
    #[arg(long)]
    pub force: bool,
    /// Read the scenario files from this directory instead of the built-in copies.
    #[arg(long)]
    pub scenarios: Option<PathBuf>,
}

/// The paper's scenario files as shipped in `scenarios/`, by file stem.
pub const PAPER_SCENARIOS: &[(&str, &str)] = &[
    (
        "v1_rigid_az10000_perturbed",
        include_str!("../../../scenarios/v1_rigid_az10000_perturbed.json"),
    ),
    (
        "v1_rigid_az10000_unperturbed",
        include_str!("../../../scenarios/v1_rigid_az10000_unperturbed.json"),
    ),
    (
        "v1_rigid_az1000_perturbed",
        include_str!("../../../scenarios/v1_rigid_az1000_perturbed.json"),
    ),
    (
        "v1_rigid_az1000_unperturbed",
        include_str!("../../../scenarios/v1_rigid_az1000_unperturbed.json"),
    ),
    (
        "v1_rigid_az50000_perturbed",
        include_str!("../../../scenarios/v1_rigid_az50000_perturbed.json"),
    ),
    (
        "v1_rigid_az50000_unperturbed",
        include_str!("../../../scenarios/v1_rigid_az50000_unperturbed.json"),
    ),
    (
        "v1_rigid_az5000_perturbed",
        include_str!("../../../scenarios/v1_rigid_az5000_perturbed.json"),
    ),
    (
        "v1_rigid_az5000_unperturbed",
        include_str!("../../../scenarios/v1_rigid_az5000_unperturbed.json"),
    ),
    (
        "v1_rigid_az500_perturbed",
        include_str!("../../../scenarios/v1_rigid_az500_perturbed.json"),
    ),
    (
        "v1_rigid_az500_unperturbed",
        include_str!("../../../scenarios/v1_rigid_az500_unperturbed.json"),
    ),
    (
        "v1_rigid_az70000_perturbed",
        include_str!("../../../scenarios/v1_rigid_az70000_perturbed.json"),
    ),
    (
        "v1_rigid_az70000_unperturbed",
        include_str!("../../../scenarios/v1_rigid_az70000_unperturbed.json"),
    ),
    (
        "v2_rods_az10000_nutation5",
        include_str!("../../../scenarios/v2_rods_az10000_nutation5.json"),
    ),
    (
        "v2_rods_az10000_nutation5_gstar_with_o",
        include_str!("../../../scenarios/v2_rods_az10000_nutation5_gstar_with_o.json"),
    ),
    (
        "v2_rods_az50000_nutation5",
        include_str!("../../../scenarios/v2_rods_az50000_nutation5.json"),
    ),
    (
        "v2_rods_az50000_nutation5_gstar_with_o",
        include_str!("../../../scenarios/v2_rods_az50000_nutation5_gstar_with_o.json"),
    ),
    (
        "v2_rods_az5000_nutation5",
        include_str!("../../../scenarios/v2_rods_az5000_nutation5.json"),
    ),
    (
        "v2_rods_az5000_nutation5_gstar_with_o",
        include_str!("../../../scenarios/v2_rods_az5000_nutation5_gstar_with_o.json"),
    ),
    (
        "v2_rods_az5000_nutation5_spin0p1",
        include_str!("../../../scenarios/v2_rods_az5000_nutation5_spin0p1.json"),
    ),
    (
        "v2_rods_az5000_nutation5_spin10",
        include_str!("../../../scenarios/v2_rods_az5000_nutation5_spin10.json"),
    ),
    (
        "v2_rods_az500_nutation5",
        include_str!("../../../scenarios/v2_rods_az500_nutation5.json"),
    ),
    (
        "v2_rods_az500_nutation5_gstar_with_o",
        include_str!("../../../scenarios/v2_rods_az500_nutation5_gstar_with_o.json"),
    ),
    (
        "v6_control_coupled_0p2",
        include_str!("../../../scenarios/v6_control_coupled_0p2.json"),
    ),
    (
        "v6_control_decoupled_0p2",
        include_str!("../../../scenarios/v6_control_decoupled_0p2.json"),
    ),
    (
        "v6_control_decoupled_0p2_iterated",
        include_str!("../../../scenarios/v6_control_decoupled_0p2_iterated.json"),
    ),
    (
        "v6_station_keeping_2rev",
        include_str!("../../../scenarios/v6_station_keeping_2rev.json"),
    ),
    (
        "v6_sail_ac0p01_nospin",
        include_str!("../../../scenarios/v6_sail_ac0p01_nospin.json"),
    ),
    (
        "v6_sail_ac0p01_spin0p1",
        include_str!("../../../scenarios/v6_sail_ac0p01_spin0p1.json"),
    ),
];

/// The file a scenario comes from, for messages.
fn source(dir: Option<&Path>, name: &str) -> PathBuf {
    match dir {
        Some(dir) => dir.join(format!("{name}.json")),
        None => PathBuf::from(format!("built-in {name}.json")),
    }
}

/// The scenario `name`: from `dir` if given, else the built-in copy.
fn scenario(dir: Option<&Path>, name: &str) -> Result<Scenario, Error> {
    if let Some(dir) = dir {
        return load(&dir.join(format!("{name}.json")));
    }
    let text = PAPER_SCENARIOS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, text)| *text)
        .expect("every figure set names a built-in scenario");
    Scenario::from_json(text).map_err(|e| e.in_file(&source(None, name)))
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
        file: "v2_rods_nutation_gstar_with_o",
        title: "V.II stacked rods, nutation 5 deg, G* moving with O at t = 0",
        runs: &[
            ("v2_rods_az500_nutation5_gstar_with_o", "Az=500km", false),
            ("v2_rods_az5000_nutation5_gstar_with_o", "Az=5000km", false),
            (
                "v2_rods_az10000_nutation5_gstar_with_o",
                "Az=10000km",
                false,
            ),
            (
                "v2_rods_az50000_nutation5_gstar_with_o",
                "Az=50000km",
                false,
            ),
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
    FigureSet {
        file: "v6_control",
        title: "VI.IV spinning sail, turn-and-hold from 0.2 to 0.7 rev (Figs. 25-27)",
        runs: &[
            ("v6_control_decoupled_0p2", "decoupled design", false),
            (
                "v6_control_decoupled_0p2_iterated",
                "decoupled, re-designed at every patch point",
                false,
            ),
            ("v6_control_coupled_0p2", "coupled design", false),
        ],
    },
    FigureSet {
        file: "v6_station_keeping",
        title: "Spinning sail, receding-horizon station keeping",
        runs: &[("v6_station_keeping_2rev", "station keeping", false)],
    },
];

/// Runs every case study and writes the figure sets.
pub fn run(registry: &Registry, args: Args) -> Result<(), Error> {
    let started = Instant::now();
    // Every scenario is read and checked before anything runs or is written.
    let dir = args.scenarios.as_deref();
    let mut scenarios: BTreeMap<&str, Scenario> = BTreeMap::new();
    for set in SETS {
        for &(name, _, _) in set.runs {
            if !scenarios.contains_key(name) {
                scenarios.insert(name, scenario(dir, name)?);
            }
        }
    }
    let out = OutDir::prepare(&args.out, args.force)?;
    crate::interrupt::catch();
    // Every scenario once, in the order the sets name them.
    let mut reports: BTreeMap<&str, Report> = BTreeMap::new();
    for set in SETS {
        for &(name, _, _) in set.runs {
            if reports.contains_key(name) {
                continue;
            }
            let s = &scenarios[name];
            let report = execute(registry, s, name).map_err(|e| e.in_file(&source(dir, name)))?;
            if let Err(e) = outcome(&report, name, &args.out) {
                // The staging directory is removed: --out keeps its previous contents.
                return Err(match e {
                    Error::Interrupted(_) => Error::Interrupted(format!(
                        "during {name}; nothing written, {} keeps its previous contents",
                        args.out.display()
                    )),
                    e => e.in_file(&source(dir, name)),
                });
            }
            write(
                &report,
                &out.path().join(name),
                s.name.as_deref().unwrap_or(name),
                true,
            )?;
            note(&format!(
                "{name}: {} ({:.1} s wall, {} steps)",
                report.summary.stop, report.summary.wall_time_s, report.summary.accepted_steps
            ));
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
        let fig = out.path().join("figures").join(set.file);
        std::fs::create_dir_all(&fig).map_err(|source| Error::Write {
            path: fig.display().to_string(),
            source,
        })?;
        figures(&curves, &dashed, &fig, set.title)?;
    }
    out.commit()?;
    stdout(&format!(
        "paper case studies written to {} in {:.1} s\n",
        args.out.display(),
        started.elapsed().as_secs_f64()
    ))
}

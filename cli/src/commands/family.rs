//! `kane family`: a family of orbits between two sizes, as CSV and a PNG of its projections.

use super::orbit::{bounded, MAX_AC, MAX_AMPLITUDE_KM};
use crate::error::Error;
use crate::output::{same_file, stdout, FileTarget};
use crate::plot::{family_png, PlotOrbit};
use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use kane_runtime::constants::L_STAR_KM;
use kane_runtime::cr3bp::continuation::Curve;
use kane_runtime::cr3bp::{
    halo_curve, halo_member, lyapunov_curve, member_of_size, sail_curve, Branch, Cr3bp,
    LibrationPoint, OrbitKind, PeriodicOrbit, ReferenceTrajectory,
};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::time::Duration;

/// Which family.
#[derive(Subcommand)]
pub enum FamilyCommand {
    /// Halo orbits with Az = max |z| from A to B km.
    #[command(
        after_help = "Example:\n  kane family halo --point L1 --branch northern --az-km 500..70000 --members 60 \\\n      --csv halo_l1.csv --plot halo_l1.png"
    )]
    Halo {
        /// Libration point (L1, L2 or L3).
        #[arg(long)]
        point: LibrationPoint,
        /// Branch: northern (the apex, max |z|, above the plane) or southern (its mirror).
        #[arg(long, default_value = "northern")]
        branch: Branch,
        /// Range of Az in km, as A..B.
        #[arg(long, allow_hyphen_values = true)]
        az_km: SizeRange,
        /// Number of members and where to write the CSV and the plot.
        #[command(flatten)]
        output: FamilyOutput,
    },
    /// Planar Lyapunov orbits with Ay = max |y| from A to B km.
    #[command(
        after_help = "Example:\n  kane family lyapunov --point L2 --ay-km 1000..30000 --members 40 \\\n      --csv lyap_l2.csv --plot lyap_l2.png"
    )]
    Lyapunov {
        /// Libration point (L1, L2 or L3).
        #[arg(long)]
        point: LibrationPoint,
        /// Range of Ay in km, as A..B.
        #[arg(long, allow_hyphen_values = true)]
        ay_km: SizeRange,
        /// Number of members and where to write the CSV and the plot.
        #[command(flatten)]
        output: FamilyOutput,
    },
    /// Periodic solar-sail orbits with a_c from A to B (nondimensional).
    #[command(
        after_help = "Example:\n  kane family sail --point L2 --ac 0.0001..0.0894 --members 30 \\\n      --csv sail_l2.csv --plot sail_l2.png"
    )]
    Sail {
        /// Libration point (L1, L2 or L3).
        #[arg(long, default_value = "L2")]
        point: LibrationPoint,
        /// Range of a_c, as A..B.
        #[arg(long, allow_hyphen_values = true)]
        ac: SizeRange,
        /// Number of members and where to write the CSV and the plot.
        #[command(flatten)]
        output: FamilyOutput,
    },
}

/// Where the family goes.
#[derive(Args)]
pub struct FamilyOutput {
    /// Number of members, evenly spaced in the size (1 to 1000; 1 only for a range A..A).
    #[arg(long, default_value_t = 60)]
    members: usize,
    /// CSV file to write (stdout when neither --csv nor --plot is given).
    #[arg(long)]
    csv: Option<PathBuf>,
    /// PNG file to draw.
    #[arg(long)]
    plot: Option<PathBuf>,
}

/// A size range `A..B`.
#[derive(Debug, Clone, Copy)]
pub struct SizeRange {
    lo: f64,
    hi: f64,
}

impl FromStr for SizeRange {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (a, b) = s
            .split_once("..")
            .ok_or_else(|| format!("`{s}` is not a range A..B"))?;
        let parse = |v: &str| {
            v.trim()
                .parse::<f64>()
                .map_err(|_| format!("`{v}` in `{s}` is not a number"))
        };
        let (lo, hi) = (parse(a)?, parse(b)?);
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi >= lo) {
            return Err(format!("range `{s}` must have 0 < A <= B (finite numbers)"));
        }
        Ok(Self { lo, hi })
    }
}

impl SizeRange {
    /// The upper end B.
    pub(crate) fn hi(&self) -> f64 {
        self.hi
    }

    /// `n` sizes evenly spaced from A to B (A alone for n = 1).
    pub(crate) fn targets(&self, n: usize) -> Vec<f64> {
        if n == 1 {
            return vec![self.lo];
        }
        (0..n)
            .map(|i| self.lo + (self.hi - self.lo) * i as f64 / (n - 1) as f64)
            .collect()
    }
}

/// Most members of one family: each is a differential correction (about 0.1 s).
pub const MAX_MEMBERS: usize = 1000;

/// A continued family and how to read it.
struct Built {
    curve: Curve,
    point: LibrationPoint,
    range: SizeRange,
    output: FamilyOutput,
    branch: Option<Branch>,
    label: &'static str,
    unit: f64,
}

/// Continue the requested family far enough for its range.
fn build(model: &Cr3bp, cmd: FamilyCommand) -> Result<Built, Error> {
    Ok(match cmd {
        FamilyCommand::Halo {
            point,
            branch,
            az_km,
            output,
        } => Built {
            curve: halo_curve(
                model,
                point,
                bounded("az-km", az_km.hi, MAX_AMPLITUDE_KM)? / L_STAR_KM,
            )?,
            point,
            range: az_km,
            output,
            branch: Some(branch),
            label: "Az (km)",
            unit: L_STAR_KM,
        },
        FamilyCommand::Lyapunov {
            point,
            ay_km,
            output,
        } => Built {
            curve: lyapunov_curve(
                model,
                point,
                bounded("ay-km", ay_km.hi, MAX_AMPLITUDE_KM)? / L_STAR_KM,
            )?,
            point,
            range: ay_km,
            output,
            branch: None,
            label: "Ay (km)",
            unit: L_STAR_KM,
        },
        FamilyCommand::Sail { point, ac, output } => Built {
            curve: sail_curve(model, point, bounded("ac", ac.hi, MAX_AC)?)?,
            point,
            range: ac,
            output,
            branch: None,
            label: "a_c",
            unit: 1.0,
        },
    })
}

/// Run `kane family ...`.
pub fn run(cmd: FamilyCommand) -> Result<(), Error> {
    let model = Cr3bp::default();
    let (output, range) = match &cmd {
        FamilyCommand::Halo { output, az_km, .. } => (output, az_km),
        FamilyCommand::Lyapunov { output, ay_km, .. } => (output, ay_km),
        FamilyCommand::Sail { output, ac, .. } => (output, ac),
    };
    check_members(output.members, range)?;
    let (csv_target, plot_target) = prepare_outputs(output.csv.as_deref(), output.plot.as_deref())?;
    let to_stdout = output.csv.is_none() && output.plot.is_none();
    crate::interrupt::catch();
    let spinner = ProgressBar::new_spinner().with_message("continuing the family");
    spinner.enable_steady_tick(Duration::from_millis(120));
    let built = build(&model, cmd);
    spinner.finish_and_clear();
    let Built {
        curve,
        point,
        range,
        output,
        branch,
        label,
        unit,
    } = built?;
    let targets = range.targets(output.members);
    let bar = ProgressBar::new(targets.len() as u64).with_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} ({eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_message("correcting members");
    let mut orbits = Vec::with_capacity(targets.len());
    let mut interrupted = false;
    for &t in &targets {
        if crate::interrupt::interrupted() {
            interrupted = true;
            break;
        }
        let orbit = match branch {
            Some(b) => halo_member(&curve, point, b, t / unit),
            None => member_of_size(&curve, point, t / unit),
        };
        bar.inc(1);
        match orbit {
            Ok(o) => orbits.push((t, o)),
            Err(e) => {
                bar.finish_and_clear();
                return Err(e.into());
            }
        }
    }
    bar.finish_and_clear();
    if interrupted && orbits.is_empty() {
        return Err(Error::Interrupted(
            "no member was computed; nothing written".into(),
        ));
    }
    let csv = family_csv(&orbits, label);
    if to_stdout {
        stdout(&csv)?;
    }
    if let Some(target) = csv_target {
        target.write(csv.as_bytes())?;
    }
    if let Some(target) = plot_target {
        plot(target.temporary(), point, label, &orbits)?;
        target.commit()?;
    }
    if interrupted {
        return Err(Error::Interrupted(format!(
            "{} of {} members computed and written",
            orbits.len(),
            targets.len()
        )));
    }
    Ok(())
}

/// `members` must be from 1 to [`MAX_MEMBERS`], and 1 only for a range A..A.
pub(crate) fn check_members(members: usize, range: &SizeRange) -> Result<(), Error> {
    if !(1..=MAX_MEMBERS).contains(&members) {
        return Err(Error::Argument(format!(
            "--members must be between 1 and {MAX_MEMBERS}, got {members}"
        )));
    }
    if members == 1 && range.hi > range.lo {
        return Err(Error::Argument(
            "--members 1 with a range A..B (A < B) gives no family: give at least 2 members, or the range A..A for one orbit".into(),
        ));
    }
    Ok(())
}

/// The `--csv` and `--plot` files, checked before any computation (different files, their
/// directories writable, the plot a `.png`).
pub(crate) fn prepare_outputs(
    csv: Option<&Path>,
    plot: Option<&Path>,
) -> Result<(Option<FileTarget>, Option<FileTarget>), Error> {
    if let (Some(csv), Some(png)) = (csv, plot) {
        if same_file(csv, png) {
            return Err(Error::Argument(format!(
                "--csv and --plot name the same file {}: give two different files",
                csv.display()
            )));
        }
    }
    let csv_target = csv
        .map(|p| FileTarget::prepare(p, "--csv", None))
        .transpose()?;
    let plot_target = plot
        .map(|p| FileTarget::prepare(p, "--plot", Some("png")))
        .transpose()?;
    Ok((csv_target, plot_target))
}

fn family_csv(orbits: &[(f64, PeriodicOrbit)], label: &str) -> String {
    let mut out = format!(
        "member,{label},x0,y0,z0,vx0,vy0,vz0,period,period_days,jacobi,stability_index,ay_km,az_km,ac,closure_error,jacobi_drift\n"
    );
    for (i, (size, o)) in orbits.iter().enumerate() {
        let s = o.state0;
        let _ = writeln!(
            out,
            "{i},{size},{},{},{},{},{},{},{},{},{},{},{},{},{},{:e},{}",
            s[0],
            s[1],
            s[2],
            s[3],
            s[4],
            s[5],
            o.period,
            o.period_days(),
            o.jacobi,
            o.stability_index,
            o.max_abs_y * L_STAR_KM,
            o.max_abs_z * L_STAR_KM,
            o.ac,
            o.closure_error,
            // Along a sail orbit the Jacobi constant is not an integral: left empty.
            if o.kind == OrbitKind::Sail {
                String::new()
            } else {
                format!("{:e}", o.jacobi_drift)
            }
        );
    }
    out
}

/// Points per orbit in the figure.
const PLOT_POINTS: usize = 400;

fn plot(
    path: &Path,
    point: LibrationPoint,
    label: &str,
    orbits: &[(f64, PeriodicOrbit)],
) -> Result<(), Error> {
    let mut drawn = Vec::with_capacity(orbits.len());
    for (size, o) in orbits {
        let reference = ReferenceTrajectory::periodic(o).map_err(Error::Orbit)?;
        let points = (0..=PLOT_POINTS)
            .filter_map(|k| {
                reference
                    .state(o.period * k as f64 / PLOT_POINTS as f64)
                    .ok()
            })
            .map(|s| [s[0] * L_STAR_KM, s[1] * L_STAR_KM, s[2] * L_STAR_KM])
            .collect();
        drawn.push(PlotOrbit {
            parameter: *size,
            points,
        });
    }
    let kind = format!("{:?}", orbits[0].1.kind);
    let title = format!("{kind} family about Earth-Moon {point} (rotating frame)");
    Ok(family_png(path, &title, label, &drawn)?)
}

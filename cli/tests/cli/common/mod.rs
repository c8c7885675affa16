//! Helpers shared by the reliability tests: running `kane` with a time limit, scratch
//! directories, short scenario files, and the checks every answer must pass.

#![allow(dead_code)]

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// What one run of `kane` gave.
#[derive(Debug)]
pub struct Outcome {
    /// Exit status (`None` if a signal ended it).
    pub code: Option<i32>,
    /// Standard output.
    pub stdout: String,
    /// Standard error.
    pub stderr: String,
}

impl Outcome {
    /// The one `error:` line of a failure, checked: the last line on stderr (progress notes of
    /// `kane paper` may come before it), the only one starting with `error`, no panic.
    pub fn error_line(&self) -> &str {
        assert!(
            !self.stderr.contains("panicked"),
            "kane panicked: {}",
            self.stderr
        );
        let lines: Vec<&str> = self
            .stderr
            .lines()
            .filter(|l| !l.trim().is_empty())
            .collect();
        let errors = lines.iter().filter(|l| l.starts_with("error")).count();
        assert_eq!(errors, 1, "one error line expected: {:?}", self.stderr);
        let last = lines.last().expect("a message");
        assert!(last.starts_with("error: "), "{:?}", self.stderr);
        last
    }
}

/// The kane binary.
pub fn kane() -> Command {
    Command::new(env!("CARGO_BIN_EXE_kane"))
}

/// Waits for `child` at most `limit`, killing it after; returns its outcome.
pub fn wait(mut child: Child, limit: Duration) -> Outcome {
    let started = Instant::now();
    loop {
        if child.try_wait().expect("wait works").is_some() {
            break;
        }
        if started.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("kane did not end within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let out = child.wait_with_output().expect("output");
    Outcome {
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// Runs `kane args` with `stdin` as standard input, within `limit`.
pub fn run_with(args: &[&str], stdin: &str, limit: Duration) -> Outcome {
    let mut child = kane()
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("kane runs");
    let mut input = child.stdin.take().expect("stdin");
    // A command that does not read its input may have ended already.
    let _ = input.write_all(stdin.as_bytes());
    drop(input);
    wait(child, limit)
}

/// Runs `kane args` within a minute.
pub fn run(args: &[&str]) -> Outcome {
    run_with(args, "", Duration::from_secs(120))
}

/// A fresh scratch directory for one test, removed when the test passes and kept (its path
/// printed) when it fails or [`Scratch::keep`] asks, for a look at what the program wrote.
pub struct Scratch {
    dir: PathBuf,
    keep: bool,
}

/// The scratch directories in use in this process: two tests given one name would empty each
/// other's files.
static IN_USE: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

impl Scratch {
    /// `kane-<name>-<pid>` in the system's temporary directory, emptied first (a folder left by
    /// an earlier process of the same id). Panics if another live `Scratch` has the name.
    pub fn new(name: &str) -> Scratch {
        let dir = std::env::temp_dir().join(format!("kane-{name}-{}", std::process::id()));
        {
            let mut in_use = IN_USE.lock().unwrap_or_else(|e| e.into_inner());
            assert!(
                !in_use.contains(&dir),
                "two tests use the scratch name {name}"
            );
            in_use.push(dir.clone());
        }
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Scratch { dir, keep: false }
    }

    /// Keeps the directory after the test, its path printed.
    pub fn keep(&mut self) {
        self.keep = true;
    }
}

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.dir
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.dir
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if std::thread::panicking() {
            eprintln!("kept the failed test's files in {}", self.dir.display());
        } else if self.keep {
            eprintln!("kept {}", self.dir.display());
        } else {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
        let mut in_use = IN_USE.lock().unwrap_or_else(|e| e.into_inner());
        in_use.retain(|d| d != &self.dir);
    }
}

/// A fresh scratch directory for one reliability test (see [`Scratch`]).
pub fn scratch(name: &str) -> Scratch {
    Scratch::new(&format!("rel-{name}"))
}

/// The repository's scenario `name` as JSON.
pub fn scenario_json(name: &str) -> serde_json::Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../scenarios")
        .join(format!("{name}.json"));
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// A short valid scenario (stacked rods about a 5000 km L1 halo, 0.01 revolutions).
pub fn short_scenario() -> serde_json::Value {
    let mut v = scenario_json("v2_rods_az5000_nutation5_spin0p1");
    v["duration"] = serde_json::json!({"revolutions": 0.01});
    v["output"] = serde_json::json!({"interval_revolutions": 0.001});
    v
}

/// Writes `v` to `dir/name.json` and returns the path.
pub fn write_scenario(dir: &Path, name: &str, v: &serde_json::Value) -> String {
    let path = dir.join(format!("{name}.json"));
    std::fs::write(&path, v.to_string()).unwrap();
    path.to_string_lossy().into_owned()
}

/// Reads `dir/summary.json`.
pub fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

/// Checks that `dir/trajectory.csv` is complete: a header and rows of as many numbers.
pub fn assert_complete_table(dir: &Path) -> usize {
    let text = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    assert!(text.ends_with('\n'), "trajectory.csv is truncated");
    let mut lines = text.lines();
    let columns = lines.next().expect("a header").split(',').count();
    let mut rows = 0;
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), columns, "a short row: {line}");
        for c in cells {
            c.parse::<f64>()
                .unwrap_or_else(|_| panic!("not a number: {c}"));
        }
        rows += 1;
    }
    assert!(rows >= 1);
    rows
}

//! The one error type of the command line: every failure is one of these, printed as one
//! `error: ...` line with exit code 1.

use kane_runtime::coupled::CoupledError;
use kane_runtime::cr3bp::OrbitError;
use kane_runtime::display::rounded;

use crate::plot::PlotError;

/// Why a command failed.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Malformed JSON or a value of the wrong shape; `what` names the input, with the key path
    /// where known.
    #[error("{what}: {message}")]
    Json {
        /// The input (`scenario file`, `request is not valid JSON for kane derivative`, ...).
        what: String,
        /// serde's message.
        message: String,
    },
    /// A bad value of a named key.
    #[error("key `{key}`: {problem}")]
    Key {
        /// The key path (`initial.orientation.euler_321_deg`).
        key: String,
        /// What is wrong with it.
        problem: String,
    },
    /// A model name nobody registered.
    #[error("unknown model `{name}`; registered models: {known}{hint}")]
    UnknownModel {
        /// The name asked for.
        name: String,
        /// `; did you mean `x`?` for a registered name close to it, or nothing.
        hint: String,
        /// The registered names.
        known: String,
    },
    /// A parameter the model needs and the input lacks.
    #[error("model `{model}` is missing parameter `{key}` (expected: {expected})")]
    MissingParameter {
        /// The model's registered name.
        model: String,
        /// The missing parameter.
        key: String,
        /// Every parameter the input must give.
        expected: String,
    },
    /// A parameter the model does not have.
    #[error("model `{model}` has no parameter `{key}` (expected: {expected}){hint}")]
    UnknownParameter {
        /// The model's registered name.
        model: String,
        /// The unknown parameter.
        key: String,
        /// `; did you mean `x`?` for a parameter close to it, or nothing.
        hint: String,
        /// Every parameter the input must give.
        expected: String,
    },
    /// The frame-rate parameter given as a parameter: kane sets it from the reference.
    #[error("`{key}` of model `{model}` is the rotation rate of its reference frame, which kane sets from the reference orbit; remove it from the parameters")]
    RateParameter {
        /// The model's registered name.
        model: String,
        /// The rate parameter.
        key: String,
    },
    /// A body with a mass that is not positive.
    #[error("mass of body {body} must be positive, found {} kg", rounded(*.value))]
    Mass {
        /// The body's name.
        body: String,
        /// Its mass (kg).
        value: f64,
    },
    /// A joint's spring with a negative stiffness (a sign slip: a spring stores energy).
    #[error("the spring on joint coordinate `{coordinate}` has a negative stiffness, {} {unit}: a spring stores energy, so its `spring` must not be negative", rounded(*.stiffness))]
    Spring {
        /// The joint coordinate's name.
        coordinate: String,
        /// Its stiffness (N m/rad or N/m).
        stiffness: f64,
        /// `N m/rad` or `N/m`.
        unit: &'static str,
    },
    /// A joint's damper with a negative coefficient (a sign slip: a damper takes energy out).
    #[error("the damper on joint speed `{speed}` has a negative coefficient, {} {unit}: a damper takes energy out, so its `damper` must not be negative", rounded(*.coefficient))]
    Damper {
        /// The joint speed's name.
        speed: String,
        /// Its coefficient (N m s/rad or N s/m).
        coefficient: f64,
        /// `N m s/rad` or `N s/m`.
        unit: &'static str,
    },
    /// Principal inertias that no body can have.
    #[error("principal inertias of body {body} ({}, {}, {}) kg m^2 {}", rounded(*.i1), rounded(*.i2), rounded(*.i3), if *.i1 < 0.0 || *.i2 < 0.0 || *.i3 < 0.0 { "include a negative one: a moment of inertia is not negative" } else { "violate the triangle inequality (each at most the sum of the other two)" })]
    Triangle {
        /// The body's name.
        body: String,
        /// I11 (kg m^2).
        i1: f64,
        /// I22 (kg m^2).
        i2: f64,
        /// I33 (kg m^2).
        i3: f64,
    },
    /// A derivative that is not finite; the cause as far as it is known.
    #[error("the derivative is not finite at this state: {0}")]
    NotFinite(String),
    /// A body inside the Earth or the Moon, where point-mass gravity is singular.
    #[error("body {body} is inside {primary}: {} km from its center (radius {} km), where gravity is singular; check the reference state and the offsets", rounded(*.distance_km), rounded(*.radius_km))]
    InsidePrimary {
        /// The body's name.
        body: String,
        /// `the Earth` or `the Moon`.
        primary: String,
        /// Distance of the body's center of mass from the primary's center (km).
        distance_km: f64,
        /// The primary's radius (km).
        radius_km: f64,
    },
    /// A reference orbit that could not be computed.
    #[error("reference orbit: {0}")]
    Orbit(#[from] OrbitError),
    /// The coupled simulation failed.
    #[error(transparent)]
    Coupled(#[from] CoupledError),
    /// A turn-and-hold control problem that cannot be set up, flown or solved.
    #[error("control: {0}")]
    Control(#[from] kane_runtime::control::ControlError),
    /// A stability analysis failed.
    #[error(transparent)]
    Stability(#[from] kane_runtime::stability::StabilityError),
    /// A bad argument value that clap cannot check by itself.
    #[error("{0}")]
    Argument(String),
    /// Reading a file failed.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// Writing a file failed.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// Drawing failed.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// Standard output was closed by its reader (`| head`): the command ends quietly.
    #[error("standard output closed")]
    BrokenPipe,
    /// The command was interrupted (SIGINT, SIGTERM); the message says what was kept.
    #[error("interrupted: {0}")]
    Interrupted(String),
    /// A run ended early by a guard (a collision, the step budget, ...); its partial results
    /// were written.
    #[error("{0}")]
    Incomplete(String),
    /// An error inside one named input file.
    #[error("{path}: {source}")]
    InFile {
        /// The file.
        path: String,
        /// What is wrong in it.
        source: Box<Error>,
    },
}

/// Exit status of a run that ended early by a guard, with its partial results written.
pub const INCOMPLETE_STATUS: u8 = 3;

/// Parses `text` (a leading UTF-8 byte-order mark, which some editors write, ignored) as a
/// `T`; a type error names the key path (`key `initial.joints.hinge_deg`: ...`), `what` names
/// the input (`scenario file`).
pub fn parse_json<T: serde::de::DeserializeOwned>(text: &str, what: &str) -> Result<T, Error> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let json = |message: String| Error::Json {
        what: what.into(),
        message,
    };
    let mut de = serde_json::Deserializer::from_str(text);
    let value = serde_path_to_error::deserialize(&mut de).map_err(|e| keyed(e, what))?;
    de.end().map_err(|e| json(e.to_string()))?;
    Ok(value)
}

/// The same for a document already parsed (one a program built, so a message names the key
/// path alone: a line and column would point into text nobody wrote).
pub fn parse_value<T: serde::de::DeserializeOwned>(
    value: serde_json::Value,
    what: &str,
) -> Result<T, Error> {
    serde_path_to_error::deserialize(value).map_err(|e| keyed(e, what))
}

/// A deserialisation error of `what` with its key path and, for a misspelt name, the nearest.
fn keyed<E: std::fmt::Display>(e: serde_path_to_error::Error<E>, what: &str) -> Error {
    // `?` is a key the parser had not read yet (the text ended inside a map, say): the path
    // stops before it.
    let path = e.path().to_string();
    let path = path.trim_end_matches(".?");
    let inner = with_suggestion(&e.into_inner().to_string());
    Error::Json {
        what: what.into(),
        message: if path == "." || path == "?" {
            inner
        } else {
            format!("key `{path}`: {inner}")
        },
    }
}

/// `; did you mean `x`?` when one of `candidates` is close to `name`, otherwise nothing.
pub fn did_you_mean<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> String {
    let candidates: Vec<&str> = candidates.into_iter().collect();
    // No list: the messages list the candidates themselves.
    kane_names::hint(name, &candidates, 0, |_| String::new())
}

/// serde's "unknown field `duraton`, expected one of `name`, ..., `duration`" (or "unknown
/// variant") with "; did you mean `duration`?" added when a candidate is close.
fn with_suggestion(message: &str) -> String {
    let quoted = |text: &str| -> Vec<String> {
        text.split('`')
            .skip(1)
            .step_by(2)
            .map(str::to_string)
            .collect()
    };
    let Some(rest) = ["unknown field `", "unknown variant `"]
        .iter()
        .find_map(|head| message.split_once(head).map(|(_, rest)| rest))
    else {
        return message.to_string();
    };
    let Some((name, tail)) = rest.split_once('`') else {
        return message.to_string();
    };
    let candidates = tail
        .split_once("expected")
        .map(|(_, c)| quoted(c))
        .unwrap_or_default();
    let hint = did_you_mean(name, candidates.iter().map(String::as_str));
    format!("{message}{hint}")
}

impl Error {
    /// The exit status of this error: 0 for a closed standard output, 130 for an interrupt,
    /// 3 for an incomplete run, 1 otherwise.
    pub fn exit_status(&self) -> u8 {
        match self {
            Error::BrokenPipe => 0,
            Error::Interrupted(_) => crate::interrupt::INTERRUPTED_STATUS,
            Error::Incomplete(_) => INCOMPLETE_STATUS,
            Error::InFile { source, .. } => source.exit_status(),
            _ => 1,
        }
    }

    /// A bad value of a named key.
    pub fn key(key: &str, problem: impl Into<String>) -> Error {
        Error::Key {
            key: key.to_string(),
            problem: problem.into(),
        }
    }

    /// This error, said to be in the file `path`.
    pub fn in_file(self, path: &std::path::Path) -> Error {
        Error::InFile {
            path: path.display().to_string(),
            source: Box::new(self),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::parse_json;

    /// Every number in a scenario, request or sweep file is the double nearest its decimal (as
    /// Python, C's strtod and Rust's `str::parse` read it), so a value means the same double in
    /// every tool that reads the file. serde_json's default parser can be a unit in the last
    /// place off; its `float_roundtrip` feature makes it exact. Without it, three of these read
    /// 1 ulp off: `1.7896165993117125e-16` (a figure kane itself wrote to summary.json),
    /// `2.2250738585072011e-308` and `123456789.12345679`; the others, shortest round-trip forms
    /// of awkward doubles and constants kane's files hold, guard the rest.
    #[test]
    fn numbers_parse_to_the_nearest_double() {
        for text in [
            "1.7896165993117125e-16",
            "0.012150585609624",
            "2.6616995272150692e-6",
            "0.8369151323643023",
            "1.0000000000000002",
            "9007199254740993",
            "2.2250738585072011e-308",
            "4.9406564584124654e-324",
            "1.7976931348623157e308",
            "0.30000000000000004",
            "123456789.12345679",
            "-7.083e-3",
        ] {
            let read: Vec<f64> = parse_json(&format!("[{text}]"), "test").unwrap();
            let want: f64 = text.parse().unwrap();
            assert_eq!(read[0].to_bits(), want.to_bits(), "{text}");
        }
    }
}

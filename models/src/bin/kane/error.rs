//! Errors of the command-line program.

use kane_runtime::cr3bp::OrbitError;

/// Why a command failed.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Orbit construction failed.
    #[error(transparent)]
    Orbit(#[from] OrbitError),
    /// A bad argument value that clap cannot check by itself.
    #[error("{0}")]
    Argument(String),
    /// Writing a file failed.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// Drawing failed.
    #[error(transparent)]
    Plot(#[from] kane_models::plot::PlotError),
    /// JSON encoding failed.
    #[error(transparent)]
    Json(#[from] serde_json::Error),
}

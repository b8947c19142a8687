//! # hydrofrac — hydraulic-fracturing scenes
//!
//! The root package of the workspace: it composes the library crates
//! (`hydrofrac-topo`, `-ppr`, `-fem`, `-lbm`, `-lubrication`, `-coupling`,
//! `-analytic`) into whole scenes — scene files, builders, output writers and the
//! comparison with reference solutions. The libraries themselves never depend on it.

#![warn(missing_docs)]

use std::path::PathBuf;
use thiserror::Error;

pub mod compare;
pub mod kgd;
pub mod output;
pub mod scene;
pub mod scene_fluid;

/// Errors raised while loading a scene or writing its outputs.
#[derive(Debug, Error)]
pub enum SceneError {
    /// A scene parameter outside its admissible range.
    #[error("scene key `{key}` = {value}: {bound}")]
    Parameter {
        /// The TOML key of the parameter.
        key: &'static str,
        /// The rejected value.
        value: f64,
        /// The bound it violates.
        bound: &'static str,
    },
    /// An output file could not be written.
    #[error("writing {path}: {source}")]
    Io {
        /// The file being written.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A plot could not be drawn.
    #[error("plotting {path}: {message}")]
    Plot {
        /// The file being written.
        path: PathBuf,
        /// What the plotting backend reported.
        message: String,
    },
    /// A scene file that is not valid TOML or misses or misnames a key.
    #[error("scene file: {message}")]
    Toml {
        /// The parser's message, which names the key and the line.
        message: String,
    },
    /// A row or field whose length does not match its table or mesh.
    #[error("table has {columns} columns (or entries) but {values} values were given")]
    Table {
        /// Expected length.
        columns: usize,
        /// Given length.
        values: usize,
    },
}

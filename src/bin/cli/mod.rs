//! What the binaries share: loading a scenario with errors that name the
//! file, and writing output files atomically.

use std::path::{Path, PathBuf};

use cagecheck::scenario::{Object, Scenario};

/// A failure to report: its message, and the exit code (2 for bad input).
pub struct Failure {
    pub code: i32,
    pub message: String,
}

impl Failure {
    /// Bad input: exit code 2.
    pub fn input(message: impl Into<String>) -> Self {
        Failure {
            code: 2,
            message: message.into(),
        }
    }
}

/// Reads and checks a scenario file.
pub fn load_scenario(path: &Path) -> Result<Scenario, Failure> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Failure::input(format!("{}: cannot read: {e}", path.display())))?;
    Scenario::parse(&text).map_err(|e| Failure::input(format!("{}: {e}", path.display())))
}

/// Reads a scenario and its object; a mesh file is read relative to the
/// scenario's folder.
pub fn load_object(path: &Path) -> Result<(Scenario, Object), Failure> {
    let scenario = load_scenario(path)?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let object = scenario
        .object(|name| {
            std::fs::read(dir.join(name)).map_err(|e| format!("{}: {e}", dir.join(name).display()))
        })
        .map_err(|e| Failure::input(format!("{}: {e}", path.display())))?;
    Ok((scenario, object))
}

/// Writes `bytes` to `path` through a temporary file in the same folder and
/// a rename, so readers never see a partial file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Failure> {
    let fail = |e: std::io::Error| Failure {
        code: 1,
        message: format!("{}: cannot write: {e}", path.display()),
    };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(fail)?;
    }
    let mut tmp: PathBuf = path.to_path_buf();
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    tmp.set_file_name(format!(".{name}.{}.tmp", std::process::id()));
    std::fs::write(&tmp, bytes).map_err(fail)?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        fail(e)
    })
}

/// Runs `main`, printing a failure to stderr and exiting with its code.
pub fn run(main: impl FnOnce() -> Result<(), Failure>) {
    if let Err(f) = main() {
        eprintln!("error: {}", f.message);
        std::process::exit(f.code);
    }
}

//! What the binaries share: loading a scenario with errors that name the
//! file, atomic writes, and one way to end: a typed [`Failure`] carrying its
//! exit code.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use cagecheck::object::Object;
use cagecheck::scenario::Scenario;
use cagecheck::solve::{Pass, Stage};
use cagecheck::tally::Count;

/// Why a command stopped.
#[derive(Debug)]
pub enum Failure {
    /// Bad input (a file, a flag, a scenario): exit code 2.
    Input(String),
    /// The command could not finish its work (writing a file, encoding a
    /// report): exit code 1.
    Output(String),
    /// Standard output was closed by its reader (`cage query … | head`):
    /// nothing more to say, exit code 0.
    ClosedOutput,
}

impl Failure {
    /// Bad input: exit code 2.
    pub fn input(message: impl Into<String>) -> Self {
        Failure::Input(message.into())
    }

    /// A failure to produce output: exit code 1.
    pub fn output(message: impl Into<String>) -> Self {
        Failure::Output(message.into())
    }

    /// A failed write to standard output; a closed pipe ends quietly.
    pub fn stdout(e: std::io::Error) -> Self {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            Failure::ClosedOutput
        } else {
            Failure::Output(format!("cannot write output: {e}"))
        }
    }

    /// The message, for failures that have one.
    pub fn message(&self) -> &str {
        match self {
            Failure::Input(m) | Failure::Output(m) => m,
            Failure::ClosedOutput => "",
        }
    }
}

/// Ends a command: a failure is printed to stderr (but a closed output is
/// not) and mapped to its exit code.
pub fn exit(result: Result<ExitCode, Failure>) -> ExitCode {
    match result {
        Ok(code) => code,
        Err(Failure::ClosedOutput) => ExitCode::SUCCESS,
        Err(f) => {
            let code = if matches!(f, Failure::Input(_)) { 2 } else { 1 };
            // stderr may be closed too; there is nowhere else to say it.
            let _ = writeln!(std::io::stderr(), "error: {}", f.message());
            ExitCode::from(code)
        }
    }
}

/// Reads and checks a scenario file.
pub fn load_scenario(path: &Path) -> Result<Scenario, Failure> {
    let mesh = path.extension().and_then(|x| x.to_str()).is_some_and(|x| {
        ["obj", "off", "stl"]
            .iter()
            .any(|m| x.eq_ignore_ascii_case(m))
    });
    if mesh {
        let name = path.file_name().unwrap_or_default().to_string_lossy();
        return Err(Failure::input(format!(
            "{}: a mesh, not a scenario; name it in a scenario file (TOML) beside it: \
             [object] mesh = \"{name}\"",
            path.display()
        )));
    }
    let text = std::fs::read_to_string(path)
        .map_err(|e| Failure::input(format!("{}: cannot read: {e}", path.display())))?;
    Scenario::parse(&text).map_err(|e| Failure::input(format!("{}: {e}", path.display())))
}

/// Reads a scenario and its object; mesh files are read relative to the
/// scenario's folder. `strict` refuses a mesh that needs repair, whatever
/// the scenario says.
pub fn load_object(path: &Path, strict: bool) -> Result<(Scenario, Object), Failure> {
    let mut scenario = load_scenario(path)?;
    scenario.object.strict |= strict;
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
    let fail =
        |e: std::io::Error| Failure::output(format!("{}: cannot write: {e}", path.display()));
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| {
            Failure::output(format!(
                "{}: cannot write: cannot make the folder {}: {e}",
                path.display(),
                dir.display()
            ))
        })?;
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

/// A count in words: 950, 12.3k, 4.56M.
pub fn count(n: f64) -> String {
    if n >= 1e9 {
        format!("{:.2}G", n / 1e9)
    } else if n >= 1e6 {
        format!("{:.2}M", n / 1e6)
    } else if n >= 1e4 {
        format!("{:.1}k", n / 1e3)
    } else {
        format!("{n:.0}")
    }
}

/// What a pass's progress lines start with: nothing for the answer,
/// `bracket: ` for the outer approximation.
pub fn pass_prefix(pass: Pass) -> &'static str {
    match pass {
        Pass::Answer => "",
        Pass::Bracket => "bracket: ",
    }
}

/// A stage starting, in words: its pass, its name and, when known, its
/// work (`bracket: edge weights (1.52M edges)`).
pub fn stage_started(pass: Pass, stage: Stage, work: Option<usize>) -> String {
    let work = match (work, stage.unit()) {
        (Some(n), Some(unit)) => format!(" ({} {unit})", count(n as f64)),
        _ => String::new(),
    };
    format!("{}{}{work}", pass_prefix(pass), stage.name())
}

/// A running stage's count, in words: its pass, its name, the count (of how
/// many, when known) and its rate (`stretching: 1.20M of 3.31M faces (36%),
/// 902.1k faces/s`).
pub fn stage_running(pass: Pass, stage: Stage, c: Count) -> String {
    let unit = c.unit.name();
    let of = match c.of {
        Some(of) if of > 0 => format!(
            " of {} {unit} ({:.0}%)",
            count(of as f64),
            (100.0 * c.done as f64 / of as f64).floor()
        ),
        _ => format!(" {unit}"),
    };
    let secs = c.elapsed.as_secs_f64();
    let rate = if secs > 0.0 {
        format!(", {} {unit}/s", count(c.done as f64 / secs))
    } else {
        String::new()
    };
    format!(
        "{}{}: {}{of}{rate}",
        pass_prefix(pass),
        stage.name(),
        count(c.done as f64)
    )
}

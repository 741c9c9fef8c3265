//! What the commands share in writing: the check that an output can be
//! written before the work, atomic files or standard output, JSON, warnings
//! and the timings of phases.

use crate::error::CliError;
use std::path::Path;
use vorocage::report::{write_atomic, write_atomic_with};

/// Fails unless a file can be written at `path`: checked before the work,
/// so that a long run does not end in a path that cannot be created.
pub fn check_writable(path: &Path) -> Result<(), CliError> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let name = path
        .file_name()
        .map_or("out".into(), |n| n.to_string_lossy().into_owned());
    if !dir.is_dir() {
        return Err(CliError::usage(format!(
            "{}: the folder {} does not exist",
            path.display(),
            dir.display()
        )));
    }
    let probe = dir.join(format!(".{name}.probe-{}", std::process::id()));
    std::fs::write(&probe, b"")
        .map_err(|e| CliError::usage(format!("{}: cannot write here: {e}", path.display())))?;
    let _ = std::fs::remove_file(&probe);
    if path.is_dir() {
        return Err(CliError::usage(format!(
            "{}: is a folder, not a file",
            path.display()
        )));
    }
    Ok(())
}

/// [`check_writable`] for each path given.
pub fn check_all_writable<'a>(
    paths: impl IntoIterator<Item = &'a std::path::PathBuf>,
) -> Result<(), CliError> {
    paths.into_iter().try_for_each(|p| check_writable(p))
}

/// `value` as pretty JSON with a final newline, written atomically.
pub fn write_json(out: &Path, value: &impl serde::Serialize) -> Result<(), CliError> {
    let mut text = serde_json::to_string_pretty(value).expect("results serialise");
    text.push('\n');
    emit(Some(out), &text)
}

/// Writes `text` atomically to `out`, or to standard output.
pub fn emit(out: Option<&Path>, text: &str) -> Result<(), CliError> {
    match out {
        Some(path) => write_atomic(path, text.as_bytes())
            .map_err(|e| CliError::data(format!("{}: cannot write: {e}", path.display()))),
        None => {
            print!("{text}");
            Ok(())
        }
    }
}

/// Why a [`write_out`] writer stopped: a failed write (told with where it
/// went), or its own error (told as it is).
pub enum Failure {
    Io(std::io::Error),
    Said(CliError),
}

impl From<std::io::Error> for Failure {
    fn from(e: std::io::Error) -> Failure {
        Failure::Io(e)
    }
}

/// Runs `write` on `out`, written atomically, or on standard output.
pub fn write_out(
    out: Option<&Path>,
    write: impl FnOnce(&mut dyn std::io::Write) -> Result<(), Failure>,
) -> Result<(), CliError> {
    let mut said = None;
    let io = |w: &mut dyn std::io::Write| {
        write(w).map_err(|f| match f {
            Failure::Io(e) => e,
            Failure::Said(error) => {
                let e = std::io::Error::other(error.error.clone());
                said = Some(error);
                e
            }
        })
    };
    let written = match out {
        Some(path) => write_atomic_with(path, io),
        None => io(&mut std::io::BufWriter::new(std::io::stdout().lock())),
    };
    written.map_err(|e| {
        said.unwrap_or_else(|| {
            CliError::data(match out {
                Some(path) => format!("{}: cannot write: {e}", path.display()),
                None => format!("standard output: {e}"),
            })
        })
    })
}

/// Says what is doubtful in an input but not wrong, on standard error.
pub fn warn(what: impl std::fmt::Display) {
    eprintln!("vorocage: warning: {what}");
}

/// Says that a log held clusters twice (the same bytes, read once).
pub fn warn_duplicates(duplicates: usize) {
    if duplicates > 0 {
        warn(format!(
            "{duplicates} cluster record{} appeared twice in the log, the same bytes each time (two runs wrote it at once); each is read once",
            if duplicates == 1 { "" } else { "s" }
        ));
    }
}

/// "1 thread", "2 threads".
pub fn threads_phrase(threads: usize) -> String {
    format!("{threads} thread{}", if threads == 1 { "" } else { "s" })
}

/// Wall time and peak resident memory of each phase, on standard error.
pub struct Phases {
    on: bool,
    start: std::time::Instant,
}

impl Phases {
    pub fn new(on: bool) -> Phases {
        Phases {
            on,
            start: std::time::Instant::now(),
        }
    }

    pub fn done(&mut self, phase: &str) {
        if self.on {
            let peak = peak_memory_mib().map_or("?".to_string(), |m| format!("{m:.0}"));
            eprintln!(
                "timing {phase}: {:.3} s, peak memory so far {peak} MiB",
                self.start.elapsed().as_secs_f64()
            );
            self.start = std::time::Instant::now();
        }
    }
}

/// Peak resident set size of this process (Linux), in MiB.
fn peak_memory_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

//! The one error of the command line: a message and an exit code. Each
//! library error becomes one here, with the library's remedy spelled as
//! the flag that gets past it.

use vorocage::analyze::{AnalyzeError, Remedy, Warning};
use vorocage::ensemble::{ConfigError, EnsembleError};
use vorocage::io::ReadError;
use vorocage::report::study::ReportError;
use vorocage::study::StudyError;

/// A failed command: what to say and the code to exit with.
#[derive(Debug)]
pub struct CliError {
    pub error: String,
    pub exit_code: u8,
}

/// The exit code of a command given wrong arguments, as clap's own usage
/// errors exit.
const USAGE: u8 = 2;
/// The exit code of a command whose input or work failed.
const DATA: u8 = 1;

impl CliError {
    /// Arguments that do not fit together or are out of range.
    pub fn usage(error: impl Into<String>) -> CliError {
        CliError {
            error: error.into(),
            exit_code: USAGE,
        }
    }

    /// Says what failed on standard error; the code to exit with.
    pub fn told(self) -> std::process::ExitCode {
        eprintln!("vorocage: {}", self.error);
        std::process::ExitCode::from(self.exit_code)
    }

    /// An input that cannot be used, or work that failed.
    pub fn data(error: impl Into<String>) -> CliError {
        CliError {
            error: error.into(),
            exit_code: DATA,
        }
    }
}

/// Messages built by the commands themselves (the value parsers' are
/// clap's) are about the input.
impl From<String> for CliError {
    fn from(error: String) -> CliError {
        CliError::data(error)
    }
}

/// The options of `analyze` as the command line spells them.
fn flag(remedy: Remedy) -> &'static str {
    match remedy {
        Remedy::Diameter => "--diameter D",
        Remedy::BoxOrFinite => "--box L or --finite",
        Remedy::Margin => "--margin",
        Remedy::Soft => "--soft",
    }
}

impl From<AnalyzeError> for CliError {
    fn from(e: AnalyzeError) -> CliError {
        match e {
            AnalyzeError::ContactTol(t) => {
                CliError::usage(format!("--contact-tol must be in (0, 1), got {t}"))
            }
            AnalyzeError::Margin(m) => {
                CliError::usage(format!("--margin must be finite and not negative, got {m}"))
            }
            AnalyzeError::NoFrames { name, count } => CliError::usage(format!(
                "{name}: --frames selects none of its {count} frames"
            )),
            e => match e.remedy() {
                Some(r) => CliError::data(format!("{e} ({})", flag(r))),
                None => CliError::data(e.to_string()),
            },
        }
    }
}

/// A warning with the flag that silences it.
pub fn with_flag(w: &Warning) -> String {
    match w {
        Warning::Overlaps { .. } => format!("{w} ({})", flag(Remedy::Soft)),
        Warning::FirstFrameOnly { .. } => format!("{w} (--frames all for every one)"),
        Warning::OutsideBox { .. } => w.to_string(),
        Warning::ScaledByInfo { .. } => format!("{w} (--diameter sets them instead)"),
        Warning::NoContacts { .. } => format!("{w} (--diameter, --contact-tol)"),
    }
}

impl From<ReadError> for CliError {
    fn from(e: ReadError) -> CliError {
        CliError::data(match e {
            ReadError::SpheresAsPoints(e) => {
                format!("{e} (spheres as x y z r: --radii gives their Laguerre cells)")
            }
            ReadError::PartlyPeriodic { name, boundary } => format!(
                "{name}: {boundary}: boxes periodic in some axes only are not supported; pass --box to make all three periodic"
            ),
            ReadError::NoSizes { name } => format!(
                "{name}: --radii: the file gives no sphere sizes (a radius or diameter column)"
            ),
            e => e.to_string(),
        })
    }
}

/// An ensemble error, with the flag that chooses another output file.
impl From<EnsembleError> for CliError {
    fn from(e: EnsembleError) -> CliError {
        CliError::data(if matches!(e, EnsembleError::Locked(_)) {
            format!("{e} (--wait waits; --out chooses another)")
        } else if e.another_output_helps() {
            format!("{e} (--out)")
        } else {
            e.to_string()
        })
    }
}

/// The library's option names, as the command line spells them.
impl From<ConfigError> for CliError {
    fn from(e: ConfigError) -> CliError {
        let spelled = |option: &str| option.replace('_', "-");
        CliError::usage(match e {
            ConfigError::NotForMethod {
                option,
                applies,
                method,
            } => format!(
                "--{} applies to --method {applies}, not {method}",
                spelled(option)
            ),
            ConfigError::OutOfRange {
                option,
                range,
                value,
            } => format!("--{} must be in {range}, got {value}", spelled(option)),
        })
    }
}

impl From<ReportError> for CliError {
    fn from(e: ReportError) -> CliError {
        CliError::data(e.to_string())
    }
}

/// A study's error, with the way to give a reference the options it needs.
impl From<StudyError> for CliError {
    fn from(e: StudyError) -> CliError {
        match e {
            StudyError::Reference { path, source } => {
                let name = path.display();
                let told = CliError::from(source).error;
                CliError::data(format!(
                    "{told} (for a reference that needs options, run `vorocage analyze {name} ... --out FILE.json` and give FILE.json to --reference)"
                ))
            }
            StudyError::Ensemble(e) => e.into(),
            e => CliError::data(e.to_string()),
        }
    }
}

//! Command-line interface: clap commands, exit codes, terminal summaries.
//!
//! Exit codes: 0 success; 2 bad input (problem file, arguments, a configuration the physics
//! rejects such as a detent force above the peak thrust); 1 a numerical failure (integration
//! error) or an output that could not be written.

mod simulate;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser, Debug)]
#[command(
    name = "launchopt",
    version,
    about = "Launchers as passive controllers: simulate and optimise launcher/rocket systems"
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Fly one launcher/rocket system from ignition to the end condition.
    Simulate {
        /// Problem file (TOML).
        problem: PathBuf,
        /// Write the trajectory (summary + samples) as JSON.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write the samples as CSV.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Lock every launcher degree of freedom.
        #[arg(long)]
        rigid: bool,
        /// Remove the rocket's imperfections.
        #[arg(long)]
        nominal: bool,
        /// Set a numeric problem key, e.g. --set launcher.frequency_hz=36 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
}

/// An error with its exit code.
pub struct Failure {
    pub code: u8,
    pub message: String,
}

impl Failure {
    pub fn input(message: impl Into<String>) -> Self {
        Failure {
            code: 2,
            message: message.into(),
        }
    }
    pub fn runtime(message: impl Into<String>) -> Self {
        Failure {
            code: 1,
            message: message.into(),
        }
    }
}

impl From<crate::sim::trajectory::SimError> for Failure {
    fn from(e: crate::sim::trajectory::SimError) -> Self {
        use crate::sim::trajectory::SimError as S;
        match e {
            S::Integration { .. } => Failure::runtime(e.to_string()),
            _ => Failure::input(e.to_string()),
        }
    }
}

/// Parse `KEY=VALUE` overrides.
pub fn parse_sets(sets: &[String]) -> Result<Vec<(String, f64)>, Failure> {
    sets.iter()
        .map(|s| {
            let (k, v) = s
                .split_once('=')
                .ok_or_else(|| Failure::input(format!("--set '{s}': expected KEY=VALUE")))?;
            let x: f64 = v
                .trim()
                .parse()
                .map_err(|_| Failure::input(format!("--set '{s}': '{v}' is not a number")))?;
            Ok((k.trim().to_string(), x))
        })
        .collect()
}

pub fn run() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Simulate {
            problem,
            out,
            csv,
            rigid,
            nominal,
            set,
        } => simulate::run(
            &problem,
            out.as_deref(),
            csv.as_deref(),
            rigid,
            nominal,
            &set,
        ),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("error: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}

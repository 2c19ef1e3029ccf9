//! The twophase command line: parse, call the library, print. Each subcommand is one variant of
//! [`Commands`] and one function; errors end the process with exit code 2.

use anyhow::Context;
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "twophase", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Commands,
}

#[derive(Subcommand)]
enum Commands {
    /// Compare two results directories and report their agreement.
    ///
    /// Exit code 0: every gated tolerance holds (or nothing is gated); 1: a tolerance fails;
    /// 2: unusable input.
    Compare(CompareArgs),
}

#[derive(Args)]
struct CompareArgs {
    /// The first results directory (the reference for strain tolerances relative to A).
    a: PathBuf,
    /// The second results directory.
    b: PathBuf,
    /// Tolerances (TOML) that gate the comparison; without it nothing is gated.
    #[arg(long, value_name = "FILE")]
    tolerances: Option<PathBuf>,
    /// Write the Markdown report here (default: stdout) and print a short summary.
    #[arg(long, value_name = "FILE")]
    report: Option<PathBuf>,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Commands::Compare(args) => compare(args),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("twophase: error: {e:#}");
            ExitCode::from(2)
        }
    }
}

fn compare(args: &CompareArgs) -> anyhow::Result<ExitCode> {
    use twophase::compare::{compare_dirs, Tolerances};
    let tolerances = args
        .tolerances
        .as_deref()
        .map(Tolerances::from_file)
        .transpose()?;
    let agreement = compare_dirs(&args.a, &args.b, tolerances.as_ref())?;
    let markdown = agreement.to_markdown();
    match &args.report {
        Some(path) => {
            twophase::output::write_atomic(path, markdown.as_bytes())
                .with_context(|| format!("{}: cannot write the report", path.display()))?;
            print!("{}", agreement.summary());
            println!("report: {}", path.display());
        }
        None => print!("{markdown}"),
    }
    Ok(ExitCode::from(agreement.exit_code()))
}

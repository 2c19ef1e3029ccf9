//! The twophase command line: parse, call the library, print. Each subcommand is one variant of
//! [`Commands`] and one function; errors end the process with exit code 2.

use anyhow::Context;
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use twophase::network::ReservoirFaces;
use twophase::profile::{NetworkOptions, Profile};

#[derive(Parser)]
#[command(name = "twophase", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Commands,
}

#[derive(Subcommand)]
enum Commands {
    /// Build the pore network of a packing: pores.csv, throats.csv, run.json.
    Network(NetworkArgs),
    /// Compare two results directories and report their agreement.
    ///
    /// Exit code 0: every gated tolerance holds (or nothing is gated); 1: a tolerance fails;
    /// 2: unusable input.
    Compare(CompareArgs),
}

#[derive(Args)]
struct NetworkArgs {
    /// Packing file: one sphere per line `x y z r`, `#` comments.
    #[arg(long)]
    packing: PathBuf,
    /// Results directory.
    #[arg(long)]
    out: PathBuf,
    /// Fidelity profile.
    #[arg(long, value_enum, default_value = "yade")]
    profile: Profile,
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
        Commands::Network(args) => network(args),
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

fn network(a: &NetworkArgs) -> anyhow::Result<ExitCode> {
    let options = NetworkOptions::for_profile(a.profile);
    let job = twophase::pipeline::network_job(
        &a.packing,
        &a.out,
        a.profile,
        &options,
        ReservoirFaces::default(),
    )?;
    for w in &job.warnings {
        eprintln!("warning: {}: {w}", a.packing.display());
    }
    let net = &job.network;
    let by = net.pores_by_walls();
    println!(
        "{} spheres ({} hidden) -> {} pores ({} interior, {}/{}/{} with 1/2/3 wall vertices), {} throats",
        net.n_spheres,
        net.hidden.len(),
        net.n_pores(),
        by[0],
        by[1],
        by[2],
        by[3],
        net.n_throats()
    );
    let t = &net.timings;
    println!(
        "profile {}: triangulation {:.3} s, volumes {:.3} s, body radii {:.3} s, throats {:.3} s, total {:.3} s",
        a.profile.name(),
        t.triangulation_s,
        t.volumes_s,
        t.body_radius_s,
        t.throats_s,
        job.total_s
    );
    println!(
        "wrote {}/{{pores.csv,throats.csv,run.json}}",
        a.out.display()
    );
    Ok(ExitCode::SUCCESS)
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

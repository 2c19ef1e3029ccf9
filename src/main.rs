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
    /// Generate a dense random packing in a box (cloud, compaction, REFD, stabilisation):
    /// the packing file and a run.json beside it.
    Pack(PackArgs),
    /// Compare two results directories and report their agreement.
    ///
    /// Exit code 0: every gated tolerance holds (or nothing is gated); 1: a tolerance fails;
    /// 2: unusable input.
    Compare(CompareArgs),
}

#[derive(Args)]
#[command(group(clap::ArgGroup::new("target").args(["porosity", "stress"])))]
struct PackArgs {
    /// Number of spheres.
    #[arg(long)]
    n: usize,
    /// Particle-size distribution `d0,d1,...:c0,c1,...` (diameters and cumulative fractions
    /// from 0 to 1); default: the seed's Table 1 by mass.
    #[arg(long)]
    psd: Option<String>,
    /// The PSD fractions are by number, not by mass.
    #[arg(long)]
    psd_by_number: bool,
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Target box porosity, reached by lowering the contact friction at 1e5 Pa (default 0.34).
    #[arg(long)]
    porosity: Option<f64>,
    /// Compact to this confining stress (Pa, compressive positive) at a fixed friction
    /// (`--friction`, default 15° as Yade's example), whatever porosity results.
    #[arg(long)]
    stress: Option<f64>,
    /// Initial (compaction) friction angle in degrees.
    #[arg(long)]
    friction: Option<f64>,
    /// Packing file to write (Yade text format).
    #[arg(long)]
    out: PathBuf,
    /// Report file (default: run.json beside the packing file).
    #[arg(long)]
    report: Option<PathBuf>,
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
        Commands::Pack(args) => pack(args),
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

fn parse_psd(text: &str, by_number: bool) -> anyhow::Result<twophase::packing::Psd> {
    let (sizes, fractions) = text
        .split_once(':')
        .ok_or_else(|| anyhow::anyhow!("--psd {text:?}: expected `d0,d1,...:c0,c1,...`"))?;
    let list = |t: &str| -> anyhow::Result<Vec<f64>> {
        t.split(',')
            .map(|x| {
                x.trim()
                    .parse::<f64>()
                    .map_err(|e| anyhow::anyhow!("--psd: {x:?}: {e}"))
            })
            .collect()
    };
    let psd = twophase::packing::Psd {
        sizes: list(sizes)?,
        cumulative: list(fractions)?,
        by_mass: !by_number,
    };
    psd.validate()?;
    Ok(psd)
}

fn pack(a: &PackArgs) -> anyhow::Result<ExitCode> {
    use twophase::packing::{generate_packing, GenerateParams, PackingTarget};
    let mut p = GenerateParams {
        n: a.n,
        seed: a.seed,
        ..GenerateParams::default()
    };
    if let Some(text) = &a.psd {
        p.psd = parse_psd(text, a.psd_by_number)?;
    } else if a.psd_by_number {
        p.psd.by_mass = false;
    }
    if let Some(s) = a.stress {
        p.confining_stress = s;
        p.target = PackingTarget::FixedFriction;
    }
    if let Some(t) = a.porosity {
        p.target = PackingTarget::Porosity(t);
    }
    if let Some(f) = a.friction {
        p.initial_friction_deg = Some(f);
    }
    // a packing that misses its porosity target is still written (and the exit code is 1)
    let (packing, report, missed) = match generate_packing(&p) {
        Ok((packing, report)) => (packing, report, None),
        Err(twophase::packing::GenerateError::PorosityUnreachable {
            target,
            achieved,
            result,
            ..
        }) => {
            let (packing, report) = *result;
            (packing, report, Some((target, achieved)))
        }
        Err(e) => return Err(e.into()),
    };
    let header = format!(
        "twophase {} pack: n={} seed={} porosity={:.6} mean_stress={:.6e}",
        env!("CARGO_PKG_VERSION"),
        report.n,
        report.seed,
        report.porosity,
        report.mean_stress
    );
    twophase::packing::write_packing(&a.out, &packing, &header)?;
    let report_path = a.report.clone().unwrap_or_else(|| {
        a.out
            .parent()
            .map(|d| d.join("run.json"))
            .unwrap_or_else(|| PathBuf::from("run.json"))
    });
    let json = serde_json::json!({
        "program": "twophase",
        "version": env!("CARGO_PKG_VERSION"),
        "stage": "pack",
        "command": twophase::output::command_line(),
        "date": twophase::output::utc_now(),
        "packing": a.out.display().to_string(),
        "porosity": report.porosity,
        "target_reached": missed.is_none(),
        "mean_stress": report.mean_stress,
        "unbalanced_force": report.unbalanced_force,
        "iterations": report.iterations,
        "seconds": report.seconds,
        "psd": report.psd,
        "report": report,
        "params": p,
    });
    twophase::output::write_atomic(
        &report_path,
        serde_json::to_string_pretty(&json)?.as_bytes(),
    )?;
    println!(
        "{} spheres, porosity {:.4}, mean stress {:.4e} Pa, unbalanced {:.2e}, {} iterations, {:.1} s",
        report.n,
        report.porosity,
        report.mean_stress,
        report.unbalanced_force,
        report.iterations,
        report.seconds
    );
    for c in &report.psd {
        println!(
            "  d {:.3}–{:.3}: {:.2} % (target {:.2} %), {} spheres",
            c.d_min,
            c.d_max,
            100.0 * c.achieved_fraction,
            100.0 * c.target_fraction,
            c.count
        );
    }
    for s in &report.stages {
        println!(
            "  {}: {} iterations, {:.1} s, porosity {:.4}, friction {:.3}°",
            s.name, s.iterations, s.seconds, s.porosity, s.friction_deg
        );
    }
    println!("wrote {} and {}", a.out.display(), report_path.display());
    if let Some((target, achieved)) = missed {
        eprintln!(
            "twophase: warning: porosity {achieved:.4} misses the target {target} by more than {} (packing written anyway)",
            p.porosity_tolerance
        );
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}

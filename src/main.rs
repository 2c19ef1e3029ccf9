//! The twophase command line: parse, call the library, print.

use anyhow::Result;
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use twophase::network::ReservoirFaces;
use twophase::profile::{NetworkOptions, Profile};

#[derive(Parser)]
#[command(
    name = "twophase",
    version,
    about = "Two-phase pore-scale finite volumes (2PFV), cross-checked against Yade"
)]
struct Cli {
    #[command(subcommand)]
    command: Commands,
}

#[derive(Subcommand)]
enum Commands {
    /// Build the pore network of a packing: pores.csv, throats.csv, run.json.
    Network(NetworkArgs),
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

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Commands::Network(a) => network(a),
    };
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        std::process::exit(2);
    }
}

fn network(a: NetworkArgs) -> Result<()> {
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
    Ok(())
}

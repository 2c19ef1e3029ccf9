//! The twophase command line: parse, call the library, print.

use anyhow::{bail, Context, Result};
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;
use std::time::Instant;
use twophase::drainage::{self, generic, Normalisation, PoreKeys, Rules, ScheduleSpec};
use twophase::profile::Profile;

#[derive(Parser)]
#[command(
    name = "twophase",
    version,
    about = "Two-phase pore-scale drainage (2PFV), cross-checked against Yade"
)]
struct Cli {
    #[command(subcommand)]
    command: Commands,
}

#[derive(Subcommand)]
enum Commands {
    /// Quasi-static primary drainage of a generic pore network (pores.csv + throats.csv).
    Drain(DrainArgs),
}

/// How a generic network is invaded.
#[derive(Clone, Copy, Debug, ValueEnum)]
enum Convention {
    /// pc > entry (strict, as Yade); inlets NW from the start; outlets are the W reservoir,
    /// never invaded, never trapped; trapped volume counts as wetting.
    Twophase,
    /// OpenPNM 3.6 InvasionPercolation + apply_trapping: pc ≥ entry; inlets filled at pc = 0;
    /// outlets invaded by the front like any pore but permanently wetting and never trapped;
    /// trapped volume counts as wetting.
    Openpnm,
}

#[derive(Args)]
struct DrainArgs {
    /// Directory with pores.csv (id,volume,is_inlet,is_outlet) and throats.csv
    /// (id,pore1,pore2,entry_pressure).
    #[arg(long)]
    network: PathBuf,
    /// Results directory: wrc.csv, pore_states.csv (+ events.csv, pore_events.csv for exact).
    #[arg(long)]
    out: PathBuf,
    /// yade: stepped, trapping at step ends; exact: event-resolved invasion percolation.
    #[arg(long, value_enum, default_value_t = Profile::Exact)]
    profile: Profile,
    /// `events`, `list:P1,P2,...` (pressures) or `arange:START,STEP,END` (normalised, numpy
    /// semantics; pc = pc_norm·γ/L).
    #[arg(long, default_value = "events")]
    schedule: ScheduleSpec,
    #[arg(long, value_enum, default_value_t = Convention::Twophase)]
    convention: Convention,
    /// γ in pc = pc_norm·γ/L.
    #[arg(long, default_value_t = 1.0)]
    surface_tension: f64,
    /// L in pc = pc_norm·γ/L.
    #[arg(long, default_value_t = 1.0)]
    length: f64,
    /// No wetting-phase trapping.
    #[arg(long)]
    no_trapping: bool,
}

fn main() -> Result<()> {
    match Cli::parse().command {
        Commands::Drain(args) => run_drain(&args),
    }
}

/// `twophase drain`: read, drain, render every table, then write each file atomically.
fn run_drain(args: &DrainArgs) -> Result<()> {
    let t0 = Instant::now();
    let g = generic::read_generic(&args.network)?;
    let net = &g.network;
    let rules = Rules {
        trapping: !args.no_trapping,
        ..match args.convention {
            Convention::Twophase => Rules::YADE,
            Convention::Openpnm => Rules::OPENPNM,
        }
    };
    if rules.trapping && !net.touches_w.iter().any(|&o| o) {
        bail!(
            "{}: no pore has is_outlet set: trapping needs an outlet (or pass --no-trapping)",
            args.network.join("pores.csv").display()
        );
    }
    let norm = Normalisation {
        surface_tension: args.surface_tension,
        length: args.length,
    };
    let t_read = t0.elapsed();
    let d = drainage::drain(net, args.profile, rules, &args.schedule, norm)?;
    let t_drain = t0.elapsed() - t_read;

    let keys = PoreKeys::Ids(&g.pore_ids);
    let mut files = vec![
        ("wrc.csv", drainage::wrc_csv(&d.result)),
        (
            "pore_states.csv",
            drainage::pore_states_csv(keys, &d.result)?,
        ),
    ];
    if let Some(ev) = &d.events {
        files.push(("events.csv", drainage::events_csv(keys, ev)?));
        files.push(("pore_events.csv", drainage::pore_events_csv(keys, ev)?));
    }
    for (name, text) in &files {
        let path = args.out.join(name);
        twophase::output::write_atomic(&path, text.as_bytes())
            .with_context(|| format!("writing {}", path.display()))?;
    }

    let last = d.result.wrc.last();
    println!(
        "drained {} pores / {} throats ({} profile, {:?} convention): {} steps, final sw {}, {} drained, {} trapped; read {:.3} s, drainage {:.3} s",
        net.n_pores(),
        net.n_throats(),
        args.profile.name(),
        args.convention,
        d.result.wrc.len(),
        last.map(|w| w.sw).unwrap_or(1.0),
        last.map(|w| w.n_drained).unwrap_or(0),
        last.map(|w| w.n_trapped).unwrap_or(0),
        t_read.as_secs_f64(),
        t_drain.as_secs_f64(),
    );
    Ok(())
}

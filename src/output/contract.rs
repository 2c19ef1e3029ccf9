//! The results-directory contract shared by the Rust side, the Yade scripts and `compare`:
//! every file name and column name, defined once. Writers (`output::tables`) and readers
//! (`compare`) take them from here; `docs/results-contract.md` says what each column means.
//!
//! Ids: spheres 0..N−1 in packing-file order, walls N..N+5 (xmin, xmax, ymin, ymax, zmin,
//! zmax). Pores are keyed by their sorted four vertex ids (`v0..v3`; generic networks: `id`),
//! throats by their sorted three (`a,b,c`). Floats are written in shortest round-trip form.

/// The provenance record of a run, written last.
pub const RUN_JSON: &str = "run.json";

/// One row per finite cell.
pub const PORES: &str = "pores.csv";
pub const PORES_COLUMNS: [&str; 11] = [
    "v0",
    "v1",
    "v2",
    "v3",
    "n_walls",
    "volume",
    "void_volume",
    "body_radius",
    "reservoir",
    "cell_id",
    "cgal_vertices",
];

/// One row per facet shared by two finite cells.
pub const THROATS: &str = "throats.csv";
pub const THROATS_COLUMNS: [&str; 7] = [
    "a",
    "b",
    "c",
    "entry_radius",
    "method",
    "from_cell",
    "msp_residual",
];

/// The water-retention curve, one row per schedule step.
pub const WRC: &str = "wrc.csv";
/// The columns every `wrc.csv` starts with.
pub const WRC_COLUMNS: [&str; 6] = ["step", "pc", "pc_norm", "sw", "n_drained", "n_trapped"];
/// The last column of a rigid run's `wrc.csv`.
pub const SW_WITH_WALLS: &str = "sw_with_walls";
/// A coupled run's columns after [`WRC_COLUMNS`] (those of Yade's `drainage_dem.py`).
pub const WRC_COUPLED_COLUMNS: [&str; 5] = [
    STRAIN_YY,
    "stress_yy",
    SW_WITH_WALLS,
    "iterations",
    "unbalanced",
];
/// The vertical strain column of a coupled `wrc.csv`.
pub const STRAIN_YY: &str = "strain_yy";

/// Per pore, the step it drained and the step it was trapped (−1: never).
pub const PORE_STATES: &str = "pore_states.csv";
pub const PORE_STATES_COLUMNS: [&str; 2] = ["drained_step", "trapped_step"];

/// The exact profile's invasion events, in order.
pub const EVENTS: &str = "events.csv";
/// `events.csv`: these, the key of the pore entered, then [`EVENTS_LAST`].
pub const EVENTS_COLUMNS: [&str; 4] = ["order", "pc", "entry_pressure", "throat"];
pub const EVENTS_LAST: [&str; 2] = ["n_trapped", "level"];

/// Per pore, the event that invaded it and the one that trapped it.
pub const PORE_EVENTS: &str = "pore_events.csv";
pub const PORE_EVENTS_COLUMNS: [&str; 6] = [
    "invasion_event",
    "invasion_pressure",
    "invasion_pc",
    "trapped",
    "trap_event",
    "trapping_pc",
];

/// Fluid forces on every body at the recorded steps.
pub const FORCES: &str = "forces.csv";
pub const FORCES_COLUMNS: [&str; 5] = ["step", "body", "fx", "fy", "fz"];

/// The pore key columns of a network built from a packing.
pub const PORE_KEY: [&str; 4] = ["v0", "v1", "v2", "v3"];
/// The pore key column of a generic network.
pub const PORE_ID: &str = "id";
/// The throat key columns.
pub const THROAT_KEY: [&str; 3] = ["a", "b", "c"];

/// A header line: the columns joined by commas, with a newline.
pub fn header<'a>(columns: impl IntoIterator<Item = &'a str>) -> String {
    let mut s = columns.into_iter().collect::<Vec<_>>().join(",");
    s.push('\n');
    s
}

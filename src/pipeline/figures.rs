//! The figures of a run: the WRC of every profile overlaid, the pc̄–sw–ε panels of a deformable
//! skeleton (seed Fig. 6), the phase slices (Fig. 5).

use super::{JobError, ProfileRun};
use crate::drainage::Drainage;
use crate::output::plot::{draw, draw_panels, draw_slices, Curve, Figure, PlotError, SlicePanel};
use crate::output::vtk::phase_code;
use crate::packing::Packing;
use crate::profile::Profile;
use std::path::{Path, PathBuf};

const Y_LABEL: &str = "normalised capillary pressure pc·D/γ (D: normalisation length)";

fn wrc_curve(profile: Profile, d: &Drainage) -> Curve {
    Curve {
        label: format!("{} profile", profile.name()),
        points: d.result.wrc.iter().map(|w| (w.sw, w.pc_norm)).collect(),
    }
}

/// Every figure of a scene run, into `out`.
pub(super) fn scene_figures(
    out: &Path,
    packing: &Packing,
    runs: &[ProfileRun],
) -> Result<Vec<PathBuf>, JobError> {
    let mut figures = Vec::new();
    let curves: Vec<Curve> = runs
        .iter()
        .map(|r| wrc_curve(r.profile, &r.drainage))
        .collect();
    let title = format!("Water retention, {} spheres", packing.len());
    let wrc = Figure {
        title: &title,
        x_label: "wetting saturation sw",
        y_label: Y_LABEL,
        curves: &curves,
    };
    figures.extend(draw(&out.join("wrc"), &wrc)?);
    if runs.iter().any(|r| r.coupled.is_some()) {
        let strain: Vec<Curve> = runs
            .iter()
            .filter_map(|r| {
                let c = r.coupled.as_ref()?;
                Some(Curve {
                    label: format!("{} profile", r.profile.name()),
                    points: c
                        .steps
                        .iter()
                        .zip(&r.drainage.result.wrc)
                        .map(|(s, w)| (s.strain_yy, w.pc_norm))
                        .collect(),
                })
            })
            .collect();
        let panels = [
            wrc,
            Figure {
                title: "Vertical strain under oedometer conditions",
                x_label: "strain ε_yy since the start of drainage",
                y_label: Y_LABEL,
                curves: &strain,
            },
        ];
        figures.extend(draw_panels(&out.join("pc-sw-strain"), &panels)?);
    }
    for r in runs {
        let stem = if runs.len() > 1 {
            format!("slice-{}", r.profile.name())
        } else {
            "slice".to_string()
        };
        figures.push(draw_slices(
            &out.join(stem),
            &r.network,
            r.positions(packing),
            &slice_panels(r),
        )?);
    }
    Ok(figures)
}

/// The WRC of a generic network's drainage.
pub(super) fn generic_wrc(out: &Path, profile: Profile, d: &Drainage) -> Result<(), PlotError> {
    let curve = wrc_curve(profile, d);
    let fig = Figure {
        title: "Water retention",
        x_label: "wetting saturation sw",
        y_label: "normalised capillary pressure pc·L/γ",
        curves: std::slice::from_ref(&curve),
    };
    draw(&out.join("wrc"), &fig).map(drop)
}

/// Four moments of a drainage for the slice figure: the first steps with sw below 0.9, 0.6 and
/// 0.3 (the invasion front, the Haines jumps, the end of the connected W phase) and the last.
fn slice_panels(run: &ProfileRun) -> Vec<SlicePanel> {
    let wrc = &run.drainage.result.wrc;
    let Some(last) = wrc.len().checked_sub(1) else {
        return Vec::new();
    };
    let mut steps: Vec<usize> = [0.9, 0.6, 0.3]
        .iter()
        .filter_map(|&s| wrc.iter().position(|w| w.sw < s))
        .collect();
    steps.push(last);
    steps.dedup();
    let net = &run.network;
    let d = &run.drainage.result;
    steps
        .into_iter()
        .map(|k| SlicePanel {
            title: format!("pc̄ {:.2}, sw {:.2}", wrc[k].pc_norm, wrc[k].sw),
            phase: (0..net.n_pores())
                .map(|c| {
                    phase_code(
                        d.drained_step[c],
                        d.trapped_step[c],
                        net.pore_touches_w[c],
                        net.pore_touches_nw[c],
                        k as i32,
                    )
                })
                .collect(),
        })
        .collect()
}

//! Figures of a run: the water-retention curve (pc̄ against sw, both profiles overlaid when
//! both ran) and, with deformation, the strain curve; PNG and SVG.
//!
//! Text needs a TrueType font; it is read at run time from the usual Debian locations
//! (`fonts-dejavu-core`, which `make run` installs), or from `TWOPHASE_FONT`.

use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The series colours of every chart (matplotlib's first six).
const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
];

/// Why a figure could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("no TrueType font found for figure text (tried {tried}); install fonts-dejavu-core or set TWOPHASE_FONT")]
    NoFont { tried: String },
    #[error("{path}: cannot draw: {msg}")]
    Draw { path: PathBuf, msg: String },
}

const FONT_PATHS: [&str; 3] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/usr/share/fonts/truetype/freefont/FreeSans.ttf",
];

/// Registers a font for plotters once; fails with the paths tried.
pub fn ensure_font() -> Result<(), PlotError> {
    static FONT: OnceLock<Result<(), String>> = OnceLock::new();
    FONT.get_or_init(|| {
        let mut candidates: Vec<PathBuf> = Vec::new();
        if let Ok(p) = std::env::var("TWOPHASE_FONT") {
            candidates.push(p.into());
        }
        candidates.extend(FONT_PATHS.iter().map(PathBuf::from));
        for path in &candidates {
            if let Ok(bytes) = std::fs::read(path) {
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                if plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok() {
                    return Ok(());
                }
            }
        }
        Err(candidates
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", "))
    })
    .clone()
    .map_err(|tried| PlotError::NoFont { tried })
}

/// One curve of a figure.
pub struct Curve {
    pub label: String,
    /// (x, y) points in drawing order.
    pub points: Vec<(f64, f64)>,
}

/// A figure with one panel: labelled axes and several curves.
pub struct Figure<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub curves: &'a [Curve],
}

/// Draws `fig` into `stem.png` and `stem.svg`; returns both paths.
pub fn draw(stem: &Path, fig: &Figure) -> Result<[PathBuf; 2], PlotError> {
    draw_panels(stem, std::slice::from_ref(fig))
}

/// Draws `figs` side by side into `stem.png` and `stem.svg`; returns both paths.
pub fn draw_panels(stem: &Path, figs: &[Figure]) -> Result<[PathBuf; 2], PlotError> {
    ensure_font()?;
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    if let Some(dir) = stem.parent() {
        std::fs::create_dir_all(dir).map_err(|e| PlotError::Draw {
            path: dir.to_path_buf(),
            msg: e.to_string(),
        })?;
    }
    let err = |path: &Path| {
        let path = path.to_path_buf();
        move |e: Box<dyn std::error::Error>| PlotError::Draw {
            path: path.clone(),
            msg: e.to_string(),
        }
    };
    let size = (900 * figs.len().max(1) as u32, 640);
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        for (fig, area) in figs
            .iter()
            .zip(root.split_evenly((1, figs.len().max(1))).iter())
        {
            draw_on(area, fig).map_err(err(&png))?;
        }
        root.present().map_err(|e| err(&png)(Box::new(e)))?;
    }
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        for (fig, area) in figs
            .iter()
            .zip(root.split_evenly((1, figs.len().max(1))).iter())
        {
            draw_on(area, fig).map_err(err(&svg))?;
        }
        root.present().map_err(|e| err(&svg)(Box::new(e)))?;
    }
    Ok([png, svg])
}

fn bounds(curves: &[Curve], coord: impl Fn(&(f64, f64)) -> f64) -> (f64, f64) {
    let (lo, hi) = curves
        .iter()
        .flat_map(|c| c.points.iter().map(&coord))
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo {
        0.04 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1e-12)
    };
    (lo - pad, hi + pad)
}

fn draw_on<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    fig: &Figure,
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (x0, x1) = bounds(fig.curves, |p| p.0);
    let (y0, y1) = bounds(fig.curves, |p| p.1);
    let mut chart = ChartBuilder::on(root)
        .caption(fig.title, ("sans-serif", 26))
        .margin(16)
        .x_label_area_size(52)
        .y_label_area_size(78)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    // Small magnitudes (strains ~1e-6) in scientific notation, the rest plainly.
    let fmt = |lo: f64, hi: f64| -> Box<dyn Fn(&f64) -> String> {
        if lo.abs().max(hi.abs()) < 1e-2 {
            Box::new(|v: &f64| format!("{v:.1e}"))
        } else {
            // As many decimals as a tenth of the range needs.
            let digits = (-((hi - lo) / 10.0).log10().floor()).clamp(0.0, 12.0) as usize;
            Box::new(move |v: &f64| format!("{v:.digits$}"))
        }
    };
    let (fx, fy) = (fmt(x0, x1), fmt(y0, y1));
    chart
        .configure_mesh()
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .x_desc(fig.x_label)
        .y_desc(fig.y_label)
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 20))
        .draw()?;
    // the curve figures cycle through the first four (their colours since the first figures)
    let palette = &PALETTE[..4];
    for (i, c) in fig.curves.iter().enumerate() {
        let color = palette[i % palette.len()];
        let pts: Vec<(f64, f64)> = c
            .points
            .iter()
            .copied()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))?
            .label(&c.label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(2))
            });
        chart.draw_series(pts.iter().map(|&p| Circle::new(p, 2, color.filled())))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .draw()?;
    Ok(())
}

/// One panel of a phase-distribution slice: a title and the phase code of every pore
/// ([`crate::vtk::phase_code`]).
pub struct SlicePanel {
    pub title: String,
    pub phase: Vec<u8>,
}

/// The colour of a phase code in the slices.
fn phase_colour(code: u8) -> RGBColor {
    match code {
        0 | 3 => RGBColor(70, 130, 220), // wetting
        2 => RGBColor(20, 40, 140),      // trapped wetting
        _ => RGBColor(235, 250, 250),    // non-wetting
    }
}

/// The colour of the spheres' cross-sections in the slices.
const SOLID: RGBColor = RGBColor(150, 100, 60);

/// The slices' legend: (colour, label).
pub const SLICE_LEGEND: [(RGBColor, &str); 4] = [
    (RGBColor(70, 130, 220), "W (wetting)"),
    (RGBColor(235, 250, 250), "NW (non-wetting)"),
    (RGBColor(20, 40, 140), "trapped W"),
    (SOLID, "solid (spheres)"),
];

/// Height of the legend strip under the slices, in pixels.
const LEGEND_H: u32 = 40;

/// The first row with ink of "pc" drawn at y = 0 in the figure font of `size` pixels (the top
/// of its x-height), measured by drawing it.
fn pc_ink_top(size: u32) -> i32 {
    let (w, h) = (4 * size, 2 * size);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let area = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let style = TextStyle::from(("sans-serif", size).into_font()).color(&BLACK);
        if area.draw_text("pc", &style, (2, 0)).is_err() {
            return size as i32 / 3;
        }
        let _ = area.present();
    }
    (0..h)
        .find(|&y| (0..w).any(|x| buf[((y * w + x) * 3) as usize] < 128))
        .map_or(size as i32 / 3, |y| y as i32)
}

/// Writes `text` centred at (`cx`, `y`), where each `pc̄` is drawn as `pc` with a bar drawn
/// over it: the fonts' combining macron (U+0304) is placed after the `c`, not over it.
fn draw_barred_text<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    text: &str,
    size: u32,
    cx: i32,
    y: i32,
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let style = TextStyle::from(("sans-serif", size).into_font()).color(&BLACK);
    let parts: Vec<&str> = text.split("pc\u{304}").collect();
    let width = |t: &str| -> Result<i32, Box<dyn std::error::Error>> {
        Ok(area.estimate_text_size(t, &style)?.0 as i32)
    };
    let pc_w = width("pc")?;
    let mut total = 0;
    for (i, part) in parts.iter().enumerate() {
        total += width(part)?;
        if i + 1 < parts.len() {
            total += pc_w;
        }
    }
    let mut x = cx - total / 2;
    for (i, part) in parts.iter().enumerate() {
        area.draw_text(part, &style, (x, y))?;
        x += width(part)?;
        if i + 1 < parts.len() {
            area.draw_text("pc", &style, (x, y))?;
            // the bar: a little above the ink of "pc" (its x-height)
            let bar_y = y + pc_ink_top(size) - (size as i32 / 8).max(2);
            area.draw(&PathElement::new(
                vec![(x + 1, bar_y), (x + pc_w - 1, bar_y)],
                BLACK.stroke_width((size / 12).max(1)),
            ))?;
            x += pc_w;
        }
    }
    Ok(())
}

/// A vertical slice through the packing like the seed's Fig. 5: the plane `z = z0` (the box's
/// mid-depth), each pore cut by it filled with its phase (blue wetting, white non-wetting,
/// dark blue trapped wetting), the spheres' cross-sections drawn in brown on top. Panels side
/// by side with a colour legend ([`SLICE_LEGEND`]) under them, PNG only. A `pc̄` in a title is
/// drawn as `pc` with a bar.
pub fn draw_slices(
    path: &Path,
    net: &crate::network::PoreNetwork,
    packing: &crate::packing::Packing,
    panels: &[SlicePanel],
) -> Result<PathBuf, PlotError> {
    ensure_font()?;
    let bbox = packing.extents();
    let z0 = 0.5 * (bbox.min[2] + bbox.max[2]);
    let polygons = slice_polygons(net, packing, z0);
    let (w, h) = (420u32, 460u32);
    let png = path.with_extension("png");
    let err = |e: Box<dyn std::error::Error>| PlotError::Draw {
        path: png.clone(),
        msg: e.to_string(),
    };
    {
        let width = w * panels.len().max(1) as u32;
        let root = BitMapBackend::new(&png, (width, h + LEGEND_H)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(Box::new(e)))?;
        let (top, legend) = root.split_vertically(h);
        let areas = top.split_evenly((1, panels.len().max(1)));
        for (panel, area) in panels.iter().zip(areas.iter()) {
            draw_slice_panel(area, panel, &polygons, packing, &bbox, z0).map_err(err)?;
        }
        draw_slice_legend(&legend, width).map_err(err)?;
        root.present().map_err(|e| err(Box::new(e)))?;
    }
    Ok(png)
}

/// The polygon (x, y) where each pore meets the plane z = z0, with its pore index; wall
/// vertices are projected on their wall plane as in the VTK output.
fn slice_polygons(
    net: &crate::network::PoreNetwork,
    packing: &crate::packing::Packing,
    z0: f64,
) -> Vec<(usize, Vec<(f64, f64)>)> {
    let n = net.n_spheres;
    let Some(walls) = net.walls else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for (c, cell) in net.pore_vertices.iter().enumerate() {
        let real: Vec<[f64; 3]> = cell
            .iter()
            .filter(|&&v| (v as usize) < n)
            .map(|&v| {
                let p = packing.centers[v as usize];
                [p.x, p.y, p.z]
            })
            .collect();
        if real.is_empty() {
            continue;
        }
        let k = real.len() as f64;
        let mean = real.iter().fold([0.0; 3], |m, p| {
            [m[0] + p[0] / k, m[1] + p[1] / k, m[2] + p[2] / k]
        });
        let pts: Vec<[f64; 3]> = cell
            .iter()
            .map(|&v| {
                if (v as usize) < n {
                    let p = packing.centers[v as usize];
                    [p.x, p.y, p.z]
                } else {
                    let w = walls.0[v as usize - n];
                    let mut q = mean;
                    q[w.axis] = w.plane;
                    q
                }
            })
            .collect();
        let mut cut = Vec::new();
        for i in 0..4 {
            for j in i + 1..4 {
                let (a, b) = (pts[i], pts[j]);
                let (da, db) = (a[2] - z0, b[2] - z0);
                if (da < 0.0) != (db < 0.0) {
                    let t = da / (da - db);
                    cut.push((a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])));
                }
            }
        }
        if cut.len() < 3 {
            continue;
        }
        let cx = cut.iter().map(|p| p.0).sum::<f64>() / cut.len() as f64;
        let cy = cut.iter().map(|p| p.1).sum::<f64>() / cut.len() as f64;
        cut.sort_by(|p, q| {
            (p.1 - cy)
                .atan2(p.0 - cx)
                .partial_cmp(&(q.1 - cy).atan2(q.0 - cx))
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        out.push((c, cut));
    }
    out
}

fn draw_slice_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    panel: &SlicePanel,
    polygons: &[(usize, Vec<(f64, f64)>)],
    packing: &crate::packing::Packing,
    bbox: &crate::packing::Aabb,
    z0: f64,
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let (w, _) = area.dim_in_pixel();
    draw_barred_text(area, &panel.title, 18, w as i32 / 2, 8)?;
    let mut chart = ChartBuilder::on(area)
        .margin(8)
        .margin_top(34)
        .build_cartesian_2d(bbox.min[0]..bbox.max[0], bbox.min[1]..bbox.max[1])?;
    chart.draw_series(
        polygons
            .iter()
            .map(|(c, poly)| Polygon::new(poly.clone(), phase_colour(panel.phase[*c]).filled())),
    )?;
    let brown = SOLID;
    chart.draw_series(
        packing
            .centers
            .iter()
            .zip(&packing.radii)
            .filter_map(|(c, &r)| {
                let d = c.z - z0;
                (d.abs() < r).then(|| {
                    let rr = (r * r - d * d).sqrt();
                    let pts: Vec<(f64, f64)> = (0..32)
                        .map(|k| {
                            let t = k as f64 / 32.0 * std::f64::consts::TAU;
                            (c.x + rr * t.cos(), c.y + rr * t.sin())
                        })
                        .collect();
                    Polygon::new(pts, brown.filled())
                })
            }),
    )?;
    Ok(())
}

/// The legend strip: a swatch (outlined, so the near-white NW shows) and a label per phase.
fn draw_slice_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    width: u32,
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let style = TextStyle::from(("sans-serif", 16).into_font()).color(&BLACK);
    let (sw, gap, pad) = (18i32, 28i32, 8i32);
    let mut items = Vec::new();
    let mut total = 0;
    for (colour, label) in SLICE_LEGEND {
        let tw = area.estimate_text_size(label, &style)?.0 as i32;
        items.push((colour, label, tw));
        total += sw + pad + tw;
    }
    total += gap * (items.len() as i32 - 1);
    let mut x = (width as i32 - total).max(0) / 2;
    let y = (LEGEND_H as i32 - sw) / 2;
    for (colour, label, tw) in items {
        area.draw(&Rectangle::new([(x, y), (x + sw, y + sw)], colour.filled()))?;
        area.draw(&Rectangle::new(
            [(x, y), (x + sw, y + sw)],
            BLACK.stroke_width(1),
        ))?;
        area.draw_text(label, &style, (x + sw + pad, y + 1))?;
        x += sw + pad + tw + gap;
    }
    Ok(())
}

/// One labelled point series of a scatter panel.
pub struct Series {
    pub label: String,
    /// (x, y, label) per point.
    pub points: Vec<(f64, f64, String)>,
}

/// A log-log scatter panel: labelled points, one colour per series.
pub struct Scatter<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub series: &'a [Series],
}

/// Draws log-log scatter panels side by side (at most three per row) into `stem.png` and
/// `stem.svg`. Points with a coordinate ≤ 0 or non-finite cannot be drawn on log axes and are
/// left out; returns both paths.
pub fn draw_scatter(stem: &Path, panels: &[Scatter]) -> Result<[PathBuf; 2], PlotError> {
    ensure_font()?;
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    let cols = panels.len().clamp(1, 3);
    let rows = panels.len().div_ceil(cols).max(1);
    let size = (620 * cols as u32, 480 * rows as u32);
    let err = |path: &Path| {
        let path = path.to_path_buf();
        move |e: Box<dyn std::error::Error>| PlotError::Draw {
            path: path.clone(),
            msg: e.to_string(),
        }
    };
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&png)(Box::new(e)))?;
        for (panel, area) in panels.iter().zip(root.split_evenly((rows, cols)).iter()) {
            scatter_on(area, panel).map_err(err(&png))?;
        }
        root.present().map_err(|e| err(&png)(Box::new(e)))?;
    }
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&svg)(Box::new(e)))?;
        for (panel, area) in panels.iter().zip(root.split_evenly((rows, cols)).iter()) {
            scatter_on(area, panel).map_err(err(&svg))?;
        }
        root.present().map_err(|e| err(&svg)(Box::new(e)))?;
    }
    Ok([png, svg])
}

fn scatter_on<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    panel: &Scatter,
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    // log10 of the drawable points
    let logs: Vec<Vec<(f64, f64, &str)>> = panel
        .series
        .iter()
        .map(|s| {
            s.points
                .iter()
                .filter(|p| p.0 > 0.0 && p.1 > 0.0 && p.0.is_finite() && p.1.is_finite())
                .map(|p| (p.0.log10(), p.1.log10(), p.2.as_str()))
                .collect()
        })
        .collect();
    let all: Vec<(f64, f64)> = logs.iter().flatten().map(|p| (p.0, p.1)).collect();
    let span = |get: fn(&(f64, f64)) -> f64| {
        let lo = all.iter().map(get).fold(f64::INFINITY, f64::min);
        let hi = all.iter().map(get).fold(f64::NEG_INFINITY, f64::max);
        if lo.is_finite() {
            (lo.floor() - 0.1, (hi.ceil() + 0.1).max(lo.floor() + 1.0))
        } else {
            (0.0, 1.0)
        }
    };
    let (x0, x1) = span(|p| p.0);
    let (y0, y1) = span(|p| p.1);
    let mut chart = ChartBuilder::on(root)
        .caption(panel.title, ("sans-serif", 22))
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    // ticks at log10 positions, labelled with their value
    let power = |v: &f64| {
        let x = 10f64.powf(*v);
        if (v - v.round()).abs() < 1e-9 {
            format!("1e{}", v.round() as i64)
        } else if (1e-3..1e4).contains(&x) {
            format!("{x:.3}")
                .trim_end_matches('0')
                .trim_end_matches('.')
                .to_string()
        } else {
            format!("{x:.1e}")
        }
    };
    chart
        .configure_mesh()
        .x_labels(((x1 - x0).ceil() as usize + 1).max(2))
        .y_labels(((y1 - y0).ceil() as usize + 1).max(2))
        .x_label_formatter(&power)
        .y_label_formatter(&power)
        .x_desc(panel.x_label)
        .y_desc(panel.y_label)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .draw()?;
    let palette = &PALETTE;
    for (i, (s, pts)) in panel.series.iter().zip(&logs).enumerate() {
        if pts.is_empty() {
            continue; // nothing drawable (e.g. the reference, at zero error)
        }
        let color = palette[i % palette.len()];
        chart
            .draw_series(
                pts.iter()
                    .map(|p| Circle::new((p.0, p.1), 4, color.filled())),
            )?
            .label(&s.label)
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, color.filled()));
        chart.draw_series(pts.iter().map(|p| {
            Text::new(
                p.2.to_string(),
                (p.0, p.1),
                ("sans-serif", 13).into_font().color(&color),
            )
        }))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_png_and_svg() {
        if ensure_font().is_err() {
            eprintln!("no font on this machine: skipping the drawing itself");
            return;
        }
        let d = tempfile::tempdir().unwrap();
        let curve = Curve {
            label: "test".into(),
            points: (0..20).map(|i| (i as f64 / 19.0, (i * i) as f64)).collect(),
        };
        let [png, svg] = draw(
            &d.path().join("wrc"),
            &Figure {
                title: "t",
                x_label: "sw",
                y_label: "pc",
                curves: &[curve],
            },
        )
        .unwrap();
        assert!(std::fs::metadata(png).unwrap().len() > 1000);
        let text = std::fs::read_to_string(svg).unwrap();
        assert!(text.contains("<svg") && text.contains("sw"));
    }

    /// Renders `f` on a white `w`×`h` RGB buffer.
    fn render(
        w: u32,
        h: u32,
        f: impl FnOnce(&DrawingArea<BitMapBackend, plotters::coord::Shift>),
    ) -> Vec<u8> {
        let mut buf = vec![0u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            root.fill(&WHITE).unwrap();
            f(&root);
            root.present().unwrap();
        }
        buf
    }

    #[test]
    fn pc_bar_is_a_bar_over_pc() {
        if ensure_font().is_err() {
            return;
        }
        let (w, h) = (200u32, 40u32);
        let barred = render(w, h, |a| {
            draw_barred_text(a, "pc\u{304}", 18, 100, 8).unwrap()
        });
        let plain = render(w, h, |a| draw_barred_text(a, "pc", 18, 100, 8).unwrap());
        let dark = |b: &[u8], x: u32, y: u32| b[((y * w + x) * 3) as usize] < 128;
        let differ: Vec<(u32, u32)> = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .filter(|&(x, y)| dark(&barred, x, y) != dark(&plain, x, y))
            .collect();
        assert!(!differ.is_empty(), "no bar drawn");
        // every changed pixel is dark and in one thin band of rows: a bar, not a glyph
        let rows: std::collections::BTreeSet<u32> = differ.iter().map(|p| p.1).collect();
        assert!(rows.len() <= 2, "rows {rows:?}");
        assert!(differ.iter().all(|&(x, y)| dark(&barred, x, y)));
        // the bar spans the letters: at least 12 px wide, and above the "pc" glyphs' ink
        let (x0, x1) = (
            differ.iter().map(|p| p.0).min().unwrap(),
            differ.iter().map(|p| p.0).max().unwrap(),
        );
        assert!(x1 - x0 >= 12, "{x0}..{x1}");
        let bar_row = *rows.iter().next().unwrap();
        let ink_top = (0..h)
            .find(|&y| (x0..=x1).any(|x| dark(&plain, x, y)))
            .unwrap();
        assert!(
            bar_row <= ink_top + 2,
            "bar at row {bar_row}, ink from {ink_top}"
        );
        // and nothing is drawn where the combining macron used to float, after the "c"
        assert!((x1 + 3..w).all(|x| (0..h).all(|y| dark(&barred, x, y) == dark(&plain, x, y))));
    }

    #[test]
    fn slice_legend_shows_every_phase() {
        if ensure_font().is_err() {
            return;
        }
        let w = 800u32;
        let buf = render(w, LEGEND_H, |a| draw_slice_legend(a, w).unwrap());
        for (colour, label) in SLICE_LEGEND {
            let n = buf
                .chunks(3)
                .filter(|p| p[0] == colour.0 && p[1] == colour.1 && p[2] == colour.2)
                .count();
            assert!(n >= 16 * 16, "{label}: {n} pixels of its colour");
        }
        let labels: Vec<&str> = SLICE_LEGEND.iter().map(|l| l.1).collect();
        assert_eq!(
            labels,
            [
                "W (wetting)",
                "NW (non-wetting)",
                "trapped W",
                "solid (spheres)"
            ]
        );
    }
}

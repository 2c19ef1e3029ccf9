//! Figures of a run: the water-retention curve (pc̄ against sw, both profiles overlaid when
//! both ran) and, with deformation, the strain curve; PNG and SVG.
//!
//! Text needs a TrueType font; it is read at run time from the usual Debian locations
//! (`fonts-dejavu-core`, which `make run` installs), or from `TWOPHASE_FONT`.

use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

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
    {
        let root = BitMapBackend::new(&png, (900, 640)).into_drawing_area();
        draw_on(&root, fig).map_err(err(&png))?;
        root.present().map_err(|e| err(&png)(Box::new(e)))?;
    }
    {
        let root = SVGBackend::new(&svg, (900, 640)).into_drawing_area();
        draw_on(&root, fig).map_err(err(&svg))?;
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
    chart
        .configure_mesh()
        .x_desc(fig.x_label)
        .y_desc(fig.y_label)
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 20))
        .draw()?;
    let palette = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(148, 103, 189),
    ];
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
}

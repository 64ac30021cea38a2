//! Line and point charts, rendered to PNG and SVG from one description.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;
use thiserror::Error;

const FONT: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

static REGISTER: Once = Once::new();

fn register_font() {
    REGISTER.call_once(|| {
        plotters::style::register_font(FAMILY, FontStyle::Normal, FONT)
            .unwrap_or_else(|_| panic!("the embedded DejaVu Sans font is valid"));
    });
}

/// A plot could not be drawn or written.
#[derive(Debug, Error)]
#[error("cannot write plot {path}: {msg}")]
pub struct PlotError {
    /// The file.
    pub path: String,
    /// What went wrong.
    pub msg: String,
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SeriesStyle {
    /// A polyline.
    Line,
    /// Dots.
    Points,
}

/// One named series of (x, y) points.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend entry (empty: no legend entry).
    pub label: String,
    /// The points.
    pub points: Vec<(f64, f64)>,
    /// Line or points.
    pub style: SeriesStyle,
}

/// A chart: title, axis labels (with units), series.
#[derive(Debug, Clone)]
pub struct Chart {
    /// Title.
    pub title: String,
    /// X axis label, with its unit.
    pub x_label: String,
    /// Y axis label, with its unit.
    pub y_label: String,
    /// The series.
    pub series: Vec<Series>,
    /// Equal scales on both axes (for X–Y trajectories).
    pub equal_axes: bool,
}

/// Pixel size of the PNG (and SVG) charts.
pub const SIZE: (u32, u32) = (1000, 650);

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

impl Chart {
    /// Writes `<base>.png` and `<base>.svg`; returns both paths.
    pub fn write(&self, base: &Path) -> Result<[PathBuf; 2], PlotError> {
        register_font();
        let png = base.with_extension("png");
        let svg = base.with_extension("svg");
        let err = |p: &Path, e: String| PlotError {
            path: p.display().to_string(),
            msg: e,
        };
        // Each file is drawn at a temporary path and renamed over its name (atomic-file).
        atomic_file::write_with(
            &png,
            |tmp| {
                let root = BitMapBackend::new(tmp, SIZE).into_drawing_area();
                self.draw(&root).map_err(|e| err(&png, e))?;
                root.present().map_err(|e| err(&png, e.to_string()))
            },
            |e| err(&png, e.to_string()),
        )?;
        let svg_text = {
            let mut text = String::new();
            {
                let root = SVGBackend::with_string(&mut text, SIZE).into_drawing_area();
                self.draw(&root).map_err(|e| err(&svg, e))?;
                root.present().map_err(|e| err(&svg, e.to_string()))?;
            }
            text
        };
        atomic_file::write(&svg, svg_text.as_bytes()).map_err(|e| err(&svg, e.to_string()))?;
        Ok([png, svg])
    }

    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let pts = self
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|(x, y)| x.is_finite() && y.is_finite());
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for &(x, y) in pts {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        if !x0.is_finite() {
            return ((0.0, 1.0), (0.0, 1.0));
        }
        let pad = |lo: f64, hi: f64| {
            let w = (hi - lo).abs().max(1e-6);
            (lo - 0.05 * w, hi + 0.05 * w)
        };
        let (mut xr, mut yr) = (pad(x0, x1), pad(y0, y1));
        if self.equal_axes {
            // Same metres per pixel on both axes.
            let (w, h) = (SIZE.0 as f64 - 120.0, SIZE.1 as f64 - 140.0);
            let per_px = ((xr.1 - xr.0) / w).max((yr.1 - yr.0) / h);
            let (cx, cy) = ((xr.0 + xr.1) / 2.0, (yr.0 + yr.1) / 2.0);
            xr = (cx - per_px * w / 2.0, cx + per_px * w / 2.0);
            yr = (cy - per_px * h / 2.0, cy + per_px * h / 2.0);
        }
        (xr, yr)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
        root.fill(&WHITE).map_err(e)?;
        let ((x0, x1), (y0, y1)) = self.ranges();
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, (FAMILY, 26))
            .margin(15)
            .x_label_area_size(55)
            .y_label_area_size(75)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style((FAMILY, 16))
            .axis_desc_style((FAMILY, 18))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(e)?;
        let mut labelled = false;
        for (i, s) in self.series.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            let pts = s
                .points
                .iter()
                .copied()
                .filter(|(x, y)| x.is_finite() && y.is_finite());
            let anno = match s.style {
                SeriesStyle::Line => chart
                    .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                    .map_err(e)?,
                SeriesStyle::Points => chart
                    .draw_series(pts.map(|p| Circle::new(p, 2, color.filled())))
                    .map_err(e)?,
            };
            if !s.label.is_empty() {
                labelled = true;
                anno.label(s.label.clone()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3))
                });
            }
        }
        if labelled {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font((FAMILY, 16))
                .position(SeriesLabelPosition::LowerRight)
                .draw()
                .map_err(e)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_png_and_svg_of_the_expected_size() {
        let dir = std::env::temp_dir().join(format!("report-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let chart = Chart {
            title: "test".into(),
            x_label: "evaluations".into(),
            y_label: "best fitness".into(),
            series: vec![Series {
                label: "a".into(),
                points: (0..50).map(|i| (i as f64, (i as f64).sqrt())).collect(),
                style: SeriesStyle::Line,
            }],
            equal_axes: false,
        };
        let [png, svg] = chart.write(&dir.join("c")).unwrap();
        let bytes = std::fs::read(&png).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        // IHDR: width and height, big-endian, at bytes 16..24.
        let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
        let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
        assert_eq!((w, h), SIZE);
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(text.contains("<svg") && text.contains("best fitness"));
    }
}

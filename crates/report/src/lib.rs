//! Reports: 3D replays of walks, line charts written as PNG and SVG with an embedded font (DejaVu Sans, so the output
//! is the same on every machine and needs no system font libraries), and Markdown tables.
//!
//! * [`plot`] — one chart type ([`plot::Chart`]: titled, labelled axes with units, a legend, line
//!   or point series) rendered to both formats.
//! * [`table`] — Markdown tables.
//! * [`replay`] — walks played in 3D in one self-contained HTML file (three.js embedded).
//! * [`video`] — frames into an animated GIF (or an MP4 through ffmpeg).
//!
//! ```
//! let md = report::markdown_table(&["walk", "x (m)"], &[vec!["learned:t1".into(), "11.04".into()]]);
//! assert!(md.contains("| learned:t1 | 11.04 |"));
//! ```

pub mod plot;
pub mod replay;
pub mod table;
pub mod video;

pub use plot::{Chart, PlotError, Series, SeriesStyle};
pub use table::markdown_table;

//! Output writers of the scenes: CSV tables, legacy-VTK meshes for ParaView and SVG line plots.
//!
//! Every writer creates the parent directory, and reports failures as [`SceneError::Io`] or
//! [`SceneError::Plot`] naming the file.

use crate::SceneError;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> SceneError + '_ {
    move |source| SceneError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `text` to `path`, creating the parent directory.
pub fn write_text(path: &Path, text: &str) -> Result<(), SceneError> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(io_error(path))?;
    }
    std::fs::write(path, text).map_err(io_error(path))
}

/// A table of numbers with named columns, written as CSV (full `f64` precision, `{:e}`). A value
/// that is not finite (a missing value, e.g. the pressure where there is no fluid) is written as
/// an empty field, so the files never hold `NaN` or `inf`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CsvTable {
    /// Column names.
    pub header: Vec<String>,
    /// Rows, each as long as the header.
    pub rows: Vec<Vec<f64>>,
}

impl CsvTable {
    /// An empty table with the given column names.
    pub fn new<S: Into<String>>(header: impl IntoIterator<Item = S>) -> Self {
        Self {
            header: header.into_iter().map(Into::into).collect(),
            rows: Vec::new(),
        }
    }

    /// Appends a row; it must have one value per column.
    pub fn push(&mut self, row: Vec<f64>) -> Result<(), SceneError> {
        if row.len() != self.header.len() {
            return Err(SceneError::Table {
                columns: self.header.len(),
                values: row.len(),
            });
        }
        self.rows.push(row);
        Ok(())
    }

    /// The values of the column named `name`, if there is one.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.header.iter().position(|h| h == name)?;
        Some(self.rows.iter().map(|r| r[j]).collect())
    }

    /// The CSV text of the table.
    pub fn to_csv(&self) -> String {
        let mut s = self.header.join(",");
        s.push('\n');
        for row in &self.rows {
            let cells: Vec<String> = row
                .iter()
                .map(|v| {
                    if v.is_finite() {
                        format!("{v:e}")
                    } else {
                        String::new()
                    }
                })
                .collect();
            s.push_str(&cells.join(","));
            s.push('\n');
        }
        s
    }

    /// Writes the table to `path`.
    pub fn write(&self, path: &Path) -> Result<(), SceneError> {
        write_text(path, &self.to_csv())
    }
}

/// A field attached to the points or cells of a VTK mesh.
#[derive(Debug, Clone, Copy)]
pub enum VtkField<'a> {
    /// One scalar per point.
    PointScalar(&'a str, &'a [f64]),
    /// One 2D vector per point (written with a zero third component).
    PointVector(&'a str, &'a [[f64; 2]]),
    /// One scalar per cell.
    CellScalar(&'a str, &'a [f64]),
}

/// Writes a triangle mesh (and optional line cells, e.g. cohesive elements as their mid-lines)
/// as a legacy ASCII VTK unstructured grid that ParaView reads.
pub fn write_vtk(
    path: &Path,
    points: &[[f64; 2]],
    triangles: &[[u32; 3]],
    lines: &[[u32; 2]],
    fields: &[VtkField<'_>],
) -> Result<(), SceneError> {
    let mut s = String::new();
    let n_cells = triangles.len() + lines.len();
    let _ = writeln!(
        s,
        "# vtk DataFile Version 3.0\nhydrofrac\nASCII\nDATASET UNSTRUCTURED_GRID"
    );
    let _ = writeln!(s, "POINTS {} double", points.len());
    for p in points {
        let _ = writeln!(s, "{:e} {:e} 0", p[0], p[1]);
    }
    let _ = writeln!(
        s,
        "CELLS {} {}",
        n_cells,
        4 * triangles.len() + 3 * lines.len()
    );
    for t in triangles {
        let _ = writeln!(s, "3 {} {} {}", t[0], t[1], t[2]);
    }
    for l in lines {
        let _ = writeln!(s, "2 {} {}", l[0], l[1]);
    }
    let _ = writeln!(s, "CELL_TYPES {n_cells}");
    for _ in triangles {
        s.push_str("5\n");
    }
    for _ in lines {
        s.push_str("3\n");
    }
    let mut point_header = false;
    let mut cell_header = false;
    for field in fields {
        match *field {
            VtkField::PointScalar(name, v) | VtkField::CellScalar(name, v) => {
                let (expected, is_point) = match field {
                    VtkField::PointScalar(..) => (points.len(), true),
                    _ => (n_cells, false),
                };
                if v.len() != expected {
                    return Err(SceneError::Table {
                        columns: expected,
                        values: v.len(),
                    });
                }
                header(
                    &mut s,
                    is_point,
                    &mut point_header,
                    &mut cell_header,
                    expected,
                );
                let _ = writeln!(s, "SCALARS {name} double 1\nLOOKUP_TABLE default");
                for x in v {
                    let _ = writeln!(s, "{x:e}");
                }
            }
            VtkField::PointVector(name, v) => {
                if v.len() != points.len() {
                    return Err(SceneError::Table {
                        columns: points.len(),
                        values: v.len(),
                    });
                }
                header(
                    &mut s,
                    true,
                    &mut point_header,
                    &mut cell_header,
                    points.len(),
                );
                let _ = writeln!(s, "VECTORS {name} double");
                for x in v {
                    let _ = writeln!(s, "{:e} {:e} 0", x[0], x[1]);
                }
            }
        }
    }
    write_text(path, &s)
}

// VTK wants all point fields after one POINT_DATA line and all cell fields after one CELL_DATA.
fn header(s: &mut String, is_point: bool, point: &mut bool, cell: &mut bool, n: usize) {
    if is_point && !*point {
        let _ = writeln!(s, "POINT_DATA {n}");
        *point = true;
    } else if !is_point && !*cell {
        let _ = writeln!(s, "CELL_DATA {n}");
        *cell = true;
    }
}

/// How a plotted series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesStyle {
    /// A solid line (references).
    Line,
    /// Markers only (simulation outputs).
    Points,
}

/// One series of a line plot.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// (x, y) pairs.
    pub points: Vec<(f64, f64)>,
    /// Line or markers.
    pub style: SeriesStyle,
}

/// A line plot written as SVG.
#[derive(Debug, Clone)]
pub struct LinePlot {
    /// Title above the plot.
    pub title: String,
    /// Label of the horizontal axis (with units).
    pub x_label: String,
    /// Label of the vertical axis (with units).
    pub y_label: String,
    /// Logarithmic axes (both), e.g. for error against wall time.
    pub log_log: bool,
    /// The series.
    pub series: Vec<Series>,
}

impl LinePlot {
    /// Writes the plot to `path` (SVG, 800 × 600).
    pub fn write_svg(&self, path: &Path) -> Result<(), SceneError> {
        use plotters::prelude::*;
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(io_error(path))?;
        }
        let plot_err = |e: String| SceneError::Plot {
            path: PathBuf::from(path),
            message: e,
        };
        let finite: Vec<(f64, f64)> = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().copied())
            .filter(|(x, y)| {
                x.is_finite() && y.is_finite() && (!self.log_log || (*x > 0.0 && *y > 0.0))
            })
            .collect();
        if finite.is_empty() {
            return Err(plot_err("no finite point to plot".into()));
        }
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for (x, y) in &finite {
            x0 = x0.min(*x);
            x1 = x1.max(*x);
            y0 = y0.min(*y);
            y1 = y1.max(*y);
        }
        let pad = |a: f64, b: f64| {
            if b > a {
                (b - a) * 0.05
            } else {
                a.abs().max(1e-30) * 0.05
            }
        };
        let root = SVGBackend::new(path, (800, 600)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_err(e.to_string()))?;
        let colors = [BLUE, RED, BLACK, GREEN, MAGENTA, CYAN];
        macro_rules! draw {
            ($chart:expr) => {{
                let mut chart = $chart;
                chart
                    .configure_mesh()
                    .x_desc(self.x_label.as_str())
                    .y_desc(self.y_label.as_str())
                    .draw()
                    .map_err(|e| plot_err(e.to_string()))?;
                for (i, s) in self.series.iter().enumerate() {
                    let c = colors[i % colors.len()];
                    let pts: Vec<(f64, f64)> = s
                        .points
                        .iter()
                        .copied()
                        .filter(|(x, y)| {
                            x.is_finite()
                                && y.is_finite()
                                && (!self.log_log || (*x > 0.0 && *y > 0.0))
                        })
                        .collect();
                    let anno = match s.style {
                        SeriesStyle::Line => chart
                            .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                            .map_err(|e| plot_err(e.to_string()))?,
                        SeriesStyle::Points => chart
                            .draw_series(pts.into_iter().map(|p| Circle::new(p, 3, c.filled())))
                            .map_err(|e| plot_err(e.to_string()))?,
                    };
                    anno.label(s.label.as_str()).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                    });
                }
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK)
                    .draw()
                    .map_err(|e| plot_err(e.to_string()))?;
            }};
        }
        let mut builder = ChartBuilder::on(&root);
        builder
            .caption(self.title.as_str(), ("sans-serif", 22))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70);
        if self.log_log {
            draw!(
                builder
                    .build_cartesian_2d(
                        (x0 / 1.2..x1 * 1.2).log_scale(),
                        (y0 / 1.2..y1 * 1.2).log_scale()
                    )
                    .map_err(|e| plot_err(e.to_string()))?
            );
        } else {
            draw!(
                builder
                    .build_cartesian_2d(
                        x0 - pad(x0, x1)..x1 + pad(x0, x1),
                        y0 - pad(y0, y1)..y1 + pad(y0, y1)
                    )
                    .map_err(|e| plot_err(e.to_string()))?
            );
        }
        root.present().map_err(|e| plot_err(e.to_string()))?;
        Ok(())
    }
}

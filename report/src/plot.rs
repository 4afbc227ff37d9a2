//! The two kinds of figure the report draws, each to PNG and SVG from one description: panels
//! of curves (histories, profiles, waveforms) and panels of a coloured field on a plane
//! (pressure on the mid-plane, axial velocity with secondary arrows, the wall indices), with a
//! colour bar.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

/// DejaVu Sans, embedded so that bitmaps render text on a machine without fonts (fonts/LICENSE).
static FONT: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        plotters::style::register_font(FAMILY, FontStyle::Normal, FONT)
            .unwrap_or_else(|_| panic!("the embedded DejaVu Sans is a valid font"));
    });
}

/// Colours of the curves, in order: distinguishable and printable (Okabe–Ito).
const PALETTE: [RGBColor; 6] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(230, 159, 0),
];

pub fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

#[derive(Clone)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub colour: usize,
    /// Markers only (measured points against analytic lines).
    pub markers: bool,
}

#[derive(Clone)]
pub struct LinePanel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
}

/// Panels of curves in a grid of `columns`.
pub struct Lines {
    pub panels: Vec<LinePanel>,
    pub columns: usize,
    pub panel_size: (u32, u32),
}

/// How values map to colours.
#[derive(Clone, Copy)]
pub enum Scale {
    /// Low to high (viridis): magnitudes, indices.
    Sequential,
    /// Symmetric about zero (blue, white, red): signed quantities where the sign matters.
    Diverging,
}

pub enum Mark {
    /// A grid cell of this size in data units, centred on the point.
    Cell(f64, f64),
    /// A dot of this radius in pixels (scattered surface points).
    Dot(i32),
}

pub struct FieldPanel {
    pub title: String,
    /// (x, y, value), drawn in order: later points cover earlier ones.
    pub points: Vec<(f64, f64, f64)>,
    /// (x, y, dx, dy) in data units.
    pub arrows: Vec<(f64, f64, f64, f64)>,
}

pub struct Field {
    pub panels: Vec<FieldPanel>,
    pub columns: usize,
    pub panel_size: (u32, u32),
    pub x_label: String,
    pub y_label: String,
    pub value_label: String,
    pub mark: Mark,
    pub scale: Scale,
}

/// Something drawable on any plotters backend.
pub trait Figure {
    fn size(&self) -> (u32, u32);
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

/// Draw `figure` to `dir/name.png` and `dir/name.svg`, each written whole or not at all.
pub fn render(figure: &impl Figure, dir: &Path, name: &str) -> Result<[PathBuf; 2], String> {
    register_font();
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let png = dir.join(format!("{name}.png"));
    let svg = dir.join(format!("{name}.svg"));
    let size = figure.size();
    let tmp = pipeline::atomic::temp_path(&png);
    let drawn = (|| {
        let area = BitMapBackend::new(&tmp, size).into_drawing_area();
        area.fill(&WHITE).map_err(err)?;
        figure.draw(&area)?;
        area.present().map_err(err)
    })();
    drawn
        .and_then(|_| pipeline::atomic::commit(&tmp, &png).map_err(err))
        .map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            format!("{}: {e}", png.display())
        })?;
    let mut text = String::new();
    {
        let area = SVGBackend::with_string(&mut text, size).into_drawing_area();
        area.fill(&WHITE).map_err(err)?;
        figure.draw(&area)?;
        area.present().map_err(err)?;
    }
    pipeline::atomic::write(&svg, text.as_bytes())
        .map_err(|e| format!("{}: {e}", svg.display()))?;
    Ok([png, svg])
}

/// The range of `values` (finite ones), widened when flat so that axes stay drawable.
pub fn range(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.into_iter().filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return None;
    }
    if hi - lo <= 1e-12 * hi.abs().max(lo.abs()).max(1e-300) {
        let pad = if hi == 0.0 { 1.0 } else { 0.05 * hi.abs() };
        return Some((lo - pad, hi + pad));
    }
    Some((lo, hi))
}

fn pad((lo, hi): (f64, f64), f: f64) -> (f64, f64) {
    let d = (hi - lo) * f;
    (lo - d, hi + d)
}

impl Figure for Lines {
    fn size(&self) -> (u32, u32) {
        let rows = self.panels.len().div_ceil(self.columns) as u32;
        (
            self.panel_size.0 * self.columns as u32,
            self.panel_size.1 * rows,
        )
    }

    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let rows = self.panels.len().div_ceil(self.columns);
        let cells = area.split_evenly((rows, self.columns));
        for (panel, cell) in self.panels.iter().zip(cells.iter()) {
            let all = || panel.series.iter().flat_map(|s| s.points.iter());
            let (Some(xr), Some(yr)) = (range(all().map(|p| p.0)), range(all().map(|p| p.1)))
            else {
                continue;
            };
            let yr = pad(yr, 0.05);
            let mut chart = ChartBuilder::on(cell)
                .caption(&panel.title, (FAMILY, 18))
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(70)
                .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
                .map_err(err)?;
            chart
                .configure_mesh()
                .x_desc(&panel.x_label)
                .y_desc(&panel.y_label)
                .label_style((FAMILY, 13))
                .light_line_style(RGBColor(235, 235, 235))
                .draw()
                .map_err(err)?;
            for s in &panel.series {
                let c = colour(s.colour);
                let annotated = if s.markers {
                    chart
                        .draw_series(
                            s.points
                                .iter()
                                .map(|&p| Circle::new(p, 4, c.filled()))
                                .collect::<Vec<_>>(),
                        )
                        .map_err(err)?
                } else {
                    chart
                        .draw_series(LineSeries::new(s.points.iter().copied(), c.stroke_width(2)))
                        .map_err(err)?
                };
                if !s.label.is_empty() {
                    annotated.label(&s.label).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(3))
                    });
                }
            }
            if panel.series.iter().any(|s| !s.label.is_empty()) {
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.85))
                    .border_style(RGBColor(180, 180, 180))
                    .label_font((FAMILY, 13))
                    .position(legend_corner(all(), xr, yr))
                    .draw()
                    .map_err(err)?;
            }
        }
        Ok(())
    }
}

/// The corner of the plot the legend covers the fewest points in (see [`emptiest_corner`]).
fn legend_corner<'a>(
    points: impl Iterator<Item = &'a (f64, f64)>,
    x: (f64, f64),
    y: (f64, f64),
) -> SeriesLabelPosition {
    match emptiest_corner(points, x, y) {
        1 => SeriesLabelPosition::UpperLeft,
        2 => SeriesLabelPosition::LowerRight,
        3 => SeriesLabelPosition::LowerLeft,
        _ => SeriesLabelPosition::UpperRight,
    }
}

/// Of the corners upper right, upper left, lower right, lower left (0–3), the one whose box of
/// 40% of the width and 30% of the height holds the fewest points; the first on a tie.
fn emptiest_corner<'a>(
    points: impl Iterator<Item = &'a (f64, f64)>,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> usize {
    let mut counts = [0usize; 4];
    for &(x, y) in points {
        let (u, v) = ((x - x0) / (x1 - x0), (y - y0) / (y1 - y0));
        let (right, left, upper, lower) = (u > 0.6, u < 0.4, v > 0.7, v < 0.3);
        for (k, inside) in [upper && right, upper && left, lower && right, lower && left]
            .into_iter()
            .enumerate()
        {
            counts[k] += inside as usize;
        }
    }
    (0..4).min_by_key(|&k| counts[k]).unwrap_or(0)
}

/// Viridis at five stops, linearly interpolated.
pub(crate) fn viridis(t: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    interpolate(&STOPS, t)
}

fn diverging(t: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (33.0, 102.0, 172.0),
        (146.0, 197.0, 222.0),
        (247.0, 247.0, 247.0),
        (244.0, 165.0, 130.0),
        (178.0, 24.0, 43.0),
    ];
    interpolate(&STOPS, t)
}

fn interpolate(stops: &[(f64, f64, f64)], t: f64) -> RGBColor {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (stops.len() - 1) as f64;
    let i = (x.floor() as usize).min(stops.len() - 2);
    let f = x - i as f64;
    let (a, b) = (stops[i], stops[i + 1]);
    let m = |u: f64, v: f64| (u + f * (v - u)).round() as u8;
    RGBColor(m(a.0, b.0), m(a.1, b.1), m(a.2, b.2))
}

impl Field {
    /// The colour range over all panels; symmetric about zero for a diverging scale.
    fn value_range(&self) -> (f64, f64) {
        let r = range(
            self.panels
                .iter()
                .flat_map(|p| p.points.iter().map(|q| q.2)),
        )
        .unwrap_or((0.0, 1.0));
        match self.scale {
            Scale::Sequential => r,
            Scale::Diverging => {
                let m = r.0.abs().max(r.1.abs());
                (-m, m)
            }
        }
    }

    fn colour_of(&self, v: f64, (lo, hi): (f64, f64)) -> RGBColor {
        let t = (v - lo) / (hi - lo);
        match self.scale {
            Scale::Sequential => viridis(t),
            Scale::Diverging => diverging(t),
        }
    }
}

const BAR_WIDTH: u32 = 150;

/// Tick labels with as many decimals as the range needs (a colour bar over 0.7 m/s needs two,
/// one over 9 Pa one), in scientific notation far from unity.
fn ticks((lo, hi): (f64, f64)) -> impl Fn(&f64) -> String {
    let span = (hi - lo).abs().max(1e-300);
    let big = lo.abs().max(hi.abs());
    let decimals = (1.0 - span.log10().floor()).clamp(0.0, 6.0) as usize;
    move |v: &f64| {
        if !(1e-3..1e5).contains(&big) {
            format!("{v:.2e}")
        } else if v.abs() < 0.5 * 10f64.powi(-(decimals as i32)) {
            "0".into()
        } else {
            format!("{v:.decimals$}")
        }
    }
}

impl Figure for Field {
    fn size(&self) -> (u32, u32) {
        let rows = self.panels.len().div_ceil(self.columns) as u32;
        (
            self.panel_size.0 * self.columns as u32 + BAR_WIDTH,
            self.panel_size.1 * rows,
        )
    }

    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (w, _) = self.size();
        let (plots, bar) = area.split_horizontally(w - BAR_WIDTH);
        let rows = self.panels.len().div_ceil(self.columns);
        let cells = plots.split_evenly((rows, self.columns));
        let vr = self.value_range();
        let (xr, yr) = self.extent();
        for (panel, cell) in self.panels.iter().zip(cells.iter()) {
            self.draw_panel(panel, cell, (xr, yr), vr)?;
        }
        self.draw_bar(&bar, vr)
    }
}

impl Field {
    /// One extent for every panel, with equal scales on both axes: shapes are not distorted
    /// and panels compare side by side. The marks' extent padded by 3%, then widened along the
    /// axis whose data-per-pixel is the smaller.
    fn extent(&self) -> ((f64, f64), (f64, f64)) {
        let (hx, hy) = match self.mark {
            Mark::Cell(dx, dy) => (dx / 2.0, dy / 2.0),
            Mark::Dot(_) => (0.0, 0.0),
        };
        let points = || self.panels.iter().flat_map(|p| p.points.iter());
        let mut xr = range(points().flat_map(|q| [q.0 - hx, q.0 + hx])).unwrap_or((0.0, 1.0));
        let mut yr = range(points().flat_map(|q| [q.1 - hy, q.1 + hy])).unwrap_or((0.0, 1.0));
        xr = pad(xr, 0.03);
        yr = pad(yr, 0.03);
        let (pw, ph) = (
            self.panel_size.0 as f64 - 20.0 - 55.0,
            self.panel_size.1 as f64 - 20.0 - 40.0 - 26.0,
        );
        let (sx, sy) = ((xr.1 - xr.0) / pw, (yr.1 - yr.0) / ph);
        if sx > sy {
            let c = 0.5 * (yr.0 + yr.1);
            let h = 0.5 * sx * ph;
            yr = (c - h, c + h);
        } else {
            let c = 0.5 * (xr.0 + xr.1);
            let h = 0.5 * sy * pw;
            xr = (c - h, c + h);
        }
        (xr, yr)
    }

    /// One panel in `cell` over the extent (x, y): its marks coloured over `vr`, then its
    /// arrows.
    fn draw_panel<DB: DrawingBackend>(
        &self,
        panel: &FieldPanel,
        cell: &DrawingArea<DB, Shift>,
        (xr, yr): ((f64, f64), (f64, f64)),
        vr: (f64, f64),
    ) -> Result<(), String> {
        let mut chart = ChartBuilder::on(cell)
            .caption(&panel.title, (FAMILY, 17))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style((FAMILY, 12))
            .draw()
            .map_err(err)?;
        match self.mark {
            Mark::Cell(dx, dy) => {
                chart
                    .draw_series(panel.points.iter().map(|&(x, y, v)| {
                        Rectangle::new(
                            [(x - dx / 2.0, y - dy / 2.0), (x + dx / 2.0, y + dy / 2.0)],
                            self.colour_of(v, vr).filled(),
                        )
                    }))
                    .map_err(err)?;
            }
            Mark::Dot(r) => {
                chart
                    .draw_series(
                        panel.points.iter().map(|&(x, y, v)| {
                            Circle::new((x, y), r, self.colour_of(v, vr).filled())
                        }),
                    )
                    .map_err(err)?;
            }
        }
        for &arrow in &panel.arrows {
            let Some([shaft, head]) = arrow_strokes(arrow) else {
                continue;
            };
            let style = BLACK.stroke_width(1);
            chart
                .draw_series([
                    PathElement::new(shaft, style),
                    PathElement::new(head, style),
                ])
                .map_err(err)?;
        }
        Ok(())
    }

    /// The colour bar of the panels' scale.
    fn draw_bar<DB: DrawingBackend>(
        &self,
        bar: &DrawingArea<DB, Shift>,
        vr: (f64, f64),
    ) -> Result<(), String> {
        colour_bar(bar, vr, &self.value_label, &|v| self.colour_of(v, vr))
    }
}

/// A colour bar: 64 bands from the bottom of `vr` to its top, with ticks and `label`.
fn colour_bar<DB: DrawingBackend>(
    bar: &DrawingArea<DB, Shift>,
    vr: (f64, f64),
    label: &str,
    colour: &dyn Fn(f64) -> RGBColor,
) -> Result<(), String> {
    let mut chart = ChartBuilder::on(bar)
        .margin_top(40)
        .margin_bottom(50)
        .margin_right(10)
        .y_label_area_size(100)
        .build_cartesian_2d(0.0..1.0, vr.0..vr.1)
        .map_err(err)?;
    let format = ticks(vr);
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_label_formatter(&format)
        .y_desc(label)
        .label_style((FAMILY, 12))
        .draw()
        .map_err(err)?;
    let n = 64;
    chart
        .draw_series((0..n).map(|k| {
            let a = vr.0 + (vr.1 - vr.0) * k as f64 / n as f64;
            let b = vr.0 + (vr.1 - vr.0) * (k + 1) as f64 / n as f64;
            Rectangle::new([(0.0, a), (1.0, b)], colour(0.5 * (a + b)).filled())
        }))
        .map_err(err)?;
    Ok(())
}

/// A rendered image with its title (a surface view).
pub struct ViewImage {
    pub title: String,
    /// RGB, row-major, `Views::size`.
    pub pixels: Vec<u8>,
}

/// Rendered views two to a row, a title above each and a 5 mm bar below, with a viridis colour
/// bar over `limits`. The images are bitmaps in both files (the SVG embeds them as PNG).
pub struct Views {
    pub images: Vec<ViewImage>,
    pub size: (u32, u32),
    pub value_label: String,
    pub limits: (f64, f64),
    /// The length of 5 mm in the images \[px\].
    pub scale_bar: f64,
}

const VIEW_MARGIN: u32 = 10;
const VIEW_TITLE: u32 = 30;
const VIEW_FOOT: u32 = 26;

impl Views {
    /// Each image's place in the figure: (x, y, width, height) \[px\].
    pub fn rects(&self) -> Vec<[u32; 4]> {
        let (w, h) = self.size;
        (0..self.images.len() as u32)
            .map(|i| {
                let (row, col) = (i / 2, i % 2);
                [
                    VIEW_MARGIN + col * (w + 2 * VIEW_MARGIN),
                    VIEW_TITLE + row * (h + VIEW_TITLE + VIEW_FOOT),
                    w,
                    h,
                ]
            })
            .collect()
    }
}

impl Figure for Views {
    fn size(&self) -> (u32, u32) {
        let rows = self.images.len().div_ceil(2) as u32;
        (
            2 * (self.size.0 + 2 * VIEW_MARGIN) + BAR_WIDTH,
            rows * (self.size.1 + VIEW_TITLE + VIEW_FOOT),
        )
    }

    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (w, _) = self.size();
        let (plots, bar) = area.split_horizontally(w - BAR_WIDTH);
        let title = TextStyle::from((FAMILY, 16).into_font()).color(&BLACK);
        for (image, [x, y, iw, ih]) in self.images.iter().zip(self.rects()) {
            let (x, y) = (x as i32, y as i32);
            plots
                .draw_text(&image.title, &title, (x, y - 22))
                .map_err(err)?;
            let element = BitMapElement::<_, plotters::backend::RGBPixel>::with_ref(
                (x, y),
                (iw, ih),
                &image.pixels,
            )
            .ok_or("a view's pixels do not match its size")?;
            plots.draw(&element).map_err(err)?;
            let foot = y + ih as i32 + 14;
            let len = self.scale_bar.round() as i32;
            plots
                .draw(&PathElement::new(
                    vec![(x + 10, foot), (x + 10 + len, foot)],
                    BLACK.stroke_width(3),
                ))
                .map_err(err)?;
            plots
                .draw_text("5 mm", &title, (x + 18 + len, foot - 9))
                .map_err(err)?;
        }
        colour_bar(&bar, self.limits, &self.value_label, &|v| {
            viridis((v - self.limits.0) / (self.limits.1 - self.limits.0))
        })
    }
}

/// The strokes of the arrow (x, y, dx, dy): the shaft from (x, y) to the tip, and the head, two
/// strokes at ±25° back from the tip, a third of the shaft long. None for a zero arrow.
fn arrow_strokes((x, y, dx, dy): (f64, f64, f64, f64)) -> Option<[Vec<(f64, f64)>; 2]> {
    let (tx, ty) = (x + dx, y + dy);
    let len = (dx * dx + dy * dy).sqrt();
    if len <= 0.0 {
        return None;
    }
    let (ux, uy) = (dx / len, dy / len);
    let hl = 0.35 * len;
    let (c, s) = (25f64.to_radians().cos(), 25f64.to_radians().sin());
    let left = (tx - hl * (c * ux - s * uy), ty - hl * (s * ux + c * uy));
    let right = (tx - hl * (c * ux + s * uy), ty - hl * (-s * ux + c * uy));
    Some([vec![(x, y), (tx, ty)], vec![left, (tx, ty), right]])
}

#[cfg(test)]
mod tests {
    use super::emptiest_corner;

    #[test]
    fn the_legend_goes_where_the_curve_is_not() {
        let (x, y) = ((0.0, 1.0), (0.0, 1.0));
        // A curve falling from upper left to lower right leaves the upper right free.
        let falling: Vec<(f64, f64)> = (0..=10)
            .map(|k| (k as f64 / 10.0, 1.0 - k as f64 / 10.0))
            .collect();
        assert_eq!(emptiest_corner(falling.iter(), x, y), 0);
        // One rising to the upper right: the upper left is free.
        let rising: Vec<(f64, f64)> = (0..=10)
            .map(|k| (k as f64 / 10.0, k as f64 / 10.0))
            .collect();
        assert_eq!(emptiest_corner(rising.iter(), x, y), 1);
    }
}

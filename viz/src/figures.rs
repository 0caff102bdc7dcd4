//! The pictures: each figure is drawn once for any plotters backend and rendered both as PNG
//! (bitmap, text in the bundled DejaVu Sans) and as SVG.
//!
//! - [`ForceHistory`]: Fx by both force methods and Fy against time (the paper's Fig. 2);
//! - [`FieldMap`]: a cell field as a colour map with the structure outline and a colour bar
//!   (concentration, Fig. 3; -sigma_xx, Fig. 4);
//! - [`VelocityField`]: velocity vectors coloured by speed (Fig. 5);
//! - [`XyChart`]: points and lines with optional bands (convergence plots, the study's Figs 7-9,
//!   the work-precision diagram).
//!
//! Axes are in metres, seconds, MN; every colour bar names its quantity and unit.

use plotters::coord::Shift;
use plotters::prelude::*;

use icepic_solver::scene::{Shape, Structure};

use icepic_harness::record::fields::FieldSnapshot;

/// A rendered figure.
#[derive(Debug, Clone)]
pub struct Picture {
    pub width: u32,
    pub height: u32,
    pub png: Vec<u8>,
    pub svg: String,
}

/// Anything that can draw itself on a drawing area of a given size.
pub trait Figure {
    /// Pixel size (width, height).
    fn size(&self) -> (u32, u32);
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError>;
}

/// Why a figure could not be drawn or encoded.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// The drawing backend failed; its error (generic over the backend) as it describes itself.
    #[error("drawing: {0}")]
    Drawing(String),
    #[error("PNG encoder: {0}")]
    Png(#[source] image::ImageError),
}

fn err<E: std::fmt::Debug>(e: E) -> FigureError {
    FigureError::Drawing(format!("{e:?}"))
}

/// Render a figure as PNG and SVG.
pub fn render(fig: &impl Figure) -> Result<Picture, FigureError> {
    crate::fonts::register();
    let (w, h) = fig.size();
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        fig.draw(&root)?;
        root.present().map_err(err)?;
    }
    let mut png = Vec::new();
    {
        use image::ImageEncoder as _;
        image::codecs::png::PngEncoder::new(&mut png)
            .write_image(&rgb, w, h, image::ColorType::Rgb8)
            .map_err(FigureError::Png)?;
    }
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        fig.draw(&root)?;
        root.present().map_err(err)?;
    }
    Ok(Picture { width: w, height: h, png, svg })
}

const FONT: &str = "sans-serif";

fn font(size: u32) -> TextStyle<'static> {
    (FONT, size).into_font().into()
}

/// A tick label: whole numbers without decimals, others to 4 significant digits.
pub fn tick(v: &f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        return "0".into();
    }
    if (v.round() - v).abs() < 1e-9 * a.max(1.0) && a < 1e6 {
        return format!("{v:.0}");
    }
    if !(1e-3..1e6).contains(&a) {
        return format!("{v:.1e}");
    }
    let digits = (3 - a.log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

// ---------------------------------------------------------------------------------------------
// Colour maps

/// A perceptually ordered colour map given by anchors at equal spacing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColorMap {
    Viridis,
    Inferno,
}

const VIRIDIS: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (71, 44, 122),
    (59, 81, 139),
    (44, 113, 142),
    (33, 144, 141),
    (39, 173, 129),
    (92, 200, 99),
    (170, 220, 50),
    (253, 231, 37),
];
const INFERNO: [(u8, u8, u8); 9] = [
    (0, 0, 4),
    (31, 12, 72),
    (85, 15, 109),
    (136, 34, 106),
    (186, 54, 85),
    (227, 89, 51),
    (249, 140, 10),
    (249, 201, 50),
    (252, 255, 164),
];

impl ColorMap {
    /// The colour at `s` in [0, 1] (clamped; NaN maps to grey).
    pub fn at(self, s: f64) -> RGBColor {
        if s.is_nan() {
            return RGBColor(128, 128, 128);
        }
        let a = match self {
            ColorMap::Viridis => &VIRIDIS,
            ColorMap::Inferno => &INFERNO,
        };
        let x = s.clamp(0.0, 1.0) * (a.len() - 1) as f64;
        let k = (x.floor() as usize).min(a.len() - 2);
        let f = x - k as f64;
        let mix = |p: u8, q: u8| (p as f64 + f * (q as f64 - p as f64)).round() as u8;
        RGBColor(mix(a[k].0, a[k + 1].0), mix(a[k].1, a[k + 1].1), mix(a[k].2, a[k + 1].2))
    }
}

/// A colour scale: map, range and the label of the colour bar (quantity and unit).
#[derive(Debug, Clone)]
pub struct Scale {
    pub map: ColorMap,
    pub min: f64,
    pub max: f64,
    pub label: String,
}

impl Scale {
    pub fn color(&self, v: f64) -> RGBColor {
        let span = self.max - self.min;
        self.map.at(if span > 0.0 { (v - self.min) / span } else { 0.0 })
    }
}

fn colour_bar<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, scale: &Scale, top: u32) -> Result<(), FigureError> {
    let (lo, hi) = if scale.max > scale.min { (scale.min, scale.max) } else { (scale.min, scale.min + 1.0) };
    let mut chart = ChartBuilder::on(area)
        .margin_top(top)
        .margin_bottom(55)
        .margin_right(10)
        .y_label_area_size(0)
        .right_y_label_area_size(75)
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_x_axis()
        .disable_x_mesh()
        .disable_y_mesh()
        .y_label_style(font(14))
        .y_label_formatter(&tick)
        .y_desc(scale.label.as_str())
        .axis_desc_style(font(15))
        .draw()
        .map_err(err)?;
    let n = 128;
    chart
        .draw_series((0..n).map(|k| {
            let a = lo + (hi - lo) * k as f64 / n as f64;
            let b = lo + (hi - lo) * (k + 1) as f64 / n as f64;
            Rectangle::new([(0.0, a), (1.0, b)], scale.color(0.5 * (a + b)).filled())
        }))
        .map_err(err)?;
    chart.draw_series(std::iter::once(Rectangle::new([(0.0, lo), (1.0, hi)], BLACK))).map_err(err)?;
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Structure outlines

/// The outline of a structure as a closed polygon (m), as `structure::contains` defines it.
pub fn outline(s: &Structure) -> Vec<(f64, f64)> {
    let [cx, cy] = s.center;
    let a = 0.5 * s.width;
    let pts: Vec<(f64, f64)> = match s.shape {
        Shape::Circle => (0..96)
            .map(|k| {
                let th = std::f64::consts::TAU * k as f64 / 96.0;
                (a * th.cos(), a * th.sin())
            })
            .collect(),
        Shape::Square => vec![(a, a), (-a, a), (-a, -a), (a, -a)],
        Shape::Octagon => {
            let b = a * (std::f64::consts::SQRT_2 - 1.0);
            vec![(a, b), (b, a), (-b, a), (-a, b), (-a, -b), (-b, -a), (b, -a), (a, -b)]
        }
        Shape::Diamond => vec![(a, 0.0), (0.0, a), (-a, 0.0), (0.0, -a)],
        Shape::RotatedSquare => {
            let d = s.width / std::f64::consts::SQRT_2;
            vec![(d, 0.0), (0.0, d), (-d, 0.0), (0.0, -d)]
        }
    };
    pts.into_iter().map(|(x, y)| (cx + x, cy + y)).collect()
}

// ---------------------------------------------------------------------------------------------
// Maps over the channel

/// The channel, its structures and a title: what every map shares.
#[derive(Debug, Clone)]
pub struct MapFrame {
    pub length: f64,
    pub width: f64,
    pub structures: Vec<Structure>,
    pub title: String,
}

const MAP_PLOT_WIDTH: u32 = 900;
const MAP_LEFT: u32 = 70;
const MAP_BAR: u32 = 170;
const MAP_TOP: u32 = 45;
const MAP_BOTTOM: u32 = 55;

impl MapFrame {
    fn size(&self) -> (u32, u32) {
        let plot_h = (MAP_PLOT_WIDTH as f64 * self.width / self.length).round().max(120.0) as u32;
        (MAP_LEFT + MAP_PLOT_WIDTH + 20 + MAP_BAR, MAP_TOP + plot_h + MAP_BOTTOM)
    }

    /// Draw the frame (title, axes in metres) and return the chart and the colour-bar area.
    #[allow(clippy::type_complexity)]
    fn chart<'a, DB: DrawingBackend>(
        &self,
        root: &'a DrawingArea<DB, Shift>,
    ) -> Result<
        (
            ChartContext<
                'a,
                DB,
                Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
            >,
            DrawingArea<DB, Shift>,
        ),
        FigureError,
    > {
        let (w, _) = self.size();
        let (left, right) = root.split_horizontally(w - MAP_BAR);
        let mut chart = ChartBuilder::on(&left)
            .caption(self.title.as_str(), font(20))
            .margin_top(8)
            .margin_right(20)
            .x_label_area_size(MAP_BOTTOM - 5)
            .y_label_area_size(MAP_LEFT)
            .build_cartesian_2d(0.0..self.length, 0.0..self.width)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .label_style(font(14))
            .axis_desc_style(font(15))
            .draw()
            .map_err(err)?;
        Ok((chart, right))
    }
}

fn draw_structures<DB: DrawingBackend, CT: CoordTranslate<From = (f64, f64)>>(
    chart: &mut ChartContext<'_, DB, CT>,
    structures: &[Structure],
) -> Result<(), FigureError> {
    for s in structures {
        let mut pts = outline(s);
        chart.draw_series(std::iter::once(Polygon::new(pts.clone(), WHITE.filled()))).map_err(err)?;
        pts.push(pts[0]);
        chart.draw_series(std::iter::once(PathElement::new(pts, BLACK.stroke_width(2)))).map_err(err)?;
    }
    Ok(())
}

/// A cell field as a colour map (Figs 3 and 4).
#[derive(Debug, Clone)]
pub struct FieldMap {
    pub frame: MapFrame,
    pub nx: usize,
    pub ny: usize,
    pub dx: f64,
    /// Per cell, index i ny + j.
    pub values: Vec<f64>,
    pub scale: Scale,
    /// Cells drawn light grey instead (open water), if any.
    pub blank: Option<Vec<bool>>,
}

impl FieldMap {
    /// The concentration field (Fig. 3), on 0..1.
    pub fn concentration(frame: MapFrame, s: &FieldSnapshot) -> FieldMap {
        FieldMap {
            frame,
            nx: s.nx,
            ny: s.ny,
            dx: s.dx,
            values: s.concentration.clone(),
            scale: Scale { map: ColorMap::Viridis, min: 0.0, max: 1.0, label: "concentration A (-)".into() },
            blank: None,
        }
    }

    /// -sigma_xx in kN/m (Fig. 4), compressive positive; open water (A = 0) grey.
    pub fn sigma_xx(frame: MapFrame, s: &FieldSnapshot) -> FieldMap {
        let values: Vec<f64> = s.sigma_xx.iter().map(|x| x / 1e3).collect();
        let max = values.iter().cloned().fold(0.0, f64::max);
        let min = values.iter().cloned().fold(0.0, f64::min);
        FieldMap {
            frame,
            nx: s.nx,
            ny: s.ny,
            dx: s.dx,
            values,
            scale: Scale {
                map: ColorMap::Inferno,
                min,
                max: if max > min { max } else { min + 1.0 },
                label: "−σxx, compressive positive (kN/m)".into(),
            },
            blank: Some(s.concentration.iter().map(|&a| a <= 0.0).collect()),
        }
    }
}

impl Figure for FieldMap {
    fn size(&self) -> (u32, u32) {
        self.frame.size()
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
        let (mut chart, bar) = self.frame.chart(root)?;
        let dx = self.dx;
        let blank = |c: usize| self.blank.as_ref().is_some_and(|b| b[c]);
        chart
            .draw_series((0..self.nx).flat_map(|i| (0..self.ny).map(move |j| (i, j))).map(|(i, j)| {
                let c = i * self.ny + j;
                let color = if blank(c) { RGBColor(225, 225, 225) } else { self.scale.color(self.values[c]) };
                let (x0, y0) = (i as f64 * dx, j as f64 * dx);
                Rectangle::new([(x0, y0), (x0 + dx, y0 + dx)], color.filled())
            }))
            .map_err(err)?;
        draw_structures(&mut chart, &self.frame.structures)?;
        colour_bar(&bar, &self.scale, MAP_TOP)
    }
}

/// Velocity vectors at the nodes, coloured by speed, over the concentration in grey (Fig. 5).
#[derive(Debug, Clone)]
pub struct VelocityField {
    pub frame: MapFrame,
    pub snapshot: FieldSnapshot,
    /// Every `stride`-th node along x and y carries an arrow.
    pub stride: usize,
}

impl VelocityField {
    /// About 40 arrows along the channel.
    pub fn new(frame: MapFrame, snapshot: &FieldSnapshot) -> VelocityField {
        let stride = (snapshot.nx as f64 / 40.0).round().max(1.0) as usize;
        VelocityField { frame, snapshot: snapshot.clone(), stride }
    }

    fn max_speed(&self) -> f64 {
        let s = &self.snapshot;
        s.u.iter().zip(&s.v).map(|(u, v)| u.hypot(*v)).fold(0.0, f64::max)
    }
}

impl Figure for VelocityField {
    fn size(&self) -> (u32, u32) {
        self.frame.size()
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
        let s = &self.snapshot;
        let (mut chart, bar) = self.frame.chart(root)?;
        let dx = s.dx;
        chart
            .draw_series((0..s.nx).flat_map(|i| (0..s.ny).map(move |j| (i, j))).map(|(i, j)| {
                let a = s.concentration[i * s.ny + j].clamp(0.0, 1.0);
                let g = (250.0 - 70.0 * a).round() as u8;
                let (x0, y0) = (i as f64 * dx, j as f64 * dx);
                Rectangle::new([(x0, y0), (x0 + dx, y0 + dx)], RGBColor(g, g, g).filled())
            }))
            .map_err(err)?;
        draw_structures(&mut chart, &self.frame.structures)?;
        let vmax = self.max_speed();
        let scale = Scale {
            map: ColorMap::Viridis,
            min: 0.0,
            max: if vmax > 0.0 { vmax } else { 1.0 },
            label: "speed |u| (m/s)".into(),
        };
        // The fastest arrow spans 0.9 of the arrow spacing.
        let metres_per_mps = if vmax > 0.0 { 0.9 * self.stride as f64 * dx / vmax } else { 0.0 };
        let has_ice = |i: usize, j: usize| {
            let (ci, cj) = (i.min(s.nx - 1), j.min(s.ny - 1));
            [(ci, cj), (i.saturating_sub(1), cj), (ci, j.saturating_sub(1)), (i.saturating_sub(1), j.saturating_sub(1))]
                .iter()
                .any(|&(a, b)| s.concentration[a * s.ny + b] > 0.01)
        };
        let mut arrows = Vec::new();
        for i in (0..=s.nx).step_by(self.stride) {
            for j in (0..=s.ny).step_by(self.stride) {
                let n = i * (s.ny + 1) + j;
                let (u, v) = (s.u[n], s.v[n]);
                let speed = u.hypot(v);
                if speed <= 1e-9 || !has_ice(i, j) {
                    continue;
                }
                let (x0, y0) = (i as f64 * dx, j as f64 * dx);
                let (x1, y1) = (x0 + u * metres_per_mps, y0 + v * metres_per_mps);
                let head = 0.3 * speed * metres_per_mps;
                let (ux, uy) = (u / speed, v / speed);
                let side = |sgn: f64| {
                    let (c, sn) = (0.5f64.cos(), sgn * 0.5f64.sin());
                    (x1 - head * (ux * c - uy * sn), y1 - head * (uy * c + ux * sn))
                };
                let style = scale.color(speed).stroke_width(if self.stride > 1 { 2 } else { 1 });
                arrows.push(PathElement::new(vec![(x0, y0), (x1, y1)], style));
                arrows.push(PathElement::new(vec![side(1.0), (x1, y1), side(-1.0)], style));
            }
        }
        chart.draw_series(arrows).map_err(err)?;
        colour_bar(&bar, &scale, MAP_TOP)
    }
}

// ---------------------------------------------------------------------------------------------
// Force history

/// The force history of a run (Fig. 2): Fx by the mask reaction and by the face line, Fy.
#[derive(Debug, Clone)]
pub struct ForceHistory {
    pub title: String,
    /// (t, fx, fx_line, fy), N.
    pub samples: Vec<(f64, f64, f64, f64)>,
    /// A time to mark (s), e.g. the time of the field figures.
    pub marker: Option<f64>,
    /// The peak of Fx by the mask reaction to mark: (t s, Fx N).
    pub peak: Option<(f64, f64)>,
}

impl Figure for ForceHistory {
    fn size(&self) -> (u32, u32) {
        (900, 520)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
        let mn = 1e-6;
        let t_max = self.samples.iter().map(|s| s.0).fold(0.0, f64::max).max(1e-9);
        let all = self.samples.iter().flat_map(|s| [s.1, s.2, s.3]);
        let (lo, hi) = all.fold((0.0f64, 0.0f64), |(a, b), x| (a.min(x * mn), b.max(x * mn)));
        let pad = 0.05 * (hi - lo).max(1e-6);
        let mut chart = ChartBuilder::on(root)
            .caption(self.title.as_str(), font(20))
            .margin(12)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..t_max, (lo - pad)..(hi + pad))
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("time t (s)")
            .y_desc("force (MN)")
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .label_style(font(14))
            .axis_desc_style(font(15))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        // (label, colour, the sample's component): of (t, fx, fx_line, fy).
        type Component = fn(&(f64, f64, f64, f64)) -> f64;
        let series: [(&str, RGBColor, Component); 3] = [
            ("Fx, mask reaction (method a)", RGBColor(31, 119, 180), |s| s.1),
            ("Fx, −σxx along the face (method b)", RGBColor(214, 39, 40), |s| s.2),
            ("Fy, mask reaction", RGBColor(120, 120, 120), |s| s.3),
        ];
        for (label, color, get) in series {
            chart
                .draw_series(LineSeries::new(self.samples.iter().map(|s| (s.0, get(s) * mn)), color.stroke_width(2)))
                .map_err(err)?
                .label(label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(2)));
        }
        if let Some(t) = self.marker {
            let style = RGBColor(60, 60, 60);
            chart
                .draw_series(DashedLineSeries::new(vec![(t, lo - pad), (t, hi + pad)], 6, 4, style.into()))
                .map_err(err)?
                .label(format!("fields shown at t = {t} s"))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
        }
        if let Some((t, fx)) = self.peak {
            let c = RGBColor(31, 119, 180);
            chart
                .draw_series(std::iter::once(Circle::new((t, fx * mn), 6, c.stroke_width(2))))
                .map_err(err)?
                .label(format!("peak Fx (a) {:.4} MN at t = {t} s", fx * mn))
                .legend(move |(x, y)| Circle::new((x + 12, y), 5, c.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerMiddle)
            .label_font(font(14))
            .background_style(WHITE.mix(0.9))
            .border_style(RGBColor(180, 180, 180))
            .draw()
            .map_err(err)?;
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------------
// General x-y charts

/// One line of an [`XyChart`].
#[derive(Debug, Clone)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    /// Draw points (markers) and/or connect them.
    pub markers: bool,
    pub line: bool,
    pub dashed: bool,
    /// A horizontal band (lo, hi) in this series' colour (e.g. the GCI band).
    pub band: Option<(f64, f64)>,
    /// Index into the palette; default: the series' position.
    pub color: Option<usize>,
    /// A text beside each point (none when empty), e.g. the setting of a work-precision point.
    pub point_labels: Vec<String>,
}

impl Series {
    /// Markers joined by a line.
    pub fn points(label: impl Into<String>, points: Vec<(f64, f64)>) -> Series {
        Series {
            label: label.into(),
            points,
            markers: true,
            line: true,
            dashed: false,
            band: None,
            color: None,
            point_labels: Vec::new(),
        }
    }
    /// Markers only.
    pub fn scatter(label: impl Into<String>, points: Vec<(f64, f64)>) -> Series {
        Series { line: false, ..Series::points(label, points) }
    }
    /// A dashed line without markers (a model curve, an extrapolated value).
    pub fn curve(label: impl Into<String>, points: Vec<(f64, f64)>) -> Series {
        Series { markers: false, dashed: true, ..Series::points(label, points) }
    }
}

/// Points and lines on linear or logarithmic axes.
#[derive(Debug, Clone)]
pub struct XyChart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub log_y: bool,
    /// Include y = 0 in the range.
    pub y_from_zero: bool,
    pub series: Vec<Series>,
    /// Pixel size; `None` is 760 x 480.
    pub size: Option<(u32, u32)>,
}

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(90, 90, 90),
];

fn range(values: impl Iterator<Item = f64>, log: bool, from_zero: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && (!log || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return if log { (0.1, 10.0) } else { (0.0, 1.0) };
    }
    if log {
        let (a, b) = (lo.log10(), hi.log10());
        let pad = 0.08 * (b - a).max(0.3);
        (10f64.powf(a - pad), 10f64.powf(b + pad))
    } else {
        if from_zero {
            lo = lo.min(0.0);
            hi = hi.max(0.0);
        }
        let pad = 0.08 * (hi - lo).max(1e-12 * hi.abs().max(1.0));
        (if from_zero && lo == 0.0 { 0.0 } else { lo - pad }, hi + pad)
    }
}

impl XyChart {
    fn draw_on<DB: DrawingBackend, X, Y>(
        &self,
        root: &DrawingArea<DB, Shift>,
        x: X,
        y: Y,
        y_range: (f64, f64),
    ) -> Result<(), FigureError>
    where
        X: plotters::coord::ranged1d::AsRangedCoord<Value = f64>,
        Y: plotters::coord::ranged1d::AsRangedCoord<Value = f64>,
        X::CoordDescType: plotters::coord::ranged1d::ValueFormatter<f64>,
        Y::CoordDescType: plotters::coord::ranged1d::ValueFormatter<f64>,
    {
        let mut chart = ChartBuilder::on(root)
            .caption(self.title.as_str(), font(19))
            .margin(12)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(x, y)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .label_style(font(14))
            .axis_desc_style(font(15))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        let (x_lo, x_hi) = range(self.series.iter().flat_map(|s| s.points.iter().map(|p| p.0)), self.log_x, false);
        for (k, s) in self.series.iter().enumerate() {
            let color = PALETTE[s.color.unwrap_or(k) % PALETTE.len()];
            if let Some((lo, hi)) = s.band {
                let (lo, hi) = (lo.max(y_range.0), hi.min(y_range.1));
                chart
                    .draw_series(std::iter::once(Rectangle::new([(x_lo, lo), (x_hi, hi)], color.mix(0.15).filled())))
                    .map_err(err)?;
            }
            let shown = |p: &(f64, f64)| {
                p.0.is_finite() && p.1.is_finite() && (!self.log_x || p.0 > 0.0) && (!self.log_y || p.1 > 0.0)
            };
            let pts: Vec<(f64, f64)> = s.points.iter().cloned().filter(shown).collect();
            let style = color.stroke_width(2);
            let anno = if s.line && s.dashed {
                chart.draw_series(DashedLineSeries::new(pts.clone(), 8, 5, style)).map_err(err)?
            } else if s.line {
                chart.draw_series(LineSeries::new(pts.clone(), style)).map_err(err)?
            } else {
                chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, color.filled()))).map_err(err)?
            };
            let _ = anno;
            if s.markers && s.line {
                chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, color.filled()))).map_err(err)?;
            }
            let labelled = s.points.iter().zip(&s.point_labels).filter(|(p, _)| shown(p));
            chart.draw_series(labelled.map(|(&p, l)| Text::new(format!("  {l}"), p, font(11)))).map_err(err)?;
        }
        Ok(())
    }

    /// The ticks of a logarithmic x axis: the decades in range, or, when the range holds fewer
    /// than three, the data's own x values (the steps of a refinement study: 0.25, 0.5, 1 s has
    /// no decade inside it, and a decade-only axis would show one tick).
    fn x_ticks(&self) -> Vec<f64> {
        let mut xs: Vec<f64> = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.0))
            .filter(|x| x.is_finite() && *x > 0.0)
            .collect();
        xs.sort_by(f64::total_cmp);
        xs.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * b.abs());
        let (lo, hi) = (xs.first().copied().unwrap_or(1.0), xs.last().copied().unwrap_or(1.0));
        let decades: Vec<f64> = (lo.log10().floor() as i32..=hi.log10().ceil() as i32)
            .map(|e| 10f64.powi(e))
            .filter(|d| *d >= lo && *d <= hi)
            .collect();
        if decades.len() >= 3 || xs.len() > 12 {
            let every = xs.len().div_ceil(8);
            return if decades.len() >= 3 { decades } else { xs.into_iter().step_by(every).collect() };
        }
        xs
    }

    /// Height of the legend strip below the plot (px): one row a series, so that the legend
    /// never covers a point or a line of the plot.
    fn legend_height(&self) -> u32 {
        12 + LEGEND_ROW * self.series.len() as u32
    }

    /// The legend, one row a series, in its own strip below the plot.
    fn draw_legend<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
        for (k, s) in self.series.iter().enumerate() {
            let color = PALETTE[s.color.unwrap_or(k) % PALETTE.len()];
            let style = color.stroke_width(2);
            let (x, y) = (80, 6 + (LEGEND_ROW * k as u32 + LEGEND_ROW / 2) as i32);
            if s.line && s.dashed {
                area.draw(&PathElement::new(vec![(x, y), (x + 9, y)], style)).map_err(err)?;
                area.draw(&PathElement::new(vec![(x + 16, y), (x + 25, y)], style)).map_err(err)?;
            } else if s.line {
                area.draw(&PathElement::new(vec![(x, y), (x + 25, y)], style)).map_err(err)?;
            }
            if s.markers {
                area.draw(&Circle::new((x + 12, y), 4, color.filled())).map_err(err)?;
            }
            area.draw(&Text::new(s.label.clone(), (x + 34, y - 7), font(13))).map_err(err)?;
        }
        Ok(())
    }
}

/// Height of one legend row below a chart (px).
const LEGEND_ROW: u32 = 20;

impl Figure for XyChart {
    fn size(&self) -> (u32, u32) {
        let (w, h) = self.size.unwrap_or((760, 480));
        (w, h + self.legend_height())
    }
    fn draw<DB: DrawingBackend>(&self, full: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
        let (root, legend) = full.split_vertically(full.dim_in_pixel().1 - self.legend_height());
        self.draw_legend(&legend)?;
        let root = &root;
        let xs = self.series.iter().flat_map(|s| s.points.iter().map(|p| p.0));
        let (x0, mut x1) = range(xs, self.log_x, false);
        // Room on the right for the texts beside the points.
        if self.series.iter().any(|s| !s.point_labels.is_empty()) {
            x1 = if self.log_x { x1 * (x1 / x0).powf(0.3) } else { x1 + 0.3 * (x1 - x0) };
        }
        let ys = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.1).chain(s.band.into_iter().flat_map(|(a, b)| [a, b])));
        let (y0, y1) = range(ys, self.log_y, self.y_from_zero);
        match (self.log_x, self.log_y) {
            (false, false) => self.draw_on(root, x0..x1, y0..y1, (y0, y1)),
            (true, false) => self.draw_on(root, (x0..x1).log_scale().with_key_points(self.x_ticks()), y0..y1, (y0, y1)),
            (false, true) => self.draw_on(root, x0..x1, (y0..y1).log_scale(), (y0, y1)),
            (true, true) => {
                self.draw_on(root, (x0..x1).log_scale().with_key_points(self.x_ticks()), (y0..y1).log_scale(), (y0, y1))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colour_maps_run_from_dark_to_light() {
        for m in [ColorMap::Viridis, ColorMap::Inferno] {
            let lum = |c: RGBColor| 0.2126 * c.0 as f64 + 0.7152 * c.1 as f64 + 0.0722 * c.2 as f64;
            let steps: Vec<f64> = (0..=10).map(|k| lum(m.at(k as f64 / 10.0))).collect();
            assert!(steps.windows(2).all(|w| w[1] > w[0]), "{m:?} luminance increases: {steps:?}");
        }
        assert_eq!(ColorMap::Viridis.at(-1.0), ColorMap::Viridis.at(0.0), "clamped below");
    }

    #[test]
    fn outlines_touch_the_structure_extent() {
        for shape in [Shape::Circle, Shape::Square, Shape::Octagon, Shape::Diamond, Shape::RotatedSquare] {
            let s = Structure { shape, width: 100.0, center: [460.0, 250.0] };
            let xs = outline(&s);
            let max_x = xs.iter().map(|p| p.0).fold(f64::MIN, f64::max);
            let [hx, _] = icepic_solver::structure::half_extent(&s);
            assert!((max_x - (460.0 + hx)).abs() < 1e-9, "{shape:?}: upstream face at x = {max_x}");
            for &(x, y) in &xs {
                let (mx, my) = (460.0 + 0.999 * (x - 460.0), 250.0 + 0.999 * (y - 250.0));
                assert!(icepic_solver::structure::contains(&s, mx, my), "{shape:?}: ({x}, {y}) on the outline");
            }
        }
    }
}

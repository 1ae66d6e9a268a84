//! Line plots as standalone SVG text: convergence (best and mean objective per generation) and
//! sweeps (height against the swept value).
//!
//! Axes get "nice" ticks (steps of 1, 2 or 5 times a power of ten), grid lines, tick labels,
//! axis labels, a title and a legend to the right of the plot area. Odd input never panics:
//! non-finite points are skipped and break the line, empty series draw nothing but keep their
//! legend entry, a single point or constant values get a padded range, and no `NaN` ever
//! reaches the output. `LinePlot::layout` places everything first; the drawing goes through
//! the shared `SvgWriter` (`svg.rs`).

use super::svg::{points, px, text_width, SvgWriter};

/// Default colours (Tableau 10), used in order for series whose `color` is empty.
pub const PALETTE: [&str; 10] = [
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22",
    "#17becf",
];

/// One line of a [`LinePlot`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend text (a series with an empty name gets no legend entry).
    pub name: String,
    /// Data points `(x, y)` in drawing order; non-finite ones are skipped and break the line.
    pub points: Vec<(f64, f64)>,
    /// Any SVG/CSS colour (`"#d62728"`, `"black"`); empty picks from [`PALETTE`] by index.
    pub color: String,
    /// Draw the line dashed.
    pub dashed: bool,
}

impl Series {
    /// A solid series with a palette colour.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series {
            name: name.into(),
            points,
            color: String::new(),
            dashed: false,
        }
    }

    /// Sets the colour.
    pub fn with_color(mut self, color: impl Into<String>) -> Self {
        self.color = color.into();
        self
    }

    /// Makes the line dashed.
    pub fn with_dashes(mut self) -> Self {
        self.dashed = true;
        self
    }
}

/// A line plot; render it with [`LinePlot::to_svg`].
#[derive(Debug, Clone, PartialEq)]
pub struct LinePlot {
    /// Title above the plot (may be empty).
    pub title: String,
    /// X axis label, with units, e.g. `"generation"`.
    pub x_label: String,
    /// Y axis label, with units, e.g. `"objective (m)"`.
    pub y_label: String,
    /// The lines, drawn in order (later on top).
    pub series: Vec<Series>,
    /// Draw a dot at every data point.
    pub markers: bool,
    /// Image width in pixels (default 720).
    pub width: f64,
    /// Image height in pixels (default 460).
    pub height: f64,
    /// Fixed y range instead of one fitted to the data, e.g. to keep huge penalty values of
    /// failed rollouts from flattening a convergence plot.
    pub y_range: Option<(f64, f64)>,
}

impl Default for LinePlot {
    fn default() -> Self {
        LinePlot {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            series: Vec::new(),
            markers: false,
            width: 720.0,
            height: 460.0,
            y_range: None,
        }
    }
}

/// A finished axis: its range and its ticks.
#[derive(Debug, Clone)]
struct Axis {
    lo: f64,
    hi: f64,
    /// `(value, label)` of labelled ticks.
    major: Vec<(f64, String)>,
}

impl Axis {
    /// Position of `v` along the axis, 0 at `lo` and 1 at `hi`, clamped to [-10, 11] so that
    /// clipped far-away points keep the numbers small.
    fn unit(&self, v: f64) -> f64 {
        let u = (v - self.lo) / (self.hi - self.lo);
        if u.is_finite() {
            u.clamp(-10.0, 11.0)
        } else {
            0.0
        }
    }
}

/// `(m * 10^e, e)` with m in {1, 2, 5}: the nice step nearest to `raw` (Heckbert's rounding:
/// mantissas below 1.5 give 1, below 3 give 2, below 7 give 5, otherwise 10).
pub(crate) fn nice_step(raw: f64) -> (f64, i32) {
    let raw = if raw.is_finite() && raw > 0.0 {
        raw.clamp(1e-300, 1e300)
    } else {
        1.0
    };
    let mut e = raw.log10().floor() as i32;
    let f = raw / 10f64.powi(e);
    let m = if f < 1.5 {
        1.0
    } else if f < 3.0 {
        2.0
    } else if f < 7.0 {
        5.0
    } else {
        e += 1;
        1.0
    };
    (m * 10f64.powi(e), e)
}

/// Removes trailing zeros of a mantissa: "2.50e3" -> "2.5e3", "2.0e3" -> "2e3".
fn trim_mantissa(s: &str) -> String {
    match s.split_once('e') {
        Some((m, e)) if m.contains('.') => {
            let m = m.trim_end_matches('0').trim_end_matches('.');
            format!("{m}e{e}")
        }
        _ => s.to_string(),
    }
}

fn linear_label(v: f64, step_exp: i32, magnitude: f64) -> String {
    let v = if v == 0.0 { 0.0 } else { v }; // no "-0"
    if !(1e-3..1e6).contains(&magnitude) {
        if v == 0.0 {
            return "0".to_string();
        }
        let digits = ((v.abs().log10().floor() as i32) - step_exp).clamp(0, 15) as usize;
        return trim_mantissa(&format!("{v:.digits$e}"));
    }
    let decimals = (-step_exp).clamp(0, 15) as usize;
    format!("{v:.decimals$}")
}

/// Builds an axis for `values` (or the `fixed` range, ordered and finite) over a pixel length
/// of `len_px`. `pad` leaves a little room between the data and the frame on a fitted axis
/// (used for y).
fn make_linear_axis(values: &[f64], fixed: Option<(f64, f64)>, len_px: f64, pad: bool) -> Axis {
    const LIMIT: f64 = 1e300;
    let (mut lo, mut hi) = match fixed {
        Some(r) => r,
        None => {
            let mut lo = f64::INFINITY;
            let mut hi = f64::NEG_INFINITY;
            for &v in values.iter().filter(|v| v.is_finite()) {
                lo = lo.min(v);
                hi = hi.max(v);
            }
            if lo > hi {
                (0.0, 1.0)
            } else {
                (lo, hi)
            }
        }
    };
    lo = lo.clamp(-LIMIT, LIMIT);
    hi = hi.clamp(-LIMIT, LIMIT);
    if hi - lo <= hi.abs().max(lo.abs()) * 1e-12 {
        let d = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
        lo -= d;
        hi += d;
    } else if pad && fixed.is_none() {
        // 4 % of room on both sides, but do not cross zero just for padding.
        let d = (hi - lo) * 0.04;
        lo = if lo >= 0.0 { (lo - d).max(0.0) } else { lo - d };
        hi = if hi <= 0.0 { (hi + d).min(0.0) } else { hi + d };
    }
    let target = (len_px / 90.0).clamp(2.0, 10.0);
    let (step, e) = nice_step((hi - lo) / target);
    if fixed.is_none() {
        lo = (lo / step).floor() * step;
        hi = (hi / step).ceil() * step;
    }
    let magnitude = lo.abs().max(hi.abs());
    let first = (lo / step - 1e-9).ceil();
    let last = (hi / step + 1e-9).floor();
    let mut major = Vec::new();
    if last - first <= 100.0 && first.is_finite() && last.is_finite() {
        let mut i = first;
        while i <= last {
            let mut v = i * step;
            if v.abs() < step * 1e-9 {
                v = 0.0;
            }
            major.push((v, linear_label(v, e, magnitude)));
            i += 1.0;
        }
    } else {
        // The step is below the precision of the values: label the ends only.
        major.push((lo, linear_label(lo, e, magnitude)));
        major.push((hi, linear_label(hi, e, magnitude)));
    }
    Axis { lo, hi, major }
}

/// Where everything of a plot goes, in pixels: computed by [`LinePlot::layout`] before
/// anything is drawn.
struct Layout {
    /// Image size.
    w: f64,
    h: f64,
    /// Font size of labels and legend.
    font: f64,
    /// Plot area: left, top, right, bottom edges and size.
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
    plot_w: f64,
    plot_h: f64,
    ax: Axis,
    ay: Axis,
    /// Left edge of the legend (its rows start at `y0 + 12` and are 20 px apart).
    legend_x: f64,
}

impl Layout {
    /// Pixel position of the data point `(x, y)`.
    fn map(&self, x: f64, y: f64) -> (f64, f64) {
        (
            self.x0 + self.ax.unit(x) * self.plot_w,
            self.y1 - self.ay.unit(y) * self.plot_h,
        )
    }
}

/// ` stroke-dasharray="7 4"` for a dashed series.
fn dash_attr(s: &Series) -> Option<(&'static str, &'static str)> {
    s.dashed.then_some(("stroke-dasharray", "7 4"))
}

impl LinePlot {
    /// A plot with a title and axis labels and the default size.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        LinePlot {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..LinePlot::default()
        }
    }

    /// Adds a series (builder style).
    pub fn with_series(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }

    /// The series with a legend entry, with their index (for the palette).
    fn named(&self) -> Vec<(usize, &Series)> {
        self.series
            .iter()
            .enumerate()
            .filter(|(_, s)| !s.name.is_empty())
            .collect()
    }

    /// Margins, axes and the plot area.
    fn layout(&self) -> Layout {
        let w = if self.width.is_finite() {
            self.width.clamp(200.0, 10_000.0)
        } else {
            720.0
        };
        let h = if self.height.is_finite() {
            self.height.clamp(150.0, 10_000.0)
        } else {
            460.0
        };
        let font = 12.0;

        // Legend width decides the right margin.
        let named = self.named();
        let legend_w = named
            .iter()
            .map(|(_, s)| text_width(&s.name, font))
            .fold(0.0, f64::max)
            .min(w * 0.35);
        let right = if named.is_empty() { 20.0 } else { legend_w + 66.0 };
        let top = if self.title.is_empty() { 20.0 } else { 44.0 };
        let bottom = if self.x_label.is_empty() { 34.0 } else { 54.0 };

        // Y ticks are needed to size the left margin.
        let plot_h = (h - top - bottom).max(40.0);
        let xs: Vec<f64> = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().filter(|p| p.1.is_finite()).map(|p| p.0))
            .collect();
        let ys: Vec<f64> = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().filter(|p| p.0.is_finite()).map(|p| p.1))
            .collect();
        let y_range = self
            .y_range
            .filter(|(a, b)| a.is_finite() && b.is_finite() && a != b)
            .map(|(a, b)| (a.min(b), a.max(b)));
        let ay = make_linear_axis(&ys, y_range, plot_h, true);
        let ytick_w = ay
            .major
            .iter()
            .map(|(_, l)| text_width(l, font))
            .fold(0.0, f64::max);
        let left = 16.0 + if self.y_label.is_empty() { 0.0 } else { 22.0 } + ytick_w + 10.0;
        let plot_w = (w - left - right).max(40.0);
        let ax = make_linear_axis(&xs, None, plot_w, false);

        let (x0, y0) = (left, top);
        let (x1, y1) = (left + plot_w, top + plot_h);
        Layout {
            w: w.max(x1 + right),
            h: h.max(y1 + bottom),
            font,
            x0,
            y0,
            x1,
            y1,
            plot_w,
            plot_h,
            ax,
            ay,
            legend_x: x1 + 14.0,
        }
    }

    /// Renders the plot as a complete SVG document.
    pub fn to_svg(&self) -> String {
        let l = self.layout();
        let mut svg = SvgWriter::document(l.w, l.h, l.font);
        self.draw_background(&mut svg, &l);
        draw_grid(&mut svg, &l);
        self.draw_axes(&mut svg, &l);
        self.draw_series(&mut svg, &l);
        svg.rect(
            l.x0,
            l.y0,
            l.plot_w,
            l.plot_h,
            &[("fill", "none"), ("stroke", "#333333")],
        );
        svg.newline();
        self.draw_legend(&mut svg, &l);
        svg.finish()
    }

    /// The clip paths of the plot area, the white background and the title.
    fn draw_background(&self, svg: &mut SvgWriter, l: &Layout) {
        svg.open("defs", &[]);
        for (id, grow) in [("plot-area", 0.0), ("plot-area-markers", 4.0)] {
            svg.open("clipPath", &[("id", id)]);
            svg.rect(
                l.x0 - grow,
                l.y0 - grow,
                l.plot_w + 2.0 * grow,
                l.plot_h + 2.0 * grow,
                &[],
            );
            svg.close("clipPath");
        }
        svg.close("defs");
        svg.newline();
        svg.leaf(
            "rect",
            &[
                ("x", "0"),
                ("y", "0"),
                ("width", &px(l.w)),
                ("height", &px(l.h)),
                ("fill", "#ffffff"),
            ],
        );
        svg.newline();
        if !self.title.is_empty() {
            svg.text(
                &[
                    ("x", &px(l.x0 + l.plot_w / 2.0)),
                    ("y", "26"),
                    ("text-anchor", "middle"),
                    ("font-size", "15"),
                    ("font-weight", "bold"),
                ],
                &self.title,
            );
            svg.newline();
        }
    }

    /// Tick marks, tick labels and axis labels.
    fn draw_axes(&self, svg: &mut SvgWriter, l: &Layout) {
        svg.open("g", &[("fill", "#333333")]);
        svg.newline();
        for (v, label) in &l.ax.major {
            let (x, _) = l.map(*v, l.ay.lo);
            svg.line((x, l.y1), (x, l.y1 + 5.0), &[("stroke", "#333333")]);
            svg.text(
                &[("x", &px(x)), ("y", &px(l.y1 + 19.0)), ("text-anchor", "middle")],
                &typographic_minus(label),
            );
            svg.newline();
        }
        for (v, label) in &l.ay.major {
            let (_, y) = l.map(l.ax.lo, *v);
            svg.line((l.x0 - 5.0, y), (l.x0, y), &[("stroke", "#333333")]);
            svg.text(
                &[
                    ("x", &px(l.x0 - 8.0)),
                    ("y", &px(y + l.font * 0.35)),
                    ("text-anchor", "end"),
                ],
                &typographic_minus(label),
            );
            svg.newline();
        }
        if !self.x_label.is_empty() {
            svg.text(
                &[
                    ("x", &px(l.x0 + l.plot_w / 2.0)),
                    ("y", &px(l.y1 + 42.0)),
                    ("text-anchor", "middle"),
                ],
                &self.x_label,
            );
            svg.newline();
        }
        if !self.y_label.is_empty() {
            let (lx, ly) = (px(16.0 + l.font * 0.5), px(l.y0 + l.plot_h / 2.0));
            svg.text(
                &[
                    ("x", &lx),
                    ("y", &ly),
                    ("text-anchor", "middle"),
                    ("transform", &format!("rotate(-90 {lx} {ly})")),
                ],
                &self.y_label,
            );
            svg.newline();
        }
        svg.close("g");
        svg.newline();
    }

    /// The lines (clipped to the plot area), then the markers.
    fn draw_series(&self, svg: &mut SvgWriter, l: &Layout) {
        // Each series split into runs of drawable points (a skipped point breaks the line).
        let runs: Vec<Vec<Vec<(f64, f64)>>> = self
            .series
            .iter()
            .map(|ser| {
                let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
                for &(x, y) in &ser.points {
                    if x.is_finite() && y.is_finite() {
                        runs.last_mut().expect("never empty").push(l.map(x, y));
                    } else if !runs.last().expect("never empty").is_empty() {
                        runs.push(Vec::new());
                    }
                }
                runs
            })
            .collect();
        svg.open("g", &[("clip-path", "url(#plot-area)"), ("fill", "none")]);
        svg.newline();
        for (i, (ser, runs)) in self.series.iter().zip(&runs).enumerate() {
            let color = series_color(ser, i);
            for run in runs.iter().filter(|r| r.len() >= 2) {
                let pts = points(run);
                let mut attrs = vec![
                    ("points", pts.as_str()),
                    ("stroke", color.as_str()),
                    ("stroke-width", "2"),
                    ("stroke-linejoin", "round"),
                    ("stroke-linecap", "round"),
                ];
                attrs.extend(dash_attr(ser));
                svg.leaf("polyline", &attrs);
                svg.newline();
            }
        }
        svg.close("g");
        svg.newline();
        // Markers get a slightly larger clip so that points on the frame stay whole.
        svg.open("g", &[("clip-path", "url(#plot-area-markers)")]);
        svg.newline();
        for (i, (ser, runs)) in self.series.iter().zip(&runs).enumerate() {
            let color = series_color(ser, i);
            for run in runs {
                // A lone point is invisible as a line: always give it a marker.
                if self.markers || run.len() == 1 {
                    for (x, y) in run {
                        marker(svg, *x, *y, &color);
                        svg.newline();
                    }
                }
            }
        }
        svg.close("g");
        svg.newline();
    }

    /// One row per named series: its line (and marker), then its name.
    fn draw_legend(&self, svg: &mut SvgWriter, l: &Layout) {
        let named = self.named();
        if named.is_empty() {
            return;
        }
        let lx = l.legend_x;
        svg.open("g", &[]);
        svg.newline();
        for (row, (i, ser)) in named.iter().enumerate() {
            let y = l.y0 + 12.0 + row as f64 * 20.0;
            let color = series_color(ser, *i);
            let mut stroke = vec![("stroke", color.as_str()), ("stroke-width", "2")];
            stroke.extend(dash_attr(ser));
            svg.line((lx, y), (lx + 26.0, y), &stroke);
            svg.newline();
            if self.markers {
                marker(svg, lx + 13.0, y, &color);
                svg.newline();
            }
            svg.text(&[("x", &px(lx + 32.0)), ("y", &px(y + l.font * 0.35))], &ser.name);
            svg.newline();
        }
        svg.close("g");
        svg.newline();
    }
}

/// Grid lines at the major ticks.
fn draw_grid(svg: &mut SvgWriter, l: &Layout) {
    svg.open("g", &[("stroke", "#ebebeb"), ("stroke-width", "1")]);
    svg.newline();
    for (v, _) in &l.ax.major {
        let x = l.map(*v, l.ay.lo).0;
        svg.line((x, l.y0), (x, l.y1), &[("stroke", "#d9d9d9")]);
        svg.newline();
    }
    for (v, _) in &l.ay.major {
        let y = l.map(l.ax.lo, *v).1;
        svg.line((l.x0, y), (l.x1, y), &[("stroke", "#d9d9d9")]);
        svg.newline();
    }
    svg.close("g");
    svg.newline();
}

/// A data point's dot.
fn marker(svg: &mut SvgWriter, x: f64, y: f64, color: &str) {
    svg.circle(x, y, "3", &[("fill", color)]);
}

/// Tick labels use the typographic minus sign (U+2212), as printed plots do.
fn typographic_minus(label: &str) -> String {
    label.replace('-', "\u{2212}")
}

fn series_color(s: &Series, index: usize) -> String {
    if s.color.trim().is_empty() {
        PALETTE[index % PALETTE.len()].to_string()
    } else {
        s.color.trim().to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::export::svg::assert_good;

    fn convergence() -> LinePlot {
        let best: Vec<(f64, f64)> = (0..40)
            .map(|g| (g as f64, -0.3 - 0.2 * (1.0 - (-(g as f64) / 8.0).exp())))
            .collect();
        let mean: Vec<(f64, f64)> = best.iter().map(|&(g, b)| (g, b + 0.1)).collect();
        LinePlot::new("Convergence <ostrich> & co", "generation", "objective")
            .with_series(Series::new("best", best))
            .with_series(Series::new("mean", mean).with_dashes())
    }

    #[test]
    fn convergence_plot_is_well_formed_and_names_series() {
        let svg = convergence().to_svg();
        assert_good(&svg);
        assert!(svg.contains(">best</text>"));
        assert!(svg.contains(">mean</text>"));
        assert!(svg.contains("Convergence &lt;ostrich&gt; &amp; co"));
        assert!(svg.contains("stroke-dasharray"));
        assert_eq!(svg.matches("<polyline").count(), 2);
    }

    #[test]
    fn odd_inputs_do_not_panic_or_leak_nan() {
        let cases: Vec<Vec<Series>> = vec![
            vec![],
            vec![Series::new("empty", vec![])],
            vec![Series::new("one", vec![(3.0, 7.0)])],
            vec![Series::new("flat", vec![(0.0, 2.0), (1.0, 2.0), (2.0, 2.0)])],
            vec![Series::new("zero", vec![(0.0, 0.0), (0.0, 0.0)])],
            vec![Series::new(
                "nan",
                vec![
                    (0.0, 1.0),
                    (1.0, f64::NAN),
                    (f64::NAN, 3.0),
                    (3.0, f64::INFINITY),
                    (4.0, 2.0),
                    (5.0, 2.5),
                ],
            )],
            vec![Series::new("all nan", vec![(f64::NAN, f64::NAN)])],
            vec![Series::new("huge", vec![(-1e308, 1e308), (1e308, -1e308)])],
            vec![Series::new("tiny", vec![(1e-300, 1.0), (2e-300, 1.0 + 1e-15)])],
            vec![Series::new("", vec![(0.0, 1e7), (1.0, 3e7), (2.0, -2e7)])],
        ];
        for series in cases {
            for markers in [false, true] {
                let p = LinePlot {
                    series: series.clone(),
                    markers,
                    ..LinePlot::new("t", "x", "y")
                };
                assert_good(&p.to_svg());
            }
        }
    }

    #[test]
    fn nan_breaks_the_line() {
        let p = LinePlot::new("", "", "").with_series(Series::new(
            "s",
            vec![(0.0, 0.0), (1.0, 1.0), (2.0, f64::NAN), (3.0, 1.0), (4.0, 0.0)],
        ));
        let svg = p.to_svg();
        assert_good(&svg);
        assert_eq!(svg.matches("<polyline").count(), 2);
    }

    #[test]
    fn single_point_gets_a_marker() {
        let p = LinePlot::new("", "", "").with_series(Series::new("s", vec![(1.0, 1.0)]));
        let svg = p.to_svg();
        assert_good(&svg);
        assert_eq!(svg.matches("<circle").count(), 1);
    }

    #[test]
    fn nice_steps_follow_1_2_5() {
        assert_eq!(nice_step(0.13).0, 0.1);
        assert_eq!(nice_step(0.16).0, 0.2);
        assert_eq!(nice_step(0.2).0, 0.2);
        assert_eq!(nice_step(3.0).0, 5.0);
        assert_eq!(nice_step(7.0).0, 10.0);
        assert_eq!(nice_step(1.0).0, 1.0);
        assert_eq!(nice_step(f64::NAN).0, 1.0);
        let a = make_linear_axis(&[0.03, 0.97], None, 450.0, false);
        let labels: Vec<&str> = a.major.iter().map(|(_, l)| l.as_str()).collect();
        assert_eq!(labels, ["0.0", "0.2", "0.4", "0.6", "0.8", "1.0"]);
        let a = make_linear_axis(&[-0.52, -0.31], None, 300.0, true);
        assert!(a.lo <= -0.52 && a.hi >= -0.31);
        assert!(a.major.len() >= 3);
        let a = make_linear_axis(&[-0.3, 0.3], None, 300.0, true);
        assert!(a.major.iter().any(|(_, l)| l == "0.0"), "{:?}", a.major);
        // No negative zero among the labels.
        assert!(!a
            .major
            .iter()
            .any(|(_, l)| l.starts_with('-') && l.trim_start_matches(['-', '0', '.']).is_empty()));
        let a = make_linear_axis(&[0.0, 2.5e7], None, 450.0, true);
        assert!(a.major.iter().any(|(_, l)| l == "1e7"), "{:?}", a.major);
    }

    #[test]
    fn markers_and_a_fixed_colour() {
        let pts: Vec<(f64, f64)> = [1.0, 2.0, 4.0, 8.0, 16.0, 32.0]
            .iter()
            .map(|&m| (m, 3.0 + 0.9 * m))
            .collect();
        let p = LinePlot {
            markers: true,
            ..LinePlot::new("Step cost", "muscles", "µs per step")
        }
        .with_series(Series::new("measured", pts).with_color("black"));
        let svg = p.to_svg();
        assert_good(&svg);
        assert_eq!(svg.matches("<circle").count(), 6 + 1); // points + legend marker
        assert!(svg.contains("µs per step"));
        assert_eq!(svg.matches(r#"fill="black""#).count(), 7);
    }

    #[test]
    fn fixed_range_clips_outliers() {
        let p = LinePlot {
            y_range: Some((-1.0, 0.0)),
            ..LinePlot::new("", "", "")
        }
        .with_series(Series::new("mean", vec![(0.0, 1e9), (1.0, -0.5), (2.0, -0.6)]));
        let svg = p.to_svg();
        assert_good(&svg);
        assert!(svg.contains(">\u{2212}1.0</text>"), "{svg}");
    }

    #[test]
    fn deterministic() {
        assert_eq!(convergence().to_svg(), convergence().to_svg());
    }
}

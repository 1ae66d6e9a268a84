//! The paper-style filmstrip of a jump as standalone SVG text: snapshots of the model side by
//! side, all drawn at the same world-to-pixel scale so heights compare across frames.
//!
//! Each frame shows the ground, the bones as outlined rotated rectangles, the muscles as
//! polylines coloured by activation (blue = 0 to red = 1), attached nodes as filled dots,
//! sliding nodes as hollow squares and free nodes as hollow circles, the measured point (green
//! diamond) and the centre of mass (the quartered-circle symbol), with `t = 0.120 s` under it
//! and an optional key label (`takeoff`, `apex`) above. A legend explains the colours and
//! symbols and gives a scale bar. More than [`Filmstrip::max_per_row`] frames wrap into rows of
//! equal length. World coordinates are metres with y up; the SVG flips them.
//!
//! If the model stays in place, all frames share one horizontal window (so horizontal motion is
//! visible); if it travels further than about half its own width, each frame is centred on the
//! model instead. Non-finite coordinates are skipped, never drawn.

use super::svg::{points, px, text_width, SvgWriter};
use super::svg_plot::nice_step;

/// What a muscle node is attached to (see docs/PHYSICS.md, "Strand kinematics").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum NodeKind {
    /// Fixed to a body point with constant material coordinate (origin, insertion).
    Attached,
    /// Fixed to a body point, material slides through it (a pulley, e.g. VAS over the knee).
    Sliding,
    /// A free point with its own inertia.
    Free,
}

/// A body drawn as a rectangle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoxShape {
    /// Centre in world coordinates (m).
    pub center: [f64; 2],
    /// Rotation in radians, counter-clockwise (y up).
    pub angle: f64,
    /// Full extents along the body's own x and y axes (m), not half-extents.
    pub size: [f64; 2],
}

/// A muscle drawn as a polyline through its nodes.
#[derive(Debug, Clone, PartialEq)]
pub struct MusclePath {
    /// Muscle name (shown as a tooltip in browsers).
    pub name: String,
    /// Node positions in world coordinates (m), origin to insertion.
    pub points: Vec<[f64; 2]>,
    /// Activation in [0, 1] (clamped; NaN counts as 0).
    pub activation: f64,
    /// Kind of each node, parallel to `points`; nodes without an entry get no symbol.
    pub node_kinds: Vec<NodeKind>,
}

/// One snapshot of the model.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FilmstripFrame {
    /// Simulation time (s), printed as `t = 0.120 s`.
    pub time_s: f64,
    /// The bodies.
    pub bodies: Vec<BoxShape>,
    /// The muscles.
    pub muscles: Vec<MusclePath>,
    /// The measured point (the objective's height point), if any.
    pub measure: Option<[f64; 2]>,
    /// Centre of mass, if any.
    pub com: Option<[f64; 2]>,
    /// Optional key-moment label shown above the frame, e.g. `"takeoff"` or `"apex"`.
    pub label: Option<String>,
}

/// A row (or rows) of frames; render with [`Filmstrip::to_svg`].
#[derive(Debug, Clone, PartialEq)]
pub struct Filmstrip {
    /// Title above the frames (may be empty).
    pub title: String,
    /// The frames, left to right.
    pub frames: Vec<FilmstripFrame>,
    /// Height of the ground line (m); 0 in the models of this project.
    pub ground_y: f64,
    /// Frames per row before wrapping (default 8).
    pub max_per_row: usize,
    /// Height in pixels of the drawing area of one frame (default 240).
    pub frame_height_px: f64,
}

impl Filmstrip {
    /// A filmstrip with the default layout and the ground at y = 0.
    pub fn new(title: impl Into<String>, frames: Vec<FilmstripFrame>) -> Self {
        Filmstrip {
            title: title.into(),
            frames,
            ground_y: 0.0,
            max_per_row: 8,
            frame_height_px: 240.0,
        }
    }
}

/// The colour of activation `a`: linear in sRGB from blue (a = 0) to red (a = 1), as `#rrggbb`.
pub fn activation_color(a: f64) -> String {
    let a = if a.is_nan() { 0.0 } else { a.clamp(0.0, 1.0) };
    let lerp = |c0: f64, c1: f64| (c0 + (c1 - c0) * a).round() as u8;
    let (r, g, b) = (
        lerp(ACT_LO[0], ACT_HI[0]),
        lerp(ACT_LO[1], ACT_HI[1]),
        lerp(ACT_LO[2], ACT_HI[2]),
    );
    format!("#{r:02x}{g:02x}{b:02x}")
}

const ACT_LO: [f64; 3] = [40.0, 90.0, 230.0];
const ACT_HI: [f64; 3] = [225.0, 30.0, 30.0];
const BONE_FILL: &str = "#e3dccb";
const BONE_STROKE: &str = "#4a4a4a";
const NODE: &str = "#222222";
const MEASURE: &str = "#1a9850";
const LEGEND_FONT: f64 = 12.0;
/// Widest a row of frames gets before the scale is reduced (pixels).
const MAX_ROW_PX: f64 = 1600.0;

/// Picks which samples of a trajectory to show: indices into `times`, ascending and without
/// repeats.
///
/// The first and the last sample are included, then the sample nearest to each finite key time
/// (e.g. takeoff, apex; times outside the trajectory are clamped into it), and the
/// remaining frames up to `n` are spread over the gaps between those anchors so that the
/// largest time step between shown frames is as small as possible (with no key times this is
/// `n` evenly spaced frames). Key times are never dropped, so the result can be longer than
/// `n`; it is shorter when the trajectory has fewer distinct samples. `n == 0` gives nothing
/// and `n == 1` only the first sample. Non-finite times are never picked. A key time closer to
/// the first or the last sample than half an even spacing (`span / 2n`) takes that end's place,
/// so that a strip does not end (or start) with two frames of one moment (an apex a step
/// before the rollout's last state).
pub fn pick_frame_indices(times: &[f64], n: usize, key_times: &[f64]) -> Vec<usize> {
    let valid: Vec<usize> = (0..times.len()).filter(|&i| times[i].is_finite()).collect();
    let (Some(&first), Some(&last)) = (valid.first(), valid.last()) else {
        return Vec::new();
    };
    match n {
        0 => return Vec::new(),
        1 => return vec![first],
        _ => {}
    }
    let (lo, hi) = {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for &i in &valid {
            lo = lo.min(times[i]);
            hi = hi.max(times[i]);
        }
        (lo, hi)
    };
    let keys: Vec<f64> = key_times
        .iter()
        .filter(|t| t.is_finite())
        .map(|t| t.clamp(lo, hi))
        .collect();
    let min_gap = (hi - lo) / (2 * n) as f64;
    let near = |a: f64, b: f64| (a - b).abs() < min_gap;
    // The ends, or the key times that stand for them.
    let start = keys.iter().copied().filter(|&k| near(k, lo)).fold(lo, f64::max);
    let end = keys.iter().copied().filter(|&k| near(k, hi)).fold(hi, f64::min);
    let mut anchors: Vec<f64> = vec![start, end];
    anchors.extend(keys.iter().copied());
    anchors.sort_by(f64::total_cmp);
    anchors.dedup();

    // Distribute the remaining frames over the gaps: each goes to the gap whose spacing is
    // currently the largest.
    let gaps: Vec<f64> = anchors.windows(2).map(|w| w[1] - w[0]).collect();
    let mut extra = vec![0usize; gaps.len()];
    let remaining = n.saturating_sub(anchors.len().max(2)).min(times.len());
    for _ in 0..remaining {
        let mut best = None;
        let mut best_spacing = -1.0;
        for (j, g) in gaps.iter().enumerate() {
            let spacing = g / (extra[j] + 1) as f64;
            if spacing > best_spacing {
                best_spacing = spacing;
                best = Some(j);
            }
        }
        match best {
            Some(j) => extra[j] += 1,
            None => break,
        }
    }
    let mut targets = anchors.clone();
    for (j, g) in gaps.iter().enumerate() {
        for i in 1..=extra[j] {
            targets.push(anchors[j] + g * i as f64 / (extra[j] + 1) as f64);
        }
    }

    let nearest = |t: f64| {
        let mut best = first;
        let mut best_d = f64::INFINITY;
        for &i in &valid {
            let d = (times[i] - t).abs();
            if d < best_d {
                best_d = d;
                best = i;
            }
        }
        best
    };
    let mut out: Vec<usize> = targets.into_iter().map(nearest).collect();
    if start == lo {
        out.push(first);
    }
    if end == hi {
        out.push(last);
    }
    out.sort_unstable();
    out.dedup();
    out
}

fn finite2(p: [f64; 2]) -> bool {
    p[0].is_finite() && p[1].is_finite()
}

fn box_corners(b: &BoxShape) -> Option<[[f64; 2]; 4]> {
    let ok = finite2(b.center) && b.angle.is_finite() && finite2(b.size);
    if !ok {
        return None;
    }
    let (s, c) = b.angle.sin_cos();
    let (hw, hh) = (b.size[0].abs() / 2.0, b.size[1].abs() / 2.0);
    let corner = |lx: f64, ly: f64| [b.center[0] + c * lx - s * ly, b.center[1] + s * lx + c * ly];
    Some([corner(-hw, -hh), corner(hw, -hh), corner(hw, hh), corner(-hw, hh)])
}

/// Axis-aligned bounds `[xmin, xmax, ymin, ymax]` of everything drawn in `f`.
fn frame_bounds(f: &FilmstripFrame) -> Option<[f64; 4]> {
    let mut b = [f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY];
    let mut add = |p: [f64; 2]| {
        // Ignore absurd coordinates so that one bad value cannot shrink everything to a dot.
        if finite2(p) && p[0].abs() < 1e6 && p[1].abs() < 1e6 {
            b[0] = b[0].min(p[0]);
            b[1] = b[1].max(p[0]);
            b[2] = b[2].min(p[1]);
            b[3] = b[3].max(p[1]);
        }
    };
    for body in &f.bodies {
        if let Some(cs) = box_corners(body) {
            cs.into_iter().for_each(&mut add);
        }
    }
    for m in &f.muscles {
        m.points.iter().copied().for_each(&mut add);
    }
    if let Some(p) = f.measure {
        add(p);
    }
    if let Some(p) = f.com {
        add(p);
    }
    (b[0] <= b[1]).then_some(b)
}

fn format_time(t: f64) -> String {
    if t.is_finite() {
        let s = format!("{t:.3}");
        let s = if s == "-0.000" { "0.000".to_string() } else { s };
        format!("t = {s} s")
    } else {
        "t = n/a".to_string()
    }
}

/// Maps world coordinates of one frame to pixels.
#[derive(Clone, Copy)]
struct View {
    /// World x at the left edge and y at the top edge of the cell's drawing area.
    wx0: f64,
    wy1: f64,
    /// Pixel position of that corner.
    px0: f64,
    py0: f64,
    scale: f64,
}

impl View {
    fn map(&self, p: [f64; 2]) -> (f64, f64) {
        (
            self.px0 + (p[0] - self.wx0) * self.scale,
            self.py0 + (self.wy1 - p[1]) * self.scale,
        )
    }
}

/// A symbol drawer: draws a node, point or centre-of-mass symbol centred at `(x, y)`.
type SymbolFn = fn(&mut SvgWriter, f64, f64);

/// What a legend entry shows.
enum LegendEntry {
    /// The activation colour bar, `activation 0 [bar] 1`.
    Activation {
        /// Width of the word "activation".
        name_w: f64,
        /// Width of a digit.
        zero_w: f64,
        /// Width of the bar.
        bar_w: f64,
    },
    /// A symbol and its name.
    Symbol {
        /// The name.
        name: &'static str,
        /// Draws the symbol.
        draw: SymbolFn,
    },
    /// A scale bar of `len_px` pixels and its length in metres.
    ScaleBar {
        /// Length in pixels.
        len_px: f64,
        /// `"0.2 m"`.
        label: String,
    },
}

/// A legend entry with its width.
struct LegendItem {
    width: f64,
    entry: LegendEntry,
}

/// Where everything of a filmstrip goes: computed by [`Filmstrip::layout`] before anything
/// is drawn.
struct StripLayout {
    /// Height of the ground line (m).
    ground: f64,
    /// World window shared by all frames: `[xmin, xmax, ymin, ymax]` (m).
    window: [f64; 4],
    /// World margin around the window (m).
    pad: f64,
    /// Each frame centred on the model (it travels) instead of one shared window.
    follow: bool,
    /// Bounds of each frame's drawing, if it has any.
    bounds: Vec<Option<[f64; 4]>>,
    /// Pixels per metre.
    scale: f64,
    /// A cell: its width, the height of its drawing area and of the label row above it, and
    /// its full height (label, drawing, time).
    cell_w: f64,
    draw_h: f64,
    label_h: f64,
    cell_h: f64,
    /// Frames per row.
    per_row: usize,
    /// Top-left corner of the grid of cells.
    grid_left: f64,
    grid_top: f64,
    /// The image.
    width: f64,
    height: f64,
    /// Outer margin and the width inside it.
    margin: f64,
    inner_w: f64,
    /// The legend, wrapped into lines, and the top of its first line.
    legend_lines: Vec<Vec<LegendItem>>,
    legend_top: f64,
}

/// Pixels between cells.
const CELL_GAP: f64 = 10.0;

impl StripLayout {
    /// Top-left corner of cell `i`.
    fn cell_origin(&self, i: usize) -> (f64, f64) {
        let (r, c) = (i / self.per_row, i % self.per_row);
        (
            self.grid_left + c as f64 * (self.cell_w + CELL_GAP),
            self.grid_top + r as f64 * (self.cell_h + CELL_GAP),
        )
    }

    /// The world-to-pixel map of frame `i`.
    fn view(&self, i: usize) -> View {
        let (cx, cy) = self.cell_origin(i);
        let g = self.window;
        let center_x = match (self.follow, self.bounds[i]) {
            (true, Some(b)) => (b[0] + b[1]) / 2.0,
            _ => (g[0] + g[1]) / 2.0,
        };
        View {
            wx0: center_x - (self.cell_w / self.scale) / 2.0,
            wy1: g[3] + self.pad,
            px0: cx,
            py0: cy + self.label_h,
            scale: self.scale,
        }
    }
}

fn draw_attached(s: &mut SvgWriter, x: f64, y: f64) {
    s.circle(x, y, "2.8", &[("fill", NODE)]);
}

fn draw_sliding(s: &mut SvgWriter, x: f64, y: f64) {
    s.leaf(
        "rect",
        &[
            ("x", &px(x - 3.0)),
            ("y", &px(y - 3.0)),
            ("width", "6"),
            ("height", "6"),
            ("fill", "#ffffff"),
            ("stroke", NODE),
            ("stroke-width", "1.3"),
        ],
    );
}

fn draw_free(s: &mut SvgWriter, x: f64, y: f64) {
    s.circle(
        x,
        y,
        "3.2",
        &[("fill", "#ffffff"), ("stroke", NODE), ("stroke-width", "1.3")],
    );
}

fn draw_measure(s: &mut SvgWriter, x: f64, y: f64) {
    let r = 5.0;
    let d = format!(
        "M{} {}L{} {}L{} {}L{} {}Z",
        px(x),
        px(y - r),
        px(x + r),
        px(y),
        px(x),
        px(y + r),
        px(x - r),
        px(y)
    );
    s.leaf(
        "path",
        &[
            ("d", &d),
            ("fill", MEASURE),
            ("stroke", "#ffffff"),
            ("stroke-width", "1"),
        ],
    );
}

fn draw_com(s: &mut SvgWriter, x: f64, y: f64) {
    let r = 5.0;
    s.circle(
        x,
        y,
        &r.to_string(),
        &[("fill", "#ffffff"), ("stroke", "#000000"), ("stroke-width", "1")],
    );
    let d = format!(
        "M{0} {1}L{2} {1}A{r} {r} 0 0 1 {0} {3}ZM{0} {1}L{4} {1}A{r} {r} 0 0 1 {0} {5}Z",
        px(x),
        px(y),
        px(x + r),
        px(y + r),
        px(x - r),
        px(y - r)
    );
    s.leaf("path", &[("d", &d), ("fill", "#000000")]);
}

impl Filmstrip {
    /// The shared world window and scale, the grid of cells, the legend and the image size.
    fn layout(&self) -> StripLayout {
        let font = LEGEND_FONT;
        let ground = if self.ground_y.is_finite() {
            self.ground_y
        } else {
            0.0
        };
        let frame_h = if self.frame_height_px.is_finite() {
            self.frame_height_px.clamp(60.0, 2000.0)
        } else {
            240.0
        };
        let per_row_max = self.max_per_row.max(1);

        // World window shared by all frames.
        let bounds: Vec<Option<[f64; 4]>> = self.frames.iter().map(frame_bounds).collect();
        let mut g = [ground, ground, ground, ground + 0.5];
        let mut widest: f64 = 0.0;
        let mut any = false;
        for b in bounds.iter().flatten() {
            if !any {
                g = [b[0], b[1], ground.min(b[2]), b[3].max(ground)];
                any = true;
            }
            g[0] = g[0].min(b[0]);
            g[1] = g[1].max(b[1]);
            g[2] = g[2].min(b[2]);
            g[3] = g[3].max(b[3]);
            widest = widest.max(b[1] - b[0]);
        }
        if !any {
            g[0] = -0.5;
            g[1] = 0.5;
        }
        let follow = widest > 0.0 && (g[1] - g[0]) > 1.5 * widest;
        let content_w = if follow { widest } else { g[1] - g[0] };
        let content_h = g[3] - g[2];
        let extent = content_w.max(content_h).max(0.05);
        let pad = 0.08 * extent;
        let world_w = content_w.max(0.02 * extent) + 2.0 * pad;
        let world_h = content_h.max(0.02 * extent) + 2.0 * pad;
        let max_cell_w = (frame_h * 1.6).max(240.0);
        let n = self.frames.len();
        let rows = n.div_ceil(per_row_max).max(1);
        let per_row = n.div_ceil(rows).max(1);
        // Keep a row of wide frames (the fish) within MAX_ROW_PX.
        let row_cap = ((MAX_ROW_PX - (per_row - 1) as f64 * CELL_GAP) / per_row as f64).max(24.0);
        let scale = (frame_h / world_h)
            .min(max_cell_w / world_w)
            .min(row_cap / world_w);
        let draw_w = world_w * scale;
        let draw_h = world_h * scale;
        let cell_w = draw_w.max(96.0);
        let has_labels = self.frames.iter().any(|f| f.label.is_some());
        let label_h = if has_labels { 20.0 } else { 0.0 };
        let time_h = 24.0;
        let cell_h = label_h + draw_h + time_h;

        let cols = per_row.min(n.max(1));
        let grid_w = cols as f64 * cell_w + (cols.saturating_sub(1)) as f64 * CELL_GAP;
        let grid_h = rows as f64 * cell_h + (rows - 1) as f64 * CELL_GAP;

        // Legend items.
        let uses = |k: NodeKind| {
            self.frames
                .iter()
                .flat_map(|f| &f.muscles)
                .any(|m| m.node_kinds.contains(&k))
        };
        let mut legend: Vec<LegendItem> = Vec::new();
        {
            let bar_w = 80.0;
            let name_w = text_width("activation", font);
            let zero_w = text_width("0", font);
            legend.push(LegendItem {
                width: name_w + 6.0 + zero_w + 4.0 + bar_w + 4.0 + zero_w + 14.0,
                entry: LegendEntry::Activation {
                    name_w,
                    zero_w,
                    bar_w,
                },
            });
        }
        let symbol_items: [(bool, &'static str, SymbolFn); 5] = [
            (uses(NodeKind::Attached), "attached node", draw_attached),
            (uses(NodeKind::Sliding), "sliding node", draw_sliding),
            (uses(NodeKind::Free), "free node", draw_free),
            (
                self.frames.iter().any(|f| f.measure.is_some()),
                "measured point",
                draw_measure,
            ),
            (
                self.frames.iter().any(|f| f.com.is_some()),
                "centre of mass",
                draw_com,
            ),
        ];
        for (shown, name, draw) in symbol_items {
            if shown {
                legend.push(LegendItem {
                    width: 16.0 + text_width(name, font) + 10.0,
                    entry: LegendEntry::Symbol { name, draw },
                });
            }
        }
        {
            // Scale bar of a nice length close to 60 px.
            let (len_m, _) = nice_step(60.0 / scale);
            let len_px = len_m * scale;
            let label = format!("{} m", trim_num(len_m));
            legend.push(LegendItem {
                width: len_px + 8.0 + text_width(&label, font) + 10.0,
                entry: LegendEntry::ScaleBar { len_px, label },
            });
        }

        let margin = 16.0;
        let legend_natural: f64 = legend.iter().map(|i| i.width).sum();
        let title_w = text_width(&self.title, 15.0);
        let inner_w = grid_w.max(legend_natural.min(800.0)).max(title_w).max(300.0);
        let width = inner_w + 2.0 * margin;
        // Wrap legend items into lines of at most inner_w.
        let mut legend_lines: Vec<Vec<LegendItem>> = vec![Vec::new()];
        let mut line_w = 0.0;
        for item in legend {
            if line_w + item.width > inner_w && !legend_lines.last().is_some_and(Vec::is_empty) {
                legend_lines.push(Vec::new());
                line_w = 0.0;
            }
            line_w += item.width;
            legend_lines.last_mut().expect("never empty").push(item);
        }
        let title_h = if self.title.is_empty() { 0.0 } else { 30.0 };
        let grid_top = margin + title_h;
        let legend_top = grid_top + grid_h + 14.0;
        let height = legend_top + legend_lines.len() as f64 * 20.0 + margin;
        let grid_left = margin + (inner_w - grid_w) / 2.0;
        StripLayout {
            ground,
            window: g,
            pad,
            follow,
            bounds,
            scale,
            cell_w,
            draw_h,
            label_h,
            cell_h,
            per_row,
            grid_left,
            grid_top,
            width,
            height,
            margin,
            inner_w,
            legend_lines,
            legend_top,
        }
    }

    /// Renders the filmstrip as a complete SVG document. An empty strip gives a small valid
    /// document with the title and legend.
    pub fn to_svg(&self) -> String {
        let l = self.layout();
        let mut s = SvgWriter::document(l.width, l.height, LEGEND_FONT);
        self.draw_defs(&mut s, &l);
        s.leaf(
            "rect",
            &[
                ("x", "0"),
                ("y", "0"),
                ("width", &px(l.width)),
                ("height", &px(l.height)),
                ("fill", "#ffffff"),
            ],
        );
        s.newline();
        if !self.title.is_empty() {
            s.text(
                &[
                    ("x", &px(l.width / 2.0)),
                    ("y", &px(l.margin + 16.0)),
                    ("text-anchor", "middle"),
                    ("font-size", "15"),
                    ("font-weight", "bold"),
                ],
                &self.title,
            );
            s.newline();
        }
        for (i, frame) in self.frames.iter().enumerate() {
            draw_frame(&mut s, &l, i, frame);
        }
        draw_legend(&mut s, &l);
        s.finish()
    }

    /// The activation gradient and one clip path per cell.
    fn draw_defs(&self, s: &mut SvgWriter, l: &StripLayout) {
        s.open("defs", &[]);
        s.newline();
        s.open(
            "linearGradient",
            &[
                ("id", "activation"),
                ("x1", "0"),
                ("y1", "0"),
                ("x2", "1"),
                ("y2", "0"),
            ],
        );
        for (offset, a) in [("0", 0.0), ("1", 1.0)] {
            s.leaf(
                "stop",
                &[("offset", offset), ("stop-color", &activation_color(a))],
            );
        }
        s.close("linearGradient");
        s.newline();
        for i in 0..self.frames.len() {
            let (cx, cy) = l.cell_origin(i);
            s.open("clipPath", &[("id", &format!("frame-{i}"))]);
            s.rect(cx, cy + l.label_h, l.cell_w, l.draw_h, &[]);
            s.close("clipPath");
            s.newline();
        }
        s.close("defs");
        s.newline();
    }
}

/// Cell `i`: its background, label, ground, bones, muscles, nodes, centre of mass, measured
/// point and time.
fn draw_frame(s: &mut SvgWriter, l: &StripLayout, i: usize, frame: &FilmstripFrame) {
    let (cx, cy) = l.cell_origin(i);
    let view = l.view(i);
    let (cell_w, draw_h, label_h) = (l.cell_w, l.draw_h, l.label_h);
    s.open("g", &[("class", "frame")]);
    s.newline();
    s.rect(
        cx,
        cy + label_h,
        cell_w,
        draw_h,
        &[("fill", "#fbfbfb"), ("stroke", "#e2e2e2")],
    );
    s.newline();
    if let Some(label) = &frame.label {
        s.text(
            &[
                ("x", &px(cx + cell_w / 2.0)),
                ("y", &px(cy + label_h - 6.0)),
                ("text-anchor", "middle"),
                ("font-weight", "bold"),
            ],
            label,
        );
        s.newline();
    }
    s.open("g", &[("clip-path", &format!("url(#frame-{i})"))]);
    s.newline();
    // Ground: shaded below, a line on top.
    let (_, gy) = view.map([0.0, l.ground]);
    s.rect(
        cx,
        gy,
        cell_w,
        (cy + label_h + draw_h - gy).max(0.0),
        &[("fill", "#e6e6e6")],
    );
    s.line(
        (cx, gy),
        (cx + cell_w, gy),
        &[("stroke", "#555555"), ("stroke-width", "1.5")],
    );
    s.newline();
    // Bones.
    for b in &frame.bodies {
        if let Some(cs) = box_corners(b) {
            let pts: Vec<(f64, f64)> = cs.iter().map(|&p| view.map(p)).collect();
            s.leaf(
                "polygon",
                &[
                    ("points", &points(&pts)),
                    ("fill", BONE_FILL),
                    ("stroke", BONE_STROKE),
                    ("stroke-width", "1.2"),
                    ("stroke-linejoin", "round"),
                ],
            );
            s.newline();
        }
    }
    // Muscles, then their nodes on top.
    for m in &frame.muscles {
        let color = activation_color(m.activation);
        let tip = format!(
            "{} a={:.2}",
            m.name,
            if m.activation.is_finite() {
                m.activation
            } else {
                0.0
            }
        );
        let mut run: Vec<(f64, f64)> = Vec::new();
        let flush = |run: &mut Vec<(f64, f64)>, s: &mut SvgWriter| {
            if run.len() >= 2 {
                s.open(
                    "polyline",
                    &[
                        ("points", &points(run)),
                        ("fill", "none"),
                        ("stroke", &color),
                        ("stroke-width", "3"),
                        ("stroke-linecap", "round"),
                        ("stroke-linejoin", "round"),
                        ("stroke-opacity", "0.9"),
                    ],
                );
                s.open("title", &[]);
                s.content(&tip);
                s.close("title");
                s.close("polyline");
                s.newline();
            }
            run.clear();
        };
        for &p in &m.points {
            if finite2(p) {
                run.push(view.map(p));
            } else {
                flush(&mut run, s);
            }
        }
        flush(&mut run, s);
    }
    for m in &frame.muscles {
        for (p, kind) in m.points.iter().zip(&m.node_kinds) {
            if !finite2(*p) {
                continue;
            }
            let (x, y) = view.map(*p);
            match kind {
                NodeKind::Attached => draw_attached(s, x, y),
                NodeKind::Sliding => draw_sliding(s, x, y),
                NodeKind::Free => draw_free(s, x, y),
            }
        }
    }
    s.newline();
    if let Some(p) = frame.com.filter(|p| finite2(*p)) {
        let (x, y) = view.map(p);
        draw_com(s, x, y);
        s.newline();
    }
    if let Some(p) = frame.measure.filter(|p| finite2(*p)) {
        let (x, y) = view.map(p);
        draw_measure(s, x, y);
        s.newline();
    }
    s.close("g");
    s.newline();
    s.text(
        &[
            ("x", &px(cx + cell_w / 2.0)),
            ("y", &px(cy + label_h + draw_h + 16.0)),
            ("text-anchor", "middle"),
        ],
        &format_time(frame.time_s),
    );
    s.newline();
    s.close("g");
    s.newline();
}

/// The legend, centred line by line.
fn draw_legend(s: &mut SvgWriter, l: &StripLayout) {
    s.open("g", &[("class", "legend"), ("fill", "#333333")]);
    s.newline();
    for (li, line) in l.legend_lines.iter().enumerate() {
        let w: f64 = line.iter().map(|i| i.width).sum();
        let mut x = l.margin + (l.inner_w - w).max(0.0) / 2.0;
        let y = l.legend_top + 10.0 + li as f64 * 20.0;
        for item in line {
            draw_legend_entry(s, &item.entry, x, y);
            x += item.width;
        }
        s.newline();
    }
    s.close("g");
    s.newline();
}

/// One legend entry with its left end at `x`, vertically centred on `y`.
fn draw_legend_entry(s: &mut SvgWriter, entry: &LegendEntry, x: f64, y: f64) {
    match entry {
        LegendEntry::Activation {
            name_w,
            zero_w,
            bar_w,
        } => {
            legend_text(s, x, y, "activation");
            let bx = x + name_w + 6.0 + zero_w + 4.0;
            legend_text(s, x + name_w + 6.0, y, "0");
            s.leaf(
                "rect",
                &[
                    ("x", &px(bx)),
                    ("y", &px(y - 5.0)),
                    ("width", &bar_w.to_string()),
                    ("height", "10"),
                    ("fill", "url(#activation)"),
                    ("stroke", "#666666"),
                    ("stroke-width", "0.5"),
                ],
            );
            legend_text(s, bx + bar_w + 4.0, y, "1");
        }
        LegendEntry::Symbol { name, draw } => {
            draw(s, x + 5.0, y);
            legend_text(s, x + 15.0, y, name);
        }
        LegendEntry::ScaleBar { len_px, label } => {
            let d = format!(
                "M{0} {1}V{2}H{3}V{1}",
                px(x),
                px(y - 4.0),
                px(y + 2.0),
                px(x + len_px)
            );
            s.leaf(
                "path",
                &[
                    ("d", &d),
                    ("fill", "none"),
                    ("stroke", "#333333"),
                    ("stroke-width", "1.5"),
                ],
            );
            legend_text(s, x + len_px + 6.0, y, label);
        }
    }
}

/// Legend text at `(x, y)`, vertically centred on `y`.
fn legend_text(s: &mut SvgWriter, x: f64, y: f64, t: &str) {
    s.text(&[("x", &px(x)), ("y", &px(y + LEGEND_FONT * 0.35))], t);
}

/// Shortest decimal text of a nice number such as 0.05 or 2e-5.
fn trim_num(v: f64) -> String {
    if (1e-4..1e6).contains(&v.abs()) {
        let s = format!("{v:.6}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::svg::assert_good;

    /// A crude 4-segment jumper rising over time.
    fn jumper(t: f64, rise: f64) -> FilmstripFrame {
        let seg = |x0: f64, y0: f64, len: f64, ang: f64| {
            let c = [x0 + ang.cos() * len / 2.0, y0 + ang.sin() * len / 2.0];
            (
                BoxShape {
                    center: c,
                    angle: ang,
                    size: [len, 0.06],
                },
                [x0 + ang.cos() * len, y0 + ang.sin() * len],
            )
        };
        let bend = 0.5 * (1.0 - rise / 0.4).clamp(0.0, 1.0);
        let (foot, _toe) = seg(0.0, rise + 0.03, 0.16, std::f64::consts::PI);
        let (shank, knee) = seg(0.0, rise + 0.03, 0.46, std::f64::consts::FRAC_PI_2 + 0.2 + bend);
        let (thigh, hip) = seg(knee[0], knee[1], 0.48, std::f64::consts::FRAC_PI_2 - bend);
        let (trunk, head) = seg(hip[0], hip[1], 0.55, std::f64::consts::FRAC_PI_2 + 0.1);
        let a = (t * 3.0).min(1.0);
        FilmstripFrame {
            time_s: t,
            bodies: vec![foot, shank, thigh, trunk],
            muscles: vec![
                MusclePath {
                    name: "SOL".into(),
                    points: vec![[0.0, rise + 0.06], [-0.02, rise + 0.3]],
                    activation: a,
                    node_kinds: vec![NodeKind::Attached, NodeKind::Attached],
                },
                MusclePath {
                    name: "VAS".into(),
                    points: vec![
                        [thigh.center[0] + 0.04, thigh.center[1]],
                        [knee[0] + 0.04, knee[1]],
                        [knee[0] + 0.02, knee[1] - 0.12],
                    ],
                    activation: 1.0 - a,
                    node_kinds: vec![NodeKind::Attached, NodeKind::Sliding, NodeKind::Attached],
                },
                MusclePath {
                    name: "GMAX".into(),
                    points: vec![
                        [hip[0] - 0.05, hip[1] + 0.1],
                        [hip[0] - 0.07, hip[1] - 0.02],
                        [thigh.center[0] - 0.04, thigh.center[1]],
                    ],
                    activation: 0.5,
                    node_kinds: vec![NodeKind::Attached, NodeKind::Free, NodeKind::Attached],
                },
            ],
            measure: Some(head),
            com: Some([hip[0], hip[1] - 0.05]),
            label: None,
        }
    }

    #[test]
    fn n_frames_give_n_time_labels() {
        for n in [0usize, 1, 3, 8, 9, 17] {
            let frames: Vec<FilmstripFrame> =
                (0..n).map(|i| jumper(i as f64 * 0.04, 0.03 * i as f64)).collect();
            let svg = Filmstrip::new("Human jump", frames).to_svg();
            assert_good(&svg);
            assert_eq!(svg.matches(">t = ").count(), n, "n = {n}");
            assert_eq!(svg.matches(r#"<g class="frame">"#).count(), n);
        }
        let svg = Filmstrip::new("", vec![jumper(0.12, 0.0)]).to_svg();
        assert!(svg.contains(">t = 0.120 s</text>"));
    }

    #[test]
    fn symbols_are_distinct_and_present() {
        let svg = Filmstrip::new("x", vec![jumper(0.0, 0.0)]).to_svg();
        assert_good(&svg);
        assert!(svg.contains("attached node"));
        assert!(svg.contains("sliding node"));
        assert!(svg.contains("free node"));
        assert!(svg.contains("measured point"));
        assert!(svg.contains("centre of mass"));
        assert!(svg.contains("<title>VAS a=1.00</title>"));
        assert!(svg.contains(&activation_color(1.0)));
        // 4 bones.
        assert_eq!(svg.matches("<polygon").count(), 4);
    }

    #[test]
    fn odd_frames_do_not_panic_or_leak_nan() {
        let nan = f64::NAN;
        let weird = vec![
            FilmstripFrame::default(),
            FilmstripFrame {
                time_s: nan,
                bodies: vec![
                    BoxShape {
                        center: [nan, 0.0],
                        angle: 0.0,
                        size: [1.0, 1.0],
                    },
                    BoxShape {
                        center: [0.0, 0.5],
                        angle: f64::INFINITY,
                        size: [1.0, 1.0],
                    },
                    BoxShape {
                        center: [0.0, 0.5],
                        angle: 0.3,
                        size: [0.0, 0.0],
                    },
                ],
                muscles: vec![
                    MusclePath {
                        name: "<odd & name>".into(),
                        points: vec![[0.0, 0.0], [nan, 1.0], [0.1, 0.2], [0.2, 0.3]],
                        activation: nan,
                        node_kinds: vec![NodeKind::Sliding; 10],
                    },
                    MusclePath {
                        name: String::new(),
                        points: vec![],
                        activation: 7.0,
                        node_kinds: vec![],
                    },
                ],
                measure: Some([nan, nan]),
                com: Some([1e300, 0.0]),
                label: Some("apex".into()),
            },
            FilmstripFrame {
                time_s: -0.0,
                ..FilmstripFrame::default()
            },
        ];
        let mut strip = Filmstrip::new("odd", weird);
        strip.ground_y = nan;
        strip.max_per_row = 0;
        strip.frame_height_px = nan;
        let svg = strip.to_svg();
        assert_good(&svg);
        assert_eq!(svg.matches(">t = ").count(), 3);
        assert!(svg.contains("t = n/a"));
        assert!(svg.contains("t = 0.000 s"));
        assert!(svg.contains("&lt;odd &amp; name&gt;"));
        let empty = Filmstrip::new("", vec![]).to_svg();
        assert_good(&empty);
    }

    #[test]
    fn wraps_into_even_rows() {
        let frames: Vec<FilmstripFrame> = (0..10).map(|i| jumper(i as f64 * 0.01, 0.0)).collect();
        let svg = Filmstrip::new("", frames).to_svg();
        // 10 frames -> 2 rows of 5: five distinct x positions for the time labels.
        let mut xs: Vec<String> = svg
            .lines()
            .filter(|l| l.contains(">t = "))
            .map(|l| l.split('"').nth(1).unwrap().to_string())
            .collect();
        xs.sort();
        xs.dedup();
        assert_eq!(xs.len(), 5);
    }

    #[test]
    fn activation_colors() {
        assert_eq!(activation_color(0.0), "#285ae6");
        assert_eq!(activation_color(1.0), "#e11e1e");
        assert_eq!(activation_color(-3.0), activation_color(0.0));
        assert_eq!(activation_color(f64::NAN), activation_color(0.0));
        assert_eq!(activation_color(9.0), activation_color(1.0));
    }

    #[test]
    fn picks_even_frames_with_ends() {
        let times: Vec<f64> = (0..=100).map(|i| i as f64 * 0.01).collect();
        assert_eq!(pick_frame_indices(&times, 5, &[]), vec![0, 25, 50, 75, 100]);
        assert_eq!(pick_frame_indices(&times, 2, &[]), vec![0, 100]);
        assert_eq!(pick_frame_indices(&times, 1, &[]), vec![0]);
        assert!(pick_frame_indices(&times, 0, &[]).is_empty());
        assert!(pick_frame_indices(&[], 5, &[0.5]).is_empty());
        // More frames than samples: every sample once.
        assert_eq!(pick_frame_indices(&times[..3], 10, &[]), vec![0, 1, 2]);
    }

    #[test]
    fn a_key_time_a_step_from_an_end_takes_its_place() {
        // Issue 30: the apex one step before the last state gave two frames of one moment.
        let times: Vec<f64> = (0..=100).map(|i| i as f64 * 0.01).collect();
        let got = pick_frame_indices(&times, 8, &[0.3, 0.99]);
        assert!(got.contains(&99) && !got.contains(&100), "{got:?}");
        assert_eq!(got[0], 0, "{got:?}");
        let shown: Vec<f64> = got.iter().map(|&i| times[i]).collect();
        let closest = shown
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min);
        assert!(closest >= 1.0 / 16.0, "frames {shown:?} only {closest} s apart");
        // A key time at the start stands for the first frame the same way.
        let got = pick_frame_indices(&times, 8, &[0.01]);
        assert!(
            got.contains(&1) && !got.contains(&0) && got.contains(&100),
            "{got:?}"
        );
    }

    #[test]
    fn picks_key_times() {
        let times: Vec<f64> = (0..=100).map(|i| i as f64 * 0.01).collect();
        let got = pick_frame_indices(&times, 6, &[0.3, 0.701]);
        assert_eq!(got.len(), 6);
        assert!(got.contains(&0) && got.contains(&100));
        assert!(got.contains(&30) && got.contains(&70), "{got:?}");
        // Key times are kept even beyond n, clamped into the trajectory, NaN ignored.
        let got = pick_frame_indices(&times, 2, &[0.5, 7.0, f64::NAN]);
        assert_eq!(got, vec![0, 50, 100]);
        // Non-finite samples are never picked.
        let t = [f64::NAN, 0.0, 0.5, f64::NAN, 1.0, f64::NAN];
        assert_eq!(pick_frame_indices(&t, 3, &[]), vec![1, 2, 4]);
    }
}

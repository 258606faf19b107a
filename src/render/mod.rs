//! A software picture of the head-neck state: sagittal (left panel, seen from the subject's
//! right, facing right) and coronal (right panel, seen from the front) views of the
//! vertebrae, the head and every muscle line coloured by its activation (blue resting, red
//! fully active), over a lab-fixed 10 cm grid, with a caption: simulated time, scenario and
//! the head's rotation relative to T1. RGB bytes, row-major, no GPU.
//!
//! The camera follows T1: T1's origin stays at a fixed spot of each view, and the view shows
//! a fixed window of the lab around it (lab axes, not rotating with T1) that holds the whole
//! head-neck at the largest excursion of every named scenario, passive or braced. The grid
//! stays with the lab, so the sled's motion shows as the grid sweeping past.

pub mod font;

use crate::data::Data;
use crate::env::Env;
use crate::model::{Model, T1};
use nalgebra::{Point3, Vector3};

const BACKGROUND: [u8; 3] = [250, 250, 247];
const GRID: [u8; 3] = [228, 228, 222];
const SPINE: [u8; 3] = [90, 90, 90];
const HEAD_FILL: [u8; 3] = [236, 214, 186];
const HEAD_EDGE: [u8; 3] = [120, 90, 60];
const RESTING_MUSCLE: [u8; 3] = [150, 180, 225];
const ACTIVE_MUSCLE: [u8; 3] = [215, 30, 30];
const TEXT: [u8; 3] = [30, 30, 30];
const LABEL: [u8; 3] = [150, 150, 145];

/// The lab window both views show around T1's origin (m): half-width in the view's
/// horizontal axis (sagittal +x forward, coronal +y left), and below and above it in +z.
/// The largest excursions of the named scenarios (head circle, vertebrae and muscle points),
/// passive or with the reflex-step recipe, with ~8 % to spare: 0.297 m forward and 0.235 m
/// below (passive NBDL 15 g, head ~125° flexed relative to T1), 0.263 m back (passive
/// rear 8.5 g), 0.257 m to the side (passive lateral 7 g), 0.278 m up (the upright skull's
/// top); `tests/integration/render.rs` checks them.
const HALF_WIDTH_M: f64 = 0.32;
const BELOW_T1_M: f64 = 0.27;
const ABOVE_T1_M: f64 = 0.31;
/// Drawn head radius (m), about a 50th-percentile male skull.
pub const HEAD_RADIUS_M: f64 = 0.085;
/// Drawn vertebra radius (m).
pub const VERTEBRA_RADIUS_M: f64 = 0.012;
/// Grid spacing (m).
const GRID_M: f64 = 0.1;

/// An axis-aligned pixel rectangle, `x0 ≤ x < x1`, `y0 ≤ y < y1` (y down).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    pub x0: f64,
    pub y0: f64,
    pub x1: f64,
    pub y1: f64,
}

impl Rect {
    /// Whether the disc of radius `r` about `p` lies inside.
    pub fn holds_disc(&self, p: (f64, f64), r: f64) -> bool {
        p.0 - r >= self.x0 && p.0 + r <= self.x1 && p.1 - r >= self.y0 && p.1 + r <= self.y1
    }
}

/// One view projected to pixels: everything [`render_rgb`] draws in it.
#[derive(Debug, Clone)]
pub struct View {
    pub name: &'static str,
    /// The pixels the view may draw in (below the caption).
    pub area: Rect,
    pub px_per_m: f64,
    /// T1's origin, pinned by the camera.
    pub t1: (f64, f64),
    /// Each muscle's path points with its activation (0–1).
    pub muscles: Vec<(Vec<(f64, f64)>, f64)>,
    /// Vertebra centres, T1 up to C1.
    pub vertebrae: Vec<(f64, f64)>,
    pub vertebra_radius_px: f64,
    pub head: (f64, f64),
    pub head_radius_px: f64,
    /// The face marker's tip (the head's +x axis at the skull's edge).
    pub nose: (f64, f64),
}

/// Pixel geometry of a frame: the caption's text scale and height, and each view's area.
#[derive(Debug, Clone, Copy)]
pub struct Layout {
    /// Pixels per font pixel; 0 when the frame is too small for text.
    pub text_scale: usize,
    pub caption_height_px: f64,
    pub views: [Rect; 2],
}

const MARGIN_FONT_PX: usize = 2;
const LINE_FONT_PX: usize = font::GLYPH_HEIGHT + 2;
/// Length of the activation legend's colour bar (font pixels).
const LEGEND_BAR_FONT_PX: usize = 24;

pub fn layout(width: usize, height: usize) -> Layout {
    // 2× text at 360 px high; no caption below two lines of 1× text in a third of the frame
    let mut text_scale = (height / 180).max(1);
    let mut caption = text_scale * (2 * LINE_FONT_PX + MARGIN_FONT_PX);
    if caption * 3 > height {
        (text_scale, caption) = (0, 0);
    }
    let panel = width as f64 / 2.0;
    let pad = 2.0;
    let view = |left: f64| Rect {
        x0: left + pad,
        y0: caption as f64 + pad,
        x1: left + panel - pad,
        y1: height as f64 - pad,
    };
    Layout {
        text_scale,
        caption_height_px: caption as f64,
        views: [view(0.0), view(panel)],
    }
}

/// The head's rotation relative to T1 (deg): the rotation vector of T1⁻¹·head, which the
/// responses' `head_rel_t1_{x,y,z}_rot_deg` equal modulo 360° (they run on past 180°):
/// y flexion +, x lateral bend (right ear down +).
pub fn head_rel_t1_rot_deg(model: &Model, data: &Data) -> Vector3<f64> {
    let kin = &data.kin;
    let q = kin.orientation(T1).inverse() * kin.orientation(model.landmarks.head);
    q.scaled_axis().map(f64::to_degrees)
}

/// What the caption says besides the time.
#[derive(Debug, Clone)]
pub struct Caption<'a> {
    pub scenario: &'a str,
    /// The head's rotation relative to T1 (deg, x lateral bend, y flexion), see [`head_rel_t1_rot_deg`].
    pub head_rel_t1_rot_deg: Vector3<f64>,
}

impl<'a> Caption<'a> {
    /// From the state alone (angles wrap at ±180°).
    pub fn of_state(model: &Model, data: &Data, scenario: &'a str) -> Self {
        Caption {
            scenario,
            head_rel_t1_rot_deg: head_rel_t1_rot_deg(model, data),
        }
    }

    /// An env's episode: its scenario and the head angles its responses recorded last
    /// (continuous past 180°, as the episode's plots show them).
    pub fn of_env(env: &'a Env) -> Self {
        let scenario = env
            .episode_spec()
            .map_or("no episode", |e| e.scenario.as_str());
        let mut caption = Caption::of_state(&env.setup.model, env.data(), scenario);
        let table = env.responses();
        if let Some(row) = table.last_row() {
            for (axis, slot) in ["x", "y", "z"]
                .iter()
                .zip(caption.head_rel_t1_rot_deg.iter_mut())
            {
                if let Some(i) = table.column_index(&format!("head_rel_t1_{axis}_rot_deg")) {
                    *slot = row[i];
                }
            }
        }
        caption
    }
}

/// Project the state into both views of a `width × height` frame.
pub fn scene(model: &Model, data: &Data, width: usize, height: usize) -> [View; 2] {
    let layout = layout(width, height);
    // one scale for both views, so lengths compare across them
    let px_per_m = layout
        .views
        .iter()
        .map(|a| {
            ((a.x1 - a.x0) / (2.0 * HALF_WIDTH_M)).min((a.y1 - a.y0) / (BELOW_T1_M + ABOVE_T1_M))
        })
        .fold(f64::INFINITY, f64::min);
    let t1 = data.kin.point(T1, &model.landmarks.t1_origin_local_m);
    let head = model.landmarks.head;
    let horizontals: [fn(&Point3<f64>) -> f64; 2] = [|p| p.x, |p| p.y];
    let names = ["sagittal, from the right", "coronal, from the front"];
    std::array::from_fn(|v| {
        let (area, horizontal) = (layout.views[v], horizontals[v]);
        // the window centred in the view's area, T1's origin at its anchor
        let anchor = (
            0.5 * (area.x0 + area.x1),
            0.5 * (area.y0 + area.y1) + px_per_m * 0.5 * (ABOVE_T1_M - BELOW_T1_M),
        );
        let to_px = |p: &Point3<f64>| {
            (
                anchor.0 + px_per_m * (horizontal(p) - horizontal(&t1)),
                anchor.1 - px_per_m * (p.z - t1.z),
            )
        };
        let muscles = model
            .muscles
            .iter()
            .zip(&data.muscles)
            .map(|(m, state)| {
                let points = &data.muscle_paths.points_m[m.points.clone()];
                (points.iter().map(to_px).collect(), state.activation)
            })
            .collect();
        View {
            name: names[v],
            area,
            px_per_m,
            t1: anchor,
            muscles,
            vertebrae: (T1..head).map(|b| to_px(data.kin.com(b))).collect(),
            vertebra_radius_px: VERTEBRA_RADIUS_M * px_per_m,
            head: to_px(data.kin.com(head)),
            head_radius_px: HEAD_RADIUS_M * px_per_m,
            nose: to_px(&data.kin.point(head, &(Vector3::x() * HEAD_RADIUS_M))),
        }
    })
}

struct Canvas {
    width: usize,
    height: usize,
    pixels: Vec<u8>,
    /// Drawing stays inside this rectangle.
    clip: Rect,
}

impl Canvas {
    fn put(&mut self, x: i64, y: i64, colour: [u8; 3]) {
        let (xf, yf) = (x as f64, y as f64);
        let c = &self.clip;
        let in_clip =
            xf >= c.x0.floor() && yf >= c.y0.floor() && xf < c.x1.ceil() && yf < c.y1.ceil();
        if in_clip && x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            let i = 3 * (y as usize * self.width + x as usize);
            self.pixels[i..i + 3].copy_from_slice(&colour);
        }
    }

    fn disc(&mut self, c: (f64, f64), r: f64, colour: [u8; 3]) {
        let r2 = r * r;
        for y in (c.1 - r).floor() as i64..=(c.1 + r).ceil() as i64 {
            for x in (c.0 - r).floor() as i64..=(c.0 + r).ceil() as i64 {
                let (dx, dy) = (x as f64 - c.0, y as f64 - c.1);
                if dx * dx + dy * dy <= r2 {
                    self.put(x, y, colour);
                }
            }
        }
    }

    fn ring(&mut self, c: (f64, f64), r: f64, colour: [u8; 3]) {
        let n = (r * 8.0).max(16.0) as usize;
        let at = |k: usize| {
            let a = k as f64 / n as f64 * std::f64::consts::TAU;
            (c.0 + r * a.cos(), c.1 + r * a.sin())
        };
        for k in 0..n {
            self.line(at(k), at(k + 1), 1.0, colour);
        }
    }

    /// A line of `thickness` pixels (discs along a DDA walk).
    fn line(&mut self, a: (f64, f64), b: (f64, f64), thickness: f64, colour: [u8; 3]) {
        let n = (b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil().max(1.0) as usize;
        for k in 0..=n {
            let s = k as f64 / n as f64;
            let (x, y) = (a.0 + s * (b.0 - a.0), a.1 + s * (b.1 - a.1));
            if thickness <= 1.0 {
                self.put(x.round() as i64, y.round() as i64, colour);
            } else {
                self.disc((x, y), 0.5 * thickness, colour);
            }
        }
    }

    fn text(&mut self, x: usize, y: usize, text: &str, scale: usize, colour: [u8; 3]) {
        font::rasterise(text, scale, |dx, dy| {
            self.put((x + dx) as i64, (y + dy) as i64, colour)
        });
    }
}

fn mix(a: [u8; 3], b: [u8; 3], s: f64) -> [u8; 3] {
    let s = s.clamp(0.0, 1.0);
    [0, 1, 2].map(|i| (a[i] as f64 + s * (b[i] as f64 - a[i] as f64)).round() as u8)
}

/// Lab-fixed grid lines through the view: every `GRID_M` in both axes.
fn grid(canvas: &mut Canvas, view: &View, t1_lab: (f64, f64)) {
    let a = view.area;
    let lines = |lo_px: f64, hi_px: f64, anchor_px: f64, t1_m: f64, sign: f64| {
        // lab coordinate at pixel p: t1_m + sign·(p − anchor)/scale
        let at = |p: f64| t1_m + sign * (p - anchor_px) / view.px_per_m;
        let (m0, m1) = (at(lo_px).min(at(hi_px)), at(lo_px).max(at(hi_px)));
        ((m0 / GRID_M).ceil() as i64..=(m1 / GRID_M).floor() as i64)
            .map(move |k| anchor_px + sign * (k as f64 * GRID_M - t1_m) * view.px_per_m)
    };
    for x in lines(a.x0, a.x1, view.t1.0, t1_lab.0, 1.0) {
        canvas.line((x, a.y0), (x, a.y1), 1.0, GRID);
    }
    for y in lines(a.y0, a.y1, view.t1.1, t1_lab.1, -1.0) {
        canvas.line((a.x0, y), (a.x1, y), 1.0, GRID);
    }
}

/// Render the state into `width × height × 3` bytes.
pub fn render_rgb(
    model: &Model,
    data: &Data,
    caption: &Caption,
    width: usize,
    height: usize,
) -> Vec<u8> {
    let full = Rect {
        x0: 0.0,
        y0: 0.0,
        x1: width as f64,
        y1: height as f64,
    };
    let mut canvas = Canvas {
        width,
        height,
        pixels: BACKGROUND.repeat(width * height),
        clip: full,
    };
    let layout = layout(width, height);
    let views = scene(model, data, width, height);
    let t1 = data.kin.point(T1, &model.landmarks.t1_origin_local_m);
    for (view, t1_lab) in views.iter().zip([(t1.x, t1.z), (t1.y, t1.z)]) {
        canvas.clip = view.area;
        grid(&mut canvas, view, t1_lab);
        if layout.text_scale > 0 {
            // small and under the body: the head may hang over it in the largest excursions
            let s = (layout.text_scale / 2).max(1);
            let y = view.area.y1 as usize - (font::GLYPH_HEIGHT + 1) * s;
            canvas.text(view.area.x0 as usize + s, y, view.name, s, LABEL);
        }
        for (points, activation) in &view.muscles {
            let colour = mix(RESTING_MUSCLE, ACTIVE_MUSCLE, *activation);
            for w in points.windows(2) {
                canvas.line(w[0], w[1], 1.0, colour);
            }
        }
        let spine: Vec<_> = view.vertebrae.iter().chain([&view.head]).copied().collect();
        for w in spine.windows(2) {
            canvas.line(w[0], w[1], 3.0, SPINE);
        }
        for &c in &view.vertebrae {
            canvas.disc(c, view.vertebra_radius_px, SPINE);
        }
        canvas.disc(view.head, view.head_radius_px, HEAD_FILL);
        canvas.ring(view.head, view.head_radius_px, HEAD_EDGE);
        canvas.line(view.head, view.nose, 2.0, HEAD_EDGE);
    }
    canvas.clip = full;
    let panel = width as f64 / 2.0;
    canvas.line(
        (panel, layout.caption_height_px),
        (panel, height as f64),
        1.0,
        SPINE,
    );
    if layout.text_scale > 0 {
        draw_caption(&mut canvas, &layout, &views, &caption_lines(data, caption));
    }
    canvas.pixels
}

/// An angle to 0.1° without a "-0.0".
fn tenths(deg: f64) -> f64 {
    (deg * 10.0).round() / 10.0 + 0.0
}

/// The caption's lines: the time and scenario over the frame, each view's angle over it.
pub fn caption_lines(data: &Data, caption: &Caption) -> [String; 3] {
    let rot = caption.head_rel_t1_rot_deg;
    [
        format!("t {:5.1} ms   {}", data.time_s * 1e3, caption.scenario),
        format!("head/T1 flexion {:+.1}°", tenths(rot.y)),
        format!("head/T1 roll {:+.1}°", tenths(rot.x)),
    ]
}

fn draw_caption(canvas: &mut Canvas, layout: &Layout, views: &[View; 2], lines: &[String; 3]) {
    let s = layout.text_scale;
    let margin = MARGIN_FONT_PX * s;
    canvas.clip = Rect {
        x0: 0.0,
        y0: 0.0,
        x1: canvas.width as f64,
        y1: layout.caption_height_px,
    };
    canvas.text(margin, margin, &lines[0], s, TEXT);
    // the activation colour legend at the top right, where the first line leaves room
    let legend = "activation 0";
    // text, gap, bar, gap, "1"
    let legend_px = font::text_width_px(legend, s) + (2 + LEGEND_BAR_FONT_PX + 2 + 5) * s;
    let left_end = margin + font::text_width_px(&lines[0], s);
    if let Some(x) = canvas.width.checked_sub(margin + legend_px) {
        if x > left_end + 4 * font::ADVANCE * s {
            canvas.text(x, margin, legend, s, TEXT);
            let bar_x = x + font::text_width_px(legend, s) + 2 * s;
            let bar_len = LEGEND_BAR_FONT_PX * s;
            for i in 0..bar_len {
                let colour = mix(
                    RESTING_MUSCLE,
                    ACTIVE_MUSCLE,
                    i as f64 / (bar_len - 1) as f64,
                );
                let bx = (bar_x + i) as f64;
                canvas.line(
                    (bx, (margin + s) as f64),
                    (bx, (margin + 6 * s) as f64),
                    1.0,
                    colour,
                );
            }
            canvas.text(bar_x + bar_len + 2 * s, margin, "1", s, TEXT);
        }
    }
    for (view, line) in views.iter().zip(&lines[1..]) {
        canvas.clip.x0 = view.area.x0;
        canvas.clip.x1 = view.area.x1;
        let x = view.area.x0 as usize + margin;
        canvas.text(x, margin + LINE_FONT_PX * s, line, s, TEXT);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn neutral() -> (Model, Data) {
        let model = Model::default_model();
        let mut data = Data::new(&model);
        crate::elements::muscle_path::update(
            &model,
            &data.kin,
            &mut data.muscles,
            &mut data.muscle_paths,
        );
        (model, data)
    }

    #[test]
    fn the_neutral_picture_has_the_head_above_t1_in_both_views() {
        let (model, data) = neutral();
        let (w, h) = (320, 180);
        let px = render_rgb(
            &model,
            &data,
            &Caption::of_state(&model, &data, "test"),
            w,
            h,
        );
        assert_eq!(px.len(), w * h * 3);
        let at = |p: (f64, f64)| {
            let i = 3 * (p.1.round() as usize * w + p.0.round() as usize);
            [px[i], px[i + 1], px[i + 2]]
        };
        for view in scene(&model, &data, w, h) {
            // the upper half of the skull (the face marker points forward from its centre)
            let crown = (view.head.0, view.head.1 - 0.5 * view.head_radius_px);
            assert_eq!(at(crown), HEAD_FILL, "{} head", view.name);
            // upright: the head where the model puts it, ~0.19 m above T1's origin, 1-2 cm fore
            let t1 = data.kin.point(T1, &model.landmarks.t1_origin_local_m);
            let rel = data.kin.com(model.landmarks.head) - t1;
            let up_m = (view.t1.1 - view.head.1) / view.px_per_m;
            let side_m = (view.head.0 - view.t1.0) / view.px_per_m;
            let horizontal = if view.name.starts_with("sagittal") {
                rel.x
            } else {
                rel.y
            };
            assert!(
                (0.15..0.25).contains(&up_m),
                "{}: head {up_m} m above T1",
                view.name
            );
            assert!((up_m - rel.z).abs() < 1e-9 && (side_m - horizontal).abs() < 1e-9);
        }
        assert_eq!(at((w as f64 - 3.0, h as f64 - 3.0)), BACKGROUND);
    }

    #[test]
    fn the_caption_is_drawn_in_its_band_and_only_where_it_fits() {
        let (model, data) = neutral();
        let (w, h) = (640, 360);
        let l = layout(w, h);
        assert_eq!(l.text_scale, 2);
        let caption = Caption::of_state(&model, &data, "nbdl-15g-frontal");
        let px = render_rgb(&model, &data, &caption, w, h);
        let band = &px[..3 * w * l.caption_height_px as usize];
        assert!(band.chunks(3).any(|c| c == TEXT), "caption text drawn");
        assert!(px[3 * w * l.caption_height_px as usize..]
            .chunks(3)
            .all(|c| c != TEXT));
        assert!(l.views.iter().all(|v| v.y0 >= l.caption_height_px));
        // a 48 px frame has no room for two text lines in its top third
        assert_eq!(layout(64, 48).text_scale, 0);
        let small = render_rgb(&model, &data, &caption, 64, 48);
        assert!(small.chunks(3).all(|c| c != TEXT));
    }

    #[test]
    fn the_caption_reads_time_scenario_and_signed_head_angles() {
        let (model, mut data) = neutral();
        data.time_s = 0.1234;
        let head = model.landmarks.head;
        // a hair of right-ear-up roll that rounds to zero
        let q = |axis, deg: f64| nalgebra::UnitQuaternion::from_axis_angle(&axis, deg.to_radians());
        data.kin.orientation[head] = q(Vector3::y_axis(), 30.0) * q(Vector3::x_axis(), -0.01);
        let [top, sagittal, coronal] =
            caption_lines(&data, &Caption::of_state(&model, &data, "rear-4.5g"));
        assert_eq!(top, "t 123.4 ms   rear-4.5g");
        assert_eq!(sagittal, "head/T1 flexion +30.0°");
        assert_eq!(coronal, "head/T1 roll +0.0°", "no -0.0");
    }
}

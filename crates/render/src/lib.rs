//! # aaria-render
//!
//! Pictures of Aaria robots, drawn without any display: the robot's shapes ([`scene`]) seen
//! through a perspective [`Camera`], painted far to near with [`tiny_skia`], shaded darker with
//! depth. Colours are the thesis's: links blue, joints green (cylinders for revolute joints,
//! blocks for prismatic ones), the tool red; MDH frames and IMUs on demand.

pub mod camera;
pub mod scene;

pub use camera::{Camera, View};
pub use scene::{Extras, Shape};

use scene::Cap;
use tiny_skia::{Color, FillRule, LineCap, Paint, PathBuilder, Pixmap, Stroke, Transform};

/// How much darker the farthest shape is than the nearest (0 = no depth shading).
const DEPTH_SHADING: f64 = 0.45;

/// A picture: `height × width × 3` sRGB bytes, row-major.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    /// Pixels per row.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// RGB bytes, `height · width · 3`.
    pub rgb: Vec<u8>,
}

/// Why nothing could be drawn.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RenderError(pub String);

impl std::fmt::Display for RenderError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for RenderError {}

fn shade(colour: [u8; 3], t: f64) -> Color {
    let k = 1.0 - DEPTH_SHADING * t.clamp(0.0, 1.0);
    let c = colour.map(|v| (f64::from(v) * k).round().clamp(0.0, 255.0) as u8);
    Color::from_rgba8(c[0], c[1], c[2], 255)
}

/// Paints `shapes` seen through `camera` on a `width × height` picture.
pub fn draw(shapes: &[Shape], camera: &Camera, width: u32, height: u32) -> Result<Image, RenderError> {
    camera.validate().map_err(RenderError)?;
    if !(1..=8192).contains(&width) || !(1..=8192).contains(&height) {
        return Err(RenderError(format!("width and height must be 1 to 8192 pixels, got {width} × {height}")));
    }
    let view = View::new(camera, width, height);
    let mut pixmap = Pixmap::new(width, height).ok_or_else(|| RenderError("cannot allocate the picture".into()))?;
    let bg = scene::colour::BACKGROUND;
    pixmap.fill(Color::from_rgba8(bg[0], bg[1], bg[2], 255));
    let mut order: Vec<(f64, usize)> = shapes.iter().enumerate().map(|(i, s)| (depth_of(&view, s), i)).collect();
    order.sort_by(|a, b| b.0.total_cmp(&a.0));
    let (near, far) = order.iter().fold((f64::INFINITY, 0.0_f64), |(n, f), (d, _)| (n.min(*d), f.max(*d)));
    let span = (far - near).max(1e-9);
    for &(depth, i) in &order {
        if depth > 0.0 {
            paint_shape(&mut pixmap, &view, &shapes[i], (depth - near) / span);
        }
    }
    let rgb = pixmap.data().chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
    Ok(Image { width, height, rgb })
}

fn depth_of(view: &View, shape: &Shape) -> f64 {
    match *shape {
        Shape::Segment { a, b, .. } => 0.5 * (view.project(a).depth + view.project(b).depth),
        Shape::Ball { centre, .. } => view.project(centre).depth,
    }
}

fn paint_shape(pixmap: &mut Pixmap, view: &View, shape: &Shape, t: f64) {
    let mut paint = Paint { anti_alias: true, ..Paint::default() };
    match *shape {
        Shape::Segment { a, b, width, colour, cap } => {
            let (pa, pb) = (view.project(a), view.project(b));
            if pa.depth <= 0.0 || pb.depth <= 0.0 {
                return;
            }
            paint.set_color(shade(colour, t));
            let mut path = PathBuilder::new();
            path.move_to(pa.x as f32, pa.y as f32);
            path.line_to(pb.x as f32, pb.y as f32);
            let Some(path) = path.finish() else { return };
            let px = view.scale(width, 0.5 * (pa.depth + pb.depth)).max(1.0);
            let line_cap = if cap == Cap::Round { LineCap::Round } else { LineCap::Square };
            let stroke = Stroke { width: px as f32, line_cap, ..Stroke::default() };
            pixmap.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
        }
        Shape::Ball { centre, radius, colour } => {
            let p = view.project(centre);
            let r = view.scale(radius, p.depth).max(1.5);
            paint.set_color(shade(colour, t));
            if let Some(circle) = PathBuilder::from_circle(p.x as f32, p.y as f32, r as f32) {
                pixmap.fill_path(&circle, &paint, FillRule::Winding, Transform::identity(), None);
            }
        }
    }
}

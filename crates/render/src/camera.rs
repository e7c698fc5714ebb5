//! A pinhole camera: world points (m) to pixels, with depth.

use aaria_dynamics::glam::DVec3;
use serde::{Deserialize, Serialize};

/// A perspective camera looking from `eye` at `target`, `up` towards the top of the picture.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Camera {
    /// Camera position, world frame, m.
    pub eye: [f64; 3],
    /// Point at the centre of the picture, world frame, m.
    pub target: [f64; 3],
    /// World direction that points up in the picture.
    pub up: [f64; 3],
    /// Vertical field of view, degrees.
    pub fov_deg: f64,
}

impl Default for Camera {
    fn default() -> Self {
        Self { eye: [2.2, -2.2, 1.6], target: [0.0, 0.0, 0.2], up: [0.0, 0.0, 1.0], fov_deg: 40.0 }
    }
}

impl Camera {
    /// The default view direction (from front right, above) at the distance that fits the
    /// sphere of `radius` m around `centre` in the picture.
    pub fn framing(centre: DVec3, radius: f64) -> Self {
        let fov_deg = 40.0;
        let distance = 1.15 * radius.max(0.1) / (0.5 * f64::to_radians(fov_deg)).sin();
        let eye = centre + distance * DVec3::new(1.6, -1.6, 1.1).normalize();
        Self { eye: eye.to_array(), target: centre.to_array(), up: [0.0, 0.0, 1.0], fov_deg }
    }

    /// A wrist camera: [`WRIST_BACK`] behind the tool along the tool frame's z axis (its approach
    /// direction) and [`WRIST_LIFT`] along its x axis, looking at the point [`WRIST_AHEAD`] in
    /// front of the tool, the tool's x axis up in the picture. It sees the tool and the scene it
    /// approaches, so the picture holds the robot's end even where nothing lies ahead (the tool
    /// pointing at the sky or below the floor). `fov_deg` wide.
    pub fn at_tool(tool: &aaria_dynamics::Transform, fov_deg: f64) -> Self {
        let (origin, z, x) = (tool.trans, tool.rot.z_axis, tool.rot.x_axis);
        let eye = origin - WRIST_BACK * z + WRIST_LIFT * x;
        Self { eye: eye.to_array(), target: (origin + WRIST_AHEAD * z).to_array(), up: x.to_array(), fov_deg }
    }

    /// The camera as JSON text (`{"eye": [..], "target": [..], "up": [..], "fov_deg": ..}`), as
    /// `render` reads it back.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a camera is plain numbers")
    }

    /// Checks the camera; an error message names the field.
    pub fn validate(&self) -> Result<(), String> {
        let all = self.eye.iter().chain(&self.target).chain(&self.up);
        if !all.clone().all(|v| v.is_finite()) {
            return Err("camera: eye, target and up must be finite".into());
        }
        if !(self.fov_deg > 1.0 && self.fov_deg < 179.0) {
            return Err("camera.fov_deg: must be in (1, 179)".into());
        }
        let forward = DVec3::from(self.target) - DVec3::from(self.eye);
        if forward.length() < 1e-9 || forward.cross(DVec3::from(self.up)).length() < 1e-9 * forward.length() {
            return Err("camera: eye must differ from target, and up must not be parallel to the view".into());
        }
        Ok(())
    }
}

/// How far the wrist camera ([`Camera::at_tool`]) sits behind the tool, m.
pub const WRIST_BACK: f64 = 0.25;
/// How far the wrist camera sits off the tool's approach axis, along the tool's x axis, m.
pub const WRIST_LIFT: f64 = 0.08;
/// How far in front of the tool the wrist camera looks, m.
pub const WRIST_AHEAD: f64 = 0.5;

/// A camera set up for a picture of `width × height` pixels.
#[derive(Clone, Copy, Debug)]
pub struct View {
    eye: DVec3,
    right: DVec3,
    down: DVec3,
    forward: DVec3,
    focal: f64,
    cx: f64,
    cy: f64,
}

/// A projected point: pixel coordinates (x right, y down) and depth along the view, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pixel {
    /// Column, px.
    pub x: f64,
    /// Row, px.
    pub y: f64,
    /// Distance in front of the camera, m (≤ 0 behind it).
    pub depth: f64,
}

impl View {
    /// The view of `camera` (valid) on a `width × height` picture.
    pub fn new(camera: &Camera, width: u32, height: u32) -> Self {
        let eye = DVec3::from(camera.eye);
        let forward = (DVec3::from(camera.target) - eye).normalize();
        let right = forward.cross(DVec3::from(camera.up)).normalize();
        let down = forward.cross(right);
        let focal = 0.5 * f64::from(height) / (0.5 * camera.fov_deg.to_radians()).tan();
        Self { eye, right, down, forward, focal, cx: 0.5 * f64::from(width), cy: 0.5 * f64::from(height) }
    }

    /// Where world point `p` lands.
    pub fn project(&self, p: DVec3) -> Pixel {
        let rel = p - self.eye;
        let depth = rel.dot(self.forward);
        let z = depth.max(1e-6);
        Pixel {
            x: self.cx + self.focal * rel.dot(self.right) / z,
            y: self.cy + self.focal * rel.dot(self.down) / z,
            depth,
        }
    }

    /// Pixels covered by a length `size` (m) at `depth` (m).
    pub fn scale(&self, size: f64, depth: f64) -> f64 {
        self.focal * size / depth.max(1e-6)
    }
}

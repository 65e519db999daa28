//! Pinhole camera. Pixel (0, 0) is the top-left corner; a pixel's ray goes through its centre.
//! `ray_dir` is the CPU twin of the ray generation in trace.comp (same f32 formula).
use super::Aabb;
use crate::gpu_types::TracePush;
use crate::{Error, Result};
use glam::Vec3;

#[derive(Clone, Copy, Debug, PartialEq)]
/// A pinhole camera looking from `eye` at `target`.
pub struct Camera {
    /// Camera position.
    pub eye: Vec3,
    /// Point looked at.
    pub target: Vec3,
    /// Up vector.
    pub up: Vec3,
    /// Vertical field of view in degrees.
    pub fov_deg: f32,
}

/// The camera basis in the form the shaders use.
#[derive(Clone, Copy, Debug)]
pub struct CameraBasis {
    pub eye: Vec3,
    pub lower_left: Vec3,
    pub du: Vec3,
    pub dv: Vec3,
}

impl Camera {
    /// Looks at the centre of `b` from the front, right and above, far enough to see all of it.
    pub fn frame(b: &Aabb, fov_deg: f32, aspect: f32) -> Camera {
        let c = b.center();
        let r = (b.extent().length() * 0.5).max(1e-20);
        let v_half = fov_deg.to_radians() * 0.5;
        let h_half = (aspect * v_half.tan()).atan();
        let dist = r / v_half.min(h_half).sin() * 1.02;
        let dir = Vec3::new(0.35, 0.3, 1.0).normalize();
        Camera { eye: c + dir * dist, target: c, up: Vec3::Y, fov_deg }
    }

    /// Checks the camera: finite, eye != target, up not zero or parallel, fov in (0, 180).
    pub fn validate(&self) -> Result<()> {
        for (n, v) in [("eye", self.eye), ("target", self.target), ("up", self.up)] {
            if !v.is_finite() {
                return Err(Error::Invalid(format!("camera {n} is not finite: {v}")));
            }
        }
        if !(self.fov_deg.is_finite() && self.fov_deg > 0.0 && self.fov_deg < 180.0) {
            return Err(Error::Invalid(format!("field of view must be in (0, 180) degrees, got {}", self.fov_deg)));
        }
        let f = self.target - self.eye;
        if f.length_squared() == 0.0 || !f.length_squared().is_normal() {
            return Err(Error::Invalid("camera eye and target are the same point".into()));
        }
        if self.up.length_squared() == 0.0 {
            return Err(Error::Invalid("camera up vector is zero".into()));
        }
        if f.normalize().cross(self.up.normalize()).length() < 1e-6 {
            return Err(Error::Invalid("camera up vector is parallel to the view direction".into()));
        }
        Ok(())
    }

    /// The per-pixel ray basis for an image size.
    pub fn basis(&self, width: u32, height: u32) -> CameraBasis {
        let f = (self.target - self.eye).normalize();
        let r = f.cross(self.up).normalize();
        let u = r.cross(f);
        let hh = (self.fov_deg.to_radians() * 0.5).tan();
        let hw = hh * width as f32 / height as f32;
        CameraBasis {
            eye: self.eye,
            lower_left: f - r * hw + u * hh,
            du: r * (2.0 * hw / width as f32),
            dv: -u * (2.0 * hh / height as f32),
        }
    }

    /// Push constants for casting this camera's rays at `width` x `height`.
    pub fn trace_push(&self, width: u32, height: u32) -> TracePush {
        let b = self.basis(width, height);
        TracePush {
            eye: b.eye.extend(0.0).into(),
            lower_left: b.lower_left.extend(0.0).into(),
            du: b.du.extend(0.0).into(),
            dv: b.dv.extend(0.0).into(),
            width,
            height,
            ray_count: width * height,
            mask: u32::MAX,
            ..Default::default()
        }
    }
}

impl CameraBasis {
    /// Direction of the ray through pixel (x, y), normalised, as trace.comp computes it.
    pub fn ray_dir(&self, x: u32, y: u32) -> Vec3 {
        (self.lower_left + (x as f32 + 0.5) * self.du + (y as f32 + 0.5) * self.dv).normalize()
    }
}

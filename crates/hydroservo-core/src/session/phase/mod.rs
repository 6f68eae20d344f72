//! Geometry of the phase-space view (x, y = ẋ, z = ẍ), without any UI: the axonometric
//! camera, the scaling of each axis to its data range, and the splitting of a trajectory
//! into solid pieces (ẍ ≥ 0) and dashed pieces (ẍ < 0), as the paper draws Figs. 9 and 15.
//!
//! Screen coordinates here are unitless with x to the right and y up; the widget scales
//! and flips them into pixels.
//!
//! The camera and the axes' scaling are here; the splitting and the thinning of long
//! trajectories for drawing are in [`thin`].

use nalgebra::{Rotation3, Vector3};

use super::choice::PhaseAxes;
use hydroservo_sim::{Plant, Sample};

pub mod thin;

pub use thin::{Piece, Thinned, split_dashed};

/// Where a sample is in the phase space the views plot (SI units): the paper's
/// (x, y, z) = (x, ẋ, ẍ), or the literal reading (x, ẏ, ż) = (x, ẍ, x⃛), whose jerk x⃛
/// comes from the loop's equation for `plant`, the sample's linear element
/// ([`Sample::jerk`]). A sample whose element is not known (invalid settings) has its
/// jerk drawn as 0.
///
/// ```
/// # use hydroservo_core::session::{PhaseAxes, phase::phase_point};
/// # use hydroservo_sim::{Mode, Plant, Sample};
/// let p = Plant::third(1000.0, 5e-4, 0.25).unwrap();
/// let s = Sample { t: 0.0, x: 1e-4, v: 2e-3, a: 3.0, xk: 8e-5, mode: Mode::Up, xa: 0.0 };
/// assert_eq!(phase_point(PhaseAxes::Paper, &s, Some(&p)), [1e-4, 2e-3, 3.0]);
/// assert_eq!(phase_point(PhaseAxes::Literal, &s, Some(&p)), [1e-4, 3.0, s.jerk(&p)]);
/// assert_eq!(phase_point(PhaseAxes::Literal, &s, None)[2], 0.0);
/// ```
pub fn phase_point(axes: PhaseAxes, s: &Sample, plant: Option<&Plant>) -> [f64; 3] {
    match axes {
        PhaseAxes::Paper => [s.x, s.v, s.a],
        PhaseAxes::Literal => [s.x, s.a, plant.map_or(0.0, |p| s.jerk(p))],
    }
}

/// Pitch of the true isometric view: the elevation of the direction (1, 1, 1), asin(1/√3).
pub fn isometric_pitch() -> f64 {
    (1.0 / 3.0f64.sqrt()).asin()
}

/// Yaw of the true isometric view (45°).
pub const ISOMETRIC_YAW: f64 = std::f64::consts::FRAC_PI_4;

/// Radians of rotation per pixel dragged.
pub const RADIANS_PER_PIXEL: f64 = 0.01;

/// Zoom limits (screen scale factor).
pub const ZOOM_RANGE: (f64, f64) = (0.2, 20.0);

/// A base plane of the phase space, to look at square on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Plane {
    /// The (x, ẋ) plane, seen from +ẍ: x to the right, ẋ up.
    XY,
    /// The (ẋ, ẍ) plane, seen from +x: ẋ to the right, ẍ up.
    YZ,
    /// The (x, ẍ) plane, seen from −ẋ: x to the right, ẍ up.
    XZ,
}

/// An orthographic axonometric camera: the view direction is given by its yaw about the ẍ
/// axis and its pitch (elevation) above the (x, ẋ) plane; the screen's right direction
/// stays horizontal, so that there is no gimbal flip at any pitch in [−90°, 90°].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Camera {
    /// Azimuth of the viewer (rad) about the ẍ axis, from the x axis.
    pub yaw: f64,
    /// Elevation of the viewer (rad), within [−π/2, π/2].
    pub pitch: f64,
    /// Screen scale factor (1 fits the unit cube).
    pub zoom: f64,
}

impl Default for Camera {
    /// The true isometric view.
    fn default() -> Self {
        Self::isometric()
    }
}

impl Camera {
    /// The true isometric view: equal foreshortening of the three axes.
    pub fn isometric() -> Self {
        Self {
            yaw: ISOMETRIC_YAW,
            pitch: isometric_pitch(),
            zoom: 1.0,
        }
    }

    /// Looking square on at a base plane (zoom kept).
    #[must_use]
    pub fn snapped(self, plane: Plane) -> Self {
        let (yaw, pitch) = match plane {
            Plane::XY => (-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2),
            Plane::YZ => (0.0, 0.0),
            Plane::XZ => (-std::f64::consts::FRAC_PI_2, 0.0),
        };
        Self { yaw, pitch, ..self }
    }

    /// The rotation from phase space to camera space: camera x is the screen's right,
    /// camera y its up, camera z points towards the viewer. Built with nalgebra as
    /// R = Rx(pitch − π/2)·Rz(−yaw − π/2).
    pub fn rotation(&self) -> Rotation3<f64> {
        let half_pi = std::f64::consts::FRAC_PI_2;
        Rotation3::from_axis_angle(&Vector3::x_axis(), self.pitch - half_pi)
            * Rotation3::from_axis_angle(&Vector3::z_axis(), -self.yaw - half_pi)
    }

    /// Screen position (right, up) of a point of the normalised phase space, scaled by
    /// the zoom.
    pub fn project(&self, p: [f64; 3]) -> [f64; 2] {
        let q = self.rotation() * Vector3::from(p);
        [q.x * self.zoom, q.y * self.zoom]
    }

    /// Distance towards the viewer (larger is nearer).
    pub fn depth(&self, p: [f64; 3]) -> f64 {
        (self.rotation() * Vector3::from(p)).z
    }

    /// Rotates by a pointer drag of (dx, dy) pixels: dragging right turns the scene to the
    /// right (yaw decreases), dragging down tilts it towards the viewer (pitch increases).
    /// Pitch is clamped to [−90°, 90°]; yaw wraps to (−π, π].
    #[must_use]
    pub fn dragged(self, dx: f64, dy: f64) -> Self {
        let pi = std::f64::consts::PI;
        if !(dx.is_finite() && dy.is_finite()) {
            return self;
        }
        let mut yaw = self.yaw - dx * RADIANS_PER_PIXEL;
        yaw = (yaw + pi).rem_euclid(2.0 * pi) - pi;
        let pitch = (self.pitch + dy * RADIANS_PER_PIXEL)
            .clamp(-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2);
        Self { yaw, pitch, ..self }
    }

    /// Zooms by `factor` (> 1 enlarges), within [`ZOOM_RANGE`].
    #[must_use]
    pub fn zoomed(self, factor: f64) -> Self {
        if !(factor.is_finite() && factor > 0.0) {
            return self;
        }
        Self {
            zoom: (self.zoom * factor).clamp(ZOOM_RANGE.0, ZOOM_RANGE.1),
            ..self
        }
    }
}

/// The data range of each axis, mapped onto [−1, 1].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Smallest value of each axis (SI).
    pub min: [f64; 3],
    /// Largest value of each axis (SI).
    pub max: [f64; 3],
}

impl Bounds {
    /// The smallest box holding all points; `None` for no finite point.
    pub fn of(points: impl IntoIterator<Item = [f64; 3]>) -> Option<Self> {
        let mut b: Option<Self> = None;
        for p in points {
            if !p.iter().all(|v| v.is_finite()) {
                continue;
            }
            let one = Self { min: p, max: p };
            b = Some(b.map_or(one, |e| e.union(one)));
        }
        b
    }

    /// The union of two boxes.
    #[must_use]
    pub fn union(self, other: Self) -> Self {
        let mut b = self;
        for k in 0..3 {
            b.min[k] = b.min[k].min(other.min[k]);
            b.max[k] = b.max[k].max(other.max[k]);
        }
        b
    }

    /// Half the extent of axis `k`, never zero (a flat axis gets a unit half-extent, or
    /// 1e-3 of its value).
    pub fn half_extent(&self, k: usize) -> f64 {
        let h = 0.5 * (self.max[k] - self.min[k]);
        if h > 0.0 {
            h
        } else {
            let v = self.max[k].abs();
            if v > 0.0 { 1e-3 * v } else { 1.0 }
        }
    }

    /// The centre of axis `k`.
    pub fn centre(&self, k: usize) -> f64 {
        0.5 * (self.max[k] + self.min[k])
    }

    /// A point of phase space (SI) in the normalised cube [−1, 1]³.
    pub fn normalise(&self, p: [f64; 3]) -> [f64; 3] {
        [0, 1, 2].map(|k| (p[k] - self.centre(k)) / self.half_extent(k))
    }

    /// The value (SI) of normalised coordinate `u` on axis `k`.
    pub fn value(&self, k: usize, u: f64) -> f64 {
        self.centre(k) + u * self.half_extent(k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    /// Contract: the isometric camera maps the three unit axes to screen directions of
    /// equal length, 120° apart, with the ẍ axis straight up.
    #[test]
    fn isometric_axes_are_equal_and_120_degrees_apart() {
        let cam = Camera::isometric();
        let axes = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]].map(|a| cam.project(a));
        let len = |v: [f64; 2]| v[0].hypot(v[1]);
        for a in axes {
            assert!(close(len(a), (2.0f64 / 3.0).sqrt()), "{a:?}");
        }
        for i in 0..3 {
            let (a, b) = (axes[i], axes[(i + 1) % 3]);
            let cos = (a[0] * b[0] + a[1] * b[1]) / (len(a) * len(b));
            assert!(close(cos, -0.5), "axes {i}, {}: cos = {cos}", (i + 1) % 3);
        }
        assert!(
            close(axes[2][0], 0.0) && axes[2][1] > 0.0,
            "ẍ up: {:?}",
            axes[2]
        );
        // The rotation is a proper rotation.
        let r = cam.rotation();
        assert!(close(r.matrix().determinant(), 1.0));
    }

    /// Contract: drags compose additively (while the pitch stays inside its range) and
    /// reset returns exactly to isometric.
    #[test]
    fn drags_compose_and_reset() {
        let cam = Camera::isometric();
        let a = cam.dragged(30.0, -10.0).dragged(-12.0, 25.0);
        let b = cam.dragged(18.0, 15.0);
        assert!(close(a.yaw, b.yaw) && close(a.pitch, b.pitch));
        assert!(close(
            cam.dragged(100.0, 0.0).yaw,
            cam.yaw - 100.0 * RADIANS_PER_PIXEL
        ));
        // Pitch stops at the pole instead of flipping over.
        let top = cam.dragged(0.0, 1e6);
        assert_eq!(top.pitch, std::f64::consts::FRAC_PI_2);
        let p = top.project([1.0, 0.0, 0.0]);
        assert!(p.iter().all(|v| v.is_finite()));
        assert_eq!(Camera::default(), Camera::isometric());
        assert_eq!(cam.dragged(f64::NAN, 1.0), cam);
    }

    /// Contract: each snapped view looks square on at its plane, with the named axes to the
    /// right and up and the third pointing at the viewer.
    #[test]
    fn snaps_look_square_on() {
        let cam = Camera::isometric();
        for (plane, right, up, towards) in [
            (Plane::XY, 0, 1, 2),
            (Plane::YZ, 1, 2, 0),
            (Plane::XZ, 0, 2, 1),
        ] {
            let c = cam.snapped(plane);
            let unit = |k: usize| {
                let mut v = [0.0; 3];
                v[k] = 1.0;
                v
            };
            let r = c.project(unit(right));
            let u = c.project(unit(up));
            let t = c.project(unit(towards));
            assert!(
                close(r[0], 1.0) && close(r[1], 0.0),
                "{plane:?} right {r:?}"
            );
            assert!(close(u[0], 0.0) && close(u[1], 1.0), "{plane:?} up {u:?}");
            assert!(
                close(t[0], 0.0) && close(t[1], 0.0),
                "{plane:?} depth {t:?}"
            );
        }
    }

    #[test]
    fn bounds_normalise_to_the_unit_cube() {
        let b = Bounds::of([[0.0, -2.0, 5.0], [4.0, 2.0, 5.0]]).expect("finite");
        assert_eq!(b.normalise([0.0, -2.0, 5.0]), [-1.0, -1.0, 0.0]);
        assert_eq!(b.normalise([4.0, 2.0, 5.0]), [1.0, 1.0, 0.0]);
        assert!(close(b.value(0, 0.5), 3.0));
        assert!(Bounds::of([[f64::NAN, 0.0, 0.0]]).is_none());
    }
}

//! What the sweep's measurements share: the median of runs and the
//! camera rays of a scene.

use glam::Vec3;

use glint::scene::Scene;
use glint::workload::primary_directions;

/// The median of `v` (the mean of the middle two for an even count).
pub fn median(v: &mut [f64]) -> f64 {
    assert!(!v.is_empty(), "median of nothing");
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The camera rays of a scene's image: one origin, every pixel centre's
/// direction (row by row), the camera's near and far.
#[derive(Debug, Clone)]
pub struct CameraRays {
    /// The eye.
    pub origin: Vec3,
    /// Through every pixel centre.
    pub directions: Vec<Vec3>,
    /// Nearest ray parameter.
    pub near: f32,
    /// Farthest ray parameter.
    pub far: f32,
}

impl CameraRays {
    /// The rays of `scene`'s camera at its image size.
    pub fn of(scene: &Scene) -> CameraRays {
        let s = scene.render.settings();
        let film = scene.camera.film(s.width, s.height);
        CameraRays {
            origin: scene.camera.position,
            directions: primary_directions(scene),
            near: film.near(),
            far: film.far(),
        }
    }
}

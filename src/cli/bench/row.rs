//! The figures of the sweep: one [`Row`] per mesh × backend, as the sweep
//! measures them and as the CSV holds them.

use glint::settings::Backend;
use glint::workload::MeshKind;

/// Medians of one backend's runs on one mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    /// BVH build (ray tracer) or set-up (rasterizer), ms.
    pub build_ms: f64,
    /// Everything after the build until the image is in memory, ms.
    pub render_ms: f64,
    /// Samples per second of render time, in millions: width·height·spp /
    /// render time (the ray tracer's camera rays, the rasterizer's pixel
    /// samples; README, "Throughput").
    pub msamples_per_s: f64,
    /// Ray tracer only: closest-hit rays per second, in millions, of the
    /// single-ray [`Bvh::closest`] on the same camera rays (trace only, no
    /// shading, all threads).
    pub trace_mrays_per_s: Option<f64>,
    /// Heap bytes of the BVH or the raster set-up.
    pub accel_bytes: usize,
    /// Heap bytes of the world-space geometry.
    pub geometry_bytes: usize,
}

impl Measured {
    /// Bytes of acceleration structure and geometry per triangle.
    pub fn bytes_per_triangle(&self, triangles: usize) -> f64 {
        (self.accel_bytes + self.geometry_bytes) as f64 / triangles.max(1) as f64
    }
}

/// One mesh × backend of the sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Smooth or irregular.
    pub kind: MeshKind,
    /// The generator and its arguments.
    pub mesh: String,
    /// Triangles of the mesh.
    pub triangles: usize,
    /// Which backend.
    pub backend: Backend,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Runs behind each median.
    pub repeats: u32,
    /// The figures, or why the backend could not render (e.g. the
    /// rasterizer is not there yet).
    pub result: Result<Measured, String>,
}

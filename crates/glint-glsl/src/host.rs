//! What the caller (a backend) provides to a running shader.
//!
//! All arrays are per lane (see [`crate::LANES`]); `mask` has bit `l` set for
//! each lane the shader wants an answer for. Lanes outside the mask may
//! hold anything and their outputs are ignored.

use crate::exec::LANES;

/// A per-lane array of f32.
pub type Lanes = [f32; LANES];

/// How the level of detail of a texture sample is chosen.
#[derive(Clone, Copy, Debug)]
pub enum Lod<'a> {
    /// `texture(s, uv)`: implicit. With the quad derivatives of (u, v)
    /// `[du_dx, dv_dx, du_dy, dv_dy]` when the batch has derivatives, else
    /// `None` (the ray tracer may use ray differentials, or level 0).
    Implicit(Option<[&'a Lanes; 4]>),
    /// `texture(s, uv, bias)`: implicit plus a bias.
    Bias(&'a Lanes, Option<[&'a Lanes; 4]>),
    /// `textureLod(s, uv, lod)`.
    Level(&'a Lanes),
    /// `textureGrad(s, uv, dPdx, dPdy)`: `[du_dx, dv_dx, du_dy, dv_dy]`.
    Gradient([&'a Lanes; 4]),
}

/// One batched `sampler2D` lookup.
#[derive(Clone, Copy, Debug)]
pub struct SampleRequest<'a> {
    /// The texture unit bound to the sampler uniform.
    pub unit: u32,
    pub mask: u64,
    pub u: &'a Lanes,
    pub v: &'a Lanes,
    pub lod: Lod<'a>,
}

/// One batched `texelFetch(s, ivec2(x, y), lod)`.
#[derive(Clone, Copy, Debug)]
pub struct FetchRequest<'a> {
    /// The texture unit bound to the sampler uniform.
    pub unit: u32,
    pub mask: u64,
    pub x: &'a [i32; LANES],
    pub y: &'a [i32; LANES],
    pub lod: &'a [i32; LANES],
}

/// Why a host cannot answer a call; the run stops with this message at
/// the call's position (`path:line:col: texelFetch: <message>`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct HostError(pub String);

/// Services a shader may call. A shader that samples nothing and calls no
/// glint built-in never calls the host. The texel and size queries have
/// default implementations that refuse (a host without them stays valid).
pub trait Host {
    /// rgba for each lane in `req.mask`, into `out[channel][lane]`.
    fn sample_texture(&mut self, req: &SampleRequest<'_>, out: &mut [Lanes; 4]);
    /// `glint_visibility(from_world, to_world)`: 1.0 where the segment is
    /// unblocked, 0.0 where something is in between.
    fn visibility(&mut self, mask: u64, from: [&Lanes; 3], to: [&Lanes; 3], out: &mut Lanes);
    /// `glint_visibility_dir(from_world, dir_world)`: 1.0 where the ray
    /// escapes, 0.0 where it hits something.
    fn visibility_dir(&mut self, mask: u64, from: [&Lanes; 3], dir: [&Lanes; 3], out: &mut Lanes);
    /// `texelFetch`: rgba of texel (x, y) of level `lod`, unfiltered, for
    /// each lane in `req.mask`. Coordinates outside the level are the
    /// host's choice (GL leaves them undefined; robust access gives 0).
    fn fetch_texel(
        &mut self,
        req: &FetchRequest<'_>,
        out: &mut [Lanes; 4],
    ) -> Result<(), HostError> {
        let _ = (req, out);
        Err(HostError("this backend does not provide texelFetch".into()))
    }
    /// `textureSize`: (width, height) of level `lod` of the texture on
    /// `unit`. Called once per distinct level among the executing lanes.
    fn texture_size(&mut self, unit: u32, lod: i32) -> Result<[i32; 2], HostError> {
        let _ = (unit, lod);
        Err(HostError(
            "this backend does not provide textureSize".into(),
        ))
    }
}

/// A host with no textures (every texture is one opaque black texel:
/// samples and fetches give (0, 0, 0, 1), sizes (1, 1)) and nothing in
/// the way (visibility is 1), for the vertex stage and for tests.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoHost;

impl Host for NoHost {
    fn sample_texture(&mut self, _req: &SampleRequest<'_>, out: &mut [Lanes; 4]) {
        *out = [[0.0; LANES], [0.0; LANES], [0.0; LANES], [1.0; LANES]];
    }
    fn visibility(&mut self, _mask: u64, _from: [&Lanes; 3], _to: [&Lanes; 3], out: &mut Lanes) {
        *out = [1.0; LANES];
    }
    fn visibility_dir(
        &mut self,
        _mask: u64,
        _from: [&Lanes; 3],
        _dir: [&Lanes; 3],
        out: &mut Lanes,
    ) {
        *out = [1.0; LANES];
    }
    fn fetch_texel(
        &mut self,
        _req: &FetchRequest<'_>,
        out: &mut [Lanes; 4],
    ) -> Result<(), HostError> {
        *out = [[0.0; LANES], [0.0; LANES], [0.0; LANES], [1.0; LANES]];
        Ok(())
    }
    fn texture_size(&mut self, _unit: u32, _lod: i32) -> Result<[i32; 2], HostError> {
        Ok([1, 1])
    }
}

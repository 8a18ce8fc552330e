//! The executor's texture host calls (`Sample`, `Fetch`, `TexSize`): the
//! operands gathered from the registers (layouts in `compile/texture.rs`),
//! one [`Host`] call for the executing lanes, the answer written back.

use crate::code::{Code, as_f32};
use crate::exec::{LANES, RunEnv, Trap, derivative};
use crate::host::{FetchRequest, Lanes, Lod, SampleRequest};

pub(crate) fn sample(
    regs: &mut [[u32; LANES]],
    code: &Code,
    args: usize,
    cur: u64,
    env: &mut RunEnv<'_>,
) {
    let e = &code.ext[args..args + 12];
    let mut out = [[0.0f32; LANES]; 4];
    if cur != 0 {
        let r = |i: usize| as_f32(&regs[e[i] as usize]);
        let (u, v) = (r(1), r(2));
        let derivs = env.quads.then(|| {
            let f =
                |x: &Lanes, y: bool| derivative(&x.map(f32::to_bits), y, true).map(f32::from_bits);
            [f(u, false), f(v, false), f(u, true), f(v, true)]
        });
        let d = derivs.as_ref().map(|d| [&d[0], &d[1], &d[2], &d[3]]);
        let lod = match e[3] {
            0 => Lod::Implicit(d),
            1 => Lod::Bias(r(4), d),
            2 => Lod::Level(r(4)),
            _ => Lod::Gradient([r(4), r(5), r(6), r(7)]),
        };
        let unit = env.units.get(e[0] as usize).copied().unwrap_or(0);
        let req = SampleRequest {
            unit,
            mask: cur,
            u,
            v,
            lod,
        };
        env.host.sample_texture(&req, &mut out);
    }
    for (ch, o) in out.iter().enumerate() {
        regs[e[8 + ch] as usize] = o.map(f32::to_bits);
    }
}

pub(crate) fn fetch(
    regs: &mut [[u32; LANES]],
    code: &Code,
    args: usize,
    cur: u64,
    env: &mut RunEnv<'_>,
) -> Result<(), Trap> {
    let e = &code.ext[args..args + 9];
    let mut out = [[0.0f32; LANES]; 4];
    if cur != 0 {
        let r = |i: usize| as_i32(&regs[e[i] as usize]);
        let req = FetchRequest {
            unit: env.units.get(e[0] as usize).copied().unwrap_or(0),
            mask: cur,
            x: r(1),
            y: r(2),
            lod: r(3),
        };
        env.host
            .fetch_texel(&req, &mut out)
            .map_err(|m| Trap::Host {
                site: e[8],
                what: "texelFetch",
                message: m.0,
            })?;
    }
    for (ch, o) in out.iter().enumerate() {
        regs[e[4 + ch] as usize] = o.map(f32::to_bits);
    }
    Ok(())
}

pub(crate) fn tex_size(
    regs: &mut [[u32; LANES]],
    code: &Code,
    args: usize,
    cur: u64,
    env: &mut RunEnv<'_>,
) -> Result<(), Trap> {
    let e = &code.ext[args..args + 5];
    let unit = env.units.get(e[0] as usize).copied().unwrap_or(0);
    let lod = regs[e[1] as usize];
    let (mut w, mut h) = ([0u32; LANES], [0u32; LANES]);
    let mut last: Option<(u32, [i32; 2])> = None;
    for l in 0..LANES {
        if cur >> l & 1 == 0 {
            continue;
        }
        let size = match last {
            Some((k, s)) if k == lod[l] => s,
            _ => {
                let s = env
                    .host
                    .texture_size(unit, lod[l] as i32)
                    .map_err(|m| Trap::Host {
                        site: e[4],
                        what: "textureSize",
                        message: m.0,
                    })?;
                last = Some((lod[l], s));
                s
            }
        };
        w[l] = size[0] as u32;
        h[l] = size[1] as u32;
    }
    regs[e[2] as usize] = w;
    regs[e[3] as usize] = h;
    Ok(())
}

/// Register words viewed as i32.
fn as_i32(r: &[u32; LANES]) -> &[i32; LANES] {
    // SAFETY: same size and alignment, and every bit pattern is a valid i32.
    unsafe { &*(r as *const [u32; LANES] as *const [i32; LANES]) }
}

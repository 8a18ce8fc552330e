//! The decoding path against meshoptimizer's own encoders (an independent
//! oracle: the encoder's input is the expected output, within the
//! precision the filter's bit count gives), and the stream-length bound
//! against the shortest streams the encoder writes.

use super::*;
use glam::Vec3;

fn compressed(mode: Mode, filter: Filter, stride: usize, count: usize) -> Compressed {
    Compressed {
        item: "test".into(),
        buffer: 0,
        offset: 0,
        length: 0,
        stride: stride as u64,
        count: count as u64,
        mode,
        filter,
    }
}

fn bytes_of<T: Copy>(v: &[T]) -> Vec<u8> {
    let n = std::mem::size_of_val(v);
    // SAFETY: plain integer/float arrays, read as bytes.
    unsafe { std::slice::from_raw_parts(v.as_ptr().cast::<u8>(), n) }.to_vec()
}

fn encode_v<T>(data: &[T], version: i32) -> Vec<u8> {
    meshopt::encode_vertex_buffer_level(data, 2, Some(version)).unwrap()
}

fn i8_at(b: &[u8], i: usize) -> f32 {
    (b[i] as i8 as f32 / 127.0).max(-1.0)
}

fn i16_at(b: &[u8], i: usize) -> f32 {
    (i16::from_le_bytes([b[i], b[i + 1]]) as f32 / 32767.0).max(-1.0)
}

/// Deterministic unit vectors spread over the sphere.
fn directions(n: usize) -> Vec<[f32; 4]> {
    (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f32 + 0.5) / n as f32;
            let r = (1.0 - z * z).sqrt();
            let a = i as f32 * 2.399_963;
            [
                r * a.cos(),
                r * a.sin(),
                z,
                if i % 2 == 0 { 1.0 } else { -1.0 },
            ]
        })
        .collect()
}

#[test]
fn attributes_round_trip_exactly_with_no_filter() {
    let data: Vec<[u32; 3]> = (0..1000u32).map(|i| [i, i * i, 7 - i]).collect();
    for version in [0, 1] {
        let src = encode_v(&data, version);
        let out = decode(&src, &compressed(Mode::Attributes, Filter::None, 12, 1000)).unwrap();
        assert_eq!(out.bytes(), bytes_of(&data), "v{version}");
    }
}

#[test]
fn octahedral_normals_decode_to_the_encoded_directions() {
    let dirs = directions(500);
    // 8-bit in stride 4: snorm8 xyz; 16-bit in stride 8: snorm16.
    let enc8 = meshopt::encode_filter_oct::<i8>(&dirs, 8);
    let src = encode_v(&enc8, 0);
    let out = decode(
        &src,
        &compressed(Mode::Attributes, Filter::Octahedral, 4, 500),
    )
    .unwrap();
    let b = out.bytes();
    let mut worst = 0.0f32;
    for (i, d) in dirs.iter().enumerate() {
        let v = Vec3::new(i8_at(b, 4 * i), i8_at(b, 4 * i + 1), i8_at(b, 4 * i + 2));
        worst = worst.max(v.normalize().angle_between(Vec3::new(d[0], d[1], d[2])));
    }
    // 8-bit octahedral: cells of 2/127 in the octahedron's unfolding, so
    // about a degree at worst.
    assert!(worst < 1.5f32.to_radians(), "{} deg", worst.to_degrees());

    let enc16 = meshopt::encode_filter_oct::<i16>(&dirs, 16);
    let src = encode_v(&enc16, 0);
    let out = decode(
        &src,
        &compressed(Mode::Attributes, Filter::Octahedral, 8, 500),
    )
    .unwrap();
    let b = out.bytes();
    for (i, d) in dirs.iter().enumerate() {
        let v = Vec3::new(i16_at(b, 8 * i), i16_at(b, 8 * i + 2), i16_at(b, 8 * i + 4));
        let err = v.normalize().angle_between(Vec3::new(d[0], d[1], d[2]));
        // 16-bit: cells of 2/32767, a few hundredths of a degree at worst.
        assert!(err < 0.05f32.to_radians(), "{i}: {} deg", err.to_degrees());
        // W (the tangent's handedness) is kept.
        assert_eq!(i16_at(b, 8 * i + 6).signum(), d[3]);
    }
}

#[test]
fn quaternions_decode_to_the_encoded_rotations() {
    let qs: Vec<[f32; 4]> = directions(200)
        .iter()
        .map(|d| {
            let q = glam::Quat::from_axis_angle(Vec3::new(d[0], d[1], d[2]), d[0] * 3.0);
            [q.x, q.y, q.z, q.w]
        })
        .collect();
    let enc = meshopt::encode_filter_quat(&qs, 12);
    let src = encode_v(&enc, 0);
    let out = decode(
        &src,
        &compressed(Mode::Attributes, Filter::Quaternion, 8, 200),
    )
    .unwrap();
    let b = out.bytes();
    for (i, q) in qs.iter().enumerate() {
        let got: Vec<f32> = (0..4).map(|k| i16_at(b, 8 * i + 2 * k)).collect();
        // q and -q are the same rotation.
        let dot: f32 = (0..4).map(|k| got[k] * q[k]).sum();
        assert!(dot.abs() > 1.0 - 1e-4, "{i}: {got:?} vs {q:?}");
    }
}

#[test]
fn exponential_floats_decode_within_the_mantissa() {
    let data: Vec<[f32; 3]> = (0..300)
        .map(|i| {
            let t = i as f32;
            [t * 0.37 - 50.0, (t * 0.1).sin() * 1e3, 1e-3 * t]
        })
        .collect();
    let enc = meshopt::encode_filter_exp(&data, 15, meshopt::EncodeExpMode::Separate);
    let src = encode_v(&enc, 0);
    let out = decode(
        &src,
        &compressed(Mode::Attributes, Filter::Exponential, 12, 300),
    )
    .unwrap();
    let b = out.bytes();
    for (i, v) in data.iter().enumerate() {
        for (k, &x) in v.iter().enumerate() {
            let at = 12 * i + 4 * k;
            let got = f32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]]);
            // 15-bit signed mantissa: relative error 2^-14.
            assert!(
                (got - x).abs() <= x.abs() * 2f32.powi(-14) + 1e-30,
                "{got} vs {x}"
            );
        }
    }
}

#[test]
fn colours_decode_to_the_encoded_rgba() {
    let data: Vec<[f32; 4]> = (0..256)
        .map(|i| {
            let t = i as f32 / 255.0;
            [t, 1.0 - t, (t * 7.0).fract(), 0.5 + 0.5 * t]
        })
        .collect();
    let enc = meshopt::encode_filter_color::<u8>(&data, 8);
    let src = encode_v(&enc, 1);
    let out = decode(&src, &compressed(Mode::Attributes, Filter::Color, 4, 256)).unwrap();
    let b = out.bytes();
    for (i, c) in data.iter().enumerate() {
        for k in 0..4 {
            let got = b[4 * i + k] as f32 / 255.0;
            // YCoCg with 8 bits (alpha with 7): a few steps of 1/255.
            assert!(
                (got - c[k]).abs() < 4.0 / 255.0,
                "{i}.{k}: {got} vs {}",
                c[k]
            );
        }
    }
}

#[test]
fn index_streams_round_trip() {
    let tris: Vec<u32> = (0..600u32).flat_map(|i| [i, i + 1, i + 2]).collect();
    let src = meshopt::encode_index_buffer(&tris, 602).unwrap();
    for stride in [2, 4] {
        let out = decode(
            &src,
            &compressed(Mode::Triangles, Filter::None, stride, tris.len()),
        )
        .unwrap();
        let b = out.bytes();
        let got: Vec<u32> = match stride {
            2 => b
                .chunks_exact(2)
                .map(|c| u16::from_le_bytes([c[0], c[1]]) as u32)
                .collect(),
            _ => b
                .chunks_exact(4)
                .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                .collect(),
        };
        // The codec may rotate a triangle's corners, never change it.
        for (g, t) in got.chunks_exact(3).zip(tris.chunks_exact(3)) {
            let rotations = [[t[0], t[1], t[2]], [t[1], t[2], t[0]], [t[2], t[0], t[1]]];
            assert!(rotations.contains(&[g[0], g[1], g[2]]), "{g:?} vs {t:?}");
        }
    }
    let seq: Vec<u32> = (0..500u32).map(|i| (i * 7919) % 1000).collect();
    let src = meshopt::encode_index_sequence(&seq, 1000).unwrap();
    let out = decode(&src, &compressed(Mode::Indices, Filter::None, 4, 500)).unwrap();
    assert_eq!(out.bytes(), bytes_of(&seq));
}

#[test]
fn truncated_streams_are_errors() {
    let data: Vec<[u16; 2]> = (0..300u16).map(|i| [i, 3 * i]).collect();
    let src = encode_v(&data, 0);
    for cut in [0, 1, src.len() / 2, src.len() - 1] {
        let r = decode(
            &src[..cut],
            &compressed(Mode::Attributes, Filter::None, 4, 300),
        );
        assert!(r.is_err(), "cut at {cut}");
    }
}

/// Encodes `count` elements of `stride` bytes at the best level.
fn encode_bytes(data: &[u8], count: usize, stride: usize, version: i32) -> Vec<u8> {
    // SAFETY: `data` holds count·stride bytes; `out` has the encoder's
    // worst-case bound.
    unsafe {
        let mut out = vec![0u8; meshopt::ffi::meshopt_encodeVertexBufferBound(count, stride)];
        let n = meshopt::ffi::meshopt_encodeVertexBufferLevel(
            out.as_mut_ptr(),
            out.len(),
            data.as_ptr().cast(),
            count,
            stride,
            3,
            version,
        );
        out.truncate(n);
        out
    }
}

#[test]
fn the_length_bound_admits_the_shortest_real_streams() {
    // All-zero data is the codec's best case: the encoder's output there
    // must still meet the bound (and random data is far above it).
    for stride in [4usize, 8, 12, 16, 32, 64, 128, 256] {
        for count in [0usize, 1, 15, 16, 17, 255, 256, 257, 1000, 4096] {
            let zeros = vec![0u8; stride * count];
            for version in [0, 1] {
                let src = encode_bytes(&zeros, count, stride, version);
                let least =
                    least_stream_bytes(Mode::Attributes, stride as u64, count as u64, Some(src[0]))
                        .unwrap();
                assert!(
                    least <= src.len() as u128,
                    "stride {stride}, count {count}, v{version}: bound {least} > {}",
                    src.len()
                );
                let got = decode(
                    &src,
                    &compressed(Mode::Attributes, Filter::None, stride, count),
                )
                .unwrap();
                assert!(got.bytes().iter().all(|&b| b == 0));
            }
        }
    }
    for n in [0usize, 3, 30, 3000] {
        let tris: Vec<u32> = (0..n as u32).map(|i| i % 3).collect();
        let src = meshopt::encode_index_buffer(&tris, 3).unwrap();
        assert!(
            least_stream_bytes(Mode::Triangles, 2, n as u64, None).unwrap() <= src.len() as u128
        );
        let seq = vec![0u32; n];
        let src = meshopt::encode_index_sequence(&seq, 1).unwrap();
        assert!(least_stream_bytes(Mode::Indices, 2, n as u64, None).unwrap() <= src.len() as u128);
    }
    // A header declaring 2^31 elements needs far more than a small stream.
    let least = least_stream_bytes(Mode::Attributes, 4, 1 << 31, Some(0xa0)).unwrap();
    assert!(least > 1 << 26, "{least}");
    assert_eq!(
        least_stream_bytes(Mode::Attributes, 4, 10, Some(0xa7)),
        None
    );
}

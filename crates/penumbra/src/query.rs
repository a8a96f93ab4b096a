//! Batch ray queries against a mesh, for pipelines and benchmarks (`penumbra trace`, the
//! Python `TriangleMesh.intersect`).
//!
//! Ray records are 8 little-endian f32: origin xyz, direction xyz, tmin, tmax. Hit records are
//! 16 bytes: t (f32, +inf on a miss), primitive index (i32, -1 on a miss), barycentrics u, v.

use crate::error::{Error, Result};
use crate::geometry::{BatchTraversal, Hit, MeshAccel, TriangleMesh};
use crate::math::{Ray, Vec3};
use rayon::prelude::*;

/// Bytes per ray record.
pub const RAY_BYTES: usize = 32;
/// Bytes per hit record.
pub const HIT_BYTES: usize = 16;

/// One query's answer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HitRecord {
    /// Hit distance in units of the ray direction; +inf on a miss.
    pub t: f32,
    /// Triangle index in file order; -1 on a miss.
    pub prim: i32,
    /// Barycentric coordinate of the second vertex.
    pub u: f32,
    /// Barycentric coordinate of the third vertex.
    pub v: f32,
}

impl HitRecord {
    /// The record of a miss.
    pub const MISS: HitRecord = HitRecord {
        t: f32::INFINITY,
        prim: -1,
        u: 0.0,
        v: 0.0,
    };

    fn from_hit(h: Option<Hit>) -> Self {
        h.map_or(Self::MISS, |h| HitRecord {
            t: h.t,
            prim: h.prim as i32,
            u: h.u,
            v: h.v,
        })
    }
}

/// Decodes ray records; `name` labels errors.
pub fn decode_rays(name: &str, bytes: &[u8]) -> Result<Vec<Ray>> {
    if !bytes.len().is_multiple_of(RAY_BYTES) {
        return Err(Error::Unsupported(format!(
            "{name}: {} bytes is not a whole number of {RAY_BYTES}-byte ray records",
            bytes.len()
        )));
    }
    let f = |c: &[u8], i: usize| {
        f32::from_le_bytes([c[4 * i], c[4 * i + 1], c[4 * i + 2], c[4 * i + 3]])
    };
    bytes
        .chunks_exact(RAY_BYTES)
        .enumerate()
        .map(|(k, c)| {
            let ray = Ray {
                origin: Vec3::new(f(c, 0), f(c, 1), f(c, 2)),
                dir: Vec3::new(f(c, 3), f(c, 4), f(c, 5)),
                t_min: f(c, 6),
                t_max: f(c, 7),
                time: 0.0,
            };
            if !(ray.origin.is_finite() && ray.dir.is_finite())
                || ray.t_min.is_nan()
                || ray.t_max.is_nan()
            {
                return Err(Error::Unsupported(format!(
                    "{name}: ray {k} has a NaN or infinite component"
                )));
            }
            Ok(ray)
        })
        .collect()
}

/// Encodes hit records.
pub fn encode_hits(hits: &[HitRecord]) -> Vec<u8> {
    let mut out = Vec::with_capacity(hits.len() * HIT_BYTES);
    for h in hits {
        out.extend_from_slice(&h.t.to_le_bytes());
        out.extend_from_slice(&h.prim.to_le_bytes());
        out.extend_from_slice(&h.u.to_le_bytes());
        out.extend_from_slice(&h.v.to_le_bytes());
    }
    out
}

/// Rays per parallel work item: large enough to amortise scheduling, small enough to balance.
const CHUNK: usize = 4096;

/// Nearest hits of `rays`, in parallel on the current rayon pool, each chunk walked as `mode`
/// says.
pub fn intersect_all(
    mesh: &TriangleMesh,
    accel: &MeshAccel,
    rays: &[Ray],
    mode: BatchTraversal,
    out: &mut [HitRecord],
) {
    out.par_chunks_mut(CHUNK)
        .zip(rays.par_chunks(CHUNK))
        .for_each(|(o, r)| {
            accel.intersect_batch(mesh, r, mode, &mut |i, h| o[i] = HitRecord::from_hit(h));
        });
}

/// Occlusion of `rays`, in parallel on the current rayon pool, each chunk walked as `mode` says.
pub fn occluded_all(
    mesh: &TriangleMesh,
    accel: &MeshAccel,
    rays: &[Ray],
    mode: BatchTraversal,
    out: &mut [bool],
) {
    out.par_chunks_mut(CHUNK)
        .zip(rays.par_chunks(CHUNK))
        .for_each(|(o, r)| {
            accel.occluded_batch(mesh, r, mode, &mut |i, b| o[i] = b);
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_round_trip_and_bad_sizes_fail() {
        let mut bytes = Vec::new();
        for v in [1.0f32, 2.0, 3.0, 0.0, 0.0, -1.0, 0.0, f32::INFINITY] {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        let rays = decode_rays("r", &bytes).unwrap();
        assert_eq!(rays[0].origin, Vec3::new(1.0, 2.0, 3.0));
        assert_eq!(rays[0].t_max, f32::INFINITY);
        assert!(decode_rays("r", &bytes[..31]).is_err());
        let mut nan = bytes.clone();
        nan[0..4].copy_from_slice(&f32::NAN.to_le_bytes());
        assert!(decode_rays("r", &nan)
            .unwrap_err()
            .to_string()
            .contains("ray 0"));
        let enc = encode_hits(&[HitRecord::MISS]);
        assert_eq!(enc.len(), 16);
        assert_eq!(i32::from_le_bytes(enc[4..8].try_into().unwrap()), -1);
    }
}

//! The records of cylinders, cones, boxes and disks (`kernels/shapes.wgsl`): the affine map
//! from the world to the shape's canonical space (the object's transform inverted, then the
//! shape's own placement and size divided out) and the one parameter a kind needs beside it.

use crate::error::{GpuError, Result};
use crate::layout::{prim_kind, GpuPrim, NONE};
use glam::{Mat4, Vec3, Vec4};
use penumbra::geometry::{Geom, Primitive};
use std::f32::consts::TAU;

/// The record of `p` with `material` and `emitter` (or [`NONE`]).
pub fn shape_prim(p: &Primitive, material: u32, emitter: u32) -> Result<GpuPrim> {
    let (kind, local, parameter) = match p.geom {
        Geom::Cylinder(c) => {
            let local = Mat4::from_scale(Vec3::new(1.0 / c.radius, 1.0 / c.height, 1.0 / c.radius))
                * Mat4::from_translation(-c.base);
            match c.open {
                true => (prim_kind::TUBE, local, c.phi_max.to_bits()),
                false => (prim_kind::CYLINDER, local, NONE),
            }
        }
        Geom::Cone(c) => {
            let local = Mat4::from_scale(Vec3::new(1.0 / c.radius, 1.0 / c.height, 1.0 / c.radius))
                * Mat4::from_translation(-c.base);
            let kind = match c.open {
                true => prim_kind::OPEN_CONE,
                false => prim_kind::CONE,
            };
            (kind, local, NONE)
        }
        Geom::Cuboid(b) => {
            let local = Mat4::from_scale((b.max - b.min).recip()) * Mat4::from_translation(-b.min);
            (prim_kind::BOX, local, NONE)
        }
        Geom::Disk(d) => {
            // Rows: the tangent, the bitangent and the normal over the radius, about the
            // centre, so that the azimuth is measured as disk.rs measures it.
            let r = 1.0 / d.radius;
            let rows = Mat4::from_cols(
                (d.tangent * r).extend(0.0),
                (d.bitangent * r).extend(0.0),
                (d.normal * r).extend(0.0),
                Vec4::W,
            )
            .transpose();
            let local = rows * Mat4::from_translation(-d.center);
            match (d.inner_radius > 0.0, d.phi_max < TAU) {
                (true, true) => {
                    return Err(GpuError::Unsupported(
                        "disks with both a hole and a cut in azimuth (pbrt's innerradius with \
                         phimax)"
                            .into(),
                    ))
                }
                (_, true) => (prim_kind::DISK_SECTOR, local, d.phi_max.to_bits()),
                _ => (prim_kind::DISK, local, (d.inner_radius * r).to_bits()),
            }
        }
        Geom::PartialSphere(_) => {
            return Err(GpuError::Unsupported(
                "partial spheres (pbrt's zmin, zmax, phimax)".into(),
            ))
        }
    };
    let to_local = local * p.to_world.inverse().matrix();
    let row = |i: usize| to_local.row(i).to_array();
    Ok(GpuPrim {
        rows: [row(0), row(1), row(2)],
        kind,
        material,
        emitter,
        normals: parameter,
    })
}

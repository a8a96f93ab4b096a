//! Meshes placed once and standing still are moved into world space when the scene is built
//! and joined with the scene file's own triangles. The static world then sits in one
//! structure, which is what the wavefront's batch walk and the path tracer's lanes work on:
//! an instance of its own would be traced ray by ray through the top level, in its own frame,
//! and its hits would take the scalar vertex. A mesh placed more than once stays an instance
//! (stored once: the memory instancing exists for), and so does everything that moves.

use super::object::{Object, Shape};
use crate::geometry::TriangleMesh;
use crate::math::{Transform, Vec4};

/// The builder's shared meshes: triangles, per-triangle materials (`u32::MAX`: the
/// instance's), name.
pub(super) type BuilderMesh = (TriangleMesh, Vec<u32>, String);

/// Moves every mesh that exactly one static object places into `loose` (the world-space
/// triangles, with their materials in `loose_material`), removes those objects and meshes,
/// and renumbers the meshes the other objects place. Objects name builder meshes from 1
/// (index 0 is the loose mesh at build time). Returns how many placements were merged.
pub(super) fn merge_single_placements(
    loose: &mut TriangleMesh,
    loose_material: &mut Vec<u32>,
    meshes: &mut Vec<BuilderMesh>,
    objects: &mut Vec<Object>,
) -> usize {
    let mut uses = vec![0u32; meshes.len()];
    for o in objects.iter() {
        if let Shape::Mesh { mesh, .. } = o.shape {
            uses[mesh as usize - 1] += 1;
        }
    }
    let merged = |o: &Object| match o.shape {
        Shape::Mesh { mesh, .. } => o.motion == Object::STATIC && uses[mesh as usize - 1] == 1,
        _ => false,
    };
    let mut gone = vec![false; meshes.len()];
    let mut count = 0;
    for o in objects.iter().filter(|o| merged(o)) {
        let Shape::Mesh { mesh, to_world } = o.shape else {
            unreachable!("merged objects are meshes")
        };
        let (m, tm, _) = &meshes[mesh as usize - 1];
        append(loose, loose_material, m, tm, to_world, o.material);
        gone[mesh as usize - 1] = true;
        count += 1;
    }
    objects.retain(|o| !merged(o));
    // New numbers of the meshes that stay (from 1, as the objects name them).
    let mut renumber = vec![u32::MAX; meshes.len()];
    let mut next = 1;
    for (i, &g) in gone.iter().enumerate() {
        if !g {
            renumber[i] = next;
            next += 1;
        }
    }
    for o in objects.iter_mut() {
        if let Shape::Mesh { mesh, .. } = &mut o.shape {
            *mesh = renumber[*mesh as usize - 1];
        }
    }
    let mut i = 0;
    meshes.retain(|_| {
        i += 1;
        !gone[i - 1]
    });
    count
}

/// Appends `mesh` under `to_world` to `loose`. A mirroring transform swaps each triangle's
/// last two corners, so that the world-space winding (which decides the emitting side and a
/// dielectric's inside) is the one the object's normal, transformed, gives.
fn append(
    loose: &mut TriangleMesh,
    loose_material: &mut Vec<u32>,
    mesh: &TriangleMesh,
    triangle_material: &[u32],
    to_world: Option<Transform>,
    material: u32,
) {
    let mirrored = to_world.is_some_and(|t| t.matrix().determinant() < 0.0);
    let corners = |[a, b, c]: [u32; 3], base: u32| {
        let (a, b, c) = if mirrored { (a, c, b) } else { (a, b, c) };
        [a, b, c].map(|i| if i == u32::MAX { i } else { i + base })
    };
    let base = loose.positions.len() as u32;
    loose.positions.extend(
        mesh.positions
            .iter()
            .map(|&p| to_world.map_or(p, |t| t.point(p))),
    );
    let first = loose.indices.len();
    loose
        .indices
        .extend(mesh.indices.iter().map(|&t| corners(t, base)));
    // Normals go by the inverse transpose, unnormalised: interpolation is linear in them, so
    // the shading normal is the one the instance gave.
    append_attribute(
        (&mut loose.normals, &mut loose.normal_indices),
        (&mesh.normals, &mesh.normal_indices),
        (first, loose.indices.len()),
        |n| to_world.map_or(n, |t| t.normal(n)),
        corners,
    );
    append_attribute(
        (&mut loose.uvs, &mut loose.uv_indices),
        (&mesh.uvs, &mesh.uv_indices),
        (first, loose.indices.len()),
        |uv| uv,
        corners,
    );
    append_attribute(
        (&mut loose.uvs1, &mut loose.uv1_indices),
        (&mesh.uvs1, &mesh.uv1_indices),
        (first, loose.indices.len()),
        |uv| uv,
        corners,
    );
    append_attribute(
        (&mut loose.colors, &mut loose.color_indices),
        (&mesh.colors, &mesh.color_indices),
        (first, loose.indices.len()),
        |c| c,
        corners,
    );
    append_attribute(
        (&mut loose.tangents, &mut loose.tangent_indices),
        (&mesh.tangents, &mesh.tangent_indices),
        (first, loose.indices.len()),
        |t| to_world.map_or(t, |m| world_tangent(&m, t)),
        corners,
    );
    loose_material.extend(
        (0..mesh.indices.len()).map(|t| match triangle_material.get(t) {
            Some(&m) if m != u32::MAX => m,
            _ => material,
        }),
    );
}

/// A tangent (xyz, bitangent sign w) under `to_world`: the vector transformed, the sign
/// flipped by a mirroring transform, so that `w * (n x t)` with the transformed normal still
/// points along +v (exactly under similarity transforms).
pub(super) fn world_tangent(to_world: &Transform, t: Vec4) -> Vec4 {
    let sign = if to_world.matrix().determinant() < 0.0 {
        -1.0
    } else {
        1.0
    };
    to_world.vector(t.truncate()).extend(t.w * sign)
}

/// Appends a per-corner attribute (normals, texture coordinates, colours, tangents) of triangles numbered from
/// `first..end` in the loose mesh; triangles of either side without it get the `u32::MAX`
/// marker.
fn append_attribute<T: Copy>(
    (values, indices): (&mut Vec<T>, &mut Vec<[u32; 3]>),
    (mesh_values, mesh_indices): (&[T], &[[u32; 3]]),
    (first, end): (usize, usize),
    map: impl Fn(T) -> T,
    corners: impl Fn([u32; 3], u32) -> [u32; 3],
) {
    if mesh_indices.is_empty() && indices.is_empty() {
        return;
    }
    indices.resize(first, [u32::MAX; 3]);
    let base = values.len() as u32;
    values.extend(mesh_values.iter().map(|&v| map(v)));
    match mesh_indices.is_empty() {
        true => indices.resize(end, [u32::MAX; 3]),
        false => indices.extend(mesh_indices.iter().map(|&t| corners(t, base))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3;
    use glam::DMat4;

    fn tri_mesh(normals: bool) -> TriangleMesh {
        let mut m = TriangleMesh::new(
            vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z],
            vec![[0, 1, 2], [0, 2, 3]],
        )
        .unwrap();
        if normals {
            m.normals = vec![Vec3::Z, Vec3::X];
            m.normal_indices = vec![[0, 0, 1], [u32::MAX; 3]];
        }
        m
    }

    fn placed(mesh: u32, t: Option<Transform>, material: u32, motion: u32) -> Object {
        Object {
            shape: Shape::Mesh { mesh, to_world: t },
            material,
            motion,
        }
    }

    #[test]
    fn single_static_placements_merge_and_the_rest_renumber() {
        let mut loose =
            TriangleMesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![[0, 1, 2]]).unwrap();
        let mut loose_material = vec![7];
        let mut meshes = vec![
            (tri_mesh(false), vec![u32::MAX, 3], "once".to_string()),
            (tri_mesh(false), vec![], "twice".to_string()),
            (tri_mesh(true), vec![], "moving".to_string()),
            (tri_mesh(true), vec![], "once too".to_string()),
        ];
        let shift =
            Transform::from_matrix(DMat4::from_translation(glam::DVec3::new(0.0, 0.0, 5.0)));
        let mut objects = vec![
            placed(1, shift, 2, Object::STATIC),
            placed(2, None, 0, Object::STATIC),
            placed(3, None, 0, 0),
            placed(2, shift, 1, Object::STATIC),
            placed(4, None, 4, Object::STATIC),
        ];
        let n = merge_single_placements(&mut loose, &mut loose_material, &mut meshes, &mut objects);
        assert_eq!(n, 2);
        let names: Vec<_> = meshes.iter().map(|m| m.2.as_str()).collect();
        assert_eq!(names, ["twice", "moving"]);
        let placed_meshes: Vec<_> = objects
            .iter()
            .map(|o| match o.shape {
                Shape::Mesh { mesh, .. } => mesh,
                _ => unreachable!(),
            })
            .collect();
        assert_eq!(placed_meshes, [1, 2, 1]);
        assert_eq!(loose.indices.len(), 5);
        assert_eq!(loose.positions.len(), 3 + 4 + 4);
        // The first mesh moved by its transform; its own material wins where it has one.
        assert_eq!(loose.positions[3], Vec3::new(0.0, 0.0, 5.0));
        assert_eq!(loose.indices[1], [3, 4, 5]);
        assert_eq!(loose_material, [7, 2, 3, 4, 4]);
        // Normals: the loose and first meshes' triangles are flat, the last one's kept.
        assert_eq!(loose.normal_indices.len(), 5);
        assert_eq!(&loose.normal_indices[..3], &[[u32::MAX; 3]; 3]);
        assert_eq!(loose.normal_indices[3], [0, 0, 1]);
        assert_eq!(loose.normal_indices[4], [u32::MAX; 3]);
        assert_eq!(loose.normals, [Vec3::Z, Vec3::X]);
    }

    #[test]
    fn a_mirror_keeps_the_transformed_normal_as_the_front() {
        let mirror = Transform::from_matrix(DMat4::from_scale(glam::DVec3::new(-1.0, 2.0, 1.0)));
        let mesh = tri_mesh(true);
        let (mut loose, mut mats) = (TriangleMesh::default(), Vec::new());
        append(&mut loose, &mut mats, &mesh, &[], mirror, 0);
        let t = mirror.unwrap();
        for (k, orig) in mesh.indices.iter().enumerate() {
            let p = orig.map(|i| mesh.positions[i as usize]);
            let object_n = (p[1] - p[0]).cross(p[2] - p[0]);
            let q = loose.indices[k].map(|i| loose.positions[i as usize]);
            let world_n = (q[1] - q[0]).cross(q[2] - q[0]);
            assert!(world_n.dot(t.normal(object_n)) > 0.0, "triangle {k}");
        }
        // The shading normal at a corner is that corner's normal, transformed.
        let ns = loose.shading_normal(0, 1.0, 0.0).unwrap();
        let want = t
            .normal(mesh.shading_normal(0, 0.0, 1.0).unwrap())
            .normalize();
        assert!((ns - want).length() < 1e-6, "{ns} against {want}");
    }
}

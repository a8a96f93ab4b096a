//! glTF meshes as the builder's stored meshes: each mesh's triangle primitives (lists, strips
//! and fans) gathered in one [`TriangleMesh`] with a material per triangle, placed by every
//! node that names the mesh (the two-level structure's instances).

use super::accessors::{check, Kind};
use super::materials::MaterialInfo;
use super::{GltfError, Reading};
use crate::geometry::TriangleMesh;
use crate::math::{Vec2, Vec3, Vec4};
use crate::scene::SceneBuilder;
use gltf::mesh::Mode;

impl Reading<'_> {
    /// Adds glTF mesh `mesh` to the builder; returns its mesh index, or `None` when it has
    /// no triangles (only points or lines, or nothing).
    pub(super) fn mesh(
        &mut self,
        builder: &mut SceneBuilder,
        mesh: &gltf::Mesh,
        materials: &[MaterialInfo],
    ) -> Result<Option<u32>, GltfError> {
        let mut out = TriangleMesh::default();
        let mut triangle_material = Vec::new();
        for p in mesh.primitives() {
            let at = format!("meshes[{}].primitives[{}]", mesh.index(), p.index());
            let mut material = materials[p.material().index().unwrap_or(materials.len() - 1)];
            if p.get(&gltf::Semantic::Colors(0)).is_some() {
                material.id = vertex_colored(builder, material.id, material.uses_alpha);
            }
            if !self.primitive(&p, &material, &mut out, &at)? {
                continue;
            }
            triangle_material.resize(out.indices.len(), material.id);
        }
        if out.indices.is_empty() {
            return Ok(None);
        }
        let name = mesh
            .name()
            .map_or_else(|| format!("meshes[{}]", mesh.index()), str::to_string);
        Ok(Some(builder.mesh(out, triangle_material, &name)))
    }

    /// Appends primitive `p`'s triangles to `out`; `false` (with a warning) when it has none
    /// penumbra draws.
    fn primitive(
        &mut self,
        p: &gltf::Primitive,
        material: &MaterialInfo,
        out: &mut TriangleMesh,
        at: &str,
    ) -> Result<bool, GltfError> {
        match p.mode() {
            Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan => {}
            mode => {
                self.warn(format!("{at}: {mode:?} are not drawn (triangles only)"));
                return Ok(false);
            }
        }
        let Some(positions) = p.get(&gltf::Semantic::Positions) else {
            self.warn(format!("{at}: no POSITION attribute: skipped"));
            return Ok(false);
        };
        let buffers = self.buffers;
        check(
            &positions,
            Kind::Vec3,
            buffers,
            &format!("{at}.attributes.POSITION"),
        )?;
        let normals = p.get(&gltf::Semantic::Normals);
        if let Some(a) = &normals {
            check(a, Kind::Vec3, buffers, &format!("{at}.attributes.NORMAL"))?;
        }
        // The glTF sets the material's textures read, as the mesh's first and second.
        let mut sets = [None; 2];
        for (slot, set) in sets.iter_mut().zip(material.uv_sets.sets) {
            let Some(set) = set else { continue };
            match p.get(&gltf::Semantic::TexCoords(set)) {
                Some(a) => {
                    let at = format!("{at}.attributes.TEXCOORD_{set}");
                    check(&a, Kind::TexCoord, buffers, &at)?;
                    *slot = Some(set);
                }
                None => self.warn(format!(
                    "{at}: materials[{}] has textures on TEXCOORD_{set}, which the primitive \
                     lacks (glTF requires it): they are not drawn on its triangles",
                    material.index.unwrap_or_default()
                )),
            }
        }
        // Untextured materials keep TEXCOORD_0 where it is there, as before.
        let set = sets[0].unwrap_or(material.uv_sets.first());
        if sets[0].is_none() {
            if let Some(a) = p.get(&gltf::Semantic::TexCoords(set)) {
                check(
                    &a,
                    Kind::TexCoord,
                    buffers,
                    &format!("{at}.attributes.TEXCOORD_{set}"),
                )?;
            }
        }
        if let Some(a) = p.get(&gltf::Semantic::Tangents) {
            check(&a, Kind::Vec4, buffers, &format!("{at}.attributes.TANGENT"))?;
        }
        if let Some(a) = p.get(&gltf::Semantic::Colors(0)) {
            check(
                &a,
                Kind::Color,
                buffers,
                &format!("{at}.attributes.COLOR_0"),
            )?;
        }
        if let Some(a) = p.indices() {
            check(&a, Kind::Index, buffers, &format!("{at}.indices"))?;
        }
        let reader = p.reader(|b| Some(&buffers[b.index()][..]));
        let read = || GltfError::at(at, "an accessor could not be read".to_string());
        let points: Vec<Vec3> = reader
            .read_positions()
            .ok_or_else(read)?
            .map(Vec3::from)
            .collect();
        if let Some(i) = points.iter().position(|v| !v.is_finite()) {
            return Err(GltfError::at(
                &format!("{at}.attributes.POSITION"),
                format!("vertex {i} is not a finite point"),
            ));
        }
        let n = points.len();
        let indices: Vec<u32> = match reader.read_indices() {
            Some(i) => i.into_u32().collect(),
            None => (0..n as u32).collect(),
        };
        if let Some(&bad) = indices.iter().find(|&&i| i as usize >= n) {
            return Err(GltfError::at(
                &format!("{at}.indices"),
                format!("index {bad} is out of range for {n} vertices"),
            ));
        }
        let triangles = triangulate(p.mode(), &indices);
        if triangles.is_empty() {
            return Ok(false);
        }
        let base = out.positions.len() as u32;
        let first = out.indices.len();
        out.positions.extend_from_slice(&points);
        out.indices
            .extend(triangles.iter().map(|t| t.map(|i| i + base)));
        let finite = |v: &Vec<Vec4>| v.len() == n && v.iter().all(|v| v.is_finite());
        let normals: Option<Vec<Vec3>> =
            reader.read_normals().map(|it| it.map(Vec3::from).collect());
        if let Some(normals) = normals.filter(|v| v.len() == n && v.iter().all(|v| v.is_finite())) {
            append_corners(
                (&mut out.normals, &mut out.normal_indices),
                &normals,
                &triangles,
                first,
            );
        }
        let targets = [
            (Some(set), (&mut out.uvs, &mut out.uv_indices)),
            (sets[1], (&mut out.uvs1, &mut out.uv1_indices)),
        ];
        for (set, target) in targets {
            let Some(set) = set else { continue };
            let uvs: Option<Vec<Vec2>> = reader
                .read_tex_coords(set)
                .map(|t| t.into_f32().map(|[u, v]| Vec2::new(u, 1.0 - v)).collect());
            if let Some(uvs) = uvs.filter(|v| v.len() == n && v.iter().all(|v| v.is_finite())) {
                append_corners(target, &uvs, &triangles, first);
            }
        }
        let colors: Option<Vec<Vec4>> = reader
            .read_colors(0)
            .map(|c| c.into_rgba_f32().map(Vec4::from).collect());
        if let Some(colors) = colors.filter(finite) {
            append_corners(
                (&mut out.colors, &mut out.color_indices),
                &colors,
                &triangles,
                first,
            );
        }
        let tangents: Option<Vec<Vec4>> =
            reader.read_tangents().map(|t| t.map(Vec4::from).collect());
        if let Some(tangents) = tangents.filter(finite) {
            append_corners(
                (&mut out.tangents, &mut out.tangent_indices),
                &tangents,
                &triangles,
                first,
            );
        }
        // Triangles appended after others with an attribute get the marker of none.
        for indices in [
            &mut out.normal_indices,
            &mut out.uv_indices,
            &mut out.uv1_indices,
            &mut out.color_indices,
            &mut out.tangent_indices,
        ] {
            if !indices.is_empty() {
                indices.resize(out.indices.len(), [u32::MAX; 3]);
            }
        }
        Ok(true)
    }
}

/// Material `id` with its base colour multiplied by the vertex colours (`COLOR_0`), as
/// glTF's primitives that have them are drawn, and with `alpha` (a MASK or BLEND material)
/// its opacity by their alpha.
fn vertex_colored(builder: &mut SceneBuilder, id: u32, alpha: bool) -> u32 {
    let Some(&m) = builder.material_at(id) else {
        return id;
    };
    let mut m = m;
    m.maps.vertex_color = true;
    m.maps.vertex_alpha = alpha;
    builder.material(m)
}

/// Appends a primitive's per-vertex attribute `new` (one value per vertex that its
/// `triangles` index) to a mesh's `values` and per-corner `indices`; the mesh's triangles
/// before `first` that had none get the marker of none.
fn append_corners<T: Copy>(
    (values, indices): (&mut Vec<T>, &mut Vec<[u32; 3]>),
    new: &[T],
    triangles: &[[u32; 3]],
    first: usize,
) {
    let base = values.len() as u32;
    indices.resize(first, [u32::MAX; 3]);
    values.extend_from_slice(new);
    indices.extend(triangles.iter().map(|t| t.map(|i| i + base)));
}

/// The triangles of a primitive of `mode` over `indices` (the specification's orders for
/// strips and fans, which keep every triangle's winding).
fn triangulate(mode: Mode, indices: &[u32]) -> Vec<[u32; 3]> {
    match mode {
        Mode::TriangleStrip => (0..indices.len().saturating_sub(2))
            .map(|i| {
                let odd = i % 2;
                [indices[i], indices[i + 1 + odd], indices[i + 2 - odd]]
            })
            .collect(),
        Mode::TriangleFan => (1..indices.len().saturating_sub(1))
            .map(|i| [indices[i], indices[i + 1], indices[0]])
            .collect(),
        _ => indices
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_and_fans_keep_the_winding_of_their_first_triangle() {
        let strip = triangulate(Mode::TriangleStrip, &[0, 1, 2, 3, 4]);
        assert_eq!(strip, [[0, 1, 2], [1, 3, 2], [2, 3, 4]]);
        let fan = triangulate(Mode::TriangleFan, &[0, 1, 2, 3]);
        assert_eq!(fan, [[1, 2, 0], [2, 3, 0]]);
        assert_eq!(triangulate(Mode::Triangles, &[0, 1, 2, 3]), [[0, 1, 2]]);
        assert!(triangulate(Mode::TriangleStrip, &[0, 1]).is_empty());
        assert!(triangulate(Mode::TriangleFan, &[]).is_empty());
    }
}

//! The `mesh FILE` extension: an OBJ or PLY file placed under the current transform and
//! material. Each file is read once per scene however often it is placed (instancing). And
//! `gltf FILE [SCENE]`: a glTF file's default scene (or scene SCENE: meshes, materials,
//! lights) placed under the current transform. And `pbrt FILE`: a pbrt-v4 scene, which
//! replaces everything before it (camera, settings and contents; what the Python package
//! pickles a `.pbrt` file as).

use super::lexer::Line;
use super::ParserState;
use crate::error::{Error, Result};
use crate::format::{mesh, Warning};
use crate::geometry::TriangleMesh;

impl ParserState {
    pub(super) fn mesh_command(&mut self, l: &Line) -> Result<()> {
        let path = self.dir.join(l.args[0]);
        let to_world = self.current_transform(l)?;
        let material = self.material_id();
        let id = match self.mesh_cache.get(&path) {
            Some(&id) => id,
            None => {
                let id = self.load_mesh(l, &path)?;
                self.mesh_cache.insert(path, id);
                id
            }
        };
        self.sync_motion(l)?;
        self.builder
            .instance(id, &to_world, material)
            .map_err(|e| l.error(e.to_string()))
    }

    pub(super) fn gltf_command(&mut self, l: &Line) -> Result<()> {
        let path = self.dir.join(l.args[0]);
        self.current_transform(l)?;
        self.sync_motion(l)?;
        let bytes = crate::format::gltf::read_file(&path).map_err(|e| match e {
            Error::Read { source, .. } => l.error(format!(
                "cannot read glTF file {}: {source}",
                path.display()
            )),
            other => other,
        })?;
        let dir = path
            .parent()
            .map(std::path::Path::to_path_buf)
            .unwrap_or_default();
        let file = path.display().to_string();
        let key = path
            .canonicalize()
            .map_or_else(|_| file.clone(), |p| p.display().to_string());
        let source = crate::format::gltf::Source {
            file: &file,
            bytes: &bytes,
            dir: &dir,
            key: &key,
        };
        let root = self.top();
        self.builder.record_file(&path);
        let (_, warnings) = crate::format::gltf::read_into(&mut self.builder, &source, None, root)?;
        self.warnings.extend(warnings);
        // The glTF materials registered above may have changed the builder's last entry.
        self.material_id = None;
        Ok(())
    }

    pub(super) fn pbrt_command(&mut self, l: &Line) -> Result<()> {
        let path = self.dir.join(l.args[0]);
        let parsed = crate::format::pbrt::parse_file(&path).map_err(|e| match e {
            Error::Read { source, .. } => l.error(format!(
                "cannot read pbrt scene {}: {source}",
                path.display()
            )),
            other => other,
        })?;
        // The pbrt scene replaces the builder: the files read before it are the scene's still.
        let before = std::mem::replace(&mut self.builder, parsed.builder);
        self.builder.record_files(before.files_read());
        self.builder.record_file(&path);
        self.warnings.extend(parsed.warnings);
        self.material_id = None;
        self.size_line = Some(l.number);
        Ok(())
    }

    fn load_mesh(&mut self, l: &Line, path: &std::path::Path) -> Result<u32> {
        self.builder.record_file(path);
        let data = mesh::load(path).map_err(|e| match e {
            // A missing or unreadable file is reported at the scene line that names it.
            Error::Read { source, .. } => {
                l.error(format!("cannot read mesh {}: {source}", path.display()))
            }
            // An unknown extension: also reported at the scene line.
            Error::Unsupported(message) => l.error(message),
            other => other,
        })?;
        self.warnings.extend(data.warnings.iter().cloned());
        self.builder.record_files(&data.files);
        // MTL materials override what they set (`mtl_material.rs`); the rest (ambient, brdf,
        // roughness) comes from the state at first use.
        let base = self.material;
        let mut mtl = Vec::with_capacity(data.materials.len());
        for m in &data.materials {
            let mat = self.mtl_material(base, m)?;
            mtl.push(self.builder.material(mat));
        }
        // Material registration above may have changed the builder's last entry.
        self.material_id = None;
        let triangle_material: Vec<u32> = data
            .triangle_material
            .iter()
            .map(|&k| mtl.get(k as usize).copied().unwrap_or(u32::MAX))
            .collect();
        let degenerate = (0..data.triangles.len())
            .filter(|&i| {
                crate::geometry::Triangle {
                    p: data.triangle(i),
                }
                .is_degenerate()
            })
            .count();
        if degenerate > 0 {
            self.warnings.push(Warning {
                file: self.file.clone(),
                line: l.number,
                message: format!(
                    "{}: {degenerate} degenerate triangles (zero area) never hit",
                    path.display()
                ),
            });
        }
        let name = path.display().to_string();
        let mut tm = TriangleMesh::new(data.positions, data.triangles)
            .ok_or_else(|| l.error(format!("{name}: vertex index out of range")))?;
        tm.normals = data.normals;
        tm.normal_indices = data.triangle_normals;
        tm.uvs = data.uvs;
        tm.uv_indices = data.triangle_uvs;
        Ok(self.builder.mesh(tm, triangle_material, &name))
    }
}

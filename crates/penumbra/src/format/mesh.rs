//! The in-memory result of reading a mesh file ([`MeshData`]) and [`load`], which picks the
//! reader by file extension: `.obj` ([`super::obj`]) or `.ply` ([`super::ply`]).
//!
//! # Triangle numbering
//!
//! Every face of the file is kept, degenerate ones too, and triangles are numbered in file
//! order: a polygon `v0 v1 ... vn` becomes the fan `(v0, v1, v2), (v0, v2, v3), ...`, whose
//! triangles take the next consecutive indices. Tools that report a triangle index (a ray
//! query, a BVH statistic) rely on this, so a reader must never drop, reorder or merge faces.

use super::Warning;
use crate::error::{Error, Result};
use crate::math::{Aabb, Vec2, Vec3};
use std::path::Path;

/// A material read from a Wavefront MTL file; each value is `None` when the file did not set
/// it, so the consumer decides the defaults.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshMaterial {
    /// The `newmtl` / `usemtl` name; empty for the unnamed material of faces that come before
    /// the first `usemtl`.
    pub name: String,
    /// Diffuse reflectance `Kd`.
    pub diffuse: Option<Vec3>,
    /// Specular reflectance `Ks`.
    pub specular: Option<Vec3>,
    /// Specular exponent `Ns`.
    pub shininess: Option<f32>,
    /// Emitted radiance `Ke`.
    pub emission: Option<Vec3>,
    /// Opacity: `d`, or 1 - `Tr`.
    pub dissolve: Option<f32>,
    /// Transmission filter `Tf` (the tint of light passing through).
    pub transmission_filter: Option<Vec3>,
    /// Index of refraction `Ni`.
    pub ior: Option<f32>,
    /// Illumination model `illum` (0-10).
    pub illum: Option<u32>,
    /// PBR extension roughness `Pr`.
    pub roughness: Option<f32>,
    /// PBR extension metallic `Pm`.
    pub metallic: Option<f32>,
    /// Texture maps, by what they drive.
    pub maps: MeshMaps,
}

/// The texture maps of a [`MeshMaterial`]; `None` when the file names none (or names a file
/// that was not found: the reader has warned).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshMaps {
    /// `map_Kd`: diffuse colour (sRGB).
    pub diffuse: Option<MapRef>,
    /// `map_Ks`: specular colour (sRGB).
    pub specular: Option<MapRef>,
    /// `map_Ns`: specular exponent (linear, scaled to [0, 1]).
    pub shininess: Option<MapRef>,
    /// `map_Ke`: emission (sRGB).
    pub emission: Option<MapRef>,
    /// `map_d`: opacity (linear; its first channel, or its alpha where it has one).
    pub alpha: Option<MapRef>,
    /// `bump` / `map_Bump`: a height map (linear), `-bm` its multiplier.
    pub bump: Option<MapRef>,
    /// `norm`: a tangent-space normal map (linear).
    pub normal: Option<MapRef>,
    /// `map_Pr`: roughness (linear).
    pub roughness: Option<MapRef>,
    /// `map_Pm`: metallic (linear).
    pub metallic: Option<MapRef>,
}

/// A texture file named by a material, with its MTL options.
#[derive(Clone, Debug, PartialEq)]
pub struct MapRef {
    /// The image file, resolved relative to the MTL file (an existing file).
    pub path: std::path::PathBuf,
    /// `-s u v`: texture coordinates are multiplied by this ...
    pub scale: [f32; 2],
    /// `-o u v`: ... and then offset by this.
    pub offset: [f32; 2],
    /// `-clamp on`: clamp to the edge instead of repeating.
    pub clamp: bool,
    /// `-bm m`: the bump multiplier (bump maps only; 1 otherwise).
    pub bump_multiplier: f32,
    /// The MTL file that names the map, as given, for messages.
    pub file: String,
    /// The 1-based line of that file.
    pub line: usize,
}

/// A triangle mesh as read from a file, before it becomes scene geometry.
///
/// Triangles are in file order (see the [module documentation](self)). The per-triangle
/// vectors `triangle_normals`, `triangle_uvs` and `triangle_material` are each either empty or
/// exactly as long as `triangles`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshData {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Shading normals as given by the file (not normalised); may be empty.
    pub normals: Vec<Vec3>,
    /// Corner indices into `positions`, in file order.
    pub triangles: Vec<[u32; 3]>,
    /// Empty, or one entry per triangle: corner indices into `normals`. A triangle whose face
    /// gave no normals (in a file where other faces did) has `[NO_NORMAL; 3]`.
    pub triangle_normals: Vec<[u32; 3]>,
    /// Texture coordinates as given by the file (OBJ `vt`, PLY `u v`/`s t`/`texture_u
    /// texture_v`); (0, 0) is the image's bottom-left corner. May be empty.
    pub uvs: Vec<Vec2>,
    /// Empty, or one entry per triangle: corner indices into `uvs` (`[NO_UV; 3]` for a
    /// triangle without them in a file where others have them).
    pub triangle_uvs: Vec<[u32; 3]>,
    /// Empty, or one entry per triangle: an index into `materials`.
    pub triangle_material: Vec<u32>,
    /// Materials, in order of first mention (MTL definition or `usemtl`).
    pub materials: Vec<MeshMaterial>,
    /// Non-fatal problems, in file order.
    pub warnings: Vec<Warning>,
    /// The other files read for the mesh (an OBJ's material libraries).
    pub files: Vec<std::path::PathBuf>,
}

/// The `triangle_normals` entry of a triangle without shading normals.
pub const NO_NORMAL: u32 = u32::MAX;

/// The `triangle_uvs` entry of a triangle without texture coordinates.
pub const NO_UV: u32 = u32::MAX;

impl MeshData {
    /// Number of triangles.
    #[inline]
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// The box around all positions (referenced or not); [`Aabb::EMPTY`] without positions.
    pub fn bounds(&self) -> Aabb {
        self.positions.iter().fold(Aabb::EMPTY, |b, &p| b.grow(p))
    }

    /// The corner positions of triangle `i`.
    #[inline]
    pub fn triangle(&self, i: usize) -> [Vec3; 3] {
        self.triangles[i].map(|v| self.positions[v as usize])
    }

    /// The shading normals of triangle `i`, where the file gave them.
    pub fn triangle_normal(&self, i: usize) -> Option<[Vec3; 3]> {
        let n = self.triangle_normals.get(i)?;
        if n[0] == NO_NORMAL {
            return None;
        }
        Some(n.map(|k| self.normals[k as usize]))
    }

    /// The material of triangle `i`, where the file assigned one.
    pub fn material(&self, i: usize) -> Option<&MeshMaterial> {
        let m = *self.triangle_material.get(i)?;
        self.materials.get(m as usize)
    }

    /// Checks the invariants the readers guarantee (lengths of the per-triangle vectors, every
    /// index in range, finite positions and texture coordinates), for meshes built by hand; the
    /// message says what is wrong.
    pub fn validate(&self) -> std::result::Result<(), String> {
        let nt = self.triangles.len();
        for (what, len) in [
            ("triangle_normals", self.triangle_normals.len()),
            ("triangle_material", self.triangle_material.len()),
            ("triangle_uvs", self.triangle_uvs.len()),
        ] {
            if len != 0 && len != nt {
                return Err(format!("{what} has {len} entries for {nt} triangles"));
            }
        }
        if let Some(i) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(format!("position {i} is not finite"));
        }
        let np = self.positions.len();
        if let Some(i) = (self.triangles.iter()).position(|t| t.iter().any(|&v| v as usize >= np)) {
            return Err(format!("triangle {i} has a position index of {np} or more"));
        }
        let nn = self.normals.len();
        let bad_normal = |t: &[u32; 3]| *t != [NO_NORMAL; 3] && t.iter().any(|&v| v as usize >= nn);
        if let Some(i) = self.triangle_normals.iter().position(bad_normal) {
            return Err(format!("triangle {i} has a normal index of {nn} or more"));
        }
        if let Some(i) = self.uvs.iter().position(|t| !t.is_finite()) {
            return Err(format!("texture coordinate {i} is not finite"));
        }
        let nu = self.uvs.len();
        let bad_uv = |t: &[u32; 3]| *t != [NO_UV; 3] && t.iter().any(|&v| v as usize >= nu);
        if let Some(i) = self.triangle_uvs.iter().position(bad_uv) {
            return Err(format!(
                "triangle {i} has a texture coordinate index of {nu} or more"
            ));
        }
        let nm = self.materials.len();
        if let Some(i) = (self.triangle_material.iter()).position(|&m| m as usize >= nm) {
            return Err(format!("triangle {i} has a material index of {nm} or more"));
        }
        Ok(())
    }
}

/// Reads a mesh file, choosing the reader by extension (`.obj` or `.ply`, any case).
pub fn load(path: &Path) -> Result<MeshData> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    if ext.eq_ignore_ascii_case("obj") {
        super::obj::load(path)
    } else if ext.eq_ignore_ascii_case("ply") {
        super::ply::load(path)
    } else {
        Err(Error::Unsupported(format!(
            "{}: unknown mesh format (expected a .obj or .ply file)",
            path.display()
        )))
    }
}

/// Reads a whole file, naming it in the error.
pub(super) fn read_file(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|source| Error::Read {
        path: path.display().to_string(),
        source,
    })
}

/// An [`Error::Parse`] from its parts.
pub(super) fn parse_error(file: &str, line: usize, command: &str, message: String) -> Error {
    Error::Parse {
        file: file.to_string(),
        line,
        command: command.to_string(),
        message,
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use std::path::PathBuf;

    /// `../shared/models/<rel>` beside the repository, or `None` (a recorded skip) when absent.
    pub fn model(rel: &str) -> Option<PathBuf> {
        crate::test_support::shared_path(env!("CARGO_MANIFEST_DIR"), &format!("models/{rel}"))
    }

    /// Loads a real model and checks its counts, indices and bounds.
    pub fn check_model(rel: &str, vertices: usize, triangles: usize) -> Option<MeshData> {
        let path = model(rel)?;
        let start = std::time::Instant::now();
        let mesh = load(&path).unwrap_or_else(|e| panic!("{e}"));
        println!("{rel}: {:?}", start.elapsed());
        assert_eq!(mesh.positions.len(), vertices, "{rel} vertices");
        assert_eq!(mesh.triangle_count(), triangles, "{rel} triangles");
        mesh.validate().unwrap_or_else(|e| panic!("{rel}: {e}"));
        let b = mesh.bounds();
        assert!(
            !b.is_empty() && b.min.is_finite() && b.max.is_finite(),
            "{rel}: {b:?}"
        );
        Some(mesh)
    }

    #[test]
    fn dispatch_by_extension() {
        let err = load(Path::new("model.stl")).unwrap_err().to_string();
        assert_eq!(
            err,
            "model.stl: unknown mesh format (expected a .obj or .ply file)"
        );
        let err = load(Path::new("/nonexistent/model.OBJ")).unwrap_err();
        assert!(matches!(err, Error::Read { .. }), "{err}");
        let err = load(Path::new("/nonexistent/model.Ply")).unwrap_err();
        assert!(
            err.to_string()
                .starts_with("/nonexistent/model.Ply: cannot read"),
            "{err}"
        );
    }

    #[test]
    fn helpers_and_validation() {
        let mut m = MeshData {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::new(0.0, 2.0, -1.0)],
            normals: vec![Vec3::Z],
            triangles: vec![[0, 1, 2], [0, 0, 0]],
            triangle_normals: vec![[0, 0, 0], [NO_NORMAL; 3]],
            ..Default::default()
        };
        assert_eq!(m.triangle_count(), 2);
        assert_eq!(m.bounds().min, Vec3::new(0.0, 0.0, -1.0));
        assert_eq!(m.bounds().max, Vec3::new(1.0, 2.0, 0.0));
        assert_eq!(m.triangle(0)[1], Vec3::X);
        assert_eq!(m.triangle_normal(0), Some([Vec3::Z; 3]));
        assert_eq!(m.triangle_normal(1), None);
        assert_eq!(m.material(0), None);
        assert_eq!(m.validate(), Ok(()));
        m.triangles[1][2] = 3;
        assert_eq!(
            m.validate(),
            Err("triangle 1 has a position index of 3 or more".into())
        );
        m.triangles.pop();
        assert!(m
            .validate()
            .unwrap_err()
            .contains("2 entries for 1 triangles"));
        assert!(MeshData::default().bounds().is_empty());
    }

    #[test]
    fn mtl_values_and_errors() {
        let mut w = Vec::new();
        let text = "Kd 1 1 1\nnewmtl a\n  Kd 0.5 0.25 1 # comment\nKs 0.5\nNs 10\nKe 1 2 3\nillum 2\nmap_Kd x.png\n\
                    newmtl b c\nKd spectral x.spd\n";
        let m = crate::format::obj::parse_mtl("t.mtl", text, &mut w).unwrap();
        assert_eq!(m.len(), 2);
        let a = &m[0];
        assert_eq!(
            (a.name.as_str(), a.diffuse),
            ("a", Some(Vec3::new(0.5, 0.25, 1.0)))
        );
        assert_eq!(
            (a.specular, a.shininess),
            (Some(Vec3::splat(0.5)), Some(10.0))
        );
        assert_eq!(a.emission, Some(Vec3::new(1.0, 2.0, 3.0)));
        assert_eq!((m[1].name.as_str(), m[1].diffuse), ("b c", None));
        let w: Vec<String> = w.iter().map(|w| w.to_string()).collect();
        assert_eq!(
            w,
            [
                "t.mtl:1: warning: `Kd` before any `newmtl` ignored",
                "t.mtl:8: warning: texture `x.png` not looked up (MTL parsed from memory); \
                 the material's constant colour is used",
                "t.mtl:10: warning: `Kd spectral` colours not supported; ignored",
            ]
        );
        for (text, want) in [
            (
                "newmtl",
                "t.mtl:1: newmtl: expected 1 argument (name), got 0",
            ),
            (
                "newmtl a\nKd 1 1",
                "t.mtl:2: Kd: expected 3 arguments (r g b, or one grey value), got 2",
            ),
            (
                "newmtl a\nKe 1 x 1",
                "t.mtl:2: Ke: argument 2 `x` is not a number",
            ),
            (
                "newmtl a\nNs",
                "t.mtl:2: Ns: expected 1 argument (exponent), got 0",
            ),
        ] {
            assert_eq!(
                crate::format::obj::parse_mtl("t.mtl", text, &mut Vec::new())
                    .unwrap_err()
                    .to_string(),
                want
            );
        }
    }

    const SQUARE: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

    fn obj_text(text: &str) -> MeshData {
        crate::format::obj::parse("t.obj", text, None).unwrap()
    }

    #[test]
    fn materials_by_usemtl() {
        let m = obj_text(&format!("{SQUARE}f 1 2 3\nusemtl red\nf 1 2 3 4\nusemtl big one\nf 2 3 4\nusemtl red\nf 1 3 4\n"));
        let names: Vec<&str> = m.materials.iter().map(|m| m.name.as_str()).collect();
        assert_eq!(names, ["", "red", "big one"]);
        assert_eq!(m.triangle_material, [0, 1, 1, 2, 1]);
        assert_eq!(m.material(3).unwrap().name, "big one");
        let w: Vec<String> = m.warnings.iter().map(|w| w.to_string()).collect();
        assert_eq!(
            w,
            [
                "t.obj:6: warning: material `red` is not defined in any MTL file",
                "t.obj:8: warning: material `big one` is not defined in any MTL file",
            ]
        );
        let m = obj_text(&format!("mtllib a.mtl\nusemtl x\n{SQUARE}f 1 2 3\n"));
        assert_eq!(m.triangle_material, [0]);
        assert_eq!(
            m.warnings[0].to_string(),
            "t.obj:1: warning: material library `a.mtl` not read (OBJ parsed from memory)"
        );
        assert_eq!(
            m.warnings.len(),
            1,
            "no second warning for the material of that library"
        );
    }

    /// A scratch folder for files that name each other (OBJ, MTL and textures).
    pub fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("penumbra-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn mtllib_is_read_relative_to_the_obj_file() {
        let dir = scratch("mtllib");
        std::fs::create_dir_all(dir.join("m")).unwrap();
        let obj =
            "mtllib m/a.mtl gone.mtl\r\nmtllib m/bad.mtl\r\nv 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\n\
                   usemtl red\r\nf 1 2 3\r\nusemtl blue\r\nf 3 2 1\r\n";
        std::fs::write(dir.join("scene.OBJ"), obj).unwrap();
        std::fs::write(
            dir.join("m/a.mtl"),
            "newmtl red\nKd 1 0 0\nnewmtl red\nKd 0.5 0 0\n",
        )
        .unwrap();
        std::fs::write(dir.join("m/bad.mtl"), "newmtl blue\nKd 1 x 0\n").unwrap();
        let m = load(&dir.join("scene.OBJ")).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(m.triangle_material, [0, 1]);
        assert_eq!(
            m.materials[0].diffuse,
            Some(Vec3::new(0.5, 0.0, 0.0)),
            "last definition"
        );
        assert_eq!(
            (m.materials[1].name.as_str(), m.materials[1].diffuse),
            ("blue", None)
        );
        let d = dir.display();
        let w: Vec<String> = m.warnings.iter().map(|w| w.to_string()).collect();
        assert_eq!(w.len(), 3, "{w:?}");
        assert_eq!(
            w[0],
            format!("{d}/scene.OBJ:1: warning: material `red` defined again; the last one counts")
        );
        let missing =
            format!("{d}/scene.OBJ:1: warning: cannot read material library {d}/gone.mtl: ");
        assert!(w[1].starts_with(&missing), "{}", w[1]);
        assert_eq!(
            w[2],
            format!("{d}/scene.OBJ:2: warning: material library not used: {d}/m/bad.mtl:2: Kd: argument 2 `x` is not a number")
        );
    }

    #[test]
    fn real_models() {
        check_model("bunny/bunny.obj", 35_947, 69_451);
        if let Some(m) = check_model("dragon/dragon.obj", 22_998, 47_794) {
            // Every face is `v//vn`, the first one too.
            assert_eq!(m.triangle_normals.len(), 47_794);
            assert!(m.triangle_normals.iter().all(|t| t[0] != NO_NORMAL));
            assert!(m.warnings.is_empty(), "{:?}", m.warnings);
            assert!(m.uvs.is_empty() && m.triangle_uvs.is_empty());
        }
        check_model("armadillo/armadillo.ply", 172_974, 345_944);
        check_model("spot/spot_triangulated.obj", 2_930, 5_856);
        if let Some(m) = check_model("teapot/teapot.obj", 7_850, 15_704) {
            // Every face is `v/vt`; the library names `default.png`, which is there.
            assert_eq!(m.uvs.len(), 8_334);
            assert_eq!(m.triangle_uvs.len(), 15_704);
            assert!(m.triangle_uvs.iter().all(|t| !t.contains(&NO_UV)));
            let kd = m.materials[0].maps.diffuse.as_ref().expect("map_Kd");
            assert_eq!(kd.path.file_name().unwrap(), "default.png");
            assert!(m.warnings.is_empty(), "{:?}", m.warnings);
        }
        if let Some(m) = check_model("cornell-box/CornellBox-Original.obj", 72, 36) {
            assert_eq!(m.triangle_material.len(), 36);
            let light = m
                .materials
                .iter()
                .find(|m| m.name == "light")
                .expect("light");
            assert_eq!(light.emission, Some(Vec3::new(17.0, 12.0, 4.0)));
            let red = m
                .materials
                .iter()
                .find(|m| m.name == "leftWall")
                .expect("leftWall");
            assert_eq!(red.diffuse, Some(Vec3::new(0.63, 0.065, 0.05)));
            assert!(m.materials.iter().all(|m| m.diffuse.is_some()));
            assert!(m.warnings.is_empty(), "{:?}", m.warnings);
        }
    }

    /// Load times of the large models: `cargo test --release -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn large_models() {
        check_model("conference/conference.obj", 194_399, 331_179);
        check_model("armadillo/armadillo.ply", 172_974, 345_944);
        check_model("sponza/sponza.obj", 60_848, 66_450);
        check_model("sibenik/sibenik.obj", 40_981, 75_284);
        check_model("sports-car/sportsCar.obj", 163_590, 300_603);
    }
}

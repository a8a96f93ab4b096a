//! The seeds: the course scenes, slices of the shared meshes written as OBJ and PLY, and
//! built-in inputs that exercise every command.

use super::*;
use penumbra::format::mesh::NO_UV;

/// `../shared/<rel>` beside the repository, or `None` (a recorded skip) when absent: the seeds
/// it would give are left out.
fn shared(rel: &str) -> Option<PathBuf> {
    penumbra::test_support::shared_path(env!("CARGO_MANIFEST_DIR"), rel)
}

/// A small piece of a real mesh: `count` triangles from `start` with the vertices, normals,
/// texture coordinates and materials they use, renumbered.
pub(super) fn slice(mesh: &MeshData, start: usize, count: usize) -> MeshData {
    let n = mesh.triangle_count();
    let start = start.min(n.saturating_sub(count));
    let mut out = MeshData::default();
    let mut map = std::collections::HashMap::new();
    let mut nmap = std::collections::HashMap::new();
    let mut uvmap = std::collections::HashMap::new();
    for i in start..(start + count).min(n) {
        let t = mesh.triangles[i].map(|v| {
            *map.entry(v).or_insert_with(|| {
                out.positions.push(mesh.positions[v as usize]);
                out.positions.len() as u32 - 1
            })
        });
        out.triangles.push(t);
        if let Some(tn) = mesh.triangle_normals.get(i) {
            let tn = tn.map(|k| {
                if k == u32::MAX {
                    return k;
                }
                *nmap.entry(k).or_insert_with(|| {
                    out.normals.push(mesh.normals[k as usize]);
                    out.normals.len() as u32 - 1
                })
            });
            out.triangle_normals.push(tn);
        }
        if let Some(tuv) = mesh.triangle_uvs.get(i) {
            let tuv = tuv.map(|k| {
                if k == NO_UV {
                    return k;
                }
                *uvmap.entry(k).or_insert_with(|| {
                    out.uvs.push(mesh.uvs[k as usize]);
                    out.uvs.len() as u32 - 1
                })
            });
            out.triangle_uvs.push(tuv);
        }
        if let Some(&m) = mesh.triangle_material.get(i) {
            out.triangle_material.push(m);
        }
    }
    out.materials = mesh.materials.clone();
    out
}

/// OBJ text of a mesh, in one of a few styles: 0 `v` and `v//vn` corners; 1 negative indices
/// with texture coordinates (`-v/-vt`); 2 `v/vt/vn` and `v/vt`; 3 `v/vt` and `v` faces mixed,
/// and a quad. Texture coordinates are the mesh's where it has them, made up otherwise.
pub(super) fn write_obj(m: &MeshData, style: usize) -> Vec<u8> {
    use std::fmt::Write;
    let mut s = String::from("# slice\r\nmtllib slice.mtl\no slice\ng part one\ns 1\n");
    for p in &m.positions {
        writeln!(s, "v {} {} {}", p.x, p.y, p.z).unwrap();
    }
    for n in &m.normals {
        writeln!(s, "vn {} {} {}", n.x, n.y, n.z).unwrap();
    }
    let own_uvs = !m.triangle_uvs.is_empty();
    if style != 0 {
        if own_uvs {
            for t in &m.uvs {
                writeln!(s, "vt {} {}", t.x, t.y).unwrap();
            }
        } else {
            for i in 0..m.positions.len() {
                writeln!(s, "vt {} {} 0", (i % 7) as f32 / 7.0, 0.5).unwrap();
            }
        }
    }
    let nt = if own_uvs {
        m.uvs.len()
    } else {
        m.positions.len()
    } as i64;
    // The texture coordinate index (1-based) of corner `c` of triangle `i`, if it has one.
    let uv = |i: usize, c: usize| -> Option<i64> {
        if style == 0 || (style == 3 && i % 2 == 1) {
            return None;
        }
        match m.triangle_uvs.get(i) {
            Some(t) if t[c] == NO_UV => None,
            Some(t) => Some(t[c] as i64 + 1),
            None => Some(m.triangles[i][c] as i64 + 1),
        }
    };
    let np = m.positions.len() as i64;
    let mut material = u32::MAX;
    for (i, t) in m.triangles.iter().enumerate() {
        if let Some(&k) = m.triangle_material.get(i) {
            if k != material {
                material = k;
                let name = m.materials.get(k as usize).map_or("none", |m| &m.name);
                writeln!(s, "usemtl {name}").unwrap();
            }
        }
        let tn = m.triangle_normals.get(i).filter(|n| n[0] != u32::MAX);
        let corner = |c: usize| -> String {
            let v = t[c] as i64 + 1;
            match (style, uv(i, c), tn) {
                (1, Some(t), _) => format!("{}/{}", v - 1 - np, t - 1 - nt),
                (1, None, _) => format!("{}", v - 1 - np),
                (_, Some(t), Some(n)) if style == 2 => format!("{v}/{t}/{}", n[c] + 1),
                (_, Some(t), _) => format!("{v}/{t}"),
                (_, None, Some(n)) => format!("{v}//{}", n[c] + 1),
                _ => format!("{v}"),
            }
        };
        writeln!(s, "f {} {} {}", corner(0), corner(1), corner(2)).unwrap();
    }
    if style == 3 && np >= 4 {
        s.push_str("f 1 2 3 \\\n 4\nl 1 2\np 3\n");
    }
    s.into_bytes()
}

/// PLY file of a mesh in `encoding`, with one of a few layouts (texture coordinates, made up,
/// as `u v` floats in layout 0 and `texture_s texture_t` doubles in layout 1).
pub(super) fn write_ply(m: &MeshData, encoding: &str, layout: usize) -> Vec<u8> {
    let normals = layout == 1 && m.normals.len() == m.positions.len();
    let uv_names = [["u", "v"], ["texture_s", "texture_t"]]
        .get(layout)
        .copied();
    let mut h = format!("ply\nformat {encoding} 1.0\ncomment slice\n");
    if layout == 2 {
        h.push_str("element material 1\nproperty uchar r\nproperty list uchar float w\n");
    }
    h.push_str(&format!("element vertex {}\n", m.positions.len()));
    let coord = if layout == 1 { "double" } else { "float" };
    for c in ["x", "y", "z"] {
        h.push_str(&format!("property {coord} {c}\n"));
    }
    if normals {
        h.push_str("property float nx\nproperty float ny\nproperty float nz\n");
    }
    for name in uv_names.into_iter().flatten() {
        h.push_str(&format!("property {coord} {name}\n"));
    }
    h.push_str(&format!("element face {}\n", m.triangles.len()));
    let (count_ty, index_ty) = match layout {
        0 => {
            h.push_str("property uchar intensity\n");
            ("uchar", "int")
        }
        1 => ("uint8", "uint32"),
        _ => ("ushort", "uint"),
    };
    h.push_str(&format!(
        "property list {count_ty} {index_ty} vertex_indices\nend_header\n"
    ));
    let mut out = h.into_bytes();
    let big = encoding == "binary_big_endian";
    let ascii = encoding == "ascii";
    macro_rules! put {
        ($v:expr, $t:ty) => {{
            let v = $v as $t;
            if ascii {
                out.extend(format!("{v} ").bytes());
            } else if big {
                out.extend(v.to_be_bytes());
            } else {
                out.extend(v.to_le_bytes());
            }
        }};
    }
    if layout == 2 {
        put!(7, u8);
        put!(2, u8);
        put!(0.5, f32);
        put!(0.25, f32);
        if ascii {
            out.push(b'\n');
        }
    }
    for (i, p) in m.positions.iter().enumerate() {
        for c in [p.x, p.y, p.z] {
            if layout == 1 {
                put!(c, f64);
            } else {
                put!(c, f32);
            }
        }
        if normals {
            let n = m.normals[i];
            for c in [n.x, n.y, n.z] {
                put!(c, f32);
            }
        }
        if uv_names.is_some() {
            for c in [(i % 7) as f32 / 7.0, 0.5] {
                if layout == 1 {
                    put!(c, f64);
                } else {
                    put!(c, f32);
                }
            }
        }
        if ascii {
            out.push(b'\n');
        }
    }
    for t in &m.triangles {
        if layout == 0 {
            put!(200, u8);
        }
        match layout {
            0 | 1 => put!(3, u8),
            _ => put!(3, u16),
        }
        for &v in t {
            match layout {
                0 => put!(v, i32),
                _ => put!(v, u32),
            }
        }
        if ascii {
            out.push(b'\n');
        }
    }
    out
}

pub(super) struct Corpus {
    pub(super) scenes: Vec<Vec<u8>>,
    pub(super) obj: Vec<Vec<u8>>,
    pub(super) mtl: Vec<Vec<u8>>,
    pub(super) ply: Vec<Vec<u8>>,
    pub(super) gltf: Vec<Vec<u8>>,
    pub(super) pbrt: Vec<Vec<u8>>,
    /// Scratch folder with the small meshes the scene seeds name.
    pub(super) dir: PathBuf,
}

pub(super) const BUILTIN_SCENE: &str = "size 40 30\nmaxdepth 3\noutput out.png\n\
camera 0 0 5 0 0 0 0 1 0 45\nmaxverts 4\nmaxvertnorms 3\nvertex -1 -1 0\nvertex 1 -1 0\n\
vertex 1 1 0\nvertex -1 1 0\nvertexnormal 0 0 0 0 0 1\nvertexnormal 1 0 0 0 0 1\n\
vertexnormal 0 1 0 0 0 1\nambient .1 .2 .3\ndiffuse 1 0 0\nspecular 0.5 0.5 0.5\n\
shininess 20\nemission 0 0 0.1\nattenuation 1 0.5 0.25\npoint 1 2 3 1 1 1\n\
directional 0 0 1 .5 .5 .5\npushTransform\ntranslate 1 0 0\nrotate 0 0 1 90\nscale 2 2 2\n\
tri 0 1 2\ntri 0 2 3\ntrinormal 0 1 2\nsphere 0 0 0 1\npushTransform\nscale 1 2 1\n\
sphere 1 1 1 0.5\npopTransform\npopTransform\nintegrator raytracer\nspp 1\ngamma 2.2\n\
quadLight 0 1 0 1 0 0 0 0 1 1 1 1\nlightsamples 1\nlightstratify on\nbrdf phong\n\
roughness 0.3\nnexteventestimation off\nrussianroulette off\nimportancesampling cosine\n\
accel bvh\nlazybuild off\nshadowcache on\nadaptivedepth 0.01\n\
sampler sobol\nfilter mitchell 1.5\nlens 0.1 4\nshutter 0 1\nior 1.7\ntransmission 0.5 0.5 0.5\n\
emission 0 0 0\npushTransform\nmotionTranslate 1 0 0\nmotionRotate 0 1 0 30\nmotionScale 1 2 1\nsphere 0 0 0 1\n\
popTransform\ntransmission 0 0 0\n\
pushTransform\nscale 0.5 0.5 0.5\nmesh slice.obj\ntranslate 2 0 0\nmesh slice.ply\n\
popTransform\nmesh slice.obj\n\
texture t x.png srgb clamp\ncheckerboard c 1 1 1 0 0 0 4 4\ndiffusemap t\nroughnessmap c g\n\
alphamap t 0.5\nbumpmap c 2\nnormalmap t\nbrdf pbr\nmetallic 0.5\nvertextex 0 0 0 0 0\n\
vertextex 1 0 0 1 0\nvertextex 0 1 0 0 1\ntritex 0 1 2\ndiffusemap none\nalphamap t blend\n\
sphere 0 0 2 0.5\nbrdf phong\nmipmap off\nenvcolor 0.1 0.2 0.3\nenvvisible off\n\
cylinder 0 0 0 1 2\ncone 1 0 0 0.5 1 open\nbox -1 -1 -1 1 1 1\npushTransform\nscale 2 1 1\n\
cylinder 0 0 0 1 2 open\ncone 1 0 0 0.5 1\nemission 1 1 1\ndisk 0 2 0 0 -1 0 0.5\npolygon 0 1 2 3\n\
popTransform\nemission 0 0 0\n";

pub(super) const BUILTIN_OBJ: &str =
    "# header\r\nmtllib slice.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0 1\n\
v 0.5 0.5 1 0.2 0.3 0.4\nvt 0 0\nvt 1\nvt 1 1 0\nvn 0 0 1\nvn 0 0 -1\nusemtl red\n\
f 1 2 3\nf 1/1 2/2 3/3 4/1\nusemtl blue\nf 1//1 2//2 3//1\nf 1/1/2 2/2/2 3/3/2 4/3/1 5/1/1\n\
f -5 -4 -3\nf -1/-1/-1 -2/-2/-2 -3//-1\nv 2 \\\n 0 \\\n0\nf 1 2 \\\n6\nl 1 2\np 1\ncstype bezier\n\
usemtl textured\nvt 0.25 0.75\nf 1/-1 2/-2 3/-3 4/-4\nf 2/4 3/1 5\n";

pub(super) const BUILTIN_MTL: &str =
    "Kd 1 1 1\nnewmtl red\n  Kd 0.5 0.25 1 # comment\nKs 0.5\nNs 10\n\
Ke 1 2 3\nillum 2\nmap_Kd x.png\nnewmtl blue\nKd spectral x.spd\nKs xyz 1\nnewmtl b c\nKd 0.1\n";

/// Every statement and texture option of the MTL reader, keywords in several cases; the
/// textures it names are in the corpus folder ([`TEXTURES`]), some in another case, some
/// missing.
pub(super) const BUILTIN_MTL_MAPS: &str = "map_Kd x.png\nd 0.5\nNEWMTL textured\n\
kd 0.8 0.8 0.8\nd 0.75\nTr 0.25\nD -halo 0.5\nTf 0.9 0.8 0.7\ntf 0.5\nTf spectral t.spd\nNi 1.5\n\
illum 4\nPr 0.25\nPm 1\nmap_kd -s 2 2 1 -o 0.5 0 0 -clamp on X.PNG\n\
MAP_KS -blendu off -blendv on -boost 1.5 -mm 0 1 tex\\Sub\\a.png\n\
map_Ns -t 0.1 0.2 -texres 256 x.png\nmap_Ke -imfchan r -cc off -type sphere with space.png # c\n\
map_d -clamp off x.png\nbump -bm 0.5 TEX/sub/A.PNG\nmap_Bump -bm 2 missing.png\nnorm ./x.png\n\
map_Pr -s 3 x.png\nmap_Pm -o 1 /nonexistent/abs.png\nmap_bump -bm 1 -unknown x.png\n\
newmtl glass\nTr 0 0\nd 1.5\nillum 11\nNi -1\nPr -0.5\nPm -1\nKa 1 1 1\nmap_Ka x.png\n\
refl -type sphere x.png\nillum 7\nNi 1.33\nTf 1\n";

/// The texture files of the corpus folder, for the maps of [`BUILTIN_MTL_MAPS`].
pub(super) const TEXTURES: &[&str] = &["x.png", "tex/Sub/A.png", "with space.png"];

/// The first `lines` lines of a file, or `None` when it is absent.
pub(super) fn head(path: &Path, lines: usize) -> Option<Vec<u8>> {
    let bytes = std::fs::read(path).ok()?;
    let mut n = 0;
    let end = bytes
        .iter()
        .position(|&b| {
            n += (b == b'\n') as usize;
            n == lines
        })
        .map_or(bytes.len(), |i| i + 1);
    Some(bytes[..end].to_vec())
}

pub(super) fn corpus() -> &'static Corpus {
    static C: OnceLock<Corpus> = OnceLock::new();
    C.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("penumbra-fuzz-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut c = Corpus {
            scenes: vec![BUILTIN_SCENE.as_bytes().to_vec()],
            obj: vec![BUILTIN_OBJ.as_bytes().to_vec()],
            mtl: vec![
                BUILTIN_MTL.as_bytes().to_vec(),
                BUILTIN_MTL_MAPS.as_bytes().to_vec(),
            ],
            ply: Vec::new(),
            gltf: super::gltf_corpus::seeds(shared),
            pbrt: super::pbrt_corpus::seeds(),
            dir,
        };
        // Course scenes: their first 300 lines (scene7 and the dragons have 150,000).
        let mut paths: Vec<PathBuf> = shared("scenes/course")
            .into_iter()
            .flat_map(std::fs::read_dir)
            .flatten()
            .flatten()
            .flat_map(|d| std::fs::read_dir(d.path()).into_iter().flatten().flatten())
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|e| e == "test"))
            .collect();
        paths.sort();
        let repo_scenes = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
        paths.push(repo_scenes.join("classic.test"));
        c.scenes.extend(paths.iter().filter_map(|p| head(p, 300)));
        // Mesh slices: real geometry, small enough to fuzz quickly.
        let square = MeshData {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
            normals: vec![Vec3::Z; 4],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            triangle_normals: vec![[0, 1, 2], [0, 2, 3]],
            ..Default::default()
        };
        let mut slices = vec![square];
        let model = |rel: &str| shared(&format!("models/{rel}"));
        for (rel, start) in [
            ("bunny/bunny.obj", 30_000),
            ("teapot/teapot.obj", 5_000),
            ("spot/spot_triangulated.obj", 100),
            ("cornell-box/CornellBox-Original.obj", 0),
            ("armadillo/armadillo.ply", 200_000),
        ] {
            if let Some(path) = model(rel) {
                let m = penumbra::format::mesh::load(&path).unwrap_or_else(|e| panic!("{e}"));
                slices.push(slice(&m, start, 24));
            }
        }
        for (i, m) in slices.iter().enumerate() {
            c.obj.push(write_obj(m, i % 4));
            for (k, enc) in ["ascii", "binary_little_endian", "binary_big_endian"]
                .iter()
                .enumerate()
            {
                c.ply.push(write_ply(m, enc, (i + k) % 3));
            }
        }
        for rel in [
            "cornell-box/CornellBox-Original.mtl",
            "cornell-box/CornellBox-Sphere.mtl",
            "sponza/sponza.mtl",
            "sibenik/sibenik.mtl",
            "conference/conference.mtl",
            "teapot/default.mtl",
        ] {
            c.mtl.extend(model(rel).and_then(|p| head(&p, 60)));
        }
        if let Some(t) = model("cornell-box/CornellBox-Original.obj").and_then(|p| head(&p, 200)) {
            c.obj.push(t);
        }
        // The files the scene seeds place with `mesh`.
        std::fs::write(c.dir.join("slice.obj"), &c.obj[0]).unwrap();
        std::fs::write(c.dir.join("slice.mtl"), [&c.mtl[0][..], &c.mtl[1]].concat()).unwrap();
        for t in TEXTURES {
            let path = c.dir.join(t);
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(path, b"").unwrap();
        }
        std::fs::write(c.dir.join("slice.ply"), &c.ply[1]).unwrap();
        c
    })
}

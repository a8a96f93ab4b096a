//! The scene flattened for the kernels: every object in world space under one binary BVH
//! (built by the CPU's SAH builder, `penumbra::accel::wide::BinaryBvh`), primitives in the
//! tree's leaf order, the materials and planar emitters the path tracer needs. What the GPU
//! backend lacks is refused by name ([`GpuError::Unsupported`]).

use crate::error::{GpuError, Result};
use crate::layout::{
    emitter_kind, material_kind, prim_kind, GpuEmitter, GpuMaterial, GpuMotion, GpuNode, GpuPrim,
    GpuPunctual, NONE,
};
use crate::lights::{environment_tables, punctual_lights};
use crate::textures::Texturing;
use glam::{Mat4, Vec3};
use penumbra::accel::wide::build::BinaryNode;
use penumbra::accel::wide::{BinaryBvh, BuildConfig};
use penumbra::geometry::TriangleMesh;
use penumbra::light::EmitterShape;
use penumbra::material::{BrdfKind, Material, MaterialMaps};
use penumbra::math::{Aabb, Motion};
use penumbra::scene::{IntegratorKind, Scene, Shape};

/// The deepest BVH the kernels' traversal stack holds (`STACK_SIZE` in `common.wgsl`).
pub const MAX_DEPTH: usize = 64;

/// Largest leaf of the GPU tree: small leaves suit threads that test one primitive at a time.
const MAX_LEAF: usize = 4;

/// The scene as arrays for the GPU.
#[derive(Debug, Default)]
pub struct SceneData {
    /// BVH nodes, depth first (at least one: an empty scene has one empty leaf).
    pub nodes: Vec<GpuNode>,
    /// Primitives in leaf order.
    pub prims: Vec<GpuPrim>,
    /// Per primitive, the (object, primitive) of the CPU scene it came from.
    pub origin: Vec<(u32, u32)>,
    /// Materials (the last one black, for parallelogram lights).
    pub materials: Vec<GpuMaterial>,
    /// Emitters, in the CPU scene's order.
    pub emitters: Vec<GpuEmitter>,
    /// Point, spot and directional lights, in the CPU scene's order, with its distribution.
    pub punctual: Vec<GpuPunctual>,
    /// World-space corner normals of the triangles that have them, three a triangle
    /// ([`GpuPrim::normals`]); `w` unused.
    pub normals: Vec<[f32; 4]>,
    /// The environment for the kernels: an image's texels (three values each) followed by
    /// its sampling tables (see `GpuParams`'s `env_*_at`); empty for none or a constant.
    pub environment: Vec<f32>,
    /// How the moving primitives move (their kinds' upper bits index it, plus one).
    pub motions: Vec<GpuMotion>,
    /// Depth of the tree (the root alone is 1).
    pub depth: usize,
    /// The textures, the materials' maps and the primitives' texture coordinates (empty in
    /// a scene without textures).
    pub texturing: Texturing,
}

/// A primitive before the tree orders it.
struct Pending {
    prim: GpuPrim,
    bounds: Aabb,
    origin: (u32, u32),
}

/// The GPU form of `m`, or what about it the backend lacks.
pub fn material(m: &Material) -> Result<GpuMaterial> {
    let unsupported = |what: &str| Err(GpuError::Unsupported(what.to_string()));
    if m.maps.reads_uv_set1() {
        // Named before textures in general, so that the refusal says what such a file needs.
        return unsupported("textures on a second texture-coordinate set (glTF TEXCOORD_1)");
    }
    if m.is_textured() {
        crate::textures::check_maps(m)?;
    }
    if m.brdf == BrdfKind::Pbr {
        let p = m.pbr_surface();
        return Ok(GpuMaterial {
            diffuse: p.base_color.to_array(),
            kind: material_kind::PBR,
            shininess: p.metallic,
            transmission: [p.transmission, 0.0, 0.0],
            alpha: p.roughness,
            ior: p.ior,
            ..GpuMaterial::default()
        });
    }
    let kind = if m.is_dielectric() {
        if m.is_thin_pane() {
            return unsupported("thin panes (dielectrics of ior 1)");
        }
        if m.is_delta_dielectric() {
            material_kind::SMOOTH_DIELECTRIC
        } else {
            material_kind::ROUGH_DIELECTRIC
        }
    } else if m.brdf == BrdfKind::Ggx {
        material_kind::GGX
    } else {
        material_kind::PHONG
    };
    Ok(GpuMaterial {
        diffuse: m.diffuse.to_array(),
        kind,
        specular: m.specular.to_array(),
        shininess: m.shininess,
        transmission: m.transmission.to_array(),
        alpha: m.ggx_alpha(),
        ior: m.ior,
        specular_probability: m.specular_probability(),
        pad: [0; 2],
    })
}

/// Refuses `material` on `shapes` (the analytic shapes and polygons, which carry no uv or
/// tangents on the GPU) where it has maps or may let rays through.
fn plainly_shaded(scene: &Scene, material: u32, shapes: &str) -> Result<()> {
    let m = &scene.materials[material as usize];
    match m.maps != MaterialMaps::NONE || m.may_be_transparent() {
        true => Err(GpuError::Unsupported(format!(
            "textures, cut-outs and one-sided surfaces on {shapes}"
        ))),
        false => Ok(()),
    }
}

/// The record of a sphere or ellipsoid: the map `to_unit` from world space to the unit sphere.
fn unit_sphere(to_unit: Mat4, material: u32, emitter: u32, bounds: Aabb, object: u32) -> Pending {
    Pending {
        prim: GpuPrim {
            rows: sphere_rows(to_unit),
            kind: prim_kind::ELLIPSOID,
            material,
            emitter,
            normals: NONE,
        },
        bounds,
        origin: (object, 0),
    }
}

/// The rows of the affine map taking world space to the unit sphere at the origin.
fn sphere_rows(world_to_unit: Mat4) -> [[f32; 4]; 3] {
    let r = |i: usize| world_to_unit.row(i).to_array();
    [r(0), r(1), r(2)]
}

fn triangle_prim(p: [Vec3; 3], material: u32, emitter: u32) -> GpuPrim {
    let w = |v: Vec3| [v.x, v.y, v.z, 0.0];
    GpuPrim {
        rows: [w(p[0]), w(p[1] - p[0]), w(p[2] - p[0])],
        kind: prim_kind::TRIANGLE,
        material,
        emitter,
        normals: NONE,
    }
}

/// The GPU form of `motion`: its parts in f32, the second rotation on the first one's side
/// with the angle between them (the slerp's, taken in f64).
fn gpu_motion(motion: &Motion) -> GpuMotion {
    let (open, close, open_inverse, shutter) = motion.parts();
    let mut q1 = close.r;
    if open.r.dot(q1) < 0.0 {
        q1 = -q1;
    }
    let theta = open.r.dot(q1).min(1.0).acos();
    let v4 = |v: glam::DVec3, w: f64| [v.x as f32, v.y as f32, v.z as f32, w as f32];
    let columns = |s: glam::DMat3| [0, 1, 2].map(|c| v4(s.col(c), 0.0));
    let q = |q: glam::DQuat| [q.x as f32, q.y as f32, q.z as f32, q.w as f32];
    let row = |r: usize| {
        let v = open_inverse.row(r);
        [v.x as f32, v.y as f32, v.z as f32, v.w as f32]
    };
    GpuMotion {
        t0: v4(open.t, theta),
        q0: q(open.r),
        t1: v4(close.t, 0.0),
        q1: q(q1),
        s0: columns(open.s),
        s1: columns(close.s),
        open_inverse: [row(0), row(1), row(2)],
        shutter: [shutter[0], shutter[1], 0.0, 0.0],
    }
}

/// The vertex normals of triangle `t`'s corners, as the mesh stores them; `None` for a flat
/// triangle.
fn corner_normals(mesh: &TriangleMesh, t: u32) -> Option<[Vec3; 3]> {
    let [a, b, c] = *mesh.normal_indices.get(t as usize)?;
    if a == u32::MAX {
        return None;
    }
    Some([a, b, c].map(|i| mesh.normals[i as usize]))
}

impl SceneData {
    /// Flattens `scene`: mesh instances are moved into world space (the two-level structure
    /// is left for a later step), spheres and ellipsoids become maps to the unit sphere.
    pub fn from_scene(scene: &Scene) -> Result<SceneData> {
        SceneData::flatten_scene(scene, true)
    }

    /// [`SceneData::from_scene`] without the emitters' records, for an integrator that
    /// neither samples emitters nor sees them as lights (the course's ray tracer, whose
    /// emissive objects glow by their material's terms): its emitters are never sampled.
    pub fn from_scene_unlit(scene: &Scene) -> Result<SceneData> {
        SceneData::flatten_scene(scene, false)
    }

    fn flatten_scene(scene: &Scene, with_emitters: bool) -> Result<SceneData> {
        let mut materials = MaterialTable::new(scene);
        let black = materials.black();
        let mut pending = Vec::new();
        let mut normals = Vec::new();
        for (o, object) in scene.objects.iter().enumerate() {
            let o32 = o as u32;
            let first = pending.len();
            let emitter = |prim: u32| scene.emitter_at(o32, prim).unwrap_or(NONE);
            match &object.shape {
                Shape::Sphere(s) => {
                    let to_unit = Mat4::from_scale(Vec3::splat(1.0 / s.radius))
                        * Mat4::from_translation(-s.center);
                    let material = materials.index(object.material)?;
                    pending.push(unit_sphere(to_unit, material, emitter(0), s.bounds(), o32));
                }
                Shape::Ellipsoid(e) => {
                    let to_unit = Mat4::from_scale(Vec3::splat(1.0 / e.sphere.radius))
                        * Mat4::from_translation(-e.sphere.center)
                        * e.to_world.inverse().matrix();
                    let material = materials.index(object.material)?;
                    pending.push(unit_sphere(to_unit, material, emitter(0), e.bounds(), o32));
                }
                Shape::Emitter(i) => {
                    let e = &scene.emitters[*i as usize];
                    let EmitterShape::Parallelogram { corner, ab, ac } = e.shape else {
                        return Err(GpuError::Unsupported("a non-planar light object".into()));
                    };
                    let w = |v: Vec3| [v.x, v.y, v.z, 0.0];
                    let bounds = [corner, corner + ab, corner + ac, corner + ab + ac]
                        .iter()
                        .fold(Aabb::EMPTY, |b, p| b.grow(*p));
                    pending.push(Pending {
                        prim: GpuPrim {
                            rows: [w(corner), w(ab), w(ac)],
                            kind: prim_kind::PARALLELOGRAM,
                            material: black,
                            emitter: *i,
                            normals: NONE,
                        },
                        bounds,
                        origin: (o32, 0),
                    });
                }
                Shape::Mesh { mesh, to_world } => {
                    let shared = &scene.meshes[*mesh as usize];
                    let mesh = &shared.mesh;
                    // A mirroring transform turns the winding: swap two corners so that the
                    // front (counter-clockwise side) stays the one the CPU's normal matrix
                    // gives.
                    let mirrored = to_world.is_some_and(|t| t.matrix().determinant() < 0.0);
                    for t in 0..mesh.len() as u32 {
                        let mut p = mesh.triangle(t).p;
                        let mut n = corner_normals(mesh, t);
                        if let Some(tw) = to_world {
                            p = p.map(|v| tw.point(v));
                            // The normal matrix is linear, so interpolating the moved normals
                            // gives the CPU's moved interpolation, up to length.
                            n = n.map(|n| n.map(|v| tw.normal(v)));
                        }
                        if mirrored {
                            p.swap(1, 2);
                            if let Some(n) = &mut n {
                                n.swap(1, 2);
                            }
                        }
                        let m = materials.index(shared.material_of(t, object.material))?;
                        let bounds = p.iter().fold(Aabb::EMPTY, |b, v| b.grow(*v));
                        let mut prim = triangle_prim(p, m, emitter(t));
                        if let Some(n) = n {
                            prim.normals = normals.len() as u32;
                            normals.extend(n.map(|v| [v.x, v.y, v.z, 0.0]));
                        }
                        pending.push(Pending {
                            prim,
                            bounds,
                            origin: (o32, t),
                        });
                    }
                }
                Shape::Primitive(p) => {
                    plainly_shaded(scene, object.material, "cylinders, cones, boxes and disks")?;
                    let material = materials.index(object.material)?;
                    pending.push(Pending {
                        prim: crate::shapes::shape_prim(p, material, emitter(0))?,
                        bounds: p.bounds(),
                        origin: (o32, 0),
                    });
                }
                Shape::Polygon(i) => {
                    // Its triangulation (the CPU samples its area by it too), each triangle
                    // counter-clockwise about the polygon's normal and its own emitter.
                    plainly_shaded(scene, object.material, "polygons")?;
                    let material = materials.index(object.material)?;
                    let poly = &scene.polygons[*i as usize];
                    for k in 0..poly.triangles.len() {
                        let p = poly.world_triangle(k);
                        pending.push(Pending {
                            prim: triangle_prim(p, material, emitter(k as u32)),
                            bounds: p.iter().fold(Aabb::EMPTY, |b, v| b.grow(*v)),
                            origin: (o32, 0),
                        });
                    }
                }
            }
            if let Some(motion) = scene.motions.get(object.motion as usize) {
                // Emitters do not move (the scene's builder refuses them).
                for p in &mut pending[first..] {
                    p.prim.kind |= (object.motion + 1) << prim_kind::BITS;
                    p.bounds = motion.swept_bounds(&p.bounds);
                }
            }
        }
        let emitters = scene
            .emitters
            .iter()
            .filter(|_| with_emitters)
            .zip(scene.emitter_cdf())
            .map(|(e, &cdf)| {
                let (kind, p) = match e.shape {
                    EmitterShape::Parallelogram { corner, ab, ac } => {
                        (emitter_kind::PARALLELOGRAM, [corner, ab, ac])
                    }
                    EmitterShape::Triangle { p } => (emitter_kind::TRIANGLE, p),
                    EmitterShape::Sphere(s) => (
                        emitter_kind::SPHERE,
                        [s.center, Vec3::new(s.radius, 0.0, 0.0), Vec3::ZERO],
                    ),
                    // Its record's index is filled in once the tree has ordered the records.
                    EmitterShape::Primitive(_) | EmitterShape::Ellipsoid(_) => {
                        (emitter_kind::SHAPE, [Vec3::ZERO; 3])
                    }
                };
                Ok(GpuEmitter {
                    p0: p[0].to_array(),
                    kind,
                    p1: p[1].to_array(),
                    area: e.area,
                    p2: p[2].to_array(),
                    cdf,
                    normal: e.normal.to_array(),
                    two_sided: e.two_sided as u32,
                    radiance: e.radiance.to_array(),
                    emission_map: NONE,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let used = materials.used();
        let mut data = SceneData {
            materials: materials.finish(),
            emitters,
            environment: environment_tables(scene),
            punctual: punctual_lights(scene),
            normals,
            motions: scene.motions.iter().map(gpu_motion).collect(),
            ..SceneData::default()
        };
        data.build_tree(pending)?;
        data.link_shape_emitters();
        data.texturing = Texturing::new(scene, &data, &used)?;
        let integrator = scene.settings.integrator;
        let shades_textures = matches!(
            integrator,
            IntegratorKind::PathTracer | IntegratorKind::Direct
        );
        if !data.texturing.words.is_empty() && !shades_textures {
            // Only the path and direct kernels look textures up and walk through surfaces.
            return Err(GpuError::Unsupported(format!(
                "textures, cut-outs and one-sided surfaces under the {} integrator (the GPU \
                 has them in the path tracer and `direct` only)",
                integrator.name()
            )));
        }
        for (i, e) in data.emitters.iter_mut().enumerate() {
            e.emission_map = data.texturing.emission_map_of(i);
        }
        Ok(data)
    }

    /// Points each shape emitter at its record, now in leaf order
    /// ([`emitter_kind::SHAPE`]).
    fn link_shape_emitters(&mut self) {
        for (i, p) in self.prims.iter().enumerate() {
            if let Some(e) = self.emitters.get_mut(p.emitter as usize) {
                if e.kind == emitter_kind::SHAPE {
                    e.p0[0] = f32::from_bits(i as u32);
                }
            }
        }
    }

    /// Builds the binary tree over `pending` and lays it out depth first.
    fn build_tree(&mut self, pending: Vec<Pending>) -> Result<()> {
        let bounds: Vec<Aabb> = pending.iter().map(|p| p.bounds).collect();
        let config = BuildConfig {
            max_leaf: MAX_LEAF,
            block: 1,
            traversal_cost: 1.0,
        };
        let bvh = BinaryBvh::build(&bounds, config);
        if bvh.nodes.is_empty() {
            // Nothing to hit: one leaf of no primitives whose empty box no ray enters.
            self.nodes.push(GpuNode {
                min: [f32::MAX; 3],
                index: 0,
                max: [-f32::MAX; 3],
                count: 0,
            });
            self.depth = 1;
            return Ok(());
        }
        self.flatten(&bvh, &pending, 0, 1);
        if self.depth > MAX_DEPTH {
            return Err(GpuError::Unsupported(format!(
                "a BVH of depth {} (the GPU traversal stack holds {MAX_DEPTH})",
                self.depth
            )));
        }
        Ok(())
    }

    /// Appends the subtree at `slot` and returns its index.
    fn flatten(&mut self, bvh: &BinaryBvh, pending: &[Pending], slot: u32, depth: usize) -> u32 {
        self.depth = self.depth.max(depth);
        let at = self.nodes.len() as u32;
        let node = bvh.nodes[slot as usize];
        let b = node.bounds();
        self.nodes.push(GpuNode {
            min: b.min.to_array(),
            index: 0,
            max: b.max.to_array(),
            count: 0,
        });
        match node {
            BinaryNode::Leaf { first, count, .. } => {
                let n = &mut self.nodes[at as usize];
                n.index = self.prims.len() as u32;
                n.count = count;
                for r in &bvh.refs[first as usize..(first + count) as usize] {
                    let p = &pending[r.id() as usize];
                    self.prims.push(p.prim);
                    self.origin.push(p.origin);
                }
            }
            BinaryNode::Inner { left, right, .. } => {
                self.flatten(bvh, pending, left, depth + 1);
                let r = self.flatten(bvh, pending, right, depth + 1);
                self.nodes[at as usize].index = r;
            }
            BinaryNode::Unused => unreachable!("the tree links used slots only"),
        }
        at
    }
}

/// The scene's materials as the GPU has them, at the CPU's indices, translated when first
/// used (a scene may declare materials the GPU lacks without using them); one more, black,
/// after them for parallelogram lights.
struct MaterialTable<'a> {
    scene: &'a Scene,
    gpu: Vec<GpuMaterial>,
    done: Vec<bool>,
}

impl<'a> MaterialTable<'a> {
    fn new(scene: &'a Scene) -> Self {
        let n = scene.materials.len();
        MaterialTable {
            scene,
            gpu: vec![GpuMaterial::default(); n + 1],
            done: vec![false; n],
        }
    }

    fn index(&mut self, m: u32) -> Result<u32> {
        let i = m as usize;
        if !self.done[i] {
            self.gpu[i] = material(&self.scene.materials[i])?;
            self.done[i] = true;
        }
        Ok(m)
    }

    /// Which of the scene's materials a primitive uses.
    fn used(&self) -> Vec<bool> {
        self.done.clone()
    }

    /// The black material (reflecting nothing).
    fn black(&self) -> u32 {
        self.done.len() as u32
    }

    fn finish(self) -> Vec<GpuMaterial> {
        self.gpu
    }
}

#[cfg(test)]
mod tests {
    use super::material;
    use crate::error::GpuError;
    use penumbra::material::{Material, TextureSlot};

    #[test]
    fn textures_on_the_second_set_are_refused_by_name() {
        let mut m = Material::default();
        m.maps.diffuse = Some(TextureSlot::new(0).at_uv_set(1));
        match material(&m) {
            Err(GpuError::Unsupported(what)) => assert!(what.contains("TEXCOORD_1"), "{what}"),
            other => panic!("not refused: {other:?}"),
        }
        m.maps.diffuse = Some(TextureSlot::new(0));
        assert!(
            material(&m).is_ok(),
            "a diffuse map on the first set renders"
        );
    }

    #[test]
    fn maps_the_gpu_lacks_are_refused_by_name() {
        let refusal = |m: &Material| match material(m) {
            Err(GpuError::Unsupported(what)) => what,
            other => panic!("not refused: {other:?}"),
        };
        let mut m = Material::default();
        m.maps.vertex_alpha = true;
        assert_eq!(refusal(&m), "vertex colours (glTF COLOR_0)");
        let mut m = Material {
            transmission: penumbra::math::Vec3::ONE,
            ..Material::default()
        };
        m.maps.diffuse = Some(TextureSlot::new(0));
        assert!(refusal(&m).starts_with("textured dielectrics"));
    }
}

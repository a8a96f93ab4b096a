//! Texture coordinates at hits, and the material that textures give a surface there.
//!
//! Untextured materials never come here: [`Scene::shade`] returns them as they are, so the
//! course scenes pay one flag test per hit.

use super::bake::world_tangent;
use super::{Scene, SceneHit, Shape, SurfaceInteraction};
use crate::material::{Material, TextureSlot};
use crate::math::{Ray, Vec2, Vec3, Vec4};
use crate::texture::footprint::triangle_curvature;
use crate::texture::{Footprint, RayCone};
use std::borrow::Cow;
use std::f32::consts::PI;

/// What texturing needs of a surface point besides its uv: the surface's derivatives with
/// respect to u and v (world space) and the ratio of uv area to world area around it.
#[derive(Clone, Copy, Debug)]
pub struct TexturePoint {
    /// Texture coordinates.
    pub uv: Vec2,
    /// dp/du.
    pub dpdu: Vec3,
    /// dp/dv.
    pub dpdv: Vec3,
    /// uv area per unit of world area.
    pub uv_per_area: f32,
}

/// A hit's texture points at the two texture-coordinate sets, each with its footprint
/// (`None` where the surface lacks that set); indexed by [`TextureSlot::uv_set`].
type SetPoints = [Option<(TexturePoint, Footprint)>; 2];

impl Scene {
    /// The texture coordinates of set `set` at `hit`, if its surface has them: interpolated
    /// from a triangle's corners, or a sphere's natural parameterisation ([`sphere_uv`]).
    #[inline]
    pub(crate) fn hit_uv(&self, ray: &Ray, hit: &SceneHit, set: u8) -> Option<Vec2> {
        self.texture_point(ray, hit, set, false).map(|t| t.uv)
    }

    /// [`TexturePoint`] of set `set` at `hit` (`derivatives`: also dp/du, dp/dv and the
    /// area ratio, which differ per set). Natural parameterisations serve both sets.
    fn texture_point(
        &self,
        ray: &Ray,
        hit: &SceneHit,
        set: u8,
        derivatives: bool,
    ) -> Option<TexturePoint> {
        let obj = &self.objects[hit.object as usize];
        match &obj.shape {
            Shape::Mesh { mesh, to_world } => {
                let m = &self.meshes[*mesh as usize].mesh;
                let uv = m.uv_set_corners(set, hit.prim)?;
                let w0 = 1.0 - hit.u - hit.v;
                let at = uv[0] * w0 + uv[1] * hit.u + uv[2] * hit.v;
                if !derivatives {
                    return Some(TexturePoint {
                        uv: at,
                        dpdu: Vec3::ZERO,
                        dpdv: Vec3::ZERO,
                        uv_per_area: 0.0,
                    });
                }
                let mut p = m.triangle(hit.prim).p;
                if let Some(t) = to_world {
                    p = p.map(|q| t.point(q));
                }
                let moving = obj.motion != super::Object::STATIC;
                if moving {
                    let d = self.motions[obj.motion as usize].displacement_at(ray.time);
                    p = p.map(|q| d.point(q));
                }
                Some(triangle_derivatives(p, uv, at))
            }
            Shape::Sphere(_) | Shape::Ellipsoid(_) => {
                let si = self.surface(ray, hit);
                let (centre, radius) = match &obj.shape {
                    Shape::Sphere(s) => (s.center, s.radius),
                    Shape::Ellipsoid(e) => (e.to_world.point(e.sphere.center), e.sphere.radius),
                    _ => unreachable!("matched above"),
                };
                // A moving sphere's texture moves with it: uv where the point was built,
                // the derivatives moved with the object.
                let motion = self.displacement(obj, ray);
                let built = motion.as_ref().map_or(si.p, |m| m.inv_point(si.p));
                let mut point = sphere_point((built - centre).normalize_or_zero(), radius);
                if let Some(m) = &motion {
                    (point.dpdu, point.dpdv) = (m.vector(point.dpdu), m.vector(point.dpdv));
                }
                Some(point)
            }
            Shape::Primitive(_) | Shape::Polygon(_) => self.primitive_texture_point(ray, hit),
            Shape::Emitter(_) => None,
        }
    }

    /// One channel of `slot`'s texture at `uv`, unfiltered beyond the full-resolution level
    /// (cut-out tests at ray queries, which know no footprint).
    #[inline]
    pub(crate) fn texture_channel(&self, slot: TextureSlot, uv: Vec2) -> f32 {
        let v = self.textures[slot.texture as usize].eval(uv, Footprint::POINT);
        v[slot.channel as usize]
    }

    /// The material at a hit, with its textures looked up over the footprint of a ray cone of
    /// width `cone_width` (world units) at the hit, and `si`'s shading normal bent by its
    /// normal or bump map. Untextured materials are returned unchanged.
    /// Borrowed for untextured materials: the common case copies nothing.
    #[inline]
    pub fn shade(
        &self,
        ray: &Ray,
        hit: &SceneHit,
        si: &mut SurfaceInteraction,
        cone_width: f32,
    ) -> Cow<'_, Material> {
        let m = self.material(si);
        if !self
            .textured
            .get(si.material as usize)
            .copied()
            .unwrap_or(false)
        {
            return Cow::Borrowed(m);
        }
        Cow::Owned(self.shade_textured(*m, ray, hit, si, cone_width))
    }

    /// The cone leaving a mirror reflection at `hit`, which `cone` (advanced to it) found
    /// at cosine `cos` to the normal: widened by the surface's curvature
    /// ([`RayCone::reflect_curved`]).
    #[inline]
    pub fn cone_after_mirror(&self, cone: RayCone, hit: &SceneHit, cos: f32) -> RayCone {
        cone.reflect_curved(self.curvature(hit), cos)
    }

    /// The cone leaving any other bounce: spreading at the camera pixel's angle again
    /// ([`RayCone::after_non_specular`]; 0 under an orthographic camera). Refractions take
    /// this too: the width and the pixel's spread kept, a model that ignores a lens's
    /// focusing.
    #[inline]
    pub fn cone_after_bounce(&self, cone: RayCone) -> RayCone {
        cone.after_non_specular(self.camera_cone.spread)
    }

    /// The surface's curvature at `hit` for ray cones: 1 / radius on spheres (the mean
    /// scale's radius on ellipsoids), the vertex normals' turn per length on smooth
    /// triangles ([`triangle_curvature`]), 0 on flat ones.
    fn curvature(&self, hit: &SceneHit) -> f32 {
        let obj = &self.objects[hit.object as usize];
        match &obj.shape {
            Shape::Sphere(s) => 1.0 / s.radius,
            Shape::Ellipsoid(e) => {
                let scale = e.to_world.ball_half_extent();
                1.0 / (e.sphere.radius * (scale.x * scale.y * scale.z).cbrt())
            }
            Shape::Mesh { mesh, to_world } => {
                let m = &self.meshes[*mesh as usize].mesh;
                let Some(&[a, b, c]) = m.normal_indices.get(hit.prim as usize) else {
                    return 0.0;
                };
                if a == u32::MAX {
                    return 0.0;
                }
                let mut p = m.triangle(hit.prim).p;
                let mut n = [a, b, c].map(|i| m.normals[i as usize]);
                if let Some(t) = to_world {
                    p = p.map(|q| t.point(q));
                    n = n.map(|v| t.normal(v));
                }
                triangle_curvature(p, n.map(|v| v.normalize_or_zero()))
            }
            Shape::Primitive(p) => p.curvature(hit.prim),
            Shape::Emitter(_) | Shape::Polygon(_) => 0.0,
        }
    }

    /// The texture points of both sets at `hit` for a ray arriving at cosine `cos` to the
    /// surface with a cone of width `cone_width`; the second set is looked up only where
    /// `second` (a material that reads it), else it repeats the first.
    #[inline]
    fn set_points(
        &self,
        ray: &Ray,
        hit: &SceneHit,
        cos: f32,
        cone_width: f32,
        second: bool,
    ) -> SetPoints {
        let at = |set: u8| {
            self.texture_point(ray, hit, set, true)
                .map(|tp| (tp, Footprint::new(cone_width, cos, tp.uv_per_area)))
        };
        let first = at(0);
        [first, if second { at(1) } else { first }]
    }

    /// Whether any material has a texture (else the integrators keep no ray cones).
    #[inline]
    pub fn has_textures(&self) -> bool {
        self.textured_any
    }

    /// The diffuse reflectance of material `material` at `hit` (its texture looked up and its
    /// vertex colours applied as [`Scene::shade`] does), for the path tracer's lanes.
    #[inline]
    pub fn diffuse_at(&self, ray: &Ray, hit: &SceneHit, material: u32, cone_width: f32) -> Vec3 {
        let m = self.material_at(material);
        if !self
            .textured
            .get(material as usize)
            .copied()
            .unwrap_or(false)
        {
            return m.diffuse;
        }
        let diffuse = match m.maps.diffuse {
            Some(slot) => self.diffuse_texture(m.diffuse, slot, ray, hit, cone_width),
            None => m.diffuse,
        };
        match m.maps.vertex_color {
            true => diffuse * self.vertex_color(hit).truncate(),
            false => diffuse,
        }
    }

    /// The interpolated vertex colour (RGBA) at `hit`; opaque white where its mesh has none.
    pub(super) fn vertex_color(&self, hit: &SceneHit) -> Vec4 {
        let Shape::Mesh { mesh, .. } = &self.objects[hit.object as usize].shape else {
            return Vec4::ONE;
        };
        match self.meshes[*mesh as usize].mesh.color_corners(hit.prim) {
            Some(c) => interpolate(c, hit),
            None => Vec4::ONE,
        }
    }

    /// The mesh's own tangent at `hit` (glTF `TANGENT`), interpolated and in world space,
    /// where its mesh has them.
    fn mesh_tangent(&self, ray: &Ray, hit: &SceneHit) -> Option<Vec4> {
        let obj = &self.objects[hit.object as usize];
        let Shape::Mesh { mesh, to_world } = &obj.shape else {
            return None;
        };
        let corners = self.meshes[*mesh as usize].mesh.tangent_corners(hit.prim)?;
        let mut t = interpolate(corners, hit);
        if let Some(m) = to_world {
            t = world_tangent(m, t);
        }
        if obj.motion != super::Object::STATIC {
            let d = self.motions[obj.motion as usize].displacement_at(ray.time);
            t = world_tangent(&d, t);
        }
        Some(t)
    }

    #[inline(never)]
    fn diffuse_texture(
        &self,
        constant: Vec3,
        slot: TextureSlot,
        ray: &Ray,
        hit: &SceneHit,
        cone_width: f32,
    ) -> Vec3 {
        let Some(tp) = self.texture_point(ray, hit, slot.uv_set, true) else {
            return constant;
        };
        let ng = self.surface(ray, hit).ng;
        let cos = ray.dir.normalize_or_zero().dot(ng).abs();
        let fp = Footprint::new(cone_width, cos, tp.uv_per_area);
        self.textures[slot.texture as usize]
            .eval(tp.uv, fp)
            .truncate()
    }

    #[inline(never)]
    fn shade_textured(
        &self,
        mut m: Material,
        ray: &Ray,
        hit: &SceneHit,
        si: &mut SurfaceInteraction,
        cone_width: f32,
    ) -> Material {
        let maps = m.maps;
        // Single-set scenes test one flag here and look up the first set alone.
        let second = self.uv_set1_any && maps.reads_uv_set1();
        let cos = (ray.dir.normalize_or_zero().dot(si.ng)).abs();
        let at = self.set_points(ray, hit, cos, cone_width, second);
        if at[0].is_some() || at[1].is_some() {
            self.apply_textures(&mut m, &at, ray, hit, si);
        }
        if maps.vertex_color {
            m.diffuse *= self.vertex_color(hit).truncate();
        }
        m
    }

    /// Puts `m`'s textures, each looked up at its set's point in `at`, into it and bends
    /// `si`'s shading normal by its normal or bump map. A texture whose set the surface
    /// lacks leaves its parameter as it was.
    fn apply_textures(
        &self,
        m: &mut Material,
        at: &SetPoints,
        ray: &Ray,
        hit: &SceneHit,
        si: &mut SurfaceInteraction,
    ) {
        let point = |slot: TextureSlot| at[usize::from(slot.uv_set != 0)];
        let look = |slot: TextureSlot| {
            point(slot).map(|(tp, fp)| self.textures[slot.texture as usize].eval(tp.uv, fp))
        };
        let maps = m.maps;
        let colour = |slot: Option<TextureSlot>| slot.and_then(look).map(Vec4::truncate);
        let channel =
            |slot: Option<TextureSlot>| slot.and_then(|s| look(s).map(|v| v[s.channel as usize]));
        if let Some(v) = colour(maps.diffuse) {
            m.diffuse = v;
        }
        if let Some(v) = colour(maps.specular) {
            m.specular = v;
        }
        if let Some(v) = channel(maps.roughness) {
            m.roughness = v;
        }
        if let Some(v) = channel(maps.metallic) {
            m.metallic = v;
        }
        if let Some(v) = channel(maps.shininess) {
            m.shininess *= v;
        }
        if let Some(v) = colour(maps.emission) {
            m.emission = v;
        }
        if let Some(v) = channel(maps.transmission) {
            m.transmission = Vec3::splat(v);
        }
        // The normal or bump map's own set gives the frame (and the mesh's tangents were
        // built from that set).
        let Some(s) = maps.normal.or(maps.bump) else {
            return;
        };
        let Some((tp, fp)) = point(s) else {
            return;
        };
        let frame = self
            .mesh_tangent(ray, hit)
            .and_then(|t| mesh_tangent_frame(si.ns, t))
            .unwrap_or_else(|| tangent_frame(si.ns, tp.dpdu, tp.dpdv));
        let texture = &self.textures[s.texture as usize];
        if maps.normal.is_some() {
            let t = texture.eval(tp.uv, fp).truncate() * 2.0 - Vec3::ONE;
            let t = Vec3::new(t.x * maps.bump_scale, t.y * maps.bump_scale, t.z);
            bend_normal(si, frame, t);
        } else {
            let height = |uv: Vec2| texture.eval(uv, fp)[s.channel as usize];
            bump(
                si,
                frame,
                tp.uv,
                texture.texel_size(),
                height,
                maps.bump_scale,
            );
        }
    }
}

/// `corners` interpolated at `hit`'s barycentrics.
fn interpolate(corners: [Vec4; 3], hit: &SceneHit) -> Vec4 {
    corners[0] * (1.0 - hit.u - hit.v) + corners[1] * hit.u + corners[2] * hit.v
}

/// dp/du, dp/dv and the area ratio of a triangle with corners `p` and texture coordinates
/// `uv`, at `at`.
fn triangle_derivatives(p: [Vec3; 3], uv: [Vec2; 3], at: Vec2) -> TexturePoint {
    let (dp1, dp2) = (p[1] - p[0], p[2] - p[0]);
    let (duv1, duv2) = (uv[1] - uv[0], uv[2] - uv[0]);
    let det = duv1.x * duv2.y - duv1.y * duv2.x;
    let world = dp1.cross(dp2).length();
    let (dpdu, dpdv) = if det.abs() > 1e-20 {
        let inv = 1.0 / det;
        (
            (dp1 * duv2.y - dp2 * duv1.y) * inv,
            (dp2 * duv1.x - dp1 * duv2.x) * inv,
        )
    } else {
        // Degenerate texture coordinates: any frame in the plane.
        let n = dp1.cross(dp2).normalize_or_zero();
        let (t, b) = n.any_orthonormal_pair();
        (t, b)
    };
    TexturePoint {
        uv: at,
        dpdu,
        dpdv,
        uv_per_area: if world > 0.0 { det.abs() / world } else { 0.0 },
    }
}

/// The natural parameterisation of a sphere at unit direction `d` from its centre, oriented
/// as the environment map is (`light/envmap.rs`): u = atan2(d.x, -d.z) / 2 pi (wrapped to
/// [0, 1)), v = 1 - theta / pi with theta measured from +Y, so an equirectangular image has
/// its top row at the north pole.
pub fn sphere_uv(d: Vec3) -> Vec2 {
    let u = (d.x.atan2(-d.z) * (0.5 / PI)).rem_euclid(1.0);
    let v = 1.0 - d.y.clamp(-1.0, 1.0).acos() / PI;
    Vec2::new(u, v)
}

/// [`TexturePoint`] of a sphere of `radius` at unit direction `d` from its centre.
fn sphere_point(d: Vec3, radius: f32) -> TexturePoint {
    let sin_theta = (1.0 - d.y * d.y).max(0.0).sqrt();
    // p = r (sin t sin(phi), cos t, -sin t cos(phi)) with phi = 2 pi u, t = pi (1 - v).
    let phi = d.x.atan2(-d.z);
    let dpdu = Vec3::new(phi.cos(), 0.0, phi.sin()) * (2.0 * PI * radius * sin_theta);
    let dpdv = Vec3::new(-d.y * phi.sin(), sin_theta, d.y * phi.cos()) * (PI * radius);
    // dA = r^2 sin(theta) dtheta dphi = 2 pi^2 r^2 sin(theta) du dv.
    let area = 2.0 * PI * PI * radius * radius * sin_theta;
    TexturePoint {
        uv: sphere_uv(d),
        dpdu,
        dpdv,
        uv_per_area: if area > 0.0 { 1.0 / area } else { 0.0 },
    }
}

/// Tangent, bitangent and normal for tangent-space normal maps: the tangent along dp/du
/// made orthogonal to the shading normal, the bitangent `n x t` turned toward dp/dv
/// (MikkTSpace's per-corner sign, here per triangle).
fn tangent_frame(n: Vec3, dpdu: Vec3, dpdv: Vec3) -> [Vec3; 3] {
    let t = (dpdu - n * n.dot(dpdu))
        .try_normalize()
        .unwrap_or_else(|| n.any_orthonormal_vector());
    let b = n.cross(t);
    let b = if b.dot(dpdv) < 0.0 { -b } else { b };
    [t, b, n]
}

/// The frame of a mesh's own tangent `t` about the shading normal `n`: the tangent made
/// orthogonal to `n`, the bitangent `t.w * (n x t)` (glTF's definition); `None` where the
/// tangent is parallel to `n`.
fn mesh_tangent_frame(n: Vec3, t: Vec4) -> Option<[Vec3; 3]> {
    let along = t.truncate();
    let tangent = (along - n * n.dot(along)).try_normalize()?;
    let sign = if t.w < 0.0 { -1.0 } else { 1.0 };
    Some([tangent, n.cross(tangent) * sign, n])
}

/// Sets `si`'s shading normal to the tangent-space normal `t` in `frame`, kept on the
/// geometric normal's side.
fn bend_normal(si: &mut SurfaceInteraction, frame: [Vec3; 3], t: Vec3) {
    let n = frame[0] * t.x + frame[1] * t.y + frame[2] * t.z;
    if let Some(n) = n.try_normalize() {
        si.ns = if n.dot(si.ng) < 0.0 {
            (n - si.ng * (2.0 * n.dot(si.ng))).normalize()
        } else {
            n
        };
    }
}

/// Bends `si`'s shading normal by the slope of the height map `height` at `uv`: the height
/// change over one texel (`texel`: a texel's size in uv) times `scale` is the slope along the
/// tangent and bitangent of `frame`, so a bump map looks the same at any scene scale (the
/// MTL `-bm` convention of common viewers, not a displacement in world units).
fn bump(
    si: &mut SurfaceInteraction,
    [t, b, n]: [Vec3; 3],
    uv: Vec2,
    texel: Vec2,
    height: impl Fn(Vec2) -> f32,
    scale: f32,
) {
    let h0 = height(uv);
    let du = height(uv + Vec2::new(texel.x, 0.0)) - h0;
    let dv = height(uv + Vec2::new(0.0, texel.y)) - h0;
    let bent = (n - (t * du + b * dv) * scale).normalize_or_zero();
    if bent != Vec3::ZERO && bent.dot(si.ng) > 0.0 {
        si.ns = bent;
    }
}

#[cfg(test)]
#[path = "texturing_tests.rs"]
mod tests;

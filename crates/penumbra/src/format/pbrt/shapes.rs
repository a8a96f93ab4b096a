//! `Shape`: triangle meshes (`trianglemesh`, `plymesh`, `bilinearmesh`, split into
//! triangles) and the analytic `sphere`, `disk` and `cylinder`; object definitions and their
//! instances.

use super::params::{ParamType, Params};
use super::{Fail, Problem, Reader};
use crate::format::mesh::{MeshData, NO_NORMAL, NO_UV};
use crate::geometry::{PartialSphere, TriangleMesh};
use crate::material::{AlphaMode, Material};
use crate::math::{Transform, Vec2, Vec3};
use glam::{DMat3, DMat4, DVec3};

/// An analytic shape in pbrt's object space.
#[derive(Clone, Copy, Debug)]
pub(super) enum Analytic {
    /// About the origin, clipped to `zmin..zmax` and azimuths `0..phimax` (degrees) as
    /// pbrt-v4 clips it (the builder clamps as pbrt does).
    Sphere {
        radius: f32,
        zmin: f32,
        zmax: f32,
        phimax: f32,
    },
    /// In the plane z = height, facing +z.
    Disk {
        height: f32,
        radius: f32,
        inner_radius: f32,
        /// Degrees, in 0..=360.
        phimax: f32,
    },
    /// Along z from zmin to zmax, without caps, over azimuths `0..phimax` (degrees).
    Cylinder {
        radius: f32,
        zmin: f32,
        zmax: f32,
        phimax: f32,
    },
}

/// A shape of an object definition.
#[derive(Clone, Debug)]
enum Defined {
    /// A mesh stored in the definition's space, placed by each instance.
    Mesh { mesh: u32, material: u32 },
    /// An analytic shape, added again for each instance.
    Analytic(Box<DefinedAnalytic>),
}

/// An analytic shape of an object definition with the state it was given in.
#[derive(Clone, Debug)]
struct DefinedAnalytic {
    shape: Analytic,
    ctm: DMat4,
    reverse: bool,
    material: Material,
}

/// What `ObjectBegin` ... `ObjectEnd` defined.
#[derive(Clone, Debug, Default)]
pub(super) struct ObjectDefinition {
    shapes: Vec<Defined>,
}

impl Reader {
    /// `Shape "kind"` with its parameters.
    pub(super) fn shape(
        &mut self,
        kind: &str,
        params: &Params,
        line: usize,
    ) -> Result<(), Problem> {
        let mut material = self.state.material;
        if params.get("alpha").is_some() {
            match params.float("alpha", 1.0) {
                Ok(a) if a < 1.0 => {
                    material.opacity = a.max(0.0) as f32;
                    material.alpha_mode = AlphaMode::Blend;
                }
                Ok(_) => {}
                Err(_) => self.unsupported(
                    "alpha texture",
                    line,
                    "Shape: alpha textures are not read; the shape is opaque",
                ),
            }
        }
        if self.defining.is_some() {
            if self.state.area_light.is_some() {
                self.note_once(
                    "instanced area light",
                    line,
                    "area lights inside ObjectBegin do not emit (as in pbrt-v4)".to_string(),
                );
            }
        } else if let Some((radiance, two_sided)) = self.state.area_light {
            material.emission = radiance;
            material.two_sided_emission = two_sided;
        }
        match kind {
            "trianglemesh" | "bilinearmesh" => {
                let data = mesh_params(kind, params, line)?;
                self.place_mesh(data, material, kind, line)
            }
            "plymesh" => {
                let name = params
                    .string("filename", ParamType::String)?
                    .ok_or_else(|| Fail::at(line, "plymesh needs \"string filename\"".into()))?;
                let path = self.resolve(name);
                if params.get("displacement").is_some() {
                    self.unsupported("displacement", line, "plymesh: displacement is not applied");
                }
                let _ = params.float("edgelength", 1.0);
                self.builder.record_file(&path);
                let data = crate::format::ply::load(&path).map_err(|e| match e {
                    crate::Error::Read { source, .. } => Problem::At(Fail::at(
                        line,
                        format!("cannot read {}: {source}", path.display()),
                    )),
                    other => Problem::Done(other),
                })?;
                self.warnings.extend(data.warnings.iter().cloned());
                self.place_mesh(data, material, &path.display().to_string(), line)
            }
            "sphere" | "disk" | "cylinder" => {
                let shape = analytic_params(self, kind, params, line)?;
                let (ctm, reverse) = (self.state.ctm, self.state.reverse);
                match &mut self.defining {
                    Some((_, def)) => {
                        def.shapes.push(Defined::Analytic(Box::new(DefinedAnalytic {
                            shape,
                            ctm,
                            reverse,
                            material,
                        })));
                        Ok(())
                    }
                    None => self.analytic(shape, self.mirror * ctm, ctm, reverse, material, line),
                }
            }
            other => {
                self.unsupported(
                    &format!("shape {other}"),
                    line,
                    &format!("Shape \"{other}\" is not rendered"),
                );
                params.skip_all();
                Ok(())
            }
        }
    }

    /// Stores `data` (pbrt object space) under the current transform: in world space, or in
    /// the definition's space inside `ObjectBegin`.
    fn place_mesh(
        &mut self,
        data: MeshData,
        material: Material,
        name: &str,
        line: usize,
    ) -> Result<(), Problem> {
        let defining = self.defining.is_some();
        let to = if defining {
            self.state.ctm
        } else {
            self.mirror * self.state.ctm
        };
        let mesh = oriented_mesh(data, to, self.state.reverse).map_err(|m| Fail::at(line, m))?;
        let material = self.builder.material(material);
        let id = self.builder.mesh(mesh, Vec::new(), name);
        match &mut self.defining {
            Some((_, def)) => def.shapes.push(Defined::Mesh { mesh: id, material }),
            None => self
                .builder
                .instance(id, &Transform::IDENTITY, material)
                .map_err(|e| Fail::at(line, e.to_string()))?,
        }
        Ok(())
    }

    /// Adds an analytic shape under `to_world` (penumbra world); `ctm` is pbrt's transform,
    /// which decides which way pbrt's surface faces.
    fn analytic(
        &mut self,
        shape: Analytic,
        to_world: DMat4,
        ctm: DMat4,
        reverse: bool,
        material: Material,
        line: usize,
    ) -> Result<(), Problem> {
        // pbrt's normal is the cross product of the world-space derivatives, flipped by
        // ReverseOrientation: a mirroring transform turns it inward.
        let inward = reverse ^ (ctm.determinant() < 0.0);
        let bad = |e: crate::scene::BuildError| Fail::at(line, e.to_string());
        let transform = |m: DMat4| {
            Transform::from_matrix(m)
                .ok_or_else(|| Fail::at(line, "the shape's transform is singular".to_string()))
        };
        let id = self.builder.material(material);
        match shape {
            Analytic::Sphere {
                radius,
                zmin,
                zmax,
                phimax,
            } => {
                self.note_inward(inward, &material, "spheres", line);
                // Clipped or not (a whole one becomes a plain sphere, bit for bit as before),
                // about penumbra's +y, which the turn makes pbrt's +z: pbrt's azimuth
                // atan2(y, x) is then the primitives' atan2(-z, x).
                let m = to_world * DMat4::from_rotation_x(std::f64::consts::FRAC_PI_2);
                let whole = !(radius > 0.0)
                    || PartialSphere::new(Vec3::ZERO, radius, zmin, zmax, phimax).is_whole();
                let done = match whole {
                    true => self
                        .builder
                        .sphere(Vec3::ZERO, radius, &transform(to_world)?, id),
                    false => self.builder.partial_sphere(
                        Vec3::ZERO,
                        radius,
                        zmin,
                        zmax,
                        phimax,
                        &transform(m)?,
                        id,
                    ),
                };
                match done {
                    Err(crate::scene::BuildError::EmptyPartialSphere(..)) => self.note_once(
                        "empty sphere",
                        line,
                        "a sphere whose zmin/zmax/phimax keep no area (phimax <= 0 or zmin = \
                         zmax after pbrt's clamps) draws nothing, as in pbrt-v4, and is left out"
                            .to_string(),
                    ),
                    other => other.map_err(bad)?,
                }
            }
            Analytic::Disk {
                height,
                radius,
                inner_radius,
                phimax,
            } => {
                let n = if inward { -Vec3::Z } else { Vec3::Z };
                if !(phimax > 0.0) {
                    self.note_once(
                        "empty disk",
                        line,
                        "a disk with phimax <= 0 draws nothing, as in pbrt-v4, and is left out"
                            .to_string(),
                    );
                    return Ok(());
                }
                // penumbra carries it by the normal matrix, which keeps pbrt's facing; the
                // azimuth runs from pbrt's +x toward +y whichever way it faces.
                self.builder
                    .disk_sector(
                        (Vec3::new(0.0, 0.0, height), n, radius, inner_radius),
                        (Vec3::X, Vec3::Y),
                        phimax,
                        &transform(to_world)?,
                        id,
                    )
                    .map_err(bad)?;
            }
            Analytic::Cylinder {
                radius,
                zmin,
                zmax,
                phimax,
            } => {
                self.note_inward(inward, &material, "cylinders", line);
                // penumbra's cylinder stands on +y from its base: turned onto +z, which makes
                // its azimuth atan2(-z, x) pbrt's atan2(y, x).
                let onto_z = DMat4::from_rotation_x(std::f64::consts::FRAC_PI_2);
                let m =
                    to_world * DMat4::from_translation(DVec3::new(0.0, 0.0, zmin as f64)) * onto_z;
                let (h, t) = (zmax - zmin, transform(m)?);
                let done = match phimax >= 360.0 {
                    true => self.builder.cylinder(Vec3::ZERO, radius, h, true, &t, id),
                    false if phimax > 0.0 => {
                        self.builder
                            .partial_cylinder(Vec3::ZERO, radius, h, phimax, &t, id)
                    }
                    false => {
                        self.note_once(
                            "empty cylinder",
                            line,
                            "a cylinder with phimax <= 0 draws nothing, as in pbrt-v4, and is \
                             left out"
                                .to_string(),
                        );
                        Ok(())
                    }
                };
                done.map_err(bad)?;
            }
        }
        Ok(())
    }

    fn note_inward(&mut self, inward: bool, m: &Material, what: &str, line: usize) {
        // A two-sided emitter emits alike on both sides, so only its side is lost.
        let one_sided_emitter = m.emission != Vec3::ZERO && !m.two_sided_emission;
        if inward && (m.is_dielectric() || one_sided_emitter) {
            self.note_once(
                &format!("inward {what}"),
                line,
                format!(
                    "pbrt's {what} face inward under ReverseOrientation or a mirroring \
                     transform; penumbra's face outward (warned once)"
                ),
            );
        }
    }

    /// `ObjectBegin "name"`.
    pub(super) fn object_begin(&mut self, name: String, line: usize) -> Result<(), Fail> {
        if self.defining.is_some() {
            return Err(Fail::at(
                line,
                "ObjectBegin inside another ObjectBegin".to_string(),
            ));
        }
        self.open_object(line)?;
        self.defining = Some((name, ObjectDefinition::default()));
        Ok(())
    }

    /// `ObjectEnd`.
    pub(super) fn object_end(&mut self, line: usize) -> Result<(), Fail> {
        if self.defining.is_none() {
            return Err(Fail::at(line, "ObjectEnd without ObjectBegin".to_string()));
        }
        self.close(super::Block::Object, line)?;
        let (name, def) = self.defining.take().expect("checked above");
        self.objects.insert(name, def);
        Ok(())
    }

    /// `ObjectInstance "name"`: the definition's meshes placed under the current transform,
    /// its analytic shapes added again.
    pub(super) fn object_instance(&mut self, name: &str, line: usize) -> Result<(), Problem> {
        if self.defining.is_some() {
            return Err(Fail::at(line, "ObjectInstance inside ObjectBegin".to_string()).into());
        }
        let def = self
            .objects
            .get(name)
            .cloned()
            .ok_or_else(|| Fail::at(line, format!("no object named \"{name}\"")))?;
        let ctm = self.state.ctm;
        for shape in def.shapes {
            match shape {
                Defined::Mesh { mesh, material } => {
                    let t = Transform::from_matrix(self.mirror * ctm).ok_or_else(|| {
                        Fail::at(line, "the instance's transform is singular".to_string())
                    })?;
                    self.builder
                        .instance(mesh, &t, material)
                        .map_err(|e| Fail::at(line, e.to_string()))?;
                }
                Defined::Analytic(a) => {
                    let ctm = ctm * a.ctm;
                    self.analytic(a.shape, self.mirror * ctm, ctm, a.reverse, a.material, line)?;
                }
            }
        }
        Ok(())
    }
}

/// The parameters of a `sphere`, `disk` or `cylinder`.
fn analytic_params(
    _reader: &mut Reader,
    kind: &str,
    params: &Params,
    line: usize,
) -> Result<Analytic, Fail> {
    let radius = params.float("radius", 1.0)? as f32;
    let phimax = params.float("phimax", 360.0)?;
    Ok(match kind {
        // pbrt's defaults are -radius and radius; any value beyond them is clamped.
        "sphere" => Analytic::Sphere {
            radius,
            zmin: params.float("zmin", -(radius as f64))? as f32,
            zmax: params.float("zmax", radius as f64)? as f32,
            phimax: phimax as f32,
        },
        "disk" => Analytic::Disk {
            height: params.float("height", 0.0)? as f32,
            radius,
            // pbrt-v4 keeps it as given; a hole at least as large as the disk is refused
            // where the disk is added.
            inner_radius: params.float("innerradius", 0.0)? as f32,
            // Clamped as pbrt-v4 clamps it.
            phimax: phimax.clamp(0.0, 360.0) as f32,
        },
        _ => {
            let (z0, z1) = (params.float("zmin", -1.0)?, params.float("zmax", 1.0)?);
            // pbrt-v4 orders them; equal ones would make a cylinder of no height.
            let (zmin, zmax) = (z0.min(z1), z0.max(z1));
            if !(zmax > zmin) {
                return Err(Fail::at(
                    line,
                    format!("cylinder zmin {z0} and zmax {z1} give it no height"),
                ));
            }
            Analytic::Cylinder {
                radius,
                zmin: zmin as f32,
                zmax: zmax as f32,
                phimax: phimax as f32,
            }
        }
    })
}

/// The mesh of a `trianglemesh` or `bilinearmesh` (patches split along their p00-p11
/// diagonal into two triangles).
fn mesh_params(kind: &str, params: &Params, line: usize) -> Result<MeshData, Fail> {
    let per = if kind == "trianglemesh" { 3 } else { 4 };
    let p = params
        .numbers("P", ParamType::Point3)?
        .ok_or_else(|| Fail::at(line, format!("{kind} needs \"point3 P\"")))?;
    let positions: Vec<Vec3> = p
        .chunks_exact(3)
        .map(|c| DVec3::new(c[0], c[1], c[2]).as_vec3())
        .collect();
    let indices: Vec<u32> = match params.numbers("indices", ParamType::Integer)? {
        Some(i) => i
            .iter()
            .map(|&v| {
                (v >= 0.0 && (v as usize) < positions.len())
                    .then_some(v as u32)
                    .ok_or_else(|| {
                        Fail::at(
                            line,
                            format!("index {v} is out of range ({} vertices)", positions.len()),
                        )
                    })
            })
            .collect::<Result<_, _>>()?,
        None if positions.len() == per => (0..per as u32).collect(),
        None => {
            return Err(Fail::at(
                line,
                format!(
                    "{kind} needs \"integer indices\" (it has {} vertices)",
                    positions.len()
                ),
            ))
        }
    };
    if !indices.len().is_multiple_of(per) {
        return Err(Fail::at(
            line,
            format!(
                "{} indices: {kind} takes a multiple of {per}",
                indices.len()
            ),
        ));
    }
    let triangles: Vec<[u32; 3]> = if per == 3 {
        indices
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect()
    } else {
        indices
            .chunks_exact(4)
            .flat_map(|c| [[c[0], c[1], c[3]], [c[0], c[3], c[2]]])
            .collect()
    };
    let per_vertex = |name: &str, values: Option<&[f64]>, arity: usize| -> Result<bool, Fail> {
        match values {
            Some(v) if v.len() / arity != positions.len() => Err(Fail::at(
                line,
                format!(
                    "\"{name}\" has {} values for {} vertices",
                    v.len() / arity,
                    positions.len()
                ),
            )),
            Some(_) => Ok(true),
            None => Ok(false),
        }
    };
    let n = params.numbers("N", ParamType::Normal)?;
    let mut data = MeshData {
        triangles,
        ..MeshData::default()
    };
    if per_vertex("N", n, 3)? {
        data.normals = n
            .unwrap_or_default()
            .chunks_exact(3)
            .map(|c| DVec3::new(c[0], c[1], c[2]).as_vec3())
            .collect();
        data.triangle_normals = data.triangles.clone();
    }
    let uv = match params.numbers("uv", ParamType::Point2)? {
        Some(uv) => Some(uv),
        None => params.numbers("st", ParamType::Point2)?,
    };
    if per_vertex("uv", uv, 2)? {
        data.uvs = uv
            .unwrap_or_default()
            .chunks_exact(2)
            .map(|c| Vec2::new(c[0] as f32, c[1] as f32))
            .collect();
        data.triangle_uvs = data.triangles.clone();
    }
    for ignored in ["S", "faceIndices", "emission"] {
        params.get(ignored);
    }
    data.positions = positions;
    Ok(data)
}

/// `data` under `to`, each triangle wound so that its counter-clockwise side is pbrt's
/// front: the side of its shading normals where it has them, else its geometric normal
/// flipped by `reverse` and by a transform that swaps handedness.
fn oriented_mesh(data: MeshData, to: DMat4, reverse: bool) -> Result<TriangleMesh, String> {
    let det = to.determinant();
    if !(det.is_finite() && det != 0.0) {
        return Err("the mesh's transform is singular or not finite".to_string());
    }
    let flip_all = reverse ^ (det < 0.0);
    let normal_matrix = DMat3::from_mat4(to).inverse().transpose();
    let positions: Vec<Vec3> = data
        .positions
        .iter()
        .map(|p| to.transform_point3(p.as_dvec3()).as_vec3())
        .collect();
    if positions.iter().any(|p| !p.is_finite()) {
        return Err("a vertex is not finite under the transform".to_string());
    }
    let normals: Vec<Vec3> = data
        .normals
        .iter()
        .map(|n| (normal_matrix * n.as_dvec3()).as_vec3())
        .collect();
    if normals.iter().any(|n| !n.is_finite()) || data.uvs.iter().any(|t| !t.is_finite()) {
        return Err("a normal or texture coordinate is not finite in single precision".to_string());
    }
    let count = positions.len() as u32;
    if let Some(bad) = data.triangles.iter().flatten().find(|&&i| i >= count) {
        return Err(format!(
            "vertex index {bad} is out of range ({count} vertices)"
        ));
    }
    let mut tm = TriangleMesh {
        positions,
        normals,
        uvs: data.uvs,
        ..TriangleMesh::default()
    };
    for (t, &[a, b, c]) in data.triangles.iter().enumerate() {
        let ns = data
            .triangle_normals
            .get(t)
            .filter(|n| n[0] != NO_NORMAL)
            .map(|n| {
                n.iter()
                    .map(|&i| tm.normals.get(i as usize).copied().unwrap_or(Vec3::ZERO))
                    .sum::<Vec3>()
            });
        let [pa, pb, pc] = [a, b, c].map(|i| tm.positions[i as usize]);
        let ng = (pb - pa).cross(pc - pa);
        let flip = match ns {
            Some(ns) if ns != Vec3::ZERO => ng.dot(ns) < 0.0,
            _ => flip_all,
        };
        let wind = |[x, y, z]: [u32; 3]| if flip { [x, z, y] } else { [x, y, z] };
        tm.indices.push(wind([a, b, c]));
        if let Some(n) = data.triangle_normals.get(t) {
            tm.normal_indices.push(wind(*n));
        }
        if let Some(uv) = data.triangle_uvs.get(t) {
            let _ = NO_UV;
            tm.uv_indices.push(wind(*uv));
        }
    }
    Ok(tm)
}

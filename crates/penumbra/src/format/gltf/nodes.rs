//! A glTF scene's node hierarchy: each node's world transform (TRS or matrix, composed from
//! the root), the meshes it places (as instances of one stored mesh per glTF mesh), its camera
//! and its `KHR_lights_punctual` light.

use super::materials::MaterialInfo;
use super::{GltfError, Reading};
use crate::light::Light;
use crate::math::{Transform, Vec3};
use crate::scene::SceneBuilder;
use glam::{DMat4, DVec3};
use std::collections::HashMap;

/// The deepest node hierarchy read (a chain of parents and children).
pub const MAX_NODE_DEPTH: usize = 1024;

/// A camera as a node places it.
#[derive(Clone, Debug)]
pub(crate) struct PlacedCamera {
    /// The camera's name, else its node's.
    pub name: Option<String>,
    /// The node's name.
    pub node_name: Option<String>,
    /// Eye, target and up in world space.
    pub from: Vec3,
    pub at: Vec3,
    pub up: Vec3,
    pub projection: Projection,
}

/// A camera's projection, in the units penumbra's cameras take.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Projection {
    /// Vertical field of view in degrees, and the aspect ratio if the file gives one.
    Perspective { fovy: f32, aspect: Option<f32> },
    /// Half the width and height of the view, in world units (glTF's `xmag`, `ymag`).
    Orthographic { xmag: f32, ymag: f32 },
}

/// What walking the nodes has found beyond the geometry it adds.
#[derive(Default)]
pub(crate) struct Walk {
    pub(crate) cameras: Vec<PlacedCamera>,
    /// The number of punctual lights placed.
    pub(crate) lights: usize,
    meshes: HashMap<usize, Option<u32>>,
    visited: Vec<bool>,
}

impl Reading<'_> {
    /// Adds what the nodes of `scene` place, under `root` (the identity for a file rendered
    /// by itself; the current transform of a `.test` file's `gltf` command).
    pub(super) fn walk(
        &mut self,
        builder: &mut SceneBuilder,
        scene: &gltf::Scene,
        materials: &[MaterialInfo],
        root: DMat4,
    ) -> Result<Walk, GltfError> {
        let mut walk = Walk {
            visited: vec![false; self.doc.nodes().len()],
            ..Walk::default()
        };
        for node in scene.nodes() {
            self.node(builder, &node, root, materials, &mut walk, 0)?;
        }
        Ok(walk)
    }

    fn node(
        &mut self,
        builder: &mut SceneBuilder,
        node: &gltf::Node,
        parent: DMat4,
        materials: &[MaterialInfo],
        walk: &mut Walk,
        depth: usize,
    ) -> Result<(), GltfError> {
        let at = format!("nodes[{}]", node.index());
        // glTF's hierarchies are disjoint trees: a node reached twice is its own ancestor
        // (a cycle) or has two parents, and either would multiply the work without bound.
        if std::mem::replace(&mut walk.visited[node.index()], true) {
            return Err(GltfError::at(
                &at,
                "is reached twice: the node hierarchy has a cycle or a node with two parents \
                 (glTF's are trees)"
                    .to_string(),
            ));
        }
        if depth >= MAX_NODE_DEPTH {
            return Err(GltfError::at(
                &at,
                format!("the node hierarchy is deeper than {MAX_NODE_DEPTH} levels"),
            ));
        }
        let local = node_matrix(node);
        if !local.is_finite() {
            return Err(GltfError::at(
                &at,
                "its transform is not finite".to_string(),
            ));
        }
        let world = parent * local;
        if let Some(mesh) = node.mesh() {
            if node.skin().is_some() {
                self.note_once(
                    "skin",
                    "skins are not applied: skinned meshes are drawn in their bind pose"
                        .to_string(),
                );
            }
            let id = match walk.meshes.get(&mesh.index()) {
                Some(&id) => id,
                None => {
                    let id = self.mesh(builder, &mesh, materials)?;
                    walk.meshes.insert(mesh.index(), id);
                    id
                }
            };
            if let Some(id) = id {
                match Transform::from_matrix(world) {
                    Some(t) => builder
                        .instance(id, &t, 0)
                        .map_err(|e| GltfError::at(&at, e.to_string()))?,
                    None => self.warn(format!(
                        "{at}: its world transform is singular (a zero scale): its mesh is \
                         not drawn"
                    )),
                }
            }
        }
        if let Some(camera) = node.camera() {
            if let Some(c) = placed_camera(&camera, node, world) {
                walk.cameras.push(c);
            } else {
                self.warn(format!(
                    "{at}: its camera's transform or projection is unusable"
                ));
            }
        }
        if let Some(light) = node.light() {
            self.light(builder, &light, world, &at)?;
            walk.lights += 1;
        }
        for child in node.children() {
            self.node(builder, &child, world, materials, walk, depth + 1)?;
        }
        Ok(())
    }

    /// Adds a `KHR_lights_punctual` light placed by `world` (intensity in candela taken as
    /// W/sr, in lux as W/m^2, as the Khronos sample viewer does; a spot's falloff is the
    /// extension's, `Light::Spot`'s).
    fn light(
        &mut self,
        builder: &mut SceneBuilder,
        light: &gltf::khr_lights_punctual::Light,
        world: DMat4,
        at: &str,
    ) -> Result<(), GltfError> {
        use gltf::khr_lights_punctual::Kind;
        let color = Vec3::from(light.color()) * light.intensity();
        let position = world.transform_point3(DVec3::ZERO).as_vec3();
        // Lights shine along their node's -Z.
        let shine = world
            .transform_vector3(DVec3::NEG_Z)
            .normalize_or_zero()
            .as_vec3();
        if light.range().is_some() {
            self.note_once(
                "range",
                "KHR_lights_punctual `range` is ignored: lights fall off with the inverse \
                 square of distance everywhere"
                    .to_string(),
            );
        }
        let l = match light.kind() {
            Kind::Directional => {
                if shine == Vec3::ZERO {
                    return Err(GltfError::at(at, "its light has no direction".to_string()));
                }
                Light::Directional {
                    direction: -shine,
                    color,
                }
            }
            Kind::Point => Light::Point {
                position,
                color,
                attenuation: Vec3::Z,
            },
            Kind::Spot {
                inner_cone_angle,
                outer_cone_angle,
            } => Light::Spot {
                position,
                direction: shine,
                color,
                cos_inner: inner_cone_angle.cos(),
                cos_outer: outer_cone_angle.cos(),
                falloff: crate::light::SpotFalloff::Gltf,
            },
        };
        builder.light(l).map_err(|e| {
            GltfError::at(
                &format!("{at}.extensions.KHR_lights_punctual"),
                e.to_string(),
            )
        })
    }
}

/// A node's local transform: its matrix, or translation x rotation x scale.
fn node_matrix(node: &gltf::Node) -> DMat4 {
    match node.transform() {
        gltf::scene::Transform::Matrix { matrix } => {
            DMat4::from_cols_array_2d(&matrix.map(|c| c.map(f64::from)))
        }
        gltf::scene::Transform::Decomposed {
            translation,
            rotation,
            scale,
        } => {
            let r = glam::DQuat::from_array(rotation.map(f64::from));
            // A quaternion off unit length would scale; the specification requires unit ones.
            let r = if r.length_squared() > 0.0 {
                r.normalize()
            } else {
                glam::DQuat::IDENTITY
            };
            DMat4::from_scale_rotation_translation(
                DVec3::from_array(scale.map(f64::from)),
                r,
                DVec3::from_array(translation.map(f64::from)),
            )
        }
    }
}

/// `camera` as `node` places it under `world` (glTF cameras look down their -Z, +Y up).
fn placed_camera(camera: &gltf::Camera, node: &gltf::Node, world: DMat4) -> Option<PlacedCamera> {
    let from = world.transform_point3(DVec3::ZERO);
    let forward = world.transform_vector3(DVec3::NEG_Z).try_normalize()?;
    let up = world.transform_vector3(DVec3::Y).try_normalize()?;
    let projection = match camera.projection() {
        gltf::camera::Projection::Perspective(p) => Projection::Perspective {
            fovy: p.yfov().to_degrees(),
            aspect: p.aspect_ratio(),
        },
        gltf::camera::Projection::Orthographic(o) => Projection::Orthographic {
            xmag: o.xmag().abs(),
            ymag: o.ymag().abs(),
        },
    };
    Some(PlacedCamera {
        name: camera.name().map(str::to_string),
        node_name: node.name().map(str::to_string),
        from: from.as_vec3(),
        at: (from + forward).as_vec3(),
        up: up.as_vec3(),
        projection,
    })
}

//! The builder's analytic primitives other than whole spheres: cylinders, cones, boxes,
//! disks, partial spheres (an object-space shape under its transform) and planar polygons
//! (world space).

use super::*;

impl SceneBuilder {
    /// Adds a cylinder of `radius` and `height` along +y from the base centre `base`
    /// (object space) under `to_world`; `open` leaves out its caps.
    pub fn cylinder(
        &mut self,
        base: Vec3,
        radius: f32,
        height: f32,
        open: bool,
        to_world: &Transform,
        material: u32,
    ) -> Result<(), BuildError> {
        let geom = cylinder_geom(base, radius, height, open, std::f32::consts::TAU)?;
        self.primitive(geom, to_world, material)
    }

    /// Adds an open cylinder as [`SceneBuilder::cylinder`] cut to the azimuths
    /// `0..phi_max_degrees` about +y (`atan2(-z, x)`): pbrt-v4's `cylinder` with `phimax`,
    /// clamped to [0, 360] as pbrt clamps it. 360 adds the whole tube; nothing kept (0) is an
    /// error.
    pub fn partial_cylinder(
        &mut self,
        base: Vec3,
        radius: f32,
        height: f32,
        phi_max_degrees: f32,
        to_world: &Transform,
        material: u32,
    ) -> Result<(), BuildError> {
        if !phi_max_degrees.is_finite() {
            return Err(BuildError::NotFinite("cylinder phimax"));
        }
        let phi_max = phi_max_degrees.clamp(0.0, 360.0).to_radians();
        if !(phi_max > 0.0) {
            return Err(BuildError::BadSize("cylinder phimax", phi_max_degrees));
        }
        if phi_max >= std::f32::consts::TAU {
            return self.cylinder(base, radius, height, true, to_world, material);
        }
        let geom = cylinder_geom(base, radius, height, true, phi_max)?;
        self.primitive(geom, to_world, material)
    }

    /// Adds a cone of base `radius` about `base` with its apex `height` above it on +y
    /// (object space) under `to_world`; `open` leaves out its base disk.
    pub fn cone(
        &mut self,
        base: Vec3,
        radius: f32,
        height: f32,
        open: bool,
        to_world: &Transform,
        material: u32,
    ) -> Result<(), BuildError> {
        finite(base, "cone base")?;
        positive("cone radius", radius)?;
        positive("cone height", height)?;
        let geom = Geom::Cone(crate::geometry::Cone {
            base,
            radius,
            height,
            open,
        });
        self.primitive(geom, to_world, material)
    }

    /// Adds the box between corners `min` and `max` (object space) under `to_world`.
    pub fn cuboid(
        &mut self,
        min: Vec3,
        max: Vec3,
        to_world: &Transform,
        material: u32,
    ) -> Result<(), BuildError> {
        finite(min, "box corner")?;
        finite(max, "box corner")?;
        if !min.cmplt(max).all() || !(max - min).is_finite() {
            return Err(BuildError::BadBox(min, max));
        }
        let geom = Geom::Cuboid(crate::geometry::Cuboid { min, max });
        self.primitive(geom, to_world, material)
    }

    /// Adds a disk about `center` facing `normal` (normalised here) of `radius` (object
    /// space) under `to_world`.
    pub fn disk(
        &mut self,
        center: Vec3,
        normal: Vec3,
        radius: f32,
        to_world: &Transform,
        material: u32,
    ) -> Result<(), BuildError> {
        self.annulus(center, normal, radius, 0.0, to_world, material)
    }

    /// [`SceneBuilder::disk`] with a hole of `inner_radius` about its centre (pbrt-v4's
    /// `innerradius`), `0 <= inner_radius < radius`.
    pub fn annulus(
        &mut self,
        center: Vec3,
        normal: Vec3,
        radius: f32,
        inner_radius: f32,
        to_world: &Transform,
        material: u32,
    ) -> Result<(), BuildError> {
        let disk = self.checked_disk(center, normal, radius, inner_radius)?;
        self.primitive(Geom::Disk(disk), to_world, material)
    }

    /// [`SceneBuilder::annulus`] cut to the sector of azimuths `0..phi_max_degrees` from
    /// `tangent` toward `bitangent` (orthogonal unit vectors in the disk's plane, object
    /// space): pbrt-v4's `disk` with `phimax`, `0 < phi_max_degrees <= 360`.
    #[allow(clippy::too_many_arguments)]
    pub fn disk_sector(
        &mut self,
        (center, normal, radius, inner_radius): (Vec3, Vec3, f32, f32),
        (tangent, bitangent): (Vec3, Vec3),
        phi_max_degrees: f32,
        to_world: &Transform,
        material: u32,
    ) -> Result<(), BuildError> {
        let disk = self
            .checked_disk(center, normal, radius, inner_radius)?
            .with_sector(tangent, bitangent, phi_max_degrees.to_radians())
            .ok_or(BuildError::BadSector(phi_max_degrees))?;
        self.primitive(Geom::Disk(disk), to_world, material)
    }

    /// The disk of [`SceneBuilder::annulus`], its values checked.
    fn checked_disk(
        &self,
        center: Vec3,
        normal: Vec3,
        radius: f32,
        inner_radius: f32,
    ) -> Result<crate::geometry::Disk, BuildError> {
        finite(center, "disk centre")?;
        let normal = normal
            .try_normalize()
            .filter(|n| n.is_finite())
            .ok_or(BuildError::BadNormal)?;
        positive("disk radius", radius)?;
        crate::geometry::Disk::new(center, normal, radius)
            .with_inner_radius(inner_radius)
            .ok_or(BuildError::BadInnerRadius(inner_radius, radius))
    }

    /// Adds the sphere of `radius` about `center` clipped to the heights `y_min..y_max`
    /// (relative to the centre, along +y) and the azimuths `0..phi_max_degrees` about +y
    /// (`atan2(-z, x)`, as a cylinder's), object space, under `to_world`: pbrt-v4's `sphere`
    /// with `zmin`, `zmax`, `phimax`, clamped as pbrt clamps them ([`PartialSphere::new`]).
    /// Clips that keep the whole sphere add a whole [`SceneBuilder::sphere`], with its fast
    /// paths; clips that keep no area are an error.
    #[allow(clippy::too_many_arguments)]
    pub fn partial_sphere(
        &mut self,
        center: Vec3,
        radius: f32,
        y_min: f32,
        y_max: f32,
        phi_max_degrees: f32,
        to_world: &Transform,
        material: u32,
    ) -> Result<(), BuildError> {
        check_sphere(center, radius)?;
        // Infinite heights are fine (clamped to the radius); NaN is not.
        if y_min.is_nan() || y_max.is_nan() {
            return Err(BuildError::NotFinite("partial sphere height"));
        }
        if !phi_max_degrees.is_finite() {
            return Err(BuildError::NotFinite("partial sphere phimax"));
        }
        let s = PartialSphere::new(center, radius, y_min, y_max, phi_max_degrees);
        if s.is_whole() {
            return self.sphere(center, radius, to_world, material);
        }
        if !(s.area() > 0.0) {
            return Err(BuildError::EmptyPartialSphere(
                s.y_min,
                s.y_max,
                s.phi_max.to_degrees(),
            ));
        }
        self.primitive(Geom::PartialSphere(s), to_world, material)
    }

    fn primitive(
        &mut self,
        geom: Geom,
        to_world: &Transform,
        material: u32,
    ) -> Result<(), BuildError> {
        finite_transform(to_world, "primitive transform")?;
        let object = Object {
            shape: Shape::Primitive(Primitive {
                geom,
                to_world: *to_world,
            }),
            material,
            motion: self.current_motion,
        };
        if !valid_bounds(&object.bounds(&[], &[], &[])) {
            return Err(BuildError::NotFinite("primitive extent in world space"));
        }
        self.objects.push(object);
        Ok(())
    }

    /// Adds a planar polygon of world-space `vertices` in order (counter-clockwise is
    /// front), convex or not; it must be simple (no edges crossing), planar (within 1e-4 of
    /// its size) and have area.
    pub fn polygon(&mut self, vertices: &[Vec3], material: u32) -> Result<(), BuildError> {
        let poly = Polygon::new(vertices)?;
        if !valid_bounds(&poly.bounds()) {
            return Err(BuildError::NotFinite("polygon extent"));
        }
        self.objects.push(Object {
            shape: Shape::Polygon(self.polygons.len() as u32),
            material,
            motion: self.current_motion,
        });
        self.polygons.push(poly);
        Ok(())
    }
}

/// A cylinder's shape, its values checked: [`SceneBuilder::cylinder`] and
/// [`SceneBuilder::partial_cylinder`] (`phi_max` in radians, 2 pi for the whole tube).
fn cylinder_geom(
    base: Vec3,
    radius: f32,
    height: f32,
    open: bool,
    phi_max: f32,
) -> Result<Geom, BuildError> {
    finite(base, "cylinder base")?;
    positive("cylinder radius", radius)?;
    positive("cylinder height", height)?;
    Ok(Geom::Cylinder(crate::geometry::Cylinder {
        base,
        radius,
        height,
        open,
        phi_max,
    }))
}

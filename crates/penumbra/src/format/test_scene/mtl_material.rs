//! How an MTL material (`format::mesh::MeshMaterial`) becomes a penumbra [`Material`].
//!
//! - `Kd`, `Ks`, `Ns`, `Ke` set the diffuse, specular, Phong exponent and emission;
//! - `map_Kd`, `map_Ks` (sRGB) bind the diffuse and specular textures, replacing the
//!   constants; `map_d` (linear: its alpha where it has one, else its first channel) is a
//!   cut-out at 0.5; `d` / `Tr` below 1 make the surface stochastically transparent;
//!   `bump` / `map_Bump` bind a height map, `norm` a tangent-space normal map;
//! - `illum` 4, 6 and 7 (glass) make a dielectric of index `Ni` (1.5 when absent) tinted by
//!   `Tf`: with `Ni 1` a thin pane, which rays and shadow rays pass straight through,
//!   tinted;
//! - `Pr`, `Pm`, `map_Pr`, `map_Pm` (the common PBR extension) select `brdf pbr` with that
//!   roughness and metalness;
//! - `map_Ke` (sRGB) binds the emission map, replacing `Ke`: the surface's emitters are
//!   lit by it point by point (`scene/emission_maps.rs`);
//! - `map_Ns` (linear, its first channel) multiplies `Ns`, as the MTL specification says:
//!   the Phong exponent at a point is `Ns` times the texel (so `Ns` is the exponent where
//!   the map is white).

use super::ParserState;
use crate::error::Result;
use crate::format::mesh::{MapRef, MeshMaterial};
use crate::material::{AlphaMode, BrdfKind, Material, TextureSlot};
use crate::math::{Vec2, Vec3};
use crate::texture::{ColorSpace, Texture, Wrap};

impl ParserState {
    /// The material that `m` describes on top of `base` (the scene's state where the mesh is
    /// first placed). Texture files that cannot be decoded are errors naming the MTL line.
    pub(super) fn mtl_material(&mut self, base: Material, m: &MeshMaterial) -> Result<Material> {
        let mut mat = base;
        mat.diffuse = m.diffuse.unwrap_or(mat.diffuse);
        mat.specular = m.specular.unwrap_or(mat.specular);
        mat.shininess = m.shininess.unwrap_or(mat.shininess);
        mat.emission = m.emission.unwrap_or(mat.emission);
        if let Some(d) = m.dissolve.filter(|&d| d < 1.0) {
            mat.opacity = d;
            mat.alpha_mode = AlphaMode::Blend;
        }
        if matches!(m.illum, Some(4 | 6 | 7)) {
            mat.transmission = m.transmission_filter.unwrap_or(Vec3::ONE);
            mat.ior = m.ior.unwrap_or(crate::material::DEFAULT_IOR);
            // A pane's own colour is its tint; what it reflects is its Fresnel term.
            mat.diffuse = Vec3::ZERO;
            mat.specular = Vec3::ZERO;
            mat.opacity = 1.0;
        }
        if m.roughness.is_some()
            || m.metallic.is_some()
            || m.maps.roughness.is_some()
            || m.maps.metallic.is_some()
        {
            mat.brdf = BrdfKind::Pbr;
            mat.roughness = m.roughness.unwrap_or(1.0);
            mat.metallic = m.metallic.unwrap_or(0.0);
        }
        let maps = &m.maps;
        let (srgb, linear) = (ColorSpace::Srgb, ColorSpace::Linear);
        for (map, space, slot) in [
            (&maps.diffuse, srgb, &mut mat.maps.diffuse),
            (&maps.specular, srgb, &mut mat.maps.specular),
            (&maps.roughness, linear, &mut mat.maps.roughness),
            (&maps.metallic, linear, &mut mat.maps.metallic),
            (&maps.emission, srgb, &mut mat.maps.emission),
        ] {
            if let Some(r) = map {
                *slot = Some(self.mtl_texture(r, space)?);
            }
        }
        if let Some(r) = &maps.alpha {
            let mut slot = self.mtl_texture(r, linear)?;
            if self
                .builder
                .texture_at(slot.texture)
                .is_some_and(Texture::has_alpha)
            {
                slot.channel = 3;
            }
            mat.maps.alpha = Some(slot);
            mat.alpha_mode = AlphaMode::Mask(AlphaMode::DEFAULT_CUTOFF);
        }
        if let Some(r) = &maps.normal {
            mat.maps.normal = Some(self.mtl_texture(r, linear)?);
        } else if let Some(r) = &maps.bump {
            mat.maps.bump = Some(self.mtl_texture(r, linear)?);
            mat.maps.bump_scale = r.bump_multiplier;
        }
        if let Some(r) = &maps.shininess {
            mat.maps.shininess = Some(self.mtl_texture(r, linear)?);
        }
        Ok(mat)
    }

    /// The texture of map `r` decoded in `space`, with its `-s`, `-o` and `-clamp` options.
    fn mtl_texture(&mut self, r: &MapRef, space: ColorSpace) -> Result<TextureSlot> {
        let wrap = if r.clamp { Wrap::Clamp } else { Wrap::Repeat };
        let id = self
            .builder
            .image_texture_transformed(
                &r.path,
                space,
                wrap,
                Vec2::from(r.scale),
                Vec2::from(r.offset),
            )
            .map_err(|e| crate::error::Error::Parse {
                file: r.file.clone(),
                line: r.line,
                command: "texture".to_string(),
                message: e.to_string(),
            })?;
        Ok(TextureSlot::new(id))
    }
}

#[cfg(test)]
mod tests {
    use crate::format::test_scene::{load_str, ParseOptions};
    use crate::material::{AlphaMode, BrdfKind, Material};
    use crate::math::Vec3;

    /// The scene's materials from a one-triangle-per-material OBJ whose MTL is `mtl`.
    fn materials(mtl: &str, names: &[&str]) -> Vec<Material> {
        let dir = std::env::temp_dir().join(format!("penumbra-mtl-map-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("m.mtl"), mtl).unwrap();
        let mut obj = String::from("mtllib m.mtl\n");
        for (k, name) in names.iter().enumerate() {
            let x = 2.0 * k as f32;
            obj += &format!("v {x} 0 0\nv {} 0 0\nv {x} 1 0\nusemtl {name}\n", x + 1.0);
            obj += &format!("f {} {} {}\n", 3 * k + 1, 3 * k + 2, 3 * k + 3);
        }
        std::fs::write(dir.join("m.obj"), obj).unwrap();
        let text = format!(
            "size 4 4\ncamera 0 0 5 0 0 0 0 1 0 40\nmesh {}\n",
            dir.join("m.obj").display()
        );
        let scene = load_str("m.test", &text, ParseOptions { strict: true })
            .unwrap()
            .scene;
        scene.materials.clone()
    }

    #[test]
    fn map_ke_lights_the_faces_and_map_ns_scales_ns() {
        // A uniform map of each: map_Ns grey 128 (linear: 128/255) times Ns 100; map_Ke red
        // (sRGB 255: radiance 1), which makes the textured triangle a textured emitter.
        let dir = std::env::temp_dir().join(format!("penumbra-mtl-ke-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let solid = |name: &str, c: [u8; 3]| {
            image::RgbImage::from_pixel(2, 2, image::Rgb(c))
                .save(dir.join(name))
                .unwrap();
        };
        solid("ns.png", [128, 128, 128]);
        solid("ke.png", [255, 0, 0]);
        std::fs::write(
            dir.join("m.mtl"),
            "newmtl glow\nKd 0.5 0.5 0.5\nKs 0.2 0.2 0.2\nNs 100\nmap_Ns ns.png\nmap_Ke ke.png\n",
        )
        .unwrap();
        std::fs::write(
            dir.join("m.obj"),
            "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n\
             usemtl glow\nf 1/1 2/2 3/3\n",
        )
        .unwrap();
        let text = format!(
            "size 4 4\ncamera 0 0 5 0 0 0 0 1 0 40\nmesh {}\n",
            dir.join("m.obj").display()
        );
        let loaded = load_str("m.test", &text, ParseOptions { strict: true }).unwrap();
        assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
        let scene = loaded.scene;
        assert_eq!(scene.emitters.len(), 1);
        assert!(scene.emitters[0].is_textured());
        assert_eq!(scene.emitters[0].radiance, Vec3::X, "the map's mean");
        let ray = crate::math::Ray::new(Vec3::new(0.2, 0.3, 5.0), -Vec3::Z);
        let hit = scene.intersect(&ray).unwrap();
        let mut si = scene.surface(&ray, &hit);
        let m = scene.shade(&ray, &hit, &mut si, 0.0);
        assert!(
            (m.shininess - 100.0 * 128.0 / 255.0).abs() < 1e-3,
            "{}",
            m.shininess
        );
        assert_eq!(m.emission, Vec3::X);
        assert_eq!(scene.emitter_radiance(0, si.p), Vec3::X);
    }

    #[test]
    fn mtl_statements_select_the_materials_they_name() {
        let m = materials(
            "newmtl metal\nKd 0.9 0.5 0.2\nPm 1\nPr 0.4\n\
             newmtl pane\nillum 6\nTf 0.5 0.6 0.7\nNi 1\n\
             newmtl glass\nillum 7\nTf 1 1 1\nNi 1.45\n\
             newmtl veil\nKd 0.5 0.5 0.5\nd 0.25\n",
            &["metal", "pane", "glass", "veil"],
        );
        let find = |what: &str, f: &dyn Fn(&Material) -> bool| {
            *m.iter()
                .find(|m| f(m))
                .unwrap_or_else(|| panic!("{what}: {m:?}"))
        };
        let metal = find("Pr/Pm select brdf pbr", &|m| m.brdf == BrdfKind::Pbr);
        assert_eq!((metal.metallic, metal.roughness), (1.0, 0.4));
        assert_eq!(
            metal.diffuse,
            Vec3::new(0.9, 0.5, 0.2),
            "base colour from Kd"
        );
        let pane = find("illum 6 with Ni 1 is a pane", &|m| m.is_thin_pane());
        assert_eq!(pane.transmission, Vec3::new(0.5, 0.6, 0.7));
        let glass = find("illum 7 is glass", &|m| {
            m.is_dielectric() && !m.is_thin_pane()
        });
        assert_eq!(glass.ior, 1.45);
        let veil = find("d below 1 is an opacity", &|m| m.opacity < 1.0);
        assert_eq!((veil.opacity, veil.alpha_mode), (0.25, AlphaMode::Blend));
    }
}

//! Spectra to RGB: the named spectra research scenes use, blackbodies, sampled spectra, and
//! the photometric normalisation pbrt-v4 gives light spectra.
//!
//! pbrt-v4 divides a light's `scale` by the luminance of its spectrum (for an `rgb` value, of
//! the colour space's illuminant, whose rendered colour is the `rgb` itself), so a light of
//! any spectrum has the luminance of an `rgb [1 1 1]` light of the same `scale`. Here that
//! means: an `rgb` light keeps its numbers, and a blackbody or sampled light spectrum becomes
//! the linear sRGB colour of its chromaticity with luminance (Y) 1.

use super::params::SpectrumValue;
use crate::math::Vec3;

/// What a spectrum describes, which decides its normalisation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum SpectrumUse {
    /// Emitted light: normalised to luminance 1 (before `scale`).
    Light,
    /// A reflectance, an index of refraction or an absorption coefficient: as given.
    Surface,
}

/// The RGB of `value` for `usage`, or why there is none.
pub(super) fn rgb(value: &SpectrumValue, usage: SpectrumUse) -> Result<Vec3, String> {
    match value {
        SpectrumValue::Rgb([r, g, b]) => Ok(Vec3::new(*r as f32, *g as f32, *b as f32)),
        SpectrumValue::Constant(c) => Ok(Vec3::splat(*c as f32)),
        SpectrumValue::Blackbody(t) => {
            if !(*t > 0.0) {
                return Err(format!("blackbody temperature {t} K is not positive"));
            }
            Ok(unit_luminance(xyz_of(|l| planck(l, *t))))
        }
        SpectrumValue::Samples(pairs) => {
            if pairs.windows(2).any(|w| !(w[0].0 < w[1].0)) {
                return Err("a sampled spectrum's wavelengths must increase".to_string());
            }
            let xyz = xyz_of(|l| interpolate(pairs, l));
            Ok(match usage {
                SpectrumUse::Light => unit_luminance(xyz),
                // Balanced so that a flat spectrum is grey, as a flat reflectance renders
                // under the sRGB white (a von Kries scaling in RGB of the equal-energy
                // white, for want of the illuminant's spectrum).
                SpectrumUse::Surface => xyz_to_srgb(xyz) / xyz_to_srgb(xyz_of(|_| 1.0)),
            })
        }
        SpectrumValue::Named(name) => named(name).ok_or_else(|| {
            format!(
                "spectrum \"{name}\" is not one penumbra knows (it knows {})",
                NAMED.map(|(n, _)| n).join(", ")
            )
        }),
    }
}

/// Refractive indices (eta) and absorption (k) of metals as RGB, for pbrt-v4's named metal
/// spectra: approximate values at about 650, 550 and 450 nm as they are commonly tabulated for
/// RGB renderers, entered by hand, not recomputed here from the measurements they follow
/// (Johnson and Christy, Phys. Rev. B 6 (1972), for copper, silver and gold; Rakić, Appl.
/// Opt. 34 (1995), for aluminium). Their normal-incidence reflectances come out at the
/// metals' usual F0 colours (copper about 0.95, 0.64, 0.54). Glasses: their index at the
/// sodium d line (587.6 nm) from the Schott catalogue.
const NAMED: [(&str, [f32; 3]); 14] = [
    ("metal-Cu-eta", [0.200, 0.924, 1.102]),
    ("metal-Cu-k", [3.912, 2.452, 2.142]),
    ("metal-Au-eta", [0.143, 0.374, 1.442]),
    ("metal-Au-k", [3.983, 2.385, 1.603]),
    ("metal-Ag-eta", [0.155, 0.117, 0.138]),
    ("metal-Ag-k", [4.828, 3.122, 2.147]),
    ("metal-Al-eta", [1.657, 0.880, 0.521]),
    ("metal-Al-k", [9.224, 6.270, 4.837]),
    ("glass-BK7", [1.5168; 3]),
    ("glass-BAF10", [1.6700; 3]),
    ("glass-FK51A", [1.4866; 3]),
    ("glass-LASF9", [1.8503; 3]),
    // The sRGB illuminant at luminance 1 is sRGB's white.
    ("stdillum-D65", [1.0; 3]),
    ("illum-acesD60", [1.0; 3]),
];

fn named(name: &str) -> Option<Vec3> {
    NAMED
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, v)| Vec3::from_array(*v))
}

/// Planck's law: spectral radiance of a blackbody at `kelvin`, wavelength `nm` (the scale
/// does not matter: the result is normalised).
fn planck(nm: f64, kelvin: f64) -> f64 {
    const C: f64 = 299_792_458.0;
    const H: f64 = 6.626_070_15e-34;
    const KB: f64 = 1.380_649e-23;
    let l = nm * 1e-9;
    2.0 * H * C * C / (l.powi(5) * ((H * C / (l * KB * kelvin)).exp() - 1.0))
}

/// Linear interpolation of (wavelength, value) pairs, constant beyond the ends.
fn interpolate(pairs: &[(f64, f64)], nm: f64) -> f64 {
    match pairs.iter().position(|&(l, _)| l >= nm) {
        None => pairs.last().map_or(0.0, |p| p.1),
        Some(0) => pairs[0].1,
        Some(i) => {
            let ((l0, v0), (l1, v1)) = (pairs[i - 1], pairs[i]);
            v0 + (v1 - v0) * (nm - l0) / (l1 - l0)
        }
    }
}

/// CIE 1931 XYZ of a spectrum, by the multi-lobe Gaussian fit of the colour matching functions
/// of Wyman, Sloan and Shirley, "Simple analytic approximations to the CIE XYZ color matching
/// functions", JCGT 2(2) (2013), summed over 360 to 830 nm in 1 nm steps.
fn xyz_of(spectrum: impl Fn(f64) -> f64) -> Vec3 {
    let g = |l: f64, mu: f64, s1: f64, s2: f64| {
        let t = (l - mu) / if l < mu { s1 } else { s2 };
        (-0.5 * t * t).exp()
    };
    let mut xyz = [0.0f64; 3];
    for nm in 360..=830 {
        let l = nm as f64;
        let s = spectrum(l);
        xyz[0] += s
            * (1.056 * g(l, 599.8, 37.9, 31.0) + 0.362 * g(l, 442.0, 16.0, 26.7)
                - 0.065 * g(l, 501.1, 20.4, 26.2));
        xyz[1] += s * (0.821 * g(l, 568.8, 46.9, 40.5) + 0.286 * g(l, 530.9, 16.3, 31.1));
        xyz[2] += s * (1.217 * g(l, 437.0, 11.8, 36.0) + 0.681 * g(l, 459.0, 26.0, 13.8));
    }
    Vec3::new(xyz[0] as f32, xyz[1] as f32, xyz[2] as f32)
}

/// The linear sRGB of the chromaticity of `xyz` at luminance 1 (black without luminance).
fn unit_luminance(xyz: Vec3) -> Vec3 {
    if !(xyz.y > 0.0) {
        return Vec3::ZERO;
    }
    xyz_to_srgb(xyz / xyz.y)
}

/// CIE XYZ to linear sRGB (IEC 61966-2-1's matrix, D65 white); negative components, colours
/// outside the gamut, are clamped to 0.
fn xyz_to_srgb(c: Vec3) -> Vec3 {
    Vec3::new(
        3.240_454_2 * c.x - 1.537_138_5 * c.y - 0.498_531_4 * c.z,
        -0.969_266 * c.x + 1.876_010_8 * c.y + 0.041_556 * c.z,
        0.055_643_4 * c.x - 0.204_025_9 * c.y + 1.057_225_2 * c.z,
    )
    .max(Vec3::ZERO)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blackbody_chromaticities_lie_on_the_planckian_locus() {
        // CIE 1931 (x, y) of the Planckian locus (Wyszecki and Stiles, Color Science, 1982).
        let locus = [
            (2000.0, 0.5267, 0.4133),
            (3000.0, 0.4369, 0.4041),
            (4000.0, 0.3805, 0.3768),
            (5000.0, 0.3451, 0.3516),
            (6500.0, 0.3135, 0.3236),
            (10000.0, 0.2807, 0.2884),
        ];
        for (t, x, y) in locus {
            let c = xyz_of(|l| planck(l, t));
            let s = c.x + c.y + c.z;
            let (cx, cy) = (c.x / s, c.y / s);
            assert!(
                (cx - x).abs() < 0.004 && (cy - y).abs() < 0.004,
                "{t} K: ({cx}, {cy}) vs ({x}, {y})"
            );
        }
    }

    #[test]
    fn light_spectra_are_normalised_to_unit_luminance() {
        for t in [2700.0, 6500.0] {
            let c = rgb(&SpectrumValue::Blackbody(t), SpectrumUse::Light).unwrap();
            let y = 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z;
            assert!((y - 1.0).abs() < 0.02, "{t} K: {c} has luminance {y}");
        }
        let warm = rgb(&SpectrumValue::Blackbody(2700.0), SpectrumUse::Light).unwrap();
        assert!(warm.x > warm.y && warm.y > warm.z, "{warm}");
        // A flat light spectrum is the equal-energy white, XYZ (1, 1, 1): in linear sRGB
        // (1.2049, 0.9484, 0.9087) by IEC 61966-2-1's matrix. A flat reflectance is grey.
        let flat = SpectrumValue::Samples(vec![(300.0, 0.5), (900.0, 0.5)]);
        let w = rgb(&flat, SpectrumUse::Light).unwrap();
        assert!(
            (w - Vec3::new(1.2049, 0.9484, 0.9087)).abs().max_element() < 0.01,
            "{w}"
        );
        let r = rgb(&flat, SpectrumUse::Surface).unwrap();
        assert!((r - Vec3::splat(0.5)).abs().max_element() < 1e-5, "{r}");
        assert_eq!(
            rgb(&SpectrumValue::Rgb([1.0, 2.0, 3.0]), SpectrumUse::Light).unwrap(),
            Vec3::new(1.0, 2.0, 3.0)
        );
    }

    #[test]
    fn metals_have_their_colour_at_normal_incidence() {
        let f0 = |m: &str| {
            let eta = named(&format!("metal-{m}-eta")).unwrap();
            let k = named(&format!("metal-{m}-k")).unwrap();
            let k2 = k * k;
            ((eta - Vec3::ONE) * (eta - Vec3::ONE) + k2)
                / ((eta + Vec3::ONE) * (eta + Vec3::ONE) + k2)
        };
        let gold = f0("Au");
        assert!(gold.x > gold.y && gold.y > gold.z && gold.z < 0.5, "{gold}");
        let copper = f0("Cu");
        assert!(copper.x > 0.9 && copper.z < 0.6, "{copper}");
        for m in ["Ag", "Al"] {
            let c = f0(m);
            assert!(c.min_element() > 0.85, "{m}: {c}");
        }
        let e = rgb(
            &SpectrumValue::Named("metal-Xx-eta".into()),
            SpectrumUse::Surface,
        );
        assert!(e.unwrap_err().contains("metal-Cu-eta"));
    }
}

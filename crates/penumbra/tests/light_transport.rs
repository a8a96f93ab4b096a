//! The Monte Carlo integrators against independent truth: furnace tests (closed form),
//! `direct` against `analyticdirect` (Arvo's formula), and NEE off / on / MIS converging to
//! the same image.

mod rendering;

use penumbra::Image;
use rendering::{block_means, mean_se, relative_difference as rel, render_text};

/// The shared furnace scene under the path tracer.
fn furnace(settings: &str, material: &str) -> String {
    rendering::furnace(&format!("integrator pathtracer\n{settings}"), material)
}

/// Mean and standard error of the centre pixels (all on the sphere).
fn centre_stats(img: &Image) -> (f64, f64) {
    let mut v = Vec::new();
    for y in 8..16 {
        for x in 8..16 {
            v.push(img.get(x, y).x as f64);
        }
    }
    mean_se(v)
}

#[test]
fn white_diffuse_sphere_in_a_uniform_emitter_returns_its_radiance() {
    for settings in [
        "spp 16\nnexteventestimation off\nimportancesampling cosine\nmaxdepth 4",
        "spp 16\nnexteventestimation off\nimportancesampling hemisphere\nmaxdepth 4",
        "spp 16\nnexteventestimation on\nimportancesampling brdf\nmaxdepth 4",
        "spp 16\nnexteventestimation mis\nimportancesampling brdf\nmaxdepth -1\nrussianroulette on",
    ] {
        let (mean, se) = centre_stats(&render_text(&furnace(settings, "diffuse 1 1 1")));
        // L = integral of (1/pi) * 1 * cos = 1, within five standard errors (plus f32 slack).
        assert!(
            (mean - 1.0).abs() < 5.0 * se + 1e-3,
            "{settings}: {mean} +- {se}"
        );
    }
}

#[test]
fn ggx_sphere_in_a_uniform_emitter_returns_at_most_its_radiance() {
    let settings = "spp 32\nnexteventestimation mis\nimportancesampling brdf\nmaxdepth 4";
    let (mean, se) = centre_stats(&render_text(&furnace(
        settings,
        "brdf ggx\nspecular 1 1 1\nroughness 1",
    )));
    // Single-scattering GGX loses energy (about 0.3 reflected at normal incidence for
    // roughness 1), and may never reflect more than it receives.
    assert!(mean < 1.0 + 5.0 * se && mean > 0.2, "{mean} +- {se}");
}

const PLANE: &str = "size 32 24\ncamera 0.0001 0 -4  0 0 0  0 1 0  45\nvertex -10 -1 -10\nvertex -10 -1 10\n\
                     vertex 10 -1 -10\nvertex 10 -1 10\ndiffuse 0.3 0.3 0.5\ntri 0 1 2\ntri 1 3 2\n\
                     quadLight -1 1 -1 0 0 2 2 0 0 5 5 5\nquadLight 1.5 0.5 -1 0 0 1 1 0.5 0 2 1 0\n";

#[test]
fn direct_with_many_samples_matches_analytic_direct_per_pixel() {
    let analytic = render_text(&format!("{PLANE}integrator analyticdirect\n"));
    let direct = render_text(&format!(
        "{PLANE}integrator direct\nlightsamples 1024\nlightstratify on\n"
    ));
    let peak = analytic.pixels.iter().map(|p| p.z).fold(0.0f32, f32::max);
    let mut checked = 0;
    for (a, d) in analytic.pixels.iter().zip(&direct.pixels) {
        // Pixels on the plane with a meaningful signal (the lights themselves are identical).
        if a.z > 0.02 * peak {
            for c in 0..3 {
                if a[c] > 0.02 * peak {
                    assert!(
                        (d[c] - a[c]).abs() <= 0.01 * a[c] + 1e-4,
                        "direct {} vs analytic {}",
                        d[c],
                        a[c]
                    );
                }
            }
            checked += 1;
        }
    }
    assert!(checked > 200, "{checked} pixels compared");
}

/// A box with three lights of unequal power (two quads, a sphere): next event estimation
/// picks one per vertex in proportion to its power, and MIS weighs by that choice too.
const BOX_SCENE: &str = "size 16 16\ncamera 0 1 3.5 0 1 0 0 1 0 45\nintegrator pathtracer\n\
                         importancesampling cosine\nambient 0 0 0\n\
                         vertex -1 0 -1\nvertex 1 0 -1\nvertex 1 0 1\nvertex -1 0 1\n\
                         vertex -1 2 -1\nvertex 1 2 -1\nvertex 1 2 1\nvertex -1 2 1\n\
                         diffuse 0.7 0.7 0.7\ntri 0 3 2\ntri 0 2 1\ntri 4 5 6\ntri 4 6 7\ntri 0 1 5\ntri 0 5 4\n\
                         diffuse 0.7 0.1 0.1\ntri 0 4 7\ntri 0 7 3\ndiffuse 0.1 0.7 0.1\ntri 1 2 6\ntri 1 6 5\n\
                         diffuse 0.5 0.5 0.5\nsphere 0.3 0.4 0.2 0.4\n\
                         quadLight -0.25 1.99 -0.25 0 0 0.5 0.5 0 0 20 20 20\n\
                         quadLight 0.5 1.99 0.5 0 0 0.2 0.2 0 0 5 10 20\n\
                         emission 6 4 2\nsphere -0.6 1.5 -0.5 0.12\nemission 0 0 0\n";

#[test]
fn nee_off_on_and_mis_converge_to_the_same_image() {
    let run = |nee: &str, spp: u32| {
        render_text(&format!(
            "{BOX_SCENE}maxdepth 3\nnexteventestimation {nee}\nspp {spp}\n"
        ))
    };
    let on = run("on", 512);
    let mis = run("mis", 512);
    let off = run("off", 2048);
    let (b_on, b_mis, b_off) = (block_means(&on), block_means(&mis), block_means(&off));
    // Mean relative differences of a few percent are what these sample counts leave; a
    // double-counted or missing light path shifts whole blocks by far more.
    assert!(
        rel(&b_mis, &b_on) < 0.03,
        "mis vs on: {}",
        rel(&b_mis, &b_on)
    );
    assert!(
        rel(&b_off, &b_on) < 0.05,
        "off vs on: {}",
        rel(&b_off, &b_on)
    );
}

#[test]
fn russian_roulette_from_any_bounce_keeps_the_image() {
    let run = |roulette: &str| {
        render_text(&format!(
            "{BOX_SCENE}maxdepth 6\nnexteventestimation mis\nspp 512\n{roulette}"
        ))
    };
    let off = run("russianroulette off\n");
    let from_1 = run("russianroulette on\n");
    let from_3 = run("russianroulette on\nrrdepth 3\n");
    // `rrdepth` takes effect (roulette draws move, so the noise differs) ...
    assert!(from_1.pixels != from_3.pixels);
    // ... and roulette is unbiased wherever it starts.
    let b_off = block_means(&off);
    for (name, img) in [("from 1", &from_1), ("from 3", &from_3)] {
        let d = rel(&block_means(img), &b_off);
        assert!(d < 0.03, "roulette {name} vs off: {d}");
    }
}

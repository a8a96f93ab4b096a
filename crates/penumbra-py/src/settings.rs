//! The builder's render settings by name: `penumbra.SceneBuilder.settings`, each with the
//! range and meaning of the scene format's command of that name.

use crate::builder::keyword;
use penumbra::accel::AccelKind;
use penumbra::camera::ThinLens;
use penumbra::sampling::{PixelFilter, SamplerKind};
use penumbra::scene::{
    ImportanceSampling, IntegratorKind, LightSelection, NextEventEstimation, RenderSettings,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// Sets setting `name` of `s` to `value` (the Python layer checks names and types).
pub fn apply(s: &mut RenderSettings, name: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
    match name {
        "spp" => {
            let v: u32 = value.extract()?;
            if v == 0 {
                return Err(PyValueError::new_err("spp must be at least 1"));
            }
            s.spp = v;
        }
        "max_depth" => s.max_depth = value.extract::<i32>()?.max(-1),
        "output" => s.output = value.extract()?,
        "gamma" => {
            let g: f32 = value.extract()?;
            if !(g > 0.0 && g.is_finite()) {
                return Err(PyValueError::new_err("gamma must be a positive number"));
            }
            s.gamma = g;
        }
        "integrator" => {
            let table = IntegratorKind::ALL.map(|k| (k.name(), k));
            s.integrator = keyword("integrator", &value.extract::<String>()?, &table)?;
        }
        "light_samples" => s.light_samples = value.extract::<u32>()?.max(1),
        "light_stratify" => s.light_stratify = value.extract()?,
        "nee" => {
            let table = NextEventEstimation::ALL.map(|k| (k.name(), k));
            s.nee = keyword("nee", &value.extract::<String>()?, &table)?;
        }
        "russian_roulette" => s.russian_roulette = value.extract()?,
        "rr_depth" => {
            let n: u32 = value.extract()?;
            if n == 0 {
                return Err(PyValueError::new_err("rr_depth must be at least 1"));
            }
            s.rr_depth = n;
        }
        "importance_sampling" => {
            let table = ImportanceSampling::ALL.map(|k| (k.name(), k));
            s.importance_sampling =
                keyword("importance_sampling", &value.extract::<String>()?, &table)?;
        }
        "accel" => {
            let v: String = value.extract()?;
            s.accel = AccelKind::parse(&v).ok_or_else(|| {
                let names = AccelKind::ALL.map(AccelKind::name).join(", ");
                PyValueError::new_err(format!("unknown accel {v:?} (one of {names})"))
            })?;
        }
        "light_selection" => {
            let table = LightSelection::ALL.map(|k| (k.name(), k));
            s.light_selection = keyword("light_selection", &value.extract::<String>()?, &table)?;
        }
        "lazy_build" => s.lazy_build = value.extract()?,
        "mipmap" => s.mipmap = value.extract()?,
        "shadow_cache" => s.shadow_cache = value.extract()?,
        "adaptive_depth" => {
            let w: f32 = value.extract()?;
            if !(0.0..1.0).contains(&w) {
                return Err(PyValueError::new_err("adaptive_depth must be in [0, 1)"));
            }
            s.min_weight = w;
        }
        "sampler" => {
            let table = SamplerKind::ALL.map(|k| (k.name(), k));
            s.sampler = keyword("sampler", &value.extract::<String>()?, &table)?;
        }
        "filter" => {
            let v: String = value.extract()?;
            let i = PixelFilter::NAMES
                .iter()
                .position(|n| *n == v)
                .ok_or_else(|| PyValueError::new_err(format!("unknown filter {v:?}")))?;
            s.filter = PixelFilter::named(i);
        }
        "filter_radius" => {
            let r: f32 = value.extract()?;
            if !(r > 0.0 && r <= 16.0) {
                return Err(PyValueError::new_err("filter_radius must be in (0, 16]"));
            }
            s.filter = s.filter.with_radius(r);
        }
        "lens" => {
            let (aperture_radius, focus_distance): (f32, f32) = value.extract()?;
            if !(aperture_radius >= 0.0 && focus_distance > 0.0 && focus_distance.is_finite()) {
                return Err(PyValueError::new_err(
                    "lens needs aperture_radius >= 0 and focus_distance > 0",
                ));
            }
            s.lens = Some(ThinLens {
                aperture_radius,
                focus_distance,
            });
        }
        "shutter" => {
            let (open, close): (f32, f32) = value.extract()?;
            if !(open.is_finite() && close.is_finite() && close >= open) {
                return Err(PyValueError::new_err("shutter needs finite open <= close"));
            }
            s.shutter = [open, close];
        }
        other => return Err(PyValueError::new_err(format!("unknown setting {other:?}"))),
    }
    Ok(())
}

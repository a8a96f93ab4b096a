//! Render settings commands (CSE168 and ours): integrator, sampling counts, path tracer
//! options, gamma, accelerator choice and the other switches; each sets a field of
//! [`crate::scene::RenderSettings`].

use super::lexer::Line;
use super::{ParserState, MAX_LIGHT_SAMPLES};
use crate::error::Result;
use crate::scene::{ImportanceSampling, IntegratorKind, LightSelection, NextEventEstimation};

impl ParserState {
    /// Applies `l` if it is a settings command; false if it is not one.
    pub(super) fn settings_command(&mut self, l: &Line) -> Result<bool> {
        match l.command {
            "integrator" => {
                l.expect_args("name")?;
                let names = IntegratorKind::ALL.map(IntegratorKind::name);
                self.builder.settings.integrator = IntegratorKind::ALL[l.keyword(0, &names)?];
            }
            "lightsamples" => {
                l.expect_args("n")?;
                let n = l.integer_at_least(0, 1)?;
                self.builder.settings.light_samples =
                    self.capped(l, n, MAX_LIGHT_SAMPLES as i64) as u32;
            }
            "lightstratify" => {
                l.expect_args("on|off")?;
                self.builder.settings.light_stratify = l.keyword(0, &["off", "on"])? == 1;
            }
            "spp" => {
                l.expect_args("n")?;
                self.builder.settings.spp = l.integer_at_least(0, 1)?.min(u32::MAX as i64) as u32;
            }
            "nexteventestimation" => {
                l.expect_args("off|on|mis")?;
                let names = NextEventEstimation::ALL.map(NextEventEstimation::name);
                self.builder.settings.nee = NextEventEstimation::ALL[l.keyword(0, &names)?];
            }
            "russianroulette" => {
                l.expect_args("on|off")?;
                self.builder.settings.russian_roulette = l.keyword(0, &["off", "on"])? == 1;
            }
            "rrdepth" => {
                l.expect_args("n")?;
                self.builder.settings.rr_depth =
                    l.integer_at_least(0, 1)?.min(u32::MAX as i64) as u32;
            }
            "importancesampling" => {
                l.expect_args("hemisphere|cosine|brdf")?;
                let names = ImportanceSampling::ALL.map(ImportanceSampling::name);
                self.builder.settings.importance_sampling =
                    ImportanceSampling::ALL[l.keyword(0, &names)?];
            }
            "mipmap" => {
                l.expect_args("on|off")?;
                self.builder.settings.mipmap = l.keyword(0, &["on", "off"])? == 0;
            }
            "lightselection" => {
                l.expect_args("power|bvh")?;
                let names = LightSelection::ALL.map(LightSelection::name);
                self.builder.settings.light_selection =
                    LightSelection::ALL[l.keyword(0, &names)?];
            }
            "gamma" => {
                l.expect_args("g")?;
                let g = l.f32(0)?;
                if g <= 0.0 {
                    return Err(l.error(format!("gamma must be positive, got {g}")));
                }
                self.builder.settings.gamma = g;
            }
            "accel" => {
                l.expect_args("bvh|bvh-hq|kdtree|bsp|bsp-random|grid|octree|none")?;
                let names = crate::accel::AccelKind::ALL.map(crate::accel::AccelKind::name);
                self.builder.settings.accel = crate::accel::AccelKind::ALL[l.keyword(0, &names)?];
            }
            "lazybuild" => {
                l.expect_args("on|off")?;
                self.builder.settings.lazy_build = l.keyword(0, &["off", "on"])? == 1;
            }
            "shadowcache" => {
                l.expect_args("on|off")?;
                self.builder.settings.shadow_cache = l.keyword(0, &["off", "on"])? == 1;
            }
            "adaptivedepth" => {
                l.expect_args("min_weight")?;
                let w = l.f32(0)?;
                if !(0.0..1.0).contains(&w) {
                    return Err(l.error(format!("min_weight must be in [0, 1), got {w}")));
                }
                self.builder.settings.min_weight = w;
            }
            _ => return Ok(false),
        }
        Ok(true)
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::assert_errors_name_their_lines;
    use super::super::{parse, ParseOptions};

    #[test]
    fn rrdepth_sets_the_first_roulette_bounce() {
        let parsed = parse(
            "e.test",
            "size 4 4\nrussianroulette on\nrrdepth 5\n",
            ParseOptions { strict: true },
        )
        .unwrap();
        let s = &parsed.builder.settings;
        assert_eq!((s.russian_roulette, s.rr_depth), (true, 5));
        assert_errors_name_their_lines(&[
            ("size 4 4\nrrdepth 0\n", 2, "at least 1"),
            ("size 4 4\n\nrrdepth\n", 3, "expected 1 argument"),
            ("size 4 4\nrrdepth two\n", 2, ""),
        ]);
    }

    #[test]
    fn lightselection_chooses_power_or_bvh() {
        use crate::scene::LightSelection;
        let selection = |text: &str| {
            parse("l.test", text, ParseOptions { strict: true })
                .unwrap()
                .builder
                .settings
                .light_selection
        };
        assert_eq!(selection("size 4 4\n"), LightSelection::Power);
        assert_eq!(
            selection("size 4 4\nlightselection bvh\n"),
            LightSelection::Bvh
        );
        assert_eq!(
            selection("size 4 4\nlightselection bvh\nlightselection power\n"),
            LightSelection::Power
        );
        assert_errors_name_their_lines(&[
            ("size 4 4\n\nlightselection tree\n", 3, "power"),
            ("size 4 4\nlightselection\n", 2, "expected 1 argument"),
            ("size 4 4\nlightselection bvh power\n", 2, ""),
        ]);
    }
}

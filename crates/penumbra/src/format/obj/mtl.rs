//! MTL material libraries: `newmtl`, `Kd`, `Ks`, `Ke`, `Ns`; everything else ignored.

use super::statement::{collect, statements, tokens, Statement};
use crate::error::Result;
use crate::format::mesh::MeshMaterial;
use crate::format::Warning;
use crate::math::Vec3;

/// Parses MTL text; `file` names it in messages and warnings.
pub fn parse_mtl(file: &str, text: &str, warnings: &mut Vec<Warning>) -> Result<Vec<MeshMaterial>> {
    let mut materials: Vec<MeshMaterial> = Vec::new();
    let (mut kept, mut suppressed, mut last) = (0, 0, 1);
    let mut warn = |w: Warning| {
        if kept < crate::format::MAX_WARNINGS {
            kept += 1;
            warnings.push(w);
        } else {
            suppressed += 1;
        }
    };
    statements(text, |line, stmt| {
        last = line;
        let mut tokens = tokens(stmt);
        let Some(kw) = tokens.next() else {
            return Ok(());
        };
        let st = Statement { file, line, kw };
        if kw == "newmtl" {
            materials.push(MeshMaterial {
                name: st.name(tokens)?,
                ..Default::default()
            });
            return Ok(());
        }
        if !matches!(kw, "Kd" | "Ks" | "Ke" | "Ns") {
            return Ok(());
        }
        let Some(m) = materials.last_mut() else {
            warn(st.warning(format!("`{kw}` before any `newmtl` ignored")));
            return Ok(());
        };
        let mut args = [""; 3];
        let n = collect(tokens, &mut args);
        if kw == "Ns" {
            st.expect_count(n, 1, 1, "exponent")?;
            let s = st.number(args[0], 0)?;
            if s < 0.0 {
                warn(st.warning(format!("negative exponent `Ns {s}` ignored")));
            } else {
                m.shininess = Some(s);
            }
            return Ok(());
        }
        if matches!(args[0], "spectral" | "xyz") {
            warn(st.warning(format!("`{kw} {}` colours not supported; ignored", args[0])));
            return Ok(());
        }
        if n != 1 {
            st.expect_count(n, 3, 3, "r g b, or one grey value")?;
        }
        let r = st.number(args[0], 0)?;
        let c = if n == 1 {
            Vec3::splat(r)
        } else {
            Vec3::new(r, st.number(args[1], 1)?, st.number(args[2], 2)?)
        };
        if c.min_element() < 0.0 {
            warn(st.warning(format!("`{kw}` with a negative component ignored")));
            return Ok(());
        }
        let slot = match kw {
            "Kd" => &mut m.diffuse,
            "Ks" => &mut m.specular,
            _ => &mut m.emission,
        };
        *slot = Some(c);
        Ok(())
    })?;
    if suppressed > 0 {
        warnings.push(Warning {
            file: file.to_string(),
            line: last,
            message: format!("{suppressed} more warnings not listed"),
        });
    }
    Ok(materials)
}

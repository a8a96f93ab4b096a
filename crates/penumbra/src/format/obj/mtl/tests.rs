//! Tests of the MTL reader: keywords in any case, values and their checks, map options, and
//! texture lookup in real folders.

use super::maps::{read, MapStatement};
use super::*;
use crate::format::mesh::tests::{model, scratch};
use crate::format::mesh::{MapRef, MeshMaps};
use std::path::PathBuf;

fn mtl(text: &str) -> (Vec<MeshMaterial>, Vec<String>) {
    let mut w = Vec::new();
    let m = parse_mtl("t.mtl", text, &mut w).unwrap_or_else(|e| panic!("{e}"));
    (m, w.iter().map(|w| w.to_string()).collect())
}

fn mtl_in(dir: &Path, text: &str) -> (Vec<MeshMaterial>, Vec<String>) {
    let mut w = Vec::new();
    let m = parse_mtl_in("t.mtl", text, dir, &mut w).unwrap_or_else(|e| panic!("{e}"));
    (m, w.iter().map(|w| w.to_string()).collect())
}

fn err(text: &str) -> String {
    parse_mtl("t.mtl", text, &mut Vec::new())
        .unwrap_err()
        .to_string()
}

#[test]
fn scalar_and_colour_keywords_in_any_case() {
    let text = "NEWMTL a\nkd 0.5 0.25 1\nKS 0.5\nkE 1 2 3\ntf 0.1 0.2 0.3\nns 10\nNI 1.45\n\
                pr 0.3\nPM 1\nD 0.25\nILLUM 7\n\
                newmtl b\nTf 0.5\nTr 0.25\nIllum 0\n\
                newmtl c\nd 0.5\ntr 0.125\n\
                newmtl d\nTR 0.125\nd 0.5\nTr 0 0\n";
    let (m, w) = mtl(text);
    assert!(w.is_empty(), "{w:?}");
    let names: Vec<&str> = m.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["a", "b", "c", "d"]);
    let a = &m[0];
    assert_eq!(a.diffuse, Some(Vec3::new(0.5, 0.25, 1.0)));
    assert_eq!(a.specular, Some(Vec3::splat(0.5)));
    assert_eq!(a.emission, Some(Vec3::new(1.0, 2.0, 3.0)));
    assert_eq!(a.transmission_filter, Some(Vec3::new(0.1, 0.2, 0.3)));
    assert_eq!(a.shininess, Some(10.0));
    assert_eq!(a.ior, Some(1.45));
    assert_eq!((a.roughness, a.metallic), (Some(0.3), Some(1.0)));
    assert_eq!((a.dissolve, a.illum), (Some(0.25), Some(7)));
    assert_eq!(a.maps, MeshMaps::default());
    assert_eq!(m[1].transmission_filter, Some(Vec3::splat(0.5)));
    assert_eq!((m[1].dissolve, m[1].illum), (Some(0.75), Some(0)));
    // `d` and `Tr` set one value: the later statement counts.
    assert_eq!(m[2].dissolve, Some(0.875));
    assert_eq!(m[3].dissolve, Some(1.0), "`Tr 0 0` reads its first value");
    assert_eq!(m[3].ior, None);
}

#[test]
fn out_of_range_values_warn() {
    let text = "d 0.5\nmap_Kd x.png\nnewmtl a\nd 1.5\nnewmtl b\nd -0.5\nnewmtl c\nTr 2\nnewmtl e\n\
                d -halo 0.25\nNi -1\nNi 0\nPr -0.1\nPm -2\nillum 11\nillum -1\nillum 2.5\n\
                Tf spectral x.spd\nTf XYZ 1 1 1\nTf -1 0 0\nKd 1 -1 0\nNs -3\nKe 0.5\n";
    let (m, w) = mtl(text);
    assert_eq!(m[0].dissolve, Some(1.0));
    assert_eq!(m[1].dissolve, Some(0.0));
    assert_eq!(m[2].dissolve, Some(0.0), "Tr clamped to 1");
    let e = &m[3];
    assert_eq!(e.dissolve, Some(0.25), "`-halo` read as plain `d`");
    let unset = [e.ior, e.roughness, e.metallic, e.shininess];
    assert_eq!(unset, [None; 4]);
    assert_eq!(e.illum, None);
    assert_eq!((e.transmission_filter, e.diffuse), (None, None));
    assert_eq!(
        e.emission,
        Some(Vec3::splat(0.5)),
        "later statements still read"
    );
    let want = [
        "t.mtl:1: warning: `d` before any `newmtl` ignored",
        "t.mtl:2: warning: `map_Kd` before any `newmtl` ignored",
        "t.mtl:4: warning: `d 1.5` is outside [0, 1]; clamped to 1",
        "t.mtl:6: warning: `d -0.5` is outside [0, 1]; clamped to 0",
        "t.mtl:8: warning: `Tr 2` is outside [0, 1]; clamped to 1",
        "t.mtl:10: warning: `d -halo` not supported; read as plain `d`",
        "t.mtl:11: warning: index of refraction `Ni -1` is not positive; ignored",
        "t.mtl:12: warning: index of refraction `Ni 0` is not positive; ignored",
        "t.mtl:13: warning: negative roughness `Pr -0.1` ignored",
        "t.mtl:14: warning: negative metallic `Pm -2` ignored",
        "t.mtl:15: warning: `illum 11` is not an illumination model (0 to 10); ignored",
        "t.mtl:16: warning: `illum -1` is not an illumination model (0 to 10); ignored",
        "t.mtl:17: warning: `illum 2.5` is not an illumination model (0 to 10); ignored",
        "t.mtl:18: warning: `Tf spectral` colours not supported; ignored",
        "t.mtl:19: warning: `Tf XYZ` colours not supported; ignored",
        "t.mtl:20: warning: `Tf` with a negative component ignored",
        "t.mtl:21: warning: `Kd` with a negative component ignored",
        "t.mtl:22: warning: negative exponent `Ns -3` ignored",
    ];
    assert_eq!(w, want);
}

#[test]
fn ignored_keywords_stay_silent() {
    let text = "newmtl a\nKa 1 1 1\nmap_Ka a.png\nrefl -type sphere r.png\nPc 1\nPcr 0.1\n\
                aniso 0.5\ndisp d.png\nsharpness 60\nwhatever 1 2\nKd 0.5\n";
    let (m, w) = mtl(text);
    assert!(w.is_empty(), "{w:?}");
    assert_eq!(m[0].diffuse, Some(Vec3::splat(0.5)));
    assert_eq!(m[0].maps, MeshMaps::default());
}

#[test]
fn errors_name_file_line_keyword() {
    for (text, want) in [
        (
            "newmtl a\nTr",
            "t.mtl:2: Tr: expected 1 to 3 arguments (factor), got 0",
        ),
        (
            "newmtl a\nd -halo",
            "t.mtl:2: d: expected 1 argument (factor), got 0",
        ),
        (
            "newmtl a\nd 0.5 1",
            "t.mtl:2: d: expected 1 argument (factor), got 2",
        ),
        (
            "newmtl a\nTr 0 x",
            "t.mtl:2: Tr: argument 2 `x` is not a number",
        ),
        (
            "newmtl a\nillum x",
            "t.mtl:2: illum: argument 1 `x` is not a number",
        ),
        (
            "newmtl a\nNi 1 2",
            "t.mtl:2: Ni: expected 1 argument (index of refraction), got 2",
        ),
        (
            "newmtl a\nPR nan",
            "t.mtl:2: PR: argument 1 `nan` is not a finite number in f32 range",
        ),
        (
            "newmtl a\nTf 1 1",
            "t.mtl:2: Tf: expected 3 arguments (r g b, or one grey value), got 2",
        ),
        (
            "newmtl a\nmap_Kd",
            "t.mtl:2: map_Kd: expected a file name after the options",
        ),
        (
            "newmtl a\nmap_Kd # no name",
            "t.mtl:2: map_Kd: expected a file name after the options",
        ),
        (
            "newmtl a\nbump -bm 2",
            "t.mtl:2: bump: expected a file name after the options",
        ),
        (
            "newmtl a\nbump -bm",
            "t.mtl:2: bump: option `-bm` expects 1 value before the file name",
        ),
        (
            "newmtl a\nmap_Kd -mm 1 x.png",
            "t.mtl:2: map_Kd: expected a file name after the options",
        ),
        (
            "newmtl a\nmap_Kd -mm 1",
            "t.mtl:2: map_Kd: option `-mm` expects 2 values before the file name",
        ),
        (
            "newmtl a\nmap_Kd -s x y.png",
            "t.mtl:2: map_Kd: option `-s` value `x` is not a finite number",
        ),
        (
            "newmtl a\nmap_Kd -o 1e39 y.png",
            "t.mtl:2: map_Kd: option `-o` value `1e39` is not a finite number",
        ),
        (
            "newmtl a\nmap_Kd -clamp maybe x.png",
            "t.mtl:2: map_Kd: option `-clamp` expects on or off, got `maybe`",
        ),
    ] {
        assert_eq!(err(text), want, "{text:?}");
    }
}

/// A map statement's options, read as `map_Kd` would.
fn options(rest: &str) -> MapStatement<'_> {
    let st = Statement {
        file: "t.mtl",
        line: 1,
        kw: "map_Kd",
    };
    read(&st, rest).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn map_options_and_names() {
    let m = options(" -bm 0.5 b.png");
    assert_eq!((m.name, m.bump_multiplier), ("b.png", Some(0.5)));
    assert_eq!((m.scale, m.offset, m.clamp), ([1.0; 2], [0.0; 2], false));
    let m = options("-s 2 3 1 -o 0.1 0.2 0.3 -clamp on t.png");
    assert_eq!((m.scale, m.offset, m.clamp), ([2.0, 3.0], [0.1, 0.2], true));
    // Values left out: the scale's are 1, the offset's 0.
    let m = options("-S 2 -O 0.5 -CLAMP OFF t.png");
    assert_eq!(
        (m.scale, m.offset, m.clamp),
        ([2.0, 1.0], [0.5, 0.0], false)
    );
    assert_eq!(m.skipped_options().count(), 0);
    let m = options(
        "-blendu off -blendv on -boost 2 -mm 0 1 -t 1 2 3 -texres 512 -imfchan r -type sphere \
         -cc on \tmy  texture.png  # comment",
    );
    assert_eq!(m.name, "my  texture.png", "the rest of the line, trimmed");
    let skipped: Vec<&str> = m.skipped_options().collect();
    #[rustfmt::skip]
    let all = ["-blendu", "-blendv", "-boost", "-mm", "-t", "-texres", "-imfchan", "-type", "-cc"];
    assert_eq!(skipped, all);
    // Optional values stop at a token that is not a number, and never take the last token.
    let m = options("-t 1 t.png");
    assert_eq!(m.name, "t.png");
    let m = options("-s 2 3");
    assert_eq!((m.name, m.scale), ("3", [2.0, 1.0]));
    let m = options("-s 2 3 4 5");
    assert_eq!((m.name, m.scale), ("5", [2.0, 3.0]));
    // A token that is no option starts the name.
    assert_eq!(options("-unknown x.png").name, "-unknown x.png");
    assert_eq!(options("-bm 1 -clampy.png").name, "-clampy.png");
    assert_eq!(options("tex#1.png #c").name, "tex#1.png");
    assert_eq!(options("a\\b c.png\t").name, "a\\b c.png");
}

/// Writes empty files (and their folders) under `dir`.
fn touch(dir: &Path, files: &[&str]) {
    for f in files {
        let path = dir.join(f);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, b"").unwrap();
    }
}

#[test]
fn every_map_keyword_fills_its_slot() {
    let dir = scratch("mtl-maps");
    touch(
        &dir,
        &[
            "kd.png", "ks.png", "ns.png", "ke.png", "d.png", "b.png", "n.png", "pr.png",
        ],
    );
    touch(&dir, &["pm.png", "with space.png"]);
    let text = "newmtl a\nMAP_KD -s 2 2 kd.png\nmap_ks -o 0.5 0.25 ks.png\nMap_Ns ns.png\n\
                map_Ke -clamp on ke.png\nmap_D d.png\nmap_Bump -bm 0.5 b.png\nNORM n.png\n\
                map_pr pr.png\nmap_PM -bm 3 pm.png\n\
                newmtl b\nbump with space.png\nmap_bump -bm 2 b.png\n";
    let (m, w) = mtl_in(&dir, text);
    let found = |m: &Option<MapRef>| m.as_ref().map(|m| m.path.clone());
    let a = &m[0].maps;
    let paths = [
        &a.diffuse,
        &a.specular,
        &a.shininess,
        &a.emission,
        &a.alpha,
        &a.bump,
        &a.normal,
        &a.roughness,
        &a.metallic,
    ]
    .map(found);
    let want = ["kd", "ks", "ns", "ke", "d", "b", "n", "pr", "pm"]
        .map(|f| Some(dir.join(format!("{f}.png"))));
    assert_eq!(paths, want);
    let kd = a.diffuse.as_ref().unwrap();
    assert_eq!((kd.file.as_str(), kd.line), ("t.mtl", 2));
    assert_eq!((kd.scale, kd.offset, kd.clamp), ([2.0; 2], [0.0; 2], false));
    let ks = a.specular.as_ref().unwrap();
    assert_eq!((ks.scale, ks.offset, ks.line), ([1.0; 2], [0.5, 0.25], 3));
    assert!(a.emission.as_ref().unwrap().clamp);
    assert_eq!(a.bump.as_ref().unwrap().bump_multiplier, 0.5);
    assert_eq!(
        a.metallic.as_ref().unwrap().bump_multiplier,
        1.0,
        "bump maps only"
    );
    // `bump` and `map_bump` name one map: the later counts.
    let b = m[1].maps.bump.as_ref().unwrap();
    assert_eq!(
        (&b.path, b.bump_multiplier, b.line),
        (&dir.join("b.png"), 2.0, 13)
    );
    assert_eq!(
        w,
        ["t.mtl:10: warning: `-bm` applies to bump maps only; ignored for `map_PM`"]
    );
    let (m, _) = mtl_in(&dir, "newmtl b\nbump with space.png\n");
    assert_eq!(found(&m[0].maps.bump), Some(dir.join("with space.png")));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn skipped_options_warn_once_per_file() {
    let dir = scratch("mtl-skipped");
    touch(&dir, &["t.png"]);
    let text = "newmtl a\nmap_Kd -blendu off -mm 0 1 t.png\nmap_Ks -blendu on -cc off t.png\n";
    let (m, w) = mtl_in(&dir, text);
    assert!(m[0].maps.diffuse.is_some() && m[0].maps.specular.is_some());
    assert_eq!(
        w,
        [
            "t.mtl:2: warning: texture option `-blendu` not supported; skipped (reported once)",
            "t.mtl:2: warning: texture option `-mm` not supported; skipped (reported once)",
            "t.mtl:3: warning: texture option `-cc` not supported; skipped (reported once)",
        ]
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn textures_are_found_relative_to_the_mtl_ignoring_case_where_needed() {
    let dir = scratch("mtl-lookup");
    touch(
        &dir,
        &[
            "lib/tex/Sub/A.png",
            "lib/sp_luk.JPG",
            "lib/b.png",
            "other/c.png",
        ],
    );
    let lib = dir.join("lib");
    let abs = dir.join("other/c.png");
    let text = format!(
        "newmtl a\nmap_Kd tex\\Sub\\A.png\nmap_Ks ./TEX/sub/a.PNG\nbump SP_LUK.JPG\n\
         map_Ke ../other/c.png\nmap_d {}\nnorm gone.png\nmap_Pr Tex/Gone/A.png\n\
         map_Pm b.png/x.png\n",
        abs.display()
    );
    let (m, w) = mtl_in(&lib, &text);
    let a = &m[0].maps;
    let path = |m: &Option<MapRef>| m.as_ref().map(|m| m.path.clone());
    assert_eq!(path(&a.diffuse), Some(lib.join("tex/Sub/A.png")));
    assert_eq!(path(&a.specular), Some(lib.join("tex/Sub/A.png")));
    assert_eq!(path(&a.bump), Some(lib.join("sp_luk.JPG")));
    assert_eq!(path(&a.emission), Some(lib.join("../other/c.png")));
    assert_eq!(path(&a.alpha), Some(abs));
    assert_eq!(
        (&a.normal, &a.roughness, &a.metallic),
        (&None, &None, &None)
    );
    let l = lib.display();
    assert_eq!(
        w,
        [
            format!("t.mtl:7: warning: texture `gone.png` not found (tried {l}/gone.png, also ignoring case); the surface is shaded without it"),
            format!("t.mtl:8: warning: texture `Tex/Gone/A.png` not found (tried {l}/Tex/Gone/A.png, also ignoring case); the material's constant value is used"),
            format!("t.mtl:9: warning: texture `b.png/x.png` not found (tried {l}/b.png/x.png, also ignoring case); the material's constant value is used"),
        ]
    );
    // From memory there is no folder to look in.
    let (m, w) = mtl("newmtl a\nmap_Kd tex/A.png\n");
    assert_eq!(m[0].maps.diffuse, None);
    assert_eq!(w, ["t.mtl:2: warning: texture `tex/A.png` not looked up (MTL parsed from memory); the material's constant colour is used"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_obj_file_finds_textures_beside_its_library() {
    let dir = scratch("mtl-obj");
    touch(&dir, &["m/t.png"]);
    std::fs::write(
        dir.join("m/lib.mtl"),
        "newmtl a\nmap_Kd T.PNG\nmap_Ks t.png\nbump x.png\n",
    )
    .unwrap();
    std::fs::write(dir.join("t.png"), b"").unwrap();
    let obj = "mtllib m/lib.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n";
    std::fs::write(dir.join("s.obj"), obj).unwrap();
    let m = crate::format::mesh::load(&dir.join("s.obj")).unwrap();
    let maps = &m.materials[0].maps;
    let lib = dir.join("m/lib.mtl").display().to_string();
    let kd = maps.diffuse.as_ref().unwrap();
    assert_eq!(
        (&kd.path, kd.file.as_str(), kd.line),
        (&dir.join("m/t.png"), lib.as_str(), 2)
    );
    assert_eq!(maps.specular.as_ref().unwrap().path, dir.join("m/t.png"));
    let w: Vec<String> = m.warnings.iter().map(|w| w.to_string()).collect();
    let m_dir = dir.join("m").display().to_string();
    assert_eq!(
        w,
        [format!("{lib}:4: warning: texture `x.png` not found (tried {m_dir}/x.png, also ignoring case); the surface is shaded without it")]
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Reads a shared model's MTL file in its folder.
fn shared_mtl(rel: &str) -> Option<(Vec<MeshMaterial>, Vec<Warning>)> {
    let path: PathBuf = model(rel)?;
    let text = std::fs::read_to_string(&path).unwrap();
    let mut w = Vec::new();
    let file = path.display().to_string();
    let m = parse_mtl_in(&file, &text, path.parent().unwrap(), &mut w).unwrap();
    Some((m, w))
}

/// The materials with a diffuse, a bump and an opacity map.
fn map_counts(m: &[MeshMaterial]) -> [usize; 3] {
    let count = |f: fn(&MeshMaps) -> bool| m.iter().filter(|m| f(&m.maps)).count();
    [
        count(|m| m.diffuse.is_some()),
        count(|m| m.bump.is_some()),
        count(|m| m.alpha.is_some()),
    ]
}

#[test]
fn sponza_and_sibenik_find_every_texture() {
    // Counted in the files with grep: materials with `map_Kd`, with `bump` or `map_bump`,
    // with `map_d`.
    if let Some((m, w)) = shared_mtl("sponza/sponza.mtl") {
        assert!(w.is_empty(), "{w:?}");
        assert_eq!(m.len(), 20);
        assert_eq!(map_counts(&m), [19, 18, 0]);
        let arch = m.iter().find(|m| m.name == "sp_00_luk_mali").unwrap();
        let kd = arch.maps.diffuse.as_ref().unwrap();
        assert_eq!(
            kd.path.file_name().unwrap(),
            "sp_luk.JPG",
            "named SP_LUK.JPG"
        );
        assert_eq!(kd.line, 16);
        assert_eq!(
            (arch.dissolve, arch.ior, arch.illum),
            (Some(1.0), Some(1.5), Some(2))
        );
        assert_eq!(arch.transmission_filter, Some(Vec3::ONE));
    }
    if let Some((m, w)) = shared_mtl("sibenik/sibenik.mtl") {
        assert!(w.is_empty(), "{w:?}");
        assert_eq!(m.len(), 15);
        assert_eq!(map_counts(&m), [8, 5, 0]);
        let glass = m.iter().find(|m| m.name == "staklo").unwrap();
        assert_eq!((glass.dissolve, glass.illum), (None, Some(6)));
        assert_eq!(glass.transmission_filter, Some(Vec3::splat(0.5)));
        assert!(
            m.iter().any(|m| m.dissolve == Some(0.8)),
            "d 0.8, then Tr 0.2"
        );
    }
}

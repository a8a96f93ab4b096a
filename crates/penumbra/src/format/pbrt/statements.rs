//! The statement loop: transforms, attribute blocks, named coordinate systems, includes and
//! object instancing; the other statements are handed to their modules.

use super::params::Params;
use super::tokens::{Token, Tokens};
use super::{Block, Fail, Reader, Saved, MAX_ATTRIBUTE_DEPTH};
use crate::error::Result;
use glam::{DMat4, DVec3};

/// A statement's positional arguments, read from the tokens after its keyword.
pub(super) struct Args<'t, 'a> {
    tokens: &'t mut Tokens<'a>,
    line: usize,
}

impl Args<'_, '_> {
    /// `n` numbers, bare or (for the matrix statements) in one bracketed array.
    fn numbers(&mut self, n: usize, bracketed: bool) -> std::result::Result<Vec<f64>, Fail> {
        let mut out = Vec::with_capacity(n);
        let open = bracketed && matches!(self.tokens.peek()?, Some((Token::Open, _)));
        if open {
            self.tokens.next()?;
        }
        while out.len() < n {
            match self.tokens.next()? {
                Some((Token::Word(w), line)) => match w.parse::<f64>() {
                    Ok(v) if v.is_finite() => out.push(v),
                    _ => {
                        return Err(Fail::at(
                            line,
                            format!(
                                "`{}` is not a finite number (it takes {n} numbers)",
                                super::super::text::shown(w)
                            ),
                        ))
                    }
                },
                other => {
                    let (found, line) = match other {
                        Some((t, l)) => (t.shown(), l),
                        None => ("the end of the file".to_string(), self.line),
                    };
                    return Err(Fail::at(
                        line,
                        format!("takes {n} numbers; found {} and then {found}", out.len()),
                    ));
                }
            }
        }
        if open {
            match self.tokens.next()? {
                Some((Token::Close, _)) => {}
                _ => return Err(Fail::at(self.line, format!("takes [ {n} numbers ]"))),
            }
        }
        Ok(out)
    }

    /// One quoted string.
    pub(super) fn string(&mut self) -> std::result::Result<String, Fail> {
        match self.tokens.next()? {
            Some((Token::Str(s), _)) => Ok(s.into_owned()),
            Some((t, line)) => Err(Fail::at(
                line,
                format!("takes a quoted string; found {}", t.shown()),
            )),
            None => Err(Fail::at(
                self.line,
                "takes a quoted string; found the end of the file".to_string(),
            )),
        }
    }

    /// The parameter list that follows.
    pub(super) fn params(&mut self) -> std::result::Result<Params, Fail> {
        Params::read(self.tokens)
    }
}

/// pbrt's `LookAt`: the camera-from-world matrix of an eye at `eye` looking at `at`, with
/// x = normalize(up x view), y = view x x and z the view (a left-handed camera space).
pub(super) fn look_at(eye: DVec3, at: DVec3, up: DVec3) -> std::result::Result<DMat4, String> {
    let dir = (at - eye).normalize_or_zero();
    let right = up.normalize_or_zero().cross(dir);
    if dir == DVec3::ZERO || !(right.length() > 1e-12) {
        return Err(
            "the eye and the point looked at coincide, or up is parallel to the view".into(),
        );
    }
    let right = right.normalize();
    let new_up = dir.cross(right);
    let world_from_camera = DMat4::from_cols(
        right.extend(0.0),
        new_up.extend(0.0),
        dir.extend(0.0),
        eye.extend(1.0),
    );
    Ok(world_from_camera.inverse())
}

impl Reader {
    /// Reads every statement of `text`.
    pub(super) fn statements(&mut self, text: &str) -> Result<()> {
        let mut tokens = Tokens::new(text);
        loop {
            let (token, line) = match tokens.next() {
                Ok(Some(t)) => t,
                Ok(None) => return Ok(()),
                Err(e) => return Err(self.error("", e.into())),
            };
            let Token::Word(keyword) = token else {
                return Err(self.error(
                    "",
                    Fail::at(
                        line,
                        format!("expected a statement, found {}", token.shown()),
                    ),
                ));
            };
            let mut args = Args {
                tokens: &mut tokens,
                line,
            };
            self.statement(keyword, &mut args)?;
        }
    }

    fn statement(&mut self, keyword: &str, args: &mut Args) -> Result<()> {
        let line = args.line;
        let fail = |r: &Reader, f: Fail| r.error(keyword, f);
        macro_rules! tried {
            ($e:expr) => {
                match $e {
                    Ok(v) => v,
                    Err(f) => return Err(fail(self, f)),
                }
            };
        }
        match keyword {
            "Identity" => self.state.ctm = DMat4::IDENTITY,
            "Translate" => {
                let v = tried!(args.numbers(3, false));
                self.concat(DMat4::from_translation(DVec3::new(v[0], v[1], v[2])));
            }
            "Scale" => {
                let v = tried!(args.numbers(3, false));
                self.concat(DMat4::from_scale(DVec3::new(v[0], v[1], v[2])));
            }
            "Rotate" => {
                let v = tried!(args.numbers(4, false));
                let axis = DVec3::new(v[1], v[2], v[3]);
                if !(axis.length() > 0.0) {
                    return Err(fail(
                        self,
                        Fail::at(line, "the rotation axis is zero".into()),
                    ));
                }
                self.concat(DMat4::from_axis_angle(axis.normalize(), v[0].to_radians()));
            }
            "LookAt" => {
                let v = tried!(args.numbers(9, false));
                let m = tried!(look_at(
                    DVec3::new(v[0], v[1], v[2]),
                    DVec3::new(v[3], v[4], v[5]),
                    DVec3::new(v[6], v[7], v[8]),
                )
                .map_err(|m| Fail::at(line, m)));
                self.concat(m);
            }
            "Transform" | "ConcatTransform" => {
                let v = tried!(args.numbers(16, true));
                // pbrt lists the matrix column by column (translation last).
                let m = DMat4::from_cols_slice(&v);
                if keyword == "Transform" {
                    self.state.ctm = m;
                } else {
                    self.concat(m);
                }
            }
            "CoordinateSystem" => {
                let name = tried!(args.string());
                self.named_coordinates.insert(name, self.state.ctm);
            }
            "CoordSysTransform" => {
                let name = tried!(args.string());
                match self.named_coordinates.get(&name) {
                    Some(m) => self.state.ctm = *m,
                    None => self.warn(
                        line,
                        format!("CoordSysTransform: no coordinate system \"{name}\" (ignored)"),
                    ),
                }
            }
            "ActiveTransform" => {
                let _ = args.tokens.next();
                self.unsupported(
                    "ActiveTransform",
                    line,
                    "ActiveTransform: moving transforms are not read; every transform applies \
                     at all times",
                );
            }
            "TransformTimes" => {
                tried!(args.numbers(2, false));
                self.unsupported("TransformTimes", line, "TransformTimes: motion is not read");
            }
            "ReverseOrientation" => self.state.reverse = !self.state.reverse,
            "AttributeBegin" | "TransformBegin" => {
                let block = if keyword == "AttributeBegin" {
                    Block::Attribute
                } else {
                    Block::Transform
                };
                tried!(self.open(block, line));
            }
            "AttributeEnd" | "TransformEnd" => {
                let block = if keyword == "AttributeEnd" {
                    Block::Attribute
                } else {
                    Block::Transform
                };
                tried!(self.close(block, line));
            }
            "Attribute" => {
                tried!(args.string());
                tried!(args.params());
                self.unsupported(
                    "Attribute",
                    line,
                    "Attribute: shared parameters are not read",
                );
            }
            "Option" | "ColorSpace" | "Accelerator" | "MakeNamedMedium" | "MediumInterface" => {
                // `Option` is one parameter; `ColorSpace` a name; `MediumInterface` one or
                // two names; the others a name and parameters.
                match keyword {
                    "Option" => {
                        tried!(args.params());
                    }
                    "ColorSpace" => {
                        tried!(args.string());
                    }
                    "MediumInterface" => {
                        tried!(args.string());
                        if let Ok(Some((Token::Str(_), _))) = args.tokens.peek() {
                            tried!(args.string());
                        }
                    }
                    _ => {
                        tried!(args.string());
                        tried!(args.params());
                    }
                }
                let what = match keyword {
                    "Option" => "Option: pbrt's options do not apply",
                    "ColorSpace" => "ColorSpace: colours are read as linear sRGB",
                    "Accelerator" => "Accelerator: penumbra chooses its own structure",
                    _ => "participating media are not rendered",
                };
                self.unsupported(keyword, line, &format!("{keyword}: {what}"));
            }
            "WorldBegin" => {
                self.state.ctm = DMat4::IDENTITY;
                self.named_coordinates
                    .insert("world".to_string(), DMat4::IDENTITY);
                self.begin_world();
            }
            "WorldEnd" => {}
            "Camera" | "Film" | "Sampler" | "Integrator" | "PixelFilter" => {
                let kind = tried!(args.string());
                let params = tried!(args.params());
                tried!(self.option_statement(keyword, &kind, &params, line));
                self.unread(keyword, &kind, &params);
            }
            "Material" => {
                let kind = tried!(args.string());
                let params = tried!(args.params());
                let m = tried!(self.material(&kind, &params, line));
                self.state.material = m;
                self.unread(keyword, &kind, &params);
            }
            "MakeNamedMaterial" => {
                let name = tried!(args.string());
                let params = tried!(args.params());
                let kind = tried!(params.string("type", super::params::ParamType::String))
                    .unwrap_or("diffuse")
                    .to_string();
                let m = tried!(self.material(&kind, &params, line));
                self.named_materials.insert(name, m);
                self.unread(keyword, &kind, &params);
            }
            "NamedMaterial" => {
                let name = tried!(args.string());
                match self.named_materials.get(&name) {
                    Some(m) => self.state.material = *m,
                    None => {
                        return Err(fail(
                            self,
                            Fail::at(line, format!("no material named \"{name}\"")),
                        ))
                    }
                }
            }
            "Texture" => {
                let name = tried!(args.string());
                let ty = tried!(args.string());
                let class = tried!(args.string());
                let params = tried!(args.params());
                tried!(self.texture_statement(&name, &ty, &class, &params, line));
                self.unread(keyword, &class, &params);
            }
            "LightSource" => {
                let kind = tried!(args.string());
                let params = tried!(args.params());
                tried!(self.light_source(&kind, &params, line));
                self.unread(keyword, &kind, &params);
            }
            "AreaLightSource" => {
                let kind = tried!(args.string());
                let params = tried!(args.params());
                tried!(self.area_light_source(&kind, &params, line));
                self.unread(keyword, &kind, &params);
            }
            "Shape" => {
                let kind = tried!(args.string());
                let params = tried!(args.params());
                self.shape(&kind, &params, line)
                    .map_err(|e| e.into_error(self, keyword))?;
                self.unread(keyword, &kind, &params);
            }
            "ObjectBegin" => {
                let name = tried!(args.string());
                tried!(self.object_begin(name, line));
            }
            "ObjectEnd" => tried!(self.object_end(line)),
            "ObjectInstance" => {
                let name = tried!(args.string());
                self.object_instance(&name, line)
                    .map_err(|e| e.into_error(self, keyword))?;
            }
            "Include" | "Import" => {
                let name = tried!(args.string());
                let path = self.resolve(&name);
                self.builder.record_file(&path);
                let depth = self.include_stack.len();
                self.include(&path, depth).map_err(|e| match e {
                    crate::Error::Read { source, .. } => fail(
                        self,
                        Fail::at(line, format!("cannot read {}: {source}", path.display())),
                    ),
                    crate::Error::Unsupported(m) => fail(self, Fail::at(line, m)),
                    other => other,
                })?;
            }
            other => {
                return Err(fail(
                    self,
                    Fail::at(
                        line,
                        format!(
                            "unknown statement `{}` (not one of pbrt-v4's)",
                            super::super::text::shown(other)
                        ),
                    ),
                ))
            }
        }
        Ok(())
    }

    fn concat(&mut self, m: DMat4) {
        self.state.ctm *= m;
    }

    fn open(&mut self, block: Block, line: usize) -> std::result::Result<(), Fail> {
        if self.saved.len() >= MAX_ATTRIBUTE_DEPTH {
            return Err(Fail::at(
                line,
                format!("blocks nest more than {MAX_ATTRIBUTE_DEPTH} deep"),
            ));
        }
        self.saved.push(Saved {
            state: self.state.clone(),
            block,
            file: self.place.file.clone(),
            line,
        });
        Ok(())
    }

    /// Closes the innermost block, which must be a `block`.
    pub(super) fn close(&mut self, block: Block, line: usize) -> std::result::Result<(), Fail> {
        let closer = match block {
            Block::Attribute => "AttributeEnd",
            Block::Transform => "TransformEnd",
            Block::Object => "ObjectEnd",
        };
        match self.saved.last() {
            None => Err(Fail::at(
                line,
                format!("{closer} without {}", block.opener()),
            )),
            Some(s) if s.block != block => Err(Fail::at(
                line,
                format!(
                    "{closer} closes the {} of {}:{}",
                    s.block.opener(),
                    s.file,
                    s.line
                ),
            )),
            Some(_) => {
                let s = self.saved.pop().expect("checked above");
                if block == Block::Transform {
                    // TransformEnd restores only the transform.
                    self.state.ctm = s.state.ctm;
                } else {
                    self.state = s.state;
                }
                Ok(())
            }
        }
    }

    /// Opens an object definition's block.
    pub(super) fn open_object(&mut self, line: usize) -> std::result::Result<(), Fail> {
        self.open(Block::Object, line)
    }

    /// Warns of the parameters of `statement kind` that nothing read.
    fn unread(&mut self, statement: &str, kind: &str, params: &Params) {
        let unread: Vec<(String, usize)> =
            params.unread().map(|p| (p.name.clone(), p.line)).collect();
        for (name, line) in unread {
            self.note_once(
                &format!("param {statement} {kind} {name}"),
                line,
                format!("{statement} \"{kind}\": parameter \"{name}\" is not read (warned once)"),
            );
        }
    }
}

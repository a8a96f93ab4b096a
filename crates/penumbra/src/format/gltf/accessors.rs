//! Checks that make reading an accessor safe: the element type its attribute allows, a count
//! in bounds, and every byte it reads (its own, and its sparse indices' and values') inside its
//! buffer view and buffer. The `gltf` crate's readers index without these checks.

use super::GltfError;
use gltf::accessor::{DataType, Dimensions};

/// The most elements one accessor may hold: 2^28 (a quarter of a billion vertices).
pub const MAX_ELEMENTS: usize = 1 << 28;

/// The most elements of a sparse accessor without a bufferView (zeros but for its sparse
/// values, which no buffer's size bounds): such accessors hold morph-target deltas, not
/// whole meshes.
pub const MAX_SPARSE_ONLY_ELEMENTS: usize = 1 << 16;

/// The element types an attribute allows (the core specification's table).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Kind {
    /// POSITION, NORMAL: float VEC3.
    Vec3,
    /// TANGENT: float VEC4.
    Vec4,
    /// TEXCOORD_n: VEC2 of float, or normalized unsigned byte or short.
    TexCoord,
    /// COLOR_n: VEC3 or VEC4 of float, or normalized unsigned byte or short.
    Color,
    /// Indices: SCALAR unsigned byte, short or int.
    Index,
}

impl Kind {
    fn allows(self, a: &gltf::Accessor) -> bool {
        let (t, d, normalized) = (a.data_type(), a.dimensions(), a.normalized());
        let unorm = matches!(t, DataType::U8 | DataType::U16) && normalized;
        match self {
            Kind::Vec3 => t == DataType::F32 && d == Dimensions::Vec3,
            Kind::Vec4 => t == DataType::F32 && d == Dimensions::Vec4,
            Kind::TexCoord => d == Dimensions::Vec2 && (t == DataType::F32 || unorm),
            Kind::Color => {
                matches!(d, Dimensions::Vec3 | Dimensions::Vec4) && (t == DataType::F32 || unorm)
            }
            Kind::Index => {
                d == Dimensions::Scalar
                    && matches!(t, DataType::U8 | DataType::U16 | DataType::U32)
                    && !normalized
            }
        }
    }

    fn expected(self) -> &'static str {
        match self {
            Kind::Vec3 => "float VEC3",
            Kind::Vec4 => "float VEC4",
            Kind::TexCoord => "VEC2 of float or normalized unsigned byte or short",
            Kind::Color => "VEC3 or VEC4 of float or normalized unsigned byte or short",
            Kind::Index => "SCALAR unsigned byte, short or int",
        }
    }
}

/// Checks `a` (used as `kind` by the primitive at `what`) before it is read.
pub(super) fn check(
    a: &gltf::Accessor,
    kind: Kind,
    buffers: &[Vec<u8>],
    what: &str,
) -> Result<(), GltfError> {
    let at = format!("{what} (accessors[{}])", a.index());
    if !kind.allows(a) {
        return Err(GltfError::at(
            &at,
            format!(
                "{:?} {:?}{} elements where {} is expected",
                a.data_type(),
                a.dimensions(),
                if a.normalized() { " normalized" } else { "" },
                kind.expected()
            ),
        ));
    }
    let count = a.count();
    if count == 0 || count > MAX_ELEMENTS {
        return Err(GltfError::at(
            &at,
            format!("count {count}: an accessor holds 1 to {MAX_ELEMENTS} elements"),
        ));
    }
    let size = a.size();
    match a.view() {
        Some(view) => span(&view, a.offset(), count, size, buffers, &at)?,
        None if a.sparse().is_none() => {
            return Err(GltfError::at(
                &at,
                "has neither a bufferView nor sparse values: nothing to read".to_string(),
            ))
        }
        None if count > MAX_SPARSE_ONLY_ELEMENTS => {
            return Err(GltfError::at(
                &at,
                format!(
                    "count {count}: a sparse accessor without a bufferView holds at most \
                     {MAX_SPARSE_ONLY_ELEMENTS} elements"
                ),
            ))
        }
        None => {}
    }
    if let Some(sparse) = a.sparse() {
        let n = sparse.count();
        if n == 0 || n > count {
            return Err(GltfError::at(
                &at,
                format!("sparse count {n}: between 1 and the accessor's count {count} expected"),
            ));
        }
        let indices = sparse.indices();
        span(
            &indices.view(),
            indices.offset(),
            n,
            indices.index_type().size(),
            buffers,
            &format!("{at}.sparse.indices"),
        )?;
        let values = sparse.values();
        span(
            &values.view(),
            values.offset(),
            n,
            size,
            buffers,
            &format!("{at}.sparse.values"),
        )?;
    }
    Ok(())
}

/// Checks that `count` elements of `size` bytes at `offset` in `view` (at its stride) lie in
/// the view, and the view in its buffer.
fn span(
    view: &gltf::buffer::View,
    offset: usize,
    count: usize,
    size: usize,
    buffers: &[Vec<u8>],
    at: &str,
) -> Result<(), GltfError> {
    let data = &buffers[view.buffer().index()];
    if super::source::view_range(view.offset(), view.length(), data.len()).is_none() {
        return Err(GltfError::at(at, super::source::out_of_range(view)));
    }
    let stride = view.stride().unwrap_or(size);
    if stride < size {
        return Err(GltfError::at(
            at,
            format!("byteStride {stride} is less than its {size}-byte elements"),
        ));
    }
    let end = stride
        .checked_mul(count - 1)
        .and_then(|x| x.checked_add(size))
        .and_then(|x| x.checked_add(offset));
    match end {
        Some(end) if end <= view.length() => Ok(()),
        _ => Err(GltfError::at(
            at,
            format!(
                "{count} elements of {size} bytes from byte {offset} at stride {stride} reach \
                 past the {} bytes of bufferViews[{}]",
                view.length(),
                view.index()
            ),
        )),
    }
}

//! The ways a batch query may walk its rays through a mesh's BVH (`penumbra trace
//! --traversal`, Python `traversal=`); the walks themselves are in `mesh_batch.rs`.

/// How a batch query walks its rays through a mesh's BVH (`penumbra trace --traversal`). The
/// answers are the same whichever is chosen, up to near ties in packets: these visit the
/// triangles in the packet's order, not the ray's, so where two triangles lie within a few
/// ulps of each other along a ray (a shared edge, touching surfaces) either may be reported.
/// Only the speed differs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum BatchTraversal {
    /// Small meshes streamed through their groups of triangles in packets of sixteen rays
    /// (AVX-512) or eight (AVX2; `ray_stream`); else coherent rays in
    /// packets, incoherent ones interleaved where the tree is larger than the caches, one by
    /// one otherwise (see [`super::MeshBvh::coherent`]).
    #[default]
    Auto,
    /// One ray after another (what a renderer's single-ray query does).
    Single,
    /// Always interleaved.
    Interleaved,
    /// Packets of up to eight consecutive rays where their directions allow (same signs
    /// and dominant axis; AVX2), the rest one by one; small meshes as in `Auto`.
    Packets,
    /// Small meshes as in `Auto` (every answer bit for bit the single-ray one, but that a
    /// zero may have the other sign; of triangles hit at exactly the same t, either may be
    /// reported), the rest one by one: the path tracer's batches, whose images equal those
    /// of tracing one ray at a time. Neither packets of eight (whose near ties may differ)
    /// nor interleaving, which loses on the wavefront's rays, neighbours in the image
    /// (docs/benchmark-log.md, "wavefronts").
    Exact,
}

impl BatchTraversal {
    /// All modes.
    pub const ALL: [BatchTraversal; 5] = [
        BatchTraversal::Auto,
        BatchTraversal::Single,
        BatchTraversal::Interleaved,
        BatchTraversal::Packets,
        BatchTraversal::Exact,
    ];

    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            BatchTraversal::Auto => "auto",
            BatchTraversal::Single => "single",
            BatchTraversal::Interleaved => "interleaved",
            BatchTraversal::Packets => "packets",
            BatchTraversal::Exact => "exact",
        }
    }

    /// Parses a name.
    pub fn parse(s: &str) -> Option<BatchTraversal> {
        Self::ALL.into_iter().find(|m| m.name() == s)
    }
}

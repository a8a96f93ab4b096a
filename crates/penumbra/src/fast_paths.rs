//! Which query takes which fast path, and the limits that decide it, in one place. Each
//! limit is a named constant with its reason; each decision that needs only numbers is a pure
//! function here, so the tests below pin every boundary. `docs/ARCHITECTURE.md` ("Fast
//! paths") draws the dispatch and names the file of each path's triangle test.
//!
//! Every path gives each ray the answer it would get alone (packets up to near ties, see
//! [`BatchTraversal`]); the rules only choose the fastest way to get it.

use crate::geometry::BatchTraversal;
use crate::scene::{LightSelection, NextEventEstimation};
use crate::simd::Level;

/// A scene's largest static mesh in world space takes the wavefront's batches through its own
/// batch walk from this many triangles: a floor of two triangles gains nothing from it (the
/// course `hw2` scenes, within noise), twelve triangles among five other objects do
/// (`hw4/mis` path traced, +20 %). Smaller meshes stay in the top level with the rest.
pub const BATCH_MIN_TRIANGLES: usize = 4;

/// Up to this many objects besides the batch mesh, all static spheres or quad lights, are
/// tested sixteen rays at a time (`scene/batch_lanes.rs`); more go ray by ray through the top
/// level's tree, whose boxes then pay for themselves.
pub const LANE_OBJECTS_MAX: usize = 8;

/// Meshes of at most this many four-triangle leaf packets (48 triangles where the packets are
/// full) are streamed whole through their groups of up to twelve triangles
/// (`geometry/small_mesh.rs`, `geometry/ray_stream/`); beyond, the tree's boxes prune more
/// than a stream's group boxes do.
pub const SMALL_MESH_MAX_PACKETS: usize = 12;

/// A small mesh of one group (such as a floor of two triangles) is traced faster one ray at a
/// time than streamed (`hw4/ggx`: 0.94x streamed), so streams need at least this many groups.
pub const STREAM_MIN_GROUPS: usize = 2;

/// The rays of one stream packet at `level` (sixteen with AVX-512, eight with AVX2; none
/// without): a batch of fewer rays than one packet goes another way, its packets mostly
/// empty.
pub fn stream_packet(level: Level) -> Option<usize> {
    match level {
        Level::Avx512 => Some(16),
        Level::Avx2 => Some(8),
        Level::Baseline => None,
    }
}

/// A run of consecutive rays that can share a packet of eight (same direction signs and
/// dominant axis) is traced as a packet from this many rays: shorter runs are traced one by
/// one, the packet's set-up not paying for so few lanes.
pub const PACKET_MIN_RUN: usize = 4;

/// Trees smaller than this stay in a core's caches (two 2 MiB L2s' worth), so interleaving
/// rays, which hides memory latency, gains nothing there.
pub const INTERLEAVE_MIN_BYTES: usize = 4 << 20;

/// Interleaving keeps [`crate::accel::wide::IN_FLIGHT`] rays in flight; a batch of fewer than
/// two such sets leaves it nothing to switch between.
pub const INTERLEAVE_MIN_RAYS: usize = 2 * crate::accel::wide::IN_FLIGHT;

/// Neighbouring rays within 2 degrees of each other count as coherent (with origins within
/// 1 % of the mesh's size, see [`crate::geometry::MeshBvh::coherent`]).
pub const COHERENT_COS: f32 = 0.999_39;

/// Up to this many emitters, the path tracer's lanes pick a light by counting the cumulative
/// values at or below each lane's number (`light/planar.rs`); beyond, each lane searches the
/// distribution.
pub const COUNTED_EMITTERS_MAX: usize = 16;

/// How one batch of rays walks a mesh's BVH (`geometry/mesh_batch.rs`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshWalk {
    /// Packets of up to eight rays through the tree (AVX2): `geometry/ray_packet.rs`.
    Packets,
    /// The rays sorted by shear axes and streamed through a small mesh's groups:
    /// `geometry/ray_stream/`.
    Streams,
    /// Rays interleaved, each prefetching its next node while others are tested.
    Interleaved,
    /// One ray after another, as [`crate::geometry::MeshBvh::intersect`] does.
    Single,
}

/// What the choice of a [`MeshWalk`] looks at, besides the mode.
#[derive(Clone, Copy, Debug)]
pub struct MeshBatch {
    /// The SIMD level the fast paths run at ([`crate::simd::level`]).
    pub level: Level,
    /// Groups of the mesh's small-mesh form; zero for a mesh above
    /// [`SMALL_MESH_MAX_PACKETS`].
    pub stream_groups: usize,
    /// Rays in the batch.
    pub rays: usize,
    /// Bytes of the mesh's tree and triangles.
    pub tree_bytes: usize,
}

/// The walk of one batch: small meshes of several groups are streamed in `Auto`, `Packets`
/// and `Exact` where the batch fills a stream packet; `Auto` takes packets for coherent rays
/// (asking `coherent` only there, as it samples the rays) and interleaves incoherent rays
/// through trees larger than the caches. Packets need AVX2; without it they fall back to
/// single rays.
pub fn mesh_walk(
    mode: BatchTraversal,
    batch: MeshBatch,
    coherent: impl FnOnce() -> bool,
) -> MeshWalk {
    let packets = batch.level >= Level::Avx2;
    let streams = batch.stream_groups >= STREAM_MIN_GROUPS
        && stream_packet(batch.level).is_some_and(|n| batch.rays >= n);
    match mode {
        BatchTraversal::Single => MeshWalk::Single,
        BatchTraversal::Interleaved => MeshWalk::Interleaved,
        BatchTraversal::Packets | BatchTraversal::Auto | BatchTraversal::Exact if streams => {
            MeshWalk::Streams
        }
        BatchTraversal::Packets if packets => MeshWalk::Packets,
        BatchTraversal::Packets | BatchTraversal::Exact => MeshWalk::Single,
        BatchTraversal::Auto => {
            let coherent = coherent();
            if coherent && packets {
                MeshWalk::Packets
            } else if !coherent
                && batch.tree_bytes >= INTERLEAVE_MIN_BYTES
                && batch.rays >= INTERLEAVE_MIN_RAYS
            {
                MeshWalk::Interleaved
            } else {
                MeshWalk::Single
            }
        }
    }
}

/// How the path tracer's lanes read their chosen lights' data from the planar emitters'
/// table (`integrator/path/lanes.rs`, `pick_lights`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LightRead {
    /// The whole table in one AVX-512 register, one permute per quantity: at most sixteen.
    Permute,
    /// The whole table in one AVX2 register, one permute per half of the lanes: at most
    /// eight.
    PermuteHalves,
    /// A gather per quantity (any table).
    Gather,
}

/// The read of a table of `emitters` entries at `level`: a permute where the table fits a
/// register, as gathers are slower (AVX2's slower still).
pub fn light_read(level: Level, emitters: usize) -> LightRead {
    match level {
        Level::Avx512 if emitters <= 16 => LightRead::Permute,
        Level::Avx512 | Level::Avx2 if emitters <= 8 => LightRead::PermuteHalves,
        _ => LightRead::Gather,
    }
}

/// Whether the path tracer's lanes (`integrator/path/lanes.rs`) may take vertices under the
/// light selection `selection` and next event estimation `nee`, in a scene with punctual
/// lights or not (`punctual`). The lanes choose lights from the planar emitters' power
/// distribution (or the environment, by its share of the power), sixteen at a time from one
/// table; a selection that depends on the shading point (the light BVH) is left to the
/// scalar vertex whenever a light is chosen or weighed by its probability, that is with next
/// event estimation on or MIS: a BVH walk per lane would be sixteen gathers per level. So
/// are the vertices of scenes with point, spot or directional lights under next event
/// estimation, which the lanes do not sample: a delta light's sample is another kind of
/// light in every lane's choice, for scenes that the glTF and pbrt readers bring, not the
/// course's (without light sampling nothing asks for them).
pub fn lane_vertices(selection: LightSelection, nee: NextEventEstimation, punctual: bool) -> bool {
    nee == NextEventEstimation::Off || (selection == LightSelection::Power && !punctual)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_leave_point_dependent_light_choices_to_the_scalar_vertex() {
        use NextEventEstimation::{Mis, Off, On};
        for nee in [Off, On, Mis] {
            assert!(lane_vertices(LightSelection::Power, nee, false));
        }
        // Without light sampling nothing asks which light was chosen.
        assert!(lane_vertices(LightSelection::Bvh, Off, false));
        assert!(!lane_vertices(LightSelection::Bvh, On, false));
        assert!(!lane_vertices(LightSelection::Bvh, Mis, false));
    }

    #[test]
    fn lanes_leave_scenes_with_punctual_lights_under_light_sampling_to_the_scalar_vertex() {
        use NextEventEstimation::{Mis, Off, On};
        for selection in [LightSelection::Power, LightSelection::Bvh] {
            assert!(lane_vertices(selection, Off, true));
            assert!(!lane_vertices(selection, On, true));
            assert!(!lane_vertices(selection, Mis, true));
        }
    }

    fn batch(level: Level, stream_groups: usize, rays: usize, tree_bytes: usize) -> MeshBatch {
        MeshBatch {
            level,
            stream_groups,
            rays,
            tree_bytes,
        }
    }

    fn walk(mode: BatchTraversal, b: MeshBatch, coherent: bool) -> MeshWalk {
        mesh_walk(mode, b, || coherent)
    }

    #[test]
    fn streams_need_two_groups_and_a_full_stream_packet() {
        use BatchTraversal::*;
        for mode in [Auto, Packets, Exact] {
            for coherent in [false, true] {
                let w = |level, groups, rays| walk(mode, batch(level, groups, rays, 0), coherent);
                assert_eq!(w(Level::Avx2, 2, 8), MeshWalk::Streams);
                assert_ne!(w(Level::Avx2, 2, 7), MeshWalk::Streams);
                assert_ne!(w(Level::Avx2, 1, 1000), MeshWalk::Streams);
                assert_eq!(w(Level::Avx512, 2, 16), MeshWalk::Streams);
                assert_ne!(w(Level::Avx512, 2, 15), MeshWalk::Streams);
                assert_ne!(w(Level::Baseline, 4, 1000), MeshWalk::Streams);
            }
        }
        for mode in [Single, Interleaved] {
            assert_ne!(
                walk(mode, batch(Level::Avx512, 4, 1000, 0), true),
                MeshWalk::Streams
            );
        }
    }

    #[test]
    fn packets_need_avx2() {
        let big = 1 << 30;
        for mode in [BatchTraversal::Packets, BatchTraversal::Auto] {
            assert_eq!(
                walk(mode, batch(Level::Avx2, 0, 64, big), true),
                MeshWalk::Packets
            );
            assert_eq!(
                walk(mode, batch(Level::Baseline, 0, 64, big), true),
                MeshWalk::Single
            );
        }
        // Exact never takes packets, whose near ties may differ from a single ray's.
        assert_eq!(
            walk(
                BatchTraversal::Exact,
                batch(Level::Avx512, 0, 64, big),
                true
            ),
            MeshWalk::Single
        );
    }

    #[test]
    fn auto_interleaves_incoherent_rays_through_large_trees_only() {
        let auto = |rays, bytes, coherent| {
            walk(
                BatchTraversal::Auto,
                batch(Level::Avx2, 0, rays, bytes),
                coherent,
            )
        };
        let (rays, bytes) = (INTERLEAVE_MIN_RAYS, INTERLEAVE_MIN_BYTES);
        assert_eq!(auto(rays, bytes, false), MeshWalk::Interleaved);
        assert_eq!(auto(rays - 1, bytes, false), MeshWalk::Single);
        assert_eq!(auto(rays, bytes - 1, false), MeshWalk::Single);
        assert_eq!(auto(rays, bytes, true), MeshWalk::Packets);
        // Interleaving needs no SIMD.
        let baseline = batch(Level::Baseline, 0, rays, bytes);
        assert_eq!(
            walk(BatchTraversal::Auto, baseline, false),
            MeshWalk::Interleaved
        );
        assert_eq!(
            walk(
                BatchTraversal::Interleaved,
                batch(Level::Baseline, 0, 1, 0),
                true
            ),
            MeshWalk::Interleaved
        );
    }

    #[test]
    fn coherence_is_sampled_only_where_auto_needs_it() {
        let asked = std::cell::Cell::new(false);
        let small = batch(Level::Avx2, 3, 100, 0);
        for mode in BatchTraversal::ALL {
            asked.set(false);
            mesh_walk(mode, small, || {
                asked.set(true);
                true
            });
            assert!(!asked.get(), "{mode:?} streamed or fixed needs no sample");
        }
        mesh_walk(BatchTraversal::Auto, batch(Level::Avx2, 0, 100, 0), || {
            asked.set(true);
            true
        });
        assert!(asked.get());
    }

    #[test]
    fn light_tables_are_permuted_where_they_fit_a_register() {
        assert_eq!(light_read(Level::Avx512, 16), LightRead::Permute);
        assert_eq!(light_read(Level::Avx512, 1), LightRead::Permute);
        assert_eq!(light_read(Level::Avx512, 17), LightRead::Gather);
        assert_eq!(light_read(Level::Avx2, 8), LightRead::PermuteHalves);
        assert_eq!(light_read(Level::Avx2, 9), LightRead::Gather);
        assert_eq!(light_read(Level::Baseline, 1), LightRead::Gather);
    }

    #[test]
    fn stream_packets_match_the_lane_widths() {
        assert_eq!(stream_packet(Level::Avx512), Some(16));
        assert_eq!(stream_packet(Level::Avx2), Some(8));
        assert_eq!(stream_packet(Level::Baseline), None);
    }
}

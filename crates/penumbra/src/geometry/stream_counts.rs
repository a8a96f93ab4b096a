//! What the ray streams (`ray_stream`, x86-64 only: zero elsewhere) did, counted: rays, slab tests, group entries and packets, for nearest
//! hits and for shadow rays. The counts depend only on the rays and the mesh, never on the
//! machine's load, so a change to the streams (or to what feeds them) can be judged by them
//! where timings are too noisy (`penumbra render --stats` prints them). Each
//! `RayStreams` counts its own work and adds it to the process-wide totals once per
//! batch, a few atomic additions beside thousands of ray tests.

use std::sync::atomic::{AtomicU64, Ordering};

/// The work of the streams on one kind of query.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StreamCounts {
    /// Rays handed to the streams.
    pub rays: u64,
    /// Of those, the rays left to the caller (shear classes too small to stream, or a zero
    /// direction component).
    pub left: u64,
    /// Slab tests of a ray against a group's box.
    pub slab_tests: u64,
    /// Rays that entered a group's box (and were tested against its triangles).
    pub entries: u64,
    /// Packets of rays tested against a group's triangles.
    pub packets: u64,
}

impl StreamCounts {
    /// Rays tested per packet, of the register's lanes.
    pub fn rays_per_packet(&self) -> f64 {
        self.entries as f64 / self.packets.max(1) as f64
    }
}

/// The process-wide totals: nearest hits, then shadow rays, each field in
/// [`StreamCounts`]' order.
static TOTALS: [[AtomicU64; 5]; 2] = [const { [const { AtomicU64::new(0) }; 5] }; 2];

/// Adds one batch's counts (`any`: of shadow rays) to the process-wide totals.
#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
pub(crate) fn add_to_totals(counts: &StreamCounts, any: bool) {
    let fields = [
        counts.rays,
        counts.left,
        counts.slab_tests,
        counts.entries,
        counts.packets,
    ];
    for (total, n) in TOTALS[any as usize].iter().zip(fields) {
        if n != 0 {
            total.fetch_add(n, Ordering::Relaxed);
        }
    }
}

/// The streams' work in this process since it started (or since
/// [`reset_stream_counts`]): for nearest hits and for shadow rays.
pub fn stream_counts() -> [StreamCounts; 2] {
    [0, 1].map(|k| {
        let [rays, left, slab_tests, entries, packets] =
            std::array::from_fn(|f| TOTALS[k][f].load(Ordering::Relaxed));
        StreamCounts {
            rays,
            left,
            slab_tests,
            entries,
            packets,
        }
    })
}

/// Sets the process-wide counts back to zero.
pub fn reset_stream_counts() {
    TOTALS
        .iter()
        .flatten()
        .for_each(|t| t.store(0, Ordering::Relaxed));
}

//! What the GPU tests of every crate share (this one's, the viewer's): one device a test
//! binary, on any adapter (lavapipe where there is no GPU), or a logged skip.

use crate::adapter::{AdapterPolicy, Gpu};
use crate::error::GpuError;
use penumbra::test_support::{skip, SkipReason};
use std::sync::{Arc, OnceLock};

/// A device on any adapter, shared by the tests of one binary so that each kernel compiles
/// once, or `None` after a logged skip (a failure under `PENUMBRA_REQUIRE_GPU=1`). Any other
/// error than a missing adapter fails the test.
pub fn device() -> Option<Arc<Gpu>> {
    static SHARED: OnceLock<Result<Arc<Gpu>, String>> = OnceLock::new();
    let opened = SHARED.get_or_init(|| match Gpu::open(AdapterPolicy::AnyPreferHardware) {
        Ok(g) => Ok(Arc::new(g)),
        Err(GpuError::NoAdapter(why)) => Err(why),
        Err(e) => panic!("opening a GPU device failed: {e}"),
    });
    match opened {
        Ok(g) => Some(g.clone()),
        Err(why) => {
            skip(SkipReason::GpuMissing, why);
            None
        }
    }
}

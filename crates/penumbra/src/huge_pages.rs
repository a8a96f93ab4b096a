//! Large arrays that rays read at random (BVH nodes, triangle packets) placed on transparent
//! huge pages where Linux offers them (`MADV_HUGEPAGE`; with the common `madvise` setting
//! nothing else gets them). One TLB entry then covers 2 MiB instead of 4 KiB: incoherent rays
//! through a million triangles touch tens of megabytes at random, and on 4 KiB pages most of
//! those reads also miss the TLB. Embree places its BVH on huge pages too.

/// Arrays smaller than this stay where they are (a few huge pages gain nothing).
const MIN_BYTES: usize = 4 << 20;

/// `v` moved into memory advised for huge pages (a copy made before the pages are first
/// touched, which is when the kernel picks their size); `v` itself when small, off Linux, or
/// when the advice is refused.
pub fn advise_huge_pages<T: Copy>(v: Vec<T>) -> Vec<T> {
    let bytes = std::mem::size_of_val(v.as_slice());
    if bytes < MIN_BYTES {
        return v;
    }
    #[cfg(target_os = "linux")]
    {
        let mut out: Vec<T> = Vec::with_capacity(v.len());
        const PAGE: usize = 4096;
        let p = out.as_mut_ptr() as usize;
        let (start, end) = ((p + PAGE - 1) & !(PAGE - 1), (p + bytes) & !(PAGE - 1));
        // SAFETY: the range lies inside `out`'s allocation and is page-aligned; the advice
        // changes no contents.
        let ok = end > start
            && unsafe {
                libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE)
            } == 0;
        if ok {
            out.extend_from_slice(&v);
            return out;
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contents_survive_the_move() {
        let small: Vec<u32> = (0..1000).collect();
        assert_eq!(advise_huge_pages(small.clone()), small);
        let large: Vec<u64> = (0..(MIN_BYTES as u64 / 8 + 12345)).collect();
        assert_eq!(advise_huge_pages(large.clone()), large);
    }
}

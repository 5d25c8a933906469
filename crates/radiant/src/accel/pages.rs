//! Fixed arrays for the BVH's nodes and triangle blocks, on 2 MiB pages
//! where the operating system offers them.
//!
//! Incoherent rays over a large scene touch nodes and blocks all over tens
//! of megabytes; with 4 KiB pages nearly every such access also misses the
//! TLB (a 2048-entry second-level TLB covers 8 MiB), and the page walk
//! comes on top of the cache miss. Linux backs an anonymous mapping with
//! transparent huge pages when it is advised to (`madvise(MADV_HUGEPAGE)`,
//! the setting `madvise` in `/sys/kernel/mm/transparent_hugepage/enabled`),
//! which Embree also does for its BVH memory. Elsewhere, or when the kernel
//! declines, the array is an ordinary allocation: only speed depends on it.

use std::alloc::{Layout, alloc, dealloc, handle_alloc_error};
use std::ops::Deref;
use std::ptr::NonNull;

/// Size and alignment of a huge page (x86-64 and aarch64 Linux).
const HUGE_PAGE: usize = 2 << 20;

/// An immutable array of `T`, allocated on huge-page boundaries once it
/// spans at least one huge page.
pub(crate) struct PageArray<T: Copy> {
    ptr: NonNull<T>,
    len: usize,
}

// SAFETY: a PageArray owns its elements like a Box<[T]>.
unsafe impl<T: Copy + Send> Send for PageArray<T> {}
// SAFETY: shared access only reads.
unsafe impl<T: Copy + Sync> Sync for PageArray<T> {}

impl<T: Copy> PageArray<T> {
    /// A copy of `items`.
    pub fn from_slice(items: &[T]) -> PageArray<T> {
        let Some(layout) = Self::layout(items.len()) else {
            return PageArray { ptr: NonNull::dangling(), len: 0 };
        };
        // SAFETY: the layout has a non-zero size (checked in `layout`).
        let raw = unsafe { alloc(layout) };
        let Some(ptr) = NonNull::new(raw as *mut T) else { handle_alloc_error(layout) };
        if layout.align() == HUGE_PAGE {
            advise_huge_pages(raw, layout.size());
        }
        // SAFETY: the allocation holds `items.len()` elements and does not
        // overlap `items`; T is Copy, so a bitwise copy is a valid value.
        unsafe { std::ptr::copy_nonoverlapping(items.as_ptr(), ptr.as_ptr(), items.len()) };
        PageArray { ptr, len: items.len() }
    }

    /// The allocation's layout, `None` for no bytes. Arrays of at least a
    /// huge page are aligned and padded to huge pages.
    fn layout(len: usize) -> Option<Layout> {
        let bytes = size_of::<T>().checked_mul(len).expect("array size overflows");
        if bytes == 0 {
            return None;
        }
        let layout = if bytes >= HUGE_PAGE {
            Layout::from_size_align(bytes.next_multiple_of(HUGE_PAGE), HUGE_PAGE)
        } else {
            Layout::array::<T>(len)
        };
        Some(layout.expect("array layout"))
    }
}

/// Advises the kernel to back `[ptr, ptr + bytes)`, still untouched, with
/// transparent huge pages; a refusal only costs speed.
#[cfg(target_os = "linux")]
fn advise_huge_pages(ptr: *mut u8, bytes: usize) {
    // SAFETY: the range is one allocation of ours; the advice changes no
    // memory contents and its failure is harmless.
    unsafe { libc::madvise(ptr as *mut libc::c_void, bytes, libc::MADV_HUGEPAGE) };
}

#[cfg(not(target_os = "linux"))]
fn advise_huge_pages(_ptr: *mut u8, _bytes: usize) {}

impl<T: Copy> Drop for PageArray<T> {
    fn drop(&mut self) {
        if let Some(layout) = Self::layout(self.len) {
            // SAFETY: allocated in `from_slice` with this layout.
            unsafe { dealloc(self.ptr.as_ptr() as *mut u8, layout) };
        }
    }
}

impl<T: Copy> Deref for PageArray<T> {
    type Target = [T];

    fn deref(&self) -> &[T] {
        // SAFETY: `len` initialised elements (or a dangling pointer and 0).
        unsafe { std::slice::from_raw_parts(self.ptr.as_ptr(), self.len) }
    }
}

impl<T: Copy> Clone for PageArray<T> {
    fn clone(&self) -> Self {
        PageArray::from_slice(self)
    }
}

impl<T: Copy> Default for PageArray<T> {
    fn default() -> Self {
        PageArray::from_slice(&[])
    }
}

impl<T: Copy + PartialEq> PartialEq for PageArray<T> {
    fn eq(&self, other: &Self) -> bool {
        **self == **other
    }
}

impl<T: Copy + std::fmt::Debug> std::fmt::Debug for PageArray<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_large_and_empty_arrays_keep_their_elements() {
        for len in [0usize, 1, 1000, HUGE_PAGE / 4 + 3] {
            let items: Vec<u32> = (0..len as u32).collect();
            let array = PageArray::from_slice(&items);
            assert_eq!(&*array, items.as_slice());
            assert_eq!(array.clone(), array);
        }
        let large = PageArray::from_slice(&vec![7u64; HUGE_PAGE / 8]);
        assert_eq!(large.as_ptr() as usize % HUGE_PAGE, 0, "a huge-page-sized array starts on a huge page");
    }
}

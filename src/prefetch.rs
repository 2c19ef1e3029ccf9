//! A cache hint for the memory-bound loops (the DEM's contact law, drainage's walks over pores
//! in no spatial order): ask for the line holding `*p` a few iterations before its use.

/// Asks for the cache line holding `*p` ahead of its use (a hint; nothing on other targets).
#[inline(always)]
pub(crate) fn prefetch<T>(p: *const T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch never faults, whatever the address; SSE is part of the x86-64 baseline
    unsafe {
        std::arch::x86_64::_mm_prefetch(p as *const i8, std::arch::x86_64::_MM_HINT_T0);
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
}

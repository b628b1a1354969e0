//! Run-time dispatch of the hot loops to AVX2.
//!
//! The crate is built for the baseline target (SSE2 on x86-64), where the integration pass, the
//! cell keys and the counter draws are bound by shuffles and emulated 32-bit multiplies. Each of
//! those loops is also compiled with AVX2 enabled and picked at run time when the CPU has it, so
//! a game gets the wide loops without building for a newer CPU. Both versions do the same
//! operations in the same order (no fused multiply-add, no reassociation), so they give
//! bit-identical results.

use core::sync::atomic::{AtomicBool, Ordering};

static BASELINE_ONLY: AtomicBool = AtomicBool::new(false);

/// Whether the AVX2 versions of the hot loops run: the CPU has AVX2 and
/// [`force_baseline`] is off.
#[inline]
pub fn avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        !BASELINE_ONLY.load(Ordering::Relaxed) && std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Runs only the baseline versions (`true`) or lets the CPU's best run (`false`, the default):
/// for tests that compare the two, and for measuring what the wide loops bring.
pub fn force_baseline(on: bool) {
    BASELINE_ONLY.store(on, Ordering::Relaxed);
}

/// Defines the function written inside it twice: as built, and compiled with AVX2 enabled; a
/// call runs the AVX2 version when [`avx2`] says so. The body is one `#[inline(always)]`
/// function, so both versions are the same code.
macro_rules! dispatch {
    (
        $(#[$meta:meta])*
        $vis:vis fn $name:ident $(<$(const $c:ident: $ct:ty),*>)? ($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)?
        $body:block
    ) => {
        $(#[$meta])*
        #[inline]
        $vis fn $name $(<$(const $c: $ct),*>)? ($($arg: $ty),*) $(-> $ret)? {
            #[inline(always)]
            fn body $(<$(const $c: $ct),*>)? ($($arg: $ty),*) $(-> $ret)? $body
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx2")]
                fn wide $(<$(const $c: $ct),*>)? ($($arg: $ty),*) $(-> $ret)? {
                    body $(::<$($c),*>)? ($($arg),*)
                }
                if $crate::math::simd::avx2() {
                    // SAFETY: `avx2()` checked that this CPU has AVX2. The crate's one
                    // `unsafe`, expanded once per dispatched kernel.
                    #[allow(unsafe_code)]
                    return unsafe { wide $(::<$($c),*>)? ($($arg),*) };
                }
            }
            body $(::<$($c),*>)? ($($arg),*)
        }
    };
}
pub(crate) use dispatch;

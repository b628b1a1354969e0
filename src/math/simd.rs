//! Run-time dispatch of the hot loops to AVX2 and AVX-512.
//!
//! The crate is built for the baseline target (SSE2 on x86-64), where the integration pass, the
//! cell keys and the counter draws are bound by shuffles and emulated 32-bit multiplies. Each of
//! those loops is also compiled with AVX2 enabled, and with AVX-512F besides, and the widest the
//! CPU has is picked at run time, so a game gets the wide loops without building for a newer
//! CPU. Every version does the same operations in the same order (no fused multiply-add, no
//! reassociation), so they give bit-identical results.

/// Whether the AVX2 versions of the hot loops run: the CPU has AVX2 (and POPCNT, which every
/// AVX2 CPU has) and [`Execution::baseline_simd`](super::exec::Execution::baseline_simd) is off.
#[inline]
pub fn avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        !super::exec::Execution::current().baseline_simd
            && std::arch::is_x86_feature_detected!("avx2")
            && std::arch::is_x86_feature_detected!("popcnt")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Whether the AVX-512 versions of the hot loops run: the CPU has AVX-512F besides AVX2 and
/// [`Execution::baseline_simd`](super::exec::Execution::baseline_simd) is off. The compiler vectorises the gathers of the probability draws only
/// with AVX-512 (with AVX2 alone it loads them one by one).
#[inline]
pub fn avx512() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        avx2() && std::arch::is_x86_feature_detected!("avx512f")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Defines the function written inside it three times: as built, compiled with AVX2 enabled,
/// and with AVX-512F too; a call runs the widest version [`avx512`] and [`avx2`] allow. The body
/// is one `#[inline(always)]` function, so every version is the same code.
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
                #[target_feature(enable = "avx2,avx512f")]
                fn wider $(<$(const $c: $ct),*>)? ($($arg: $ty),*) $(-> $ret)? {
                    body $(::<$($c),*>)? ($($arg),*)
                }
                if $crate::math::simd::avx512() {
                    // SAFETY: `avx512()` checked that this CPU has AVX2 and AVX-512F. (The
                    // crate's other `unsafe` code is the contact kernels of `detect::lanes`.)
                    #[allow(unsafe_code)]
                    return unsafe { wider $(::<$($c),*>)? ($($arg),*) };
                }
                if $crate::math::simd::avx2() {
                    // SAFETY: `avx2()` checked that this CPU has AVX2.
                    #[allow(unsafe_code)]
                    return unsafe { wide $(::<$($c),*>)? ($($arg),*) };
                }
            }
            body $(::<$($c),*>)? ($($arg),*)
        }
    };
}
pub(crate) use dispatch;

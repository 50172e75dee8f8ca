//! The run-time choice of a row kernel's AVX2 build.
//!
//! The row kernels are `#[inline(always)]` bodies written so that they vectorise. The workspace
//! builds for the baseline x86-64 target (SSE2: 2 f64 lanes), so [`avx2_or_baseline!`] gives
//! each kernel a twin compiled with AVX2 (4 lanes) and picks it once per call where the CPU has
//! it. FMA stays off, so both builds perform the same IEEE operations and give the same bits.

/// `avx2_or_baseline! { /// doc
/// fn name<const D: usize>(a: A, b: B) -> R => body }` defines `name`, which runs
/// `body::<D>(a, b)` compiled with AVX2 where the CPU supports it, else the baseline build.
macro_rules! avx2_or_baseline {
    (
        $(#[$meta:meta])*
        $vis:vis fn $name:ident $(< $(const $c:ident : $ct:ty),* >)?
            ( $($arg:ident : $ty:ty),* $(,)? ) $(-> $ret:ty)? => $body:ident
    ) => {
        $(#[$meta])*
        $vis fn $name $(< $(const $c: $ct),* >)? ( $($arg: $ty),* ) $(-> $ret)? {
            /// The body compiled with AVX2.
            ///
            /// # Safety
            /// The CPU must support AVX2.
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx2")]
            unsafe fn avx2 $(< $(const $c: $ct),* >)? ( $($arg: $ty),* ) $(-> $ret)? {
                $body $(::< $($c),* >)? ( $($arg),* )
            }
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU supports AVX2 (checked just above).
                return unsafe { avx2 $(::< $($c),* >)? ( $($arg),* ) };
            }
            $body $(::< $($c),* >)? ( $($arg),* )
        }
    };
}

pub(crate) use avx2_or_baseline;

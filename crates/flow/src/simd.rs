//! The run-time choice of a row kernel's AVX2 build.
//!
//! The row kernels are `#[inline(always)]` bodies written so that they vectorise. The workspace
//! builds for the baseline x86-64 target (SSE2: 2 f64 lanes), so [`avx2_or_baseline!`] gives
//! each kernel a twin compiled with AVX2 (4 lanes) and picks it once per call where the CPU has
//! it. FMA stays off, so both builds perform the same IEEE operations and give the same bits.
//! Where a test must run both builds on an AVX2 machine, [`isa_kernels!`] gives the kernel an
//! [`Isa`] argument instead (the multigrid transfers, CG's vector kernels); the smoother's
//! half-sweep and the operator (generic over the precision) name their twins by hand.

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

/// Which build of the row kernels runs: the baseline target's (SSE2) or the same code
/// compiled with AVX2 enabled (8 f32 / 4 f64 lanes instead of 4 / 2). Both perform the same
/// IEEE operations in the same order (no FMA is enabled, and no reduction is reordered), so
/// they give the same bits; the choice only changes the speed.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Isa {
    Baseline,
    #[cfg(target_arch = "x86_64")]
    Avx2,
}

impl Isa {
    /// The fastest build this CPU runs (`is_x86_feature_detected!` caches its answer).
    #[inline]
    pub(crate) fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            return Isa::Avx2;
        }
        Isa::Baseline
    }
}

/// `isa_kernels! { /// doc
/// fn name(a: A, …) -> R => body; … }` defines `name(isa, a, …)`, which runs `body(a, …)`
/// in the build `isa` names: the baseline target's or the same code compiled with AVX2. As
/// `crate::simd::avx2_or_baseline!`, with the build passed in (`Isa::detect()` in the solve)
/// so that the tests can run both builds on an AVX2 machine.
macro_rules! isa_kernels {
    ($(
        $(#[$meta:meta])*
        $vis:vis fn $name:ident ( $($arg:ident : $ty:ty),* $(,)? ) $(-> $ret:ty)? => $body:ident;
    )*) => {$(
        $(#[$meta])*
        #[inline]
        $vis fn $name(isa: $crate::simd::Isa, $($arg: $ty),*) $(-> $ret)? {
            /// The body compiled with AVX2.
            ///
            /// # Safety
            /// The CPU must support AVX2.
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx2")]
            unsafe fn avx2($($arg: $ty),*) $(-> $ret)? {
                $body($($arg),*)
            }
            match isa {
                $crate::simd::Isa::Baseline => $body($($arg),*),
                // SAFETY: `Isa::Avx2` is what `Isa::detect` gives on a CPU with AVX2.
                #[cfg(target_arch = "x86_64")]
                $crate::simd::Isa::Avx2 => unsafe { avx2($($arg),*) },
            }
        }
    )*};
}

pub(crate) use isa_kernels;

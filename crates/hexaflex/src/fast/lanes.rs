//! Lanes: the structure-of-arrays building blocks of the batched fast path, and the choice of
//! instruction set at run time.
//!
//! A batch holds [`LANES`] independent samples; every quantity is an array `[f64; W]` with
//! one entry per sample ("lane"), and every step is a loop over the lanes with no branch that
//! depends on a lane's data (lane-dependent choices are selects). LLVM turns such loops into
//! vector instructions: eight doubles per AVX-512 register, four per AVX2 register.
//!
//! # Dispatch
//!
//! The same generic kernel is compiled three times, inside functions carrying
//! `#[target_feature(enable = ...)]` (AVX-512, AVX2 + FMA, and the portable x86-64 / other
//! baseline), and [`Backend::detect`] picks one at run time with `is_x86_feature_detected!`;
//! nothing depends on `-C target-cpu`. Kernels are `#[inline(always)]` so that they are
//! compiled with the features of the function they are inlined into.
//!
//! Maxima inside kernels are written as compare-and-select, not `f64::max`: with `f64::max`
//! the AVX-512 build of the sign convention in `batch_eigen` produced wrong signs in some
//! columns (seen with rustc 1.95 / LLVM, caught by `tests/integration/fast_path.rs`), which the select form
//! does not.
//!
//! # Bitwise reproducibility
//!
//! Rust never fuses `a * b + c` on its own, and IEEE 754 `+ - * / sqrt` are correctly
//! rounded, so each lane's result is a fixed sequence of correctly rounded operations on that
//! lane's data alone: it does not depend on the other lanes of its batch or on the vector
//! width. The backends with FMA use fused multiply-adds ([`madd`] with `FMA = true`); the
//! portable one does not (a software fused multiply-add is far slower than the two
//! operations), so results agree bit for bit between the AVX-512 and AVX2 paths and to
//! rounding with the portable one.

/// Samples per batch. Eight doubles fill one AVX-512 register or two AVX2 registers.
pub const LANES: usize = 8;

/// One value per lane.
pub type Lanes = [f64; LANES];

/// `a * b + c`, fused (one rounding) when `FMA`, else two correctly rounded operations.
#[inline(always)]
pub fn madd<const FMA: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FMA { a.mul_add(b, c) } else { a * b + c }
}

/// `1 / √x`: the correctly rounded square root, then the correctly rounded division (within
/// one unit of the last place). Written once here because the kernels call it everywhere.
/// The hardware square root and divider (`vsqrtpd`, `vdivpd`) were measured against a
/// division-free estimate refined by four Newton steps (a bit-level guess, then
/// `y ← y (3/2 - x y² / 2)`, all on the multiply-add units): on the reference machine (AMD
/// EPYC, AVX2) the Monte Carlo runs 11% faster with the hardware units, the Newton chain's
/// twelve dependent operations per root costing more latency than the divider's throughput.
/// Zero, negative or non-finite `x` give meaningless values (callers mask such lanes).
#[inline(always)]
pub fn rsqrt(x: f64) -> f64 {
    1.0 / x.sqrt()
}

/// The instruction set a batch kernel runs with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backend {
    /// x86-64 with AVX-512 F/DQ/VL and FMA: eight lanes per instruction.
    Avx512,
    /// x86-64 with AVX2 and FMA: four lanes per instruction.
    Avx2,
    /// Whatever the compilation target guarantees (SSE2 on x86-64), no FMA.
    Portable,
}

impl Backend {
    /// The fastest backend this CPU supports.
    pub fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f")
                && std::arch::is_x86_feature_detected!("avx512dq")
                && std::arch::is_x86_feature_detected!("avx512vl")
                && std::arch::is_x86_feature_detected!("fma")
            {
                return Self::Avx512;
            }
            if std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                return Self::Avx2;
            }
        }
        Self::Portable
    }

    /// Whether this CPU can run the backend.
    pub fn is_supported(self) -> bool {
        match self {
            Self::Portable => true,
            Self::Avx2 => matches!(Self::detect(), Self::Avx2 | Self::Avx512),
            Self::Avx512 => Self::detect() == Self::Avx512,
        }
    }

    /// A short name for reports ("avx512", "avx2", "portable").
    pub fn name(self) -> &'static str {
        match self {
            Self::Avx512 => "avx512",
            Self::Avx2 => "avx2",
            Self::Portable => "portable",
        }
    }
}

/// `unroll6!(i => { ... })`: the block six times, with `i` = 0, ..., 5 as constants. Loops
/// over rows or legs that enclose a lane loop are written this way: left as loops, LLVM's
/// AVX-512 cost model vectorises them across rows with gathers and scatters instead of across
/// lanes (seen in the disassembly), which is slower than the AVX2 code.
macro_rules! unroll6 {
    ($i:ident => $body:block) => {
        $crate::fast::lanes::unroll6_with(
            #[inline(always)]
            |$i: usize| $body,
        )
    };
}
pub(crate) use unroll6;

/// `loop6!(i => { ... })`: the block as a loop over `i` = 0, ..., 5 that stays a loop. Used
/// for the outermost loops over legs, modes or rows whose bodies are large: unrolled, they
/// made the kernels hundreds of kilobytes of straight-line code, fetched from L2 on every
/// batch (and compiled for minutes). The index passes through `black_box`, so that LLVM
/// neither unrolls the loop nor vectorises it across its iterations (see [`unroll6!`]); the
/// lane loops inside still vectorise across lanes.
macro_rules! loop6 {
    ($i:ident => $body:block) => {
        for $i in 0..6usize {
            let $i = std::hint::black_box($i);
            $body
        }
    };
}
pub(crate) use loop6;

/// Calls `f(0)`, ..., `f(5)`: the expansion of [`unroll6!`]. The body is one closure, so the
/// compiler type- and borrow-checks it once rather than six times per level of nesting (the
/// copies written out made borrow checking a third of the library's build time); being
/// `#[inline(always)]`, it is inlined at each call with its index a constant, and the machine
/// code is that of the written-out copies.
#[inline(always)]
pub fn unroll6_with<F: FnMut(usize)>(mut f: F) {
    f(0);
    f(1);
    f(2);
    f(3);
    f(4);
    f(5);
}

/// Defines `$name(backend, args...)`, which runs the `#[inline(always)]` generic kernel
/// `$kernel::<FMA>(args...)` compiled for the chosen backend.
macro_rules! dispatch {
    ($(#[$meta:meta])* $vis:vis fn $name:ident => $kernel:ident ( $($arg:ident : $ty:ty),* $(,)? )) => {
        $(#[$meta])*
        $vis fn $name(backend: $crate::fast::lanes::Backend, $($arg: $ty),*) {
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma")]
            unsafe fn avx512($($arg: $ty),*) {
                $kernel::<true>($($arg),*)
            }
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx2,fma")]
            unsafe fn avx2($($arg: $ty),*) {
                $kernel::<true>($($arg),*)
            }
            fn portable($($arg: $ty),*) {
                $kernel::<false>($($arg),*)
            }
            match backend {
                #[cfg(target_arch = "x86_64")]
                $crate::fast::lanes::Backend::Avx512
                    if $crate::fast::lanes::Backend::Avx512.is_supported() =>
                {
                    // SAFETY: the CPU supports every feature the function is compiled with.
                    unsafe { avx512($($arg),*) }
                }
                #[cfg(target_arch = "x86_64")]
                $crate::fast::lanes::Backend::Avx2
                    if $crate::fast::lanes::Backend::Avx2.is_supported() =>
                {
                    // SAFETY: as above.
                    unsafe { avx2($($arg),*) }
                }
                _ => portable($($arg),*),
            }
        }
    };
}
pub(crate) use dispatch;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn madd_fuses_only_when_asked() {
        // 1 + 2^-30 squared has a 2^-60 term that only a fused operation keeps.
        let a = 1.0 + 2f64.powi(-30);
        let c = -(1.0 + 2f64.powi(-29));
        assert_eq!(madd::<true>(a, a, c), 2f64.powi(-60));
        assert_eq!(madd::<false>(a, a, c), 0.0);
    }

    #[test]
    fn the_detected_backend_is_supported() {
        assert!(Backend::detect().is_supported());
        assert!(Backend::Portable.is_supported());
    }
}

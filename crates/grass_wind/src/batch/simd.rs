//! The instruction sets the lane kernels are built for, and the run-time choice among
//! them.

/// The SIMD instruction set the kernels run with on this CPU. Not API: for the tests
/// and benches that compare the instruction sets.
#[doc(hidden)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Simd {
    /// What the build targets (SSE2 on x86-64, NEON on aarch64).
    Baseline,
    /// x86-64 AVX2: eight lanes a register.
    Avx2,
    /// x86-64 AVX-512F.
    Avx512,
}

impl Simd {
    /// Whether this CPU has the instruction set.
    pub fn is_available(self) -> bool {
        match self {
            Simd::Baseline => true,
            #[cfg(target_arch = "x86_64")]
            Simd::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(target_arch = "x86_64")]
            Simd::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }
}

/// The instruction set the kernels use here, detected once: AVX2 where the CPU has it.
///
/// [`LANES`] `f32` lanes fill one 256-bit register, so AVX-512 has nothing more to
/// offer them (the `model` bench measures it a few per cent slower than AVX2); it stays
/// selectable through `PoseLanes::pose_with_simd` for that comparison.
#[doc(hidden)]
pub fn simd() -> Simd {
    use std::sync::OnceLock;
    static DETECTED: OnceLock<Simd> = OnceLock::new();
    *DETECTED.get_or_init(|| {
        if Simd::Avx2.is_available() {
            Simd::Avx2
        } else {
            Simd::Baseline
        }
    })
}

/// Runs `$body` (an expression of the kernel, inlined) built for the detected
/// instruction set.
macro_rules! dispatch {
    ($simd:expr, $body:expr) => {{
        #[cfg(target_arch = "x86_64")]
        {
            #[target_feature(enable = "avx2")]
            fn avx2<R>(f: impl FnOnce() -> R) -> R {
                f()
            }
            #[target_feature(enable = "avx512f")]
            fn avx512<R>(f: impl FnOnce() -> R) -> R {
                f()
            }
            use $crate::batch::Simd;
            match $simd {
                // SAFETY: the callers pass only what `simd()` found on this CPU or what
                // `Simd::is_available` confirmed.
                #[allow(unsafe_code)]
                Simd::Avx512 => unsafe { avx512(|| $body) },
                #[allow(unsafe_code)]
                Simd::Avx2 => unsafe { avx2(|| $body) },
                Simd::Baseline => $body,
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            let _ = $simd;
            $body
        }
    }};
}

pub(crate) use dispatch;

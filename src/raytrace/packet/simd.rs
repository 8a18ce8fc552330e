//! Which compiled version of the packet kernel runs, detected at run time.

/// Which compiled version of the packet kernel runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Simd {
    /// No instruction-set extension beyond the target's baseline.
    Portable,
    /// AVX2 + FMA (8 lanes).
    Avx2,
    /// AVX-512 F/VL/BW/DQ (16 lanes).
    Avx512,
}

impl Simd {
    /// The best version this CPU runs.
    pub fn detect() -> Simd {
        if Simd::Avx512.available() {
            Simd::Avx512
        } else if Simd::Avx2.available() {
            Simd::Avx2
        } else {
            Simd::Portable
        }
    }

    /// True when this CPU can run this version.
    pub fn available(self) -> bool {
        match self {
            Simd::Portable => true,
            #[cfg(target_arch = "x86_64")]
            Simd::Avx2 => {
                is_x86_feature_detected!("avx2")
                    && is_x86_feature_detected!("fma")
                    && is_x86_feature_detected!("bmi1")
                    && is_x86_feature_detected!("bmi2")
            }
            #[cfg(target_arch = "x86_64")]
            Simd::Avx512 => {
                Simd::Avx2.available()
                    && is_x86_feature_detected!("avx512f")
                    && is_x86_feature_detected!("avx512vl")
                    && is_x86_feature_detected!("avx512bw")
                    && is_x86_feature_detected!("avx512dq")
            }
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The lower-case name (for reports).
    pub fn name(self) -> &'static str {
        match self {
            Simd::Portable => "portable",
            Simd::Avx2 => "avx2",
            Simd::Avx512 => "avx512",
        }
    }
}

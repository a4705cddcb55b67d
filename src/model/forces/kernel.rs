//! Which copy of the spring kernel runs: the fastest this CPU has, or one a test asks for.

/// The copies of the kernel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kernel {
    #[cfg(target_arch = "x86_64")]
    Avx512,
    #[cfg(target_arch = "x86_64")]
    Avx2,
    Portable,
}

/// A copy chosen by [`use_kernel`]: 0 none (the fastest), 1 portable, 2 AVX2, 3 AVX-512.
static KERNEL_CHOICE: std::sync::atomic::AtomicU8 = std::sync::atomic::AtomicU8::new(0);

/// Makes every later force evaluation of this process run one copy of the kernel: "portable",
/// "avx2" or "avx512", or `None` for the fastest this CPU runs (the default). Returns false,
/// changing nothing, for a copy this CPU cannot run or an unknown name. For the tests that check
/// that every copy gives the same bits; it never changes a result.
pub fn use_kernel(name: Option<&str>) -> bool {
    let (code, runs) = match name {
        None => (0, true),
        Some("portable") => (1, true),
        #[cfg(target_arch = "x86_64")]
        Some("avx2") => (
            2,
            std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma"),
        ),
        #[cfg(target_arch = "x86_64")]
        Some("avx512") => (
            3,
            std::is_x86_feature_detected!("avx512f") && std::is_x86_feature_detected!("fma"),
        ),
        Some(_) => (0, false),
    };
    if runs {
        KERNEL_CHOICE.store(code, std::sync::atomic::Ordering::Relaxed);
    }
    runs
}

/// The copy [`use_kernel`] chose, else the fastest this CPU runs.
#[inline]
pub(crate) fn kernel() -> Kernel {
    match KERNEL_CHOICE.load(std::sync::atomic::Ordering::Relaxed) {
        1 => return Kernel::Portable,
        #[cfg(target_arch = "x86_64")]
        2 => return Kernel::Avx2,
        #[cfg(target_arch = "x86_64")]
        3 => return Kernel::Avx512,
        _ => {}
    }
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx512f") && std::is_x86_feature_detected!("fma") {
            return Kernel::Avx512;
        } else if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            return Kernel::Avx2;
        }
    }
    Kernel::Portable
}

/// Which copy of the spring kernel runs on this processor: "avx512", "avx2" or "portable"
/// (all give the same bits).
pub fn kernel_name() -> &'static str {
    match kernel() {
        #[cfg(target_arch = "x86_64")]
        Kernel::Avx512 => "avx512",
        #[cfg(target_arch = "x86_64")]
        Kernel::Avx2 => "avx2",
        Kernel::Portable => "portable",
    }
}

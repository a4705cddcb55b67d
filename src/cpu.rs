//! The processor a speed figure was measured on, named as PERFORMANCE.md names it: the vendor,
//! the family and model numbers and the model's name (from `/proc/cpuinfo`), the second-level
//! cache of one core (from `/sys/devices/system/cpu/cpu0/cache`), and the copy of the spring
//! kernel that runs with its SIMD width. "AMD EPYC" names both Zen 3 (family 25, model 1) and
//! Zen 4 (family 25, model 17); the numbers tell them apart. Read on Linux; elsewhere the fields
//! read from those files are empty.

use serde::{Deserialize, Serialize};
use std::fmt;

/// The processor this program runs on.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CpuId {
    /// `vendor_id` of `/proc/cpuinfo`: "GenuineIntel", "AuthenticAMD"; empty where unknown.
    pub vendor: String,
    /// `cpu family` of `/proc/cpuinfo` (6 for every Intel Xeon here, 25 for AMD Zen 3 and 4).
    pub family: Option<u32>,
    /// `model` of `/proc/cpuinfo` (Intel: 106 Ice Lake server, 143 Sapphire Rapids; AMD: 1 Zen 3
    /// Milan, 17 Zen 4 Genoa).
    pub model: Option<u32>,
    /// `model name` of `/proc/cpuinfo`.
    pub model_name: String,
    /// Second-level cache of one core, KiB.
    pub l2_kib: Option<u64>,
    /// The copy of the spring kernel that runs ([`crate::model::forces::kernel_name`]).
    pub kernel: String,
    /// Its vector width in bits: 512 (avx512), 256 (avx2), 128 (portable: SSE2 on x86-64).
    pub simd_bits: u32,
}

impl CpuId {
    /// The processor this program runs on, with the kernel it runs now.
    pub fn here() -> Self {
        let cpuinfo = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
        let mut id = Self::from_cpuinfo(&cpuinfo);
        id.l2_kib = l2_kib_of_cpu0();
        id.kernel = crate::model::forces::kernel_name().to_string();
        id.simd_bits = match id.kernel.as_str() {
            "avx512" => 512,
            "avx2" => 256,
            _ => 128,
        };
        id
    }

    /// The first processor's vendor, family, model and name in the text of `/proc/cpuinfo`.
    ///
    /// ```
    /// use restitution::cpu::CpuId;
    /// let text = "processor\t: 0\nvendor_id\t: AuthenticAMD\ncpu family\t: 25\nmodel\t\t: 17\n\
    ///             model name\t: AMD EPYC 9R14\n\nprocessor\t: 1\nvendor_id\t: other\n";
    /// let id = CpuId::from_cpuinfo(text);
    /// assert_eq!((id.vendor.as_str(), id.family, id.model), ("AuthenticAMD", Some(25), Some(17)));
    /// assert_eq!(id.model_name, "AMD EPYC 9R14");
    /// ```
    pub fn from_cpuinfo(text: &str) -> Self {
        let mut id = Self::default();
        for line in text.lines() {
            if line.trim().is_empty() {
                if !id.vendor.is_empty() || !id.model_name.is_empty() {
                    break;
                }
                continue;
            }
            let Some((key, value)) = line.split_once(':') else {
                continue;
            };
            let value = value.trim();
            match key.trim() {
                "vendor_id" => id.vendor = value.to_string(),
                "cpu family" => id.family = value.parse().ok(),
                "model" => id.model = value.parse().ok(),
                "model name" => id.model_name = value.to_string(),
                _ => {}
            }
        }
        id
    }
}

impl fmt::Display for CpuId {
    /// `GenuineIntel family 6 model 106 (Intel(R) Xeon(R) Processor @ 2.60GHz), L2 1280 KiB a
    /// core, avx512 kernel (512-bit)`, with `?` for what is unknown.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let number = |n: Option<u32>| n.map_or("?".to_string(), |n| n.to_string());
        let or_unknown = |s: &str| if s.is_empty() { "?" } else { s }.to_string();
        write!(
            f,
            "{} family {} model {} ({}), L2 {} a core, {} kernel ({}-bit)",
            or_unknown(&self.vendor),
            number(self.family),
            number(self.model),
            or_unknown(&self.model_name),
            self.l2_kib.map_or("?".to_string(), |k| format!("{k} KiB")),
            or_unknown(&self.kernel),
            self.simd_bits
        )
    }
}

/// The second-level cache of cpu0 in KiB: the `index*` folder of level 2 (unified or data).
fn l2_kib_of_cpu0() -> Option<u64> {
    let base = std::path::Path::new("/sys/devices/system/cpu/cpu0/cache");
    let read = |p: std::path::PathBuf| std::fs::read_to_string(p).ok();
    for entry in std::fs::read_dir(base).ok()?.flatten() {
        let dir = entry.path();
        let level = read(dir.join("level"));
        let kind = read(dir.join("type")).unwrap_or_default();
        if level.as_deref().map(str::trim) == Some("2") && kind.trim() != "Instruction" {
            return read(dir.join("size")).and_then(|s| cache_size_kib(&s));
        }
    }
    None
}

/// A sysfs cache size ("1280K", "2M", "512") in KiB.
///
/// ```
/// use restitution::cpu::cache_size_kib;
/// assert_eq!(cache_size_kib("1280K\n"), Some(1280));
/// assert_eq!(cache_size_kib("2M"), Some(2048));
/// assert_eq!(cache_size_kib("huge"), None);
/// ```
pub fn cache_size_kib(text: &str) -> Option<u64> {
    let t = text.trim();
    let (digits, scale) = match t.chars().last()? {
        'K' | 'k' => (&t[..t.len() - 1], 1),
        'M' | 'm' => (&t[..t.len() - 1], 1024),
        'G' | 'g' => (&t[..t.len() - 1], 1024 * 1024),
        _ => return t.parse::<u64>().ok().map(|bytes| bytes / 1024),
    };
    digits.trim().parse::<u64>().ok().map(|n| n * scale)
}

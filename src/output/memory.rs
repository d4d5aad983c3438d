//! The process's peak memory, for `--stats`.

/// The peak resident set size of this process so far, in bytes: the kernel's high-water mark
/// `VmHWM` from `/proc/self/status` (kibibytes there, times 1024 here).
///
/// `None` on systems other than Linux, and whenever the file cannot be read or the line is
/// missing or malformed (e.g. a restricted `/proc`); never panics. The mark counts every page
/// the process has had resident at once, shared libraries included, so it is an upper bound on
/// what the render itself held.
///
/// ```
/// if let Some(bytes) = inbetween::output::memory::peak_memory_bytes() {
///     println!("peak memory: {:.1} MiB", bytes as f64 / (1u64 << 20) as f64);
/// }
/// ```
pub fn peak_memory_bytes() -> Option<u64> {
    #[cfg(target_os = "linux")]
    {
        let status = std::fs::read_to_string("/proc/self/status").ok()?;
        parse_vm_hwm(&status)
    }
    #[cfg(not(target_os = "linux"))]
    {
        None
    }
}

/// The `VmHWM` line of a `/proc/<pid>/status` text, in bytes: `VmHWM:` then spaces or tabs,
/// a decimal number and the unit `kB`. `None` if the line is missing, the number does not parse,
/// the unit is another, or the product overflows `u64`.
#[cfg_attr(not(target_os = "linux"), allow(dead_code))]
fn parse_vm_hwm(status: &str) -> Option<u64> {
    let line = status.lines().find_map(|l| l.strip_prefix("VmHWM:"))?;
    let mut fields = line.split_whitespace();
    let kib: u64 = fields.next()?.parse().ok()?;
    match (fields.next(), fields.next()) {
        (Some("kB"), None) => kib.checked_mul(1024),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[cfg(target_os = "linux")]
    fn peak_memory_is_known_and_plausible_on_linux() {
        let first = peak_memory_bytes().expect("VmHWM in /proc/self/status");
        // Any process with a Rust test harness and its libraries has more than 1 MB resident.
        assert!(first > 1_000_000, "{first}");
        // While 64 MiB are touched the resident set, and so its high-water mark, holds them
        // (a mark in kibibytes taken for bytes would be 1024 times too small).
        let big = vec![1u8; 64 << 20];
        let sum: u64 = big.iter().step_by(4096).map(|&b| u64::from(b)).sum();
        assert_eq!(sum, (64 << 20) / 4096);
        let holding = peak_memory_bytes().unwrap();
        assert!(holding >= 64 << 20, "{holding}");
        drop(big);
        // No check that the mark never falls: the kernel's resident counters are cached per
        // thread and synced lazily, so two readings can differ by a few pages either way.
    }

    #[test]
    fn parse_reads_kilobytes_as_bytes() {
        let status =
            "Name:\tinbetween\nVmPeak:\t  999999 kB\nVmHWM:\t    5120 kB\nVmRSS:\t 4000 kB\n";
        assert_eq!(parse_vm_hwm(status), Some(5120 * 1024));
        assert_eq!(parse_vm_hwm("VmHWM: 0 kB"), Some(0));
    }

    #[test]
    fn parse_refuses_what_it_does_not_understand() {
        for status in [
            "",
            "VmRSS:\t4000 kB\n",                    // no VmHWM line
            "VmHWM:\t\n",                           // no number
            "VmHWM:\t12x kB\n",                     // not a number
            "VmHWM:\t-5 kB\n",                      // negative
            "VmHWM:\t5120 MB\n",                    // another unit
            "VmHWM:\t5120\n",                       // no unit
            "VmHWM:\t5120 kB extra\n",              // trailing field
            "VmHWM:\t18446744073709551615 kB\n",    // overflows in bytes
            "VmHWM:\t99999999999999999999999 kB\n", // overflows u64
            "  VmHWM:\t5120 kB\n",                  // not at the line start
        ] {
            assert_eq!(parse_vm_hwm(status), None, "{status:?}");
        }
    }
}

//! The process's own size, for `soar max-memory`.

/// The process's resident memory in bytes, from `/proc/self/status` (`VmRSS`); `None` where
/// that file does not exist (systems other than Linux), so the limit does nothing there.
pub fn resident_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|line| line.starts_with("VmRSS:"))?;
    let kibibytes: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kibibytes.checked_mul(1024)
}

#[cfg(test)]
mod tests {
    #[test]
    #[cfg(target_os = "linux")]
    fn the_process_has_a_size() {
        let bytes = super::resident_bytes().expect("Linux has /proc/self/status");
        assert!(bytes > 1 << 20, "{bytes} bytes");
    }
}

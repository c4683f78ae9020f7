//! Process CPU time (user + system, all threads), the timing that a shared, loaded machine
//! disturbs least.

/// CPU time this process has used so far (s): user + system time of all its threads, from
/// `getrusage(RUSAGE_SELF)`; NaN where that call fails.
pub fn process_cpu_s() -> f64 {
    // SAFETY: `getrusage` only writes the `rusage` struct it is given, which is plain data
    // and zero-initialized here.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let rc = unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut usage) };
    if rc != 0 {
        return f64::NAN;
    }
    let s = |t: libc::timeval| t.tv_sec as f64 + 1e-6 * t.tv_usec as f64;
    s(usage.ru_utime) + s(usage.ru_stime)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cpu_time_grows_with_work() {
        let t0 = process_cpu_s();
        let mut x = 0.0f64;
        for i in 0..20_000_000u64 {
            x += (i as f64).sqrt();
        }
        std::hint::black_box(x);
        let t1 = process_cpu_s();
        assert!(t0.is_finite() && t1 > t0, "{t0} → {t1}");
    }
}

//! A cheap clock for splitting a worker's time into parts: ticks of the
//! CPU's time-stamp counter where it runs at a constant rate (x86-64 with
//! an invariant TSC: one instruction, where the system clock costs tens of
//! nanoseconds, which per packet is a percent of a small render), else
//! nanoseconds of the monotonic clock. Ticks have no fixed unit: a
//! [`Span`] turns a count of them into the share of its own wall time
//! they stand for.

use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// The counter now, in ticks.
#[inline(always)]
pub fn now() -> u64 {
    #[cfg(target_arch = "x86_64")]
    if invariant_tsc() {
        // SAFETY: RDTSC exists on every x86-64 CPU; it reads a counter.
        return unsafe { std::arch::x86_64::_rdtsc() };
    }
    epoch().elapsed().as_nanos() as u64
}

/// A stretch of time measured both ways, to turn ticks into time.
#[derive(Debug, Clone, Copy)]
pub struct Span {
    instant: Instant,
    tick: u64,
}

impl Span {
    /// A span from now.
    pub fn start() -> Span {
        Span {
            instant: Instant::now(),
            tick: now(),
        }
    }

    /// The time since the start, and the part of it that `ticks` (counted
    /// inside the span) make: the elapsed time times `ticks` over the
    /// ticks the span lasted.
    pub fn elapsed_and_share(&self, ticks: u64) -> (Duration, Duration) {
        let (elapsed, total) = (self.instant.elapsed(), now().wrapping_sub(self.tick));
        let share = match total {
            0 => Duration::ZERO,
            _ => elapsed.mul_f64((ticks as f64 / total as f64).min(1.0)),
        };
        (elapsed, share)
    }
}

fn epoch() -> &'static Instant {
    static EPOCH: OnceLock<Instant> = OnceLock::new();
    EPOCH.get_or_init(Instant::now)
}

/// Whether the time-stamp counter runs at one rate in every power state
/// (CPUID leaf 0x8000_0007, EDX bit 8), asked once.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn invariant_tsc() -> bool {
    static INVARIANT: OnceLock<bool> = OnceLock::new();
    *INVARIANT.get_or_init(|| {
        use std::arch::x86_64::__cpuid;
        // Leaf 0x8000_0000 says which extended leaves there are.
        __cpuid(0x8000_0000).eax >= 0x8000_0007 && __cpuid(0x8000_0007).edx & (1 << 8) != 0
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Ticks go forward, and a span's share of its own ticks is its whole
    /// time, of half of them about half (a sleep makes the span long
    /// against the clock's own cost).
    #[test]
    fn shares_follow_ticks() {
        let span = Span::start();
        let t0 = now();
        std::thread::sleep(Duration::from_millis(20));
        let t1 = now();
        assert!(t1 > t0);
        let (elapsed, all) = span.elapsed_and_share(u64::MAX);
        assert!(elapsed >= Duration::from_millis(20), "{elapsed:?}");
        assert_eq!(all, elapsed.mul_f64(1.0));
        let (elapsed, half) = span.elapsed_and_share((t1 - t0) / 2);
        let ratio = half.as_secs_f64() / elapsed.as_secs_f64();
        assert!((0.05..=0.5).contains(&ratio), "{ratio}");
    }
}

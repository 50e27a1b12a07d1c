//! A frame budget per publisher: each publisher on the detections topic may send up to a rate
//! (with a short burst); frames beyond it are dropped before any work is done on them, so that
//! one publisher flooding the topic cannot crowd out the others. Pure logic: a publisher is
//! known by the 16 bytes of its DDS GID.

use std::collections::HashMap;
use std::time::{Duration, Instant};

/// A publisher, by its DDS GID.
pub type PublisherId = [u8; 16];

/// Frames a publisher may send at once above its rate (a camera's frames can come bunched).
const BURST: f64 = 10.0;
/// Publishers remembered at most; a publisher silent this long is forgotten first.
const MAX_PUBLISHERS: usize = 256;
const FORGET_AFTER: Duration = Duration::from_secs(10);

struct Bucket {
    tokens: f64,
    last: Instant,
}

/// Token buckets, one per publisher, refilled at `rate` frames a second.
pub struct FrameBudget {
    rate: f64,
    buckets: HashMap<PublisherId, Bucket>,
}

impl FrameBudget {
    /// `rate` in frames a second per publisher; 0 admits everything.
    pub fn new(rate: f64) -> Self {
        FrameBudget { rate, buckets: HashMap::new() }
    }

    /// Whether a frame from `publisher` at `now` is within its budget (and spends it).
    pub fn admits(&mut self, publisher: PublisherId, now: Instant) -> bool {
        if self.rate <= 0.0 {
            return true;
        }
        if self.buckets.len() >= MAX_PUBLISHERS && !self.buckets.contains_key(&publisher) {
            self.forget_silent(now);
        }
        let rate = self.rate;
        let bucket = self.buckets.entry(publisher).or_insert(Bucket { tokens: BURST, last: now });
        let refill = now.saturating_duration_since(bucket.last).as_secs_f64() * rate;
        bucket.tokens = (bucket.tokens + refill).min(BURST);
        bucket.last = now;
        if bucket.tokens >= 1.0 {
            bucket.tokens -= 1.0;
            true
        } else {
            false
        }
    }

    /// Makes room: the publishers silent for a while go, and if every one is active (a swarm of
    /// publishers, each new), all are forgotten: their budgets start full again, which bounds
    /// memory, not the rate.
    fn forget_silent(&mut self, now: Instant) {
        self.buckets.retain(|_, b| now.saturating_duration_since(b.last) < FORGET_AFTER);
        if self.buckets.len() >= MAX_PUBLISHERS {
            self.buckets.clear();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_publisher_within_its_rate_is_admitted_and_a_flood_is_cut_to_the_rate() {
        let mut budget = FrameBudget::new(100.0);
        let (steady, flood) = ([1; 16], [2; 16]);
        let t0 = Instant::now();
        let mut admitted = [0, 0];
        for i in 0..10_000u32 {
            let now = t0 + Duration::from_micros(100 * u64::from(i)); // one second at 10 kHz
            admitted[1] += usize::from(budget.admits(flood, now));
            if i % 100 == 0 {
                admitted[0] += usize::from(budget.admits(steady, now)); // 100 Hz
            }
        }
        assert_eq!(admitted[0], 100, "a publisher at the rate loses nothing");
        assert!((100..=111).contains(&admitted[1]), "the flood gets its rate and one burst: {}", admitted[1]);
        assert!(FrameBudget::new(0.0).admits(flood, t0), "0 admits everything");
    }

    #[test]
    fn memory_stays_bounded_under_a_swarm_of_publishers() {
        let mut budget = FrameBudget::new(100.0);
        let now = Instant::now();
        for i in 0..10_000u32 {
            let mut id = [0; 16];
            id[..4].copy_from_slice(&i.to_le_bytes());
            assert!(budget.admits(id, now), "a new publisher starts with a full burst");
        }
        assert!(budget.buckets.len() <= MAX_PUBLISHERS);
    }
}

//! The node's ROS time, as rclcpp's clock keeps it: the system clock, or, with `use_sim_time`,
//! the last time heard on `/clock` (zero before the first). The core's timeouts (a stale pose,
//! a goal without progress, a FindObject time allowance) count in the same time: with a
//! simulated clock they stand still while the simulation is paused.

use super::msgs::Time;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// A clock to stamp outputs with and to count timeouts by. Cloning shares it.
#[derive(Clone, Debug)]
pub struct Clock {
    source: Source,
}

#[derive(Clone, Debug)]
enum Source {
    System,
    /// A fixed time function (tests).
    Function(fn() -> Time),
    Simulated(Arc<Mutex<Simulated>>),
}

#[derive(Debug)]
struct Simulated {
    /// The last time `/clock` said, if any.
    last: Option<Time>,
    /// Simulated time elapsed since the clock was made, counting only forward steps: a reset
    /// of the simulation (time jumping back) continues from the new time, as a new epoch.
    elapsed: Duration,
    /// When the clock was made, the origin of [`Clock::instant`].
    origin: Instant,
}

impl Clock {
    pub fn system() -> Self {
        Clock { source: Source::System }
    }

    pub fn from_fn(time: fn() -> Time) -> Self {
        Clock { source: Source::Function(time) }
    }

    /// A clock that follows [`Clock::tick`] (from `/clock`).
    pub fn simulated() -> Self {
        let state = Simulated { last: None, elapsed: Duration::ZERO, origin: Instant::now() };
        Clock { source: Source::Simulated(Arc::new(Mutex::new(state))) }
    }

    pub fn is_simulated(&self) -> bool {
        matches!(self.source, Source::Simulated(_))
    }

    /// The current ROS time.
    pub fn now(&self) -> Time {
        match &self.source {
            Source::System => Time::now(),
            Source::Function(time) => time(),
            Source::Simulated(state) => lock(state).last.unwrap_or_default(),
        }
    }

    /// Takes in a `/clock` message; nothing for a clock that is not simulated.
    pub fn tick(&self, time: Time) {
        if let Source::Simulated(state) = &self.source {
            let mut state = lock(state);
            if let Some(last) = state.last {
                let step = time.seconds_since(last);
                if step > 0.0 {
                    state.elapsed += Duration::from_secs_f64(step);
                }
            }
            state.last = Some(time);
        }
    }

    /// The instant the core's timeouts count from, for the wall-clock instant `wall`: `wall`
    /// itself, or, on a simulated clock, the clock's origin plus the simulated time elapsed.
    pub fn instant(&self, wall: Instant) -> Instant {
        match &self.source {
            Source::System | Source::Function(_) => wall,
            Source::Simulated(state) => {
                let state = lock(state);
                state.origin + state.elapsed
            }
        }
    }
}

impl Default for Clock {
    fn default() -> Self {
        Clock::system()
    }
}

/// The state, even if a panic elsewhere poisoned the lock (it holds plain values).
fn lock(state: &Mutex<Simulated>) -> std::sync::MutexGuard<'_, Simulated> {
    state.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_simulated_clock_follows_clock_messages_and_counts_only_forward_steps() {
        let clock = Clock::simulated();
        let start = clock.instant(Instant::now());
        assert_eq!(clock.now(), Time::default(), "zero before the first /clock");
        clock.tick(Time { sec: 100, nanosec: 0 });
        clock.tick(Time { sec: 102, nanosec: 500_000_000 });
        assert_eq!(clock.now(), Time { sec: 102, nanosec: 500_000_000 });
        assert_eq!(clock.instant(Instant::now()) - start, Duration::from_millis(2500));
        // a reset: the time starts again, the timeouts' instant does not go back
        clock.tick(Time { sec: 1, nanosec: 0 });
        clock.tick(Time { sec: 2, nanosec: 0 });
        assert_eq!(clock.now(), Time { sec: 2, nanosec: 0 });
        assert_eq!(clock.instant(Instant::now()) - start, Duration::from_millis(3500));
    }

    #[test]
    fn the_system_clock_ignores_clock_messages() {
        let clock = Clock::system();
        clock.tick(Time { sec: 5, nanosec: 0 });
        assert!(clock.now().sec > 1_700_000_000);
        let wall = Instant::now();
        assert_eq!(clock.instant(wall), wall);
    }
}

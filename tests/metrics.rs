//! ObjectNav metrics on hand-computed episodes.

use srgnav::evaluation::metrics::{EpisodeOutcome, Estimate, Summary, dts, soft_spl, spl, success, success_within};

fn outcome(success: bool, shortest: f64, travelled: f64, distance_to_success: f64, success_step: Option<u32>) -> EpisodeOutcome {
    EpisodeOutcome { success, shortest, travelled, distance_to_success, steps: 100, success_step, ..Default::default() }
}

#[test]
fn a_successful_detour_scores_shortest_over_travelled() {
    let o = outcome(true, 4.0, 5.0, 0.0, Some(40));
    assert_eq!(success(&o), 1.0);
    assert!((spl(&o) - 0.8).abs() < 1e-12);
    assert!((soft_spl(&o) - 0.8).abs() < 1e-12);
    assert_eq!(dts(&o), 0.0);
}

#[test]
fn a_failure_keeps_partial_credit_only_in_soft_spl() {
    // stopped 1 m from success after 10 m, with 4 m the shortest: (1 - 1/4) * 4/10 = 0.3
    let o = outcome(false, 4.0, 10.0, 1.0, None);
    assert_eq!(spl(&o), 0.0);
    assert!((soft_spl(&o) - 0.3).abs() < 1e-12);
    assert_eq!(dts(&o), 1.0);
    // ending farther than it started earns nothing
    assert_eq!(soft_spl(&outcome(false, 4.0, 10.0, 6.0, None)), 0.0);
}

#[test]
fn efficiency_is_capped_at_one() {
    // travelled less than the shortest (possible with a generous success radius): SPL stays 1
    assert_eq!(spl(&outcome(true, 4.0, 3.5, 0.0, Some(12))), 1.0);
}

#[test]
fn summaries_give_means_with_95_percent_intervals() {
    let episodes = [outcome(true, 4.0, 5.0, 0.0, Some(40)), outcome(false, 4.0, 10.0, 1.0, None)];
    let s = Summary::of(&episodes);
    assert_eq!(s.episodes, 2);
    assert!((s.success.mean - 0.5).abs() < 1e-12);
    // sample sd of {1, 0} is 1/√2; 1.96 · (1/√2) / √2 = 0.98
    assert!((s.success.ci95 - 0.98).abs() < 1e-12);
    assert!((s.spl.mean - 0.4).abs() < 1e-12);
    assert!((s.soft_spl.mean - 0.55).abs() < 1e-12);
    assert!((s.dts.mean - 0.5).abs() < 1e-12);
    assert!(Estimate::of([]).mean.is_nan());
    assert!(Estimate::of([0.3]).ci95.is_nan(), "no interval from one episode");
}

#[test]
fn success_within_a_budget_counts_early_successes() {
    let episodes = [outcome(true, 4.0, 5.0, 0.0, Some(40)), outcome(true, 4.0, 5.0, 0.0, Some(200)), outcome(false, 4.0, 9.0, 2.0, None)];
    assert_eq!(success_within(&episodes, 39), 0.0);
    assert!((success_within(&episodes, 40) - 1.0 / 3.0).abs() < 1e-12);
    assert!((success_within(&episodes, 350) - 2.0 / 3.0).abs() < 1e-12);
}

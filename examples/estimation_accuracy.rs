//! How often Algorithm 1 labels an object with its true region class, on generated houses
//! the SRG never saw, when the robot sees every object within `--view` metres of a waypoint.
//!
//!     cargo run --release --example estimation_accuracy

use srgnav::decision::{Detection, EstimatorParams, RegionEstimator, Smoothing};
use srgnav::scene::generator::{HousePriors, LayoutKind, generate_corpus};
use srgnav::scene::{WallMap, planar_distance};
use srgnav::srg::Srg;

fn main() {
    let priors = HousePriors::builtin();
    let train = generate_corpus(&priors, 1, 40, (6, 14), LayoutKind::Hub).expect("valid range");
    let test = generate_corpus(&priors, 10_001, 20, (6, 14), LayoutKind::Hub).expect("valid range");
    let srg = Srg::from_scenes(&train);
    for smoothing in [Smoothing::Background(1.0), Smoothing::Background(0.1), Smoothing::Additive(0.5), Smoothing::Additive(0.01)] {
        for (k, d) in [(4, 10.0), (4, 7.0), (7, 10.0)] {
            let estimator =
                RegionEstimator::new(&srg, EstimatorParams { k, max_distance: d, smoothing, confidence_weighting: false }).unwrap();
            let (mut right, mut total) = (0usize, 0usize);
            for house in &test {
                let walls = WallMap::new(&house.walls);
                for w in house.nav.waypoints.iter().step_by(3) {
                    let seen: Vec<_> = house
                        .objects
                        .iter()
                        .filter(|o| {
                            planar_distance(&o.position, &w.position) <= 10.0
                                && walls.clear([w.position.x, w.position.y], [o.position.x, o.position.y])
                        })
                        .collect();
                    let detections: Vec<Detection> = seen
                        .iter()
                        .map(|o| Detection { label: o.category.clone(), position: o.position.into(), confidence: None })
                        .collect();
                    let estimate = estimator.estimate(&detections);
                    for o in &estimate.objects {
                        total += 1;
                        right += usize::from(o.region.label(estimator.region_labels()) == house.regions[seen[o.detection].region].label);
                    }
                }
            }
            println!("{smoothing:?} k={k} d={d}: {:.3} of {total}", right as f64 / total as f64);
        }
    }
}

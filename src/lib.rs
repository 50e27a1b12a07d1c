//! srgnav: object-goal navigation with a Spatial Relational Graph and GCN region embeddings
//! (Sasi Kiran et al., "Spatial Relation Graph and Graph Convolutional Network for Object Goal
//! Navigation").
//!
//! What a user of the library calls, lowest layer first (docs/architecture.md has the whole
//! map; a module uses only those above it in this list):
//!
//! - [`scene`]: [`Scene`](scene::Scene)s from the Matterport3D importer or the seeded house
//!   [generator](scene::generate_house).
//! - [`exploration`]: an [`OccupancyGrid`](exploration::OccupancyGrid) and its frontiers.
//! - [`trajectory`]: valid trajectories (method step 1).
//! - [`srg`]: the [`Srg`](srg::Srg), counted from scenes and trajectories (step 2).
//! - [`model`]: the trained [`Model`](model::Model) file; loading it needs no burn.
//! - [`decision`]: [`RegionEstimator`](decision::RegionEstimator), the paper's Algorithm 1
//!   (step 4), the room posterior ([`RoomEstimator`](decision::RoomEstimator)), both also kept
//!   up to date from a memory's changes ([`LiveLabeler`](decision::LiveLabeler)), and the
//!   [`Ranker`](decision::Ranker) (step 5).
//! - [`navigator`]: the [`Navigator`](navigator::Navigator), the online method (step 6).
//! - [`training`]: GCN embeddings in burn (feature `train`).
//! - [`evaluation`]: the simulator, ObjectNav episodes and their metrics.
//! - [`ros`]: the node's adapter (feature `ros`), the only module that knows about ROS.
//!
//! # Estimate, rank and navigate
//!
//! Label what a robot sees with region classes, from an SRG counted over generated houses:
//!
//! ```
//! use srgnav::decision::{Detection, EstimatorParams, RegionEstimator};
//! use srgnav::scene::generator::LayoutKind;
//! use srgnav::scene::{generate_corpus, HousePriors};
//! use srgnav::srg::Srg;
//!
//! let houses = generate_corpus(&HousePriors::builtin(), 1, 10, (6, 12), LayoutKind::Home).unwrap();
//! let estimator = RegionEstimator::new(&Srg::from_scenes(&houses), EstimatorParams::default()).unwrap();
//! let seen = |label: &str, x: f64| Detection { label: label.into(), position: [x, 0.0, 0.0], confidence: None };
//! let estimate = estimator.estimate(&[seen("bed", 0.0), seen("chest_of_drawers", 0.5), seen("toilet", 30.0)]);
//! let class_of = |i: usize| estimate.objects[i].region.label(estimator.region_labels());
//! assert_eq!(class_of(0), "bedroom");
//! assert_eq!(class_of(2), "bathroom");
//! ```
//!
//! With the shipped model, rank the visible regions for a target, or let the navigator choose
//! the next goal (the node and the evaluator both drive it this way):
//!
//! ```
//! use srgnav::decision::{Detection, EstimatorParams, Ranker, RegionEstimator};
//! use srgnav::model::Model;
//! use srgnav::navigator::{EmbeddingChooser, Mode, Navigator, NavigatorParams, Observation};
//!
//! let model = Model::load("models/default_model.json".as_ref()).unwrap();
//! let estimator = RegionEstimator::new(&model.srg, EstimatorParams::default()).unwrap();
//! let ranker = Ranker::from_model(&model, estimator.region_labels());
//! let seen = |label: &str, x: f64| Detection { label: label.into(), position: [x, 0.0, 0.0], confidence: None };
//! let frame = [seen("bed", 8.0), seen("chest_of_drawers", 8.5), seen("stove", -8.0), seen("cabinet", -8.5)];
//!
//! let chooser = EmbeddingChooser::new(&ranker, "sink").expect("the model knows sinks");
//! let mut navigator = Navigator::new("sink", Box::new(estimator), Box::new(chooser), NavigatorParams::default()).unwrap();
//! let decision = navigator.decide(&Observation { position: [0.0; 3], detections: &frame, steps: 0, seconds: 0.0, map: None });
//! assert_eq!(decision.mode, Mode::Exploring);
//! println!("{}", decision.explanation);
//! ```
//!
//! # Simulate
//!
//! Run ObjectNav episodes in process, with the paper's metrics:
//!
//! ```
//! use srgnav::decision::{EstimatorParams, RegionEstimator};
//! use srgnav::evaluation::{make_episodes, run_navigator, SimParams, World};
//! use srgnav::navigator::{Navigator, NavigatorParams, NearestChooser};
//! use srgnav::scene::generator::LayoutKind;
//! use srgnav::scene::{generate_house, HousePriors};
//! use srgnav::srg::Srg;
//!
//! let house = generate_house(&HousePriors::builtin(), 3, (6, 12), LayoutKind::Home).unwrap();
//! let estimator = RegionEstimator::new(&Srg::from_scenes([&house]), EstimatorParams::default()).unwrap();
//! let world = World::new(&house, SimParams::default());
//! for episode in make_episodes(&world, 3, 1, None, |_| true) {
//!     let mut navigator =
//!         Navigator::new(&episode.target, Box::new(estimator.clone()), Box::new(NearestChooser), NavigatorParams::default()).unwrap();
//!     let run = run_navigator(&world, &episode, &mut navigator, false).unwrap();
//!     assert!(run.outcome.steps <= 350);
//! }
//! ```

#![warn(unreachable_pub)]

pub mod decision;
pub mod error;
pub mod evaluation;
pub mod exploration;
mod jsonl;
pub mod model;
pub mod navigator;
pub mod planning;
#[cfg(feature = "ros")]
pub mod ros;
pub mod scene;
pub mod srg;
pub mod training;
pub mod trajectory;
mod versioned;

//! The house generator: deterministic, plausible, and geometrically sound.

use srgnav::scene::generator::{DEFAULT_PRIORS_YAML, HousePriors, generate_corpus, generate_house};
use srgnav::scene::{Geodesics, Scene, WallMap};
use std::path::Path;

fn corpus() -> Vec<Scene> {
    generate_corpus(&HousePriors::builtin(), 100, 30, (4, 20)).unwrap()
}

#[test]
fn same_seed_same_house_other_seed_other_house() {
    let priors = HousePriors::builtin();
    let a = generate_house(&priors, 42, (6, 12)).unwrap();
    let b = generate_house(&priors, 42, (6, 12)).unwrap();
    assert_eq!(a.to_json(), b.to_json());
    let c = generate_house(&priors, 43, (6, 12)).unwrap();
    assert_ne!(a.to_json(), c.to_json());
}

#[test]
fn houses_are_valid_and_within_the_room_range() {
    for house in corpus() {
        house.validate().unwrap();
        assert!((4..=20).contains(&house.regions.len()), "{}: {} rooms", house.name, house.regions.len());
        let hub = house.regions[0].label.as_str();
        assert!(hub == "hallway" || hub == "living_room", "{}: hub {hub}", house.name);
        for label in ["kitchen", "bedroom", "bathroom"] {
            assert!(house.regions.iter().any(|r| r.label == label), "{} lacks a {label}", house.name);
        }
        assert!(!house.objects.is_empty());
        for o in &house.objects {
            assert!(house.regions[o.region].bbox.contains_xy(&o.position), "{}: object {} outside its room", house.name, o.id);
        }
    }
}

#[test]
fn every_room_is_reachable_and_no_path_crosses_a_wall() {
    for house in corpus() {
        let reach = Geodesics::new(&house).from(0);
        assert!(reach.distance.iter().all(|d| d.is_finite()), "{}: a waypoint is unreachable", house.name);
        for region in &house.regions {
            assert!(house.nav.waypoints.iter().any(|w| w.region == region.id), "{}: room {} has no waypoint", house.name, region.id);
        }
        let walls = WallMap::new(&house.walls);
        for &[a, b] in &house.nav.edges {
            let (p, q) = (house.nav.waypoints[a].position, house.nav.waypoints[b].position);
            assert!(walls.clear([p.x, p.y], [q.x, q.y]), "{}: edge {a}-{b} crosses a wall", house.name);
        }
    }
}

#[test]
fn walls_block_the_view_between_rooms() {
    let house = generate_house(&HousePriors::builtin(), 7, (6, 6)).unwrap();
    let walls = WallMap::new(&house.walls);
    let center = |r: usize| [house.regions[r].center.x, house.regions[r].center.y];
    // rooms 1.. open off the hub; two of them never see each other centre to centre
    let blocked = (1..house.regions.len()).any(|a| (a + 1..house.regions.len()).any(|b| !walls.clear(center(a), center(b))));
    assert!(blocked);
    assert!(walls.clear(center(0), center(0)));
}

#[test]
fn closets_open_off_a_bedroom_and_dining_rooms_sit_beside_the_kitchen() {
    let (mut closets, mut bedroom_closets, mut dining) = (0, 0, 0);
    for house in corpus() {
        let adjacency = house.region_adjacency();
        let neighbours = |r: usize| {
            adjacency.iter().filter_map(move |&(a, b)| {
                if a == r {
                    Some(b)
                } else if b == r {
                    Some(a)
                } else {
                    None
                }
            })
        };
        for region in &house.regions {
            let next: Vec<&str> = neighbours(region.id).map(|n| house.regions[n].label.as_str()).collect();
            match region.label.as_str() {
                "closet" => {
                    // off a bedroom when one is free, else off the hub (a hall closet)
                    closets += 1;
                    bedroom_closets += usize::from(next == ["bedroom"]);
                    let hub = house.regions[0].label.as_str();
                    assert!(next == ["bedroom"] || next == [hub], "{}: closet {} opens onto {next:?}", house.name, region.id);
                }
                "dining_room" if house.regions.iter().filter(|r| r.label == "kitchen").count() == 1 => {
                    dining += 1;
                    assert!(next.contains(&"kitchen"), "{}: dining room beside {next:?}", house.name);
                }
                _ => {}
            }
        }
    }
    assert!(dining > 0, "the corpus should have dining rooms");
    assert!(bedroom_closets * 2 > closets, "most closets open off bedrooms ({bedroom_closets} of {closets})");
}

#[test]
fn shipped_priors_load_and_bad_priors_name_the_place() {
    HousePriors::from_yaml(DEFAULT_PRIORS_YAML, Path::new("config/house_priors.yaml")).unwrap();
    let bad = DEFAULT_PRIORS_YAML.replacen("probability: 0.97", "probability: 1.7", 1).replacen("probability: 0.98", "probability: 1.8", 1);
    let error = HousePriors::from_yaml(&bad, Path::new("p.yaml")).unwrap_err().to_string();
    assert!(error.contains("p.yaml") && error.contains("probability"), "{error}");
    let error = HousePriors::from_yaml("version: 1\nobject_sizes: [", Path::new("p.yaml")).unwrap_err().to_string();
    assert!(error.contains("line"), "{error}");
    let unknown = DEFAULT_PRIORS_YAML.replacen("always: [kitchen, bedroom, bathroom]", "always: [kitchen, ballroom]", 1);
    let error = HousePriors::from_yaml(&unknown, Path::new("p.yaml")).unwrap_err().to_string();
    assert!(error.contains("layout.always") && error.contains("ballroom"), "{error}");
}

#[test]
fn room_counts_outside_4_to_20_are_refused() {
    let priors = HousePriors::builtin();
    assert!(generate_house(&priors, 1, (3, 8)).is_err());
    assert!(generate_house(&priors, 1, (8, 21)).is_err());
    assert!(generate_house(&priors, 1, (9, 8)).is_err());
    let big = generate_house(&priors, 1, (20, 20)).unwrap();
    assert_eq!(big.regions.len(), 20);
}

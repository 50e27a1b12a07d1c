//! The house generator: deterministic, plausible, and geometrically sound.

use srgnav::scene::generator::{DEFAULT_PRIORS_YAML, HousePriors, LayoutKind, generate_corpus, generate_house};
use srgnav::scene::{Geodesics, Scene, WallMap};
use std::path::Path;

fn corpus() -> Vec<Scene> {
    generate_corpus(&HousePriors::builtin(), 100, 30, (4, 20), LayoutKind::Hub).unwrap()
}

/// Home houses over the whole room range.
fn home_corpus() -> Vec<Scene> {
    generate_corpus(&HousePriors::builtin(), 100, 40, (6, 24), LayoutKind::Home).unwrap()
}

fn neighbours(house: &Scene, region: usize) -> Vec<&str> {
    let mut next: Vec<&str> = house
        .region_adjacency()
        .into_iter()
        .filter_map(|(a, b)| {
            if a == region {
                Some(b)
            } else if b == region {
                Some(a)
            } else {
                None
            }
        })
        .map(|n| house.regions[n].label.as_str())
        .collect();
    next.sort_unstable();
    next
}

#[test]
fn same_seed_same_house_other_seed_other_house() {
    let priors = HousePriors::builtin();
    let a = generate_house(&priors, 42, (6, 12), LayoutKind::Hub).unwrap();
    let b = generate_house(&priors, 42, (6, 12), LayoutKind::Hub).unwrap();
    assert_eq!(a.to_json(), b.to_json());
    let c = generate_house(&priors, 43, (6, 12), LayoutKind::Hub).unwrap();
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
    for house in corpus().into_iter().chain(home_corpus()) {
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
    let house = generate_house(&HousePriors::builtin(), 7, (6, 6), LayoutKind::Hub).unwrap();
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
    assert!(generate_house(&priors, 1, (3, 8), LayoutKind::Hub).is_err());
    assert!(generate_house(&priors, 1, (8, 21), LayoutKind::Hub).is_err());
    assert!(generate_house(&priors, 1, (9, 8), LayoutKind::Hub).is_err());
    let big = generate_house(&priors, 1, (20, 20), LayoutKind::Hub).unwrap();
    assert_eq!(big.regions.len(), 20);
}

#[test]
fn home_houses_are_valid_with_exactly_the_rooms_drawn() {
    let priors = HousePriors::builtin();
    for rooms in [6, 9, 13, 18, 24] {
        for seed in 0..5 {
            let house = generate_house(&priors, seed, (rooms, rooms), LayoutKind::Home).unwrap();
            house.validate().unwrap();
            assert_eq!(house.regions.len(), rooms, "{}", house.name);
            assert!(house.name.starts_with("home_"));
            for o in &house.objects {
                assert!(house.regions[o.region].bbox.contains_xy(&o.position), "{}: object {} outside its room", house.name, o.id);
            }
            // rooms are rectangles that never overlap
            for a in &house.regions {
                for b in house.regions.iter().filter(|b| b.id > a.id) {
                    let overlap_x = a.bbox.max.x.min(b.bbox.max.x) - a.bbox.min.x.max(b.bbox.min.x);
                    let overlap_y = a.bbox.max.y.min(b.bbox.max.y) - a.bbox.min.y.max(b.bbox.min.y);
                    assert!(overlap_x <= 1e-9 || overlap_y <= 1e-9, "{}: rooms {} and {} overlap", house.name, a.id, b.id);
                }
            }
        }
    }
    assert!(generate_house(&priors, 1, (5, 8), LayoutKind::Home).is_err());
    assert!(generate_house(&priors, 1, (8, 25), LayoutKind::Home).is_err());
}

#[test]
fn home_houses_have_a_public_zone_corridors_and_rooms_off_rooms() {
    let (mut open_plan, mut two_corridors, mut off_rooms, mut bedrooms_on_corridors, mut bedrooms) = (0, 0, 0, 0, 0);
    for house in home_corpus() {
        let labels: Vec<&str> = house.regions.iter().map(|r| r.label.as_str()).collect();
        for always in ["living_room", "kitchen", "bedroom", "bathroom", "hallway"] {
            assert!(labels.contains(&always), "{} lacks a {always}", house.name);
        }
        let walls = WallMap::new(&house.walls);
        let centre = |r: &srgnav::scene::Region| [r.center.x, r.center.y];
        for region in &house.regions {
            let next = neighbours(&house, region.id);
            match region.label.as_str() {
                "kitchen" => assert!(next.contains(&"dining_room") || next.contains(&"living_room"), "{}: kitchen by {next:?}", house.name),
                "bedroom" => {
                    bedrooms += 1;
                    bedrooms_on_corridors += usize::from(next.contains(&"hallway"));
                }
                "hallway" => two_corridors += usize::from(next.contains(&"hallway")),
                "laundry_room" | "garage" | "family_room" | "entryway" | "closet" => {
                    off_rooms += usize::from(!next.contains(&"hallway"));
                }
                "dining_room" => {
                    // an open-plan neighbour is in sight from the dining room's centre
                    let seen = house
                        .regions
                        .iter()
                        .any(|o| ["living_room", "kitchen"].contains(&o.label.as_str()) && walls.clear(centre(region), centre(o)));
                    open_plan += usize::from(seen);
                }
                _ => {}
            }
        }
    }
    assert!(bedrooms_on_corridors == bedrooms, "every bedroom opens onto a corridor ({bedrooms_on_corridors} of {bedrooms})");
    assert!(open_plan > 0, "some public zones are open plan");
    assert!(two_corridors > 0, "large houses have corridors in a row");
    assert!(off_rooms > 20, "rooms open off other rooms ({off_rooms})");
}

#[test]
fn the_hub_layout_still_builds_the_houses_it_always_built() {
    // SHA-256 of `generate_house(builtin, 100000, (6, 14), Hub).to_json()`, the first held-out
    // house of docs/results.md as generated before the home layout existed
    let house = generate_house(&HousePriors::builtin(), 100_000, (6, 14), LayoutKind::Hub).unwrap();
    assert_eq!(house.name, "house_100000");
    use sha2::{Digest, Sha256};
    let digest: String = Sha256::digest(house.to_json().as_bytes()).iter().map(|b| format!("{b:02x}")).collect();
    assert_eq!(digest, "7a9c368d0e3969f7c80617a1c72daf5f61ea677e924d6def00209208de6950d0");
}

/// Two homes: one of 8 regions (a kitchen with 2 sinks and a counter, a bedroom with a bed,
/// six regions of no class with a chair each), one of 30 regions of no class, empty.
fn real_homes() -> Vec<srgnav::scene::hm3dsem::Home> {
    use srgnav::scene::hm3dsem::{Home, RegionContents};
    use std::collections::BTreeMap;
    let region = |i: u32, proposal: Option<&str>, objects: &[(&str, u64)]| RegionContents {
        region: i,
        proposal: proposal.map(str::to_owned),
        objects: objects.iter().map(|(c, n)| (c.to_string(), *n)).collect(),
    };
    let mut first = vec![region(0, Some("kitchen"), &[("sink", 2), ("counter", 1)]), region(1, Some("bedroom"), &[("bed", 1)])];
    first.extend((2..8).map(|i| region(i, None, &[("chair", 1)])));
    let second = (0..30).map(|i| region(i, None, &[])).collect();
    vec![
        Home { name: "a".into(), regions: first, rooms: BTreeMap::new() },
        Home { name: "b".into(), regions: second, rooms: BTreeMap::new() },
    ]
}

#[test]
fn a_house_with_real_contents_holds_in_each_room_what_a_real_region_of_its_class_holds() {
    use srgnav::scene::generator::{RealContents, generate_house_with_contents};
    use std::collections::BTreeMap;
    let homes = real_homes();
    let real = RealContents::of(&homes);
    let priors = HousePriors::builtin();
    let mut room_counts = std::collections::BTreeSet::new();
    for seed in 0..20 {
        let house = generate_house_with_contents(&priors, seed, LayoutKind::Home, &real).expect("homes given");
        assert!(house.validate().is_ok(), "{}", house.name);
        assert!(house.name.ends_with("_real") && house.source.contains("contents=real-regions"));
        // a home's room count, within the layout's 6..=24: 8 rooms, or 30 cut to 24
        room_counts.insert(house.regions.len());
        for (room, region) in house.regions.iter().enumerate() {
            let mut held: BTreeMap<&str, u64> = BTreeMap::new();
            for o in house.objects.iter().filter(|o| o.region == room) {
                *held.entry(o.category.as_str()).or_insert(0) += 1;
            }
            let expected: &[&[(&str, u64)]] = match region.label.as_str() {
                "kitchen" => &[&[("counter", 1), ("sink", 2)]],
                "bedroom" => &[&[("bed", 1)]],
                // a class no real region has: a region of no class, a chair or nothing
                _ => &[&[("chair", 1)], &[]],
            };
            let held: Vec<(&str, u64)> = held.into_iter().collect();
            assert!(expected.contains(&held.as_slice()), "{} room {room} ({}) holds {held:?}", house.name, region.label);
        }
    }
    assert!(room_counts.iter().all(|n| [8, 24].contains(n)) && room_counts.len() == 2, "{room_counts:?}");
    assert!(generate_house_with_contents(&priors, 1, LayoutKind::Home, &RealContents::of(&[])).is_none());
}

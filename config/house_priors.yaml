# Priors for generated houses (`srgnav generate`).
#
# This is our stated assumption about what homes contain, not data: per region class, each
# entry says how likely the region holds the category at all (`probability`) and, if it does,
# how many instances (`count`, inclusive range). Categories are mpcat40 names, region classes
# the labels srgnav gives Matterport3D region codes, so generated and real scenes share one
# label space. docs/house-generator.md explains how the generator uses this file.

version: 1

# Object sizes (metres, x y z), for placement and reach.
object_sizes:
  bathtub: [1.6, 0.8, 0.6]
  bed: [2.0, 1.6, 0.6]
  cabinet: [0.8, 0.5, 1.0]
  chair: [0.5, 0.5, 0.9]
  chest_of_drawers: [1.0, 0.5, 0.9]
  clothes: [0.6, 0.4, 0.8]
  counter: [1.8, 0.6, 0.9]
  cushion: [0.4, 0.4, 0.2]
  fireplace: [1.5, 0.5, 1.2]
  gym_equipment: [1.6, 0.8, 1.2]
  lighting: [0.4, 0.4, 0.4]
  mirror: [0.6, 0.05, 0.9]
  picture: [0.8, 0.05, 0.6]
  plant: [0.5, 0.5, 1.0]
  seating: [1.2, 0.6, 0.8]
  shelving: [1.0, 0.4, 1.8]
  shower: [0.9, 0.9, 2.0]
  sink: [0.6, 0.5, 0.9]
  sofa: [2.0, 0.9, 0.8]
  stool: [0.4, 0.4, 0.7]
  table: [1.4, 0.8, 0.75]
  toilet: [0.4, 0.7, 0.8]
  towel: [0.5, 0.1, 0.8]
  tv_monitor: [1.1, 0.1, 0.7]
  appliances: [0.6, 0.6, 0.9]
  curtain: [1.5, 0.1, 2.0]

# Per region class: `size` is [[min, max] width along the hub, [min, max] depth away from it]
# in metres (the hub's own width is the length of the rooms along it), then the object priors.
regions:
  hallway:
    size: [[6.0, 6.0], [1.8, 2.2]]
    objects:
      - { category: picture, probability: 0.6, count: [1, 3] }
      - { category: plant, probability: 0.3, count: [1, 1] }
      - { category: cabinet, probability: 0.25, count: [1, 1] }
      - { category: lighting, probability: 0.5, count: [1, 2] }
      - { category: mirror, probability: 0.2, count: [1, 1] }
      - { category: seating, probability: 0.1, count: [1, 1] }
  living_room:
    size: [[4.0, 6.5], [3.5, 5.5]]
    objects:
      - { category: sofa, probability: 0.95, count: [1, 2] }
      - { category: cushion, probability: 0.85, count: [2, 6] }
      - { category: table, probability: 0.85, count: [1, 2] }
      - { category: tv_monitor, probability: 0.6, count: [1, 1] }
      - { category: chair, probability: 0.5, count: [1, 2] }
      - { category: plant, probability: 0.5, count: [1, 2] }
      - { category: picture, probability: 0.7, count: [1, 3] }
      - { category: fireplace, probability: 0.3, count: [1, 1] }
      - { category: lighting, probability: 0.7, count: [1, 2] }
      - { category: curtain, probability: 0.5, count: [1, 2] }
      - { category: seating, probability: 0.2, count: [1, 1] }
  family_room:
    size: [[3.5, 5.5], [3.5, 5.0]]
    objects:
      - { category: sofa, probability: 0.8, count: [1, 1] }
      - { category: cushion, probability: 0.7, count: [1, 4] }
      - { category: tv_monitor, probability: 0.6, count: [1, 1] }
      - { category: table, probability: 0.6, count: [1, 1] }
      - { category: chair, probability: 0.4, count: [1, 2] }
      - { category: picture, probability: 0.5, count: [1, 3] }
      - { category: fireplace, probability: 0.25, count: [1, 1] }
      - { category: plant, probability: 0.3, count: [1, 1] }
  tv_room:
    size: [[3.0, 4.5], [3.0, 4.5]]
    objects:
      - { category: tv_monitor, probability: 0.95, count: [1, 1] }
      - { category: sofa, probability: 0.8, count: [1, 1] }
      - { category: cushion, probability: 0.6, count: [1, 4] }
      - { category: seating, probability: 0.3, count: [1, 2] }
      - { category: table, probability: 0.3, count: [1, 1] }
  kitchen:
    size: [[3.0, 4.5], [3.0, 4.5]]
    objects:
      - { category: counter, probability: 0.95, count: [1, 3] }
      - { category: sink, probability: 0.95, count: [1, 1] }
      - { category: cabinet, probability: 0.9, count: [2, 4] }
      - { category: appliances, probability: 0.9, count: [1, 3] }
      - { category: stool, probability: 0.4, count: [1, 3] }
      - { category: table, probability: 0.3, count: [1, 1] }
      - { category: chair, probability: 0.3, count: [1, 2] }
      - { category: shelving, probability: 0.3, count: [1, 1] }
      - { category: towel, probability: 0.2, count: [1, 1] }
  dining_room:
    size: [[3.0, 4.5], [3.0, 4.5]]
    objects:
      - { category: table, probability: 0.98, count: [1, 1] }
      - { category: chair, probability: 0.98, count: [4, 8] }
      - { category: picture, probability: 0.5, count: [1, 2] }
      - { category: cabinet, probability: 0.3, count: [1, 1] }
      - { category: plant, probability: 0.3, count: [1, 1] }
      - { category: lighting, probability: 0.6, count: [1, 1] }
  bedroom:
    size: [[3.0, 4.5], [3.0, 4.5]]
    objects:
      - { category: bed, probability: 0.98, count: [1, 1] }
      - { category: cushion, probability: 0.8, count: [1, 4] }
      - { category: chest_of_drawers, probability: 0.7, count: [1, 2] }
      - { category: table, probability: 0.6, count: [1, 2] }
      - { category: lighting, probability: 0.6, count: [1, 2] }
      - { category: clothes, probability: 0.35, count: [1, 2] }
      - { category: tv_monitor, probability: 0.2, count: [1, 1] }
      - { category: chair, probability: 0.3, count: [1, 1] }
      - { category: curtain, probability: 0.5, count: [1, 2] }
      - { category: picture, probability: 0.4, count: [1, 2] }
      - { category: mirror, probability: 0.3, count: [1, 1] }
  closet:
    size: [[1.6, 2.2], [1.6, 2.2]]
    objects:
      - { category: clothes, probability: 0.95, count: [1, 4] }
      - { category: shelving, probability: 0.7, count: [1, 2] }
      - { category: chest_of_drawers, probability: 0.2, count: [1, 1] }
  bathroom:
    size: [[2.0, 3.0], [2.0, 3.0]]
    objects:
      - { category: sink, probability: 0.98, count: [1, 2] }
      - { category: toilet, probability: 0.95, count: [1, 1] }
      - { category: towel, probability: 0.9, count: [1, 4] }
      - { category: mirror, probability: 0.85, count: [1, 1] }
      - { category: shower, probability: 0.7, count: [1, 1] }
      - { category: bathtub, probability: 0.5, count: [1, 1] }
      - { category: cabinet, probability: 0.5, count: [1, 1] }
      - { category: counter, probability: 0.3, count: [1, 1] }
  toilet:
    size: [[1.5, 2.0], [1.5, 2.0]]
    objects:
      - { category: toilet, probability: 0.98, count: [1, 1] }
      - { category: sink, probability: 0.7, count: [1, 1] }
      - { category: towel, probability: 0.5, count: [1, 1] }
      - { category: mirror, probability: 0.3, count: [1, 1] }
  office:
    size: [[2.5, 4.0], [2.5, 4.0]]
    objects:
      - { category: table, probability: 0.95, count: [1, 1] }
      - { category: chair, probability: 0.95, count: [1, 2] }
      - { category: tv_monitor, probability: 0.7, count: [1, 2] }
      - { category: shelving, probability: 0.7, count: [1, 2] }
      - { category: cabinet, probability: 0.4, count: [1, 1] }
      - { category: plant, probability: 0.3, count: [1, 1] }
  laundry_room:
    size: [[2.0, 3.0], [2.0, 3.0]]
    objects:
      - { category: appliances, probability: 0.95, count: [1, 2] }
      - { category: sink, probability: 0.5, count: [1, 1] }
      - { category: cabinet, probability: 0.6, count: [1, 2] }
      - { category: shelving, probability: 0.5, count: [1, 1] }
      - { category: clothes, probability: 0.5, count: [1, 2] }
      - { category: towel, probability: 0.4, count: [1, 2] }
  entryway:
    size: [[2.0, 3.0], [2.0, 3.0]]
    objects:
      - { category: mirror, probability: 0.5, count: [1, 1] }
      - { category: seating, probability: 0.4, count: [1, 1] }
      - { category: plant, probability: 0.3, count: [1, 1] }
      - { category: cabinet, probability: 0.4, count: [1, 1] }
      - { category: clothes, probability: 0.3, count: [1, 2] }
  gym:
    size: [[3.0, 4.5], [3.0, 4.5]]
    objects:
      - { category: gym_equipment, probability: 0.98, count: [1, 4] }
      - { category: mirror, probability: 0.5, count: [1, 1] }
      - { category: towel, probability: 0.4, count: [1, 2] }
      - { category: tv_monitor, probability: 0.3, count: [1, 1] }
  garage:
    size: [[4.0, 6.0], [4.0, 6.0]]
    objects:
      - { category: shelving, probability: 0.8, count: [1, 3] }
      - { category: cabinet, probability: 0.5, count: [1, 2] }
      - { category: gym_equipment, probability: 0.2, count: [1, 1] }
      - { category: appliances, probability: 0.3, count: [1, 1] }

# How houses are put together (see docs/house-generator.md).
layout:
  # The room everything opens onto, and the chance of each.
  hub: { hallway: 0.7, living_room: 0.3 }
  # Rooms every house has besides the hub.
  always: [kitchen, bedroom, bathroom]
  # Further rooms, drawn with these weights until the house has its room count.
  # `max` caps how many a house gets.
  extra:
    bedroom: { weight: 3.0, max: 5 }
    bathroom: { weight: 2.0, max: 4 }
    closet: { weight: 1.5, max: 4 }
    dining_room: { weight: 1.5, max: 1 }
    living_room: { weight: 1.2, max: 1 }
    toilet: { weight: 0.8, max: 2 }
    office: { weight: 1.0, max: 2 }
    laundry_room: { weight: 0.8, max: 1 }
    tv_room: { weight: 0.6, max: 1 }
    family_room: { weight: 0.6, max: 1 }
    entryway: { weight: 0.6, max: 1 }
    gym: { weight: 0.3, max: 1 }
    garage: { weight: 0.3, max: 1 }
  # Rooms that open off another room rather than the hub, with the chance that they do.
  attached:
    closet: { to: bedroom, probability: 1.0 }
    bathroom: { to: bedroom, probability: 0.5 }
  # Rooms placed beside another along the hub, with a door between them too.
  beside:
    dining_room: kitchen

# How the `home` layout (the default) puts a house together (see docs/house-generator.md).
# Like the rest of this file, a stated assumption: the usual zoning of single-level homes,
# a public zone of living, dining and kitchen (often open plan) near the entrance, service
# rooms off the kitchen, and a private wing of bedrooms and bathrooms along a corridor. It
# decides where rooms go, not what they hold; the object priors above are the same for both
# layouts. Further rooms are drawn with `layout.extra`'s weights and caps, and closets and
# en-suite bathrooms open off bedrooms as `layout.attached` says.
home:
  # Rooms every house has besides its corridors; the first starts the public row.
  always: [living_room, kitchen, bedroom, bathroom]
  # The public row, in this order along it (the rooms the house has).
  public: [living_room, dining_room, kitchen]
  # Chance that two neighbouring public rooms open into each other across their shared
  # wall rather than through a door.
  open_plan: 0.6
  # Rooms that open off another room when the house has it; otherwise off a corridor.
  off:
    family_room: living_room
    tv_room: living_room
    entryway: living_room
    toilet: entryway
    laundry_room: kitchen
    garage: kitchen
  # Rooms along one corridor before a second corridor continues it.
  rooms_per_corridor: 8

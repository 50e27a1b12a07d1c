# HM3DSem v0.2 (free-text object names, room proposals) -> srgnav's classes, for
# `srgnav import-hm3dsem`.
#
# Object names come first from Matterport3D's own category mapping (raw name -> mpcat40), read at
# import from a .house file's C lines (`--category-mapping`; every Matterport3D house lists the
# whole table, ../shared/data/mp3d/17DRP5sb8fy.house among them). Its names are taken for the
# classes under `keep` only: the 26 object classes of the shipped model (the ObjectNav targets and
# the furniture around them). Walls, doors, windows, `objects` (mpcat40's catch-all) and the rest
# stay unmapped, and the import counts them. Measured on HM3D's own counts file: the table names
# 96% of HM3DSem's 142,646 instances.
#
# `classes` holds what the table lacks: HM3DSem names of 10 or more instances that are not in it
# and that name one of the kept classes by mpcat40's definitions (mpcat40.tsv: its WordNet synsets
# and nyu40 labels), each chosen by hand. An entry here wins over the table's.
keep: [appliances, bathtub, bed, cabinet, chair, chest_of_drawers, clothes, counter, curtain, cushion,
       fireplace, gym_equipment, lighting, mirror, picture, plant, seating, shelving, shower, sink,
       sofa, stool, table, toilet, towel, tv_monitor]
classes:
  art frame:               picture           # mpcat40 picture: picture_frame.n.01
  cabinet /otherroom:      cabinet           # the table's "cabinet / other room" spelled without a space
  bedside cabinet:         chest_of_drawers  # the table's "bedside table", "nightstand"
  cabinet drawer:          cabinet
  kitchen cabinet lower:   cabinet           # the table's "kitchen lower cabinet"
  kitchen cabinet door:    cabinet
  kitchen cabinet drawer:  cabinet
  door cabinet:            cabinet
  dumbbell:                gym_equipment     # the table's "dumbbells"
  bath:                    bathtub
  curtain bar:             curtain           # the table's "curtain rod"
  stack of clothes:        clothes
  l-shaped sofa:           sofa              # the table's "l shape sofa"
  stack of towels:         towel
  shower shelf:            shelving          # the table's "bathroom shelf", "towel shelf"
  shoe case:               shelving          # the table's "shoe shelves"
  wine rack:               shelving          # the table's "rack", "spice rack"
  small table/stand:       table             # the table's "stand / small table"
  beanbag:                 chair             # the table's "bean bag chair"
  dinner chair:            chair             # the table's "dining chair"
  ceiling fan lamp:        lighting
  washing machine and dryer: appliances      # the table's "washer and dryer"
# HM3DSem's room types (Per_Scene_Region_Votes.csv) -> the region classes of Matterport3D's region
# codes (src/scene/mp3d.rs, REGION_CODES). "Unknown room" and ties ("Tie: A & B") have no class.
rooms:
  Bathroom:       bathroom
  Bedroom:        bedroom
  Dining room:    dining_room
  Garage:         garage
  Hall/stairwell: hallway
  Kitchen:        kitchen
  Laundry room:   laundry_room
  Living room:    living_room
  Office:         office
  Rec room:       rec_room

# COCO (80 classes, as YOLO-family detectors name them) -> mpcat40 (Matterport3D's 40 object
# categories, the classes srgnav's models are trained on).
# A detection's class_id resolves in this order: a name listed under `classes` maps to its model
# class; a number is first turned into a name, from the detector's vision_msgs/LabelInfo when one
# is published, otherwise from `ids` below, and that name is then looked up in `classes`. A COCO
# class absent from `classes` (people, vehicles, animals, food, small items) has no mpcat40
# counterpart and its detections are ignored. `objects` is mpcat40's catch-all for small things:
# a model that does not list it among its object classes ignores those too.
classes:
  chair:          chair
  couch:          sofa
  bed:            bed
  "dining table": table
  toilet:         toilet
  tv:             tv_monitor
  "potted plant": plant
  sink:           sink
  bench:          seating
  refrigerator:   appliances
  oven:           appliances
  microwave:      appliances
  toaster:        appliances
  book:           objects
  clock:          objects
  vase:           objects
# YOLO's 0-based numbering of the 80 COCO classes (COCO's own ids are 1-based with gaps)
ids:
  "0": person
  "1": bicycle
  "2": car
  "3": motorcycle
  "4": airplane
  "5": bus
  "6": train
  "7": truck
  "8": boat
  "9": "traffic light"
  "10": "fire hydrant"
  "11": "stop sign"
  "12": "parking meter"
  "13": bench
  "14": bird
  "15": cat
  "16": dog
  "17": horse
  "18": sheep
  "19": cow
  "20": elephant
  "21": bear
  "22": zebra
  "23": giraffe
  "24": backpack
  "25": umbrella
  "26": handbag
  "27": tie
  "28": suitcase
  "29": frisbee
  "30": skis
  "31": snowboard
  "32": "sports ball"
  "33": kite
  "34": "baseball bat"
  "35": "baseball glove"
  "36": skateboard
  "37": surfboard
  "38": "tennis racket"
  "39": bottle
  "40": "wine glass"
  "41": cup
  "42": fork
  "43": knife
  "44": spoon
  "45": bowl
  "46": banana
  "47": apple
  "48": sandwich
  "49": orange
  "50": broccoli
  "51": carrot
  "52": "hot dog"
  "53": pizza
  "54": donut
  "55": cake
  "56": chair
  "57": couch
  "58": "potted plant"
  "59": bed
  "60": "dining table"
  "61": toilet
  "62": tv
  "63": laptop
  "64": mouse
  "65": remote
  "66": keyboard
  "67": "cell phone"
  "68": microwave
  "69": oven
  "70": toaster
  "71": sink
  "72": refrigerator
  "73": book
  "74": clock
  "75": vase
  "76": scissors
  "77": "teddy bear"
  "78": "hair drier"
  "79": toothbrush

# One entry of a detector's class table.
uint16 class_id     # the number the detector publishes
string class_name   # what the number means

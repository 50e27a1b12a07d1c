# One guess at what an object is.
string class_id   # the class, as the detector names it (a name, or a number to look up in LabelInfo)
float64 score     # the detector's confidence in it

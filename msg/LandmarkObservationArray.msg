Header header
LandmarkObservation[] observations

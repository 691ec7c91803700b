# estimator_pathtrace: not implemented yet (issue 4). Nothing is built, so `ilp estimators`
# does not list it and nothing can pretend to compute global illumination.

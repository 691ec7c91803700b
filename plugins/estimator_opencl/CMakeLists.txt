# estimator_opencl: not implemented yet (issue 5). Nothing is built.

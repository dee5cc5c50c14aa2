# Segmentation stage tests (one file per stage): partition, constraints, Alg. 1 normal clustering,
# shape test R1-R3, Alg. 2 region sampling, spatial clustering, cleanup.
quadparam_add_test(test_segment partition.cpp constraints.cpp normal_clustering.cpp shape_test.cpp
  region_sampling.cpp spatial_clustering.cpp cleanup.cpp LIBS TBB::tbb)

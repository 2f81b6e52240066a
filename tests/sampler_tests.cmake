# sampler tests: kd-tree math, budgets, trees, and the samplers end to end.
target_sources(kdar_tests PRIVATE
  kdtree_math_test.cpp
  kdtree_budget_test.cpp
  kdtree_tree_test.cpp
  kdtree_metric_test.cpp
  kd_dart_test.cpp
  kd_steer_test.cpp
  mdas_test.cpp
  sampler_kdtree_test.cpp
  sampler_truth_test.cpp
  analytic_test.cpp
  scaleout_test.cpp
)

evalrun_test(dataset_primitives_test SOURCES primitives_test.cc DEPS evalrun_dataset)
evalrun_test(dataset_loaders_test
  SOURCES obj_loader_test.cc ply_loader_test.cc pcd_loader_test.cc image_size_test.cc
  DEPS evalrun_dataset)
evalrun_test(dataset_catalog_test SOURCES catalog_test.cc ycb_test.cc DEPS evalrun_dataset)
evalrun_test(dataset_bop_test SOURCES bop_models_info_test.cc DEPS evalrun_dataset)

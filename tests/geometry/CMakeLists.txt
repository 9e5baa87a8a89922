evalrun_test(geometry_test SOURCES geometry_test.cc point_index_test.cc DEPS evalrun_geometry)

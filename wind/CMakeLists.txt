windlog_module(windlog_wind DEPS windlog_common PkgConfig::FFTW3 Ceres::ceres)
windlog_add_tests(DEPS windlog_wind)

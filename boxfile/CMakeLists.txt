# windlog_boxfile: the files a turbulence box is written to (TurbSim .bts, HAWC2 / Mann-box
# binaries with their snippets, engine textures as 16-bit PNG frames), each written whole or not
# at all (atomic_output.hpp). docs/box-formats.md describes the formats byte by byte.
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)
windlog_module(windlog_boxfile
  DEPS windlog_wind windlog_common PkgConfig::PNG nlohmann_json::nlohmann_json)
windlog_add_tests(NAME boxfile_tests DEPS windlog_boxfile)
